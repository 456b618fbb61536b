//! `swesph run` and `check` end to end: the log and summary, the refusal to overwrite,
//! thread-count independence, particle counts, a scene that places no water.

mod common;

use std::path::Path;

use common::cli::{ok, run_coarse_ritter, scratch, swesph, text, variant};

#[test]
fn run_writes_a_log_and_summary_and_refuses_to_overwrite() {
    let dir = scratch("run");
    let out = dir.join("dry");
    let o = out.to_str().unwrap();
    run_coarse_ritter(&out, Some("1"));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "fluid_particles",
        "steps",
        "simulated_time",
        "wall_seconds",
        "particle_steps_per_second",
        "mass_initial",
        "mass_final",
    ] {
        assert!(summary.get(key).is_some(), "summary lacks {key}: {summary}");
    }
    assert_eq!(summary["fluid_particles"], 250);
    assert_eq!(summary["simulated_time"], 1.0);
    assert_eq!(summary["mass_initial"], summary["mass_final"]);
    // Water by depth (E11): the reservoir's 0.025 m^2 whatever the calibration.
    let water = summary["volume_initial"].as_f64().unwrap();
    let nominal = summary["volume_nominal"].as_f64().unwrap();
    assert!((water / 0.025 - 1.0).abs() < 1e-12, "{water}");
    assert!((nominal / 0.025 - 1.0).abs() < 1e-12, "{nominal}");
    println!("summary: {summary}");

    let before = std::fs::read(out.join("run.mcap")).unwrap();
    let again = swesph(&[
        "run",
        "scenes/dam_break_dry_1d.ron",
        "--dx",
        "0.01",
        "--out",
        o,
    ]);
    assert!(!again.status.success());
    assert!(text(&again).contains("--force"), "{}", text(&again));
    assert_eq!(
        std::fs::read(out.join("run.mcap")).unwrap(),
        before,
        "the first run was touched"
    );
    ok(swesph(&[
        "run",
        "scenes/dam_break_dry_1d.ron",
        "--dx",
        "0.04",
        "--until",
        "0.5",
        "--out",
        o,
        "--force",
    ]));
    assert_ne!(std::fs::read(out.join("run.mcap")).unwrap(), before);

    let csv = dir.join("gauges.csv");
    ok(swesph(&[
        "replay",
        out.join("run.mcap").to_str().unwrap(),
        "--gauges",
        csv.to_str().unwrap(),
    ]));
    let gauges = std::fs::read_to_string(&csv).unwrap();
    let first: Vec<f64> = gauges
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(
        gauges.starts_with("t,x4,x6,x4_vx,x4_vy,x6_vx,x6_vy\n"),
        "{gauges}"
    );
    assert_eq!(first[0], 0.0);
    assert!(
        (first[1] - 0.005).abs() < 1e-12 && first[2] == 0.0 && first[3..] == [0.0; 4],
        "still reservoir and dry bed: {first:?}"
    );
    assert_eq!(
        gauges.lines().count(),
        1 + 11,
        "samples every 0.05 s to 0.5 s"
    );
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let dir = scratch("threads");
    for (scene, dx, until) in [
        ("scenes/radial_dam_break.ron", "0.02", "0.1"),
        ("scenes/dam_break_wet_1d.ron", "0.01", "1"),
        ("scenes/dem_example.ron", "0.04", "0.5"),
        ("scenes/open_channel_level_2d.ron", "0.04", "2"),
        ("scenes/soares_frazao_2007_obstacle.ron", "0.1", "2"),
    ] {
        let (mut csvs, mut safeguards) = (Vec::new(), Vec::new());
        for threads in ["1", "2"] {
            let out = dir.join(format!(
                "{}-{threads}",
                Path::new(scene).file_stem().unwrap().to_str().unwrap()
            ));
            let o = out.to_str().unwrap();
            let said = ok(swesph(&[
                "run",
                scene,
                "--dx",
                dx,
                "--until",
                until,
                "--threads",
                threads,
                "--out",
                o,
            ]));
            let csv = out.join("final.csv");
            ok(swesph(&[
                "replay",
                out.join("run.mcap").to_str().unwrap(),
                "--at",
                until,
                "--csv",
                csv.to_str().unwrap(),
            ]));
            csvs.push(std::fs::read(&csv).unwrap());
            // The obstacle's dam-break bore strikes its walls: the contact acts, and says so.
            assert_eq!(
                said.contains("safeguards: wall contact"),
                scene.contains("soares"),
                "{said}"
            );
            let summary: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                    .unwrap();
            safeguards.push(summary["safeguards"].to_string());
        }
        assert!(safeguards[0] == safeguards[1], "{scene}: {safeguards:?}");
        assert!(csvs[0].len() > 1000);
        assert!(csvs[0] == csvs[1], "{scene}: 1 and 2 threads differ");
        println!(
            "{scene}: 1 and 2 threads give identical CSV ({} bytes) and safeguard counts {}",
            csvs[0].len(),
            safeguards[0]
        );
    }
}

#[test]
fn check_prints_particle_counts() {
    let out = ok(swesph(&["check", "scenes/radial_dam_break.ron"]));
    assert!(
        out.contains("7854 fluid particles, 0 wall particles"),
        "{out}"
    );
    // The lattice calibration (docs/method.md, "The initial lattice"): the disc's
    // 0.7854 m^3 placed, in columns that weigh 1/1.01486 of rho_w times it.
    assert!(
        out.contains(
            "water: the scene places 0.785400 m^3 by its depths; its columns weigh 773.897955 kg"
        ),
        "{out}"
    );
    assert!(out.contains("over the lattice sum 1.01486"), "{out}");
    let out = ok(swesph(&["check", "scenes/dam_break_wet_1d.ron"]));
    assert!(
        out.contains("1500 fluid particles, 40 wall particles"),
        "{out}"
    );
}

#[test]
fn a_scene_without_fluid_particles_is_refused_and_touches_nothing() {
    let dir = scratch("empty");
    let good = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/dam_break_dry_1d.ron"),
    )
    .unwrap();
    // The reservoir lies inside a wall.
    let scene = variant(
        &dir,
        "buried.ron",
        &good.replace(
            "Box(min: (-0.1, 0.0), max: (0.0, 0.0))",
            "Box(min: (-0.1, 0.0), max: (6.0, 0.0))",
        ),
    );
    let out = dir.join("run");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("run.mcap"), b"an earlier run").unwrap();
    let o = swesph(&["run", &scene, "--out", out.to_str().unwrap(), "--force"]);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    println!("{}", err.trim());
    assert_eq!(o.status.code(), Some(1));
    assert!(err.contains("no fluid particle"), "{err}");
    assert_eq!(
        std::fs::read(out.join("run.mcap")).unwrap(),
        b"an earlier run"
    );
}

/// A discharge boundary's water asked and delivered, printed and in `summary.json`.
#[test]
fn run_reports_the_water_each_boundary_delivered_and_was_asked() {
    let out = scratch("hydrograph").join("run");
    let o = out.to_str().unwrap();
    let args = ["run", "scenes/hydrograph_channel_2d.ron", "--dx", "0.2"];
    let printed = ok(swesph(&[&args[..], &["--until", "2", "--out", o]].concat()));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let boundary = &summary["mass_budget"]["boundaries"][0];
    let (asked, delivered) = (boundary["asked"].as_f64(), boundary["delivered"].as_f64());
    // 3 m^3 over the 2 s rise, from scenes/data/hydrograph.txt.
    assert!((asked.unwrap() - 3.0).abs() < 1e-12, "{summary}");
    // Within a buffer layer (0.2 m x 5 m at about 0.2 m deep, 0.2 m^3).
    assert!((delivered.unwrap() - 3.0).abs() < 0.2, "{summary}");
    assert!(
        printed.contains("open_boundaries[0]: delivered")
            && printed.contains("against 3.000000 m^3 asked"),
        "{printed}"
    );
    println!(
        "{}",
        printed
            .lines()
            .filter(|l| l.contains("boundar"))
            .collect::<Vec<_>>()
            .join("\n")
    );
}

/// With stderr a file (a batch job's log), a run reports its progress as lines, one
/// each 5 % of the simulated time: time, steps, speed and the ETA in h:mm:ss.
#[test]
fn a_batch_run_logs_its_progress_every_five_percent() {
    let dir = scratch("batch_progress");
    let out = dir.join("run");
    let run = swesph(&[
        "run",
        "scenes/dam_break_dry_1d.ron",
        "--dx",
        "0.02",
        "--until",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", text(&run));
    let stderr = String::from_utf8_lossy(&run.stderr);
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("progress: "))
        .collect();
    println!(
        "{} progress lines, the last: {}",
        lines.len(),
        lines.last().unwrap()
    );
    assert_eq!(lines.len(), 20, "{stderr}");
    for (k, line) in lines.iter().enumerate() {
        let percent = format!("({} %)", 5 * (k + 1));
        assert!(line.contains(&percent), "line {k}: {line}");
        assert!(line.contains(" of 2.000 s ") && line.contains(" particle-steps/s, "));
        let eta = line.rsplit("eta ").next().unwrap();
        let parts: Vec<&str> = eta.split(':').collect();
        assert!(
            parts.len() == 3 && parts[1].len() == 2,
            "h:mm:ss, got {eta}"
        );
    }
    assert!(lines[19].starts_with("progress: t = 2.000 of 2.000 s (100 %)"));
    assert!(lines[19].ends_with("eta 0:00:00"));
}
