//! Maximum run-up: the highest bed elevation under any fluid column inside each of the
//! scene's run-up zones, over every step. Every column is water, so on a beach the
//! landward-most column marks the shoreline and its bed is the run-up.

use bevy_ecs::prelude::*;
use serde::{Deserialize, Serialize};
use swesph_engine::components::{BedSample, FluidColumn, Position};
use swesph_engine::scene::{RunupZone, Scene};

use crate::simulation::Simulation;

/// Where and when the water stood highest in a zone.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RunupPoint {
    /// Bed elevation under the column (m).
    pub elevation: f64,
    pub x: f64,
    pub y: f64,
    pub time: f64,
}

/// The maximum run-up of one zone; `reached` is none where water never entered it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Runup {
    pub zone: String,
    pub reached: Option<RunupPoint>,
}

/// The running maxima of a run's zones.
pub struct RunupTracker {
    zones: Vec<RunupZone>,
    dimension: usize,
    best: Vec<Option<RunupPoint>>,
}

impl RunupTracker {
    pub fn new(scene: &Scene) -> Self {
        Self {
            zones: scene.outputs.runup.clone(),
            dimension: scene.dimension,
            best: vec![None; scene.outputs.runup.len()],
        }
    }

    pub fn is_empty(&self) -> bool {
        self.zones.is_empty()
    }

    /// The zones' maxima so far.
    pub fn runup(&self) -> Vec<Runup> {
        (self.zones.iter().zip(&self.best))
            .map(|(z, b)| Runup {
                zone: z.name.clone(),
                reached: *b,
            })
            .collect()
    }
}

impl Simulation {
    /// Takes the fluid's state now into the tracker's maxima.
    pub fn observe_runup(&mut self, tracker: &mut RunupTracker) {
        if tracker.is_empty() {
            return;
        }
        let time = self.clock().time;
        let mut q =
            (self.world).query_filtered::<(&Position, Option<&BedSample>), With<FluidColumn>>();
        for (x, bed) in q.iter(&self.world) {
            let elevation = bed.map_or(0.0, |b| b.0.elevation);
            for (zone, best) in tracker.zones.iter().zip(&mut tracker.best) {
                if best.is_some_and(|b| b.elevation >= elevation)
                    || !zone.region.contains(x.0, tracker.dimension)
                {
                    continue;
                }
                *best = Some(RunupPoint {
                    elevation,
                    x: x.0.x,
                    y: x.0.y,
                    time,
                });
            }
        }
    }
}
