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

/// The scene's gates, and which of the removable ones are gone.
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct Gates {
    pub gates: Vec<Gate>,
    pub removed: Vec<bool>,
}

impl Gates {
    pub fn new(gates: Vec<Gate>) -> Self {
        let removed = vec![false; gates.len()];
        Self { gates, removed }
    }
}

/// Despawns the wall particles of every gate without a slide whose time has come.
pub fn remove_opened_gates(world: &mut World) {
    let time = world.resource::<SimClock>().time;
    let due: Vec<u32> = {
        let gates = world.resource::<Gates>();
        (0..gates.gates.len())
            .filter(|&g| {
                let gate = &gates.gates[g];
                gate.slide.is_none() && !gates.removed[g] && time >= gate.opens_at
            })
            .map(|g| g as u32)
            .collect()
    };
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
    for g in due {
        world.resource_mut::<Gates>().removed[g as usize] = true;
        world.resource_mut::<WallGeometry>().remove_gate(g as usize);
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
    let offsets: Vec<Option<glam::DVec2>> = gates
        .gates
        .iter()
        .map(|g| g.displacement(clock.time))
        .collect();
    for (g, offset) in offsets.iter().enumerate() {
        if let Some(offset) = offset {
            geometry.displace_gate(g, *offset);
        }
    }
    if let Some((anchor, mut x)) = one_table(walls.contiguous_iter_mut().expect("dense query")) {
        (anchor, &mut *x).into_par_iter().for_each(|(anchor, x)| {
            if let Some(Some(offset)) = anchor.gate.map(|g| offsets[g as usize]) {
                x.0 = anchor.rest + offset;
            }
        });
    }
}
