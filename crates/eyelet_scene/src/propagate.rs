//! Hierarchy propagation: [`GlobalTransform`] from the [`Transform`]s along bevy's
//! `ChildOf` / `Children` relationship, touching only subtrees where something changed.
//! Where a placement is written, the entity's [`WorldBounds`] are written beside it, while
//! the placement is still in cache (reading it again in a later stage cost a moved entity
//! one and a half cache lines).

use bevy_ecs::change_detection::{DetectChanges, DetectChangesMut};
use bevy_ecs::entity::Entity;
use bevy_ecs::hierarchy::{ChildOf, Children};
use bevy_ecs::lifecycle::RemovedComponents;
use bevy_ecs::query::{Changed, Or, With, Without};
use bevy_ecs::system::{Local, Query, Res};
use bevy_ecs::world::{Mut, Ref};
use glam::DAffine3;

use crate::bounds::MeshBoxes;
use crate::changed::{Rows, RowsMut, may_have_changed};
use crate::transform::placement_differs;
use crate::{Assets, GlobalTransform, Mesh, Mesh3d, Transform, WorldBounds};

/// What a mesh entity's placement decides besides itself: its mesh and its world box.
type Bounded<'w> = Option<(&'w Mesh3d, Mut<'w, WorldBounds>)>;

/// Writes each entity's [`GlobalTransform`] as its parent's times its own [`Transform`],
/// and a mesh entity's [`WorldBounds`] with it.
///
/// A subtree is recomputed only below an entity whose `Transform` or `ChildOf` changed (or
/// that lost its parent); every other `GlobalTransform` is left unwritten, so its change tick
/// stays old and systems filtering on `Changed<GlobalTransform>` skip it. Only the changed
/// entities are visited (the change filters scan change ticks, not entities), so a still
/// scene costs next to nothing however large. The bounds of an entity whose placement
/// stands are left to [`update_bounds`](crate::update_bounds), which follows the meshes.
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
pub fn propagate_transforms(
    meshes: Option<Res<Assets<Mesh>>>,
    scan: Query<(Entity, Ref<Transform>), Without<ChildOf>>,
    changed_roots: Query<Entity, (Without<ChildOf>, Changed<Transform>)>,
    changed_nodes: Query<Entity, (With<ChildOf>, Or<(Changed<Transform>, Changed<ChildOf>)>)>,
    mut leaves: Query<
        (
            Ref<Transform>,
            &mut GlobalTransform,
            Option<(&Mesh3d, &mut WorldBounds)>,
        ),
        (Without<ChildOf>, Without<Children>),
    >,
    mut roots: Query<
        (
            Entity,
            Ref<Transform>,
            &mut GlobalTransform,
            &Children,
            Option<(&Mesh3d, &mut WorldBounds)>,
        ),
        Without<ChildOf>,
    >,
    mut nodes: Query<(
        &Transform,
        &mut GlobalTransform,
        &ChildOf,
        Option<(&Mesh3d, &mut WorldBounds)>,
    )>,
    children: Query<&Children>,
    mut orphaned: RemovedComponents<ChildOf>,
    mut stack: Local<Vec<(Entity, DAffine3)>>,
) {
    stack.clear();
    // (A world without a mesh store places its entities all the same.)
    let no_meshes = Assets::default();
    let mut boxes = MeshBoxes::new(meshes.as_deref().unwrap_or(&no_meshes));
    let mut tables = scan
        .contiguous_iter()
        .expect("Transform is a table component");
    let any_root_moved = tables.any(|(_, transforms)| may_have_changed(transforms));
    // Roots: their own transform; orphans became roots and are recomputed too.
    for e in orphaned.read().filter(|e| !changed_roots.contains(*e)) {
        if let Ok((transform, mut global, bounded)) = leaves.get_mut(e) {
            write(&mut boxes, &mut global, bounded, transform.to_affine());
        } else if let Ok((_, transform, mut global, kids, bounded)) = roots.get_mut(e) {
            let affine = transform.to_affine();
            write(&mut boxes, &mut global, bounded, affine);
            push_kids(kids, affine, &mut stack);
        }
    }
    // The changed roots, in table order: each row's own data, no lookup by entity. Roots
    // without children (most moving things) are walked as slices, row by row.
    if any_root_moved {
        let tables = leaves
            .contiguous_iter_mut()
            .expect("Transform and GlobalTransform are table components");
        for (transforms, globals, bounded) in tables {
            let transforms = Rows::new(transforms);
            if !transforms.any {
                continue;
            }
            let mut globals = RowsMut::new(globals);
            let mut bounded = bounded.map(|(mesh3d, bounds)| (mesh3d, RowsMut::new(bounds)));
            for i in 0..transforms.values.len() {
                if !transforms.changed(i) {
                    continue;
                }
                let new = transforms.values[i].to_affine();
                if !placement_differs(&globals.values[i].0, &new) {
                    continue;
                }
                globals.values[i] = GlobalTransform(new);
                globals.mark_changed(i);
                if let Some((mesh3d, bounds)) = &mut bounded
                    && let Some(world) = boxes.world_bounds(&mesh3d[i], &new)
                    && bounds.values[i] != world
                {
                    bounds.values[i] = world;
                    bounds.mark_changed(i);
                }
            }
        }
        for (_, transform, mut global, kids, bounded) in &mut roots {
            if transform.is_changed() {
                let affine = transform.to_affine();
                write(&mut boxes, &mut global, bounded, affine);
                push_kids(kids, affine, &mut stack);
            }
        }
    }
    // A changed node whose ancestors all stand still: from its parent's placement. One with
    // a changed ancestor is reached from that ancestor's subtree instead.
    for e in &changed_nodes {
        let Ok((_, _, child_of, _)) = nodes.get(e) else {
            continue;
        };
        let mut up = child_of.parent();
        let covered = loop {
            if changed_roots.contains(up) || changed_nodes.contains(up) {
                break true;
            }
            match nodes.get(up) {
                Ok((_, _, c, _)) => up = c.parent(),
                Err(_) => break false,
            }
        };
        if covered {
            continue;
        }
        let parent = child_of.parent();
        let parent_affine = roots
            .get(parent)
            .map(|(_, _, g, _, _)| g.0)
            .or_else(|_| nodes.get(parent).map(|(_, g, _, _)| g.0));
        if let Ok(parent_affine) = parent_affine {
            stack.push((e, parent_affine));
        }
    }
    while let Some((child, parent)) = stack.pop() {
        let Ok((transform, mut global, _, bounded)) = nodes.get_mut(child) else {
            continue;
        };
        let affine = parent * transform.to_affine();
        write(&mut boxes, &mut global, bounded, affine);
        push_children(&children, child, affine, &mut stack);
    }
}

/// Writes a placement where it differs, and with it the entity's bounds where it has a mesh.
fn write(
    boxes: &mut MeshBoxes,
    global: &mut Mut<GlobalTransform>,
    bounded: Bounded,
    affine: DAffine3,
) {
    if !placement_differs(&global.0, &affine) {
        return;
    }
    **global = GlobalTransform(affine);
    if let Some((mesh3d, mut bounds)) = bounded
        && let Some(world) = boxes.world_bounds(mesh3d, &affine)
    {
        bounds.set_if_neq(world);
    }
}

fn push_kids(kids: &Children, affine: DAffine3, stack: &mut Vec<(Entity, DAffine3)>) {
    stack.extend(kids.iter().map(|&c| (c, affine)));
}

fn push_children(
    children: &Query<&Children>,
    entity: Entity,
    affine: DAffine3,
    stack: &mut Vec<(Entity, DAffine3)>,
) {
    if let Ok(kids) = children.get(entity) {
        stack.extend(kids.iter().map(|&c| (c, affine)));
    }
}
