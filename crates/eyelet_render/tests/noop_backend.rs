//! wgpu's noop backend (`GpuContext::headless_on(Backends::NOOP)`, `WGPU_BACKEND=noop`): the
//! renderer records, validates and uploads a frame there as on a GPU, so the CPU's share of
//! a frame can be measured with no driver and no software rasterizer on the cores; images
//! are refused, since no pass runs.

mod common;

use common::*;
use eyelet_render::{EyeTextures, GpuContext, RenderError, Renderer, RendererSettings, read_eyes};
use eyelet_testkit::scenes::{TestScene, cubes, textured_quad};
use glam::Vec3;

fn noop() -> GpuContext {
    GpuContext::headless_on(wgpu::Backends::NOOP)
        .unwrap_or_else(|e| panic!("wgpu's noop backend is built in and needs no driver: {e}"))
}

/// Two frames of `scene` on `ctx` with one renderer: the stats of each.
fn two_frames(
    ctx: &GpuContext,
    scene: &TestScene,
    settings: RendererSettings,
) -> [eyelet_render::FrameStats; 2] {
    let mut renderer = Renderer::new(ctx, settings);
    let eyes = EyeTextures::new(ctx, 64, 64, wgpu::TextureFormat::Rgba8UnormSrgb).expect("eyes");
    [0, 1].map(|_| {
        renderer
            .render(scene.frame(), &scene.assets(), eyes.targets())
            .unwrap_or_else(|e| panic!("[{}] {}: {e}", ctx.backend_name(), scene.name))
            .clone()
    })
}

#[test]
fn the_noop_backend_records_the_same_draws_and_uploads_as_the_gpu_one() {
    let noop = noop();
    assert!(noop.draws_nothing() && !ctx().draws_nothing());
    assert_eq!(noop.backend_name(), "noop");
    assert!(
        !noop.caps.multiview && noop.caps.depth_precision_lost.is_none(),
        "the noop frame is set up as lavapipe's: a pass per eye, the rasterized depth; got {:?}",
        noop.caps
    );
    // Its adapter reports no format features: the context answers with WebGPU's guaranteed
    // ones, so a frame is checked as on any GPU.
    let srgb = noop.texture_format_features(wgpu::TextureFormat::Rgba8UnormSrgb);
    assert!(
        srgb.allowed_usages
            .contains(wgpu::TextureUsages::RENDER_ATTACHMENT)
            && srgb.flags.sample_count_supported(4),
        "expected sRGB8 to be renderable with 4 samples on noop, got {srgb:?}"
    );
    let materials = [blinn(Vec3::new(0.8, 0.3, 0.2))];
    for scene in [cubes(200, &materials), textured_quad()] {
        for samples in [1, 4] {
            let settings = RendererSettings {
                sample_count: samples,
                ..two_pass()
            };
            let on_noop = two_frames(&noop, &scene, settings);
            let on_gpu = two_frames(ctx(), &scene, settings);
            for (frame, (n, g)) in on_noop.iter().zip(&on_gpu).enumerate() {
                let what = |s: &eyelet_render::FrameStats| {
                    (
                        s.passes,
                        s.draw_calls,
                        s.batches,
                        s.instances,
                        s.visible,
                        s.bytes_uploaded,
                    )
                };
                assert_eq!(
                    what(n),
                    what(g),
                    "{}, {samples}× MSAA, frame {frame}: expected the noop frame's passes, \
                     draws, batches, instances, visible items and bytes uploaded to be the \
                     {} frame's",
                    scene.name,
                    g.backend
                );
            }
            assert_eq!(
                on_noop[1].bytes_uploaded, 0,
                "{}: a still scene's second frame uploads nothing on noop too",
                scene.name
            );
        }
    }
}

#[test]
fn the_noop_backend_refuses_to_read_pixels_it_never_drew() {
    let noop = noop();
    let scene = textured_quad();
    let mut renderer = Renderer::new(&noop, RendererSettings::default());
    let eyes = EyeTextures::new(&noop, 32, 32, wgpu::TextureFormat::Rgba8UnormSrgb).expect("eyes");
    renderer
        .render(scene.frame(), &scene.assets(), eyes.targets())
        .expect("a frame records on noop");
    match read_eyes(&noop, &eyes.texture) {
        Err(RenderError::Readback(why)) => assert!(
            why.contains("noop backend draws nothing"),
            "the refusal should say why: {why}"
        ),
        other => panic!(
            "expected a Readback error naming the noop backend, got {:?}",
            other.map(|_| "two images")
        ),
    }
}
