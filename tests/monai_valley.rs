//! Monai valley (NTHMP BP7; scenes/monai_valley.ron) at dx = 0.04 m over the incident
//! record's 22.5 s: the water level at gauges 5, 7 and 9 scored against the lab's
//! (E10, over 5-22.5 s, as the issue asks), the run-up in the gully against the measured
//! 0.08-0.10 m, and the mass budget of the open boundary. dx = 0.02 m is the benchmark
//! in README.

mod common;

use std::path::Path;

use swesph::compare::{Measured, Scoring, score, table};
use swesph::run::{RunOptions, run_scene};
use swesph_engine::record::RunLog;

const MEASURED: &str = "data/monai_valley/WaveGages.txt";

#[test]
fn the_monai_tsunami_follows_the_measured_gauges_and_runs_up_the_gully() {
    let scene = common::with(common::scene("monai_valley.ron"), None, Some(22.5));
    let out = std::env::temp_dir().join(format!("swesph-monai-{}", std::process::id()));
    let options = RunOptions {
        out: out.clone(),
        force: true,
        ..Default::default()
    };
    let summary = run_scene(scene, "", &options).unwrap_or_else(|e| panic!("{e:#}"));
    let budget = summary.mass_budget.expect("an open boundary");
    println!(
        "Monai valley, dx = 0.04 m, 22.5 s: {} fluid particles at the start, {} steps, {:.0} s; \
         {:.1} kg in, {:.1} kg out, imbalance {:.1e} kg",
        summary.fluid_particles,
        summary.steps,
        summary.wall_seconds,
        budget.inflow,
        budget.outflow,
        budget.imbalance
    );
    assert!(
        budget.imbalance.abs() < 1e-9 * summary.mass_initial,
        "{budget:?}"
    );
    assert!(
        budget.particles_in > 100 && budget.particles_out > 100,
        "{budget:?}"
    );

    let log = RunLog::read(&out.join("run.mcap")).unwrap();
    let names: Vec<String> = ["g5", "g7", "g9"].map(String::from).to_vec();
    let measured = Measured::read_columns(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join(MEASURED),
        &names,
    )
    .unwrap_or_else(|e| panic!("{e:#}"))
    .scaled(0.01);
    let scoring = Scoring {
        rise: 0.01,
        anomaly: true,
        window: Some((5.0, 22.5)),
    };
    let scores = score(&log, &measured, &scoring).unwrap();
    print!("{}", table(&scores));
    assert_eq!(scores.len(), 3);
    // Measured at dx = 0.04 m with the scene's light shore columns merged (gauge, A_s,
    // P_s, peak error; without merging 0.327 / 0.299 / 0.342 and a run-up of 0.071 m);
    // Vacondio's SWE-SPH scores P_s 0.28-0.33 at these gauges. Each bound is the figure
    // plus a small margin, so that a change for the worse fails and one for the better
    // passes.
    let measured = [
        ("g5", 1.126, 0.332, 0.002),
        ("g7", 1.154, 0.305, 0.044),
        ("g9", 1.272, 0.347, 0.027),
    ];
    for (s, (gauge, a_s, p_s, peak)) in scores.iter().zip(measured) {
        assert_eq!(s.gauge, gauge);
        assert!(s.p_s <= p_s + 0.03, "{gauge}: P_s = {}", s.p_s);
        assert!(
            (s.a_s - 1.0).abs() <= a_s - 1.0 + 0.03,
            "{gauge}: A_s = {}",
            s.a_s
        );
        assert!(
            s.peak_error().abs() <= peak + 0.02,
            "{gauge}: peak {}",
            s.peak_error()
        );
    }

    let runup = &summary.runup[0];
    let reached = runup.reached.expect("the wave reaches the gully");
    println!(
        "run-up in the {}: {:.4} m at ({:.3}, {:.3}) m, t = {:.2} s; measured 0.08-0.10 m near (5.158, 1.880)",
        runup.zone, reached.elevation, reached.x, reached.y, reached.time
    );
    // The lab's 0.08-0.10 m with 5 mm either side (0.094 m measured).
    assert!((0.075..=0.105).contains(&reached.elevation), "{reached:?}");
    let edge = summary.reach[0].reached.expect("the wave runs up the line");
    println!(
        "furthest reach along the gully's line: {:.3} m from its start, at x = {:.3} m, bed {:.4} m, t = {:.2} s",
        edge.distance, edge.x, edge.elevation, edge.time
    );
    assert!(
        edge.elevation > 0.03 && edge.elevation <= reached.elevation + 0.02,
        "{edge:?}"
    );
    std::fs::remove_dir_all(&out).ok();
}
