//! Resources: the parameters of a run and its clock. Scratch (neighbour lists) lives in
//! `grid`, apart from this state.

use bevy_ecs::prelude::*;
use glam::DVec2;

use crate::kernel::Wendland;
use crate::scene::Shape;

/// Physical constants of the scene.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct Physics {
    /// D, 1 or 2.
    pub dimension: usize,
    /// g (m/s^2).
    pub gravity: f64,
    /// rho_w (kg/m^3): rho = rho_w d.
    pub water_density: f64,
    pub kernel: Wendland,
}

impl Physics {
    pub fn new(dimension: usize, gravity: f64) -> Self {
        Self {
            dimension,
            gravity,
            water_density: 1000.0,
            kernel: Wendland::new(dimension),
        }
    }
}

/// Numerical parameters of the scene.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct Numerics {
    /// Courant number C of E9.
    pub cfl: f64,
    /// Relative tolerance of the Newton-Raphson solve for rho (E2-E3).
    pub newton_tolerance: f64,
    /// Iteration cap of that solve.
    pub newton_max_iterations: u32,
    /// A speed above which the run is declared unstable (m/s).
    pub max_speed: f64,
}

/// Simulated time and step counter.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct SimClock {
    /// Time of the current state (s): t^n, or t^n + dt/2 between predictor and corrector.
    pub time: f64,
    /// Time at the start of the step in progress.
    pub step_start: f64,
    /// Completed steps.
    pub step: u64,
    /// Size of the step in progress (s).
    pub dt: f64,
    /// Time the step in progress ends at: exactly `next_stop` when it lands there.
    pub step_end: f64,
    /// The step must end no later than this (the next output time or the end time).
    pub next_stop: f64,
}

/// Figures of the last step that the diagnostics and recorder report.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct StepStats {
    /// Newton iterations of the last density solve: the most any particle took.
    pub newton_iterations_max: u32,
    /// Particles whose smoothing length sits at its cap.
    pub capped_particles: usize,
    /// Neighbour list rebuilds forced by h outgrowing the list's skin, all run long.
    pub forced_rebuilds: u64,
}

/// What, where and when, once a run has gone unstable; the first report of a step wins.
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct Instability {
    pub message: Option<String>,
}

impl Instability {
    /// Records `message` unless an earlier stage of this step already reported.
    pub fn report(&mut self, message: impl FnOnce() -> String) {
        if self.message.is_none() {
            self.message = Some(message());
        }
    }
}

/// The walls of the scene as shapes, for keeping fluid out of them.
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct WallGeometry {
    pub shapes: Vec<Shape>,
    bounds: Vec<(DVec2, DVec2)>,
    pub dimension: usize,
    /// How far outside a wall a particle is put back (m).
    pub clearance: f64,
}

impl WallGeometry {
    pub fn new(shapes: Vec<Shape>, dimension: usize, clearance: f64) -> Self {
        let bounds = shapes.iter().map(Shape::bounds).collect();
        Self {
            shapes,
            bounds,
            dimension,
            clearance,
        }
    }

    /// The first wall that contains p.
    pub fn containing(&self, p: DVec2) -> Option<&Shape> {
        let one_d = self.dimension == 1;
        self.shapes
            .iter()
            .zip(&self.bounds)
            .find(|(shape, (lo, hi))| {
                p.x >= lo.x
                    && p.x <= hi.x
                    && (one_d || (p.y >= lo.y && p.y <= hi.y))
                    && shape.contains(p, self.dimension)
            })
            .map(|(shape, _)| shape)
    }
}
