//! The full test by cells of the loose grid ([`cells`](super::cells)): each cell's box
//! against both frusta and the occlusion buffers decides its members together where it can,
//! one by one where it cannot; the loose entities are tested one by one.

use bevy_ecs::change_detection::{DetectChanges, DetectChangesMut};
use bevy_ecs::query::With;
use bevy_ecs::system::Query;

use super::{
    CullItem, CullState, Frame, MemberItem, Prepared, ViewVisibility, Visibility, in_view,
};
use crate::WorldBounds;

/// A box against one eye's frustum.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Class {
    /// Wholly outside a plane: so is every box inside it.
    Out,
    /// Wholly inside every plane: so is every box inside it.
    In,
    /// Neither, or not known (odd numbers).
    Partial,
}

impl Prepared {
    /// Where `b` lies, with a margin far above the rounding of [`Prepared::intersects`]
    /// for any box inside `b`, so that `Out` and `In` are its answers for each of them.
    pub(super) fn classify(&self, b: &WorldBounds) -> Class {
        let mut inside = true;
        for i in 0..5 {
            let r = b.half_extents.dot(self.abs[i]);
            let d = self.n[i].dot(b.center) + self.w[i];
            if !(d.is_finite() && r.is_finite()) {
                return Class::Partial;
            }
            let slack = 1e-9 * (self.n[i].abs().dot(b.center.abs()) + self.w[i].abs() + r) + 1e-12;
            if d + r < -slack {
                return Class::Out;
            }
            inside &= d - r > slack;
        }
        if inside { Class::In } else { Class::Partial }
    }
}

/// The first part of the full test by cells: each cell's box against both frusta, the
/// loose entities' frustum answers, and the occluder candidates (loose entities, and the
/// members of cells in view near enough for their largest to be one).
pub(super) fn classify_and_collect(frame: &Frame, query: &Query<CullItem>, state: &mut CullState) {
    let CullState {
        in_frustum,
        candidates,
        grid,
        classes,
        ..
    } = state;
    classes.clear();
    classes.extend(grid.cells.iter().map(|c| {
        let b = c.bounds();
        frame.prepared.map(|f| f.classify(&b))
    }));
    in_frustum.clear();
    candidates.clear();
    for &e in &grid.loose {
        let Ok((_, visibility, bounds, _, drawn)) = query.get(e) else {
            in_frustum.push([false; 2]);
            continue;
        };
        let seen = in_view(&visibility, &bounds, &frame.prepared);
        in_frustum.push(seen);
        if let Some(c) = frame.candidate(seen != [false; 2], &bounds, drawn) {
            candidates.push(c);
        }
    }
    if !frame.settings.enabled {
        return;
    }
    let head = frame.view.head_position();
    let min = frame.settings.min_occluder_size;
    for (cell, class) in grid.cells.iter().zip(classes.iter()) {
        if *class == [Class::Out; 2] || cell.members.is_empty() {
            continue;
        }
        let far = cell.bounds().distance_to(head).max(frame.view.near);
        if cell.max_radius < min * far * (1.0 - 1e-9) {
            continue;
        }
        for &m in &cell.members {
            let Ok((_, visibility, bounds, _, drawn)) = query.get(m) else {
                continue;
            };
            let seen = in_view(&visibility, &bounds, &frame.prepared);
            if let Some(c) = frame.candidate(seen != [false; 2], &bounds, drawn) {
                candidates.push(c);
            }
        }
    }
}

/// Decides each cell's members: together where the cell's box is outside, hidden, or
/// inside and uncovered for the eyes that matter (not visited at all when they already
/// have that answer together), else one by one. Returns how many are occluded.
pub(super) fn decide_cells(
    frame: &Frame,
    query: &mut Query<MemberItem, With<Visibility>>,
    state: &mut CullState,
) -> u32 {
    let CullState {
        grid,
        classes,
        buffers,
        ..
    } = state;
    let mut occluded = 0;
    for (cell, class) in classes.iter().enumerate() {
        let cb = grid.cells[cell].bounds();
        let hidden = [0, 1].map(|e| class[e] != Class::Out && buffers[e].hides(&cb));
        let open = [0, 1].map(|e| class[e] == Class::In && buffers[e].occluders() == 0);
        let shut = [0, 1].map(|e| class[e] == Class::Out || (hidden[e] && class[e] == Class::In));
        let uniform = if open.contains(&true) {
            Some(true)
        } else if shut == [true; 2] {
            Some(false)
        } else {
            None
        };
        let members = grid.cells[cell].members.len();
        if uniform == Some(false) && class.contains(&Class::In) {
            occluded += members as u32;
        }
        if uniform.is_some() && uniform == grid.cells[cell].uniform {
            continue;
        }
        for pos in (0..members).rev() {
            let m = grid.cells[cell].members[pos];
            let Ok((bounds, mut seen)) = query.get_mut(m) else {
                grid.drop_member(cell, pos);
                continue;
            };
            let visible = uniform.unwrap_or_else(|| {
                let in_frustum = [0, 1].map(|e| match class[e] {
                    Class::Out => false,
                    Class::In => true,
                    Class::Partial => frame.prepared[e].intersects(bounds),
                });
                let visible =
                    (0..2).any(|e| in_frustum[e] && !hidden[e] && !buffers[e].hides(bounds));
                occluded += u32::from(in_frustum.contains(&true) && !visible);
                visible
            });
            seen.set_if_neq(ViewVisibility(visible));
        }
        grid.cells[cell].uniform = uniform;
    }
    occluded
}

/// Decides the loose entities one by one, then places those that stayed still this frame.
/// Returns how many are occluded.
pub(super) fn decide_loose(query: &mut Query<CullItem>, state: &mut CullState) -> u32 {
    let CullState {
        in_frustum,
        grid,
        buffers,
        ..
    } = state;
    let mut occluded = 0;
    for (&e, in_frustum) in grid.loose.iter().zip(in_frustum.iter()) {
        let Ok((_, _, bounds, mut seen, _)) = query.get_mut(e) else {
            continue;
        };
        let in_view = in_frustum.contains(&true);
        let visible = (0..2).any(|e| in_frustum[e] && !buffers[e].hides(&bounds));
        occluded += u32::from(in_view && !visible);
        seen.set_if_neq(ViewVisibility(visible));
    }
    // (The walk above used `loose` as it was; placing changes it.)
    for i in 0..grid.loose.len() {
        let e = grid.loose[i];
        match query.get(e) {
            Ok((_, visibility, bounds, _, _)) => {
                if !(bounds.is_changed() || visibility.is_changed()) {
                    if *visibility == Visibility::Visible {
                        grid.place(e, &bounds);
                    } else {
                        grid.forget(e);
                    }
                }
            }
            Err(_) => grid.drop_loose(i),
        }
    }
    grid.retain_loose();
    occluded
}
