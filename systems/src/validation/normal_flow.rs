//! Steady uniform flow down a slope with Manning friction.

use super::*;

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
