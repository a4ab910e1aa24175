//! The draw order kept between frames: whatever changed (items gone, new ones, moved,
//! switched mesh, pass or features), a reused [`DrawOrder`] gives exactly what a fresh one
//! gives, so the GPU renderer (which keeps its order) and the reference (which builds it
//! afresh) draw in the same sequence.

use bevy_ecs::entity::Entity;
use eyelet_scene::*;
use glam::DAffine3;
use proptest::prelude::*;

/// Two meshes and two materials to draw with.
fn handles() -> ([Handle<Mesh>; 2], [Handle<Material>; 2]) {
    let mut meshes = Assets::<Mesh>::default();
    let mut materials = Assets::<Material>::default();
    let m = [
        meshes.insert(Mesh::cube(1.0)).unwrap(),
        meshes.insert(Mesh::quad(1.0, 1.0)).unwrap(),
    ];
    let mat = [
        materials.insert(Material::default()).unwrap(),
        materials.insert(Material::default()).unwrap(),
    ];
    (m, mat)
}

/// An item: entity `id` in slot `id`, one of two meshes, opaque, masked or blended, at
/// `depth` (coarse depths make ties, which the entity breaks).
fn item(id: u32, mesh: usize, pass: usize, depth: f64) -> DrawItem {
    let (meshes, materials) = handles();
    DrawItem {
        entity: Entity::from_raw_u32(id).unwrap(),
        slot: id,
        mesh: meshes[mesh % 2],
        material: materials[mesh % 2],
        texture: None,
        maps: DrawMaps::default(),
        features: DrawFeatures {
            pass: [DrawPass::Opaque, DrawPass::Mask, DrawPass::Blend][pass % 3],
            double_sided: mesh >= 2,
            ..DrawFeatures::default()
        },
        alpha_cutoff: 0.0,
        world_from_local: DAffine3::IDENTITY,
        view_depth: depth,
        lights: 0..0,
    }
}

fn fresh(items: &[DrawItem]) -> (Vec<u32>, Vec<DrawRun>) {
    let mut order = DrawOrder::default();
    order.build(items);
    (order.items, order.runs)
}

/// One frame's change: remove the item at a position (swap-remove, as gather does), add a
/// new entity, or change an item's depth, mesh or pass.
#[derive(Clone, Debug)]
enum Change {
    Remove(usize),
    Add(usize, usize, u8),
    Depth(usize, u8),
    Mesh(usize, usize),
    Pass(usize, usize),
}

fn change() -> impl Strategy<Value = Change> {
    prop_oneof![
        any::<usize>().prop_map(Change::Remove),
        (0..4usize, 0..3usize, any::<u8>()).prop_map(|(m, p, d)| Change::Add(m, p, d)),
        (any::<usize>(), any::<u8>()).prop_map(|(i, d)| Change::Depth(i, d)),
        (any::<usize>(), 0..4usize).prop_map(|(i, m)| Change::Mesh(i, m)),
        (any::<usize>(), 0..3usize).prop_map(|(i, p)| Change::Pass(i, p)),
    ]
}

/// The stamps of a frame whose items were last changed at `stamp` (one base throughout).
fn stamped(stamp: u64) -> FrameStamps {
    FrameStamps {
        items: stamp,
        base: 1,
        ..FrameStamps::default()
    }
}

proptest! {
    // A fixed seed, so CI never refuses a landing for a case no change of its own made fail;
    // PROPTEST_RNG_SEED (and PROPTEST_CASES) search further.
    #![proptest_config(ProptestConfig {
        rng_seed: proptest::test_runner::RngSeed::Fixed(0xD2A3_0DE2),
        ..ProptestConfig::default()
    })]

    #[test]
    fn a_reused_draw_order_equals_a_fresh_one_after_any_changes(
        start in prop::collection::vec((0..4usize, 0..3usize, any::<u8>()), 0..60),
        frames in prop::collection::vec(prop::collection::vec(change(), 0..12), 1..6),
    ) {
        let mut items: Vec<DrawItem> = start
            .iter()
            .enumerate()
            .map(|(i, &(m, p, d))| item(i as u32, m, p, f64::from(d % 16)))
            .collect();
        let mut next = items.len() as u32;
        let mut kept = DrawOrder::default();
        kept.build(&items);
        // The same changes stamped as gather stamps them, for `build_changed`.
        let mut stamp = 1;
        let mut stamps = vec![stamp; items.len()];
        let mut reread = DrawOrder::default();
        reread.build_changed(&items, &stamps, stamped(stamp));
        for changes in frames {
            stamp += 1;
            for c in changes {
                let n = items.len();
                if n > 0 {
                    match c {
                        Change::Depth(i, _) | Change::Mesh(i, _) | Change::Pass(i, _) => {
                            stamps[i % n] = stamp;
                        }
                        _ => {}
                    }
                }
                match c {
                    Change::Remove(i) if n > 0 => {
                        items.swap_remove(i % n);
                        stamps.swap_remove(i % n);
                        // The item moved into the place is stamped.
                        if let Some(s) = stamps.get_mut(i % n) {
                            *s = stamp;
                        }
                    }
                    Change::Add(m, p, d) => {
                        items.push(item(next, m, p, f64::from(d % 16)));
                        stamps.push(stamp);
                        next += 1;
                    }
                    Change::Depth(i, d) if n > 0 => items[i % n].view_depth = f64::from(d % 16),
                    Change::Mesh(i, m) if n > 0 => {
                        let (id, p, d) = (items[i % n].slot, items[i % n].features.pass, items[i % n].view_depth);
                        let pass = [DrawPass::Opaque, DrawPass::Mask, DrawPass::Blend]
                            .iter()
                            .position(|&x| x == p)
                            .unwrap();
                        items[i % n] = item(id, m, pass, d);
                    }
                    Change::Pass(i, p) if n > 0 => {
                        let it = &items[i % n];
                        let mesh = usize::from(it.mesh != handles().0[0]);
                        items[i % n] = item(it.slot, mesh, p, it.view_depth);
                    }
                    _ => {}
                }
            }
            kept.build(&items);
            reread.build_changed(&items, &stamps, stamped(stamp));
            let (want_items, want_runs) = fresh(&items);
            prop_assert_eq!(&kept.items, &want_items, "items in draw order");
            prop_assert_eq!(&kept.runs, &want_runs, "runs");
            prop_assert_eq!(&reread.items, &want_items, "items in draw order, stamped items read");
            prop_assert_eq!(&reread.runs, &want_runs, "runs, stamped items read");
            prop_assert_eq!(&reread.slots, &kept.slots, "slots, stamped items read");
        }
    }
}

/// 1% of 10,000 items replaced, then a reused order is exactly the fresh one (the churn
/// case the kept order is for), with two meshes interleaved so runs must be regrouped.
#[test]
fn churning_one_percent_of_ten_thousand_items_keeps_the_fresh_order() {
    let mut items: Vec<DrawItem> = (0..10_000u32)
        .map(|i| item(i, (i % 2) as usize, 0, f64::from(i % 977) * 0.01))
        .collect();
    let mut kept = DrawOrder::default();
    kept.build(&items);
    let mut stamps = vec![1; items.len()];
    let mut reread = DrawOrder::default();
    reread.build_changed(&items, &stamps, stamped(1));
    let mut next = 10_000;
    for frame in 0..5 {
        let stamp = frame as u64 + 2;
        for k in 0..100 {
            let at = (frame * 7919 + k * 131) % items.len();
            items.swap_remove(at);
            stamps.swap_remove(at);
            if let Some(s) = stamps.get_mut(at) {
                *s = stamp;
            }
            items.push(item(
                next,
                (next % 2) as usize,
                0,
                f64::from(next % 977) * 0.01,
            ));
            stamps.push(stamp);
            next += 1;
        }
        kept.build(&items);
        reread.build_changed(&items, &stamps, stamped(stamp));
        let (want_items, want_runs) = fresh(&items);
        assert_eq!(kept.items, want_items, "frame {frame}: items in draw order");
        assert_eq!(kept.runs, want_runs, "frame {frame}: runs");
        assert_eq!(
            reread.items, want_items,
            "frame {frame}: items in draw order, stamped items read"
        );
        assert_eq!(
            reread.runs, want_runs,
            "frame {frame}: runs, stamped items read"
        );
    }
}

/// A hand-built frame's stamps (a zero base, which gather never hands out) say nothing:
/// `build_changed` reads every item, so an item changed without a new stamp still sorts
/// where it belongs.
#[test]
fn a_zero_base_reads_every_item_whatever_the_stamps_say() {
    let mut items: Vec<DrawItem> = (0..50u32)
        .map(|i| item(i, (i % 2) as usize, 0, f64::from(i)))
        .collect();
    let zeros = vec![0; items.len()];
    let mut order = DrawOrder::default();
    order.build_changed(&items, &zeros, FrameStamps::default());
    items[3].view_depth = 100.0;
    order.build_changed(&items, &zeros, FrameStamps::default());
    let (want_items, want_runs) = fresh(&items);
    assert_eq!(
        order.items, want_items,
        "items in draw order after an unstamped change"
    );
    assert_eq!(order.runs, want_runs, "runs after an unstamped change");
}
