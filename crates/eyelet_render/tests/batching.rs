//! GPU batching and upload tests, sharing one device: what a frame draws, binds and uploads
//! (instanced batches, change-driven uploads, no pipeline for a new light, culling).

mod common;

use common::*;
use eyelet_render::{EyeTextures, FrameStats, Renderer, RendererSettings};
use eyelet_scene::*;
use eyelet_testkit::scenes::{self as test_scenes, TestScene};
use glam::{DQuat, DVec3, Vec3};

#[test]
fn ten_thousand_cubes_draw_in_one_call_per_pass() {
    let same = [blinn(Vec3::X), blinn(Vec3::Y), blinn(Vec3::Z)];
    let scene = test_scenes::cubes(10_000, &same);
    assert_eq!(scene.frame().items.len(), 10_000, "every cube is in view");
    let (_, stats) = render_srgb(&scene, RendererSettings::default());
    eprintln!("10k cubes, 3 materials of one model: {stats:?}");
    assert_eq!(stats.batches, 1);
    assert_eq!(stats.draw_calls, stats.passes);
    assert_eq!(stats.instances, 10_000);

    let models = [
        Material::new(ShadingModel::Lambert, Vec3::X),
        Material::new(ShadingModel::Phong, Vec3::Y),
        Material::new(ShadingModel::BlinnPhong, Vec3::Z),
    ];
    let scene = test_scenes::cubes(10_000, &models);
    let (_, stats) = render_srgb(&scene, RendererSettings::default());
    eprintln!("10k cubes, 3 shading models: {stats:?}");
    assert_eq!(stats.batches, 3);
    assert_eq!(stats.draw_calls, 3 * stats.passes);
}

#[test]
fn spheres_differing_only_in_shininess_share_a_draw() {
    let mut s = TestScene::new("spheres");
    let mesh = s.mesh(Mesh::uv_sphere(0.3, 16, 8));
    for i in 0..5 {
        let m = s.material(Material {
            ns: 5.0 + 40.0 * i as f32,
            ..blinn(Vec3::splat(0.7))
        });
        s.spawn(
            mesh,
            m,
            Transform::from_xyz(-1.2 + 0.6 * i as f64, 1.6, -3.0),
        );
    }
    s.update();
    let (_, stats) = render_srgb(&s, RendererSettings::default());
    assert_eq!((stats.batches, stats.instances), (1, 5), "{stats:?}");
}

#[test]
fn a_static_scene_uploads_nothing_after_its_first_frame() {
    let mut scene = test_scenes::textured_quad();
    let ctx = ctx();
    let mut r = Renderer::new(ctx, RendererSettings::default());
    let eyes = EyeTextures::new(ctx, 32, 32, wgpu::TextureFormat::Rgba8UnormSrgb).unwrap();
    let first = r
        .render(scene.frame(), &scene.assets(), eyes.targets())
        .unwrap()
        .clone();
    scene.update();
    let second = r
        .render(scene.frame(), &scene.assets(), eyes.targets())
        .unwrap()
        .clone();
    eprintln!(
        "frame 1: {} + {} bytes, frame 2: {} + {}",
        first.bytes_uploaded, first.order_bytes, second.bytes_uploaded, second.order_bytes
    );
    assert!(first.bytes_uploaded > 0 && first.order_bytes > 0);
    assert_eq!(second.bytes_uploaded, 0, "frame 2 uploaded scene data");
    assert_eq!(second.order_bytes, 0, "frame 2 uploaded a draw order");
    assert_eq!(
        (first.frame, second.frame),
        (0, 1),
        "frames are numbered from 0"
    );
    assert!(second.gpu_ms.is_some(), "GPU time via {}", second.gpu_timer);
    if ctx.caps.timestamps {
        assert_eq!(second.gpu_timer, "timestamp");
    }
    let json = serde_json::to_string(&second).unwrap();
    for key in eyelet_render::STATS_KEYS {
        assert!(
            json.contains(&format!("\"{key}\"")),
            "FrameStats JSON lacks {key}: {json}"
        );
    }
}

#[test]
fn moving_the_head_reorders_without_uploading_instances() {
    let mut s = TestScene::new("reorder");
    let mesh = s.mesh(Mesh::cube(0.3));
    let m = s.material(blinn(Vec3::ONE));
    for i in 0..6 {
        s.spawn(
            mesh,
            m,
            Transform::from_xyz(-1.0 + 0.4 * i as f64, 1.6, -2.0 - 0.5 * i as f64),
        );
    }
    s.update();
    let ctx = ctx();
    let mut r = Renderer::new(ctx, RendererSettings::default());
    let eyes = EyeTextures::new(ctx, 32, 32, wgpu::TextureFormat::Rgba8UnormSrgb).unwrap();
    r.render(s.frame(), &s.assets(), eyes.targets()).unwrap();
    // Turn around the row of cubes so the far ones come nearest.
    let fov = Fov::symmetric(1.6, 1.6);
    *s.world.resource_mut::<StereoView>() = StereoView::from_head(
        DVec3::new(3.0, 1.6, -6.0),
        DQuat::from_rotation_y(2.2),
        0.063,
        fov,
    );
    s.update();
    let st = r.render(s.frame(), &s.assets(), eyes.targets()).unwrap();
    assert!(st.visible > 0);
    assert_eq!(st.bytes_uploaded, 0, "{st:?}");
    assert!(st.order_bytes > 0, "the draw order changed: {st:?}");
}

/// Adds a spot light to the Phong shading scene, renders, removes it, renders; returns the
/// stats of the three frames and the renderer.
fn add_and_remove_a_spot_light(settings: RendererSettings) -> ([FrameStats; 3], Renderer) {
    let mut scene = test_scenes::shading(ShadingModel::Phong);
    let ctx = ctx();
    let mut r = Renderer::new(ctx, settings);
    let eyes = EyeTextures::new(ctx, 32, 32, wgpu::TextureFormat::Rgba8UnormSrgb).unwrap();
    let first = r
        .render(scene.frame(), &scene.assets(), eyes.targets())
        .unwrap()
        .clone();
    let spot = scene.spot_light(
        DVec3::new(0.0, 1.6, 0.0),
        DVec3::new(0.0, 1.6, -5.0),
        SpotLight {
            color: Vec3::ONE,
            intensity: 5.0,
            range: None,
            inner_cone_angle: 0.2,
            outer_cone_angle: 0.3,
        },
    );
    scene.update();
    let added = r
        .render(scene.frame(), &scene.assets(), eyes.targets())
        .unwrap()
        .clone();
    scene.world.despawn(spot);
    scene.update();
    let removed = r
        .render(scene.frame(), &scene.assets(), eyes.targets())
        .unwrap()
        .clone();
    assert_eq!(added.lights, first.lights + 1);
    assert_eq!(removed.lights, first.lights);
    ([first, added, removed], r)
}

#[test]
fn adding_or_removing_a_light_builds_no_pipeline() {
    let settings = RendererSettings {
        specialise_lights: false,
        ..RendererSettings::default()
    };
    let ([first, added, removed], r) = add_and_remove_a_spot_light(settings);
    assert!(first.pipelines_created > 0);
    assert_eq!(
        added.pipelines_created, 0,
        "the first spot light built a pipeline"
    );
    assert_eq!(removed.pipelines_created, 0);
    assert_eq!(r.pipeline_count(), first.pipelines as usize);
}

#[test]
fn with_specialised_pipelines_a_new_light_set_builds_its_pipelines_once() {
    let ([first, added, removed], r) = add_and_remove_a_spot_light(RendererSettings::default());
    assert!(first.pipelines_created > 0);
    assert!(
        r.pipeline_keys().iter().all(|k| k.light_set.is_some()),
        "every draw of the shading scene is lit by all its lights: {:?}",
        r.pipeline_keys()
    );
    assert_eq!(
        added.pipelines_created, first.pipelines,
        "the new light set (with the spot light) builds one pipeline per draw key"
    );
    assert_eq!(
        removed.pipelines_created, 0,
        "the light set without the spot light was built already"
    );
    assert_eq!(r.pipeline_count(), 2 * first.pipelines as usize);
}

#[test]
fn entities_behind_the_viewer_are_culled_and_cost_no_draw() {
    let mut s = TestScene::new("behind");
    let mesh = s.mesh(Mesh::cube(0.5));
    let m = s.material(blinn(Vec3::ONE));
    for i in 0..5 {
        s.spawn(mesh, m, Transform::from_xyz(i as f64 - 2.0, 1.6, 3.0));
    }
    s.update();
    let (_, stats) = render_srgb(&s, RendererSettings::default());
    assert_eq!(
        (stats.culled, stats.visible, stats.draw_calls),
        (5, 0, 0),
        "{stats:?}"
    );
    s.spawn(mesh, m, Transform::from_xyz(0.0, 1.6, -3.0));
    s.update();
    let (_, stats) = render_srgb(&s, RendererSettings::default());
    assert_eq!(
        (stats.culled, stats.visible, stats.instances),
        (5, 1, 1),
        "{stats:?}"
    );
    assert_eq!(stats.draw_calls, stats.passes);
}

#[test]
fn a_scene_without_textures_binds_none() {
    let (_, stats) = render_srgb(
        &test_scenes::shading(ShadingModel::BlinnPhong),
        RendererSettings::default(),
    );
    assert_eq!(stats.texture_binds, 0, "{stats:?}");
    let (_, stats) = render_srgb(&test_scenes::textured_quad(), RendererSettings::default());
    assert_eq!(
        stats.texture_binds, stats.passes,
        "one texture, bound once per pass"
    );
}

#[test]
fn the_cpu_time_covers_encoding_in_finish_and_ends_at_the_submit() {
    let scene = test_scenes::cubes(100, &[blinn(Vec3::X)]);
    // The same frame again: drawn, not left in the targets, so that it encodes.
    let drawn = RendererSettings {
        reuse_still_frames: false,
        ..RendererSettings::default()
    };
    let (mut renderer, eyes) =
        render_with(&scene, drawn, SIZE, wgpu::TextureFormat::Rgba8UnormSrgb);
    let start = std::time::Instant::now();
    let stats = renderer
        .render(scene.frame(), &scene.assets(), eyes.targets())
        .expect("render")
        .clone();
    let call_ms = start.elapsed().as_secs_f64() * 1e3;
    let p = stats.cpu_parts;
    let inside = p.batch_ms + p.upload_ms + p.encode_ms;
    assert!(
        p.encode_ms > 0.0 && p.submit_ms > 0.0,
        "expected encoding (finish included) and the submit to take time, got {p:?}"
    );
    assert!(
        inside <= p.render_ms && p.render_ms == stats.cpu_ms,
        "expected batch + upload + encode ({inside} ms) within render_ms ({} ms), which is \
         the renderer's cpu_ms ({} ms)",
        p.render_ms,
        stats.cpu_ms
    );
    assert!(
        stats.cpu_ms + p.submit_ms <= call_ms,
        "cpu_ms {} ms and the submit's {} ms exceed the whole call ({call_ms} ms)",
        stats.cpu_ms,
        p.submit_ms
    );
}
