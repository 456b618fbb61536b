//! The columns' global rows through an exchange at the open boundaries on several ranks
//! (E15). One process's rows change as columns leave, each leaving column's row taken
//! by the table's last (the order `World::despawn` leaves), and as columns come, at the
//! end; every rank follows them for the columns it holds, so that the global rows stay
//! one process's rows.

use std::collections::HashMap;

use bevy_ecs::prelude::*;
use glam::DVec2;
use swesph_engine::components::{FluidColumn, Position};

use super::Ranks;

/// Each local column's global row and whether this rank owns it, through an exchange.
pub struct Renumbering {
    rows: HashMap<Entity, (u64, bool)>,
    columns: u64,
}

impl Renumbering {
    /// The rows as they stand, where the run is on ranks.
    pub fn of(world: &mut World) -> Option<Self> {
        let ranks = world.get_resource::<Ranks>()?;
        let (global, owned, columns) = (ranks.global.clone(), ranks.owned.clone(), ranks.columns);
        let mut q = world.query_filtered::<Entity, With<FluidColumn>>();
        let rows = (q.iter(world).enumerate())
            .map(|(i, e)| (e, (global[i], owned[i])))
            .collect();
        Some(Self { rows, columns })
    }

    /// Of the columns that left here (`gone`: entity, place and mass, in table order),
    /// every rank's own, in one process's order, with their rows as they were; their rows
    /// are then taken as one process's removals take them. Every rank calls it at once.
    pub fn leave(
        &mut self,
        world: &World,
        gone: &[(Entity, DVec2, f64)],
    ) -> Vec<(u64, DVec2, f64)> {
        let mine = (gone.iter())
            .filter(|(e, ..)| self.rows[e].1)
            .map(|&(e, x, m)| (self.rows[&e].0, [x.x, x.y, m]))
            .collect();
        let entities: Vec<Entity> = gone.iter().map(|&(e, ..)| e).collect();
        self.forget(&entities);
        let all = world.resource::<Ranks>().all_by_row(mine);
        let rows: Vec<u64> = all.iter().map(|&(row, _)| row).collect();
        self.remove_rows(&rows);
        all.iter()
            .map(|(row, v)| (*row, DVec2::new(v[0], v[1]), v[2]))
            .collect()
    }

    /// Drops the columns despawned here from the record.
    pub fn forget(&mut self, gone: &[Entity]) {
        for e in gone {
            self.rows.remove(e).expect("a column held here");
        }
    }

    /// Takes the rows of the columns one process removes, `rows` in the order it removes
    /// them, each row then taken by the table's last.
    pub fn remove_rows(&mut self, rows: &[u64]) {
        // Where each row of the removals' start is now, where it moved.
        let mut now_of: HashMap<u64, u64> = HashMap::new();
        let mut from_at: HashMap<u64, u64> = HashMap::new();
        for &from in rows {
            let row = now_of.remove(&from).unwrap_or(from);
            let last = self.columns - 1;
            let last_from = from_at.remove(&last).unwrap_or(last);
            if row != last {
                now_of.insert(last_from, row);
                from_at.insert(row, last_from);
            }
            self.columns -= 1;
        }
        for (row, _) in self.rows.values_mut() {
            *row = now_of.get(row).copied().unwrap_or(*row);
        }
    }

    /// The row and ownership a column held here had before it left (in [`Self::leave`]).
    pub fn row_of(&self, e: Entity) -> (u64, bool) {
        self.rows[&e]
    }

    /// The columns now.
    pub fn columns(&self) -> u64 {
        self.columns
    }

    /// Makes room for `n` columns at the table's end, as one process spawns them; this
    /// rank spawns those of them it holds with [`Self::came_as`].
    pub fn grow(&mut self, n: u64) {
        self.columns += n;
    }

    /// A column spawned here at global row `row`, owned here or not.
    pub fn came_as(&mut self, e: Entity, row: u64, owned: bool) {
        self.rows.insert(e, (row, owned));
    }

    /// Columns every rank spawned at the table's end, in order: each owned by the rank
    /// whose region holds it; whether this rank owns each.
    pub fn came(&mut self, world: &World, spawned: &[Entity]) -> Vec<bool> {
        let ranks = world.resource::<Ranks>();
        let me = ranks.transport.rank();
        (spawned.iter())
            .map(|&e| {
                let x = world.get::<Position>(e).expect("a column").0;
                let owned = ranks.regions.owner(x) == me;
                self.rows.insert(e, (self.columns, owned));
                self.columns += 1;
                owned
            })
            .collect()
    }

    /// The ranks' record of the local columns, in table order, after the exchange.
    pub fn finish(self, world: &mut World) {
        let mut q = world.query_filtered::<Entity, With<FluidColumn>>();
        let (global, owned) = (q.iter(world)).map(|e| self.rows[&e]).unzip();
        let mut ranks = world.resource_mut::<Ranks>();
        (ranks.global, ranks.owned, ranks.columns) = (global, owned, self.columns);
    }
}
