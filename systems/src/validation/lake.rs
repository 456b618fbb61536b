//! Lakes at rest over a bump: how still the water stays.

use super::*;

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
