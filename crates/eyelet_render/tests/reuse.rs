//! Still frames left in their targets (`RendererSettings::reuse_still_frames`): a frame
//! whose image the targets already hold records and submits nothing, and every frame's
//! image is the one a renderer that draws every frame draws, through each kind of change
//! a scene, its assets, the head, the settings or the targets see.

mod common;

use bevy_ecs::prelude::*;
use common::*;
use eyelet_render::{EyeImage, EyeTargets, EyeTextures, FrameStats, Renderer, RendererSettings};
use eyelet_scene::*;
use eyelet_testkit::scenes::{TestScene, checkerboard};
use glam::{DQuat, DVec3, Vec3};

/// A renderer that reuses still frames beside one that draws every frame, each with
/// targets of its own.
struct Pair {
    reusing: Renderer,
    drawing: Renderer,
    eyes: [EyeTextures; 2],
}

fn eye_textures() -> EyeTextures {
    EyeTextures::new(ctx(), SIZE, SIZE, wgpu::TextureFormat::Rgba8UnormSrgb).expect("eye textures")
}

impl Pair {
    fn new(settings: RendererSettings) -> Self {
        let with = |reuse_still_frames| RendererSettings {
            reuse_still_frames,
            ..settings
        };
        Self {
            reusing: Renderer::new(ctx(), with(true)),
            drawing: Renderer::new(ctx(), with(false)),
            eyes: [eye_textures(), eye_textures()],
        }
    }

    /// Runs the scene's systems, renders with both, fails unless their images are the
    /// same; returns the reusing renderer's stats.
    fn step(&mut self, s: &mut TestScene, step: &str) -> FrameStats {
        s.update();
        let targets = self.eyes[0].targets().clone();
        self.step_into(s, &targets, step)
    }

    /// [`step`](Self::step), the reusing renderer drawing into `targets` (of `eyes[0]`'s
    /// texture, or another's); the scene's systems are not run.
    fn step_into(&mut self, s: &TestScene, targets: &EyeTargets, step: &str) -> FrameStats {
        let st = self
            .reusing
            .render(s.frame(), &s.assets(), targets)
            .unwrap_or_else(|e| panic!("{step}: {e}"))
            .clone();
        let drawn = self
            .drawing
            .render(s.frame(), &s.assets(), self.eyes[1].targets())
            .unwrap_or_else(|e| panic!("{step}: {e}"))
            .clone();
        assert!(!drawn.reused, "{step}: a renderer that may not reuse drew");
        let texture = targets.array.texture();
        let images = |t: &wgpu::Texture| -> [EyeImage; 2] {
            eyelet_render::read_eyes(ctx(), t).expect("readback")
        };
        assert_same_images(step, &images(texture), &images(&self.eyes[1].texture));
        if !st.reused {
            assert_eq!(st.draw_calls, drawn.draw_calls, "{step}: the same draws");
        }
        st
    }

    /// A step after which the frame must have been drawn, then a still one that must have
    /// been left in the targets. Unless `step` is the first frame or forgets the uploads,
    /// the change must show: an image the same as before would not tell a frame left in
    /// its targets from one drawn.
    fn change(&mut self, s: &mut TestScene, step: &str) {
        let before = eyelet_render::read_eyes(ctx(), &self.eyes[0].texture).expect("readback");
        let st = self.step(s, step);
        assert!(!st.reused, "{step}: a changed frame is drawn: {st:?}");
        if !matches!(step, "first frame" | "uploads forgotten") {
            let after = eyelet_render::read_eyes(ctx(), &self.eyes[0].texture).expect("readback");
            assert!(
                (0..2).any(|e| before[e].rgba8 != after[e].rgba8),
                "{step}: the change shows in the image"
            );
        }
        assert!(st.draw_calls > 0, "{step}: {st:?}");
        let still = format!("still after: {step}");
        let st = self.step(s, &still);
        assert!(
            st.reused,
            "{still}: a still frame is left in its targets: {st:?}"
        );
    }
}

/// Cubes of two materials, a textured quad, a point light and the sun.
fn scene() -> (TestScene, Vec<Entity>, Entity, Entity) {
    let mut s = TestScene::new("reused frames");
    let (cubes, quad) = cubes_and_a_quad(&mut s, 8);
    let lamp = s.point_light(DVec3::new(0.5, 2.5, -2.5), Vec3::ONE, 30.0, Some(10.0));
    s.directional_light(DVec3::new(0.2, -0.5, -1.0), Vec3::ONE, 1.0);
    (s, cubes, quad, lamp)
}

#[test]
fn a_still_frame_records_nothing_and_its_targets_keep_the_image_drawn() {
    let (mut s, _, _, _) = scene();
    let mut pair = Pair::new(RendererSettings::default());
    let first = pair.step(&mut s, "first frame");
    assert!(!first.reused && first.draw_calls >= 3, "{first:?}");
    for step in ["second frame", "third frame"] {
        let st = pair.step(&mut s, step);
        assert!(
            st.reused,
            "{step}: nothing changed, so nothing is drawn: {st:?}"
        );
        assert_eq!(
            (
                st.passes,
                st.draw_calls,
                st.replayed_draws,
                st.bytes_uploaded,
                st.order_bytes
            ),
            (0, 0, 0, 0, 0),
            "{step}: no pass, draw or byte: {st:?}"
        );
        assert_eq!(st.gpu_ms, Some(0.0), "{step}: no GPU work: {st:?}");
        assert_eq!(
            st.cpu_parts.encode_ms, 0.0,
            "{step}: nothing encoded: {st:?}"
        );
        assert_eq!(
            (st.instances, st.visible, st.lights, st.pipelines),
            (
                first.instances,
                first.visible,
                first.lights,
                first.pipelines
            ),
            "{step}: what the image shows is the first frame's"
        );
        assert_eq!(
            st.frame,
            first.frame + if step == "second frame" { 1 } else { 2 }
        );
    }
}

#[test]
fn every_change_to_the_scene_its_assets_or_the_head_draws_again_what_drawing_draws() {
    for settings in [two_pass(), force_multiview()] {
        let (mut s, cubes, quad, lamp) = scene();
        let mut pair = Pair::new(settings);
        pair.change(&mut s, "first frame");

        s.world
            .get_mut::<Transform>(cubes[0])
            .unwrap()
            .translation
            .y += 0.05;
        pair.change(&mut s, "a cube moved");
        s.world.get_mut::<Transform>(cubes[1]).unwrap().rotation = DQuat::from_rotation_y(0.3);
        pair.change(&mut s, "a cube turned");
        s.world.get_mut::<PointLight>(lamp).unwrap().intensity *= 2.0;
        pair.change(&mut s, "the lamp brightened");
        s.world.get_mut::<Transform>(lamp).unwrap().translation.x -= 0.5;
        pair.change(&mut s, "the lamp moved");
        s.world.resource_mut::<AmbientLight>().intensity = 0.2;
        pair.change(&mut s, "ambient light");
        s.world.insert_resource(Exposure(0.7));
        pair.change(&mut s, "exposure");

        let material = s.world.get::<Material3d>(cubes[0]).unwrap().0;
        let mut store = s.world.resource_mut::<Assets<Material>>();
        store
            .modify(material, |m| {
                m.base_color = glam::Vec4::new(0.1, 0.9, 0.1, 1.0)
            })
            .unwrap();
        pair.change(&mut s, "a material edited");
        let texture = s
            .world
            .resource::<Assets<Material>>()
            .get(s.world.get::<Material3d>(quad).unwrap().0)
            .unwrap()
            .base_color_texture
            .unwrap();
        let pattern = checkerboard(16, 4);
        let mut store = s.world.resource_mut::<Assets<Texture>>();
        store.modify(texture, |t| *t = pattern).unwrap();
        pair.change(&mut s, "a texture edited");
        let mesh = s.world.get::<Mesh3d>(cubes[2]).unwrap().0;
        let mut store = s.world.resource_mut::<Assets<Mesh>>();
        store.modify(mesh, |m| *m = Mesh::cube(0.3)).unwrap();
        pair.change(&mut s, "a mesh edited");
        let empty = Mesh::new(Vec::new(), Vec::new(), Vec::new()).expect("an empty mesh");
        let mut store = s.world.resource_mut::<Assets<Mesh>>();
        store.modify(mesh, |m| *m = empty).unwrap();
        pair.change(&mut s, "a mesh edited to nothing");
        let mut store = s.world.resource_mut::<Assets<Mesh>>();
        store.modify(mesh, |m| *m = Mesh::cube(0.4)).unwrap();
        pair.change(&mut s, "the mesh back");
        // Another mesh already on the GPU: other draws, and no byte written.
        let quad_mesh = s.world.get::<Mesh3d>(quad).unwrap().0;
        s.world.get_mut::<Mesh3d>(cubes[4]).unwrap().0 = quad_mesh;
        pair.change(&mut s, "a cube drawn with the quad's mesh");

        let cube = s.mesh(Mesh::cube(0.2));
        let red = s.material(blinn(Vec3::X));
        let spawned = s.spawn(cube, red, Transform::from_xyz(1.2, 2.2, -3.5));
        pair.change(&mut s, "a cube spawned");
        s.world.entity_mut(spawned).insert(Visibility::Hidden);
        pair.change(&mut s, "a cube hidden");
        s.world.despawn(cubes[3]);
        pair.change(&mut s, "a cube despawned");

        for eye in &mut s.world.resource_mut::<StereoView>().eyes {
            eye.position.x += 0.1;
        }
        pair.change(&mut s, "the head moved");
        for eye in &mut s.world.resource_mut::<StereoView>().eyes {
            eye.orientation *= DQuat::from_rotation_y(0.05);
        }
        pair.change(&mut s, "the head turned");
        // A triangle over the middle of each view, where the cubes are.
        let v = [(-0.4, -0.4), (0.4, -0.4), (0.0, 0.2)].map(|(x, y)| glam::Vec2::new(x, y));
        let mask = HiddenMesh::new(v.to_vec(), vec![0, 1, 2]).expect("a hidden triangle");
        s.world.insert_resource(HiddenArea {
            eyes: [mask.clone(), mask],
        });
        pair.change(&mut s, "a hidden area");
    }
}

#[test]
fn other_settings_targets_or_a_forgotten_upload_draw_again() {
    let (mut s, _, _, _) = scene();
    let mut pair = Pair::new(RendererSettings::default());
    pair.change(&mut s, "first frame");

    for (what, edit) in [
        (
            "the clear colour",
            (|r| r.clear_color.x = 0.3) as fn(&mut RendererSettings),
        ),
        ("4× MSAA", |r| r.sample_count = 4),
        ("per-vertex lighting", |r| {
            r.lighting = LightingRate::PerVertex
        }),
        ("back to the defaults", |r| *r = RendererSettings::default()),
    ] {
        for (r, reuse) in [(&mut pair.reusing, true), (&mut pair.drawing, false)] {
            let mut settings = *r.settings();
            edit(&mut settings);
            settings.reuse_still_frames = reuse;
            r.set_settings(settings);
        }
        pair.change(&mut s, what);
    }

    pair.reusing.invalidate();
    pair.change(&mut s, "uploads forgotten");

    // Other targets, and back: each was last drawn with another frame, or never.
    let other = eye_textures();
    let first = pair.eyes[0].targets().clone();
    for (step, targets) in [
        ("other targets", other.targets()),
        ("the first targets", &first),
    ] {
        let st = pair.step_into(&s, targets, step);
        assert!(!st.reused, "{step}: {st:?}");
    }
    let st = pair.step_into(&s, &first, "the first targets, still");
    assert!(st.reused, "{st:?}");

    // Targets keeping their depth in a texture of their own: another depth texture, or
    // none, is another target. (Views are compared by identity: targets whose views are
    // made again, even of the same textures, are drawn.)
    let [depth_a, depth_b] = [0, 1].map(|_| depth_texture(SIZE));
    let with = |d: &wgpu::Texture| first.clone().with_depth(d).expect("a depth target");
    let kept = with(&depth_a);
    for (step, targets, reused) in [
        ("a depth target", &kept, false),
        ("the same depth target, still", &kept, true),
        (
            "the same textures, views made again",
            &with(&depth_a),
            false,
        ),
        ("another depth target", &with(&depth_b), false),
        ("no depth target", &first, false),
    ] {
        let st = pair.step_into(&s, targets, step);
        assert_eq!(st.reused, reused, "{step}: {st:?}");
    }

    // Targets whose owner does not keep their image (a compositor's swapchain image).
    let discarding = EyeTargets {
        keeps_image: false,
        ..first.clone()
    };
    for step in ["targets that do not keep their image", "… still"] {
        let st = pair.step_into(&s, &discarding, step);
        assert!(!st.reused, "{step}: drawn every frame: {st:?}");
    }
}

#[test]
fn a_renderer_that_may_not_reuse_draws_every_frame() {
    let (mut s, _, _, _) = scene();
    let mut kept = Kept::with(
        SIZE,
        RendererSettings {
            reuse_still_frames: false,
            ..RendererSettings::default()
        },
    );
    let first = kept.render(&mut s);
    for _ in 0..2 {
        let st = kept.render(&mut s);
        assert!(!st.reused, "{st:?}");
        assert_eq!(st.draw_calls, first.draw_calls, "{st:?}");
    }
}
