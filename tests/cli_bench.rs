//! `swesph bench`: stage timings, the machine, the lists' figures and the steps it runs.

mod common;

use std::process::{Command, Stdio};

use common::cli::{ok, scratch, swesph};

/// The temporary logs of the benchmark run by process `pid` left in the temporary folder
/// (other tests' benchmarks may be writing theirs meanwhile).
fn bench_logs_of(pid: u32) -> usize {
    let prefix = format!("swesph-bench-{pid}-");
    (std::fs::read_dir(std::env::temp_dir()).unwrap())
        .filter(|e| {
            let name = e.as_ref().unwrap().file_name();
            name.to_string_lossy().starts_with(&prefix)
        })
        .count()
}

#[test]
fn bench_times_every_stage_and_names_its_machine() {
    let child = Command::new(env!("CARGO_BIN_EXE_swesph"))
        .args([
            "bench",
            "--particles",
            "3000",
            "--steps",
            "10",
            "--threads",
            "1",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("swesph runs");
    let pid = child.id();
    let out = ok(child.wait_with_output().unwrap());
    assert!(out.contains("  machine: "), "{out}");
    let json = out.lines().last().expect("a JSON line");
    let r: serde_json::Value = serde_json::from_str(json).expect("the last line is JSON");
    let n = r["fluid_particles"].as_f64().unwrap();
    assert!((2800.0..3200.0).contains(&n), "{n} particles");
    assert_eq!(r["steps"], 10);
    assert!(!r["machine"].as_str().unwrap().is_empty());
    let wall = r["wall_seconds"].as_f64().unwrap();
    let rate = r["particle_steps_per_second"].as_f64().unwrap();
    assert!((rate * wall / (10.0 * n) - 1.0).abs() < 1e-9);
    // The stages, timed between the chained sets, account for the step.
    let stages: Vec<(String, f64)> = serde_json::from_value(r["stage_seconds"].clone()).unwrap();
    let timed: f64 = stages.iter().map(|(_, s)| s).sum();
    assert!(timed <= wall && timed > 0.5 * wall, "{timed} s of {wall} s");
    for stage in [
        "neighbour grid",
        "density",
        "forces",
        "time step and integration",
        "recording",
    ] {
        let (_, s) = stages.iter().find(|(name, _)| name == stage).unwrap();
        assert!(*s > 0.0, "{stage} untimed");
    }
    // The outputs were written to a log of its own, and it is gone.
    assert_eq!(bench_logs_of(pid), 0);
    // A 2-D lattice at h = 1.2 dx: about pi (2.4)^2 = 18 within 2h, fewer at the rim.
    let within = r["neighbours_per_particle"].as_f64().unwrap();
    assert!((14.0..20.0).contains(&within), "{within} within 2h");
    assert!(r["pairs_per_particle"].as_f64().unwrap() > within);
    assert!(r["list_builds"].as_u64().unwrap() >= 1);
    let newton = r["newton_iterations_mean"].as_f64().unwrap();
    assert!((1.0..2.0).contains(&newton), "{newton} Newton iterations");
}

/// Where open boundaries exchange particles, the list figures describe the last step's
/// particles, not lists the last exchange made stale: the 101st step of the channel
/// brings columns in, and the stale lists' rows ran past the table.
#[test]
fn bench_counts_neighbours_of_the_last_steps_particles() {
    let out = ok(swesph(&[
        "bench",
        "--scene",
        "scenes/open_channel_level_2d.ron",
        "--steps",
        "101",
        "--threads",
        "1",
    ]));
    let r: serde_json::Value = serde_json::from_str(out.lines().last().unwrap()).unwrap();
    let within = r["neighbours_per_particle"].as_f64().unwrap();
    assert!((14.0..22.0).contains(&within), "{within} within 2h: {out}");
    assert!(r["pairs_per_particle"].as_f64().unwrap() > within);
}

/// Asked for more steps than the scene takes, the benchmark stops at its end and counts
/// only the steps it ran: the steps of `swesph run` on the same scene.
#[test]
fn bench_stops_where_the_scene_ends() {
    let dir = scratch("bench-end");
    let scene = "scenes/dam_break_wet_1d.ron";
    let out = dir.join("run");
    ok(swesph(&[
        "run",
        scene,
        "--dx",
        "0.02",
        "--out",
        out.to_str().unwrap(),
    ]));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let bench = ok(swesph(&[
        "bench",
        "--scene",
        scene,
        "--dx",
        "0.02",
        "--steps",
        "100000",
        "--threads",
        "1",
    ]));
    let r: serde_json::Value = serde_json::from_str(bench.lines().last().unwrap()).unwrap();
    assert_eq!(r["steps"], summary["steps"], "{bench}");
    let rate = r["particle_steps_per_second"].as_f64().unwrap();
    let (n, wall) = (
        r["fluid_particles"].as_f64().unwrap(),
        r["wall_seconds"].as_f64().unwrap(),
    );
    assert!((rate * wall / (n * r["steps"].as_f64().unwrap()) - 1.0).abs() < 1e-9);
}

/// Where columns split, the benchmark counts the particle-steps as they were and gives
/// the splits: those of `swesph run` on the same scene, run to its end.
#[test]
fn bench_counts_splits_and_the_particle_steps_they_make() {
    let dir = scratch("bench-refined");
    let scene = "scenes/dam_break_dry_1d_refined.ron";
    let out = dir.join("run");
    let set = ["--dx", "0.02", "--threads", "1"];
    ok(swesph(
        &[
            &["run", scene, "--out", out.to_str().unwrap()][..],
            &set[..],
        ]
        .concat(),
    ));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let bench = ok(swesph(
        &[
            &["bench", "--scene", scene, "--steps", "100000"][..],
            &set[..],
        ]
        .concat(),
    ));
    assert!(bench.contains("  refinement: "), "{bench}");
    let r: serde_json::Value = serde_json::from_str(bench.lines().last().unwrap()).unwrap();
    let counts = &r["refinement"];
    println!(
        "{}",
        bench.lines().find(|l| l.contains("refinement:")).unwrap()
    );
    assert_eq!(r["steps"], summary["steps"], "{bench}");
    assert_eq!(r["particle_steps"], summary["particle_steps"]);
    assert_eq!(counts["splits"], summary["refinement"]["splits"]);
    assert_eq!(r["fluid_particles_final"], summary["fluid_particles_final"]);
    assert!(counts["splits"].as_u64().unwrap() > 10, "{counts}");
    let (n, steps) = (
        r["fluid_particles"].as_u64().unwrap(),
        r["steps"].as_u64().unwrap(),
    );
    assert!(r["particle_steps"].as_u64().unwrap() > n * steps);
    let rate = r["particle_steps_per_second"].as_f64().unwrap();
    let wall = r["wall_seconds"].as_f64().unwrap();
    assert!((rate * wall / r["particle_steps"].as_f64().unwrap() - 1.0).abs() < 1e-9);
}
