//! Validation: the 1-D dam breaks of SWASHES against their exact solutions, Ritter
//! (dry bed) and Stoker (wet bed), at t = 6 s, with the relative L1 depth error of the
//! peers' tables and its order over dx = 20, 10, 5 mm.

mod common;

use swesph::analytic::DamBreak;
use swesph::metrics::relative_l1;

/// Relative L1 error of the final depth profile and the dry-front position.
fn dam_break_error(scene_file: &str, dx: f64) -> (f64, f64, f64) {
    let scene = common::with(common::scene(scene_file), Some(dx), None);
    let right = scene.fluid.get(1).map_or(0.0, |r| r.depth);
    let exact = DamBreak::new(scene.gravity, 5.0, 0.005, right);
    let t = scene.end_time;
    let (mut sim, frame) = common::run_to_end(scene);
    let particles: Vec<(f64, f64)> = frame
        .x
        .iter()
        .copied()
        .zip(frame.depth.iter().copied())
        .collect();
    let error = relative_l1(&particles, |x| exact.depth(x, t), (0.0, 10.0), right == 0.0);
    let front = particles
        .iter()
        .filter(|p| p.1 > 1e-6)
        .map(|p| p.0)
        .fold(f64::NEG_INFINITY, f64::max);
    let (mass, _) = sim.totals();
    let mass_error = (mass - sim.spawned.fluid_mass).abs() / sim.spawned.fluid_mass;
    (error, front, mass_error)
}

fn convergence(scene_file: &str, label: &str) -> (Vec<f64>, f64) {
    let mut errors = Vec::new();
    let mut front = 0.0;
    for dx in [0.02, 0.01, 0.005] {
        let (e, f, mass) = dam_break_error(scene_file, dx);
        println!(
            "{label}: dx = {:>4.1} mm  relative L1 = {:.4} %  front = {f:.3} m  mass change {mass:.1e}",
            dx * 1e3,
            e * 100.0
        );
        assert!(mass < 1e-12, "mass changed by {mass}");
        errors.push(e);
        front = f;
    }
    let orders = common::orders(&errors);
    println!("{label}: observed orders {orders:.2?}");
    (errors, front)
}

#[test]
fn ritter_dry_dam_break() {
    let (errors, front) = convergence("dam_break_dry_1d.ron", "Ritter");
    let exact_front = DamBreak::new(9.81, 5.0, 0.005, 0.0).front(6.0);
    println!("Ritter: front {front:.3} m, exact {exact_front:.3} m");
    assert!(
        errors.windows(2).all(|w| w[1] < w[0]),
        "not converging: {errors:?}"
    );
    assert!(
        errors[2] <= 0.0015,
        "relative L1 {:.4} % at 5 mm",
        errors[2] * 100.0
    );
    assert!((front - exact_front).abs() <= 0.55, "front at {front} m");
}

#[test]
fn stoker_wet_dam_break() {
    let (errors, _) = convergence("dam_break_wet_1d.ron", "Stoker");
    assert!(
        errors.windows(2).all(|w| w[1] < w[0]),
        "not converging: {errors:?}"
    );
    assert!(
        errors[2] <= 0.0015,
        "relative L1 {:.4} % at 5 mm",
        errors[2] * 100.0
    );
}
