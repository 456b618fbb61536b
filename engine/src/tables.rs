//! Borrowing an archetype's components as contiguous slices.
//!
//! Fluid columns and wall particles each live in one table (they are spawned with fixed
//! bundles), so a contiguous query yields at most one set of slices, and the row of a
//! particle in those slices is its index in the neighbour lists.
//!
//! Systems write those slices through `bypass_change_detection`: every particle's state
//! changes at every step, so bevy's change ticks would only mark all of them, a write per
//! particle and column on the step's own thread, and nothing reads them (radial dam
//! break at 40,000 particles on 2 threads: integration 0.40 -> 0.28 ms per step).

/// The single table of a contiguous query, or `None` when the archetype has no entities.
pub fn one_table<T>(mut tables: impl Iterator<Item = T>) -> Option<T> {
    let first = tables.next();
    assert!(
        tables.next().is_none(),
        "a particle archetype must live in a single table"
    );
    first
}
