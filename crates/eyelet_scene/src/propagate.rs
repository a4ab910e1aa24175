//! Hierarchy propagation: [`GlobalTransform`] from the [`Transform`]s along bevy's
//! `ChildOf` / `Children` relationship, touching only subtrees where something changed.

use bevy_ecs::change_detection::DetectChanges;
use bevy_ecs::entity::Entity;
use bevy_ecs::hierarchy::{ChildOf, Children};
use bevy_ecs::lifecycle::RemovedComponents;
use bevy_ecs::query::{With, Without};
use bevy_ecs::system::{Local, Query};
use bevy_ecs::world::{Mut, Ref};
use glam::DAffine3;

use crate::{GlobalTransform, Transform};

/// Writes each entity's [`GlobalTransform`] as its parent's times its own [`Transform`].
///
/// A subtree is recomputed only below an entity whose `Transform` or `ChildOf` changed (or
/// that lost its parent); every other `GlobalTransform` is left unwritten, so its change tick
/// stays old and systems filtering on `Changed<GlobalTransform>` skip it.
#[allow(clippy::type_complexity)]
pub fn propagate_transforms(
    mut roots: Query<(Entity, Ref<Transform>, &mut GlobalTransform), Without<ChildOf>>,
    mut nodes: Query<(Ref<Transform>, &mut GlobalTransform, Ref<ChildOf>), With<ChildOf>>,
    children: Query<&Children>,
    mut orphaned: RemovedComponents<ChildOf>,
    mut stack: Local<Vec<(Entity, DAffine3, bool)>>,
) {
    let orphans: Vec<Entity> = orphaned.read().collect();
    for (entity, transform, mut global) in &mut roots {
        let changed = transform.is_changed() || orphans.contains(&entity);
        let affine = transform.to_affine();
        if changed {
            write(&mut global, affine);
        }
        stack.clear();
        push_children(&children, entity, affine, changed, &mut stack);
        while let Some((child, parent, parent_changed)) = stack.pop() {
            let Ok((transform, mut global, child_of)) = nodes.get_mut(child) else {
                continue;
            };
            let changed = parent_changed || transform.is_changed() || child_of.is_changed();
            let affine = if changed {
                let affine = parent * transform.to_affine();
                write(&mut global, affine);
                affine
            } else {
                global.0
            };
            push_children(&children, child, affine, changed, &mut stack);
        }
    }
}

fn write(global: &mut Mut<GlobalTransform>, affine: DAffine3) {
    let new = GlobalTransform(affine);
    if **global != new {
        **global = new;
    }
}

fn push_children(
    children: &Query<&Children>,
    entity: Entity,
    affine: DAffine3,
    changed: bool,
    stack: &mut Vec<(Entity, DAffine3, bool)>,
) {
    if let Ok(kids) = children.get(entity) {
        stack.extend(kids.iter().map(|&c| (c, affine, changed)));
    }
}
