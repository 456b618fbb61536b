//! Ritter's and Stoker's dam breaks against their exact solutions (`analytic::DamBreak`).

use super::*;

/// Ritter's (one fluid region) or Stoker's (two) dam break of `scene` at spacing dx,
/// against the exact solution at the end time, over the 10 m channel; beside it the same
/// over the moving region alone (rarefaction head to front), which the undisturbed
/// water does not dilute.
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
    let l1 = |over| {
        relative_l1(
            &particles,
            |x| exact.depth(x, t),
            over,
            (false, right == 0.0),
        )
    };
    let error = l1((0.0, 10.0));
    let mut figures = vec![figure(
        "L1 over the moving region",
        l1(exact.moving_region(t)),
        "",
    )];
    if right == 0.0 {
        figures.push(figure("front", front, "m"));
    }
    Ok(run.result(error, RELATIVE_L1, figures))
}
