//! Validation: the 1-D dam breaks of SWASHES against their exact solutions, Ritter
//! (dry bed) and Stoker (wet bed), at t = 6 s, with the relative L1 depth error of the
//! peers' tables and its order over dx = 20, 10, 5 mm.

mod common;

use swesph::analytic::DamBreak;
use swesph::validation::dam_break;

/// Runs the case at 20, 10 and 5 mm, prints the figures and checks mass, monotone
/// convergence and the 0.15 % bound at 5 mm; returns the errors and the last front.
fn convergence(scene_file: &str, label: &str) -> (Vec<f64>, f64) {
    let mut errors = Vec::new();
    let mut front = 0.0;
    for dx in [0.02, 0.01, 0.005] {
        let r = dam_break(common::scene(scene_file), dx).unwrap();
        println!(
            "{label}: dx = {:>4.1} mm  relative L1 = {:.4} %  front = {:?} m  mass change {:.1e}",
            dx * 1e3,
            r.error * 100.0,
            r.figure("front"),
            r.mass_change
        );
        assert!(r.mass_change < 1e-12, "mass changed by {}", r.mass_change);
        errors.push(r.error);
        front = r.figure("front").unwrap_or(f64::NAN);
    }
    println!("{label}: observed orders {:.2?}", common::orders(&errors));
    assert!(
        errors.windows(2).all(|w| w[1] < w[0]),
        "{label} not converging: {errors:?}"
    );
    assert!(
        errors[2] <= 0.0015,
        "{label}: relative L1 {:.4} % at 5 mm",
        errors[2] * 100.0
    );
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
