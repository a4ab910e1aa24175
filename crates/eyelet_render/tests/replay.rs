//! Draws replayed from a render bundle (`RendererSettings::replay_draws`): a pass whose
//! draws repeat last frame's replays them, and every frame draws what a renderer that
//! records every draw draws, through moves, spawns, new textures, buffer growth, new
//! targets and a forgotten upload, in one pass or two, with and without MSAA.

mod common;

use bevy_ecs::prelude::*;
use common::*;
use eyelet_render::{EyeTextures, FrameStats, Renderer, RendererSettings, read_eyes_f32};
use eyelet_scene::*;
use eyelet_testkit::scenes::{TestScene, pattern_texture};
use glam::{DVec3, Vec3, Vec4};

/// Two renderers kept across frames, alike but for `replay_draws` (on in `a`).
struct Pair(Twin);

impl Pair {
    fn new(settings: RendererSettings) -> Self {
        let with = |replay_draws| RendererSettings {
            replay_draws,
            ..settings
        };
        Self(Twin::new(with(true), with(false)))
    }

    /// Runs the scene's systems once, renders the frame with both renderers, and fails
    /// unless their images are the same; returns the replaying renderer's stats.
    fn step(&mut self, s: &mut TestScene, step: &str) -> FrameStats {
        let (on, off) = self.0.step(s, step);
        assert_eq!(off.replayed_draws, 0, "{step}: replay off replays nothing");
        on
    }
}

/// Cubes of two materials, a textured quad and a blended sphere: several pipelines, bind
/// groups and meshes.
fn scene() -> (TestScene, Vec<Entity>, Entity) {
    let mut s = TestScene::new("replayed draws");
    let (cubes, quad) = cubes_and_a_quad(&mut s, 12);
    s.add(
        Mesh::uv_sphere(0.3, 16, 8),
        Material {
            alpha_mode: AlphaMode::Blend,
            base_color: Vec4::new(0.3, 0.9, 0.3, 0.5),
            ..blinn(Vec3::ONE)
        },
        Transform::from_xyz(0.4, 1.5, -2.5),
    );
    s.directional_light(DVec3::new(0.2, -0.5, -1.0), Vec3::ONE, 2.0);
    (s, cubes, quad)
}

#[test]
fn repeated_draws_are_replayed_and_every_frame_draws_what_recording_draws() {
    let msaa = RendererSettings {
        sample_count: 4,
        ..RendererSettings::default()
    };
    for settings in [two_pass(), force_multiview(), msaa] {
        let (mut s, cubes, quad) = scene();
        let mut pair = Pair::new(settings);
        let first = pair.step(&mut s, "first frame");
        assert!(first.draw_calls >= 3, "several draws: {first:?}");
        assert_eq!(
            first.replayed_draws, 0,
            "a list first seen is recorded: {first:?}"
        );
        for step in ["still, second frame", "still, third frame"] {
            let st = pair.step(&mut s, step);
            assert_eq!(st.replayed_draws, st.draw_calls, "{step}: replayed: {st:?}");
        }

        // Opaque cubes moving keep their batches: their placements change, not the draws.
        for (i, &e) in cubes.iter().enumerate() {
            s.world.get_mut::<Transform>(e).unwrap().translation.y += 0.01 * i as f64;
        }
        let st = pair.step(&mut s, "cubes moved");
        assert_eq!(
            st.replayed_draws, st.draw_calls,
            "a move keeps the draws: {st:?}"
        );

        // One more cube: one more instance in its draw, so the draws are recorded again.
        let cube = s.mesh(Mesh::cube(0.2));
        let red = s.material(blinn(Vec3::X));
        s.spawn(cube, red, Transform::from_xyz(1.2, 2.2, -3.5));
        let st = pair.step(&mut s, "a cube spawned");
        assert_eq!(st.replayed_draws, 0, "new draws are recorded: {st:?}");
        let st = pair.step(&mut s, "still after the spawn");
        assert_eq!(st.replayed_draws, st.draw_calls, "{st:?}");

        // Another texture on the quad: another bind group.
        let texture = s.texture(pattern_texture(8, |u, _| u));
        let textured = s.material(Material {
            base_color_texture: Some(texture),
            ..blinn(Vec3::ONE)
        });
        s.world.get_mut::<Material3d>(quad).unwrap().0 = textured;
        pair.step(&mut s, "the quad's texture replaced");
        pair.step(&mut s, "still after the new texture");

        // Growth past the buffers' size: the placements move to a new buffer.
        for i in 0..600 {
            let t = Transform::from_xyz(
                (i % 30) as f64 * 0.1 - 1.5,
                0.3 + (i / 30) as f64 * 0.1,
                -7.0,
            );
            s.spawn(cube, red, t);
        }
        let st = pair.step(&mut s, "600 cubes spawned");
        assert_eq!(st.replayed_draws, 0, "{st:?}");
        pair.step(&mut s, "still after the growth");

        // Forgotten uploads are written again, into the buffers the draws name.
        pair.0.a.invalidate();
        pair.0.b.invalidate();
        pair.step(&mut s, "invalidated");
        let st = pair.step(&mut s, "still after invalidating");
        assert_eq!(st.replayed_draws, st.draw_calls, "{st:?}");

        // Other targets of the same format: the bundle holds no target.
        pair.0.eyes = [0, 1].map(|_| {
            EyeTextures::new(ctx(), SIZE, SIZE, wgpu::TextureFormat::Rgba8UnormSrgb)
                .expect("eye textures")
        });
        let st = pair.step(&mut s, "new targets");
        assert_eq!(st.replayed_draws, st.draw_calls, "{st:?}");
    }
}

#[test]
fn a_pass_of_another_target_format_records_its_draws_again() {
    let (mut s, _, _) = scene();
    // Drawn every frame: a still frame left in its targets would replay nothing.
    let drawing = RendererSettings {
        reuse_still_frames: false,
        ..RendererSettings::default()
    };
    let mut on = Renderer::new(ctx(), drawing);
    let srgb = EyeTextures::new(ctx(), SIZE, SIZE, wgpu::TextureFormat::Rgba8UnormSrgb).unwrap();
    let float = EyeTextures::new(ctx(), SIZE, SIZE, wgpu::TextureFormat::Rgba16Float).unwrap();
    s.update();
    for _ in 0..3 {
        on.render(s.frame(), &s.assets(), srgb.targets()).unwrap();
    }
    assert!(on.stats().replayed_draws > 0, "{:?}", on.stats());
    let st = on.render(s.frame(), &s.assets(), float.targets()).unwrap();
    assert_eq!(
        st.replayed_draws, 0,
        "a bundle of sRGB passes is not replayed: {st:?}"
    );
    let st = on
        .render(s.frame(), &s.assets(), float.targets())
        .unwrap()
        .clone();
    assert_eq!(st.replayed_draws, st.draw_calls, "{st:?}");
    let mut off = Renderer::new(
        ctx(),
        RendererSettings {
            replay_draws: false,
            ..RendererSettings::default()
        },
    );
    let fresh = EyeTextures::new(ctx(), SIZE, SIZE, wgpu::TextureFormat::Rgba16Float).unwrap();
    off.render(s.frame(), &s.assets(), fresh.targets()).unwrap();
    let (a, b) = (
        read_eyes_f32(ctx(), &float.texture).unwrap(),
        read_eyes_f32(ctx(), &fresh.texture).unwrap(),
    );
    for eye in 0..2 {
        assert!(
            a[eye].rgba == b[eye].rgba,
            "eye {eye}: the replayed float frame differs from a recorded one"
        );
    }
}
