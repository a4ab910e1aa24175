//! Change scans in proportion to what changed: the scene's components keep a bevy *summary
//! tick* per table (`#[component(summary_tick)]`), so a scan over contiguous tables skips
//! every table in which nothing changed without looking at its rows. A still scene of any
//! size then costs one tick comparison per table and column, not per entity. Where
//! something changed, the systems iterate with `Changed<T>` filters (sequential, in table
//! order), or, for the few rows of a hierarchy, compare the rows' ticks here.

use bevy_ecs::change_detection::{ContiguousComponentTicksRef, ContiguousRef, Tick};

/// The change ticks of one column of one table, where its summary tick says it changed.
pub(crate) struct Rows<'w> {
    changed: &'w [Tick],
    last_run: Tick,
    this_run: Tick,
}

impl Rows<'_> {
    /// Whether row `i` changed since the system last ran.
    #[inline]
    #[allow(dead_code)]
    pub fn at(&self, i: usize) -> bool {
        self.changed[i].is_newer_than(self.last_run, self.this_run)
    }
}

/// The rows of `column` that may have changed, or `None` when its summary tick says none did
/// (a column without a summary tick is always scanned).
pub(crate) fn rows<'w, T>(column: ContiguousRef<'w, T>) -> Option<Rows<'w>> {
    let (_, ticks): (&[T], ContiguousComponentTicksRef<'w>) = ContiguousRef::split(column);
    if ticks.summary_tick_is_changed() == Some(false) {
        return None;
    }
    Some(Rows {
        changed: ticks.changed(),
        last_run: ticks.last_run(),
        this_run: ticks.this_run(),
    })
}

/// Whether any table's summary tick says one of `columns` changed.
pub(crate) fn any_changed(columns: &[Option<Rows>]) -> bool {
    columns.iter().any(Option::is_some)
}
