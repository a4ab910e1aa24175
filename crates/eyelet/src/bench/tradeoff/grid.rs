//! The settings `eyelet bench tradeoff` measures: one axis at a time around [`Point::BASE`]
//! (the `balanced` preset), then the presets themselves, all listed in [`GRID`], a data
//! table: a new setting is one more field of [`Point`] and one more entry here.

use eyelet_render::{LightingRate, Preset, RendererSettings};
use eyelet_scene::ShadingModel;
use eyelet_testkit::scenes::tradeoff::Content;

/// One point of the grid: every setting the suite varies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    /// Every lit material's shading model (content: the scene is rebuilt with it).
    pub model: ShadingModel,
    /// Per-pixel or per-vertex lighting.
    pub lighting: LightingRate,
    /// Sectors around each sphere, stacks half as many (content).
    pub sectors: u32,
    /// MSAA samples per pixel.
    pub samples: u32,
    /// Eye targets are this fraction of the full size a side.
    pub scale: f64,
    /// `Rgba16Float` eye targets rather than `Rgba8UnormSrgb`.
    pub float_target: bool,
    /// The most lights per draw item ([`MaxLightsPerItem`](eyelet_scene::MaxLightsPerItem)).
    pub light_cap: u32,
    /// Textures sampled through their mipmap chain (`RendererSettings::mipmaps`).
    pub mipmaps: bool,
}

impl Point {
    /// The base every axis varies from: the `balanced` preset on the scenes' authored
    /// content (Blinn-Phong, 32 × 16 spheres), full size, 8-bit sRGB.
    pub const BASE: Point = Point {
        model: ShadingModel::BlinnPhong,
        lighting: LightingRate::PerPixel,
        sectors: 32,
        samples: 1,
        scale: 1.0,
        float_target: false,
        light_cap: 64,
        mipmaps: true,
    };

    /// The best settings: what the reference "at the best settings" is rendered with
    /// (the authored model, per pixel, 128 × 64 spheres, full size, every light). The
    /// reference has no MSAA and no target format: it is f64, then sRGB8.
    pub const BEST: Point = Point {
        model: ShadingModel::BlinnPhong,
        lighting: LightingRate::PerPixel,
        sectors: 128,
        samples: 4,
        scale: 1.0,
        float_target: true,
        light_cap: 1024,
        mipmaps: true,
    };

    /// The preset's point: its settings on the base content.
    #[must_use]
    pub fn of_preset(preset: Preset) -> Point {
        Point {
            lighting: preset.lighting(),
            samples: preset.sample_count(),
            light_cap: preset.max_lights_per_item().0,
            ..Point::BASE
        }
    }

    /// The scene content this point builds.
    #[must_use]
    pub fn content(&self) -> Content {
        Content {
            model: self.model,
            sectors: self.sectors,
        }
    }

    /// The renderer's settings at this point (the renderer waits for the GPU, so each
    /// frame's clock covers its GPU work).
    #[must_use]
    pub fn renderer_settings(&self) -> RendererSettings {
        RendererSettings {
            sample_count: self.samples,
            lighting: self.lighting,
            mipmaps: self.mipmaps,
            wait_for_gpu: true,
            ..RendererSettings::default()
        }
    }

    /// The eye side in pixels at full size `size`.
    #[must_use]
    pub fn side(&self, size: u32) -> u32 {
        ((size as f64 * self.scale).round() as u32).max(1)
    }

    /// The colour target's name in tables.
    #[must_use]
    pub fn format_name(&self) -> &'static str {
        if self.float_target {
            "rgba16float"
        } else {
            "rgba8 srgb"
        }
    }
}

/// One grid entry: the axis, the value's label, and the point as a change of the base.
pub type Entry = (&'static str, &'static str, fn(Point) -> Point);

/// The grid, one axis at a time around [`Point::BASE`] (the first entry is the base
/// itself); the presets are added after it ([`points`]).
pub const GRID: &[Entry] = &[
    ("base", "balanced", |p| p),
    ("shading model", "Lambert", |p| Point {
        model: ShadingModel::Lambert,
        ..p
    }),
    ("shading model", "Phong", |p| Point {
        model: ShadingModel::Phong,
        ..p
    }),
    ("lighting", "per vertex", |p| Point {
        lighting: LightingRate::PerVertex,
        ..p
    }),
    ("tessellation", "8 × 4", |p| Point { sectors: 8, ..p }),
    ("tessellation", "16 × 8", |p| Point { sectors: 16, ..p }),
    ("tessellation", "64 × 32", |p| Point { sectors: 64, ..p }),
    ("MSAA", "4×", |p| Point { samples: 4, ..p }),
    ("resolution scale", "0.5", |p| Point { scale: 0.5, ..p }),
    ("resolution scale", "0.75", |p| Point { scale: 0.75, ..p }),
    ("colour target", "rgba16float", |p| Point {
        float_target: true,
        ..p
    }),
    ("light cap", "4", |p| Point { light_cap: 4, ..p }),
    ("light cap", "16", |p| Point { light_cap: 16, ..p }),
    ("light cap", "1024", |p| Point {
        light_cap: 1024,
        ..p
    }),
    ("mipmaps", "off", |p| Point {
        mipmaps: false,
        ..p
    }),
];

/// The quick run's grid: the base, one value of each axis.
pub const QUICK: &[usize] = &[0, 2, 3, 4, 7, 8, 10, 11, 15];

/// A measured point: where it came from and its settings.
#[derive(Clone, Debug, PartialEq)]
pub struct Labelled {
    /// The axis ("light cap"), `preset` for a preset's own point, `base` for the base.
    pub axis: String,
    /// The value ("16", "fast").
    pub value: String,
    /// The settings.
    pub point: Point,
    /// The preset this point is, if any (a preset equal to a grid point is that point).
    pub preset: Option<Preset>,
}

/// The axis of the A/A point: the base measured a second time, interleaved with the rest,
/// so the run shows how far two identical settings' times come apart (its noise).
pub const AGAIN: &str = "A/A";

/// The points to measure: the grid (all of it, or [`QUICK`]), each preset not already
/// in it (`balanced` is the base), and the base once more ([`AGAIN`]).
#[must_use]
pub fn points(quick: bool) -> Vec<Labelled> {
    let mut out: Vec<Labelled> = GRID
        .iter()
        .enumerate()
        .filter(|(i, _)| !quick || QUICK.contains(i))
        .map(|(_, (axis, value, change))| Labelled {
            axis: (*axis).to_owned(),
            value: (*value).to_owned(),
            point: change(Point::BASE),
            preset: None,
        })
        .collect();
    for preset in Preset::ALL {
        let point = Point::of_preset(preset);
        match out.iter_mut().find(|l| l.point == point) {
            Some(l) => l.preset = Some(preset),
            None => out.push(Labelled {
                axis: "preset".to_owned(),
                value: preset.name().to_owned(),
                point,
                preset: Some(preset),
            }),
        }
    }
    out.push(Labelled {
        axis: AGAIN.to_owned(),
        value: "base again".to_owned(),
        point: Point::BASE,
        preset: None,
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_varies_one_axis_at_a_time_and_holds_every_preset() {
        let all = points(false);
        assert_eq!(all[0].point, Point::BASE);
        assert_eq!(
            all[0].preset,
            Some(Preset::Balanced),
            "balanced is the base"
        );
        for p in Preset::ALL {
            assert!(all.iter().any(|l| l.preset == Some(p)), "{p} measured");
        }
        let fields = |p: &Point| {
            [
                p.model != Point::BASE.model,
                p.lighting != Point::BASE.lighting,
                p.sectors != Point::BASE.sectors,
                p.samples != Point::BASE.samples,
                p.scale != Point::BASE.scale,
                p.float_target != Point::BASE.float_target,
                p.light_cap != Point::BASE.light_cap,
                p.mipmaps != Point::BASE.mipmaps,
            ]
            .iter()
            .filter(|&&c| c)
            .count()
        };
        for l in all
            .iter()
            .filter(|l| l.axis != "preset" && l.axis != "base" && l.axis != AGAIN)
        {
            assert_eq!(fields(&l.point), 1, "{l:?} changes one setting");
        }
        let quick = points(true);
        assert!(quick.len() < all.len() && quick.len() >= 8);
    }
}
