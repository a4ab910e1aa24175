//! The accuracy report: the table `eyelet accuracy` prints (its last line is
//! `min PSNR: <value> dB`), and `accuracy.md` with the image pairs and difference images.

use std::fmt::Write as _;
use std::path::Path;

use crate::Error;
use crate::accuracy::{DIFF_GAIN, Metrics};

/// One scene's measurement on one backend.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneAccuracy {
    /// The scene's name.
    pub scene: String,
    /// The scene's name as its images' file names begin.
    pub file_stem: String,
    /// The GPU backend (`"vulkan"`, `"gl"`).
    pub backend: &'static str,
    /// Whether the scene has alpha-masked items (else no mask decision is compared).
    pub has_mask: bool,
    /// Both eyes together.
    pub metrics: Metrics,
}

/// Every scene's measurement, with the adapter they were taken on.
#[derive(Clone, Debug, PartialEq)]
pub struct AccuracyReport {
    /// The adapter's name as the driver reports it.
    pub adapter: String,
    /// The backend.
    pub backend: &'static str,
    /// Pixels per eye side.
    pub size: u32,
    /// One row per scene, in `accuracy_scenes` order.
    pub rows: Vec<SceneAccuracy>,
}

/// The file names of one scene's eye images, relative to the output directory.
pub(crate) struct ImageFiles {
    pub gpu: String,
    pub reference: String,
    pub diff: String,
}

impl ImageFiles {
    pub fn new(scene: &str, eye: &str) -> Self {
        Self {
            gpu: format!("{scene}_{eye}_gpu.png"),
            reference: format!("{scene}_{eye}_reference.png"),
            diff: format!("{scene}_{eye}_diff.png"),
        }
    }
}

/// Writes `width × height` RGBA8 pixels as a PNG.
pub(crate) fn write_png(
    path: &Path,
    pixels: &[[u8; 4]],
    width: u32,
    height: u32,
) -> Result<(), Error> {
    image::save_buffer(
        path,
        pixels.as_flattened(),
        width,
        height,
        image::ExtendedColorType::Rgba8,
    )
    .map_err(|source| Error::Image {
        path: path.to_path_buf(),
        source,
    })
}

fn psnr(db: f64) -> String {
    if db.is_finite() {
        format!("{db:.2}")
    } else {
        "inf".into()
    }
}

impl SceneAccuracy {
    fn cells(&self) -> [String; 8] {
        let m = &self.metrics;
        [
            self.scene.clone(),
            self.backend.to_string(),
            if m.compared == 0 {
                "none".into()
            } else {
                format!("{:.1}%", m.compared_share * 100.0)
            },
            psnr(m.psnr),
            format!("{:.3}", m.mean),
            m.p999.to_string(),
            m.max.to_string(),
            if self.has_mask {
                format!("{}/{}", m.mask_disagreements, m.mask_decided)
            } else {
                "-".into()
            },
        ]
    }
}

const HEADER: [&str; 8] = [
    "scene",
    "backend",
    "compared",
    "PSNR dB",
    "mean",
    "p99.9",
    "max",
    "mask diff",
];

impl AccuracyReport {
    /// The lowest PSNR over the scenes, dB (infinite when every scene is exact).
    #[must_use]
    pub fn min_psnr(&self) -> f64 {
        self.rows
            .iter()
            .map(|r| r.metrics.psnr)
            .fold(f64::INFINITY, f64::min)
    }

    /// The table `eyelet accuracy` prints: one row per scene, errors in 1/255 steps, and as
    /// the last line `min PSNR: <value> dB`.
    #[must_use]
    pub fn table(&self) -> String {
        let rows: Vec<[String; 8]> = self.rows.iter().map(SceneAccuracy::cells).collect();
        let width = |c: usize| {
            rows.iter()
                .map(|r| r[c].len())
                .chain([HEADER[c].len()])
                .max()
                .unwrap_or(0)
        };
        let widths: Vec<usize> = (0..8).map(width).collect();
        let line = |cells: &[&str]| {
            let mut s = String::new();
            for (c, cell) in cells.iter().enumerate() {
                if c < 2 {
                    let _ = write!(s, "{cell:<w$}  ", w = widths[c]);
                } else {
                    let _ = write!(s, "{cell:>w$}  ", w = widths[c]);
                }
            }
            s.trim_end().to_string()
        };
        let mut out = format!(
            "accuracy: {} ({}), {}x{} per eye, errors in 1/255 steps\n",
            self.adapter, self.backend, self.size, self.size
        );
        out += &line(&HEADER);
        out.push('\n');
        for r in &rows {
            out += &line(&r.each_ref().map(String::as_str));
            out.push('\n');
        }
        let _ = write!(out, "min PSNR: {} dB", psnr(self.min_psnr()));
        out
    }

    /// Writes `accuracy.md` into `dir`: the method, the table, and each scene's image pair
    /// and difference image per eye (the images must already be there).
    pub fn write_markdown(&self, dir: &Path) -> Result<(), Error> {
        let mut md = String::from("# eyelet accuracy\n\n");
        let _ = writeln!(
            md,
            "Adapter: **{}** ({}), {}×{} pixels per eye.\n\n\
             Each scene is gathered once and rendered by the GPU renderer and by the f64 \
             reference rasterizer. The sRGB8 images are compared on covered pixels whose 3×3 \
             neighbourhood the reference covers with the same draw item and triangle \
             (edges are left out, `compared` says how many pixels remain). Errors are per \
             channel in 1/255 steps; PSNR is over the RGB samples of both eyes, the \
             percentile and maximum are the worse eye's and channel's. `mask diff` counts \
             pixels whose alpha-mask decision differs, out of those where it could be judged \
             (inside the masked surface's footprint with the mask off, where the surface and \
             what is behind it differ). Difference images show |GPU − reference| × \
             {DIFF_GAIN}, edges included.\n",
            self.adapter, self.backend, self.size, self.size
        );
        md += "| ";
        md += &HEADER.join(" | ");
        md += " |\n|";
        md += &"---|".repeat(HEADER.len());
        md.push('\n');
        for r in &self.rows {
            let _ = writeln!(md, "| {} |", r.cells().join(" | "));
        }
        let _ = writeln!(md, "\nmin PSNR: {} dB\n", psnr(self.min_psnr()));
        for r in &self.rows {
            let _ = writeln!(
                md,
                "## {}\n\nmax error per channel (R, G, B, A): {:?}\n\n| eye | GPU | reference | difference ×{DIFF_GAIN} |\n|---|---|---|---|",
                r.scene, r.metrics.max_per_channel
            );
            for eye in ["left", "right"] {
                let f = ImageFiles::new(&r.file_stem, eye);
                let _ = writeln!(
                    md,
                    "| {eye} | ![]({}) | ![]({}) | ![]({}) |",
                    f.gpu, f.reference, f.diff
                );
            }
            md.push('\n');
        }
        let path = dir.join("accuracy.md");
        std::fs::write(&path, md).map_err(|source| Error::Io { path, source })
    }
}
