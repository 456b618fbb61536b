//! The validation cases as functions: run a scene at a spacing and measure its error
//! against the reference. The validation tests assert on these figures; `swesph bench
//! --validation` tabulates them with the wall time.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use serde::Serialize;
use swesph_engine::record::ParticleFrame;
use swesph_engine::scene::{Scene, parse_scene};

use crate::analytic::{DamBreak, RadialProfile, radial_dam_break_reference};
use crate::metrics::relative_l1;
use crate::run::apply_overrides;
use crate::simulation::Simulation;

/// The figures of one validation run.
#[derive(Debug, Clone, Serialize)]
pub struct CaseResult {
    pub case: String,
    pub particle_spacing: f64,
    pub fluid_particles: usize,
    pub steps: u64,
    pub wall_seconds: f64,
    /// Relative L1 depth error at the end time.
    pub error: f64,
    /// Relative change of the total mass.
    pub mass_change: f64,
    /// Position of the dry front (m): the right-most particle deeper than 1e-6 m (Ritter).
    pub front: Option<f64>,
    /// Relative L1 against the digitised Rodriguez-Paz & Bonet profile (radial case).
    pub digitised_error: Option<f64>,
}

/// Runs `sim` until `t`, writing nothing.
pub fn advance(sim: &mut Simulation, t: f64) -> Result<()> {
    while sim.clock().time < t - 1e-12 {
        sim.due_outputs();
        sim.step().map_err(anyhow::Error::msg)?;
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
        let started = Instant::now();
        let mut sim = Simulation::new(scene);
        advance(&mut sim, t)?;
        let wall_seconds = started.elapsed().as_secs_f64();
        let frame = sim.frame();
        Ok(Self {
            sim,
            frame,
            wall_seconds,
        })
    }

    fn result(
        &mut self,
        error: f64,
        front: Option<f64>,
        digitised_error: Option<f64>,
    ) -> CaseResult {
        let (mass, _) = self.sim.totals();
        let initial = self.sim.spawned.fluid_mass;
        CaseResult {
            case: self.sim.scene.name.clone(),
            particle_spacing: self.sim.scene.numerics.particle_spacing,
            fluid_particles: self.sim.spawned.fluid_particles,
            steps: self.sim.clock().step,
            wall_seconds: self.wall_seconds,
            error,
            mass_change: (mass - initial).abs() / initial,
            front,
            digitised_error,
        }
    }
}

/// Ritter's (one fluid region) or Stoker's (two) dam break of `scene` at spacing dx,
/// against the exact solution at the end time, over the 10 m channel.
pub fn dam_break(scene: Scene, dx: f64) -> Result<CaseResult> {
    let scene = apply_overrides(scene, Some(dx), None)?;
    let right = scene.fluid.get(1).map_or(0.0, |r| r.depth);
    let exact = DamBreak::new(scene.gravity, 5.0, scene.fluid[0].depth, right);
    let t = scene.end_time;
    let mut run = TimedRun::to(scene, t)?;
    let particles: Vec<(f64, f64)> = run
        .frame
        .x
        .iter()
        .copied()
        .zip(run.frame.depth.iter().copied())
        .collect();
    let front = particles
        .iter()
        .filter(|p| p.1 > 1e-6)
        .map(|p| p.0)
        .fold(f64::NEG_INFINITY, f64::max);
    let error = relative_l1(&particles, |x| exact.depth(x, t), (0.0, 10.0), right == 0.0);
    Ok(run.result(error, (right == 0.0).then_some(front), None))
}

/// Mean depth of the particles in the ring [r - w/2, r + w/2), optionally only those in
/// sector k of `sectors` equal angular sectors.
pub fn ring_mean(
    frame: &ParticleFrame,
    r: f64,
    w: f64,
    sector: Option<(usize, usize)>,
) -> Option<f64> {
    let (mut sum, mut n) = (0.0, 0usize);
    for i in 0..frame.x.len() {
        if (frame.x[i].hypot(frame.y[i]) - r).abs() * 2.0 >= w {
            continue;
        }
        if let Some((k, sectors)) = sector {
            let angle = frame.y[i]
                .atan2(frame.x[i])
                .rem_euclid(std::f64::consts::TAU);
            if (angle / std::f64::consts::TAU * sectors as f64) as usize != k {
                continue;
            }
        }
        sum += frame.depth[i];
        n += 1;
    }
    (n > 0).then(|| sum / n as f64)
}

/// Relative L1 of the ring-averaged profile (rings 2 dx wide) against a converged
/// solution over r in [0, 2.5] m.
pub fn radial_error(frame: &ParticleFrame, fv: &RadialProfile, k: usize, dx: f64) -> f64 {
    let n = 500;
    let dr = 2.5 / n as f64;
    let (mut err, mut total) = (0.0, 0.0);
    for s in 0..n {
        let r = (s as f64 + 0.5) * dr;
        let exact = fv.depth(k, r);
        err += (ring_mean(frame, r, 2.0 * dx, None).unwrap_or(0.0) - exact).abs();
        total += exact;
    }
    err / total
}

/// A digitised profile (x along y = 0, depth), sorted by x.
pub fn read_profile(path: &Path) -> Result<Vec<(f64, f64)>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("{}", path.display()))?;
    let mut points = Vec::new();
    for (n, line) in text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
    {
        let parse = || -> Option<(f64, f64)> {
            let (x, d) = line.split_once(',')?;
            Some((x.trim().parse().ok()?, d.trim().parse().ok()?))
        };
        points.push(
            parse().with_context(|| format!("{}:{}: expected x, depth", path.display(), n + 1))?,
        );
    }
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(points)
}

/// Relative L1 of the ring-averaged profile against a digitised one, by the trapezoid
/// rule over its points.
pub fn digitised_error(frame: &ParticleFrame, reference: &[(f64, f64)], dx: f64) -> f64 {
    let sph: Vec<f64> = reference
        .iter()
        .map(|&(x, _)| ring_mean(frame, x.abs(), 2.0 * dx, None).unwrap_or(0.0))
        .collect();
    let (mut err, mut total) = (0.0, 0.0);
    for k in 1..reference.len() {
        let w = 0.5 * (reference[k].0 - reference[k - 1].0);
        err += w * ((sph[k] - reference[k].1).abs() + (sph[k - 1] - reference[k - 1].1).abs());
        total += w * (reference[k].1 + reference[k - 1].1);
    }
    err / total
}

/// The converged axisymmetric solution of the radial dam break at `times`.
pub fn radial_reference(times: &[f64]) -> RadialProfile {
    radial_dam_break_reference(9.81, 0.5, 1.0, 3.0, 3000, times)
}

/// The radial dam break at spacing dx to t = 0.3 s against the converged solution and
/// the digitised profile in `reference_dir` (cyl_dam_t03.csv).
pub fn radial_dam_break(
    scene: Scene,
    dx: f64,
    fv: &RadialProfile,
    reference_dir: &Path,
) -> Result<CaseResult> {
    let scene = apply_overrides(scene, Some(dx), Some(0.3))?;
    let mut run = TimedRun::to(scene, 0.3)?;
    let digitised = read_profile(&reference_dir.join("cyl_dam_t03.csv"))?;
    let error = radial_error(&run.frame, fv, fv.depths.len() - 1, dx);
    let against_digitised = digitised_error(&run.frame, &digitised, dx);
    Ok(run.result(error, None, Some(against_digitised)))
}

/// The scenes of the validation table, from the built-in copies.
pub fn builtin_scene((path, text): (&str, &str)) -> Result<Scene> {
    Ok(parse_scene(text, path)?)
}
