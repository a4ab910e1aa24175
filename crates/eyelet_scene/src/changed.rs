//! Change scans in proportion to what changed: the scene's components keep a bevy *summary
//! tick* per table (`#[component(summary_tick)]`), so a scan over contiguous tables skips
//! every table in which nothing changed without looking at its rows. A still scene of any
//! size then costs one tick comparison per table and column, not per entity. Where
//! something changed, the systems walk the changed tables' rows as slices ([`Rows`],
//! [`RowsMut`]): one tick comparison per row and column and each row's data read in
//! place, cheaper than a query with `Changed<T>` filters fetching every row.

use bevy_ecs::change_detection::{
    ContiguousComponentTicksMut, ContiguousComponentTicksRef, ContiguousMut, ContiguousRef, Tick,
};

/// Whether one column of one table may have changed since the system last ran: `false` only
/// when its summary tick says nothing did (a column without a summary tick always may).
pub(crate) fn may_have_changed<T>(column: ContiguousRef<'_, T>) -> bool {
    let (_, ticks): (&[T], ContiguousComponentTicksRef<'_>) = ContiguousRef::split(column);
    ticks.summary_tick_is_changed() != Some(false)
}

/// One table's column, read: its values and which rows changed since the system last ran.
pub(crate) struct Rows<'w, T> {
    /// The values, in table order.
    pub values: &'w [T],
    changed: &'w [Tick],
    last_run: Tick,
    this_run: Tick,
    /// Whether any row may have changed (the summary tick's answer).
    pub any: bool,
}

impl<'w, T> Rows<'w, T> {
    pub fn new(column: ContiguousRef<'w, T>) -> Self {
        let (values, ticks) = ContiguousRef::split(column);
        Self {
            values,
            changed: ticks.changed(),
            last_run: ticks.last_run(),
            this_run: ticks.this_run(),
            any: ticks.summary_tick_is_changed() != Some(false),
        }
    }

    /// Whether row `i` changed since the system last ran (`Changed<T>` for that row).
    #[inline]
    pub fn changed(&self, i: usize) -> bool {
        self.any && self.changed[i].is_newer_than(self.last_run, self.this_run)
    }
}

/// One table's column, written row by row: its values, and each row marked with
/// [`mark_changed`](Self::mark_changed) gets this run's change tick, as `Mut` gives it. When
/// the rows are dropped the column gets its summary tick if any row was marked. Two columns
/// of one row can be written in one walk, each while the row's data is still in cache.
pub(crate) struct RowsMut<'w, T> {
    /// The values, in table order.
    pub values: &'w mut [T],
    ticks: ContiguousComponentTicksMut<'w>,
    first: Option<usize>,
}

impl<'w, T> RowsMut<'w, T> {
    pub fn new(column: ContiguousMut<'w, T>) -> Self {
        let (values, ticks) = ContiguousMut::bypass_change_detection_split(column);
        Self {
            values,
            ticks,
            first: None,
        }
    }

    /// Gives row `i` this run's change tick (`Changed<T>` sees it from now on).
    #[inline]
    pub fn mark_changed(&mut self, i: usize) {
        let this_run = self.ticks.this_run();
        self.ticks.changed_mut()[i] = this_run;
        self.first.get_or_insert(i);
    }
}

impl<T> Drop for RowsMut<'_, T> {
    fn drop(&mut self) {
        if let Some(i) = self.first {
            // The summary tick (and, with bevy's location tracking, one row's location).
            self.ticks
                .reborrow()
                .slice(i as u32..i as u32 + 1)
                .mark_all_as_changed();
        }
    }
}
