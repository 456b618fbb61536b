//! A piston pushing a bore into still water, against the shock relations.

use super::*;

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
    // Relative to the bore's height above the still water: h1 itself is mostly h0.
    Ok(run.result(
        (h1 - h1_exact).abs() / (h1_exact - h0),
        Measure {
            name: "|h1 - h1*| / (h1* - h0), h1* of the shock relations".into(),
            relative: true,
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
