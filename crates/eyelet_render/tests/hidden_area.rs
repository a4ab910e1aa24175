//! The headset's hidden area (OpenXR's visibility mask): covered before the scene, its pixels
//! keep the clear colour on the GPU as in the reference, the rest of the image matches the
//! reference, and `FrameStats::hidden_pixels` counts what was never shaded.

mod common;

use common::*;
use eyelet_reference::Coverage;
use eyelet_render::RendererSettings;
use eyelet_scene::*;
use eyelet_testkit::compare::Thresholds;
use eyelet_testkit::scenes::TestScene;
use glam::{DVec3, Vec3};

/// A wall with a sphere before it, and the hidden area `hidden`. The wall stays inside both
/// frusta: clipped triangles are what Mesa 22's lavapipe gets wrong in a multiview pass (see
/// the accuracy tests), which is not what this checks.
fn scene(hidden: Option<HiddenArea>) -> TestScene {
    let mut s = TestScene::new("hidden area");
    s.add(
        Mesh::quad(4.0, 4.0),
        blinn(Vec3::new(0.6, 0.6, 0.5)),
        Transform::from_xyz(0.0, 1.6, -2.5),
    );
    s.add(
        Mesh::uv_sphere(0.5, 32, 16),
        blinn(Vec3::new(0.8, 0.2, 0.1)),
        Transform::from_xyz(0.0, 1.6, -1.5),
    );
    s.point_light(DVec3::new(0.5, 2.5, 0.0), Vec3::ONE, 6.0, None);
    if let Some(h) = hidden {
        s.world.insert_resource(h);
    }
    s.update();
    s
}

fn mask() -> HiddenArea {
    // The default view is 90° each way: the tangent square is [-1, 1]². The eyes differ.
    HiddenArea {
        eyes: [corners(1.0, 0.5), corners(1.0, 0.7)],
    }
}

fn check(settings: RendererSettings, what: &str) {
    let s = scene(Some(mask()));
    let (gpu, stats) = render_srgb(&s, settings);
    let reference = reference(&s, SIZE);
    let clear = reference_clear();
    let mut hidden = 0;
    for eye in 0..2 {
        let c = compare_eye(&gpu[eye], &reference[eye]);
        // The sphere's many small triangles leave fewer pixels away from edges.
        let bar = Thresholds {
            min_share: 0.8,
            ..Thresholds::default()
        };
        c.check(&bar)
            .unwrap_or_else(|e| panic!("{what}, eye {eye}: {e}"));
        for (i, cov) in reference[eye].coverage.iter().enumerate() {
            if *cov == Coverage::HIDDEN {
                hidden += 1;
                let (x, y) = (i as u32 % SIZE, i as u32 / SIZE);
                // Away from the mask's edges the GPU left the clear colour.
                let inside = [(-2i32, 0i32), (2, 0), (0, -2), (0, 2)]
                    .iter()
                    .all(|(dx, dy)| {
                        let (nx, ny) = (x as i32 + dx, y as i32 + dy);
                        nx < 0
                            || ny < 0
                            || nx >= SIZE as i32
                            || ny >= SIZE as i32
                            || reference[eye].coverage[(ny as u32 * SIZE + nx as u32) as usize]
                                == Coverage::HIDDEN
                    });
                if inside {
                    assert_eq!(
                        gpu[eye].rgba8[i], clear,
                        "{what}, eye {eye}: hidden pixel ({x}, {y}) was shaded"
                    );
                }
            }
        }
    }
    // Four corner triangles per eye with legs of 0.25 and 0.35 of the image's side.
    let expected =
        (4.0 * (0.25f64.powi(2) + 0.35f64.powi(2)) / 2.0 * f64::from(SIZE * SIZE)) as i64;
    assert!(
        (hidden - expected).abs() < 200,
        "{what}: expected about {expected} hidden pixels in the reference, got {hidden}"
    );
    let counted = stats.hidden_pixels as i64;
    assert!(
        (counted - hidden).abs() <= 4 * SIZE as i64 / 8,
        "{what}: FrameStats counts {counted} hidden pixels, the reference {hidden}"
    );
}

/// The clear colour as the sRGB8 value both renderers store.
fn reference_clear() -> [u8; 4] {
    let mut empty = TestScene::new("empty");
    empty.update();
    reference(&empty, 4)[0].srgb8[0]
}

#[test]
fn hidden_pixels_keep_the_clear_colour_and_the_rest_matches_the_reference_in_two_passes() {
    check(two_pass(), "two passes");
}

#[test]
fn hidden_pixels_keep_the_clear_colour_in_one_multiview_pass() {
    // Where the driver fails the multiview probe (Mesa 22's lavapipe puts clipped
    // triangles of view 1 into layer 0, and the mask's corners touch the clip volume's
    // edges), the renderer never uses multiview, so there is nothing to check.
    let caps = &ctx().caps;
    if !caps.multiview {
        assert!(
            is_gl() || caps.multiview_broken.is_some(),
            "a Vulkan device without multiview and without a probe failure: {caps:?}"
        );
        eprintln!(
            "multiview is not used on this device ({:?}): the two-pass tests cover the hidden area",
            caps.multiview_broken
        );
        return;
    }
    check(force_multiview(), "multiview");
}

#[test]
fn hidden_pixels_keep_the_clear_colour_with_msaa() {
    check(
        RendererSettings {
            sample_count: 4,
            ..two_pass()
        },
        "4x MSAA",
    );
}

#[test]
fn without_a_hidden_area_nothing_is_hidden_and_nothing_extra_is_drawn() {
    let with = scene(Some(mask()));
    let without = scene(None);
    let (_, a) = render_srgb(&with, two_pass());
    let (_, b) = render_srgb(&without, two_pass());
    assert_eq!(b.hidden_pixels, 0);
    assert!(a.hidden_pixels > 0);
    // The hidden area is not a batch of the scene: the same draws either way.
    assert_eq!((a.draw_calls, a.batches), (b.draw_calls, b.batches));
}

/// Both eyes of `s` as sRGB8 on `ctx`, with the frame's stats.
fn render_on(
    ctx: &eyelet_render::GpuContext,
    s: &TestScene,
    settings: RendererSettings,
) -> ([eyelet_render::EyeImage; 2], eyelet_render::FrameStats) {
    let mut renderer = eyelet_render::Renderer::new(ctx, settings);
    let eyes =
        eyelet_render::EyeTextures::new(ctx, SIZE, SIZE, wgpu::TextureFormat::Rgba8UnormSrgb)
            .expect("eye textures");
    let stats = renderer
        .render(s.frame(), &s.assets(), eyes.targets())
        .expect("render")
        .clone();
    (
        eyelet_render::read_eyes(ctx, &eyes.texture).expect("readback"),
        stats,
    )
}

/// Where the fragment stage writes the depth (GL's path, forced here on every backend),
/// the scene's draws are clipped to the octagon around each eye's visible area: the image
/// is the one drawn without the clip planes (a clipped triangle's interpolation may round
/// a colour one step apart, in few pixels), and the stats say which frame clipped. Where
/// the depth test runs early nothing is clipped.
#[test]
fn clipping_to_the_hidden_areas_octagon_draws_the_same_image() {
    let mut c = ctx().clone();
    c.caps.depth_precision_lost = Some("forced by the test".into());
    let s = scene(Some(mask()));
    let (on, on_stats) = render_on(&c, &s, two_pass());
    let off_settings = RendererSettings {
        clip_hidden_area: false,
        ..two_pass()
    };
    let (off, off_stats) = render_on(&c, &s, off_settings);
    assert_eq!(
        on_stats.hidden_clip, c.caps.clip_distances,
        "the octagon clips wherever the device has clip distances"
    );
    assert!(!off_stats.hidden_clip, "the setting turns the clip off");
    for eye in 0..2 {
        let max = eyelet_testkit::compare::max_difference(&on[eye].rgba8, &off[eye].rgba8);
        let differing = on[eye]
            .rgba8
            .iter()
            .zip(&off[eye].rgba8)
            .filter(|(a, b)| a != b)
            .count();
        assert!(
            max <= 1 && differing * 100 <= on[eye].rgba8.len(),
            "eye {eye}: expected the same image with and without the clip planes, \
             got a max difference of {max}/255 in {differing} pixels"
        );
    }
    // The hidden pixels are counted from the whole hidden area, drawn in part.
    assert_eq!(on_stats.hidden_pixels, off_stats.hidden_pixels);
    let (_, early) = render_srgb(&s, two_pass());
    assert_eq!(
        early.hidden_clip,
        c.caps.clip_distances && is_gl(),
        "only where the fragment stage writes the depth (GL here) is the octagon used"
    );
}

/// A still scene with a hidden area uploads nothing after its first frame, its triangles cut
/// to the octagon included: they are cut again only when the triangles change.
#[test]
fn a_still_masked_scene_uploads_nothing_after_its_first_frame() {
    let mut c = ctx().clone();
    c.caps.depth_precision_lost = Some("forced by the test".into());
    let s = scene(Some(mask()));
    let mut renderer = eyelet_render::Renderer::new(&c, two_pass());
    let eyes = eyelet_render::EyeTextures::new(&c, SIZE, SIZE, wgpu::TextureFormat::Rgba8UnormSrgb)
        .expect("eye textures");
    let mut uploaded = Vec::new();
    for _ in 0..3 {
        let stats = renderer
            .render(s.frame(), &s.assets(), eyes.targets())
            .expect("render");
        assert_eq!(stats.hidden_clip, c.caps.clip_distances);
        uploaded.push(stats.bytes_uploaded);
    }
    assert!(uploaded[0] > 0, "the first frame uploads the scene");
    assert_eq!(
        uploaded[1..],
        [0, 0],
        "expected nothing uploaded by the still frames, got {uploaded:?}"
    );
}
