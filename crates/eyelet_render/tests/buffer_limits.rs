//! A device whose largest buffer is 64 KiB: a mesh one of whose arrays is larger is left out
//! of the frame, and the rest is drawn. The device is the only one of this test binary: on
//! GL a second device beside another one (as `common::ctx()`'s) left that one drawing black.

use eyelet_render::{EyeTextures, GpuContext, Renderer, RendererSettings};
use eyelet_scene::*;
use eyelet_testkit::scenes::TestScene;
use glam::{DVec3, Vec3};

/// A device with buffers of at most 64 KiB and no optional features (so one pass per eye),
/// of the adapter `GpuContext::headless` would choose: on the backends `WGPU_BACKEND`
/// names, or without it Vulkan, else GL.
fn small_buffers() -> GpuContext {
    let on = |backends| {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        desc.backends = backends;
        let instance = wgpu::Instance::new(desc);
        let adapter = pollster::block_on(instance.request_adapter(&Default::default())).ok()?;
        Some((instance, adapter))
    };
    let (instance, adapter) = match wgpu::Backends::from_env().filter(|b| !b.is_empty()) {
        Some(backends) => on(backends),
        None => on(wgpu::Backends::PRIMARY).or_else(|| on(wgpu::Backends::SECONDARY)),
    }
    .unwrap_or_else(|| {
        panic!(
            "GPU tests need an adapter and none was found on WGPU_BACKEND={:?}",
            std::env::var("WGPU_BACKEND").unwrap_or_default()
        )
    });
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("small buffers"),
        required_features: wgpu::Features::empty(),
        required_limits: wgpu::Limits {
            max_buffer_size: 64 * 1024,
            ..adapter.limits()
        },
        experimental_features: wgpu::ExperimentalFeatures::disabled(),
        memory_hints: wgpu::MemoryHints::Performance,
        trace: wgpu::Trace::Off,
    }))
    .expect("a device with 64 KiB buffers");
    GpuContext::from_parts(instance, adapter, device, queue)
}

#[test]
fn a_mesh_larger_than_the_largest_buffer_is_left_out_and_the_rest_drawn() {
    let ctx = small_buffers();
    let mut s = TestScene::new("a mesh too large");
    let white = s.material(Material::new(ShadingModel::Lambert, Vec3::ONE));
    s.add(
        Mesh::cube(0.3),
        Material::new(ShadingModel::Lambert, Vec3::X),
        Transform::from_xyz(-0.4, 1.6, -2.0),
    );
    // 129 x 65 = 8,385 vertices: 100,620 bytes of positions.
    let sphere = s.mesh(Mesh::uv_sphere(0.3, 128, 64));
    s.spawn(sphere, white, Transform::from_xyz(0.4, 1.6, -2.0));
    s.directional_light(DVec3::new(0.0, -0.5, -1.0), Vec3::ONE, 2.0);
    s.update();
    let mut r = Renderer::new(&ctx, RendererSettings::default());
    let eyes = EyeTextures::new(&ctx, 32, 32, wgpu::TextureFormat::Rgba8UnormSrgb).unwrap();
    for frame in 0..2 {
        let st = r
            .render(s.frame(), &s.assets(), eyes.targets())
            .unwrap_or_else(|e| panic!("frame {frame}: drawn without the sphere, got {e}"));
        assert_eq!(
            (st.visible, st.batches),
            (2, 1),
            "frame {frame}: both gathered, the cube alone drawn: {st:?}"
        );
    }
    let [left, _] = eyelet_render::read_eyes(&ctx, &eyes.texture).unwrap();
    let red = |p: &&[u8; 4]| p[0] > 200 && p[1] < 100;
    assert!(left.rgba8.iter().any(|p| red(&p)), "the red cube was drawn");
    assert!(
        !left.rgba8.iter().any(|p| p[1] > 100),
        "nothing of the white sphere was drawn"
    );
    // A smaller sphere in its place is drawn.
    s.world
        .resource_mut::<Assets<Mesh>>()
        .replace(sphere, Mesh::uv_sphere(0.3, 16, 8))
        .unwrap();
    s.update();
    let st = r.render(s.frame(), &s.assets(), eyes.targets()).unwrap();
    assert_eq!(st.batches, 2, "the edited sphere fits and is drawn: {st:?}");
}
