//! GPU accuracy tests on whichever backend `WGPU_BACKEND` selects (`vulkan`: lavapipe, `gl`:
//! llvmpipe through EGL), all sharing one device: the adapter's capabilities, the GPU against
//! the f64 reference (1× and 4× MSAA, and a light in the plane of shiny quads), multiview
//! against two passes, no NaN in a float target.
//! Without an adapter every test fails with the reason.

mod common;

use common::*;
use eyelet_render::{EyeTextures, GpuContext, RenderError, Renderer, RendererSettings, StereoMode};
use eyelet_scene::*;
use eyelet_testkit::compare::{Thresholds, max_difference};
use eyelet_testkit::mask::{MaskDecisions, MaskReferences};
use eyelet_testkit::scenes as test_scenes;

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
    for mut scene in test_scenes::accuracy_scenes() {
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
        // Mask decisions on the masked items' whole footprint, cut-out contour included.
        let settings = reference_settings(SIZE);
        let probe = MaskReferences::render(&mut scene, &settings).expect("mask references");
        if let Some(p) = probe {
            let d = (0..2)
                .map(|eye| p.judge(eye, &reference[eye], &gpu[eye].rgba8))
                .fold(MaskDecisions::default(), MaskDecisions::plus);
            eprintln!("[{}] {}: mask decisions {d:?}", stats.backend, scene.name);
            if d.decided == 0 || d.share() > 0.001 {
                failures.push(format!(
                    "{}: {} of {} mask decisions differ (at most 0.1%, and some judged)",
                    scene.name, d.disagreements, d.decided
                ));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "GPU differs from the reference:\n{}",
        failures.join("\n")
    );
}

/// The largest error the grazing-specular scene may show, 1/255 steps: 1 on lavapipe and
/// llvmpipe; with the notes' hard gate on `N·L > 0` it was 128 (and 37 dB).
const GRAZING_MAX_ERROR: u8 = 4;

#[test]
fn light_in_the_plane_of_shiny_quads_gives_no_speckle() {
    let scene = test_scenes::grazing_specular();
    let (gpu, stats) = render_srgb(&scene, RendererSettings::default());
    let reference = reference(&scene, SIZE);
    let mut failures = Vec::new();
    for eye in 0..2 {
        let c = compare_eye(&gpu[eye], &reference[eye]);
        eprintln!("[{}] {} eye {eye}: {c}", stats.backend, scene.name);
        if let Err(e) = c.check(&Thresholds::default()) {
            failures.push(format!("eye {eye}: {e}"));
        }
        if c.max_error() > GRAZING_MAX_ERROR {
            failures.push(format!(
                "eye {eye}: expected a largest error of at most {GRAZING_MAX_ERROR}/255, got \
                 {}/255 at {:?}",
                c.max_error(),
                c.max_at
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "grazing light speckles against the reference:\n{}",
        failures.join("\n")
    );
}

#[test]
fn msaa_matches_the_reference_away_from_edges() {
    let caps = &ctx().caps;
    eprintln!(
        "layer resolve: {}",
        caps.layer_resolve_broken
            .as_deref()
            .unwrap_or("the pass's resolve attachment")
    );
    let two = test_scenes::shading(ShadingModel::BlinnPhong);
    // Forced multiview only on a scene that needs no clipping (see `multiview_and_two_pass_agree`);
    // its objects are small, so fewer of its pixels are away from edges.
    let inside = test_scenes::inside_view();
    let mut runs = vec![(&two, StereoMode::TwoPass, Thresholds::default())];
    if caps.multiview_feature && caps.multisample_array {
        let relaxed = Thresholds {
            min_share: 0.4,
            ..Thresholds::default()
        };
        runs.push((&inside, StereoMode::ForceMultiview, relaxed));
    }
    let mut failures = Vec::new();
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
            if let Err(e) = c.check(&limits) {
                failures.push(format!("MSAA {stereo:?} {} eye {eye}: {e}", scene.name));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn msaa_with_one_multisampled_texture_per_eye_matches_the_reference() {
    // The attachments of a device without `MULTISAMPLE_ARRAY`, on this device.
    let mut c = ctx().clone();
    c.caps.multisample_array = false;
    let scene = test_scenes::shading(ShadingModel::BlinnPhong);
    let reference = reference(&scene, SIZE);
    let mut r = Renderer::new(
        &c,
        RendererSettings {
            sample_count: 4,
            ..two_pass()
        },
    );
    let eyes = EyeTextures::new(&c, SIZE, SIZE, wgpu::TextureFormat::Rgba8UnormSrgb).unwrap();
    r.render(scene.frame(), &scene.assets(), eyes.targets())
        .unwrap();
    let gpu = eyelet_render::read_eyes(&c, &eyes.texture).unwrap();
    for eye in 0..2 {
        let cmp = compare_eye(&gpu[eye], &reference[eye]);
        eprintln!("4x MSAA, a texture per eye, eye {eye}: {cmp}");
        cmp.check(&Thresholds::default())
            .unwrap_or_else(|e| panic!("eye {eye}: {e}"));
    }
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
        let (a, sa) = render_srgb(&scene, force_multiview());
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
fn forced_multiview_on_a_clipping_scene_matches_two_passes_or_shows_the_known_fault() {
    // The Blinn-Phong scene's wall reaches past both eyes' frusta, so its triangles are
    // clipped: what Mesa 22's lavapipe gets wrong in a multiview pass (clipped triangles of
    // view 1 land in layer 0). Forced on, multiview must match two passes on a driver that
    // passes the probe, and show exactly that fault on one that fails it.
    let caps = &ctx().caps;
    if !caps.multiview_feature {
        assert!(
            is_gl(),
            "only the GL backend lacks multiview here: {caps:?}"
        );
        let (_, st) = render_srgb(
            &test_scenes::shading(ShadingModel::BlinnPhong),
            force_multiview(),
        );
        assert!(
            !st.multiview && st.passes == 2,
            "the two-pass fallback ran: {st:?}"
        );
        return;
    }
    let scene = test_scenes::shading(ShadingModel::BlinnPhong);
    let (a, sa) = render_srgb(&scene, force_multiview());
    let (b, _) = render_srgb(&scene, two_pass());
    assert!(sa.multiview && sa.passes == 1, "forced multiview: {sa:?}");
    let d: Vec<u8> = (0..2)
        .map(|eye| max_difference(&a[eye].rgba8, &b[eye].rgba8))
        .collect();
    eprintln!(
        "clipping scene, multiview vs two passes: max difference {d:?}/255; probe: {:?}",
        caps.multiview_broken
    );
    match &caps.multiview_broken {
        None => assert!(
            d.iter().all(|&d| d <= 1),
            "a driver that passes the probe draws multiview as two passes: {d:?}/255"
        ),
        Some(why) => assert!(
            d[1] > 1,
            "the probe reports a multiview fault ({why}) that this clipping scene no longer \
             shows (right eye {}/255): the probe may be stale",
            d[1]
        ),
    }
}
