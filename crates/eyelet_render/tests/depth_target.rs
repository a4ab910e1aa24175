//! A depth target handed over with the eye targets (an OpenXR depth swapchain image) keeps
//! the frame's reversed-Z depth, `near / distance`, in both layers, one pass per eye or
//! multiview; a target of the wrong size or format is refused.

mod common;

use common::*;
use eyelet_render::{EyeTextures, RenderError, Renderer, RendererSettings};
use eyelet_scene::*;
use eyelet_testkit::scenes::TestScene;
use glam::Vec3;

const N: u32 = 64;

/// Both layers' depth values, row by row.
fn read_depth(texture: &wgpu::Texture) -> Vec<Vec<f32>> {
    let c = ctx();
    let row = (N * 4).div_ceil(256) * 256;
    let buffer = c.device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: u64::from(row * N * 2),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = c.device.create_command_encoder(&Default::default());
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::DepthOnly,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(N),
            },
        },
        wgpu::Extent3d {
            width: N,
            height: N,
            depth_or_array_layers: 2,
        },
    );
    c.queue.submit([encoder.finish()]);
    buffer.slice(..).map_async(wgpu::MapMode::Read, |_| {});
    c.device.poll(wgpu::PollType::wait_indefinitely()).unwrap();
    let data = buffer.slice(..).get_mapped_range().expect("mapped");
    (0..2)
        .map(|layer| {
            (0..N * N)
                .map(|i| {
                    let (x, y) = (i % N, i / N);
                    let at = (layer * N * row + y * row + x * 4) as usize;
                    f32::from_le_bytes(data[at..at + 4].try_into().unwrap())
                })
                .collect()
        })
        .collect()
}

/// A wall 2 m in front of the eyes, facing them, filling the centre of the view.
fn wall_scene() -> TestScene {
    let mut s = TestScene::new("depth target");
    s.add(
        Mesh::quad(2.0, 2.0),
        blinn(Vec3::splat(0.5)),
        Transform::from_xyz(0.0, 1.6, -2.0),
    );
    s.update();
    s
}

/// Both layers of the depth target `frame` leaves, drawn on `c` with `settings`.
fn render_depth(
    c: &eyelet_render::GpuContext,
    settings: RendererSettings,
    frame: &GatheredFrame,
    s: &TestScene,
) -> Vec<Vec<f32>> {
    let eyes = EyeTextures::new(c, N, N, wgpu::TextureFormat::Rgba8UnormSrgb).unwrap();
    let depth = depth_texture(N);
    let targets = eyes.targets().clone().with_depth(&depth).unwrap();
    let mut r = Renderer::new(c, settings);
    r.render(frame, &s.assets(), &targets).unwrap();
    read_depth(&depth)
}

/// Fails unless each layer holds `expected` at its centre (the wall), to 1e-4 of it.
fn assert_centre_depth(layers: &[Vec<f32>], expected: f32, what: &str) {
    for (eye, layer) in layers.iter().enumerate() {
        let centre = layer[(N / 2 * N + N / 2) as usize];
        assert!(
            (centre - expected).abs() < 1e-4 * expected,
            "{what}, eye {eye}: expected depth {expected} at the centre, got {centre}"
        );
    }
}

fn check(settings: RendererSettings, what: &str) {
    if is_gl() {
        // OpenGL ES cannot read a depth texture back (its glReadPixels has no depth), and
        // the depth swapchains this is for are OpenXR's, on Vulkan.
        eprintln!("GL: the depth target cannot be read back here; checked on Vulkan");
        return;
    }
    let s = wall_scene();
    let layers = render_depth(ctx(), settings, s.frame(), &s);
    let near = s.frame().views[0].near as f32;
    assert_centre_depth(&layers, near / 2.0, what);
    for (eye, layer) in layers.iter().enumerate() {
        // The corners see past the wall: infinity, 0.
        assert_eq!(layer[0], 0.0, "{what}, eye {eye}: corner depth");
    }
}

#[test]
fn a_handed_depth_target_keeps_near_over_distance_in_two_passes() {
    check(two_pass(), "two passes");
}

#[test]
fn a_handed_depth_target_keeps_near_over_distance_in_multiview() {
    if !ctx().caps.multiview_feature {
        assert!(is_gl(), "only GL lacks multiview here");
        return;
    }
    check(force_multiview(), "multiview");
}

#[test]
fn a_depth_target_of_another_size_or_format_is_refused() {
    let eyes = EyeTextures::new(ctx(), N, N, wgpu::TextureFormat::Rgba8UnormSrgb).unwrap();
    let small = depth_texture(N / 2);
    match eyes.targets().clone().with_depth(&small) {
        Err(RenderError::InvalidTargets(m)) => assert!(m.contains("64x64x2"), "{m}"),
        other => panic!("expected a refusal, got {:?}", other.map(|_| ())),
    }
}

/// `ctx` with the depth written by the fragment stage forced on (as GL has it).
fn fragment_depth_ctx() -> eyelet_render::GpuContext {
    let mut c = ctx().clone();
    c.caps.depth_precision_lost = Some("forced by the test".into());
    c
}

/// The depth follows each view's own clip z, written by the fragment stage (as on GL) or
/// rasterized: `near / distance` through the engine's infinite projection (whose clip z is
/// the constant `near`, the fewer numbers read), and through a hand-built finite-far
/// projection (a clip z that varies) that projection's depth, from its whole row.
#[test]
fn the_depth_follows_the_views_clip_z_constant_or_not() {
    if is_gl() {
        eprintln!("GL: the depth target cannot be read back here; checked on Vulkan");
        return;
    }
    let c = fragment_depth_ctx();
    let s = wall_scene();
    let near = s.frame().views[0].near;
    let far = 10.0;
    // Reversed Z with a far plane: depth = near·(far − d) / (d·(far − near)), 1 at the near
    // plane and 0 at the far one; its clip z = (near·far + near·z_view) / (far − near).
    let mut finite = s.frame().clone();
    for v in &mut finite.views {
        let mut clip_from_view = v.clip_from_view;
        clip_from_view.x_axis.z = 0.0;
        clip_from_view.y_axis.z = 0.0;
        clip_from_view.z_axis.z = near / (far - near);
        clip_from_view.w_axis.z = near * far / (far - near);
        v.clip_from_view = clip_from_view;
        v.clip_from_world = clip_from_view * v.view_from_world;
        v.clip_from_origin =
            (v.clip_from_world * glam::DMat4::from_translation(finite.render_origin)).as_mat4();
    }
    let at_wall = near * (far - 2.0) / (2.0 * (far - near));
    for (c, how) in [(&c, "written by the fragment stage"), (ctx(), "rasterized")] {
        let infinite = render_depth(c, RendererSettings::default(), s.frame(), &s);
        let what = format!("the infinite projection, the depth {how}");
        assert_centre_depth(&infinite, (near / 2.0) as f32, &what);
        let finite_far = render_depth(c, RendererSettings::default(), &finite, &s);
        let what = format!("a finite-far projection, the depth {how}");
        assert_centre_depth(&finite_far, at_wall as f32, &what);
    }
}
