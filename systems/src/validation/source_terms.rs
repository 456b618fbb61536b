//! The source terms of E13 against exact solutions: Coriolis's inertial circle, a closed
//! basin tilted by the wind or by a pressure gradient, and Proudman's forced rise under
//! a moving low, Rossby's adjustment of a step, and the reflection of a damping zone. (Sampson's bowl, the linear
//! drag's case, is `sampson.rs`.)

use super::*;
use crate::analytic::Rossby;
use crate::source_terms::{AtmosphericPressure, Coriolis, Wind};
use swesph_engine::scene::{SourceTerm, Wave};

/// Runs `sim` to its end, calling `each` after every step.
fn run_observed(sim: Simulation, each: impl FnMut(&mut Simulation)) -> Result<TimedRun> {
    let end = sim.scene.end_time;
    TimedRun::observed(sim, end, each)
}

/// The inertial circle (`scene`: a free patch set moving at u0 under `Coriolis`, at
/// spacing dx): its centre of mass against the circle of radius u0 / f about the point
/// u0 / f to its right, turning at f. The error is the radius's worst relative error
/// over the run; the period, from the angle turned, is a figure.
pub fn inertial_circle(scene: Scene, dx: f64) -> Result<CaseResult> {
    let u0 = scene.fluid[0].velocity;
    let scene = apply_overrides(scene, Some(dx), None)?;
    let name = scene.name.clone();
    let mut sim = Simulation::new(scene);
    let f = (sim.world.get_resource::<Coriolis>())
        .with_context(|| format!("{name}: the inertial circle needs Coriolis"))?
        .0;
    let (radius, period) = (u0.length() / f.abs(), std::f64::consts::TAU / f.abs());
    // f > 0 turns right: the centre lies u0 / f to the right of the start.
    let centre = sim.centre_of_mass() - u0.perp() / f;
    let angle_of = |r: DVec2| r.y.atan2(r.x);
    let (mut turned, mut last, mut worst) = (0.0, angle_of(sim.centre_of_mass() - centre), 0.0f64);
    let mut run = run_observed(sim, |sim| {
        let r = sim.centre_of_mass() - centre;
        worst = worst.max((r.length() / radius - 1.0).abs());
        let now = angle_of(r);
        let turn = (now - last + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        (turned, last) = (turned + turn, now);
    })?;
    let measured = std::f64::consts::TAU * run.sim.clock().time / f64::abs(turned);
    Ok(run.result(
        worst,
        relative("worst |r / (u0 / f) - 1| of the centre of mass"),
        vec![
            figure("period error", 100.0 * (measured / period - 1.0).abs(), "%"),
            figure("radius", radius, "m"),
        ],
    ))
}

/// The surface's slope and mean by least squares over the columns of the frame between
/// `lo` and `hi` (m).
fn surface_fit(f: &ParticleFrame, (lo, hi): (f64, f64)) -> (f64, f64) {
    let inner: Vec<(f64, f64)> = (0..f.x.len())
        .filter(|&i| f.x[i] > lo && f.x[i] < hi)
        .map(|i| (f.x[i], f.depth[i] + f.bed[i]))
        .collect();
    let n = inner.len() as f64;
    let (mx, my) = (inner.iter()).fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.1 / n));
    let (sxy, sxx) = inner.iter().fold((0.0, 0.0), |(a, b), p| {
        (a + (p.0 - mx) * (p.1 - my), b + (p.0 - mx).powi(2))
    });
    (sxy / sxx, my)
}

/// A closed 1-D basin over a flat bed tilted by its source terms (`scene`, at spacing
/// dx), run to its end: the surface's slope by least squares over the water 1 m or more
/// from its ends, against d eta / dx = tau / (rho_w g d) - (d p_a / dx) / (rho_w g), d
/// the mean depth there (a wind set-up, an inverse barometer, or both).
pub fn tilted_basin(scene: Scene, dx: f64) -> Result<CaseResult> {
    let Shape::Box { min, max } = scene.fluid[0].shape else {
        bail!("{}: a tilted basin is a Box of water", scene.name);
    };
    let scene = apply_overrides(scene, Some(dx), None)?;
    let mut run = run_observed(Simulation::new(scene), |_| {})?;
    let (slope, depth) = surface_fit(&run.frame, (min.x + 1.0, max.x - 1.0));
    let (world, t) = (&run.sim.world, run.frame.time);
    let rho_g = 1000.0 * run.sim.scene.gravity;
    let wind = world.get_resource::<Wind>().map_or(0.0, |w| w.stress(t).x);
    let pressure = (world.get_resource::<AtmosphericPressure>()).map_or(0.0, |p| p.gradient.x);
    let exact = wind / (rho_g * depth) - pressure / rho_g;
    let fastest = run.frame.vx.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    Ok(run.result(
        (slope / exact - 1.0).abs(),
        relative("|slope / slope of the balance - 1|"),
        vec![
            figure("slope", slope, ""),
            figure("exact slope", exact, ""),
            figure("fastest column", fastest, "m/s"),
        ],
    ))
}

/// Proudman's forced rise (`scene`: a Gaussian low of Delta p moving at U along a
/// straight path over still water of depth d, at spacing dx), run to its end: the
/// highest surface within R / 2 of the low's centre against Delta p / (rho_w g (1 - U^2
/// / (g d))).
pub fn proudman(scene: Scene, dx: f64) -> Result<CaseResult> {
    let depth = (scene.fluid[0].depth)
        .with_context(|| format!("{}: Proudman's case is still water of a depth", scene.name))?;
    let scene = apply_overrides(scene, Some(dx), None)?;
    let sim = Simulation::new(scene);
    let low = (sim.world.get_resource::<AtmosphericPressure>())
        .and_then(|p| p.low.clone())
        .with_context(|| format!("{}: Proudman's case needs a moving low", sim.scene.name))?;
    let g = sim.scene.gravity;
    let (end, path) = (sim.scene.end_time, &low.path.0);
    let (first, last) = (path[0], path[path.len() - 1]);
    let speed = (last.1 - first.1).length() / (last.0 - first.0);
    let froude = speed / (g * depth).sqrt();
    let still = low.depth / (1000.0 * g);
    let exact = still / (1.0 - froude * froude);
    let mut run = run_observed(sim, |_| {})?;
    let (centre, f) = (low.path.at(end).0.x, &run.frame);
    let rise = (0..f.x.len())
        .filter(|&i| (f.x[i] - centre).abs() < low.radius / 2.0)
        .map(|i| f.depth[i] - depth)
        .fold(f64::NEG_INFINITY, f64::max);
    Ok(run.result(
        (rise / exact - 1.0).abs(),
        relative("|rise / Proudman's - 1|"),
        vec![
            figure("Froude number", froude, ""),
            figure("rise", rise, "m"),
            figure("Proudman's rise", exact, "m"),
            figure("rise over the static", rise / still, ""),
        ],
    ))
}

/// The long-wave split of a 1-D frame of still depth d at x: the surface and velocity
/// sampled linearly between the columns, and the right- and left-going parts,
/// eta_+- = (eta +- u sqrt(d / g)) / 2.
fn split_waves(f: &ParticleFrame, depth: f64, g: f64, x: f64) -> (f64, f64) {
    let mut at = 0;
    while at + 2 < f.x.len() && f.x[at + 1] < x {
        at += 1;
    }
    let w = ((x - f.x[at]) / (f.x[at + 1] - f.x[at])).clamp(0.0, 1.0);
    let lerp = |v: &[f64]| v[at] + w * (v[at + 1] - v[at]);
    let (eta, u) = (lerp(&f.depth) - depth, lerp(&f.vx));
    let carried = u * (depth / g).sqrt();
    (0.5 * (eta + carried), 0.5 * (eta - carried))
}

/// rho_w g times the integral of the right- and left-going parts squared over (lo, hi):
/// the energy (J per metre of width) each carries, on a still depth d.
fn split_energies(f: &ParticleFrame, depth: f64, g: f64, (lo, hi): (f64, f64)) -> (f64, f64) {
    let n = 20_000;
    let step = (hi - lo) / n as f64;
    let (mut right, mut left) = (0.0, 0.0);
    for k in 0..n {
        let (r, l) = split_waves(f, depth, g, lo + (k as f64 + 0.5) * step);
        (right, left) = (right + r * r, left + l * l);
    }
    let scale = 1000.0 * g * step;
    (scale * right, scale * left)
}

/// A damping zone's reflection (`scene`: a solitary wave of height H on still water of
/// depth d running along +x into a `Damping` zone before a wall, at spacing dx), run to
/// its end: the left-going energy then between the wave's start and the zone, over the
/// right-going energy the wave set out with. The left-going part the wave's start sent
/// out runs ahead at sqrt(g d) and is left out.
pub fn damping_zone(scene: Scene, dx: f64) -> Result<CaseResult> {
    let Some(Wave::Solitary {
        depth,
        crest,
        height,
        ..
    }) = scene.fluid[0].wave
    else {
        bail!(
            "{}: the damping case starts from a solitary wave",
            scene.name
        );
    };
    let Some(zone) = scene.source_terms.iter().find_map(|t| match *t {
        SourceTerm::Damping { from, .. } => Some(from.x),
        _ => None,
    }) else {
        bail!("{}: the damping case needs a Damping zone", scene.name);
    };
    let scene = apply_overrides(scene, Some(dx), None)?;
    let g = scene.gravity;
    let mut sim = Simulation::new(scene);
    let start = sim.frame();
    let (lo, hi) = (start.x[0], start.x[start.x.len() - 1]);
    let (incident, _) = split_energies(&start, depth, g, (lo, hi));
    let mut run = run_observed(sim, |_| {})?;
    // The wave's half-length, d arccosh(sqrt(20)) / gamma: its start's left-going part
    // lies within it of crest - c t.
    let half = depth * 20f64.sqrt().acosh() / (0.75 * height / depth).sqrt();
    let behind = crest.x - (g * depth).sqrt() * run.frame.time + 2.0 * half;
    let (_, reflected) = split_energies(&run.frame, depth, g, (behind.max(lo), zone));
    Ok(run.result(
        reflected / incident,
        relative("reflected energy / incident energy"),
        vec![figure("incident energy", incident, "J/m")],
    ))
}

/// Rossby's adjustment (`scene`: still water whose surface steps down by 2 eta0 across
/// x = 0 between two regions, under `Coriolis`, at spacing dx), run to its end: the
/// surface and the along-step velocity v, averaged over the columns within a twentieth of
/// the basin's length of its middle in bins dx wide across the step, against the linear
/// solution at that time (`Rossby::at`) and the geostrophic steady state, over |x| <
/// 3 R. The error is v's relative L1 against the linear solution.
pub fn rossby_adjustment(scene: Scene, dx: f64) -> Result<CaseResult> {
    let depths: Vec<f64> = scene.fluid.iter().filter_map(|r| r.depth).collect();
    let [high, low] = depths[..] else {
        bail!(
            "{}: Rossby's case is two regions of water, the deeper first",
            scene.name
        );
    };
    let (lo, hi) = (scene.fluid.iter().map(|r| r.shape.bounds()))
        .reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)))
        .expect("two regions");
    let scene = apply_overrides(scene, Some(dx), None)?;
    let sim = Simulation::new(scene);
    let f = (sim.world.get_resource::<Coriolis>())
        .with_context(|| format!("{}: Rossby's case needs Coriolis", sim.scene.name))?
        .0;
    let exact = Rossby {
        gravity: sim.scene.gravity,
        depth: 0.5 * (high + low),
        f,
        eta0: 0.5 * (high - low),
    };
    let mut run = run_observed(sim, |_| {})?;
    let (r, t, frame) = (exact.radius(), run.frame.time, &run.frame);
    // Far enough out that its walls send nothing back by t, at 50 cells per R.
    let half = (exact.gravity * exact.depth).sqrt() * t + 5.0 * r;
    let linear = exact.at(t, half, (100.0 * half / r) as usize);
    let linear_at = |x: f64| {
        let k = linear
            .x
            .partition_point(|&c| c < x)
            .clamp(1, linear.x.len() - 1);
        let w = (x - linear.x[k - 1]) / (linear.x[k] - linear.x[k - 1]);
        let lerp = |v: &[f64]| v[k - 1] + w * (v[k] - v[k - 1]);
        (lerp(&linear.eta), lerp(&linear.v))
    };
    let (middle, band) = (0.5 * (lo.y + hi.y), 0.05 * (hi.y - lo.y));
    let bins = (6.0 * r / dx).round() as usize;
    // Per bin: the columns' x, eta and v summed, and their count.
    let mut sums = vec![(0.0, 0.0, 0.0, 0usize); bins];
    for i in (0..frame.x.len()).filter(|&i| (frame.y[i] - middle).abs() < band) {
        let b = ((frame.x[i] + 3.0 * r) / dx).floor();
        if (0.0..bins as f64).contains(&b) {
            let s = &mut sums[b as usize];
            let eta = frame.depth[i] - exact.depth;
            *s = (s.0 + frame.x[i], s.1 + eta, s.2 + frame.vy[i], s.3 + 1);
        }
    }
    // L1 differences over the bins, relative to the steady state's eta and v.
    let (mut eta_linear, mut v_linear, mut eta_steady, mut v_steady) = (0.0, 0.0, 0.0, 0.0);
    let (mut eta_scale, mut v_scale, mut transient) = (0.0, 0.0, 0.0);
    for &(x, eta, v, n) in sums.iter().filter(|s| s.3 > 0) {
        let (x, eta, v) = (x / n as f64, eta / n as f64, v / n as f64);
        let ((eta_l, v_l), (eta_s, v_s)) = (linear_at(x), exact.steady(x));
        eta_linear += (eta - eta_l).abs();
        v_linear += (v - v_l).abs();
        eta_steady += (eta - eta_s).abs();
        v_steady += (v - v_s).abs();
        transient += (v_l - v_s).abs();

        eta_scale += eta_s.abs();
        v_scale += v_s.abs();
    }
    Ok(run.result(
        v_linear / v_scale,
        relative("relative L1 of the along-step velocity against the linear solution"),
        vec![
            figure(
                "surface against the linear solution",
                100.0 * eta_linear / eta_scale,
                "%",
            ),
            figure(
                "velocity against the steady state",
                100.0 * v_steady / v_scale,
                "%",
            ),
            figure(
                "surface against the steady state",
                100.0 * eta_steady / eta_scale,
                "%",
            ),
            figure(
                "linear solution against the steady state",
                100.0 * transient / v_scale,
                "%",
            ),
            figure("deformation radius", r, "m"),
        ],
    ))
}
