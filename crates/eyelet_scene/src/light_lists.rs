//! Light lists: which of the frame's lights shade each draw item. Both renderers read the
//! lists [`gather`](crate::gather) writes, so they apply one rule:
//!
//! - a light is on an item's list if it [`reaches`] the item's bounds;
//! - an item keeps at most [`MaxLightsPerItem`] lights: the most significant ones (the
//!   largest [`significance`], ties by index), so a crowded scene loses its faintest
//!   contributions first; a light cut from some item is logged once;
//! - a list is in light-index order, so it changes only when the set of lights changes.

use bevy_ecs::resource::Resource;
use eyelet_shading::LightKind;
use eyelet_shading::lighting::f64 as l64;

use crate::WorldBounds;

/// The most lights one draw item is shaded with (a bevy resource; default 64). Lights
/// beyond it are the least significant for that item and are left out of its list by both
/// renderers alike; raising it costs fragment-shader time only where that many lights reach.
#[derive(Resource, Clone, Copy, Debug, PartialEq, Eq)]
pub struct MaxLightsPerItem(pub u32);

impl Default for MaxLightsPerItem {
    fn default() -> Self {
        Self(64)
    }
}

/// Whether `light` can give anything to a surface inside `bounds`: a directional light
/// always; a point or spot light unless the box is beyond its range (a range that is not
/// positive and finite has no window, as in the lighting model); a spot light also unless
/// the box's bounding sphere lies wholly outside its outer cone, where the cone factor is 0.
#[must_use]
pub fn reaches(light: &l64::Light, bounds: &WorldBounds) -> bool {
    if light.kind == LightKind::Directional {
        return true;
    }
    let windowed = light.range > 0.0 && light.range.is_finite();
    if windowed && bounds.distance_to(light.position) >= light.range {
        return false;
    }
    if light.kind != LightKind::Spot {
        return true;
    }
    let to_center = bounds.center - light.position;
    let distance = to_center.length();
    let radius = bounds.radius();
    if distance <= radius {
        return true;
    }
    // The sphere is outside the cone when the angle to its centre, less the angle it
    // subtends, exceeds the outer cone angle.
    let cos_center = (to_center.dot(light.direction) / distance).clamp(-1.0, 1.0);
    let subtended = (radius / distance).asin();
    let outer = light.cos_outer.clamp(-1.0, 1.0).acos();
    cos_center.acos() - subtended < outer
}

/// Whether [`reaches`] says yes for every box, whatever it is: a directional light, and a
/// point light without a range window (glTF's default, an undefined range). Where every
/// light of a frame does and none is cut, every item's list is all of them, and a moved
/// item's list need not be built again.
#[must_use]
pub fn reaches_every_box(light: &l64::Light) -> bool {
    match light.kind {
        LightKind::Directional => true,
        LightKind::Point => !(light.range > 0.0 && light.range.is_finite()),
        LightKind::Spot => false,
    }
}

/// An upper bound of what `light` can give a surface inside `bounds`, per unit of `kD`:
/// its brightest radiance channel times the distance attenuation at the box's nearest
/// point (directional lights: 1). Used to rank the lights of a crowded item.
#[must_use]
pub fn significance(light: &l64::Light, bounds: &WorldBounds) -> f64 {
    let peak = light.radiance.max_element().max(0.0);
    if light.kind == LightKind::Directional {
        return peak;
    }
    let d = bounds.distance_to(light.position);
    peak * l64::range_attenuation(d, light.range)
}

/// Builds one item's list into `out` (appending) from the frame's `lights`; if lights were
/// cut, returns the lowest index among them and how many there were.
pub(crate) fn build_list(
    lights: &[crate::GatheredLight],
    bounds: &WorldBounds,
    cap: usize,
    out: &mut Vec<u32>,
    ranked: &mut Vec<(f64, u32)>,
) -> Option<(u32, u32)> {
    let start = out.len();
    out.extend(
        lights
            .iter()
            .enumerate()
            .filter(|(_, l)| reaches(&l.world, bounds))
            .map(|(i, _)| i as u32),
    );
    if out.len() - start <= cap {
        return None;
    }
    // Keep the `cap` most significant (ties by index), then restore index order.
    ranked.clear();
    ranked.extend(
        out[start..]
            .iter()
            .map(|&i| (significance(&lights[i as usize].world, bounds), i)),
    );
    let by_rank = |a: &(f64, u32), b: &(f64, u32)| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1));
    if cap > 0 {
        ranked.select_nth_unstable_by(cap - 1, by_rank);
    }
    let cut = ranked[cap..].iter().map(|r| r.1).min();
    let n = (ranked.len() - cap) as u32;
    out.truncate(start);
    out.extend(ranked[..cap].iter().map(|r| r.1));
    out[start..].sort_unstable();
    cut.map(|i| (i, n))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    fn point(at: DVec3, radiance: f64) -> crate::GatheredLight {
        let world = l64::Light {
            kind: LightKind::Point,
            radiance: DVec3::splat(radiance),
            position: at,
            direction: DVec3::NEG_Z,
            range: f64::INFINITY,
            cos_inner: 1.0,
            cos_outer: 0.5,
        };
        crate::GatheredLight {
            entity: bevy_ecs::entity::Entity::PLACEHOLDER,
            world,
            origin: eyelet_shading::lighting::f32::Light {
                kind: world.kind,
                radiance: world.radiance.as_vec3(),
                position: at.as_vec3(),
                direction: world.direction.as_vec3(),
                range: f32::INFINITY,
                cos_inner: 1.0,
                cos_outer: 0.5,
            },
        }
    }

    fn unit_box() -> WorldBounds {
        WorldBounds {
            center: DVec3::ZERO,
            half_extents: DVec3::splat(0.5),
        }
    }

    #[test]
    fn a_list_under_the_cap_keeps_every_light_in_index_order() {
        let lights: Vec<_> = (0..5)
            .map(|i| point(DVec3::X * (i as f64 + 1.0), 1.0))
            .collect();
        let (mut out, mut ranked) = (vec![7], Vec::new());
        assert_eq!(
            build_list(&lights, &unit_box(), 5, &mut out, &mut ranked),
            None
        );
        assert_eq!(out, [7, 0, 1, 2, 3, 4], "appended after what was there");
    }

    #[test]
    fn a_crowded_list_keeps_the_most_significant_lights_and_names_a_cut_one() {
        // Light i sits i + 1 m away: the nearest are the brightest at the box.
        let mut lights: Vec<_> = (0..6)
            .map(|i| point(DVec3::X * (i as f64 + 1.0), 1.0))
            .collect();
        // ... except a bright far one, which outranks the near ones.
        lights.push(point(DVec3::X * 10.0, 1e4));
        let (mut out, mut ranked) = (Vec::new(), Vec::new());
        let cut = build_list(&lights, &unit_box(), 3, &mut out, &mut ranked);
        assert_eq!(
            out,
            [0, 1, 6],
            "the two nearest and the bright one, in index order"
        );
        assert_eq!(cut, Some((2, 4)), "the lowest index among the 4 cut lights");
    }

    #[test]
    fn a_cap_of_zero_keeps_no_light() {
        let lights = vec![point(DVec3::X, 1.0)];
        let (mut out, mut ranked) = (Vec::new(), Vec::new());
        assert_eq!(
            build_list(&lights, &unit_box(), 0, &mut out, &mut ranked),
            Some((0, 1))
        );
        assert!(out.is_empty());
    }

    #[test]
    fn significance_falls_with_distance_and_is_flat_for_the_sun() {
        let near = point(DVec3::X * 2.0, 1.0).world;
        let far = point(DVec3::X * 20.0, 1.0).world;
        assert!(significance(&near, &unit_box()) > significance(&far, &unit_box()));
        let sun = l64::Light {
            kind: LightKind::Directional,
            ..near
        };
        assert_eq!(significance(&sun, &unit_box()), 1.0);
    }

    #[test]
    fn a_light_said_to_reach_every_box_reaches_every_box() {
        let boxes = [
            unit_box(),
            WorldBounds {
                center: DVec3::new(1e7, -3e6, 42.0),
                half_extents: DVec3::splat(1e-9),
            },
            WorldBounds {
                center: DVec3::NAN,
                half_extents: DVec3::ONE,
            },
            WorldBounds {
                center: DVec3::ZERO,
                half_extents: DVec3::INFINITY,
            },
        ];
        let mut lights = Vec::new();
        for range in [f64::INFINITY, 0.0, -1.0, f64::NAN, 2.0] {
            for kind in [LightKind::Directional, LightKind::Point, LightKind::Spot] {
                let mut l = point(DVec3::new(0.0, 3.0, 0.0), 1.0).world;
                l.kind = kind;
                l.range = range;
                lights.push(l);
            }
        }
        let mut said = 0;
        for l in &lights {
            if reaches_every_box(l) {
                said += 1;
                for b in &boxes {
                    assert!(reaches(l, b), "{l:?} said to reach every box, not {b:?}");
                }
            }
        }
        // Five directional lights and the point lights of the four ranges without a window.
        assert_eq!(said, 9, "lights said to reach every box");
        let mut windowed = point(DVec3::ZERO, 1.0).world;
        windowed.range = 2.0;
        assert!(!reaches_every_box(&windowed));
    }
}
