//! The loose grid [`cull`](crate::cull) keeps, so that a moving head does not cost a test
//! per entity: each still, visible entity small enough lives in the cell of a 2 m grid that
//! holds its bounds' centre, and every member's box lies inside the cell grown by half an
//! edge on each side (its *loose box*). When the view moves, cull tests the loose boxes:
//! a box wholly outside an eye's frustum is outside for every member, one wholly inside is
//! inside for every member, one hidden behind occluders hides every member; only the members
//! of the cells that straddle a plane (or that occluders partly cover) are tested one by one.
//! A cell whose members were all given the same answer, and get it again, is not visited.
//!
//! Entities whose bounds or visibility changed leave their cell and are *loose*: tested one
//! by one until a frame finds them unchanged, which places them again. So a scene that
//! moves everything every frame keeps no cells, and cull then tests every entity as it
//! would without the grid.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use bevy_ecs::entity::Entity;
use glam::{DVec3, I64Vec3};

use super::by_cell::Kept;
use crate::WorldBounds;

/// A cell's edge, metres: about a room's furniture, so that a room-scale scene has few
/// cells and each of them few members.
pub(crate) const CELL: f64 = 2.0;

/// `at`'s marks: not known to the grid, and loose.
const NONE: u32 = u32::MAX;
const LOOSE: u32 = u32::MAX - 1;

/// One cell: its members and what they were last given together.
pub(crate) struct Cell {
    key: I64Vec3,
    /// The entities placed here.
    pub members: Vec<Entity>,
    /// The radius of the largest member placed since the cell was last empty (it never
    /// shrinks meanwhile, so it bounds every member's radius).
    pub max_radius: f64,
    /// The corners of a box around every member placed since the cell was last empty
    /// (inside the loose box; it never shrinks meanwhile, so it holds every member).
    lo: DVec3,
    hi: DVec3,
    /// `Some(v)`: every member's [`ViewVisibility`](crate::ViewVisibility) is `v`, set
    /// together; `None`: decided one by one, or not yet.
    pub uniform: Option<bool>,
    /// What the last decision of the members one by one left, so that the next can be
    /// skipped while it would give the same answers (see [`Kept`]).
    pub kept: Option<Kept>,
}

impl Cell {
    /// The box that may hold a member's bounds: the cell grown by half its edge each way.
    #[must_use]
    pub fn loose_bounds(&self) -> WorldBounds {
        WorldBounds {
            center: (self.key.as_dvec3() + 0.5) * CELL,
            half_extents: DVec3::splat(CELL),
        }
    }

    /// A box that holds every member's bounds: around the members placed since the cell was
    /// last empty, rounded outwards (so it holds each of them exactly), within the loose box.
    #[must_use]
    pub fn bounds(&self) -> WorldBounds {
        let loose = self.loose_bounds();
        let (lo, hi) = (
            self.lo.max(loose.center - loose.half_extents),
            self.hi.min(loose.center + loose.half_extents),
        );
        if !lo.cmple(hi).all() {
            return loose;
        }
        let center = (lo + hi) * 0.5;
        // The half extents reach both corners from the rounded centre, with room to spare.
        let half = (hi - center).max(center - lo) * (1.0 + 1e-12) + DVec3::splat(1e-12);
        WorldBounds {
            center,
            half_extents: half,
        }
    }
}

/// A hasher for cell keys: three integers mixed by multiplication (SipHash, the default,
/// took most of the time of placing a scene's entities the first time the head moved).
#[derive(Default)]
struct KeyHasher(u64);

impl Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0 ^ (self.0 >> 29)
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }

    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(23) ^ v).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    }

    fn write_i64(&mut self, v: i64) {
        self.write_u64(v as u64);
    }
}

/// The grid: its cells, where each entity is, and the loose entities.
#[derive(Default)]
pub(crate) struct CellGrid {
    pub cells: Vec<Cell>,
    by_key: HashMap<I64Vec3, u32, BuildHasherDefault<KeyHasher>>,
    /// By entity index: its cell and its position among the members, or a mark.
    at: Vec<(u32, u32)>,
    /// The entities tested one by one (in no cell).
    pub loose: Vec<Entity>,
    /// One bit per entity index: loose. A moving scene's entities stay loose, and this is
    /// all [`unplace`](Self::unplace) then reads of each (`at` is 64 times bigger, and cold).
    loose_bits: Vec<u64>,
    /// How many indices are marked loose: `loose` is packed when it holds twice as many
    /// (entries of forgotten entities linger there until packed).
    loose_marked: usize,
    /// How many entities are in cells.
    placed: usize,
}

/// The cell of `bounds` if they may be placed: finite, no half extent over half an edge,
/// and (checked after the division, so rounding cannot break it) inside its loose box.
fn cell_of(bounds: &WorldBounds) -> Option<I64Vec3> {
    let (c, h) = (bounds.center, bounds.half_extents);
    if !(c.is_finite() && h.is_finite() && h.max_element() <= CELL * 0.5) {
        return None;
    }
    let f = (c / CELL).floor();
    // Far beyond any scene (1e15 m), and where i64 would not hold the key.
    if f.abs().max_element() > 1e15 {
        return None;
    }
    let key = f.as_i64vec3();
    let lo = key.as_dvec3() * CELL - CELL * 0.5;
    let hi = (key.as_dvec3() + 1.0) * CELL + CELL * 0.5;
    ((c - h).cmpge(lo).all() && (c + h).cmple(hi).all()).then_some(key)
}

impl CellGrid {
    /// How many entities are in cells.
    #[must_use]
    pub fn placed(&self) -> usize {
        self.placed
    }

    fn slot(&mut self, e: Entity) -> &mut (u32, u32) {
        let i = e.index_u32() as usize;
        if self.at.len() <= i {
            self.at.resize(i + 1, (NONE, 0));
            self.loose_bits.resize(i / 64 + 1, 0);
        }
        &mut self.at[i]
    }

    /// Marks `e`'s index loose or not, in `at` and in `loose_bits`.
    fn mark(&mut self, e: Entity, to: (u32, u32)) {
        *self.slot(e) = to;
        let i = e.index_u32() as usize;
        let bit = 1u64 << (i % 64);
        let was = self.loose_bits[i / 64] & bit != 0;
        if to.0 == LOOSE {
            self.loose_bits[i / 64] |= bit;
        } else {
            self.loose_bits[i / 64] &= !bit;
        }
        match (was, to.0 == LOOSE) {
            (false, true) => self.loose_marked += 1,
            (true, false) => self.loose_marked -= 1,
            _ => {}
        }
    }

    /// Takes `e` out of its cell, if it is in one (the other members keep their answers).
    fn take_out(&mut self, e: Entity) {
        let (cell, pos) = *self.slot(e);
        if cell < LOOSE && self.cells[cell as usize].members.get(pos as usize) == Some(&e) {
            self.drop_member(cell as usize, pos as usize);
        }
    }

    /// `e` changed (its bounds or visibility, or it is new): out of its cell, loose.
    pub fn unplace(&mut self, e: Entity) {
        let i = e.index_u32() as usize;
        if self
            .loose_bits
            .get(i / 64)
            .is_some_and(|w| w & (1 << (i % 64)) != 0)
        {
            return;
        }
        self.take_out(e);
        self.mark(e, (LOOSE, 0));
        self.loose.push(e);
        // Churn (entities spawned and despawned while the view stays) never reaches the
        // full test that packs `loose`: pack it here before it outgrows what is loose.
        if self.loose.len() > 2 * self.loose_marked + 64 {
            self.retain_loose();
        }
    }

    /// `e` is gone (despawned, or no longer has bounds): forgotten.
    pub fn forget(&mut self, e: Entity) {
        let (cell, _) = *self.slot(e);
        if cell == LOOSE {
            // Dropped from `loose` when next walked (see `retain_loose`).
            self.mark(e, (NONE, 0));
        } else {
            self.take_out(e);
        }
    }

    /// Places `e`, loose or unknown, with `bounds` (unchanged this frame): into its cell if
    /// it fits one, else it stays (or becomes) loose. Returns whether it was placed.
    pub fn place(&mut self, e: Entity, bounds: &WorldBounds) -> bool {
        let Some(key) = cell_of(bounds) else {
            if self.slot(e).0 == NONE {
                self.mark(e, (LOOSE, 0));
                self.loose.push(e);
            }
            return false;
        };
        if !self.by_key.contains_key(&key)
            && self.cells.len() >= 64
            && self.cells.len().is_power_of_two()
        {
            self.drop_empty_cells();
        }
        let next = self.cells.len() as u32;
        let cell = *self.by_key.entry(key).or_insert(next);
        if cell == next {
            self.cells.push(Cell {
                key,
                members: Vec::new(),
                max_radius: 0.0,
                lo: DVec3::INFINITY,
                hi: DVec3::NEG_INFINITY,
                uniform: None,
                kept: None,
            });
        }
        let c = &mut self.cells[cell as usize];
        if c.members.is_empty() {
            c.max_radius = 0.0;
            c.lo = DVec3::INFINITY;
            c.hi = DVec3::NEG_INFINITY;
        }
        c.max_radius = c.max_radius.max(bounds.radius());
        c.lo = c.lo.min(bounds.center - bounds.half_extents);
        c.hi = c.hi.max(bounds.center + bounds.half_extents);
        // The newcomer has its own answer, not necessarily the others'.
        c.uniform = None;
        c.kept = None;
        c.members.push(e);
        self.placed += 1;
        let pos = (c.members.len() - 1) as u32;
        self.mark(e, (cell, pos));
        true
    }

    /// Drops the empty cells when they are more than half (things that came to rest in
    /// ever new places, then moved on, would otherwise leave cells behind without end).
    fn drop_empty_cells(&mut self) {
        let empty = self.cells.iter().filter(|c| c.members.is_empty()).count();
        if empty * 2 <= self.cells.len() {
            return;
        }
        self.cells.retain(|c| !c.members.is_empty());
        self.by_key.clear();
        for (i, c) in self.cells.iter().enumerate() {
            self.by_key.insert(c.key, i as u32);
            for (pos, m) in c.members.iter().enumerate() {
                self.at[m.index_u32() as usize] = (i as u32, pos as u32);
            }
        }
    }

    /// Whether `e` is loose (in `loose`, tested one by one).
    #[cfg(test)]
    #[must_use]
    pub fn is_loose(&self, e: Entity) -> bool {
        self.at.get(e.index_u32() as usize).map(|a| a.0) == Some(LOOSE)
    }

    /// Whether `e` is in no cell and not loose: the grid has not seen it.
    #[cfg(test)]
    #[must_use]
    pub fn is_unknown(&self, e: Entity) -> bool {
        self.at
            .get(e.index_u32() as usize)
            .is_none_or(|a| a.0 == NONE)
    }

    /// Whether `e`'s index is in a cell.
    #[must_use]
    pub fn is_placed(&self, e: Entity) -> bool {
        self.at
            .get(e.index_u32() as usize)
            .is_some_and(|a| a.0 < LOOSE)
    }

    /// Drops `loose[i]`, found gone, at the next [`retain_loose`](Self::retain_loose),
    /// leaving its index's mark alone (a new entity may hold the index).
    pub fn drop_loose(&mut self, i: usize) {
        self.loose[i] = Entity::PLACEHOLDER;
    }

    /// Drops from `loose` the entities no longer loose (placed, or forgotten), keeping the
    /// others in order.
    pub fn retain_loose(&mut self) {
        let at = &self.at;
        self.loose.retain(|&e| {
            e != Entity::PLACEHOLDER && at.get(e.index_u32() as usize).map(|a| a.0) == Some(LOOSE)
        });
    }

    /// Forgets that any cell's members were set together (after they were set one by one).
    pub fn forget_uniform(&mut self) {
        for c in &mut self.cells {
            c.uniform = None;
            c.kept = None;
        }
    }

    /// Removes member `pos` of cell `cell` (found gone), keeping `at` right: its index may
    /// already be another entity's, whose mark stays.
    pub fn drop_member(&mut self, cell: usize, pos: usize) {
        let here = (cell as u32, pos as u32);
        // The members' count (and so the occluded count kept) changes.
        self.cells[cell].kept = None;
        let e = self.cells[cell].members.swap_remove(pos);
        self.placed -= 1;
        let i = e.index_u32() as usize;
        if self.at.get(i) == Some(&here) {
            self.mark(e, (NONE, 0));
        }
        if let Some(&moved) = self.cells[cell].members.get(pos) {
            self.at[moved.index_u32() as usize] = here;
        }
    }
}

#[cfg(test)]
mod tests;
