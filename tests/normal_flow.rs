//! Validation: uniform flow down a slope, where Manning friction (E7) balances gravity
//! through the classical bed term: the velocity in the middle of the sheet against
//! Manning's formula.

mod common;

use swesph::validation::normal_flow;

#[test]
fn velocity_reaches_mannings_formula() {
    let r = normal_flow(common::scene("normal_flow_slope.ron"), 0.05).unwrap();
    println!(
        "normal flow: dx = {} m, {} particles, {} steps: v = {:.5} m/s, Manning {:.5} m/s, error {:.3} %, depth {:.5} m, mass change {:.1e}",
        r.particle_spacing,
        r.fluid_particles,
        r.steps,
        r.figure("velocity").unwrap(),
        r.figure("Manning velocity").unwrap(),
        r.error * 100.0,
        r.figure("depth").unwrap(),
        r.mass_change
    );
    // Measured: 0.076 %.
    assert!(
        r.error <= 2.5e-3,
        "velocity off Manning's by {:.3} %",
        r.error * 100.0
    );
    assert!(r.mass_change < 1e-12);
}
