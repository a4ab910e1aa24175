//! World bounds: each mesh entity's local [`Aabb`](crate::Aabb) carried into world space.

use bevy_ecs::change_detection::DetectChangesMut;
use bevy_ecs::component::Component;
use bevy_ecs::query::{Changed, With};
use bevy_ecs::system::{Local, ParamSet, Query, Res};
use bevy_ecs::world::{Mut, Ref};
use glam::{DAffine3, DVec3};

use crate::changed::may_have_changed;
use crate::{Assets, GlobalTransform, Handle, Mesh, Mesh3d};

/// An entity's world-space axis-aligned box (metres, f64), enclosing its mesh as placed.
/// Written by [`propagate_transforms`](crate::propagate_transforms) beside the placement,
/// and by [`update_bounds`] when the mesh changes.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
#[component(summary_tick)]
pub struct WorldBounds {
    /// The box's centre.
    pub center: DVec3,
    /// Half its size along each world axis.
    pub half_extents: DVec3,
}

impl WorldBounds {
    /// The radius of the sphere around the box.
    #[must_use]
    pub fn radius(&self) -> f64 {
        self.half_extents.length()
    }

    /// The distance from `p` to the box (0 inside).
    #[must_use]
    pub fn distance_to(&self, p: DVec3) -> f64 {
        ((p - self.center).abs() - self.half_extents)
            .max(DVec3::ZERO)
            .length()
    }
}

/// Recomputes [`WorldBounds`] for entities whose mesh changed (only those are visited:
/// tables where none changed are skipped whole), and for all of them when a mesh asset
/// changed. A moved entity's bounds are written by
/// [`propagate_transforms`](crate::propagate_transforms) beside its placement, while the
/// placement is still in cache, rather than read again here.
#[allow(clippy::type_complexity)]
pub fn update_bounds(
    meshes: Res<Assets<Mesh>>,
    scan: Query<Ref<Mesh3d>, With<WorldBounds>>,
    mut queries: ParamSet<(
        Query<(&GlobalTransform, &Mesh3d, &mut WorldBounds)>,
        Query<(&GlobalTransform, &Mesh3d, &mut WorldBounds), Changed<Mesh3d>>,
    )>,
    mut seen_stamp: Local<u64>,
) {
    let all = meshes.stamp() != *seen_stamp;
    *seen_stamp = meshes.stamp();
    if all {
        let mut boxes = MeshBoxes::new(&meshes);
        queries.p0().iter_mut().for_each(|q| update(&mut boxes, q));
        return;
    }
    let mut chunks = scan.contiguous_iter().expect("table components");
    if chunks.any(may_have_changed) {
        let mut boxes = MeshBoxes::new(&meshes);
        queries.p1().iter_mut().for_each(|q| update(&mut boxes, q));
    }
}

fn update(
    boxes: &mut MeshBoxes,
    (global, mesh3d, mut bounds): (&GlobalTransform, &Mesh3d, Mut<WorldBounds>),
) {
    if let Some(new) = boxes.world_bounds(mesh3d, &global.0) {
        bounds.set_if_neq(new);
    }
}

/// The mesh store's local boxes as world bounds use them, the centre and half extents
/// widened to f64, kept for the mesh met last: the entities of a table mostly share a few
/// meshes, so a run of them looks its mesh up and widens its box once, not per entity.
pub(crate) struct MeshBoxes<'a> {
    meshes: &'a Assets<Mesh>,
    last: Option<(Handle<Mesh>, DVec3, DVec3)>,
}

impl<'a> MeshBoxes<'a> {
    pub fn new(meshes: &'a Assets<Mesh>) -> Self {
        Self { meshes, last: None }
    }

    /// The world box of `mesh3d`'s mesh placed by `world_from_local`; `None` when the mesh
    /// is not in the store (its bounds are left as they were). In line: a call per moved
    /// entity cost more than the lookup it saves.
    #[inline(always)]
    pub fn world_bounds(
        &mut self,
        mesh3d: &Mesh3d,
        world_from_local: &DAffine3,
    ) -> Option<WorldBounds> {
        let (center, e) = match self.last {
            Some((handle, center, e)) if handle == mesh3d.0 => (center, e),
            _ => {
                let aabb = self.meshes.get(mesh3d.0)?.aabb();
                let (center, e) = (aabb.center(), aabb.half_extents());
                self.last = Some((mesh3d.0, center, e));
                (center, e)
            }
        };
        let m = world_from_local.matrix3;
        // The world box of a transformed box: |M| applied to the half extents.
        let half_extents = m.x_axis.abs() * e.x + m.y_axis.abs() * e.y + m.z_axis.abs() * e.z;
        Some(WorldBounds {
            center: world_center(center, world_from_local),
            half_extents,
        })
    }
}

/// The centre of the world box of a mesh whose local box has the centre `local_center`
/// ([`Aabb::center`](crate::Aabb::center)) placed by `world_from_local`:
/// [`WorldBounds::center`], the one formula [`MeshBoxes`] and the sort-depth sweep both
/// use, so their numbers agree bit for bit.
#[inline(always)]
pub(crate) fn world_center(local_center: DVec3, world_from_local: &DAffine3) -> DVec3 {
    world_from_local.transform_point3(local_center)
}
