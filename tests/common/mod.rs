//! What the example tests share: the last frame a headless run wrote, compared with the f64
//! reference, and scanned for NaN in a float target.
#![allow(dead_code)]

use eyelet::prelude::*;
use eyelet::render::{EyeTextures, GpuContext, Renderer, RendererSettings, read_eyes_f32};
use eyelet_testkit::compare::{Comparison, Thresholds, compare_with_reference};

/// One device per test binary.
pub fn gpu() -> &'static GpuContext {
    static GPU: std::sync::OnceLock<GpuContext> = std::sync::OnceLock::new();
    GPU.get_or_init(|| {
        GpuContext::headless().unwrap_or_else(|e| panic!("these tests need a GPU adapter: {e}"))
    })
}

/// The eye images of frame `n` a headless run wrote into `dir`.
pub fn written(dir: &std::path::Path, n: u64) -> [Vec<[u8; 4]>; 2] {
    ["left", "right"].map(|eye| {
        let path = dir.join(format!("frame_{n:04}_{eye}.png"));
        image::open(&path)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
            .to_rgba8()
            .pixels()
            .map(|p| p.0)
            .collect()
    })
}

/// Compares `images` (both eyes, `size × size`) with the reference's rendering of the frame
/// `app` last gathered, cleared as the app clears; panics naming the eye and the misses below `bar`.
pub fn check_against_reference(
    app: &App,
    images: &[Vec<[u8; 4]>; 2],
    size: u32,
    bar: &Thresholds,
) -> [Comparison; 2] {
    check(app, images, size, bar, true)
}

/// [`check_against_reference`] leaving out only pixels next to another draw item, not next
/// to another triangle of the same item: for finely tessellated smooth meshes seen small,
/// where nearly every pixel touches a triangle edge and the shading is continuous across it.
pub fn check_against_reference_by_item(
    app: &App,
    images: &[Vec<[u8; 4]>; 2],
    size: u32,
    bar: &Thresholds,
) -> [Comparison; 2] {
    check(app, images, size, bar, false)
}

fn check(
    app: &App,
    images: &[Vec<[u8; 4]>; 2],
    size: u32,
    bar: &Thresholds,
    by_triangle: bool,
) -> [Comparison; 2] {
    let world = app.world();
    let frame = world.resource::<GatheredFrame>();
    let assets = SceneAssets::from_world(world).expect("scene stores");
    let mut settings = eyelet::reference::RenderSettings::new(size, size);
    settings.clear_color = app.renderer_settings().clear_color;
    let reference = eyelet::reference::render(frame, &assets, &settings).expect("reference");
    [0, 1].map(|e| {
        let c = compare_with_reference(&images[e], &reference[e], by_triangle);
        c.check(bar)
            .unwrap_or_else(|m| panic!("eye {e} against the reference: {m}"));
        c
    })
}

/// Renders the frame `app` last gathered into an `Rgba16Float` target and asserts no
/// pixel is NaN or infinite.
pub fn assert_finite(app: &App, size: u32) {
    let gpu = gpu();
    let world = app.world();
    let frame = world.resource::<GatheredFrame>();
    let assets = SceneAssets::from_world(world).expect("scene stores");
    let float = EyeTextures::new(gpu, size, size, wgpu::TextureFormat::Rgba16Float).unwrap();
    Renderer::new(gpu, RendererSettings::default())
        .render(frame, &assets, float.targets())
        .unwrap();
    for (e, img) in read_eyes_f32(gpu, &float.texture)
        .unwrap()
        .iter()
        .enumerate()
    {
        assert_eq!(img.non_finite(), 0, "eye {e}: NaN or infinite pixels");
    }
}
