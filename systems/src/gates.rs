//! Gates (stage 1, `Kinematics`): walls that open during the run. A gate without a slide
//! is removed at its opening time; a sliding gate moves its wall particles, and its shape
//! for the wall contact, by its displacement at that time. Both run before the neighbour
//! grid, so each force evaluation sees the gates where they are.

use bevy_ecs::prelude::*;
use rayon::prelude::*;
use swesph_engine::components::{Position, WallAnchor, WallParticle};
use swesph_engine::resources::{SimClock, WallGeometry};
use swesph_engine::scene::Gate;
use swesph_engine::tables::one_table;

/// The scene's gates; which are gone is the wall geometry's record.
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct Gates(pub Vec<Gate>);

/// Despawns the wall particles of every gate without a slide whose time has come.
pub fn remove_opened_gates(world: &mut World) {
    let time = world.resource::<SimClock>().time;
    let (gates, geometry) = (world.resource::<Gates>(), world.resource::<WallGeometry>());
    let due: Vec<u32> = (0..gates.0.len())
        .filter(|&g| {
            let gate = &gates.0[g];
            gate.slide.is_none() && !geometry.gate_removed(g) && time >= gate.opens_at
        })
        .map(|g| g as u32)
        .collect();
    if due.is_empty() {
        return;
    }
    let mut query = world.query_filtered::<(Entity, &WallAnchor), With<WallParticle>>();
    let doomed: Vec<Entity> = query
        .iter(world)
        .filter(|(_, anchor)| anchor.gate.is_some_and(|g| due.contains(&g)))
        .map(|(e, _)| e)
        .collect();
    for e in doomed {
        world.despawn(e);
    }
    let mut geometry = world.resource_mut::<WallGeometry>();
    for g in due {
        geometry.remove_gate(g as usize);
    }
}

pub type GateParticleQuery<'w, 's> =
    Query<'w, 's, (&'static WallAnchor, &'static mut Position), With<WallParticle>>;

/// Places the wall particles and the contact shape of every sliding gate at its
/// displacement for the current time.
pub fn slide_gates(
    gates: Res<Gates>,
    clock: Res<SimClock>,
    mut geometry: ResMut<WallGeometry>,
    mut walls: GateParticleQuery,
) {
    let t = clock.time;
    for (g, gate) in gates.0.iter().enumerate() {
        if let Some(offset) = gate.displacement(t) {
            geometry.displace_gate(g, offset);
        }
    }
    if let Some((anchor, mut x)) = one_table(walls.contiguous_iter_mut().expect("dense query")) {
        (anchor, &mut *x).into_par_iter().for_each(|(anchor, x)| {
            if let Some(offset) = anchor
                .gate
                .and_then(|g| gates.0[g as usize].displacement(t))
            {
                x.0 = anchor.rest + offset;
            }
        });
    }
}
