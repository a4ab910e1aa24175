//! Per-vertex (Gouraud) lighting, `RendererSettings::lighting = LightingRate::PerVertex`:
//! the GPU's vertex-lit images match the reference rendered per vertex too (the renderer's
//! own error), and differ from per-pixel lighting where the tessellation is coarse (the
//! setting's error), on lavapipe and on GL alike.

mod common;

use common::*;
use eyelet_reference::RenderSettings;
use eyelet_render::{LightingRate, RendererSettings};
use eyelet_scene::{MaxLightsPerItem, ShadingModel};
use eyelet_testkit::compare::compare;
use eyelet_testkit::scenes::tradeoff::{Content, lit_spheres, textured_room, two_hundred_lights};
use eyelet_testkit::scenes::{TestScene, double_sided, shading};

/// The renderer's error per vertex must stay at least this small (the 50 dB).
const MIN_PSNR_DB: f64 = 50.0;

fn per_vertex() -> RendererSettings {
    RendererSettings {
        lighting: LightingRate::PerVertex,
        ..RendererSettings::default()
    }
}

fn reference_at(scene: &TestScene, lighting: LightingRate) -> [eyelet_reference::EyeImage; 2] {
    let settings = RenderSettings {
        lighting,
        ..reference_settings(SIZE)
    };
    eyelet_testkit::mask::reference(scene, &settings)
        .unwrap_or_else(|e| panic!("{}: reference failed: {e}", scene.name))
}

#[test]
fn gouraud_on_the_gpu_matches_the_reference_lit_per_vertex() {
    let coarse = Content {
        model: ShadingModel::BlinnPhong,
        sectors: 12,
    };
    let mut lights = two_hundred_lights(Content::default());
    lights.world.insert_resource(MaxLightsPerItem(256));
    lights.update();
    let scenes = [
        lit_spheres(coarse),
        lit_spheres(Content {
            model: ShadingModel::Phong,
            ..coarse
        }),
        textured_room(coarse),
        lights,
        shading(ShadingModel::Lambert),
        double_sided(),
    ];
    let mut failures = Vec::new();
    for scene in &scenes {
        let (gpu, stats) = render_srgb(scene, per_vertex());
        let reference = reference_at(scene, LightingRate::PerVertex);
        for eye in 0..2 {
            let c = compare_eye(&gpu[eye], &reference[eye]);
            eprintln!(
                "[{}] {} eye {eye}, per vertex: {c}",
                stats.backend, scene.name
            );
            if c.psnr_db.is_nan() || c.psnr_db < MIN_PSNR_DB || c.compared == 0 || c.share < 0.3 {
                failures.push(format!(
                    "{} eye {eye}: expected >= {MIN_PSNR_DB} dB on >= 30% of the covered \
                     pixels, got {:.2} dB on {:.0}% (max {:?} at {:?})",
                    scene.name,
                    c.psnr_db,
                    c.share * 100.0,
                    c.max,
                    c.max_at
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn gouraud_differs_from_per_pixel_lighting_on_coarse_spheres() {
    let scene = lit_spheres(Content {
        model: ShadingModel::BlinnPhong,
        sectors: 8,
    });
    let (vertex, _) = render_srgb(&scene, per_vertex());
    let (pixel, _) = render_srgb(&scene, RendererSettings::default());
    let reference = reference_at(&scene, LightingRate::PerPixel);
    let coverage = eyelet_testkit::compare::reference_coverage(&reference[0].coverage, true);
    let c = compare(&vertex[0].rgba8, &pixel[0].rgba8, &coverage, SIZE, SIZE);
    assert!(
        c.psnr_db < 40.0 && c.max.iter().any(|&m| m >= 16),
        "per-vertex highlights on 8-sector spheres should differ visibly from per-pixel ones: \
         {c}"
    );
    // And the reference agrees that they differ that much: the difference is the setting's.
    let ref_vertex = reference_at(&scene, LightingRate::PerVertex);
    let r = compare(
        &ref_vertex[0].srgb8,
        &reference[0].srgb8,
        &coverage,
        SIZE,
        SIZE,
    );
    assert!(
        (r.psnr_db - c.psnr_db).abs() < 3.0,
        "GPU per-vertex vs per-pixel {:.2} dB, reference {:.2} dB: expected within 3 dB",
        c.psnr_db,
        r.psnr_db
    );
}

#[test]
fn unlit_pipelines_are_the_same_at_either_rate() {
    let scene = shading(ShadingModel::Unlit);
    let (vertex, stats) = render_srgb(&scene, per_vertex());
    let (pixel, _) = render_srgb(&scene, RendererSettings::default());
    assert_eq!(
        eyelet_testkit::compare::max_difference(&vertex[0].rgba8, &pixel[0].rgba8),
        0,
        "[{}] an unlit scene lit per vertex must equal per pixel",
        stats.backend
    );
}

#[test]
fn changing_the_lighting_rate_of_a_live_renderer_draws_as_a_fresh_renderer_at_that_rate() {
    let scene = lit_spheres(Content {
        model: ShadingModel::BlinnPhong,
        sectors: 8,
    });
    let (mut renderer, eyes) = render_with(
        &scene,
        RendererSettings::default(),
        SIZE,
        wgpu::TextureFormat::Rgba8UnormSrgb,
    );
    // The scene does not change, so its draw order stamp stays: only the setting does.
    for rate in [LightingRate::PerVertex, LightingRate::PerPixel] {
        renderer.set_settings(RendererSettings {
            lighting: rate,
            ..RendererSettings::default()
        });
        renderer
            .render(scene.frame(), &scene.assets(), eyes.targets())
            .expect("render");
        let live = eyelet_render::read_eyes(ctx(), &eyes.texture).expect("readback");
        let (fresh, stats) = render_srgb(
            &scene,
            RendererSettings {
                lighting: rate,
                ..RendererSettings::default()
            },
        );
        for eye in 0..2 {
            let d = eyelet_testkit::compare::max_difference(&live[eye].rgba8, &fresh[eye].rgba8);
            assert_eq!(
                d, 0,
                "[{}] eye {eye} at {rate:?}: expected the live renderer's image to equal a \
                 fresh renderer's, max difference {d}",
                stats.backend
            );
        }
    }
}
