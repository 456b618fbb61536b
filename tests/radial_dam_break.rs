//! Validation: the radial dam break over a dry bed (a 2-D column of radius 0.5 m and
//! depth 1 m) at t = 0.1, 0.2 and 0.3 s, against a converged finite-volume solution of
//! the axisymmetric shallow-water equations and against the digitised profiles of
//! Rodriguez-Paz & Bonet (2005), and its radial symmetry.
//!
//! NOTE: the digitised profile of Rodriguez-Paz & Bonet is itself 7.0 % (relative L1)
//! from the converged axisymmetric solution at t = 0.3 s (3.3 % at 0.1 s, 3.9 % at
//! 0.2 s), so agreement with it is bounded by that and is checked at 8 %; the tight
//! check is against the converged solution.

mod common;

use std::path::Path;

use swesph::analytic::{RadialProfile, radial_dam_break_reference};
use swesph_engine::record::ParticleFrame;

/// A reference profile: (x along y = 0, depth), sorted by x.
fn reference(t: &str) -> Vec<(f64, f64)> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data/cylindrical_dambreak_reference_pysph")
        .join(format!("cyl_dam_t0{t}.csv"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut points: Vec<(f64, f64)> = text
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let (x, d) = l.split_once(',').expect("two columns");
            (x.trim().parse().unwrap(), d.trim().parse().unwrap())
        })
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    points
}

/// Mean depth of the particles within a ring [r - w/2, r + w/2), optionally restricted
/// to one of `sectors` equal angular sectors.
fn ring_mean(frame: &ParticleFrame, r: f64, w: f64, sector: Option<(usize, usize)>) -> Option<f64> {
    let (mut sum, mut n) = (0.0, 0usize);
    for i in 0..frame.x.len() {
        let rp = frame.x[i].hypot(frame.y[i]);
        if (rp - r).abs() * 2.0 >= w {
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

/// Relative L1 of the ring-averaged profile against a reference, by the trapezoid rule
/// over the reference points.
fn profile_error(frame: &ParticleFrame, reference: &[(f64, f64)], ring: f64) -> f64 {
    let sph: Vec<f64> = reference
        .iter()
        .map(|&(x, _)| ring_mean(frame, x.abs(), ring, None).unwrap_or(0.0))
        .collect();
    let (mut err, mut total) = (0.0, 0.0);
    for k in 1..reference.len() {
        let dx = reference[k].0 - reference[k - 1].0;
        err +=
            0.5 * dx * ((sph[k] - reference[k].1).abs() + (sph[k - 1] - reference[k - 1].1).abs());
        total += 0.5 * dx * (reference[k].1 + reference[k - 1].1);
    }
    err / total
}

/// Relative L1 of the ring-averaged profile against the converged solution over
/// r in [0, 2.5] m.
fn converged_error(frame: &ParticleFrame, fv: &RadialProfile, k: usize, ring: f64) -> f64 {
    let n = 500;
    let dr = 2.5 / n as f64;
    let (mut err, mut total) = (0.0, 0.0);
    for s in 0..n {
        let r = (s as f64 + 0.5) * dr;
        let exact = fv.depth(k, r);
        err += (ring_mean(frame, r, ring, None).unwrap_or(0.0) - exact).abs();
        total += exact;
    }
    err / total
}

#[test]
fn radial_dam_break_matches_the_reference_and_stays_symmetric() {
    let base = common::scene("radial_dam_break.ron");
    let dx = base.numerics.particle_spacing;
    let mut sim = swesph::simulation::Simulation::new(base);
    let fv = radial_dam_break_reference(9.81, 0.5, 1.0, 3.0, 3000, &[0.1, 0.2, 0.3]);
    let mut errors = Vec::new();
    let mut converged = Vec::new();
    for (k, (t, name)) in [(0.1, "1"), (0.2, "2"), (0.3, "3")].into_iter().enumerate() {
        while sim.clock().time < t - 1e-12 {
            sim.due_outputs();
            sim.step().unwrap_or_else(|e| panic!("{e}"));
        }
        let frame = sim.frame();
        let e = profile_error(&frame, &reference(name), 2.0 * dx);
        let c = converged_error(&frame, &fv, k, 2.0 * dx);
        println!(
            "radial dam break: t = {t} s, dx = {dx} m, relative L1 against the converged solution = {:.2} %, against Rodriguez-Paz & Bonet = {:.2} %",
            c * 100.0,
            e * 100.0
        );
        errors.push(e);
        converged.push(c);
    }
    let frame = sim.frame();
    let r_max = frame
        .x
        .iter()
        .zip(&frame.y)
        .map(|(x, y)| x.hypot(*y))
        .fold(0.0, f64::max);
    let mut spread: f64 = 0.0;
    let ring = 0.05;
    let mut r = 0.5 * ring;
    while r < 0.9 * r_max {
        let means: Vec<f64> = (0..8)
            .filter_map(|k| ring_mean(&frame, r, ring, Some((k, 8))))
            .collect();
        if means.len() == 8 {
            let (lo, hi) = means
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &m| (a.min(m), b.max(m)));
            spread = spread.max(hi - lo);
        }
        r += ring;
    }
    let (mass, momentum) = sim.totals();
    let scale = mass * (9.81f64).sqrt();
    println!(
        "radial dam break: sector spread {:.2} mm, |momentum| / (M sqrt(g d0)) = {:.1e}, outermost particle r = {r_max:.3} m",
        spread * 1e3,
        momentum.length() / scale
    );
    assert!(spread < 0.01, "sectors differ by {spread} m");
    assert!(momentum.length() / scale < 1e-10);
    assert!(
        converged.iter().all(|&c| c < 0.03),
        "against the converged solution: {converged:?}"
    );
    assert!(
        errors[2] < 0.08,
        "relative L1 {:.2} % at t = 0.3 s",
        errors[2] * 100.0
    );
}
