//! The validation cases as functions: run a scene at a spacing and measure its error
//! against the reference. The validation tests assert on these figures; `swesph bench
//! --validation` tabulates them with the wall time.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use glam::DVec2;
use std::borrow::Cow;

use serde::{Deserialize, Serialize};
use swesph_engine::kernel::Wendland;
use swesph_engine::record::ParticleFrame;
use swesph_engine::scene::{BedShape, Elevation, Roughness, Scene, Shape, parse_scene};

use crate::analytic::{DamBreak, RadialProfile, Thacker, piston_bore, radial_dam_break_reference};
use crate::interpolate::shepard_sample;
use crate::metrics::relative_l1;
use crate::run::apply_overrides;
use crate::simulation::Simulation;

mod beach;
mod dam_break;
mod lake;
mod normal_flow;
mod piston;
mod radial;
mod sampson;
mod source_terms;
mod thacker;

pub use beach::*;
pub use dam_break::*;
pub use lake::*;
pub use normal_flow::*;
pub use piston::*;
pub use radial::*;
pub use sampson::*;
pub use source_terms::*;
pub use thacker::*;

/// The figures of one validation run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CaseResult {
    /// The scene's name.
    pub case: String,
    /// dx (m).
    pub particle_spacing: f64,
    /// Fluid columns.
    pub fluid_particles: usize,
    /// Steps.
    pub steps: u64,
    /// Wall time of the run to the end time (s).
    pub wall_seconds: f64,
    /// Fluid particles at the start times steps, per second of wall time.
    pub particle_steps_per_second: f64,
    /// The case's error figure, as `error_measure` says.
    pub error: f64,
    /// What `error` measures.
    pub error_measure: Measure,
    /// Relative change of the total mass.
    pub mass_change: f64,
    /// The safeguards that acted over the run.
    pub safeguards: swesph_engine::resources::Safeguards,
    /// Further figures of the case.
    pub figures: Vec<Figure>,
}

/// A named figure of a validation case.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Figure {
    /// What the figure is.
    pub name: String,
    /// Its value.
    pub value: f64,
    /// Its unit (% for a ratio shown as one).
    pub unit: Cow<'static, str>,
}

impl CaseResult {
    /// The figure called `name`.
    pub fn figure(&self, name: &str) -> Option<f64> {
        self.figures
            .iter()
            .find(|f| f.name == name)
            .map(|f| f.value)
    }
}

/// What a case's error figure measures, and whether it is a ratio (shown in %).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Measure {
    /// What the error is.
    pub name: Cow<'static, str>,
    /// A ratio, shown in %.
    pub relative: bool,
}

const fn relative(name: &'static str) -> Measure {
    Measure {
        name: Cow::Borrowed(name),
        relative: true,
    }
}

const RELATIVE_L1: Measure = relative("relative L1 depth");

fn figure(name: impl Into<String>, value: f64, unit: &'static str) -> Figure {
    Figure {
        name: name.into(),
        value,
        unit: Cow::Borrowed(unit),
    }
}

/// Runs `sim` until `t`, writing nothing.
pub fn advance(sim: &mut Simulation, t: f64) -> Result<()> {
    advance_observed(sim, t, |_| {})
}

/// Runs `sim` until `t`, writing nothing, with `each` called after every step.
pub fn advance_observed(
    sim: &mut Simulation,
    t: f64,
    mut each: impl FnMut(&mut Simulation),
) -> Result<()> {
    while sim.clock().time < t - 1e-12 {
        sim.due_outputs();
        sim.step().map_err(anyhow::Error::msg)?;
        each(sim);
    }
    Ok(())
}

/// A scene run to a time with the wall time measured, and its final frame.
struct TimedRun {
    sim: Simulation,
    frame: ParticleFrame,
    wall_seconds: f64,
}

impl TimedRun {
    fn to(scene: Scene, t: f64) -> Result<Self> {
        Self::observed(Simulation::new(scene), t, |_| {})
    }

    /// `sim` run to `t`, `each` called after every step.
    fn observed(mut sim: Simulation, t: f64, each: impl FnMut(&mut Simulation)) -> Result<Self> {
        let started = Instant::now();
        advance_observed(&mut sim, t, each)?;
        let wall_seconds = started.elapsed().as_secs_f64();
        let frame = sim.frame();
        Ok(Self {
            sim,
            frame,
            wall_seconds,
        })
    }

    fn result(&mut self, error: f64, error_measure: Measure, figures: Vec<Figure>) -> CaseResult {
        let (mass, _) = self.sim.totals();
        let initial = self.sim.spawned.fluid_mass;
        let (particles, steps) = (self.sim.spawned.fluid_particles, self.sim.clock().step);
        CaseResult {
            case: self.sim.scene.name.clone(),
            particle_spacing: self.sim.scene.numerics.particle_spacing,
            fluid_particles: particles,
            steps,
            wall_seconds: self.wall_seconds,
            particle_steps_per_second: (particles as f64 * steps as f64) / self.wall_seconds,
            error,
            error_measure,
            mass_change: (mass - initial).abs() / initial,
            safeguards: *self.sim.world.resource(),
            figures,
        }
    }
}

/// A profile of two columns (x and a value: a digitised depth, a measured surface),
/// separated by a comma or white space, sorted by x.
pub fn read_profile(path: &Path) -> Result<Vec<(f64, f64)>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("{}", path.display()))?;
    let mut points = Vec::new();
    for (n, line) in text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
    {
        let parse = || -> Option<(f64, f64)> {
            let mut v = line.split(|c: char| c == ',' || c.is_whitespace());
            let mut next = || v.find(|s| !s.is_empty())?.parse().ok();
            Some((next()?, next()?))
        };
        points.push(
            parse()
                .with_context(|| format!("{}:{}: expected two numbers", path.display(), n + 1))?,
        );
    }
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(points)
}

/// The scenes of the validation table, from the built-in copies.
pub fn builtin_scene((path, text): (&str, &str)) -> Result<Scene> {
    Ok(parse_scene(text, path)?)
}
