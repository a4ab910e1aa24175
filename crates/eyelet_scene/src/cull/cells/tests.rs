//! The loose grid: each entity findable in the cell that holds it, the loose list for what no cell can.

use super::*;

fn bounds(center: DVec3, half: f64) -> WorldBounds {
    WorldBounds {
        center,
        half_extents: DVec3::splat(half),
    }
}

fn contains(outer: &WorldBounds, inner: &WorldBounds) -> bool {
    (outer.center - outer.half_extents)
        .cmple(inner.center - inner.half_extents)
        .all()
        && (inner.center + inner.half_extents)
            .cmple(outer.center + outer.half_extents)
            .all()
}

#[test]
fn a_placed_entity_lies_inside_its_cells_loose_box() {
    let mut grid = CellGrid::default();
    let mut next = super::super::uniform_sequence(0x2545_F491_4F6C_DD1D);
    for i in 0..2000 {
        let far = if i % 3 == 0 { 1e7 } else { 1.0 };
        let b = bounds(
            DVec3::new(next() - 0.5, next() - 0.5, next() - 0.5) * 40.0 * far,
            next() * CELL * 0.6,
        );
        let e = Entity::from_raw_u32(i).unwrap();
        if grid.place(e, &b) {
            let (cell, pos) = grid.at[i as usize];
            let c = &grid.cells[cell as usize];
            assert_eq!(c.members[pos as usize], e);
            assert!(
                contains(&c.loose_bounds(), &b),
                "{b:?} outside its cell's loose box"
            );
            assert!(contains(&c.bounds(), &b), "{b:?} outside its cell's box");
            assert!(c.max_radius >= b.radius());
        } else {
            assert!(
                grid.is_loose(e),
                "an entity that fits no cell is loose: {b:?}"
            );
            assert!(b.half_extents.x > CELL * 0.5, "{b:?} fits a cell");
        }
    }
}

#[test]
fn unplacing_forgetting_and_placing_keep_every_member_findable() {
    let mut grid = CellGrid::default();
    let es: Vec<Entity> = (0..50).map(|i| Entity::from_raw_u32(i).unwrap()).collect();
    for (i, &e) in es.iter().enumerate() {
        // Five cells of ten.
        assert!(grid.place(
            e,
            &bounds(DVec3::new((i % 5) as f64 * 2.0 + 1.0, 1.0, 1.0), 0.1)
        ));
    }
    assert_eq!(grid.placed(), 50);
    for &e in es.iter().step_by(3) {
        grid.unplace(e);
        grid.unplace(e);
    }
    grid.forget(es[1]);
    grid.forget(es[3]);
    assert_eq!(grid.placed(), 50 - 17 - 1);
    assert!(grid.is_unknown(es[1]) && grid.is_unknown(es[3]));
    grid.retain_loose();
    assert_eq!(
        grid.loose.len(),
        16,
        "each unplaced entity once, the forgotten one gone"
    );
    for (cell, c) in grid.cells.iter().enumerate() {
        for (pos, e) in c.members.iter().enumerate() {
            assert_eq!(grid.at[e.index_u32() as usize], (cell as u32, pos as u32));
        }
    }
    let loose = grid.loose.clone();
    for e in loose {
        assert!(grid.place(e, &bounds(DVec3::splat(9.0), 0.2)));
    }
    grid.retain_loose();
    assert!(grid.loose.is_empty());
    assert_eq!(grid.placed(), 48);
}

#[test]
fn nan_huge_and_far_bounds_stay_loose() {
    let mut grid = CellGrid::default();
    for (i, b) in [
        bounds(DVec3::NAN, 0.1),
        bounds(DVec3::ZERO, f64::INFINITY),
        bounds(DVec3::ZERO, CELL),
        bounds(DVec3::splat(1e300), 0.1),
    ]
    .iter()
    .enumerate()
    {
        let e = Entity::from_raw_u32(i as u32).unwrap();
        assert!(!grid.place(e, b), "{b:?} was placed");
        assert!(grid.is_loose(e));
    }
    assert_eq!(grid.loose.len(), 4);
}

#[test]
fn cells_left_empty_are_dropped_and_members_stay_findable() {
    let mut grid = CellGrid::default();
    // Ten still entities, and one that comes to rest in a new cell 1,000 times.
    let still: Vec<Entity> = (0..10).map(|i| Entity::from_raw_u32(i).unwrap()).collect();
    for (i, &e) in still.iter().enumerate() {
        assert!(grid.place(e, &bounds(DVec3::new(i as f64 * 3.0, 0.0, 0.0), 0.1)));
    }
    let wanderer = Entity::from_raw_u32(99).unwrap();
    for step in 0..1000 {
        grid.unplace(wanderer);
        assert!(grid.place(
            wanderer,
            &bounds(DVec3::new(0.0, 0.0, step as f64 * 3.0 + 100.0), 0.1)
        ));
    }
    assert!(
        grid.cells.len() < 200,
        "{} cells for 11 entities",
        grid.cells.len()
    );
    assert_eq!(grid.placed(), 11);
    for (cell, c) in grid.cells.iter().enumerate() {
        for (pos, e) in c.members.iter().enumerate() {
            assert_eq!(grid.at[e.index_u32() as usize], (cell as u32, pos as u32));
        }
    }
}

#[test]
fn churn_without_a_full_test_keeps_the_loose_list_packed() {
    let mut grid = CellGrid::default();
    // Entities spawned, changed and despawned, frame after frame, reusing 100 indices
    // with new generations: only `unplace` and `forget` run.
    for generation in 1..200u32 {
        for i in 0..100u32 {
            let e = Entity::from_index_and_generation(
                bevy_ecs::entity::EntityIndex::from_raw_u32(i).unwrap(),
                bevy_ecs::entity::EntityGeneration::FIRST.after_versions(generation),
            );
            grid.unplace(e);
            grid.forget(e);
        }
        assert!(
            grid.loose.len() <= 2 * 100 + 64 + 1,
            "the loose list grew to {} entries for at most 100 loose entities",
            grid.loose.len()
        );
    }
}
