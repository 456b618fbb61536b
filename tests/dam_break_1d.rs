//! Validation: the 1-D dam breaks of SWASHES against their exact solutions, Ritter
//! (dry bed) and Stoker (wet bed), at t = 6 s, with the relative L1 depth error of the
//! peers' tables and its order over dx = 20, 10, 5 mm.

mod common;

use swesph::analytic::DamBreak;
use swesph::validation::dam_break;

/// The speed issue's error targets, PySPH's errors at 2.5 mm (README, Speed): Stoker
/// reaches 0.07 % at 5 mm (`stoker_wet_dam_break`), Ritter 0.05 % at dx = 5/1800 m, a
/// spacing that divides the 5 m reservoir.
const RITTER_TARGET: f64 = 0.0005;
const STOKER_TARGET: f64 = 0.0007;

/// What a case gives at 20, 10 and 5 mm.
struct Convergence {
    /// Relative L1 over the channel and over the moving region.
    errors: Vec<f64>,
    moving: Vec<f64>,
    /// The front (dry bed).
    fronts: Vec<f64>,
}

/// Runs the case at 20, 10 and 5 mm, prints the figures and checks mass, monotone
/// convergence of both L1 figures and `bound` on the channel's at 5 mm.
fn convergence(scene_file: &str, label: &str, bound: f64) -> Convergence {
    let mut c = Convergence {
        errors: Vec::new(),
        moving: Vec::new(),
        fronts: Vec::new(),
    };
    for dx in [0.02, 0.01, 0.005] {
        let r = dam_break(common::scene(scene_file), dx).unwrap();
        let moving = r.figure("L1 over the moving region").unwrap();
        println!(
            "{label}: dx = {:>4.1} mm  relative L1 = {:.4} % (moving region {:.4} %)  front = {:?} m  mass change {:.1e}",
            dx * 1e3,
            r.error * 100.0,
            moving * 100.0,
            r.figure("front"),
            r.mass_change
        );
        assert!(r.mass_change < 1e-12, "mass changed by {}", r.mass_change);
        c.errors.push(r.error);
        c.moving.push(moving);
        c.fronts.extend(r.figure("front"));
    }
    println!(
        "{label}: observed orders {:.2?}, over the moving region {:.2?}",
        common::orders(&c.errors),
        common::orders(&c.moving)
    );
    for errors in [&c.errors, &c.moving] {
        assert!(
            errors.windows(2).all(|w| w[1] < w[0]),
            "{label} not converging: {errors:?}"
        );
    }
    assert!(
        c.errors[2] <= bound,
        "{label}: relative L1 {:.4} % at 5 mm",
        c.errors[2] * 100.0
    );
    c
}

#[test]
fn ritter_dry_dam_break() {
    let c = convergence("dam_break_dry_1d.ron", "Ritter", 0.001);
    let exact_front = DamBreak::new(9.81, 5.0, 0.005, 0.0).front(6.0);
    let lags: Vec<f64> = c.fronts.iter().map(|f| exact_front - f).collect();
    let orders = common::orders(&lags);
    println!(
        "Ritter: fronts {:.3?} m, exact {exact_front:.3} m: lag {lags:.3?} m, order {orders:.2?}",
        c.fronts
    );
    // Measured at 5 mm: L1 0.084 % over the channel, 0.31 % over the moving region; the
    // front 0.51 m behind, its lag shrinking at order 0.33 (README, Known limits).
    assert!(c.moving[2] <= 8e-3, "moving region L1 {}", c.moving[2]);
    assert!((lags[2] - 0.51).abs() <= 0.05, "front lag {} m", lags[2]);
    assert!(
        orders.iter().all(|o| (0.2..0.6).contains(o)),
        "front lag orders {orders:?}"
    );
}

#[test]
fn stoker_wet_dam_break() {
    let c = convergence("dam_break_wet_1d.ron", "Stoker", STOKER_TARGET);
    // Measured at 5 mm: 0.15 % over the moving region.
    assert!(c.moving[2] <= 4e-3, "moving region L1 {}", c.moving[2]);
}

#[test]
fn ritter_reaches_the_target_error_at_5_1800_m() {
    let r = dam_break(common::scene("dam_break_dry_1d.ron"), 5.0 / 1800.0).unwrap();
    println!(
        "Ritter: dx = 2.78 mm  relative L1 = {:.4} %  {} particles, {} steps",
        r.error * 100.0,
        r.fluid_particles,
        r.steps
    );
    assert!(r.error < RITTER_TARGET, "{:.4} %", r.error * 100.0);
}

/// The diagnostics' energy, sum m (|v|^2/2 + g (d/2 + b)), of Stoker's frictionless dam
/// break: at t = 0 it is all potential, sum m g d / 2. The rarefaction keeps energy and
/// the bore dissipates it at rho_w g S (h_m - h_1)^3 / (4 h_m) (the hydraulic jump's head
/// loss times its flux, S the bore's speed), so over 2 s the run loses what the jump
/// relations say it must.
#[test]
fn a_dam_break_loses_the_energy_its_bore_dissipates() {
    let scene = common::with(common::scene("dam_break_wet_1d.ron"), Some(0.02), Some(2.0));
    let mut sim = swesph::simulation::Simulation::new(scene);
    let frame = sim.frame();
    let g = sim.scene.gravity;
    let potential: f64 = (0..frame.x.len())
        .map(|i| frame.mass[i] * g * 0.5 * frame.depth[i])
        .sum();
    let mut energy = vec![sim.diagnostics().energy];
    assert!((energy[0] - potential).abs() < 1e-12 * potential);
    while !sim.finished() {
        sim.due_outputs();
        sim.step().unwrap_or_else(|e| panic!("{e}"));
        energy.push(sim.diagnostics().energy);
    }
    let t = sim.clock().time;
    let exact = DamBreak::new(g, 5.0, 0.005, 0.001);
    let speed = (exact.front(t) - 5.0) / t;
    let middle = exact.depth(exact.front(t) - 1e-6, t);
    let rho_w = 1000.0;
    let dissipated = rho_w * g * speed * (middle - 0.001).powi(3) / (4.0 * middle) * t;
    let lost = energy[0] - energy.last().unwrap();
    // The discontinuous start is smoothed by the density sum in the first steps, which
    // lifts the energy a little before the bore forms.
    let peak = energy.iter().copied().fold(f64::MIN, f64::max) / energy[0] - 1.0;
    println!(
        "Stoker, dx = 20 mm, {t} s: energy {:.6e} -> {:.6e}; lost {lost:.4e}, the bore's \
         dissipation {dissipated:.4e} ({:+.1} %); start-up rise {:.1e}",
        energy[0],
        energy.last().unwrap(),
        100.0 * (lost / dissipated - 1.0),
        peak
    );
    assert!(peak < 2e-4, "the energy rose by {peak:.1e} of its start");
    assert!(
        (lost / dissipated - 1.0).abs() < 0.1,
        "lost {lost}, the bore dissipates {dissipated}"
    );
}
