//! The exposure scale: pipelines for a frame whose exposure is exactly 1 read none and apply
//! none (`PipelineKey::unit_exposure`); any other exposure is read and applied. Both match the
//! reference, and a live renderer whose exposure changes draws as a fresh renderer would.

mod common;

use common::*;
use eyelet_reference::RenderSettings;
use eyelet_render::{LightingRate, RendererSettings};
use eyelet_scene::{Exposure, ShadingModel};
use eyelet_testkit::scenes::{TestScene, shading};

/// The renderer's error against the reference must stay this small (the accuracy scenes'
/// floor is 57.7 dB).
const MIN_PSNR_DB: f64 = 50.0;

fn with_exposure(s: &mut TestScene, exposure: f32) {
    s.world.insert_resource(Exposure(exposure));
    s.update();
}

#[test]
fn exposures_other_than_one_match_the_reference_per_pixel_and_per_vertex() {
    let mut s = shading(ShadingModel::BlinnPhong);
    for exposure in [0.35, 1.0, 2.5] {
        with_exposure(&mut s, exposure);
        for lighting in [LightingRate::PerPixel, LightingRate::PerVertex] {
            let settings = RendererSettings {
                lighting,
                ..RendererSettings::default()
            };
            let (gpu, stats) = render_srgb(&s, settings);
            let reference = eyelet_testkit::mask::reference(
                &s,
                &RenderSettings {
                    lighting,
                    ..reference_settings(SIZE)
                },
            )
            .expect("reference");
            for eye in 0..2 {
                let c = compare_eye(&gpu[eye], &reference[eye]);
                assert!(
                    c.psnr_db >= MIN_PSNR_DB,
                    "[{}] exposure {exposure}, {lighting:?}, eye {eye}: expected >= \
                     {MIN_PSNR_DB} dB against the reference, got {c:?}",
                    stats.backend
                );
            }
        }
    }
}

#[test]
fn a_live_renderer_whose_exposure_changes_draws_as_a_fresh_renderer_at_that_exposure() {
    let mut s = shading(ShadingModel::BlinnPhong);
    let mut kept = Kept::new(SIZE);
    let mut at_one = None;
    // Across the line and back: 1 → 0.5 → 2 → 1.
    for exposure in [1.0, 0.5, 2.0, 1.0] {
        s.world.insert_resource(Exposure(exposure));
        let stats = kept.render(&mut s);
        let live = kept.images();
        let (fresh, _) = render_srgb(&s, RendererSettings::default());
        assert_same_images(
            &format!(
                "[{}] exposure {exposure}: the live renderer against a fresh one",
                stats.backend
            ),
            &live,
            &fresh,
        );
        match &at_one {
            None => at_one = Some(live),
            Some(one) if exposure != 1.0 => {
                let d = eyelet_testkit::compare::max_difference(&one[0].rgba8, &live[0].rgba8);
                assert!(
                    d > 0,
                    "[{}] exposure {exposure}: expected a different image from exposure 1 \
                     (the exposure applied), got the same",
                    stats.backend
                );
            }
            Some(one) => assert_same_images("exposure 1 again", one, &live),
        }
    }
}
