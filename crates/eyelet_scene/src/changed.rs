//! Change scans in proportion to what changed: the scene's components keep a bevy *summary
//! tick* per table (`#[component(summary_tick)]`), so a scan over contiguous tables skips
//! every table in which nothing changed without looking at its rows. A still scene of any
//! size then costs one tick comparison per table and column, not per entity. Where
//! something changed, the systems walk the changed tables' rows as slices ([`Rows`],
//! [`update_rows`]): one tick comparison per row and column and each row's data read in
//! place, cheaper than a query with `Changed<T>` filters fetching every row.

use bevy_ecs::change_detection::{ContiguousComponentTicksRef, ContiguousMut, ContiguousRef, Tick};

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

/// Runs `update(row, &mut value)` on every row of one table's column, reading the row's
/// own data only. Each row whose update returns `true` (it wrote the value) gets this run's
/// change tick, and the column its summary tick, as `Mut` gives them.
pub(crate) fn update_rows<T>(
    column: ContiguousMut<'_, T>,
    mut update: impl FnMut(usize, &mut T) -> bool,
) {
    let (values, mut ticks) = ContiguousMut::bypass_change_detection_split(column);
    let this_run = ticks.this_run();
    let mut first = None;
    for (i, (v, t)) in values.iter_mut().zip(ticks.changed_mut()).enumerate() {
        if update(i, v) {
            *t = this_run;
            first.get_or_insert(i);
        }
    }
    if let Some(i) = first {
        // The summary tick (and, with bevy's location tracking, one row's location).
        ticks
            .reborrow()
            .slice(i as u32..i as u32 + 1)
            .mark_all_as_changed();
    }
}
