//! Gates removed at their time (stage 1, `Kinematics`). Sliding gates are moving walls
//! (`wall_motion`).

use bevy_ecs::prelude::*;
use swesph_engine::components::{WallAnchor, WallParticle};
use swesph_engine::resources::{SimClock, WallGeometry};
use swesph_engine::scene::Scene;

/// The gates without a slide, as (wall piece, opening time).
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct RemovableGates(pub Vec<(u32, f64)>);

impl RemovableGates {
    /// The removable gates of `scene`, by wall piece.
    pub fn of(scene: &Scene) -> Self {
        let first = scene.first_gate_piece();
        Self(
            (scene.gates.iter().enumerate())
                .filter(|(_, gate)| gate.slide.is_none())
                .map(|(g, gate)| ((first + g) as u32, gate.opens_at))
                .collect(),
        )
    }
}

/// Despawns the wall particles of every gate whose time has come.
pub fn remove_opened_gates(world: &mut World) {
    let time = world.resource::<SimClock>().time;
    let (gates, geometry) = (
        world.resource::<RemovableGates>(),
        world.resource::<WallGeometry>(),
    );
    let due: Vec<u32> = (gates.0.iter())
        .filter(|&&(k, opens_at)| !geometry.is_removed(k as usize) && time >= opens_at)
        .map(|&(k, _)| k)
        .collect();
    if !due.is_empty() {
        remove_pieces(world, &due);
    }
}

/// Despawns the wall particles of the pieces of `batch`, in table order, and takes the
/// pieces out of the wall geometry.
pub fn remove_pieces(world: &mut World, batch: &[u32]) {
    let mut query = world.query_filtered::<(Entity, &WallAnchor), With<WallParticle>>();
    let doomed: Vec<Entity> = query
        .iter(world)
        .filter(|(_, anchor)| anchor.piece.is_some_and(|k| batch.contains(&k)))
        .map(|(e, _)| e)
        .collect();
    for e in doomed {
        world.despawn(e);
    }
    world.resource_mut::<WallGeometry>().remove(batch);
}
