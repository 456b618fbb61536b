//! The radial dam break against a converged axisymmetric solution and a digitised profile.

use super::*;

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
