//! Hierarchy propagation: [`GlobalTransform`] from the [`Transform`]s along bevy's
//! `ChildOf` / `Children` relationship, touching only subtrees where something changed.

use bevy_ecs::change_detection::DetectChanges;
use bevy_ecs::entity::Entity;
use bevy_ecs::hierarchy::{ChildOf, Children};
use bevy_ecs::lifecycle::RemovedComponents;
use bevy_ecs::query::{Changed, Or, With, Without};
use bevy_ecs::system::{Local, Query};
use bevy_ecs::world::{Mut, Ref};
use glam::DAffine3;

use crate::changed::{Rows, may_have_changed, update_rows};
use crate::transform::placement_differs;
use crate::{GlobalTransform, Transform};

/// Writes each entity's [`GlobalTransform`] as its parent's times its own [`Transform`].
///
/// A subtree is recomputed only below an entity whose `Transform` or `ChildOf` changed (or
/// that lost its parent); every other `GlobalTransform` is left unwritten, so its change tick
/// stays old and systems filtering on `Changed<GlobalTransform>` skip it. Only the changed
/// entities are visited (the change filters scan change ticks, not entities), so a still
/// scene costs next to nothing however large.
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
pub fn propagate_transforms(
    scan: Query<(Entity, Ref<Transform>), Without<ChildOf>>,
    changed_roots: Query<Entity, (Without<ChildOf>, Changed<Transform>)>,
    changed_nodes: Query<Entity, (With<ChildOf>, Or<(Changed<Transform>, Changed<ChildOf>)>)>,
    mut leaves: Query<
        (Ref<Transform>, &mut GlobalTransform),
        (Without<ChildOf>, Without<Children>),
    >,
    mut roots: Query<(Entity, Ref<Transform>, &mut GlobalTransform, &Children), Without<ChildOf>>,
    mut nodes: Query<(&Transform, &mut GlobalTransform, &ChildOf)>,
    children: Query<&Children>,
    mut orphaned: RemovedComponents<ChildOf>,
    mut stack: Local<Vec<(Entity, DAffine3)>>,
) {
    stack.clear();
    let mut tables = scan
        .contiguous_iter()
        .expect("Transform is a table component");
    let any_root_moved = tables.any(|(_, transforms)| may_have_changed(transforms));
    // Roots: their own transform; orphans became roots and are recomputed too.
    for e in orphaned.read().filter(|e| !changed_roots.contains(*e)) {
        if let Ok((transform, mut global)) = leaves.get_mut(e) {
            write(&mut global, transform.to_affine());
        } else if let Ok((_, transform, mut global, kids)) = roots.get_mut(e) {
            let affine = transform.to_affine();
            write(&mut global, affine);
            push_kids(kids, affine, &mut stack);
        }
    }
    // The changed roots, in table order: each row's own data, no lookup by entity. Roots
    // without children (most moving things) are walked as slices, row by row.
    if any_root_moved {
        let tables = leaves
            .contiguous_iter_mut()
            .expect("Transform and GlobalTransform are table components");
        for (transforms, globals) in tables {
            let transforms = Rows::new(transforms);
            if !transforms.any {
                continue;
            }
            update_rows(globals, |i, global| {
                if !transforms.changed(i) {
                    return false;
                }
                let new = GlobalTransform(transforms.values[i].to_affine());
                let wrote = placement_differs(&global.0, &new.0);
                if wrote {
                    *global = new;
                }
                wrote
            });
        }
        for (_, transform, mut global, kids) in &mut roots {
            if transform.is_changed() {
                let affine = transform.to_affine();
                write(&mut global, affine);
                push_kids(kids, affine, &mut stack);
            }
        }
    }
    // A changed node whose ancestors all stand still: from its parent's placement. One with
    // a changed ancestor is reached from that ancestor's subtree instead.
    for e in &changed_nodes {
        let Ok((_, _, child_of)) = nodes.get(e) else {
            continue;
        };
        let mut up = child_of.parent();
        let covered = loop {
            if changed_roots.contains(up) || changed_nodes.contains(up) {
                break true;
            }
            match nodes.get(up) {
                Ok((_, _, c)) => up = c.parent(),
                Err(_) => break false,
            }
        };
        if covered {
            continue;
        }
        let parent = child_of.parent();
        let parent_affine = roots
            .get(parent)
            .map(|(_, _, g, _)| g.0)
            .or_else(|_| nodes.get(parent).map(|(_, g, _)| g.0));
        if let Ok(parent_affine) = parent_affine {
            stack.push((e, parent_affine));
        }
    }
    while let Some((child, parent)) = stack.pop() {
        let Ok((transform, mut global, _)) = nodes.get_mut(child) else {
            continue;
        };
        let affine = parent * transform.to_affine();
        write(&mut global, affine);
        push_children(&children, child, affine, &mut stack);
    }
}

fn write(global: &mut Mut<GlobalTransform>, affine: DAffine3) {
    let new = GlobalTransform(affine);
    if placement_differs(&global.0, &new.0) {
        **global = new;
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
