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
            let slack = 1e-9 * (self.abs[i].dot(b.center.abs()) + self.w[i].abs() + r) + 1e-12;
            if d + r < -slack {
                return Class::Out;
            }
            inside &= d - r > slack;
        }
        if inside { Class::In } else { Class::Partial }
    }
}

/// How many frames back a [`Kept`] decision may be compared with.
pub(super) const HISTORY: u64 = 64;

/// How a cell's box decides its members for one eye.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Mode {
    /// Outside the frustum: none in view.
    Out,
    /// Inside, no occluders: all in view, none hidden.
    InOpen,
    /// Inside and hidden: all in view, all hidden.
    HiddenIn,
    /// Across a plane and hidden: each in view or not, all hidden.
    HiddenPartial,
    /// Across a plane, no occluders: each in view or not, none hidden.
    PartialOpen,
    /// Inside or across, and partly covered: each tested against the occluders.
    Covered,
}

/// A decision of a cell's members one by one, kept: the modes, the frame whose frusta it
/// used, and per eye and plane the least distance of any member's test from its threshold
/// (less a rounding margin). While the modes stay, no eye is [`Mode::Covered`], and no
/// plane has moved across the cell by that distance since, every member's answers are the
/// same, and so is the occluded count.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Kept {
    modes: [Mode; 2],
    frame: u64,
    margins: [[f64; 5]; 2],
    occluded: u32,
}

impl Prepared {
    /// [`Prepared::intersects`] (the same arithmetic, so the same answer), also lowering
    /// each of `margins` to its plane's distance from the threshold for `b`, less twice a
    /// rounding margin (for this test's rounding and a later one's); NaN makes it -1.
    fn intersects_with_margins(&self, b: &WorldBounds, margins: &mut [f64; 5]) -> bool {
        let mut inside = true;
        for (i, m) in margins.iter_mut().enumerate() {
            let r = b.half_extents.dot(self.abs[i]);
            let d = self.n[i].dot(b.center) + self.w[i];
            inside &= d >= -r;
            let slack = 1e-9 * (self.abs[i].dot(b.center.abs()) + self.w[i].abs() + r) + 1e-12;
            let margin = (d + r).abs() - 2.0 * slack;
            *m = if margin.is_nan() { -1.0 } else { m.min(margin) };
        }
        inside
    }

    /// Whether every plane of `self` is within `margins` of the same plane of `then`
    /// across the box `b` (whose members' boxes lie inside it), so that no member's test
    /// against it can have changed side.
    fn held(&self, then: &Prepared, b: &WorldBounds, margins: &[f64; 5]) -> bool {
        (0..5).all(|i| {
            let dn = self.n[i] - then.n[i];
            let dw = self.w[i] - then.w[i];
            // The centre's term, then the members' centres' spread and their radii's change
            // (each at most the box's half extents against |dn|).
            let shift = (dn.dot(b.center) + dw).abs() + 2.0 * dn.abs().dot(b.half_extents);
            let slack = 1e-9 * (dn.abs().dot(b.center.abs()) + dw.abs()) + 1e-12;
            shift + slack < margins[i]
        })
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
/// have that answer together), else one by one, unless a [`Kept`] decision still holds.
/// Returns how many are occluded.
pub(super) fn decide_cells(
    frame: &Frame,
    query: &mut Query<MemberItem, With<Visibility>>,
    state: &mut CullState,
) -> u32 {
    let now = state.by_cell_frames;
    state.by_cell_frames += 1;
    let slot = (now % HISTORY) as usize;
    if state.history.len() <= slot {
        state.history.resize(slot + 1, frame.prepared);
    }
    state.history[slot] = frame.prepared;
    let CullState {
        grid,
        classes,
        buffers,
        history,
        ..
    } = state;
    let mut occluded = 0;
    for (cell, class) in classes.iter().enumerate() {
        let cb = grid.cells[cell].bounds();
        let hidden = [0, 1].map(|e| class[e] != Class::Out && buffers[e].hides(&cb));
        let modes = [0, 1].map(
            |e| match (class[e], hidden[e], buffers[e].occluders() == 0) {
                (Class::Out, _, _) => Mode::Out,
                (Class::In, true, _) => Mode::HiddenIn,
                (Class::Partial, true, _) => Mode::HiddenPartial,
                (Class::In, false, true) => Mode::InOpen,
                (Class::Partial, false, true) => Mode::PartialOpen,
                _ => Mode::Covered,
            },
        );
        let uniform = if modes.contains(&Mode::InOpen) {
            Some(true)
        } else if modes
            .iter()
            .all(|m| matches!(m, Mode::Out | Mode::HiddenIn))
        {
            Some(false)
        } else {
            None
        };
        let c = &mut grid.cells[cell];
        let members = c.members.len();
        if uniform == Some(false) && class.contains(&Class::In) {
            occluded += members as u32;
        }
        if uniform.is_some() {
            c.kept = None;
            if uniform == c.uniform {
                continue;
            }
        } else if let Some(k) = c.kept
            && k.modes == modes
            && !modes.contains(&Mode::Covered)
            && now - k.frame < HISTORY
            && (0..2).all(|e| {
                class[e] != Class::Partial
                    || frame.prepared[e].held(
                        &history[(k.frame % HISTORY) as usize][e],
                        &cb,
                        &k.margins[e],
                    )
            })
        {
            occluded += k.occluded;
            continue;
        }
        let mut margins = [[f64::INFINITY; 5]; 2];
        let mut cell_occluded = 0;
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
                    Class::Partial => {
                        frame.prepared[e].intersects_with_margins(bounds, &mut margins[e])
                    }
                });
                let visible =
                    (0..2).any(|e| in_frustum[e] && !hidden[e] && !buffers[e].hides(bounds));
                cell_occluded += u32::from(in_frustum.contains(&true) && !visible);
                visible
            });
            seen.set_if_neq(ViewVisibility(visible));
        }
        occluded += cell_occluded;
        let c = &mut grid.cells[cell];
        c.uniform = uniform;
        // (A member found gone above changed the count: nothing is kept then.)
        c.kept = (uniform.is_none() && c.members.len() == members).then_some(Kept {
            modes,
            frame: now,
            margins,
            occluded: cell_occluded,
        });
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
