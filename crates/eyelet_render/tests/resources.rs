//! GPU resource tests, sharing one device: memory given back after spawn/despawn cycles, a
//! device and targets created elsewhere, bad input as errors.

mod common;

use common::*;
use eyelet_render::{EyeTextures, GpuContext, RenderError, Renderer, RendererSettings};
use eyelet_scene::*;
use eyelet_testkit::scenes as test_scenes;
use glam::Vec3;

/// Held by every test here: they share one device, and the memory test reads wgpu's
/// device-wide counters, which another test's allocations would move.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn one_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner())
}

#[test]
fn spawn_despawn_cycles_give_back_their_gpu_memory() {
    let _serial = one_at_a_time();
    // Meshes with buffers of their own allocate and free them each cycle; in shared
    // buffers a cycle's cube takes a free range of the buffers already there.
    for share_mesh_buffers in [false, true] {
        spawn_despawn_cycles(share_mesh_buffers);
    }
}

fn spawn_despawn_cycles(share_mesh_buffers: bool) {
    let mut s = test_scenes::shading(ShadingModel::Lambert);
    let ctx = ctx();
    let settings = RendererSettings {
        share_mesh_buffers,
        ..RendererSettings::default()
    };
    let mut r = Renderer::new(ctx, settings);
    let eyes = EyeTextures::new(ctx, 16, 16, wgpu::TextureFormat::Rgba8UnormSrgb).unwrap();
    r.render(s.frame(), &s.assets(), eyes.targets()).unwrap();
    let before = r.gpu_bytes();
    let wgpu_before = live_objects(ctx);
    let mut peak = before;
    for i in 0..1000 {
        let tex = s.texture(test_scenes::pattern_texture(4, |_, _| 1.0));
        let mat = s.material(Material {
            base_color_texture: Some(tex),
            ..Material::new(ShadingModel::Lambert, Vec3::ONE)
        });
        let mesh = s.mesh(Mesh::cube(0.2 + (i % 7) as f32 * 0.01));
        let e = s.spawn(mesh, mat, Transform::from_xyz(0.0, 1.6, -2.0));
        s.update();
        let st = r.render(s.frame(), &s.assets(), eyes.targets()).unwrap();
        assert_eq!(st.visible, 3, "cycle {i}");
        peak.buffers = peak.buffers.max(st.gpu_bytes.buffers);
        peak.textures = peak.textures.max(st.gpu_bytes.textures);
        s.world.despawn(e);
        s.world.resource_mut::<Assets<Mesh>>().remove(mesh);
        s.world.resource_mut::<Assets<Material>>().remove(mat);
        s.world.resource_mut::<Assets<Texture>>().remove(tex);
        s.update();
        r.render(s.frame(), &s.assets(), eyes.targets()).unwrap();
    }
    let after = r.gpu_bytes();
    eprintln!(
        "shared mesh buffers {share_mesh_buffers}: GPU bytes before {before:?}, peak {peak:?}, after {after:?}"
    );
    assert!(peak.textures > before.textures, "the cycles allocated");
    if share_mesh_buffers {
        assert_eq!(
            peak.buffers, before.buffers,
            "a cube fits in the shared buffers already there"
        );
    } else {
        assert!(peak.buffers > before.buffers, "the cycles allocated");
    }
    assert_eq!(
        after, before,
        "1,000 spawn/despawn cycles leaked GPU memory (shared mesh buffers {share_mesh_buffers})"
    );
    // wgpu's own count, not the renderer's tally: what the driver still holds. (Its count
    // of textures is not used: wgpu-hal 30 decrements it once more than it increments it
    // for every texture destroyed explicitly, while its texture bytes stay exact.)
    let wgpu_after = live_objects(ctx);
    eprintln!("wgpu's live objects before {wgpu_before:?}, after {wgpu_after:?}");
    assert!(
        wgpu_before.0 > 0,
        "wgpu counts live objects: {wgpu_before:?}"
    );
    assert_eq!(
        wgpu_after, wgpu_before,
        "wgpu's live (buffers, buffer bytes, texture bytes) differ after 1,000 cycles (shared mesh buffers {share_mesh_buffers})"
    );
}

/// wgpu-hal's count of live buffers, their bytes and the textures' bytes, after the device
/// has freed what was dropped.
fn live_objects(ctx: &GpuContext) -> (isize, isize, isize) {
    ctx.device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("poll");
    let hal = ctx.device.get_internal_counters().hal;
    (
        hal.buffers.read(),
        hal.buffer_memory.read(),
        hal.texture_memory.read(),
    )
}

#[test]
fn a_device_created_elsewhere_is_accepted() {
    let _serial = one_at_a_time();
    let c = ctx();
    let wrapped = GpuContext::from_parts(
        c.instance.clone(),
        c.adapter.clone(),
        c.device.clone(),
        c.queue.clone(),
    );
    assert_eq!(wrapped.caps.backend, c.caps.backend);
    let scene = test_scenes::inside_view();
    let mut r = Renderer::new(&wrapped, RendererSettings::default());
    let eyes = EyeTextures::new(&wrapped, 32, 32, wgpu::TextureFormat::Rgba8UnormSrgb).unwrap();
    r.render(scene.frame(), &scene.assets(), eyes.targets())
        .unwrap();
    // Targets handed over by a headset: a texture the renderer did not create.
    let texture = wrapped.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("headset swapchain"),
        size: wgpu::Extent3d {
            width: 24,
            height: 20,
            depth_or_array_layers: 2,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8UnormSrgb,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let targets = eyelet_render::EyeTargets::from_texture(&texture).unwrap();
    r.render(scene.frame(), &scene.assets(), &targets).unwrap();
    let [left, _] = eyelet_render::read_eyes(&wrapped, &texture).unwrap();
    assert_eq!((left.width, left.height), (24, 20));
    assert!(
        left.rgba8.iter().any(|p| p[..3] != [0, 0, 0]),
        "something was drawn"
    );
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let _serial = one_at_a_time();
    let scene = test_scenes::inside_view();
    let c = ctx();
    let mut r = Renderer::new(
        c,
        RendererSettings {
            sample_count: 3,
            ..Default::default()
        },
    );
    let eyes = EyeTextures::new(c, 8, 8, wgpu::TextureFormat::Rgba8UnormSrgb).unwrap();
    assert!(
        r.render(scene.frame(), &scene.assets(), eyes.targets())
            .is_err()
    );
    let mut r = Renderer::new(c, RendererSettings::default());
    let mut frame = scene.frame().clone();
    frame.views.pop();
    assert!(matches!(
        r.render(&frame, &scene.assets(), eyes.targets()),
        Err(RenderError::InvalidFrame(_))
    ));
    assert!(EyeTextures::new(c, 0, 8, wgpu::TextureFormat::Rgba8UnormSrgb).is_err());
}
