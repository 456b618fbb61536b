//! What a flood or a tsunami reaches, over every step of a run:
//! - the maximum run-up: the highest bed elevation under any fluid column inside each of
//!   the scene's run-up zones. Every column is water, so on a beach the landward-most
//!   column marks the shoreline and its bed is the run-up;
//! - the maximum-depth (inundation) map: at each bed particle, the greatest depth of the
//!   columns nearest to it, written as an ESRI ASCII grid.

use bevy_ecs::prelude::*;
use glam::DVec2;
use serde::{Deserialize, Serialize};
use swesph_engine::bed::{BedFit, BedGrid};
use swesph_engine::components::{BedSample, Density, FluidColumn, Position};
use swesph_engine::resources::Physics;
use swesph_engine::scene::{Raster, RunupZone, Scene};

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

/// The greatest depth seen at each bed particle: every step, each column raises the value
/// of the bed particle nearest to it. Where the bed particles are finer than the fluid
/// columns, some are nobody's nearest and stay without data.
pub struct MaxDepthMap {
    grid: BedGrid,
    /// NaN where no column has been nearest.
    depth: Vec<f64>,
}

impl MaxDepthMap {
    /// The map over the bed particles of `sim`, if its scene asks for one.
    pub fn of(sim: &Simulation) -> Option<Self> {
        let grid = (sim.scene.outputs.max_depth_map)
            .then(|| sim.world.get_resource::<BedFit>())
            .flatten()?
            .grid
            .clone();
        Some(Self {
            depth: vec![f64::NAN; grid.len()],
            grid,
        })
    }

    /// The nearest bed particle to x.
    fn node(&self, x: DVec2) -> usize {
        let g = &self.grid;
        let s = ((x - g.origin) / g.spacing).round();
        let i = s.x.clamp(0.0, (g.nx - 1) as f64) as usize;
        let j = s.y.clamp(0.0, (g.ny - 1) as f64) as usize;
        j * g.nx + i
    }

    /// The map as a raster, one cell per bed particle.
    pub fn raster(&self) -> Raster {
        let g = &self.grid;
        Raster::new(g.nx, g.ny, g.origin, g.spacing, self.depth.clone())
    }
}

impl Simulation {
    /// Takes the fluid's depths now into the map.
    pub fn observe_max_depth(&mut self, map: &mut MaxDepthMap) {
        let rho_w = self.world.resource::<Physics>().water_density;
        let mut q = (self.world).query_filtered::<(&Position, &Density), With<FluidColumn>>();
        for (x, rho) in q.iter(&self.world) {
            let k = map.node(x.0);
            let depth = rho.0 / rho_w;
            let best = &mut map.depth[k];
            if best.is_nan() || *best < depth {
                *best = depth;
            }
        }
    }
}
