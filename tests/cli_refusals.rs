//! What the command line refuses before it allocates or writes, and what it warns
//! about in a scene that is valid but likely wrong: each a line that names the field.

mod common;

use std::path::Path;
use std::process::Command;

use common::cli::{ok, scratch, swesph, text, variant};
use swesph::engine::record::RunLog;

/// A failing command's single line of error.
fn refused(args: &[&str]) -> String {
    let out = swesph(args);
    let err = String::from_utf8_lossy(&out.stderr).trim().to_string();
    println!("swesph {}: {err}", args.join(" "));
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// A scene whose dx implies ~1e12 particles, or whose frame interval implies a log of
/// hundreds of terabytes, is refused with the estimate before anything is allocated or
/// written; `check` gives the same estimate.
#[test]
fn a_run_too_big_for_the_machine_is_refused_before_it_allocates() {
    let dir = scratch("too_big");
    let out = dir.join("never");
    let o = out.to_str().unwrap();
    for args in [
        vec![
            "run",
            "scenes/radial_dam_break.ron",
            "--dx",
            "1e-6",
            "--out",
            o,
        ],
        vec!["check", "scenes/radial_dam_break.ron", "--dx", "1e-6"],
    ] {
        let err = refused(&args);
        assert_eq!(err.lines().count(), 1, "{err}");
        for expected in [
            "about 7.85e11 particles",
            "PB of memory",
            "available",
            "--no-size-check",
        ] {
            assert!(err.contains(expected), "{expected}: {err}");
        }
    }
    let tiny_frames = ["--set", "outputs.frame_interval=1e-9"];
    let err = refused(
        &[
            &["run", "scenes/radial_dam_break.ron", "--out", o][..],
            &tiny_frames,
        ]
        .concat(),
    );
    assert!(
        err.contains("3.00e8 frames") && err.contains("TB") && err.contains("free under"),
        "{err}"
    );
    assert!(!out.exists(), "the refused runs created their folder");
}

/// What `check` estimates before spawning agrees with what spawning then makes, and a
/// run's log with its estimate.
#[test]
fn the_estimate_agrees_with_the_scene_as_spawned_and_run() {
    for name in [
        "radial_dam_break.ron",
        "soares_frazao_2007_obstacle.ron",
        "dem_example.ron",
        "monai_valley.ron",
    ] {
        let scene = common::scene(name);
        let e = scene.estimate().unwrap();
        let mut world = bevy_ecs::world::World::new();
        let spawned = swesph::engine::scene::spawn_scene(&mut world, &scene);
        let ratio = |estimate: f64, made: usize| estimate / made.max(1) as f64;
        let (fluid, walls) = (
            ratio(e.fluid_particles, spawned.fluid_particles),
            ratio(e.wall_particles, spawned.wall_particles),
        );
        println!(
            "{name}: estimate / spawned: fluid {fluid:.3}, walls {walls:.3}, bed {:.3}",
            ratio(e.bed_particles, spawned.bed_particles)
        );
        // Overlaps, walls and dry parts are counted: the estimate errs high, a little.
        assert!((0.98..1.15).contains(&fluid), "{name}: fluid {fluid}");
        assert!(
            spawned.wall_particles == 0 || (0.95..1.1).contains(&walls),
            "{name}: walls {walls}"
        );
        assert_eq!(e.bed_particles as usize, spawned.bed_particles, "{name}");
    }
    let dir = scratch("estimate_log");
    for scene in ["scenes/radial_dam_break.ron", "scenes/dem_example.ron"] {
        let out = dir.join(Path::new(scene).file_stem().unwrap());
        ok(swesph(&[
            "run",
            scene,
            "--until",
            "1",
            "--checkpoint-every",
            "1000",
            "--out",
            out.to_str().unwrap(),
        ]));
        let loaded =
            swesph::engine::scene::load_scene(&Path::new(env!("CARGO_MANIFEST_DIR")).join(scene))
                .unwrap()
                .0;
        let sized = swesph::run::apply_overrides(loaded, None, Some(1.0)).unwrap();
        let estimated = sized.estimate().unwrap().log_bytes;
        let written = std::fs::metadata(out.join("run.mcap")).unwrap().len() as f64;
        println!(
            "{scene} to t = 1 s: log {written:.3e} B, estimated {estimated:.3e} B ({:.2}x)",
            estimated / written
        );
        assert!((0.6..1.6).contains(&(estimated / written)), "{scene}");
    }
}

/// `--threads` far beyond the cores (100,000 on 2 cores never finished starting) and 0
/// are refused by every command that takes it.
#[test]
fn a_thread_count_the_machine_cannot_serve_is_refused() {
    let cores = std::thread::available_parallelism().unwrap().get();
    let most = (8 * cores).to_string();
    for threads in ["0", "100000"] {
        for command in [
            &["run", "scenes/radial_dam_break.ron"][..],
            &["bench", "--steps", "1"],
        ] {
            let out = swesph(&[command, &["--threads", threads]].concat());
            let err = String::from_utf8_lossy(&out.stderr).to_string();
            assert_eq!(out.status.code(), Some(2), "{err}");
            assert!(err.contains(&format!("give 1 to {most}")), "{err}");
        }
    }
    let options = swesph::run::RunOptions {
        threads: Some(100_000),
        ..Default::default()
    };
    let scene = common::scene("radial_dam_break.ron");
    let err = swesph::run::run_scene(scene, "", &options)
        .unwrap_err()
        .to_string();
    assert!(err.contains(&format!("give 1 to {most}")), "{err}");
}

/// A valid scene that is likely wrong gets a warning naming the field, from `check` and
/// `run`, and in `summary.json`.
#[test]
fn likely_mistakes_are_warned_about_naming_the_field() {
    let channel = "scenes/open_channel_level_2d.ron";
    let cases: [(&[&str], &str); 5] = [
        (
            &["--set", "outputs.gauges[0].position=(50.0, 0.2)"],
            "warning: outputs.gauges[0] (\"centre\"): (50, 0.2) lies outside the scene's extent",
        ),
        (
            &["--set", "open_boundaries[0].inward=(-1.0, 0.0)"],
            "warning: open_boundaries[0].inward: (-1, 0) points away from the water",
        ),
        (
            &[
                "--set",
                "open_boundaries[1].from=(1.0, 0.0)",
                "--set",
                "open_boundaries[1].to=(1.0, 0.4)",
            ],
            "warning: open_boundaries[1]: water lies on both sides of it",
        ),
        (
            &["--set", "walls[0]=Box(min: (-0.02, -0.1), max: (2.2, 0.0))"],
            "warning: open_boundaries[0]: the wall beside its end (0, 0) stops short of its buffer",
        ),
        (
            &[
                "--set",
                "fluid=[(shape: Box(min: (0.0, 0.0), max: (2.0, 0.4)), depth: 0.1), (shape: Box(min: (0.5, 0.0), max: (1.0, 0.4)), depth: 0.1)]",
            ],
            "warning: fluid[1] places no water: of its 494 lattice sites, 494 lie in an earlier region",
        ),
    ];
    for (sets, expected) in cases {
        let said = ok(swesph(&[&["check", channel][..], sets].concat()));
        let warnings: Vec<&str> = said
            .lines()
            .filter(|l| l.starts_with("warning: "))
            .collect();
        println!("{}", warnings.join("\n"));
        assert_eq!(warnings.len(), 1, "{said}");
        assert!(warnings[0].starts_with(expected), "{expected}: {said}");
    }
    // None of the built-in scenes is warned about.
    for entry in std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "ron") {
            let clean = ok(swesph(&["check", path.to_str().unwrap()]));
            assert!(!clean.contains("warning"), "{clean}");
        }
    }
    let dir = scratch("warned");
    let out = dir.join("run");
    let said = ok(swesph(&[
        "run",
        channel,
        "--until",
        "0.05",
        "--set",
        "outputs.gauges[0].position=(50.0, 0.2)",
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(said.contains("warning: outputs.gauges[0]"), "{said}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(
        summary["warnings"][0]
            .as_str()
            .unwrap()
            .starts_with("outputs.gauges[0]"),
        "{summary}"
    );
}

/// A scene that places no water says what became of each region: inside walls, above
/// the water level.
#[test]
fn a_scene_without_water_says_why_for_each_region() {
    let err = refused(&[
        "check",
        "scenes/thacker_1d.ron",
        "--set",
        "fluid[0].level=-5.0",
    ]);
    assert!(err.contains("fluid[0] places no water: of its 800 lattice sites, 800 lie where the water has no depth"), "{err}");
    let err = refused(&[
        "check",
        "scenes/dam_break_dry_1d.ron",
        "--set",
        "walls[0]=Box(min: (-0.1, 0.0), max: (6.0, 0.0))",
    ]);
    assert!(
        err.contains("fluid[0] places no water: of its") && err.contains("lie inside walls"),
        "{err}"
    );
}

/// Errors name values as a scene writes them, never a Rust type.
#[test]
fn an_inverted_box_is_named_in_the_scenes_own_terms() {
    let err = refused(&[
        "check",
        "scenes/radial_dam_break.ron",
        "--set",
        "fluid[0].shape=Box(min: (1.0, 1.0), max: (-1.0, 2.0))",
    ]);
    assert!(
        err.ends_with("fluid[0].shape: max must exceed min, got min (1, 1) max (-1, 2)"),
        "{err}"
    );
}

/// A broken TIFF is named as one (rasterio's bad GeoTIFFs are in tests/gis.rs).
#[test]
fn a_broken_tiff_is_named_as_one() {
    let dir = scratch("tiff");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scene = variant(
        &dir,
        "dem.ron",
        &std::fs::read_to_string(root.join("scenes/dem_example.ron")).unwrap(),
    );
    std::fs::create_dir_all(dir.join("data")).unwrap();
    std::fs::write(
        dir.join("data/dem_example.asc"),
        b"II*\0\x08\0\0\0\x0e\0\xff\xfe",
    )
    .unwrap();
    let err = refused(&["check", &scene]);
    assert!(
        err.contains("bed.elevation: data/dem_example.asc: not a readable TIFF: "),
        "{err}"
    );
}

/// `replay` with nothing to do, or asked for gauges a run does not have, says so and
/// writes nothing.
#[test]
fn replay_refuses_what_it_has_nothing_for() {
    let dir = scratch("replay_nothing");
    let out = dir.join("run");
    common::cli::run_coarse_ritter(&out, Some("0.5"));
    let log = out.join("run.mcap");
    let l = log.to_str().unwrap();
    let bare = swesph(&["replay", l]);
    assert_eq!(bare.status.code(), Some(2));
    assert!(
        text(&bare).contains("the following required arguments were not provided"),
        "{}",
        text(&bare)
    );
    let csv = dir.join("lines.csv");
    let err = refused(&["replay", l, "--lines", csv.to_str().unwrap()]);
    assert!(
        err.contains("the run has no line gauges (outputs.lines)"),
        "{err}"
    );
    assert!(!csv.exists());
    assert!(RunLog::read(&log).unwrap().line_names.is_empty());
}

/// `swesph` with no command says what it is about to do, and how to see the commands.
#[test]
fn bare_swesph_says_it_runs_the_default_scene() {
    let dir = scratch("bare");
    let out = Command::new(env!("CARGO_BIN_EXE_swesph"))
        .current_dir(&dir)
        .output()
        .unwrap();
    let said = ok(out);
    let first = said.lines().next().unwrap();
    println!("{first}");
    assert!(
        first.contains("runs the built-in scene") && first.contains("swesph --help"),
        "{said}"
    );
    assert!(dir.join("runs/dam_break_dry_1d/run.mcap").exists());
}
