//! The frame's lights: each light entity's components and placement as one f64 light for
//! the reference and one f32 light relative to the render origin for the GPU.

use bevy_ecs::entity::Entity;
use bevy_ecs::query::{Changed, Or, With};
use bevy_ecs::system::Query;
use eyelet_shading::LightKind;
use eyelet_shading::lighting::{f32 as l32, f64 as l64};
use glam::{DVec3, Vec3};

use super::{GatherMemory, GatheredFrame, GatheredLight};
use crate::{DirectionalLight, GlobalTransform, PointLight, SpotLight};

fn light(
    kind: LightKind,
    color: Vec3,
    intensity: f32,
    range: Option<f32>,
    cones: (f32, f32),
    at: &GlobalTransform,
) -> l64::Light {
    let (inner, outer) = cones;
    l64::Light {
        kind,
        radiance: color.as_dvec3() * intensity as f64,
        position: at.translation(),
        direction: at.forward(),
        range: range.map_or(f64::INFINITY, |r| r as f64),
        cos_inner: (inner as f64).cos(),
        cos_outer: (outer as f64).cos(),
    }
}

pub(super) fn relative(light: &l64::Light, origin: DVec3) -> l32::Light {
    l32::Light {
        kind: light.kind,
        radiance: light.radiance.as_vec3(),
        position: (light.position - origin).as_vec3(),
        direction: light.direction.as_vec3(),
        range: light.range as f32,
        cos_inner: light.cos_inner as f32,
        cos_outer: light.cos_outer as f32,
    }
}

/// The light queries of [`gather`](super::gather).
pub(super) type LightQueries<'w, 's> = (
    Query<'w, 's, (Entity, &'static DirectionalLight, &'static GlobalTransform)>,
    Query<'w, 's, (Entity, &'static PointLight, &'static GlobalTransform)>,
    Query<'w, 's, (Entity, &'static SpotLight, &'static GlobalTransform)>,
);

/// The lights of one kind whose component or placement changed since [`gather`](super::gather) last ran.
type ChangedLights<'w, 's, L> =
    Query<'w, 's, (), (With<L>, Or<(Changed<L>, Changed<GlobalTransform>)>)>;

/// [`ChangedLights`] of each kind.
pub(super) type LightChanges<'w, 's> = (
    ChangedLights<'w, 's, DirectionalLight>,
    ChangedLights<'w, 's, PointLight>,
    ChangedLights<'w, 's, SpotLight>,
);

/// Gathers every light (a refused one skipped, and logged once), in entity order within
/// each kind, beside last frame's list (no allocation), and sets `frame.changes.lights`
/// where they differ from last frame's or the render origin `o` moved.
pub(super) fn gather_lights(
    frame: &mut GatheredFrame,
    memory: &mut GatherMemory,
    o: DVec3,
    (directional, point, spot): &LightQueries<'_, '_>,
) {
    let lights = &mut memory.lights;
    lights.clear();
    let none = (0.0, 0.0);
    // A light with a value the model has no meaning for is skipped and logged once.
    let refused = &mut memory.refused;
    for (e, l, t) in directional {
        let g = gathered(
            e,
            light(
                LightKind::Directional,
                l.color,
                l.illuminance,
                None,
                none,
                t,
            ),
            o,
        );
        if refused.admit(e, "directional", l.validate().and_then(|()| g.validate())) {
            lights.push(g);
        }
    }
    for (e, l, t) in point {
        let g = gathered(
            e,
            light(LightKind::Point, l.color, l.intensity, l.range, none, t),
            o,
        );
        if refused.admit(e, "point", l.validate().and_then(|()| g.validate())) {
            lights.push(g);
        }
    }
    for (e, l, t) in spot {
        let cones = (l.inner_cone_angle, l.outer_cone_angle);
        let g = gathered(
            e,
            light(LightKind::Spot, l.color, l.intensity, l.range, cones, t),
            o,
        );
        if refused.admit(e, "spot", l.validate().and_then(|()| g.validate())) {
            lights.push(g);
        }
    }
    refused.end_frame();
    lights.sort_by_key(|l| (l.world.kind.index(), l.entity));
    frame.changes.lights = *lights != frame.lights || frame.render_origin != o;
    std::mem::swap(&mut frame.lights, lights);
}

fn gathered(entity: Entity, world: l64::Light, origin: DVec3) -> GatheredLight {
    GatheredLight {
        entity,
        origin: relative(&world, origin),
        world,
    }
}
