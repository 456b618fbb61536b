//! Thacker's oscillating lens in a parabolic bowl, 1-D and 2-D.

use super::*;

/// The centre, radius a and depth h0 of the scene's one `Bowl` bed shape.
pub(super) fn bowl_of(scene: &Scene) -> Result<(DVec2, f64, f64)> {
    let Elevation::Shapes(shapes) = &scene.bed.elevation else {
        bail!("{}: the case needs an analytic bowl", scene.name);
    };
    shapes
        .iter()
        .find_map(|s| match *s {
            BedShape::Bowl {
                centre,
                radius,
                depth,
            } => Some((centre, radius, depth)),
            _ => None,
        })
        .with_context(|| format!("{}: the case needs a Bowl bed shape", scene.name))
}

/// Thacker's solution that a scene sets up: the bowl is its one `Bowl` bed shape, and the
/// lens's initial offset X0 follows from the planar surface, whose slope is 2 h0 X0 / a^2.
pub fn thacker_of(scene: &Scene) -> Result<Thacker> {
    let (centre, a, h0) = bowl_of(scene)?;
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
