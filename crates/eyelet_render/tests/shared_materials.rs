//! Draws whose instances share one material (`RendererSettings::share_materials`,
//! `PipelineKey::shared_material`): the shaders read the material numbers once for the
//! whole draw, from its entry in a uniform buffer bound at the draw's dynamic offset, and
//! draw exactly what the per-instance read draws; a draw of two materials keeps the
//! per-instance read; many shared draws each read their own entry; the choice follows
//! material edits on a kept renderer, and the entry's `emissive + kA·La` follows the
//! ambient light, on lavapipe and GL.

mod common;

use bevy_ecs::entity::Entity;
use common::*;
use eyelet_render::{EyeImage, EyeTextures, LightingRate, Renderer, RendererSettings};
use eyelet_scene::{
    AmbientLight, Assets, Handle, Material, Material3d, Mesh, ShadingModel, Transform,
};
use eyelet_testkit::compare::max_difference;
use eyelet_testkit::scenes::{self as test_scenes, TestScene};
use glam::{DVec3, Vec3};

/// The GPU's accuracy minimum against the reference (dB).
const MIN_PSNR_DB: f64 = 57.7;

fn settings(share_materials: bool, lighting: LightingRate) -> RendererSettings {
    RendererSettings {
        share_materials,
        lighting,
        ..RendererSettings::default()
    }
}

/// Which of the renderer's last draws read one shared material, draw by draw.
fn shared_draws(r: &Renderer) -> Vec<bool> {
    r.pipeline_keys()
        .iter()
        .map(|k| k.shared_material)
        .collect()
}

/// Renders `scene` with a fresh renderer: its images and [`shared_draws`].
fn render_keys(scene: &TestScene, settings: RendererSettings) -> ([EyeImage; 2], Vec<bool>) {
    let (r, images) = render_images(scene, settings);
    (images, shared_draws(&r))
}

#[test]
fn shared_material_draws_match_the_per_instance_read_exactly() {
    let mut scenes = test_scenes::accuracy_scenes();
    scenes.push(test_scenes::cubes(64, &[blinn(Vec3::new(0.3, 0.6, 0.4))]));
    let mut failures = Vec::new();
    for scene in &scenes {
        for rate in [LightingRate::PerPixel, LightingRate::PerVertex] {
            let (on, on_keys) = render_keys(scene, settings(true, rate));
            let (off, off_keys) = render_keys(scene, settings(false, rate));
            assert!(
                off_keys.iter().all(|s| !s),
                "{} ({rate:?}): a draw read a shared material with the setting off",
                scene.name
            );
            // Each of these scenes has draws of one material (most of one instance); the
            // non-uniform scale scene also one of several.
            if !on_keys.contains(&true) {
                failures.push(format!(
                    "{} ({rate:?}): expected a draw of one material to read it once, got \
                     {on_keys:?}",
                    scene.name
                ));
            }
            for eye in 0..2 {
                let max = max_difference(&on[eye].rgba8, &off[eye].rgba8);
                if max != 0 {
                    failures.push(format!(
                        "{} ({rate:?}) eye {eye}: shared against per-instance read differs \
                         by up to {max}/255 (expected the same image)",
                        scene.name
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// A 3 × 3 × 3 block of cubes of one mesh and Blinn-Phong model, each of `material(i)`, and
/// the handles of the two materials it may choose from.
fn block(material: impl Fn(usize) -> usize) -> (TestScene, Vec<Entity>, [Handle<Material>; 2]) {
    let mut s = TestScene::new("block of cubes");
    let mesh = s.mesh(Mesh::cube(0.3));
    let m = [
        s.material(blinn(Vec3::new(0.7, 0.3, 0.2))),
        s.material(blinn(Vec3::new(0.2, 0.5, 0.8))),
    ];
    let cubes = (0..27)
        .map(|i| {
            let (x, y, z) = ((i % 3) as f64, ((i / 3) % 3) as f64, (i / 9) as f64);
            let t = Transform::from_xyz(x * 0.5 - 0.5, 1.1 + y * 0.5, -3.0 - z * 0.5);
            s.spawn(mesh, m[material(i)], t)
        })
        .collect();
    s.directional_light(DVec3::new(-0.3, -0.6, -1.0), Vec3::ONE, 1.0);
    s.update();
    (s, cubes, m)
}

#[test]
fn a_draw_of_two_materials_reads_each_instance_slot() {
    let (s, _, _) = block(|i| i % 2);
    let (on, keys) = render_keys(&s, settings(true, LightingRate::PerPixel));
    assert_eq!(
        keys,
        [false],
        "one draw of two materials reads each instance's slot"
    );
    check_against_reference(&s, &on, MIN_PSNR_DB);
    let (off, _) = render_keys(&s, settings(false, LightingRate::PerPixel));
    assert_same_images("two materials, setting on and off", &on, &off);
}

/// A renderer kept across frames (shared materials on, per-pixel lighting).
struct KeptRenderer {
    r: Renderer,
    eyes: EyeTextures,
}

impl KeptRenderer {
    fn new() -> Self {
        let eyes = EyeTextures::new(ctx(), SIZE, SIZE, wgpu::TextureFormat::Rgba8UnormSrgb)
            .expect("eye textures");
        let r = Renderer::new(ctx(), settings(true, LightingRate::PerPixel));
        Self { r, eyes }
    }

    /// Renders `s`, checks the images against a fresh renderer's (the same) and the
    /// reference, and returns them with [`shared_draws`] of the kept renderer.
    fn frame(&mut self, s: &TestScene, what: &str) -> ([EyeImage; 2], Vec<bool>) {
        self.r
            .render(s.frame(), &s.assets(), self.eyes.targets())
            .expect("render");
        let images = eyelet_render::read_eyes(ctx(), &self.eyes.texture).expect("readback");
        let (fresh, _) = render_keys(s, settings(true, LightingRate::PerPixel));
        assert_same_images(
            &format!("{what}: kept against fresh renderer"),
            &images,
            &fresh,
        );
        check_against_reference(s, &images, MIN_PSNR_DB);
        (images, shared_draws(&self.r))
    }
}

#[test]
fn the_shared_material_choice_follows_material_edits() {
    let (mut s, cubes, m) = block(|_| 0);
    let mut kept = KeptRenderer::new();
    let mut frame = |s: &TestScene, what: &str| kept.frame(s, what).1;
    assert_eq!(
        frame(&s, "one material"),
        [true],
        "27 cubes of one material"
    );

    // One cube takes the other material: the draw reads each instance's slot.
    s.world.entity_mut(cubes[13]).insert(Material3d(m[1]));
    s.update();
    assert_eq!(
        frame(&s, "one cube changed"),
        [false],
        "one cube of another material"
    );

    // It takes the first back: one material again.
    s.world.entity_mut(cubes[13]).insert(Material3d(m[0]));
    s.update();
    assert_eq!(frame(&s, "changed back"), [true], "one material again");

    // The shared material's numbers change: the draw reads the new ones.
    s.world
        .resource_mut::<Assets<Material>>()
        .modify(m[0], |mat| {
            mat.base_color = glam::Vec4::new(0.1, 0.8, 0.3, 1.0);
            mat.model = ShadingModel::BlinnPhong;
        })
        .expect("material edit");
    s.update();
    assert_eq!(frame(&s, "material edited"), [true], "one material, edited");

    // Only its numbers change, and the same gathered frame is drawn again (its stamps and
    // draw order stand): the material store's stamp alone tells the renderer to rewrite the
    // draw's entry.
    s.world
        .resource_mut::<Assets<Material>>()
        .modify(m[0], |mat| {
            mat.base_color = glam::Vec4::new(0.9, 0.2, 0.6, 1.0)
        })
        .expect("material edit");
    assert_eq!(
        frame(&s, "numbers edited, same frame"),
        [true],
        "one material, its numbers edited"
    );

    // Every cube moves: the choice stands without being made again.
    for &c in &cubes {
        let mut e = s.world.entity_mut(c);
        let mut t = *e.get::<Transform>().expect("transform");
        t.translation.x += 0.05;
        e.insert(t);
    }
    s.update();
    assert_eq!(frame(&s, "moved"), [true], "one material, moved");
}

/// [`block`] of one material whose kA and emissive colour are `ka` and `emissive` (so its
/// `emissive + kA·La` shows), its systems run.
fn ambient_block(ka: Vec3, emissive: Vec3) -> TestScene {
    let (mut s, _, m) = block(|_| 0);
    s.world
        .resource_mut::<Assets<Material>>()
        .modify(m[0], |mat| {
            mat.ka = ka;
            mat.emissive = emissive;
        })
        .expect("material edit");
    s.update();
    s
}

/// The shared draw's entry holds `emissive + kA·La` (the fragment stage reads it instead of
/// computing it per pixel): a kept renderer writes it again when only the ambient light
/// changes, and draws what a fresh renderer and the reference draw.
#[test]
fn the_shared_draws_ambient_term_follows_the_ambient_light() {
    let mut s = ambient_block(Vec3::new(0.6, 0.5, 0.4), Vec3::new(0.05, 0.0, 0.1));
    s.world.resource_mut::<AmbientLight>().intensity = 0.3;
    s.update();
    let mut kept = KeptRenderer::new();
    let mut frame = |s: &TestScene, what: &str| {
        let (images, shared) = kept.frame(s, what);
        assert_eq!(
            shared,
            [true],
            "{what}: the block's one draw shares its material"
        );
        images
    };
    let dim = frame(&s, "ambient 0.3");
    s.world.resource_mut::<AmbientLight>().intensity = 0.9;
    s.update();
    let bright = frame(&s, "ambient 0.9");
    assert_brighter_shows("the brighter ambient light", &dim, &bright);
}

/// The same gathered frame drawn again with only its ambient term changed and its lights
/// stamp new (what the frame's stamps say of an ambient change; its items, order and
/// materials stand): the kept renderer writes the shared draw's entry again, and draws what
/// a fresh renderer draws.
#[test]
fn a_new_lights_stamp_alone_rewrites_the_shared_draws_ambient_term() {
    let s = ambient_block(Vec3::new(0.6, 0.5, 0.4), Vec3::ZERO);
    let ctx = ctx();
    let draw = |r: &mut Renderer, frame: &eyelet_scene::GatheredFrame| {
        let eyes = EyeTextures::new(ctx, SIZE, SIZE, wgpu::TextureFormat::Rgba8UnormSrgb)
            .expect("eye textures");
        r.render(frame, &s.assets(), eyes.targets())
            .expect("render");
        eyelet_render::read_eyes(ctx, &eyes.texture).expect("readback")
    };
    let mut kept = Renderer::new(ctx, settings(true, LightingRate::PerPixel));
    let before = draw(&mut kept, s.frame());
    assert_eq!(
        shared_draws(&kept),
        [true],
        "the block's one draw shares its material"
    );
    let mut brighter = s.frame().clone();
    brighter.ambient *= 4.0;
    // Any stamp the kept renderer has not seen.
    brighter.stamps.lights = brighter.stamps.lights.wrapping_add(1_000_000_007);
    let after = draw(&mut kept, &brighter);
    let mut fresh = Renderer::new(ctx, settings(true, LightingRate::PerPixel));
    let expected = draw(&mut fresh, &brighter);
    assert_same_images("ambient ×4, kept against fresh renderer", &after, &expected);
    assert_brighter_shows("the brighter ambient term", &before, &after);
}

/// Asserts that `after`'s left eye differs visibly from `before`'s (more than 20/255).
fn assert_brighter_shows(what: &str, before: &[EyeImage; 2], after: &[EyeImage; 2]) {
    let max = max_difference(&before[0].rgba8, &after[0].rgba8);
    assert!(
        max > 20,
        "{what} should show (max difference {max}/255, expected > 20)"
    );
}

/// Twenty draws (a mesh each), each of its own material: more entries than the buffer
/// first holds, so it grows and is bound again, and every draw reads its own entry.
#[test]
fn many_shared_draws_each_read_their_own_entry() {
    let mut s = TestScene::new("twenty draws of their own materials");
    for i in 0..20 {
        let size = 0.12 + 0.01 * i as f32;
        let mesh = s.mesh(Mesh::cube(size));
        let t = i as f32 / 19.0;
        let material = s.material(blinn(Vec3::new(0.9 - 0.8 * t, 0.2 + 0.6 * t, 0.5)));
        let (x, y) = ((i % 5) as f64, (i / 5) as f64);
        s.spawn(
            mesh,
            material,
            Transform::from_xyz(x * 0.35 - 0.7, 1.1 + y * 0.35, -2.5),
        );
    }
    s.directional_light(DVec3::new(-0.3, -0.6, -1.0), Vec3::ONE, 1.0);
    s.update();
    let (r, on) = render_images(&s, settings(true, LightingRate::PerPixel));
    assert_eq!(r.stats().batches, 20, "a draw per mesh");
    assert_eq!(
        shared_draws(&r),
        [true],
        "every draw reads its one material"
    );
    check_against_reference(&s, &on, MIN_PSNR_DB);
    let (off, _) = render_keys(&s, settings(false, LightingRate::PerPixel));
    assert_same_images("twenty shared draws, setting on and off", &on, &off);
}

#[test]
fn a_slot_left_empty_across_a_material_edit_gets_the_edited_numbers_when_reused() {
    // Per-slot numbers (no shared draws): a despawned cube's slot still holds its material's
    // numbers; the material is edited while the slot is empty; a new cube of that material
    // takes the slot. Its numbers must be the edited ones (the bug: the slot's record of
    // which material it was packed from matched, so it was not packed again).
    for lighting in [LightingRate::PerPixel, LightingRate::PerVertex] {
        let settings = settings(false, lighting);
        let mut s = TestScene::new("slot reused across a material edit");
        let cube = s.mesh(Mesh::cube(0.5));
        let lit = s.material(blinn(Vec3::new(0.2, 0.4, 0.9)));
        let other = s.material(blinn(Vec3::new(0.9, 0.9, 0.2)));
        let gone = s.spawn(cube, lit, Transform::from_xyz(-0.4, 1.6, -2.5));
        s.spawn(cube, other, Transform::from_xyz(0.4, 1.6, -2.5));
        s.directional_light(DVec3::new(0.2, -0.5, -1.0), Vec3::ONE, 2.0);
        let mut kept = Kept::with(SIZE, settings);
        kept.render(&mut s);

        s.world.despawn(gone);
        kept.render(&mut s);
        s.world
            .resource_mut::<Assets<Material>>()
            .modify(lit, |m| m.base_color = glam::Vec4::new(0.9, 0.2, 0.1, 1.0))
            .unwrap();
        kept.render(&mut s);
        s.spawn(cube, lit, Transform::from_xyz(-0.4, 1.6, -2.5));
        kept.render(&mut s);

        let fresh = render_srgb(&s, settings).0;
        assert_same_images(
            &format!("{lighting:?}: the kept renderer against a fresh one"),
            &kept.images(),
            &fresh,
        );
    }
}
