//! Change scans in proportion to what changed: the scene's components keep a bevy *summary
//! tick* per table (`#[component(summary_tick)]`), so a scan over contiguous tables skips
//! every table in which nothing changed without looking at its rows. A still scene of any
//! size then costs one tick comparison per table and column, not per entity. Where
//! something changed, the systems iterate with `Changed<T>` filters (sequential, in table
//! order), or, for the roots of a hierarchy, walk the changed tables' rows.

use bevy_ecs::change_detection::{ContiguousComponentTicksRef, ContiguousRef};

/// Whether one column of one table may have changed since the system last ran: `false` only
/// when its summary tick says nothing did (a column without a summary tick always may).
pub(crate) fn may_have_changed<T>(column: ContiguousRef<'_, T>) -> bool {
    let (_, ticks): (&[T], ContiguousComponentTicksRef<'_>) = ContiguousRef::split(column);
    ticks.summary_tick_is_changed() != Some(false)
}
