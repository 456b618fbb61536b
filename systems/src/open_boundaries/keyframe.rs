//! The open boundaries' section of a keyframe. Particles come and go through the
//! boundaries, so a fresh simulation of the scene has other particle tables than the run
//! had: the section keeps every wall particle's anchor and volume (to rebuild the wall
//! table in its order), each buffer's state and the mass budget, and restoring it
//! rebuilds the fluid and wall tables at the keyframe's sizes before the particles' state
//! is set.

use std::collections::HashMap;

use bevy_ecs::prelude::*;
use glam::DVec2;
use serde::{Deserialize, Serialize};
use swesph_engine::components::{FluidColumn, Volume, WallAnchor, WallParticle, wall_particle};
use swesph_engine::resources::MassBudget;
use swesph_engine::scene::reset_fluid_columns;

use super::OpenBoundaries;

/// What a keyframe keeps of a scene with open boundaries.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct OpenKeyframe {
    /// Fluid columns at the keyframe: the table is rebuilt at this size.
    pub fluid_columns: usize,
    /// x of each wall particle's rest position (m).
    pub wall_rest_x: Vec<f64>,
    /// y of each wall particle's rest position (m).
    pub wall_rest_y: Vec<f64>,
    /// The wall piece of each wall particle; -1 for none.
    pub wall_piece: Vec<i64>,
    /// Each wall particle's volume (m^2; m in 1-D).
    pub wall_volume: Vec<f64>,
    /// Each open boundary's buffer.
    pub buffers: Vec<BufferKeyframe>,
    /// Mass that entered so far (kg).
    pub mass_created: f64,
    /// Mass that left so far (kg).
    pub mass_removed: f64,
    /// Columns that entered so far.
    pub particles_created: u64,
    /// Columns that left so far.
    pub particles_removed: u64,
}

/// One open boundary's buffer between two steps.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct BufferKeyframe {
    /// How far the buffer has moved along the inward normal (m).
    pub offset: f64,
    /// When it was last moved (s).
    pub moved_at: f64,
    /// Its imposed depth (m).
    pub depth: f64,
    /// Its imposed velocity along the inward normal (m/s).
    pub normal_velocity: f64,
    /// Its alpha (E4).
    pub alpha: f64,
    /// How far behind the segment its lattice is filled (m).
    pub filled_to: f64,
    /// Its particles' rows in the wall table (their anchors hold where each rests at
    /// offset 0).
    pub rows: Vec<u32>,
}

type WallRow = (Entity, &'static WallAnchor, &'static Volume);

/// The section as the world holds it now.
pub fn save(world: &mut World) -> OpenKeyframe {
    let fluid_columns = (world.query_filtered::<(), With<FluidColumn>>())
        .iter(world)
        .count();
    let mut q = world.query_filtered::<WallRow, (With<WallParticle>, Without<FluidColumn>)>();
    let mut k = OpenKeyframe {
        fluid_columns,
        ..OpenKeyframe::default()
    };
    let mut rows = HashMap::new();
    for (row, (e, anchor, volume)) in q.iter(world).enumerate() {
        rows.insert(e, row as u32);
        k.wall_rest_x.push(anchor.rest.x);
        k.wall_rest_y.push(anchor.rest.y);
        k.wall_piece.push(anchor.piece.map_or(-1, i64::from));
        k.wall_volume.push(volume.0);
    }
    k.buffers = (world.resource::<OpenBoundaries>()).snapshot(|e| rows[&e]);
    let budget = *world.resource::<MassBudget>();
    (k.mass_created, k.mass_removed) = (budget.created, budget.removed);
    (k.particles_created, k.particles_removed) =
        (budget.particles_created, budget.particles_removed);
    k
}

/// Rebuilds the fluid and wall tables with the keyframe's particle counts and the walls'
/// anchors, in the keyframe's order, and restores the buffers and the mass budget; the
/// driver then sets the particles' state.
pub fn restore(world: &mut World, k: &OpenKeyframe) -> Result<(), String> {
    let n = k.wall_rest_x.len();
    if [k.wall_rest_y.len(), k.wall_piece.len(), k.wall_volume.len()] != [n; 3] {
        return Err("the open boundaries' wall anchors do not match in length".into());
    }
    let mut q = world.query_filtered::<Entity, (With<WallParticle>, Without<FluidColumn>)>();
    let old: Vec<Entity> = q.iter(world).collect();
    for e in old {
        world.despawn(e);
    }
    let walls: Vec<Entity> = (0..n)
        .map(|i| {
            let piece = u32::try_from(k.wall_piece[i]).ok();
            let rest = DVec2::new(k.wall_rest_x[i], k.wall_rest_y[i]);
            // h is the particle state's; the driver sets it with the rest.
            let wall = wall_particle(rest, 0.0, k.wall_volume[i], piece);
            world.spawn(wall).id()
        })
        .collect();
    reset_fluid_columns(world, k.fluid_columns);
    (world.resource_mut::<OpenBoundaries>()).restore(&k.buffers, &walls)?;
    *world.resource_mut::<MassBudget>() = MassBudget {
        created: k.mass_created,
        removed: k.mass_removed,
        particles_created: k.particles_created,
        particles_removed: k.particles_removed,
    };
    Ok(())
}
