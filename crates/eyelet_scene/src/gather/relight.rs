//! Lights that changed without coming or going: which items' light lists they can change.
//!
//! A light list holds the lights that [`reaches`] an item's bounds (at most the cap: the
//! most significant of them). When the frame's lights are the same entities in the same
//! order as last frame's, a list can change only where a changed light reaches the item
//! before or after the change: elsewhere every light's verdict stands, and the ranking of a
//! cut list is among the lights that reach it, none of which changed. So a lantern carried
//! through a still scene rebuilds the lists of the items near it, not every item (10k still
//! cubes: 1.62–1.67 → 0.13–0.15 ms of CPU a frame on noop, `docs/benchmarks.md`, session
//! 21); `gather` rebuilds everything when the set of lights changes.

use eyelet_shading::lighting::f64 as l64;

use super::GatheredLight;
use crate::WorldBounds;
use crate::light_lists::reaches;

/// The lights that changed, each as it was and as it is.
pub(super) type ChangedLights = Vec<(l64::Light, l64::Light)>;

/// Whether `new` holds the same lights as `old`, entity by entity in the same order; if so,
/// `changed` receives each light whose values differ (as it was, as it is).
pub(super) fn same_lights(
    old: &[GatheredLight],
    new: &[GatheredLight],
    changed: &mut ChangedLights,
) -> bool {
    changed.clear();
    if old.len() != new.len() || old.iter().zip(new).any(|(a, b)| a.entity != b.entity) {
        return false;
    }
    changed.extend(
        old.iter()
            .zip(new)
            .filter(|(a, b)| a.world != b.world)
            .map(|(a, b)| (a.world, b.world)),
    );
    true
}

/// Whether some changed light reaches `bounds` as it was or as it is: the item's list may
/// differ.
#[inline]
pub(super) fn reached(changed: &[(l64::Light, l64::Light)], bounds: &WorldBounds) -> bool {
    changed.iter().any(|(was, is)| {
        may_reach(was, bounds) && reaches(was, bounds)
            || may_reach(is, bounds) && reaches(is, bounds)
    })
}

/// `false` only where [`reaches`] is surely `false`: the box lies farther than the light's
/// range from it along one axis (most of a large scene, for a lantern), found with no
/// square root. The margin covers the rounding of `reaches`' own distance.
#[inline]
fn may_reach(light: &l64::Light, bounds: &WorldBounds) -> bool {
    let windowed = light.range > 0.0 && light.range.is_finite();
    if light.kind == eyelet_shading::LightKind::Directional || !windowed {
        return true;
    }
    let gap = (light.position - bounds.center).abs() - bounds.half_extents;
    let widest = gap.max_element();
    // A NaN box may be reached, as `reaches` says it is.
    widest.is_nan() || widest <= light.range * (1.0 + 1e-9)
}

#[cfg(test)]
mod tests {
    use super::*;
    use bevy_ecs::entity::Entity;
    use eyelet_shading::LightKind;
    use glam::DVec3;

    fn lantern(entity: u32, at: DVec3, range: f64) -> GatheredLight {
        let world = l64::Light {
            kind: LightKind::Point,
            radiance: DVec3::ONE,
            position: at,
            direction: DVec3::NEG_Z,
            range,
            cos_inner: 1.0,
            cos_outer: 0.5,
        };
        GatheredLight {
            entity: Entity::from_raw_u32(entity).unwrap(),
            world,
            origin: crate::gather::lights::relative(&world, DVec3::ZERO),
        }
    }

    fn cube_at(center: DVec3) -> WorldBounds {
        WorldBounds {
            center,
            half_extents: DVec3::splat(0.5),
        }
    }

    #[test]
    fn the_same_lights_moved_list_only_the_moved_ones() {
        let old = [lantern(1, DVec3::ZERO, 3.0), lantern(2, DVec3::X, 3.0)];
        let new = [lantern(1, DVec3::ZERO, 3.0), lantern(2, DVec3::Y, 3.0)];
        let mut changed = Vec::new();
        assert!(same_lights(&old, &new, &mut changed));
        assert_eq!(changed.len(), 1, "one light moved");
        assert_eq!(changed[0].1.position, DVec3::Y);
        assert!(same_lights(&old, &old, &mut changed) && changed.is_empty());
    }

    #[test]
    fn other_lights_or_another_order_are_not_the_same_lights() {
        let (a, b) = (lantern(1, DVec3::ZERO, 3.0), lantern(2, DVec3::X, 3.0));
        let mut changed = vec![(a.world, a.world)];
        assert!(
            !same_lights(&[a, b], &[b, a], &mut changed),
            "another order"
        );
        assert!(!same_lights(&[a, b], &[a], &mut changed), "one gone");
        assert!(!same_lights(
            &[a],
            &[lantern(3, DVec3::ZERO, 3.0)],
            &mut changed
        ));
        assert!(changed.is_empty(), "nothing listed where the lights differ");
    }

    #[test]
    fn the_quick_test_never_refuses_what_reaches_says_yes_to() {
        // Boxes round a lantern, at distances around its range, along axes and diagonals.
        let light = lantern(1, DVec3::new(0.3, -0.2, 1.0), 2.5).world;
        for i in 0..2000 {
            let t = i as f64 * 0.618_033_988_75;
            let dir = DVec3::new(t.sin(), (1.7 * t).cos(), (2.3 * t).sin()).normalize();
            let distance = 2.5 * (0.9 + 0.2 * ((i % 97) as f64 / 96.0));
            let b = WorldBounds {
                center: light.position + dir * distance,
                half_extents: DVec3::new(0.1, 0.02 * (i % 5) as f64, 0.3),
            };
            if reaches(&light, &b) {
                assert!(may_reach(&light, &b), "box {i} is reached, so it may be");
            }
        }
        let nan = WorldBounds {
            center: DVec3::NAN,
            half_extents: DVec3::ONE,
        };
        assert!(
            reaches(&light, &nan) && may_reach(&light, &nan),
            "a NaN box"
        );
    }

    #[test]
    fn an_item_is_reached_by_a_moved_light_where_it_was_or_where_it_is() {
        let was = lantern(1, DVec3::ZERO, 3.0).world;
        let is = lantern(1, DVec3::new(10.0, 0.0, 0.0), 3.0).world;
        let changed = [(was, is)];
        assert!(reached(&changed, &cube_at(DVec3::X)), "near where it was");
        assert!(
            reached(&changed, &cube_at(DVec3::new(11.0, 0.0, 0.0))),
            "near where it is"
        );
        assert!(
            !reached(&changed, &cube_at(DVec3::new(5.0, 0.0, 0.0))),
            "between, out of range"
        );
        assert!(!reached(&[], &cube_at(DVec3::ZERO)), "no light changed");
    }
}
