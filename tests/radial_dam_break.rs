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

use swesph::simulation::Simulation;
use swesph::validation::{
    advance, digitised_error, radial_error, radial_reference, read_profile, ring_mean,
};

#[test]
fn radial_dam_break_matches_the_references_and_stays_symmetric() {
    let scene = common::scene("radial_dam_break.ron");
    let dx = scene.numerics.particle_spacing;
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/radial_dam_break_reference");
    let times = [0.1, 0.2, 0.3];
    let fv = radial_reference(&times);
    let mut sim = Simulation::new(scene);
    let (mut converged, mut digitised) = (Vec::new(), Vec::new());
    for (k, t) in times.into_iter().enumerate() {
        advance(&mut sim, t).unwrap();
        let frame = sim.frame();
        let reference = read_profile(&data.join(format!("cyl_dam_t0{}.csv", k + 1))).unwrap();
        converged.push(radial_error(&frame, &fv, k, dx));
        digitised.push(digitised_error(&frame, &reference, dx));
        println!(
            "radial dam break: t = {t} s, dx = {dx} m, relative L1 against the converged solution = {:.2} %, against Rodriguez-Paz & Bonet = {:.2} %",
            converged[k] * 100.0,
            digitised[k] * 100.0
        );
    }
    let frame = sim.frame();
    let r_max = frame
        .x
        .iter()
        .zip(&frame.y)
        .map(|(x, y)| x.hypot(*y))
        .fold(0.0, f64::max);
    let ring = 0.05;
    let mut spread: f64 = 0.0;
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
    let scale = mass * 9.81f64.sqrt();
    println!(
        "radial dam break: 8-sector spread {:.2} mm, |momentum| / (M sqrt(g d0)) = {:.1e}, outermost particle r = {r_max:.3} m",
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
        digitised[2] < 0.08,
        "relative L1 {:.2} % at t = 0.3 s",
        digitised[2] * 100.0
    );
}
