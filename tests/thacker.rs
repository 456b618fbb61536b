//! Validation: Thacker's oscillations in a parabolic bowl (SWASHES), a moving shoreline
//! over a curved bed, against the exact solution of the classical shallow-water
//! equations; and the two bed models of E5 side by side.

mod common;

use swesph::validation::{CaseResult, thacker};
use swesph_engine::scene::{BedModel, Scene};

fn report(label: &str, r: &CaseResult) {
    println!(
        "{label}: dx = {} m, {} particles, {} steps, {:.2} s: depth L1 after one period {:.4} %, shoreline error {:.4} m, period {:?} s (exact {:.4} s), L1 at the end {:?} %, mass change {:.1e}",
        r.particle_spacing,
        r.fluid_particles,
        r.steps,
        r.wall_seconds,
        r.error * 100.0,
        r.figure("shoreline error").unwrap(),
        r.figure("period"),
        r.figure("exact period").unwrap(),
        r.figure("L1 at the end"),
        r.mass_change
    );
}

fn with_model(mut scene: Scene, model: BedModel) -> Scene {
    scene.bed.model = model;
    scene
}

fn period_ratio(r: &CaseResult) -> f64 {
    r.figure("period").unwrap() / r.figure("exact period").unwrap()
}

#[test]
fn thacker_1d_classical() {
    let r = thacker(common::scene("thacker_1d.ron"), 0.005, 1).unwrap();
    report("Thacker 1-D, classical", &r);
    // Measured: L1 0.0066 %, shoreline 3.9 mm.
    assert!(r.error <= 2e-4, "depth L1 {:.4} %", r.error * 100.0);
    assert!(r.figure("shoreline error").unwrap() < 0.012);
    assert!(r.mass_change < 1e-12);
}

#[test]
fn thacker_2d_classical() {
    let r = thacker(common::scene("thacker_2d.ron"), 0.03, 1).unwrap();
    report("Thacker 2-D, classical", &r);
    // Measured: L1 1.76 %, shoreline 28 mm.
    assert!(r.error <= 0.03, "depth L1 {:.4} %", r.error * 100.0);
    assert!(r.figure("shoreline error").unwrap() < 0.085);
    assert!(r.mass_change < 1e-12);
}

#[test]
fn bed_models_agree_on_a_mild_bowl_and_part_on_a_steep_one() {
    let mild = |model| {
        thacker(
            with_model(common::scene("thacker_1d_mild.ron"), model),
            0.1,
            3,
        )
    };
    let (classical, following) = (
        mild(BedModel::Classical).unwrap(),
        mild(BedModel::FollowingBed).unwrap(),
    );
    report("mild bowl, classical", &classical);
    report("mild bowl, following the bed", &following);
    let steep = |model| thacker(with_model(common::scene("thacker_1d.ron"), model), 0.01, 3);
    let (steep_classical, steep_following) = (
        steep(BedModel::Classical).unwrap(),
        steep(BedModel::FollowingBed).unwrap(),
    );
    report("steep bowl, classical", &steep_classical);
    report("steep bowl, following the bed", &steep_following);
    let mild_gap = period_ratio(&following) / period_ratio(&classical) - 1.0;
    let steep_gap = period_ratio(&steep_following) / period_ratio(&steep_classical) - 1.0;
    println!(
        "period of the bed-following model over the classical: {:+.2} % (mild), {:+.2} % (steep)",
        mild_gap * 100.0,
        steep_gap * 100.0
    );
    // Measured: L1 0.022 % (classical) and 0.45 % (following the bed) on the mild bowl;
    // the classical period within 4e-7 of the exact one on the steep bowl; the models'
    // periods 0.16 % apart on the mild bowl and 11.2 % on the steep one.
    assert!(classical.error < 7e-4 && following.error < 0.013);
    let steep_period = period_ratio(&steep_classical);
    assert!(
        (steep_period - 1.0).abs() < 1.2e-6,
        "classical period ratio {steep_period}"
    );
    assert!(
        mild_gap.abs() < 5e-3,
        "mild bowl: periods differ by {mild_gap}"
    );
    assert!(
        (0.04..0.33).contains(&steep_gap),
        "steep bowl: periods differ by {steep_gap}"
    );
}
