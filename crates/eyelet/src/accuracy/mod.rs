//! `eyelet accuracy`: renders eyelet_render's [`accuracy_scenes`] (each shading model, a
//! textured quad, vertex colours, many lights, a spot cone's edge, alpha mask, alpha blend,
//! double-sided faces, a trilinear checkerboard floor to the horizon, normal / occlusion /
//! emissive maps) on the GPU and with the f64 reference rasterizer, measures the
//! difference as DESIGN.md says, prints a table and writes `accuracy.md` with the image pairs
//! and amplified difference images, so a user can check a driver.
//!
//! Both renderers consume the same gathered frame, so the difference is the GPU path's error
//! alone (f32 arithmetic, the driver's rasterizer and sampler), not a stored picture's drift.
//! The scenes are seen by the mock headset's eyes, whose asymmetric fields of view are the
//! kind an OpenXR runtime hands over.

mod measure;
mod report;

use std::path::Path;

use eyelet_reference::{EyeImage as ReferenceImage, RenderSettings};
use eyelet_render::{EyeImage, EyeTextures, GpuContext, Renderer, RendererSettings};
use eyelet_scene::StereoView;
use eyelet_testkit::scenes::{TestScene, accuracy_scenes};
use eyelet_xr::MockRig;

pub use eyelet_testkit::mask::MaskReferences;
pub use measure::{MaskProbe, Metrics, abs_diff, amplified_difference, combine, compare_eye};
pub use report::{AccuracyReport, SceneAccuracy};

use crate::Error;

/// How much the difference images amplify `|gpu − reference|`.
pub const DIFF_GAIN: u32 = 32;

/// Renders every accuracy scene at `size × size` pixels per eye on `gpu` and with the
/// reference, writes the images and `accuracy.md` into `out_dir` (created if missing), and
/// returns the measurements. [`AccuracyReport::table`] is what `eyelet accuracy` prints.
///
/// A scene where no pixel could be compared (none covered, or every covered pixel next to
/// a coverage edge, as at a tiny `size`) has no error to report, and its PSNR would read as
/// a perfect match: the run fails with [`Error::NothingCompared`] naming it, after writing
/// `accuracy.md` so the images can be looked at.
pub fn run(gpu: &GpuContext, size: u32, out_dir: &Path) -> Result<AccuracyReport, Error> {
    std::fs::create_dir_all(out_dir).map_err(|source| Error::Io {
        path: out_dir.to_path_buf(),
        source,
    })?;
    let mut rows = Vec::new();
    for scene in accuracy_scenes() {
        rows.push(measure_scene(gpu, scene, size, out_dir)?);
    }
    let report = AccuracyReport {
        adapter: gpu.caps.adapter_name.clone(),
        backend: gpu.backend_name(),
        size,
        rows,
    };
    report.write_markdown(out_dir)?;
    let uncompared: Vec<String> = (report.rows.iter())
        .filter(|r| r.metrics.compared == 0)
        .map(|r| r.scene.clone())
        .collect();
    if !uncompared.is_empty() {
        return Err(Error::NothingCompared {
            scenes: uncompared,
            size,
        });
    }
    Ok(report)
}

/// A scene's name as a file name: lower case, runs of other characters as one `_`.
#[must_use]
pub fn file_stem(name: &str) -> String {
    let mut out = String::new();
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    out.trim_matches('_').to_string()
}

fn reference_settings(size: u32) -> RenderSettings {
    let mut settings = RenderSettings::new(size, size);
    settings.clear_color = RendererSettings::default().clear_color;
    settings
}

fn reference(scene: &TestScene, size: u32) -> Result<[ReferenceImage; 2], Error> {
    let assets =
        eyelet_reference::SceneAssets::from_world(&scene.world).ok_or(Error::MissingScene)?;
    Ok(eyelet_reference::render(
        scene.frame(),
        &assets,
        &reference_settings(size),
    )?)
}

fn gpu_render(gpu: &GpuContext, scene: &TestScene, size: u32) -> Result<[EyeImage; 2], Error> {
    let eyes = EyeTextures::new(gpu, size, size, wgpu::TextureFormat::Rgba8UnormSrgb)?;
    let mut renderer = Renderer::new(gpu, RendererSettings::default());
    renderer.render(scene.frame(), &scene.assets(), eyes.targets())?;
    Ok(eyelet_render::read_eyes(gpu, &eyes.texture)?)
}

fn measure_scene(
    gpu: &GpuContext,
    mut scene: TestScene,
    size: u32,
    out_dir: &Path,
) -> Result<SceneAccuracy, Error> {
    scene
        .world
        .insert_resource::<StereoView>(MockRig::default().view_at(0.0));
    scene.update();
    let gpu_eyes = gpu_render(gpu, &scene, size)?;
    let ref_eyes = reference(&scene, size)?;
    let stem = file_stem(&scene.name);
    let mut metrics = combine(&[
        compare_eye(&gpu_eyes[0], &ref_eyes[0]),
        compare_eye(&gpu_eyes[1], &ref_eyes[1]),
    ]);
    let probe = MaskReferences::render(&mut scene, &reference_settings(size))?;
    for (eye, name) in ["left", "right"].into_iter().enumerate() {
        if let Some(p) = &probe {
            let d = p.judge(eye, &ref_eyes[eye], &gpu_eyes[eye].rgba8);
            metrics.mask_decided += d.decided;
            metrics.mask_disagreements += d.disagreements;
        }
        let files = report::ImageFiles::new(&stem, name);
        let diff = amplified_difference(&gpu_eyes[eye].rgba8, &ref_eyes[eye].srgb8, DIFF_GAIN);
        let (w, h) = (ref_eyes[eye].width, ref_eyes[eye].height);
        report::write_png(&out_dir.join(&files.gpu), &gpu_eyes[eye].rgba8, w, h)?;
        report::write_png(&out_dir.join(&files.reference), &ref_eyes[eye].srgb8, w, h)?;
        report::write_png(&out_dir.join(&files.diff), &diff, w, h)?;
    }
    Ok(SceneAccuracy {
        scene: scene.name,
        file_stem: stem,
        backend: gpu.backend_name(),
        has_mask: probe.is_some(),
        metrics,
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn scene_names_become_file_stems() {
        assert_eq!(super::file_stem("shading BlinnPhong"), "shading_blinnphong");
        assert_eq!(super::file_stem("40 lights"), "40_lights");
        assert_eq!(super::file_stem(" a--b "), "a_b");
    }
}
