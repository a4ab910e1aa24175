//! Random edit sequences on one scene kept across frames, as an app keeps it: after every
//! frame, the gathered frame is the one a new world spawned from the same description
//! gathers, and the kept renderer draws what a fresh renderer draws from that frame.
//!
//! The edits (`edits.rs`) are every kind a scene sees: moves (of one body or all, out of
//! view and back, before the eyes), turns, mirrorings and non-uniform scales, reparenting,
//! hiding, a `Mesh3d` removed and put back, mesh and material handles swapped, meshes
//! unloaded (their handles left dangling) and loaded again, mesh, material and texture
//! assets edited (vertex colours and tangents; textured, masked, blended, double-sided),
//! spawns and recursive despawns, table moves, point and spot lights moved, retuned,
//! turned from one kind to the other, spawned and despawned, the sun and the ambient light
//! changed, the head walking, turning and teleported, the light cap changed, occlusion
//! culling switched and the hidden area changed. Each cached path of the pipeline
//! (propagation of changed subtrees, bounds, culling by cells and with occluders, the
//! items' moved path and relighting, the draw order, slots, per-slot uploads, shared mesh
//! chunks, replayed draws) must give what building everything afresh gives. proptest
//! shrinks a failure to a short sequence of edits.
//!
//! The renderer's oracle is a fresh renderer of the same settings, not the reference: this
//! test proves that keeping state across frames changes nothing (the accuracy tests compare
//! the images themselves with the reference).

#[path = "../common/mod.rs"]
mod common;
mod edits;
mod model;

use std::collections::BTreeMap;

use bevy_ecs::prelude::*;
use common::ctx;
use eyelet_render::{EyeImage, EyeTextures, Renderer, RendererSettings, StereoMode, read_eyes};
use eyelet_scene::*;
use eyelet_testkit::compare::max_difference;
use eyelet_testkit::scenes::TestScene;
use proptest::prelude::*;

use edits::{Edit, apply, edit};
use model::{Built, Id, start};

/// Eye images this many pixels a side: enough for every body to cover pixels.
const SIZE: u32 = 48;

/// An item as both worlds must give it: without its entity, slot and light range (which
/// differ between worlds) and an opaque item's sort depth (kept within a slack), with its
/// lights by id.
#[derive(Debug, PartialEq)]
struct ItemView {
    item: DrawItem,
    lights: Vec<u32>,
}

/// A gathered frame as both worlds must give it, by id.
#[derive(Debug, PartialEq)]
struct FrameView {
    items: BTreeMap<u32, ItemView>,
    /// World space (the placements relative to the render origin are left out: the kept
    /// world keeps the origin it moved to last, a fresh one starts at the head).
    lights: BTreeMap<u32, eyelet_shading::lighting::f64::Light>,
    culled: u32,
    lights_cut: u32,
}

fn id_of(world: &World, e: Entity) -> u32 {
    world.get::<Id>(e).map_or(0, |id| id.0)
}

fn frame_view(scene: &TestScene) -> FrameView {
    let (world, frame) = (&scene.world, scene.frame());
    let light_id = |i: &u32| id_of(world, frame.lights[*i as usize].entity);
    let items = frame
        .items
        .iter()
        .map(|i| {
            let mut lights: Vec<u32> = frame.lights_of(i).iter().map(light_id).collect();
            lights.sort_unstable();
            let mut item = i.clone();
            item.entity = Entity::PLACEHOLDER;
            (item.slot, item.lights) = (0, 0..0);
            if item.features.pass != DrawPass::Blend {
                item.view_depth = 0.0;
            }
            (id_of(world, i.entity), ItemView { item, lights })
        })
        .collect();
    let lights = frame
        .lights
        .iter()
        .map(|l| (id_of(world, l.entity), l.world))
        .collect();
    FrameView {
        items,
        lights,
        culled: frame.culled,
        lights_cut: frame.lights_cut,
    }
}

/// What differs between two frame views, briefly.
fn differences(kept: &FrameView, fresh: &FrameView) -> String {
    let mut out = Vec::new();
    for (id, a) in &kept.items {
        match fresh.items.get(id) {
            Some(b) if a == b => {}
            Some(b) => out.push(format!("body {id}: kept {a:?}, fresh {b:?}")),
            None => out.push(format!("body {id}: drawn kept, not fresh")),
        }
    }
    for id in fresh.items.keys().filter(|id| !kept.items.contains_key(id)) {
        out.push(format!("body {id}: drawn fresh, not kept"));
    }
    if kept.lights != fresh.lights {
        out.push(format!(
            "lights: kept {:?}, fresh {:?}",
            kept.lights, fresh.lights
        ));
    }
    let counts = |f: &FrameView| (f.culled, f.lights_cut);
    if counts(kept) != counts(fresh) {
        out.push(format!(
            "(culled, lights cut): kept {:?}, fresh {:?}",
            counts(kept),
            counts(fresh)
        ));
    }
    out.truncate(4);
    out.join("\n")
}

/// A renderer drawing into targets of its own.
struct Drawer {
    renderer: Renderer,
    eyes: EyeTextures,
}

impl Drawer {
    fn new(settings: RendererSettings) -> Self {
        let format = wgpu::TextureFormat::Rgba8UnormSrgb;
        Self {
            renderer: Renderer::new(ctx(), settings),
            eyes: EyeTextures::new(ctx(), SIZE, SIZE, format).expect("eye textures"),
        }
    }

    fn draw(&mut self, scene: &TestScene) -> [EyeImage; 2] {
        let targets = self.eyes.targets();
        self.renderer
            .render(scene.frame(), &scene.assets(), targets)
            .expect("the frame renders");
        read_eyes(ctx(), &self.eyes.texture).expect("readback")
    }
}

/// Renderer settings with each choice that keeps the image switched either way: multiview
/// or two passes, shared or per-slot material numbers, light-specialised pipelines or light
/// lists, replayed or recorded draws, shared or own mesh buffers, the hidden area clipped
/// or not; and per-vertex lighting and 4× MSAA sometimes.
fn settings() -> impl Strategy<Value = RendererSettings> {
    let switches = prop::array::uniform6(any::<bool>());
    (switches, any::<bool>(), 0..4u8).prop_map(|(s, clip, rare)| RendererSettings {
        stereo: if s[0] {
            StereoMode::TwoPass
        } else {
            StereoMode::ForceMultiview
        },
        share_materials: s[1],
        specialise_lights: s[2],
        replay_draws: s[3],
        share_mesh_buffers: s[4],
        clip_hidden_area: clip,
        lighting: if s[5] && rare == 0 {
            LightingRate::PerVertex
        } else {
            LightingRate::PerPixel
        },
        sample_count: if rare == 1 { 4 } else { 1 },
        ..RendererSettings::default()
    })
}

/// Runs `frames` of edits on one kept scene (and, with `draw`, one kept renderer of those
/// settings); after each frame, checks the kept frame against a world built afresh from
/// the model, and the kept renderer's eyes against a fresh renderer's.
fn check(frames: &[Vec<Edit>], draw: Option<RendererSettings>) -> Result<(), TestCaseError> {
    let mut model = start();
    let mut kept = Built::new(&model);
    let mut drawer = draw.map(Drawer::new);
    if let Some(d) = drawer.as_mut() {
        d.draw(&kept.scene);
    }
    for (f, edits) in frames.iter().enumerate() {
        for e in edits {
            apply(e, &mut model, &mut kept);
        }
        kept.scene.update();
        let fresh = Built::new(&model);
        prop_assert_eq!(
            &fresh.meshes,
            &model.mesh_handles,
            "the stores' handles match"
        );
        let (a, b) = (frame_view(&kept.scene), frame_view(&fresh.scene));
        prop_assert!(
            a == b,
            "frame {}, after {:?}: the kept frame differs from a fresh world's:\n{}",
            f,
            edits,
            differences(&a, &b)
        );
        let Some(drawer) = drawer.as_mut() else {
            continue;
        };
        let kept_eyes = drawer.draw(&kept.scene);
        let fresh_eyes = Drawer::new(*drawer.renderer.settings()).draw(&kept.scene);
        for eye in 0..2 {
            let d = max_difference(&kept_eyes[eye].rgba8, &fresh_eyes[eye].rgba8);
            prop_assert!(
                d == 0,
                "frame {}, after {:?}, eye {}: the kept renderer differs from a fresh one by {}/255",
                f,
                edits,
                eye,
                d
            );
        }
    }
    Ok(())
}

/// Frames of a few edits each.
fn frames(n: std::ops::Range<usize>) -> impl Strategy<Value = Vec<Vec<Edit>>> {
    prop::collection::vec(prop::collection::vec(edit(), 1..4), n)
}

/// The cases CI runs: `cases` drawn from a fixed seed, so a landing is never refused for a
/// sequence that no change of its own made fail (a longer search with other seeds:
/// `PROPTEST_RNG_SEED` and `PROPTEST_CASES`, README "Other commands").
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5CE4E_ED175),
        ..ProptestConfig::default()
    }
}

proptest! {
    // Many cases: a world of a few entities gathers in well under a millisecond.
    #![proptest_config(config(1000))]

    #[test]
    fn random_edits_over_frames_gather_what_a_fresh_world_gathers(frames in frames(8..16)) {
        check(&frames, None)?;
    }
}

proptest! {
    // Few cases: each frame's fresh renderer builds its pipelines.
    #![proptest_config(config(24))]

    #[test]
    fn random_edits_over_frames_draw_what_a_fresh_renderer_draws(
        frames in frames(6..10),
        settings in settings(),
    ) {
        check(&frames, Some(settings))?;
    }
}
