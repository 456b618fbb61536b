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
    // Measured: 2.7 mm.
    assert!(spread < 0.008, "sectors differ by {spread} m");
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

/// The finite-volume reference converges with its grid (750 to 6,000 cells on 3 m): the
/// change between successive grids halves with each (order 1 over the whole profile,
/// limited by the front and the rarefaction's kinks), and the 3,000 cells the validation
/// uses are 0.07 % from 6,000, a twentieth of the SPH error. Its front
/// runs at the dry-front speed u + 2c that its fluxes give beside a dry cell.
#[test]
fn the_finite_volume_reference_converges_with_its_grid() {
    use swesph::analytic::radial_dam_break_reference;
    let times = [0.05, 0.3];
    let grids = [750, 1500, 3000, 6000];
    let profiles: Vec<_> = (grids.iter())
        .map(|&n| radial_dam_break_reference(9.81, 0.5, 1.0, 3.0, n, &times))
        .collect();
    // Relative L1 of one profile against another, on a 0.5 mm grid of r.
    let gap = |a: &swesph::analytic::RadialProfile, b: &swesph::analytic::RadialProfile, k| {
        let (mut diff, mut total) = (0.0, 0.0);
        for s in 0..6000 {
            let r = (s as f64 + 0.5) * 5e-4;
            diff += (a.depth(k, r) - b.depth(k, r)).abs() * r;
            total += b.depth(k, r) * r;
        }
        diff / total
    };
    let finest = &profiles[3];
    let steps: Vec<f64> = (0..3)
        .map(|i| gap(&profiles[i], &profiles[i + 1], 1))
        .collect();
    let orders = common::orders(&steps);
    let used = gap(&profiles[2], finest, 1);
    // The front: the furthest cell holding 1 mm of water, at t = 0.05 s.
    let front = |p: &swesph::analytic::RadialProfile| {
        let wet = (p.depths[0].iter()).rposition(|&h| h > 1e-3).unwrap();
        (wet as f64 + 0.5) * p.dr
    };
    let fronts: Vec<f64> = profiles.iter().map(front).collect();
    let dry_front = 0.5 + 2.0 * 9.81f64.sqrt() * 0.05;
    println!(
        "radial reference at t = 0.3 s: relative L1 between successive grids (750 to 6000 cells) {:.3?} %, orders {orders:.2?}; 3000 cells against 6000: {:.3} %; front at t = 0.05 s {fronts:.4?} m, 2 c0 t past the rim {dry_front:.4} m",
        steps.iter().map(|s| s * 100.0).collect::<Vec<_>>(),
        used * 100.0
    );
    assert!(steps.windows(2).all(|w| w[1] < w[0]), "{steps:?}");
    assert!(orders.iter().all(|o| (0.5..1.5).contains(o)), "{orders:?}");
    // The SPH run at dx = 0.01 m is 1.33 % off the reference at t = 0.3 s.
    assert!(used < 0.002, "3000 cells are {used} off 6000");
    // The 1 mm contour closes in on the dry front from behind as the grid refines, never
    // past it (the radial spreading slows the front a little below 2 c0, and the contour
    // trails the front: 1.5 cm in Ritter's 1-D solution at this time). Measured 0.784 m
    // at 6,000 cells; with u + c beside dry cells the first-order scheme had 0.768 m.
    assert!(fronts.windows(2).all(|w| w[1] > w[0]), "{fronts:?}");
    assert!((0.0..0.04).contains(&(dry_front - fronts[3])), "{fronts:?}");
}
