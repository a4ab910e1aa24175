//! GPU tests on whichever backend `WGPU_BACKEND` selects (`vulkan`: lavapipe, `gl`: llvmpipe
//! through EGL), all sharing one device. Without an adapter every test fails with the reason.

mod common;

use common::*;
use eyelet_render::compare::{Thresholds, max_difference};
use eyelet_render::test_scenes::{self, TestScene};
use eyelet_render::{EyeTextures, GpuContext, RenderError, Renderer, RendererSettings, StereoMode};
use eyelet_scene::*;
use glam::{DQuat, DVec3, Vec3};

fn two_pass() -> RendererSettings {
    RendererSettings {
        stereo: StereoMode::TwoPass,
        ..Default::default()
    }
}

fn is_gl() -> bool {
    ctx().caps.backend == wgpu::Backend::Gl
}

#[test]
fn the_adapter_reports_what_it_can_do() {
    let caps = &ctx().caps;
    eprintln!("adapter: {caps:?}");
    if is_gl() {
        assert!(
            !caps.multiview_feature,
            "wgpu 30's GL backend has no usable multiview"
        );
        assert!(!caps.multiview);
    }
    if caps.multiview_feature && !caps.multiview {
        assert!(
            caps.multiview_broken.is_some(),
            "a refused multiview says why"
        );
    }
}

#[test]
fn no_adapter_is_a_typed_error_that_names_the_fix() {
    let err = GpuContext::headless_on(wgpu::Backends::METAL).expect_err("no Metal on Linux");
    assert!(matches!(err, RenderError::NoAdapter { .. }), "{err:?}");
    let msg = err.to_string();
    assert!(msg.contains("apt-get install mesa-vulkan-drivers"), "{msg}");
}

#[test]
fn gpu_matches_the_reference() {
    let mut failures = Vec::new();
    for scene in test_scenes::accuracy_scenes() {
        let (gpu, stats) = render_srgb(&scene, RendererSettings::default());
        let reference = reference(&scene, SIZE);
        for eye in 0..2 {
            let c = compare_eye(&gpu[eye], &reference[eye]);
            eprintln!(
                "[{}] {} eye {eye}: {c} (draw calls {}, batches {})",
                stats.backend, scene.name, stats.draw_calls, stats.batches
            );
            if let Err(e) = c.check(&Thresholds::default()) {
                failures.push(format!("{} eye {eye}: {e}", scene.name));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "GPU differs from the reference:\n{}",
        failures.join("\n")
    );
}

/// On lavapipe (Mesa 22, Vulkan) a 4x MSAA pass resolved into layer 1 of a 2-layer target through a one-layer view leaves the layer unwritten (and
/// draws one-layer MSAA textures with faces missing); its multiview MSAA path is right.
fn lavapipe() -> bool {
    let caps = &ctx().caps;
    caps.backend == wgpu::Backend::Vulkan && caps.adapter_name.contains("llvmpipe")
}

#[test]
fn msaa_matches_the_reference_away_from_edges() {
    let mut checked = 0;
    let two = test_scenes::shading(ShadingModel::BlinnPhong);
    // Forced multiview only on a scene that needs no clipping (see `multiview_and_two_pass_agree`);
    // its objects are small, so fewer of its pixels are away from edges.
    let inside = test_scenes::inside_view();
    let mut runs = vec![(&two, StereoMode::TwoPass, Thresholds::default())];
    if ctx().caps.multiview_feature && ctx().caps.multisample_array {
        let relaxed = Thresholds {
            min_share: 0.4,
            ..Thresholds::default()
        };
        runs.push((&inside, StereoMode::ForceMultiview, relaxed));
    }
    for (scene, stereo, limits) in runs {
        let reference = reference(scene, SIZE);
        let settings = RendererSettings {
            sample_count: 4,
            stereo,
            ..Default::default()
        };
        let (gpu, stats) = render_srgb(scene, settings);
        assert_eq!(stats.multiview, stereo == StereoMode::ForceMultiview);
        for eye in 0..2 {
            let c = compare_eye(&gpu[eye], &reference[eye]);
            eprintln!(
                "[{}] 4x MSAA {stereo:?} {} eye {eye}: {c}",
                stats.backend, scene.name
            );
            match c.check(&limits) {
                Ok(()) => checked += 1,
                Err(e) if stereo == StereoMode::TwoPass && eye == 1 && lavapipe() => {
                    eprintln!(
                        "KNOWN ISSUE (lavapipe on Vulkan): a 4x MSAA pass resolved into layer 1 through a one-layer view leaves that layer unwritten: {e}"
                    );
                }
                Err(e) => panic!("MSAA {stereo:?} eye {eye}: {e}"),
            }
        }
    }
    assert!(
        checked >= 2,
        "MSAA matched the reference on only {checked} eye images"
    );
}

#[test]
fn multiview_and_two_pass_agree() {
    let caps = &ctx().caps;
    let mut scenes = test_scenes::accuracy_scenes();
    scenes.push(test_scenes::inside_view());
    for scene in &scenes {
        let (a, sa) = render_srgb(scene, RendererSettings::default());
        let (b, sb) = render_srgb(scene, two_pass());
        assert!(
            !sb.multiview && sb.passes == 2,
            "{}: forced two passes",
            scene.name
        );
        assert_eq!(
            sa.multiview, caps.multiview,
            "{}: Auto uses multiview where it works",
            scene.name
        );
        if !caps.multiview {
            assert_eq!(
                sa.passes, 2,
                "{}: the one-pass-per-eye fallback ran",
                scene.name
            );
        } else {
            assert_eq!(sa.passes, 1);
        }
        for eye in 0..2 {
            let d = max_difference(&a[eye].rgba8, &b[eye].rgba8);
            assert!(
                d <= 1,
                "{} eye {eye}: Auto and two-pass differ by {d}/255",
                scene.name
            );
        }
    }
    // Where the feature exists but the driver failed the probe (Mesa 22's lavapipe), the
    // multiview path still runs when forced, and agrees where no triangle needs clipping.
    if caps.multiview_feature {
        let scene = test_scenes::inside_view();
        let force = RendererSettings {
            stereo: StereoMode::ForceMultiview,
            ..Default::default()
        };
        let (a, sa) = render_srgb(&scene, force);
        let (b, _) = render_srgb(&scene, two_pass());
        assert!(sa.multiview && sa.passes == 1, "forced multiview: {sa:?}");
        for eye in 0..2 {
            let d = max_difference(&a[eye].rgba8, &b[eye].rgba8);
            eprintln!("multiview vs two-pass, eye {eye}: max difference {d}/255");
            assert!(
                d <= 1,
                "eye {eye}: multiview and two-pass differ by {d}/255"
            );
        }
    } else {
        assert!(
            is_gl() || !caps.multiview,
            "no multiview feature, no multiview"
        );
    }
}

fn blinn(kd: Vec3) -> Material {
    Material::new(ShadingModel::BlinnPhong, kd)
}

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
    assert_eq!(second.frame, 2);
    assert!(second.gpu_ms.is_some(), "GPU time via {}", second.gpu_timer);
    if ctx.caps.timestamps {
        assert_eq!(second.gpu_timer, "timestamp");
    }
    let json = serde_json::to_string(&second).unwrap();
    for key in [
        "frame",
        "backend",
        "multiview",
        "draw_calls",
        "batches",
        "instances",
        "visible",
        "culled",
        "pipelines",
        "pipelines_created",
        "bytes_uploaded",
        "order_bytes",
        "lights",
        "cpu_ms",
        "gpu_ms",
        "gpu_timer",
    ] {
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

#[test]
fn adding_or_removing_a_light_builds_no_pipeline() {
    let mut scene = test_scenes::shading(ShadingModel::Phong);
    let ctx = ctx();
    let mut r = Renderer::new(ctx, RendererSettings::default());
    let eyes = EyeTextures::new(ctx, 32, 32, wgpu::TextureFormat::Rgba8UnormSrgb).unwrap();
    let first = r
        .render(scene.frame(), &scene.assets(), eyes.targets())
        .unwrap()
        .clone();
    assert!(first.pipelines_created > 0);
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
    assert_eq!(added.lights, first.lights + 1);
    assert_eq!(
        added.pipelines_created, 0,
        "the first spot light built a pipeline"
    );
    scene.world.despawn(spot);
    scene.update();
    let removed = r
        .render(scene.frame(), &scene.assets(), eyes.targets())
        .unwrap()
        .clone();
    assert_eq!(removed.lights, first.lights);
    assert_eq!(removed.pipelines_created, 0);
    assert_eq!(r.pipeline_count(), first.pipelines as usize);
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
fn no_nan_or_inf_in_a_float_render_of_any_test_scene() {
    let mut scenes = test_scenes::accuracy_scenes();
    scenes.push(test_scenes::edge_cases());
    scenes.push(test_scenes::inside_view());
    for scene in &scenes {
        let eyes = render_f16(scene);
        for (eye, img) in eyes.iter().enumerate() {
            assert_eq!(
                img.non_finite(),
                0,
                "{} eye {eye}: NaN or Inf in the float target",
                scene.name
            );
            assert!(
                img.rgba.iter().flatten().all(|c| (0.0..=1.0).contains(c)),
                "{} eye {eye}: outside [0, 1]",
                scene.name
            );
        }
    }
}

#[test]
fn spawn_despawn_cycles_give_back_their_gpu_memory() {
    let mut s = test_scenes::shading(ShadingModel::Lambert);
    let ctx = ctx();
    let mut r = Renderer::new(ctx, RendererSettings::default());
    let eyes = EyeTextures::new(ctx, 16, 16, wgpu::TextureFormat::Rgba8UnormSrgb).unwrap();
    r.render(s.frame(), &s.assets(), eyes.targets()).unwrap();
    let before = r.gpu_bytes();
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
    eprintln!("GPU bytes before {before:?}, peak {peak:?}, after {after:?}");
    assert!(
        peak.textures > before.textures && peak.buffers > before.buffers,
        "the cycles allocated"
    );
    assert_eq!(
        after, before,
        "1,000 spawn/despawn cycles leaked GPU memory"
    );
}

#[test]
fn a_device_created_elsewhere_is_accepted() {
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
