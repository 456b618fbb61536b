//! The `swesph` command line end to end: runs, summaries, replays, the refusal to
//! overwrite, thread-count independence, bad input and unstable runs.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn swesph(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_swesph"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("swesph runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn text(out: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

fn ok(out: Output) -> String {
    assert!(out.status.success(), "failed: {}", text(&out));
    text(&out)
}

#[test]
fn run_writes_a_log_and_summary_and_refuses_to_overwrite() {
    let dir = scratch("run");
    let out = dir.join("dry");
    let o = out.to_str().unwrap();
    ok(swesph(&[
        "run",
        "scenes/dam_break_dry_1d.ron",
        "--dx",
        "0.02",
        "--until",
        "1",
        "--out",
        o,
    ]));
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
    ] {
        let mut csvs = Vec::new();
        for threads in ["1", "2"] {
            let out = dir.join(format!(
                "{}-{threads}",
                Path::new(scene).file_stem().unwrap().to_str().unwrap()
            ));
            let o = out.to_str().unwrap();
            ok(swesph(&[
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
        }
        assert!(csvs[0].len() > 1000);
        assert!(csvs[0] == csvs[1], "{scene}: 1 and 2 threads differ");
        println!(
            "{scene}: 1 and 2 threads give identical CSV ({} bytes)",
            csvs[0].len()
        );
    }
}

/// Writes a scene variant and returns its path.
fn variant(dir: &Path, name: &str, body: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, body).unwrap();
    path.to_str().unwrap().to_string()
}

#[test]
fn bad_input_is_a_one_line_error_naming_where() {
    let dir = scratch("bad");
    let good = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/dam_break_dry_1d.ron"),
    )
    .unwrap();
    let cases = [
        (variant(&dir, "truncated.ron", &good[..good.len() / 2]), ":"),
        (
            variant(&dir, "unknown.ron", &good.replace("end_time", "end_tme")),
            "end_tme",
        ),
        (
            variant(
                &dir,
                "negative.ron",
                &good.replace("depth: 0.005", "depth: -0.005"),
            ),
            "fluid[0].depth",
        ),
        (
            dir.join("missing.ron").to_str().unwrap().to_string(),
            "cannot read",
        ),
    ];
    for (path, what) in &cases {
        for command in ["check", "run"] {
            let out = swesph(
                &[command, path, "--out", dir.join("never").to_str().unwrap()]
                    [..if command == "check" { 2 } else { 4 }],
            );
            let err = String::from_utf8_lossy(&out.stderr).to_string();
            println!(
                "swesph {command} {}: {}",
                Path::new(path).file_name().unwrap().to_str().unwrap(),
                err.trim()
            );
            assert_eq!(out.status.code(), Some(1), "{err}");
            assert!(!err.contains("panicked"), "{err}");
            assert_eq!(err.trim().lines().count(), 1, "{err}");
            assert!(err.contains(path.as_str()) && err.contains(what), "{err}");
        }
    }
    // Parse errors name line and column: the misspelt key's line.
    let line = 1 + good.lines().position(|l| l.contains("end_time")).unwrap();
    let out = swesph(&["check", &cases[1].0]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(&format!("unknown.ron:{line}:")), "{err}");
    assert!(!dir.join("never").join("run.mcap").exists());
    let nonsense = swesph(&[
        "run",
        "scenes/dam_break_dry_1d.ron",
        "--dx=-1",
        "--out",
        dir.join("never").to_str().unwrap(),
    ]);
    assert!(String::from_utf8_lossy(&nonsense.stderr).contains("numerics.particle_spacing"));
}

#[test]
fn check_prints_particle_counts() {
    let out = ok(swesph(&["check", "scenes/radial_dam_break.ron"]));
    assert!(
        out.contains("7854 fluid particles, 0 wall particles"),
        "{out}"
    );
    let out = ok(swesph(&["check", "scenes/dam_break_wet_1d.ron"]));
    assert!(
        out.contains("1500 fluid particles, 40 wall particles"),
        "{out}"
    );
}

/// The benchmark's temporary logs present in the temporary folder.
fn bench_logs() -> usize {
    (std::fs::read_dir(std::env::temp_dir()).unwrap())
        .filter(|e| {
            let name = e.as_ref().unwrap().file_name();
            name.to_string_lossy().starts_with("swesph-bench-")
        })
        .count()
}

#[test]
fn bench_times_every_stage_and_names_its_machine() {
    let logs_before = bench_logs();
    let out = ok(swesph(&[
        "bench",
        "--particles",
        "3000",
        "--steps",
        "10",
        "--threads",
        "1",
    ]));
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
    assert_eq!(bench_logs(), logs_before);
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

/// Runs `scene` at dx = 0.02 m into `dir/run`, which must fail with exit code 1; returns
/// the error, `summary.json` and the CSV of the last recorded frame.
fn failing_run(dir: &Path, scene: &str) -> (String, String, String) {
    let out = dir.join("run");
    let o = swesph(&["run", scene, "--dx", "0.02", "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    println!("{}", err.trim());
    assert_eq!(o.status.code(), Some(1), "{err}");
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let csv = dir.join("last.csv");
    ok(swesph(&[
        "replay",
        out.join("run.mcap").to_str().unwrap(),
        "--at",
        "100",
        "--csv",
        csv.to_str().unwrap(),
    ]));
    (err, summary, std::fs::read_to_string(csv).unwrap())
}

#[test]
fn an_unstable_run_stops_naming_particle_time_and_quantity_and_keeps_its_log() {
    let dir = scratch("unstable");
    let good = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/dam_break_dry_1d.ron"),
    )
    .unwrap();
    // A speed limit below the dam-break front speed makes the run "unstable" on purpose.
    let scene = variant(
        &dir,
        "limited.ron",
        &good.replace("cfl: 0.2,", "cfl: 0.2, max_speed: 0.3,"),
    );
    let (err, summary, last) = failing_run(&dir, &scene);
    assert!(
        err.contains("fluid particle") && err.contains("t = ") && err.contains("speed ="),
        "{err}"
    );
    assert!(summary.contains("unstable at t = "), "{summary}");
    assert_eq!(last.lines().count(), 251);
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

#[test]
fn a_particle_that_leaves_the_bed_stops_the_run_and_keeps_its_log() {
    let dir = scratch("off_the_bed");
    let good = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/thacker_1d.ron"),
    )
    .unwrap();
    // A bed that ends at x = 2.6 m: the lens swings past it within the period.
    let scene = variant(
        &dir,
        "short_bed.ron",
        &good.replace(
            "model: Classical,",
            "model: Classical, extent: (min: (-0.1, 0.0), max: (2.6, 0.0)),",
        ),
    );
    let (err, summary, last) = failing_run(&dir, &scene);
    assert!(
        err.contains("left the bed at t = ")
            && err.contains("fluid particle")
            && err.contains("bed.extent"),
        "{err}"
    );
    assert!(summary.contains("left the bed"), "{summary}");
    assert!(last.starts_with("x,y,depth,vx,vy,h,mass,bed\n"), "{last}");
    assert_eq!(last.lines().count(), 101);
}

#[test]
fn bad_rasters_are_errors_that_say_where() {
    let dir = scratch("bad_raster");
    let scene_text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/dem_example.ron"),
    )
    .unwrap();
    let grid = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/data/dem_example.asc"),
    )
    .unwrap();
    let scene = variant(&dir, "dem.ron", &scene_text);
    std::fs::create_dir_all(dir.join("data")).unwrap();
    let cases = [
        // (the raster file's text, or none, and what the error must say)
        (
            None,
            "dem.ron: bed.elevation: data/dem_example.asc: cannot read",
        ),
        (
            Some(grid.replacen("cellsize 0.05", "cellsize", 1)),
            "dem.ron: bed.elevation: data/dem_example.asc: line 5: cellsize needs a number",
        ),
        (
            Some(grid.replacen("ncols 130", "ncols 100", 1)),
            "dem.ron: bed.elevation: data/dem_example.asc: line 7: 130 values where ncols = 100",
        ),
        (
            Some(grid.replacen("xllcorner -0.25", "xllcorner 1.0", 1)),
            "dem.ron: bed.elevation: data/dem_example.asc covers x 1.000 to 7.500, y -0.250 to 2.250, but the fluid and walls span x -0.200 to 4.200",
        ),
        (
            Some({
                // One no-data cell under the reservoir: row 20 from the top, column 10.
                let mut lines: Vec<String> = grid.lines().map(str::to_string).collect();
                let mut cells: Vec<&str> = lines[6 + 19].split(' ').collect();
                cells[9] = "-9999";
                lines[6 + 19] = cells.join(" ");
                lines.join("\n")
            }),
            "dem.ron: bed.elevation: data/dem_example.asc: no-data cell at row 20, column 10 (centre (0.225, 1.275))",
        ),
    ];
    for (raster, expected) in cases {
        let path = dir.join("data/dem_example.asc");
        let _ = std::fs::remove_file(&path);
        if let Some(text) = raster {
            std::fs::write(&path, text).unwrap();
        }
        let o = swesph(&["check", &scene]);
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        println!("{}", err.trim());
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(err.contains(expected), "expected {expected:?} in {err:?}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
}

/// `compare` scores a run against a measured file, writes its figure once, and keeps it
/// unless told to replace it; a bad measured file is an error naming its line.
#[test]
fn compare_scores_a_run_against_measured_depths_and_keeps_its_figure() {
    let dir = scratch("compare");
    let run = dir.join("run");
    ok(swesph(&[
        "run",
        "scenes/dam_break_dry_1d.ron",
        "--dx",
        "0.02",
        "--out",
        run.to_str().unwrap(),
    ]));
    // Ritter's depth (dam at 5 m, d0 = 5 mm) as "measured" at the scene's gauges: x4,
    // reached by the rarefaction at 1 / c0 = 4.5 s, and x6, on the dry bed, reached by
    // the front at 1 / (2 c0) = 2.26 s.
    let (d0, g) = (0.005_f64, 9.81_f64);
    let c0 = (g * d0).sqrt();
    let ritter = |x: f64, t: f64| {
        let xi = (x - 5.0) / t.max(1e-9);
        if xi <= -c0 {
            d0
        } else if xi >= 2.0 * c0 {
            0.0
        } else {
            (2.0 * c0 - xi).powi(2) / (9.0 * g)
        }
    };
    let mut measured = String::from("\tx4\tx6\nt (s)\th (m)\th (m)\n");
    for i in 0..=120 {
        let t = i as f64 * 0.05;
        measured += &format!("{t}\t{}\t{}\n", ritter(4.0, t), ritter(6.0, t));
    }
    let measured_path = dir.join("measured.txt");
    std::fs::write(&measured_path, measured).unwrap();
    let png = dir.join("gauges.png");
    let log = run.join("run.mcap");
    let args = [
        "compare",
        log.to_str().unwrap(),
        measured_path.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
        "--rise",
        "0.0002",
    ];
    let table = ok(swesph(&args));
    let scores = |gauge: &str| -> (f64, f64, f64) {
        let row = (table.lines())
            .find(|l| l.starts_with(&format!("| {gauge} |")))
            .expect(&table);
        let cells: Vec<f64> = row
            .split('|')
            .skip(2)
            .take(4)
            .map(|c| c.trim().parse().unwrap())
            .collect();
        (cells[0], cells[1], cells[3])
    };
    let ((a4, p4, _), (a6, p6, arrival6)) = (scores("x4"), scores("x6"));
    println!(
        "compare against Ritter, dx = 0.02 m: x4 A_s = {a4}, P_s = {p4}; x6 (dry bed) A_s = {a6}, \
         P_s = {p6}, arrival {arrival6:+} s"
    );
    assert!((a4 - 1.0).abs() < 0.01 && p4 < 0.02, "{table}");
    assert!(p6 < 0.5 && arrival6.abs() < 0.3, "{table}");
    let figure = std::fs::read(&png).unwrap();
    assert_eq!(&figure[..4], b"\x89PNG");
    let again = swesph(&args);
    assert!(!again.status.success() && text(&again).contains("exists; pass --force"));
    assert_eq!(std::fs::read(&png).unwrap(), figure);

    std::fs::write(&measured_path, "\tx4\nt (s)\th (m)\n0\t0.1\n0.5\tdeep\n").unwrap();
    let bad = swesph(&args[..3]);
    assert!(
        text(&bad).contains("measured.txt:4: column 2: \"deep\" is not a number"),
        "{}",
        text(&bad)
    );
}

/// `info` lists a log's channels with their message counts, its scene and time range; a
/// log cut short (no summary) is refused with a message that says so; `replay --plot`
/// draws the gauges.
#[test]
fn info_describes_a_log_and_replay_plots_its_gauges() {
    let dir = scratch("info");
    let run = dir.join("run");
    ok(swesph(&[
        "run",
        "scenes/dam_break_dry_1d.ron",
        "--dx",
        "0.02",
        "--until",
        "1",
        "--out",
        run.to_str().unwrap(),
    ]));
    let log = run.join("run.mcap");
    let log = log.to_str().unwrap();
    let info = ok(swesph(&["info", log]));
    let count = |topic: &str| -> u64 {
        let line = (info.lines())
            .find(|l| l.trim_start().starts_with(topic))
            .unwrap_or_else(|| panic!("{topic} missing: {info}"));
        line.split_whitespace()
            .rev()
            .nth(1)
            .unwrap()
            .parse()
            .unwrap()
    };
    // Frames every 0.5 s and gauges every 0.05 s, both at 0 and at the end.
    assert_eq!(
        (count("/particles"), count("/diagnostics")),
        (3, 3),
        "{info}"
    );
    assert_eq!((count("/gauges"), count("/lines")), (21, 0), "{info}");
    assert!(info.contains("scene:        dam_break_dry_1d"), "{info}");
    assert!(info.contains("gauges:       [0] x4, [1] x6"), "{info}");
    assert!(
        count("/foxglove/particles") == 3 && count("/foxglove/walls") == 3,
        "{info}"
    );
    assert!(info.contains("time:         0.000 to 1.000 s"), "{info}");

    let bytes = std::fs::read(log).unwrap();
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let o = ok(swesph(&["info", cut.to_str().unwrap()]));
    assert!(o.contains("TRUNCATED: not closed by its run"), "{o}");

    let png = dir.join("gauges.png");
    ok(swesph(&["replay", log, "--plot", png.to_str().unwrap()]));
    assert_eq!(&std::fs::read(&png).unwrap()[..4], b"\x89PNG");
}

/// `replay --png` draws a frame: a plan view in 2-D, a profile in 1-D; it refuses to
/// replace a picture without --force.
#[test]
fn replay_draws_a_frame_as_a_picture() {
    let dir = scratch("picture");
    for (scene, name) in [
        ("scenes/dem_example.ron", "plan"),
        ("scenes/dam_break_dry_1d.ron", "profile"),
    ] {
        let run = dir.join(name);
        ok(swesph(&[
            "run",
            scene,
            "--until",
            "0.5",
            "--out",
            run.to_str().unwrap(),
        ]));
        let png = dir.join(format!("{name}.png"));
        let args = [
            "replay".to_string(),
            run.join("run.mcap").to_str().unwrap().to_string(),
            "--at".into(),
            "0.5".into(),
            "--png".into(),
            png.to_str().unwrap().to_string(),
        ];
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        assert!(ok(swesph(&args)).contains("t = 0.5 s"));
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[..4], b"\x89PNG", "{name}");
        // The picture has colour in it, not just the white page: well over 1 kB.
        assert!(bytes.len() > 10_000, "{name}: {} bytes", bytes.len());
        let again = swesph(&args);
        assert!(!again.status.success() && text(&again).contains("exists; pass --force"));
    }
    // Every frame of the 1-D run (0 and 0.5 s) as a picture sequence.
    let frames = dir.join("frames");
    let log = dir.join("profile/run.mcap");
    ok(swesph(&[
        "replay",
        log.to_str().unwrap(),
        "--frames",
        frames.to_str().unwrap(),
    ]));
    for name in ["frame_0000.png", "frame_0001.png"] {
        assert_eq!(
            &std::fs::read(frames.join(name)).unwrap()[..4],
            b"\x89PNG",
            "{name}"
        );
    }
    assert!(!frames.join("frame_0002.png").exists());

    // The 2-D run as a looping GIF at half speed: every frame, one size, delays from the
    // frames' times; and as a picture sequence whose pictures share that size.
    let log = dir.join("plan/run.mcap");
    let times: Vec<f64> = (swesph_engine::record::RunLog::read(&log)
        .unwrap()
        .frames
        .iter())
    .map(|f| f.time)
    .collect();
    let gif_path = dir.join("plan.gif");
    let args = [
        "replay",
        log.to_str().unwrap(),
        "--gif",
        gif_path.to_str().unwrap(),
    ];
    assert!(ok(swesph(&[&args[..], &["--speed", "0.5"]].concat())).contains("0.5x real time"));
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(std::fs::File::open(&gif_path).unwrap())
        .unwrap();
    let size = (decoder.width(), decoder.height());
    let mut delays = Vec::new();
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        assert_eq!((frame.width, frame.height), size);
        delays.push(frame.delay);
        // Not a blank page: viridis dots are in it.
        let coloured = frame
            .buffer
            .chunks(4)
            .filter(|p| p[0] != p[1] || p[1] != p[2]);
        assert!(coloured.count() > 1000);
    }
    assert_eq!(delays.len(), times.len());
    let expected = ((times[1] - times[0]) * 100.0 / 0.5).round() as u16;
    assert_eq!(delays[0], expected, "{delays:?}");
    let refused = swesph(&args);
    assert!(!refused.status.success() && text(&refused).contains("exists; pass --force"));
    let bad = swesph(&[&args[..], &["--force", "--speed", "0"]].concat());
    assert!(!bad.status.success() && text(&bad).contains("--speed must be a positive"));

    let frames = dir.join("plan_frames");
    ok(swesph(&[
        "replay",
        log.to_str().unwrap(),
        "--frames",
        frames.to_str().unwrap(),
    ]));
    let png_size = |i: usize| {
        let bytes = std::fs::read(frames.join(format!("frame_{i:04}.png"))).unwrap();
        bytes[16..24].to_vec()
    };
    assert!(
        (1..times.len()).all(|i| png_size(i) == png_size(0)),
        "one size for all"
    );
}

/// A run killed with SIGKILL leaves a log that `info`, `replay` and the log reader read
/// up to its last complete chunk, and that says it is truncated.
#[test]
fn a_killed_run_leaves_a_log_readable_to_its_last_chunk() {
    let dir = scratch("killed");
    let log = common::killed_run(&dir, 4_000_000);

    let info = ok(swesph(&["info", log.to_str().unwrap()]));
    println!("{info}");
    assert!(info.contains("TRUNCATED"), "{info}");
    assert!(info.contains("scene:        dem_example"), "{info}");
    let read = swesph_engine::record::RunLog::read(&log).unwrap();
    assert!(read.truncated.is_some());
    assert!(read.frames.len() >= 2, "{} frames", read.frames.len());
    // Every channel read is listed, Foxglove's and the keyframes too, with its count.
    for (topic, count) in [
        ("/particles", read.frames.len()),
        ("/foxglove/particles", read.frames.len()),
        ("/keyframes", read.keyframes.len()),
    ] {
        let line = format!("{topic} ");
        let listed = (info.lines()).find(|l| l.trim_start().starts_with(&line));
        let listed = listed.unwrap_or_else(|| panic!("{topic} not listed: {info}"));
        assert!(
            listed.ends_with(&format!(" {count} messages")) || count == 0,
            "{listed} against {count}"
        );
    }
    let last = read.frames.last().unwrap();
    assert_eq!(
        last.x.len(),
        read.frames[0].x.len(),
        "the last frame read is whole"
    );
    let csv = dir.join("last.csv");
    let at = last.time.to_string();
    ok(swesph(&[
        "replay",
        log.to_str().unwrap(),
        "--at",
        &at,
        "--csv",
        csv.to_str().unwrap(),
    ]));
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count();
    assert_eq!(rows, last.x.len() + 1);
}

/// Ctrl-C (SIGINT) stops a run after the step in hand: the log is closed with a last
/// frame, summary.json says where it stopped, and the exit code is 130.
#[test]
fn ctrl_c_stops_a_run_and_closes_its_log() {
    let dir = scratch("interrupted");
    let out = dir.join("run");
    let child = Command::new(env!("CARGO_BIN_EXE_swesph"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["run", "scenes/dem_example.ron", "--until", "100", "--out"])
        .arg(&out)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let log = out.join("run.mcap");
    let started = std::time::Instant::now();
    while std::fs::metadata(&log).map_or(0, |m| m.len()) < 2_000_000 {
        assert!(
            started.elapsed().as_secs() < 300,
            "the run wrote too little"
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let done = child.wait_with_output().unwrap();
    let said = format!(
        "{}{}",
        String::from_utf8_lossy(&done.stdout),
        String::from_utf8_lossy(&done.stderr)
    );
    assert_eq!(done.status.code(), Some(130), "{said}");
    assert!(said.contains("interrupted at t = "), "{said}");

    let info = ok(swesph(&["info", log.to_str().unwrap()]));
    assert!(
        info.contains("complete") && !info.contains("TRUNCATED"),
        "{info}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let status = summary["status"].as_str().unwrap();
    assert!(status.starts_with("interrupted at t = "), "{status}");
    let read = swesph_engine::record::RunLog::read(&log).unwrap();
    let last = read.frames.last().unwrap();
    assert_eq!(Some(last.time), summary["simulated_time"].as_f64());
    assert!(last.time < 100.0);
    println!("Ctrl-C: {status}; {} frames", read.frames.len());
    assert_eq!(read.keyframes.last().map(|k| k.time), Some(last.time));
    let until = (last.time + 0.1).to_string();
    let more = dir.join("more");
    ok(swesph(&[
        "resume",
        log.to_str().unwrap(),
        "--until",
        &until,
        "--out",
        more.to_str().unwrap(),
    ]));
}

/// The last frame of a run as CSV bytes.
fn final_csv(dir: &Path, log: &Path, t: f64) -> Vec<u8> {
    let csv = dir.join(format!(
        "{}.csv",
        log.parent().unwrap().file_name().unwrap().to_string_lossy()
    ));
    let _ = std::fs::remove_file(&csv);
    ok(swesph(&[
        "replay",
        log.to_str().unwrap(),
        "--at",
        &t.to_string(),
        "--csv",
        csv.to_str().unwrap(),
    ]));
    std::fs::read(csv).unwrap()
}

/// `resume` continues a run from its last keyframe to the same bytes as the run made in
/// one go: from the end of a shorter run, and from the last keyframe of a killed one.
#[test]
fn resume_equals_the_uninterrupted_run_byte_for_byte() {
    let dir = scratch("resume");
    let run = |name: &str, until: &str| {
        let out = dir.join(name);
        ok(swesph(&[
            "run",
            "scenes/dem_example.ron",
            "--until",
            until,
            "--out",
            out.to_str().unwrap(),
        ]));
        out.join("run.mcap")
    };
    let whole = final_csv(&dir, &run("whole", "1"), 1.0);
    let short = run("short", "0.5");
    // Resumes `log` to t = 1 s in `name` and returns that run's last frame.
    let resume_to_1 = |log: &Path, name: &str| {
        let out = dir.join(name);
        let args = [
            "resume",
            log.to_str().unwrap(),
            "--until",
            "1",
            "--out",
            out.to_str().unwrap(),
        ];
        ok(swesph(&args));
        final_csv(&dir, &out.join("run.mcap"), 1.0)
    };
    assert!(
        whole == resume_to_1(&short, "short-resumed"),
        "resumed from the end of a run"
    );

    let killed = common::killed_run(&dir.join("killed"), 4_000_000);
    let keyframes = swesph_engine::record::RunLog::read(&killed)
        .unwrap()
        .keyframes;
    let from = keyframes.last().expect("a keyframe before the kill").time;
    assert!(
        whole == resume_to_1(&killed, "killed-resumed"),
        "resumed from t = {from} s of a killed run"
    );
    println!(
        "resume: from the end of a 0.5 s run and from t = {from} s of a killed run, both equal the 1 s run byte for byte"
    );
    let refused = swesph(&[
        "resume",
        short.to_str().unwrap(),
        "--until",
        "0.2",
        "--out",
        dir.join("x").to_str().unwrap(),
    ]);
    assert!(
        !refused.status.success()
            && text(&refused).contains("--until must be later than the keyframe")
    );
}

/// A scene's run-up zone lands in summary.json, and `replay --png` draws a 1-D window
/// with a measured profile over it; a window the wrong way round is refused.
#[test]
fn run_up_is_summarised_and_a_measured_profile_is_drawn_over_the_run() {
    let dir = scratch("runup");
    let run = dir.join("beach");
    let printed = ok(swesph(&[
        "run",
        "scenes/solitary_wave_beach.ron",
        "--dx",
        "0.05",
        "--out",
        run.to_str().unwrap(),
    ]));
    assert!(
        printed.contains("maximum run-up in beach: bed elevation"),
        "{printed}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    let reached = &summary["runup"][0]["reached"];
    assert_eq!(summary["runup"][0]["zone"], "beach");
    // Above still water and on the beach, inland of the initial shoreline.
    assert!(reached["elevation"].as_f64().unwrap() > 0.01, "{summary}");
    assert!(reached["x"].as_f64().unwrap() < 0.0, "{summary}");

    let measured = dir.join("measured.txt");
    std::fs::write(&measured, "0.0 0.01\n1.0 0.0\n2.0 0.0\n").unwrap();
    let png = dir.join("profile.png");
    let log = run.join("run.mcap");
    let args = |x_range: [&str; 2]| {
        [
            "replay",
            log.to_str().unwrap(),
            "--at",
            "8.74",
            "--png",
            png.to_str().unwrap(),
            "--x-range",
            x_range[0],
            x_range[1],
            "--y-range",
            "-0.01",
            "0.03",
            "--measured",
            measured.to_str().unwrap(),
            "--measured-scale",
            "0.3",
            "--force",
        ]
        .map(String::from)
    };
    let good = args(["-1", "4"]);
    ok(swesph(&good.iter().map(String::as_str).collect::<Vec<_>>()));
    assert_eq!(&std::fs::read(&png).unwrap()[..4], b"\x89PNG");
    let bad = args(["4", "-1"]);
    let refused = swesph(&bad.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(!refused.status.success() && text(&refused).contains("--x-range needs MIN < MAX"));
}

/// A scene asking for the maximum-depth map gets `max_depth.asc` on its bed raster's
/// cells: the reservoir's depth where it started, no data where the flood has not come.
#[test]
fn the_maximum_depth_map_covers_the_bed_and_holds_where_water_went() {
    let dir = scratch("max_depth");
    let run = dir.join("flood");
    let printed = ok(swesph(&[
        "run",
        "scenes/dem_example.ron",
        "--until",
        "0.5",
        "--out",
        run.to_str().unwrap(),
    ]));
    assert!(printed.contains("max_depth.asc"), "{printed}");
    let map = swesph_engine::scene::Raster::read(&run.join("max_depth.asc")).unwrap();
    let bed =
        swesph_engine::scene::Raster::read(std::path::Path::new("scenes/data/dem_example.asc"))
            .unwrap();
    // One cell per bed particle: the raster's cells over the walls' box and a margin.
    assert_eq!(map.cell, bed.cell);
    let shift = (map.origin - bed.origin) / bed.cell;
    assert!(
        (shift - shift.round()).abs().max_element() < 1e-9,
        "on the raster's centres"
    );
    let (lo, hi) = map.bounds();
    assert!(
        lo.x <= -0.2 && lo.y <= -0.2 && hi.x >= 4.2 && hi.y >= 2.2,
        "{lo} {hi}"
    );
    // At 0.5 s the front is short of x = 3 m.
    let at = |x: f64, y: f64| {
        let cell = ((glam::DVec2::new(x, y) - map.origin) / map.cell).round();
        map.value(cell.x as usize, cell.y as usize)
    };
    // At t = 0, the depth of the column nearest that cell: the map holds at least it.
    let first = &swesph_engine::record::RunLog::read(&run.join("run.mcap"))
        .unwrap()
        .frames[0];
    let nearest = (0..first.x.len())
        .min_by(|&a, &b| {
            let d = |i: usize| (first.x[i] - 0.475).hypot(first.y[i] - 1.025);
            d(a).total_cmp(&d(b))
        })
        .unwrap();
    let (reservoir, initial) = (at(0.475, 1.025), first.depth[nearest]);
    assert!(
        reservoir >= initial - 1e-3 && reservoir < 1.2 * initial,
        "reservoir {reservoir} m, started at {initial} m"
    );
    assert!(
        at(3.475, 1.025).is_nan(),
        "dry far end {}",
        at(3.475, 1.025)
    );
    // A run that does not ask for it writes none; --force removes the old one.
    ok(swesph(&[
        "run",
        "scenes/dam_break_dry_1d.ron",
        "--until",
        "0.1",
        "--force",
        "--out",
        run.to_str().unwrap(),
    ]));
    assert!(!run.join("max_depth.asc").exists());
}
