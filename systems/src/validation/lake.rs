//! Lakes at rest over a bump: how still the water stays.

use super::*;

/// The largest |depth + b - level| (m) over every column, b the scene's own (analytic)
/// bed under it, shoreline columns included; beside it the same over the columns deeper
/// than 1 mm on the solver's fitted bed (E6), and the largest speed (m/s), of the lake
/// at rest `scene` after its end time at spacing dx.
pub fn lake_at_rest(scene: Scene, dx: f64) -> Result<CaseResult> {
    let scene = apply_overrides(scene, Some(dx), None)?;
    let Some(level) = scene.fluid[0].level else {
        bail!("{}: a lake at rest is given by its level", scene.name);
    };
    let t = scene.end_time;
    let mut run = TimedRun::to(scene.clone(), t)?;
    let f = &run.frame;
    let worst_of = |rows: &mut dyn Iterator<Item = (f64, f64)>| {
        rows.fold((0.0, f64::NAN), |a, b| if b.0 > a.0 { b } else { a })
    };
    let mut exact = Vec::with_capacity(f.x.len());
    for i in 0..f.x.len() {
        let b = swesph_engine::scene::bed_elevation_at(&scene, DVec2::new(f.x[i], f.y[i]))
            .map_err(|(field, message)| anyhow::anyhow!("{field}: {message}"))?;
        exact.push(((f.depth[i] + b - level).abs(), f.x[i]));
    }
    let (surface, worst) = worst_of(&mut exact.into_iter());
    let (fitted, _) = worst_of(
        &mut (0..f.x.len())
            .filter(|&i| f.depth[i] > 1e-3)
            .map(|i| ((f.depth[i] + f.bed[i] - level).abs(), f.x[i])),
    );
    let speed = (0..f.x.len())
        .map(|i| f.vx[i].hypot(f.vy[i]))
        .fold(0.0, f64::max);
    Ok(run.result(
        surface,
        Measure {
            name: "max |d + b - level| over every column, b the analytic bed (m)".into(),
            relative: false,
        },
        vec![
            figure("max |v|", speed, "m/s"),
            figure("worst surface at x", worst, "m"),
            figure("on the fitted bed, deeper than 1 mm", fitted, "m"),
        ],
    ))
}
