//! The validation cases as functions: run a scene at a spacing and measure its error
//! against the reference. The validation tests assert on these figures; `swesph bench
//! --validation` tabulates them with the wall time.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use glam::DVec2;
use serde::Serialize;
use swesph_engine::kernel::Wendland;
use swesph_engine::record::ParticleFrame;
use swesph_engine::scene::{BedShape, Elevation, Roughness, Scene, parse_scene};

use crate::analytic::{DamBreak, RadialProfile, Thacker, piston_bore, radial_dam_break_reference};
use crate::metrics::{relative_l1, shepard_sample};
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
    /// Fluid particles at the start times steps, per second of wall time.
    pub particle_steps_per_second: f64,
    /// The case's error figure, as `error_measure` says.
    pub error: f64,
    pub error_measure: Measure,
    /// Relative change of the total mass.
    pub mass_change: f64,
    /// Further figures of the case.
    pub figures: Vec<Figure>,
}

/// A named figure of a validation case.
#[derive(Debug, Clone, Serialize)]
pub struct Figure {
    pub name: String,
    pub value: f64,
    pub unit: &'static str,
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
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Measure {
    pub name: &'static str,
    pub relative: bool,
}

const fn relative(name: &'static str) -> Measure {
    Measure {
        name,
        relative: true,
    }
}

const RELATIVE_L1: Measure = relative("relative L1 depth");

fn figure(name: impl Into<String>, value: f64, unit: &'static str) -> Figure {
    Figure {
        name: name.into(),
        value,
        unit,
    }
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
            figures,
        }
    }
}

/// Ritter's (one fluid region) or Stoker's (two) dam break of `scene` at spacing dx,
/// against the exact solution at the end time, over the 10 m channel.
pub fn dam_break(scene: Scene, dx: f64) -> Result<CaseResult> {
    let scene = apply_overrides(scene, Some(dx), None)?;
    let right = scene.fluid.get(1).and_then(|r| r.depth).unwrap_or(0.0);
    let exact = DamBreak::new(
        scene.gravity,
        5.0,
        scene.fluid[0].depth.unwrap_or(0.0),
        right,
    );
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
    let error = relative_l1(
        &particles,
        |x| exact.depth(x, t),
        (0.0, 10.0),
        (false, right == 0.0),
    );
    let figures = if right == 0.0 {
        vec![figure("front", front, "m")]
    } else {
        Vec::new()
    };
    Ok(run.result(error, RELATIVE_L1, figures))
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
    Ok(run.result(
        error,
        relative("relative L1 depth vs converged FV"),
        vec![figure("L1 vs RPB 2005", 100.0 * against_digitised, "%")],
    ))
}

/// The scenes of the validation table, from the built-in copies.
pub fn builtin_scene((path, text): (&str, &str)) -> Result<Scene> {
    Ok(parse_scene(text, path)?)
}

/// The largest |depth + bed - level| (m) over the particles deeper than 1 mm, and the
/// largest speed (m/s), of the lake at rest `scene` after its end time at spacing dx.
pub fn lake_at_rest(scene: Scene, dx: f64) -> Result<CaseResult> {
    let scene = apply_overrides(scene, Some(dx), None)?;
    let Some(level) = scene.fluid[0].level else {
        bail!("{}: a lake at rest is given by its level", scene.name);
    };
    let t = scene.end_time;
    let mut run = TimedRun::to(scene, t)?;
    let f = &run.frame;
    let (surface, worst) = (0..f.x.len())
        .filter(|&i| f.depth[i] > 1e-3)
        .map(|i| ((f.depth[i] + f.bed[i] - level).abs(), f.x[i]))
        .fold((0.0, f64::NAN), |a, b| if b.0 > a.0 { b } else { a });
    let speed = (0..f.x.len())
        .map(|i| f.vx[i].hypot(f.vy[i]))
        .fold(0.0, f64::max);
    Ok(run.result(
        surface,
        Measure {
            name: "max |surface - level| (m)",
            relative: false,
        },
        vec![
            figure("max |v|", speed, "m/s"),
            figure("worst surface at x", worst, "m"),
        ],
    ))
}

/// Thacker's solution that a scene sets up: the bowl is its one `Bowl` bed shape, and the
/// lens's initial offset X0 follows from the planar surface, whose slope is 2 h0 X0 / a^2.
pub fn thacker_of(scene: &Scene) -> Result<Thacker> {
    let Elevation::Shapes(shapes) = &scene.bed.elevation else {
        bail!("{}: Thacker's case needs an analytic bowl", scene.name);
    };
    let Some((centre, a, h0)) = shapes.iter().find_map(|s| match *s {
        BedShape::Bowl {
            centre,
            radius,
            depth,
        } => Some((centre, radius, depth)),
        _ => None,
    }) else {
        bail!("{}: Thacker's case needs a Bowl bed shape", scene.name);
    };
    let slope = scene.fluid[0].surface_slope.unwrap_or_default();
    let x0 = slope * a * a / (2.0 * h0);
    // 1-D: X(0) = -A; 2-D: X(0) = (A, 0).
    let amplitude = if scene.dimension == 1 { -x0.x } else { x0.x };
    Ok(Thacker::new(
        scene.dimension,
        scene.gravity,
        centre,
        h0,
        a,
        amplitude,
    ))
}

/// Thacker's oscillation (`scene`, at spacing dx) run for `periods` periods: the depth
/// error after the first period (relative L1: 1-D along the channel, 2-D on a 160 x 160
/// grid of SPH-interpolated depths), the shoreline error then, the measured period (mean
/// time between upward zero crossings of the x momentum; two periods or more) and, over
/// more than one period, the error at the end.
pub fn thacker(scene: Scene, dx: f64, periods: usize) -> Result<CaseResult> {
    let exact = thacker_of(&scene)?;
    let period = exact.period();
    let scene = apply_overrides(scene, Some(dx), Some(period))?;
    let started = Instant::now();
    let mut sim = Simulation::new(scene);
    let (mut crossings, mut last) = (Vec::new(), (0.0, 0.0));
    let mut first = None;
    for end in [period, periods as f64 * period] {
        sim.scene.end_time = end;
        while !sim.finished() {
            sim.due_outputs();
            sim.step().map_err(anyhow::Error::msg)?;
            let t = sim.clock().time;
            let px = sim.totals().1.x;
            if last.1 < 0.0 && px >= 0.0 && t > 0.5 * period {
                crossings.push(last.0 + (t - last.0) * (-last.1) / (px - last.1));
            }
            last = (t, px);
        }
        first.get_or_insert_with(|| sim.frame());
    }
    let wall_seconds = started.elapsed().as_secs_f64();
    let frame = sim.frame();
    let first = first.expect("the first period ran");
    let (error, shoreline) = thacker_errors(&first, &exact);
    let (end_error, _) = thacker_errors(&frame, &exact);
    let measured = match (crossings.first(), crossings.last()) {
        (Some(a), Some(b)) if crossings.len() > 1 => (b - a) / (crossings.len() - 1) as f64,
        _ => f64::NAN,
    };
    let mut run = TimedRun {
        sim,
        frame,
        wall_seconds,
    };
    Ok(run.result(
        error,
        relative("relative L1 depth after one period"),
        [
            Some(figure("shoreline error", shoreline, "m")),
            measured
                .is_finite()
                .then(|| figure("period", measured, "s")),
            Some(figure("exact period", period, "s")),
            (periods > 1).then(|| figure("L1 at the end", 100.0 * end_error, "%")),
        ]
        .into_iter()
        .flatten()
        .collect(),
    ))
}

/// Relative L1 depth error and shoreline error (m) of a frame against Thacker's solution.
/// The shoreline error is the largest |r - a| over angular sectors about the exact lens
/// centre (2 in 1-D, 36 in 2-D), r the distance of the sector's furthest wet particle.
fn thacker_errors(f: &ParticleFrame, exact: &Thacker) -> (f64, f64) {
    let t = f.time;
    let centre = exact.lens_centre(t);
    let one_d = exact.dimension == 1;
    let sectors = if one_d { 2 } else { 36 };
    let mut reach = vec![0.0f64; sectors];
    for i in (0..f.x.len()).filter(|&i| f.depth[i] > 1e-6) {
        let d = DVec2::new(f.x[i], f.y[i]) - centre;
        let angle = d.y.atan2(d.x).rem_euclid(std::f64::consts::TAU);
        let s = ((angle / std::f64::consts::TAU * sectors as f64).round() as usize) % sectors;
        reach[s] = reach[s].max(d.length());
    }
    let shore = reach
        .iter()
        .map(|r| (r - exact.a).abs())
        .fold(0.0, f64::max);
    if one_d {
        let particles: Vec<(f64, f64)> = (0..f.x.len()).map(|i| (f.x[i], f.depth[i])).collect();
        let (lo, hi) = (
            exact.centre.x - 2.0 * exact.a,
            exact.centre.x + 2.0 * exact.a,
        );
        let error = relative_l1(
            &particles,
            |x| exact.depth(DVec2::new(x, 0.0), t),
            (lo, hi),
            (true, true),
        );
        return (error, shore);
    }
    let kernel = Wendland::new(2);
    let n = 160;
    let side = 4.0 * exact.a;
    let (mut err, mut total) = (0.0, 0.0);
    for k in 0..n * n {
        let p = exact.centre - DVec2::splat(0.5 * side)
            + side / n as f64 * DVec2::new((k % n) as f64 + 0.5, (k / n) as f64 + 0.5);
        let d = exact.depth(p, t);
        err += (shepard_sample(f, &kernel, 1000.0, p).depth - d).abs();
        total += d;
    }
    (err / total, shore)
}

/// Steady uniform flow down a slope with Manning friction (`scene`, at spacing dx): the
/// mean velocity of the particles in the middle fifth of the sheet at the end time
/// against Manning's v = d^(2/3) S^(1/2) / n; the error is relative.
pub fn normal_flow(scene: Scene, dx: f64) -> Result<CaseResult> {
    let scene = apply_overrides(scene, Some(dx), None)?;
    let depth = scene.fluid[0].depth.unwrap_or_default();
    let slope = match &scene.bed.elevation {
        Elevation::Shapes(shapes) => shapes
            .iter()
            .map(|s| match *s {
                BedShape::Plane { slope, .. } => -slope.x,
                _ => 0.0,
            })
            .sum(),
        _ => 0.0,
    };
    let Some(Roughness::Uniform(n)) = scene.bed.manning else {
        bail!("{}: normal flow needs a uniform Manning n", scene.name);
    };
    let manning = depth.powf(2.0 / 3.0) * slope.sqrt() / n;
    let (lo, hi) = scene.fluid[0].shape.bounds();
    let t = scene.end_time;
    let mut run = TimedRun::to(scene, t)?;
    let f = &run.frame;
    let (a, b) = (lo.x + 0.4 * (hi.x - lo.x), lo.x + 0.6 * (hi.x - lo.x));
    let middle: Vec<usize> = (0..f.x.len())
        .filter(|&i| f.x[i] >= a && f.x[i] < b)
        .collect();
    let v = middle.iter().map(|&i| f.vx[i]).sum::<f64>() / middle.len() as f64;
    let d = middle.iter().map(|&i| f.depth[i]).sum::<f64>() / middle.len() as f64;
    Ok(run.result(
        (v - manning).abs() / manning,
        relative("|v - v_Manning| / v_Manning"),
        vec![
            figure("velocity", v, "m/s"),
            figure("Manning velocity", manning, "m/s"),
            figure("depth", d, "m"),
        ],
    ))
}

/// A piston (the scene's first moving wall, at its path's first speed) pushing into the
/// still water of the scene's first region, at spacing dx: the bore's height above h0
/// and its speed at the end time against the shock relations ([`piston_bore`]). Every
/// step is checked for particles inside a wall; only the steps are timed.
pub fn piston(scene: Scene, dx: f64) -> Result<CaseResult> {
    let scene = apply_overrides(scene, Some(dx), None)?;
    let h0 = scene.fluid[0]
        .depth
        .context("the piston case needs a depth")?;
    let path = scene
        .moving_walls
        .first()
        .context("the piston case needs a moving wall")?
        .path
        .clone();
    let u = path.at(path.0[0].0 + 1e-9).1.x;
    let (h1_exact, speed_exact) = piston_bore(scene.gravity, h0, u);
    let t = scene.end_time;
    let mut sim = Simulation::new(scene);
    let (mut wall_seconds, mut inside) = (0.0, 0);
    while sim.clock().time < t - 1e-12 {
        sim.due_outputs();
        let started = Instant::now();
        sim.step().map_err(anyhow::Error::msg)?;
        wall_seconds += started.elapsed().as_secs_f64();
        let f = sim.frame();
        let walls = sim
            .world
            .resource::<swesph_engine::resources::WallGeometry>();
        inside += (f.x.iter())
            .filter(|&&x| walls.containing(DVec2::new(x, 0.0)).is_some())
            .count();
    }
    let frame = sim.frame();
    let piston_at = path.at(t).0.x;
    // The bore: the furthest column above the mean of the two depths.
    let mid = 0.5 * (h0 + h1_exact);
    let front = (frame.x.iter().zip(&frame.depth))
        .filter(|&(_, &d)| d > mid)
        .map(|(&x, _)| x)
        .fold(f64::NEG_INFINITY, f64::max);
    // The plateau: the middle half between the piston and the bore.
    let (a, b) = (
        piston_at + 0.25 * (front - piston_at),
        front - 0.25 * (front - piston_at),
    );
    let plateau: Vec<f64> = (frame.x.iter().zip(&frame.depth))
        .filter(|&(&x, _)| x > a && x < b)
        .map(|(_, &d)| d)
        .collect();
    let h1 = plateau.iter().sum::<f64>() / plateau.len() as f64;
    let speed = front / t;
    let mut run = TimedRun {
        sim,
        frame,
        wall_seconds,
    };
    Ok(run.result(
        (h1 - h1_exact).abs(),
        Measure {
            name: "|h1 - h1 of the shock relations| (m)",
            relative: false,
        },
        vec![
            figure("bore height error", (h1 - h0) / (h1_exact - h0) - 1.0, ""),
            figure("h1", h1, "m"),
            figure("exact h1", h1_exact, "m"),
            figure("bore speed error", speed / speed_exact - 1.0, ""),
            figure("bore speed", speed, "m/s"),
            figure("exact bore speed", speed_exact, "m/s"),
            figure("particles inside a wall", inside as f64, ""),
        ],
    ))
}

/// A measured surface profile of the solitary-wave benchmark: at t / T, points
/// (x / d, eta / d).
pub struct BeachProfile {
    pub t_over_period: f64,
    pub points: Vec<(f64, f64)>,
}

/// Reads the BP4 laboratory profile files `BP4_Case<case>_t<k>.txt` (two columns,
/// x/d and eta/d) for each k of `times` (t / T) from `dir`.
pub fn beach_profiles(dir: &Path, case: &str, times: &[u32]) -> Result<Vec<BeachProfile>> {
    times
        .iter()
        .map(|&k| {
            Ok(BeachProfile {
                t_over_period: k as f64,
                points: read_profile(&dir.join(format!("BP4_Case{case}_t{k}.txt")))?,
            })
        })
        .collect()
}

/// Run-up law of non-breaking solitary waves (Synolakis 1987):
/// R/d = 2.831 sqrt(cot beta) (H/d)^(5/4).
pub fn runup_law(height_over_depth: f64, cot_beta: f64) -> f64 {
    2.831 * cot_beta.sqrt() * height_over_depth.powf(1.25)
}

/// Waves higher than this (H/d) break on the 1:19.85 beach (BP4_Lab_runup.txt), and
/// the run-up law, which is for non-breaking waves, does not hold.
const BREAKS_ABOVE: f64 = 0.045;

/// The solitary wave on a plane beach (NTHMP BP4) at spacing dx: the maximum run-up R
/// (of the scene's first run-up zone: the highest bed elevation under a column there,
/// over every step) against
/// the run-up law and `lab_runup` (R/d), and the surface at each profile's time against
/// it: mean |eta - eta_lab| / H over the measured points on wet sim ground. The error is
/// R against the law, relative, or against the lab for a breaking wave. x is seaward in
/// the scene, as in the benchmark.
pub fn solitary_beach(
    scene: Scene,
    dx: f64,
    cot_beta: f64,
    lab_runup: f64,
    profiles: &[BeachProfile],
) -> Result<CaseResult> {
    let scene = apply_overrides(scene, Some(dx), None)?;
    let Some(swesph_engine::scene::Wave::Solitary { height, depth, .. }) =
        scene.fluid.first().and_then(|f| f.wave.clone())
    else {
        bail!("the solitary-wave case needs a Solitary wave on its first fluid region");
    };
    let period = (depth / scene.gravity).sqrt();
    let end = scene.end_time;
    let mut tracker = crate::inundation::RunupTracker::new(&scene);
    if tracker.is_empty() {
        bail!("the solitary-wave case needs a run-up zone over its beach");
    }
    let mut sim = Simulation::new(scene);
    let mut wall_seconds = 0.0;
    let mut profile_errors = Vec::new();
    loop {
        // At each frame time, the profiles measured then (to 1 % of T).
        // The frame is read only when one is due, not every step.
        if sim.due_outputs().frame {
            let f = sim.frame();
            let t = sim.clock().time / period;
            for p in (profiles.iter()).filter(|p| (p.t_over_period - t).abs() < 0.01) {
                if !profile_errors.iter().any(|&(k, _)| k == p.t_over_period) {
                    profile_errors.push((p.t_over_period, profile_error(&f, p, depth, height)));
                }
            }
        }
        if sim.clock().time >= end - 1e-12 {
            break;
        }
        let started = Instant::now();
        sim.step().map_err(anyhow::Error::msg)?;
        wall_seconds += started.elapsed().as_secs_f64();
        sim.observe_runup(&mut tracker);
    }
    let reached = tracker.runup()[0]
        .reached
        .context("water never reached the run-up zone")?;
    let runup = reached.elevation;
    let frame = sim.frame();
    let law = runup_law(height / depth, cot_beta);
    let mut run = TimedRun {
        sim,
        frame,
        wall_seconds,
    };
    let mut figures = vec![
        figure("R/d", runup / depth, ""),
        figure("law R/d", law, ""),
        figure("lab R/d", lab_runup, ""),
        figure("R against the lab", runup / depth / lab_runup - 1.0, ""),
        figure("time of the maximum run-up t/T", reached.time / period, ""),
    ];
    for (t, e) in profile_errors {
        figures.push(figure(format!("profile L1/H at t/T {t}"), e, ""));
    }
    Ok(if height / depth <= BREAKS_ABOVE {
        run.result(
            runup / depth / law - 1.0,
            relative("maximum run-up R / R of the run-up law - 1"),
            figures,
        )
    } else {
        run.result(
            runup / depth / lab_runup - 1.0,
            relative("maximum run-up R / R measured - 1 (breaking)"),
            figures,
        )
    })
}

/// Mean |eta - eta_lab| / H over the measured points where the run is wet, eta the
/// surface (depth + bed) linear between the particles, x in units of d.
fn profile_error(f: &ParticleFrame, profile: &BeachProfile, depth: f64, height: f64) -> f64 {
    let mut order: Vec<usize> = (0..f.x.len()).collect();
    order.sort_by(|&a, &b| f.x[a].total_cmp(&f.x[b]));
    let surface: Vec<(f64, f64)> = (order.iter())
        .map(|&i| (f.x[i], f.depth[i] + f.bed[i]))
        .collect();
    let (lo, hi) = (surface[0].0, surface[surface.len() - 1].0);
    let errors: Vec<f64> = (profile.points.iter())
        .map(|&(x, eta)| (x * depth, eta * depth))
        .filter(|&(x, _)| x >= lo && x <= hi)
        .map(|(x, eta)| {
            let k = surface
                .partition_point(|p| p.0 <= x)
                .clamp(1, surface.len() - 1);
            let (a, b) = (surface[k - 1], surface[k]);
            let s = if b.0 > a.0 {
                (x - a.0) / (b.0 - a.0)
            } else {
                0.0
            };
            (a.1 + s * (b.1 - a.1) - eta).abs() / height
        })
        .collect();
    errors.iter().sum::<f64>() / errors.len().max(1) as f64
}
