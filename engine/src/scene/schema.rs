//! What a scene file says. Every struct denies unknown fields, so a misspelt key is an
//! error at its line and column rather than a silently ignored setting.

use glam::DVec2;
use serde::{Deserialize, Serialize};

/// The schema version this build reads.
pub const SCENE_VERSION: u32 = 1;

/// A complete simulation set-up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Schema version; must equal [`SCENE_VERSION`].
    pub version: u32,
    /// Name of the case; the default output folder is `runs/<name>/`.
    pub name: String,
    /// D: 1 (a channel, coordinates along x) or 2 (a plan view).
    pub dimension: usize,
    /// g (m/s^2).
    #[serde(default = "default_gravity")]
    pub gravity: f64,
    pub numerics: NumericsSpec,
    /// Water at t = 0; where regions overlap, the first one wins.
    pub fluid: Vec<FluidRegion>,
    /// Walls filled with wall boundary particles (E8); fluid is not placed inside them.
    #[serde(default)]
    pub walls: Vec<Shape>,
    /// Simulated time to run (s).
    pub end_time: f64,
    #[serde(default)]
    pub outputs: Outputs,
}

fn default_gravity() -> f64 {
    9.81
}

/// Numerical parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NumericsSpec {
    /// Lattice spacing dx of the initial particles and the walls (m).
    pub particle_spacing: f64,
    /// h0 / dx.
    #[serde(default = "default_h_over_dx")]
    pub h_over_dx: f64,
    /// Courant number C (E9).
    #[serde(default = "default_cfl")]
    pub cfl: f64,
    /// Relative tolerance of the Newton-Raphson density solve (E2-E3).
    #[serde(default = "default_newton_tolerance")]
    pub newton_tolerance: f64,
    /// Iteration cap of that solve.
    #[serde(default = "default_newton_max_iterations")]
    pub newton_max_iterations: u32,
    /// Cap of h / h0 at thin dry fronts.
    #[serde(default = "default_max_h_ratio")]
    pub max_h_ratio: f64,
    /// Speed (m/s) beyond which the run stops as unstable; default 20 times the largest
    /// initial wave speed sqrt(g d) + |v|.
    #[serde(default)]
    pub max_speed: Option<f64>,
}

fn default_h_over_dx() -> f64 {
    1.2
}
fn default_cfl() -> f64 {
    0.2
}
fn default_newton_tolerance() -> f64 {
    1e-3
}
fn default_newton_max_iterations() -> u32 {
    10
}
fn default_max_h_ratio() -> f64 {
    100.0
}

/// A region of water at rest depth `depth` and uniform velocity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidRegion {
    pub shape: Shape,
    /// Water depth d (m).
    pub depth: f64,
    /// Initial velocity (m/s).
    #[serde(default)]
    pub velocity: DVec2,
}

/// A region of the plane. In 1-D only the x extent counts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Shape {
    /// Axis-aligned box between two corners.
    Box { min: DVec2, max: DVec2 },
    /// Disc (an interval in 1-D).
    Circle { centre: DVec2, radius: f64 },
}

impl Shape {
    /// Whether p is inside, in D dimensions. Boxes are half-open, [min, max), so that
    /// boxes that share a side tile the plane with no lattice site in both or neither.
    pub fn contains(&self, p: DVec2, dimension: usize) -> bool {
        match *self {
            Shape::Box { min, max } => {
                p.x >= min.x && p.x < max.x && (dimension == 1 || (p.y >= min.y && p.y < max.y))
            }
            Shape::Circle { centre, radius } => {
                let d = p - centre;
                let r2 = if dimension == 1 {
                    d.x * d.x
                } else {
                    d.length_squared()
                };
                r2 < radius * radius
            }
        }
    }

    /// Corners of the bounding box.
    pub fn bounds(&self) -> (DVec2, DVec2) {
        match *self {
            Shape::Box { min, max } => (min, max),
            Shape::Circle { centre, radius } => (centre - radius, centre + radius),
        }
    }
}

/// What a run writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Outputs {
    /// Interval of particle frames (s); 0 means the first and last frame only.
    #[serde(default)]
    pub frame_interval: f64,
    /// Interval of gauge samples (s); default the frame interval.
    #[serde(default)]
    pub gauge_interval: Option<f64>,
    /// Point gauges of depth.
    #[serde(default)]
    pub gauges: Vec<Gauge>,
}

impl Default for Outputs {
    fn default() -> Self {
        Self {
            frame_interval: 0.0,
            gauge_interval: None,
            gauges: Vec::new(),
        }
    }
}

/// A named point where depth is sampled.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gauge {
    pub name: String,
    pub position: DVec2,
}
