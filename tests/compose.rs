//! Scenes that compose: a scene built on another (`base`), values read from files of
//! their own (`Include`), fields set from the command line (`--set`), errors that name
//! the file the field sits in, and a run that records the scene as resolved.

mod common;

use std::path::{Path, PathBuf};

use common::cli::{ok, scratch};

use swesph_engine::scene::{Roughness, Scene, load_scene, load_scene_with};

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

const BASE: &str = r#"// Ritter's channel, coarse
Scene(
    version: 1,
    name: "channel",
    dimension: 1,
    numerics: (particle_spacing: 0.02, h_over_dx: 1.0),
    fluid: [(shape: Box(min: (0.0, 0.0), max: (5.0, 0.0)), depth: 0.005)],
    walls: Include("walls.ron"),
    end_time: 4.0,
    outputs: (frame_interval: 1.0, gauges: [(name: "dam", position: (5.0, 0.0))]),
)"#;

const WALLS: &str =
    "[Box(min: (-0.1, 0.0), max: (0.0, 0.0)), Box(min: (10.0, 0.0), max: (10.1, 0.0))]";

/// A folder with the base, its walls and a scene built on it.
fn folder(name: &str) -> PathBuf {
    let dir = scratch(name);
    write(&dir, "base.ron", BASE);
    write(&dir, "walls.ron", WALLS);
    write(
        &dir,
        "fine.ron",
        r#"Scene(base: "base.ron", name: "channel_fine", numerics: (cfl: 0.15),
                 bed: (manning: Uniform(0.02)),
                 outputs: (gauges: Include("parts/gauges.ron")))"#,
    );
    std::fs::create_dir_all(dir.join("parts")).unwrap();
    write(
        &dir,
        "parts/gauges.ron",
        r#"[(name: "x45", position: (4.5, 0.0)), (name: "x6", position: (6.0, 0.0))]"#,
    );
    dir
}

#[test]
fn a_scene_on_a_base_changes_only_what_it_names() {
    let dir = folder("compose-base");
    let (base, base_text) = load_scene(&dir.join("base.ron")).unwrap();
    let (fine, text) = load_scene(&dir.join("fine.ron")).unwrap();
    // Resolved: the walls from their file, the base's comment gone.
    assert_eq!(base.walls.len(), 2);
    assert!(
        !base_text.contains("Include") && !text.contains("base:"),
        "{text}"
    );
    assert_eq!(fine.name, "channel_fine");
    assert_eq!(fine.numerics.cfl, 0.15);
    // The fields the scene did not name are the base's.
    assert_eq!(fine.numerics.particle_spacing, 0.02);
    assert_eq!(fine.numerics.h_over_dx, 1.0);
    assert_eq!(fine.walls, base.walls);
    assert_eq!(fine.outputs.frame_interval, 1.0);
    assert_eq!(fine.bed.manning, Some(Roughness::Uniform(0.02)));
    let gauges: Vec<&str> = fine
        .outputs
        .gauges
        .iter()
        .map(|g| g.name.as_str())
        .collect();
    assert_eq!(gauges, ["x45", "x6"], "a list is replaced whole");
    // The resolved text is a scene of its own.
    let again: Scene = swesph_engine::scene::parse_scene(&text, "resolved.ron").unwrap();
    assert_eq!(again, fine);
}

#[test]
fn fields_set_from_the_command_line() {
    let dir = folder("compose-set");
    let sets = [
        "numerics.cfl=0.1".to_string(),
        "bed.manning=Uniform(0.03)".to_string(),
        "fluid[0].depth=0.01".to_string(),
        "outputs.gauges=[]".to_string(),
    ];
    let (scene, _) = load_scene_with(&dir.join("fine.ron"), &sets).unwrap();
    assert_eq!(scene.numerics.cfl, 0.1);
    assert_eq!(scene.bed.manning, Some(Roughness::Uniform(0.03)));
    assert_eq!(scene.fluid[0].depth, Some(0.01));
    assert!(scene.outputs.gauges.is_empty());
    assert_eq!(scene.numerics.particle_spacing, 0.02, "the rest stays");
}

#[test]
fn errors_name_the_file_and_field_where_they_sit() {
    let dir = folder("compose-errors");
    let error = |scene: &str, sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        load_scene_with(&dir.join(scene), &sets)
            .unwrap_err()
            .to_string()
    };
    write(
        &dir,
        "bad.ron",
        r#"Scene(base: "base.ron", numerics: (cfl: -0.1))"#,
    );
    assert_eq!(
        error("bad.ron", &[]),
        format!(
            "{}: numerics.cfl: must be in (0, 1], got -0.1",
            dir.join("bad.ron").display()
        )
    );
    // A bad value in the base is the base's.
    write(
        &dir,
        "base_bad.ron",
        &BASE.replace("depth: 0.005", "depth: -0.005"),
    );
    write(
        &dir,
        "on_bad.ron",
        r#"Scene(base: "base_bad.ron", name: "x")"#,
    );
    let e = error("on_bad.ron", &[]);
    assert!(
        e.starts_with(&format!(
            "{}: fluid[0].depth:",
            dir.join("base_bad.ron").display()
        )),
        "{e}"
    );
    // A misspelt field in an included file: that file, its line.
    write(
        &dir,
        "walls.ron",
        "[\n  Box(min: (-0.1, 0.0), max: (0.0, 0.0)),\n  Circle(centr: (1.0, 0.0), radius: 1.0),\n]",
    );
    let e = error("base.ron", &[]);
    assert!(
        e.starts_with(&format!("{}:3:", dir.join("walls.ron").display())) && e.contains("centr"),
        "{e}"
    );
    write(&dir, "walls.ron", WALLS);
    // What --set names.
    assert_eq!(
        error("fine.ron", &["numerics.cfl=2"]),
        "--set: numerics.cfl: must be in (0, 1], got 2"
    );
    assert_eq!(
        error("fine.ron", &["fluid[3].depth=1"]),
        "--set: fluid[3]: the list has 1 entries"
    );
    assert_eq!(
        error("fine.ron", &["cfl"]),
        "--set: cfl: expected PATH=VALUE, as numerics.cfl=0.15"
    );
    assert!(error("fine.ron", &["numerics.cfl=(1"]).starts_with("--set:1:3:"));
    // Cycles and missing files.
    write(&dir, "loop.ron", r#"Scene(base: "loop.ron", name: "x")"#);
    let e = error("loop.ron", &[]);
    let looped = dir.join("loop.ron").display().to_string();
    assert_eq!(e, format!("{looped}: base: {looped}: includes itself"));
    write(&dir, "lost.ron", r#"Scene(base: "nowhere.ron", name: "x")"#);
    let e = error("lost.ron", &[]);
    assert!(
        e.contains("lost.ron: base: ") && e.contains("nowhere.ron: cannot read"),
        "{e}"
    );
}

#[test]
fn every_scene_reads_the_same_through_the_composing_path() {
    // A --set sends a scene through the tree, the printer and back: each of the
    // project's scenes must come out as it reads directly, with the one field changed.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "ron") {
            continue;
        }
        let (mut direct, _) = load_scene(&path).unwrap();
        let (resolved, _) = load_scene_with(&path, &["end_time=0.125".into()])
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        direct.end_time = 0.125;
        assert!(
            resolved == direct,
            "{} differs through the tree",
            path.display()
        );
        count += 1;
    }
    assert!(count >= 18);
    println!("{count} scenes read the same through the composing path");
}

#[test]
fn a_run_records_the_scene_as_resolved_and_a_parameter_study_is_a_loop() {
    let dir = folder("compose-run");
    let mut depths = Vec::new();
    for cfl in ["0.1", "0.2"] {
        let out = dir.join(format!("cfl-{cfl}"));
        let run = std::process::Command::new(env!("CARGO_BIN_EXE_swesph"))
            .args([
                "run",
                "base.ron",
                "--set",
                &format!("numerics.cfl={cfl}"),
                "--out",
            ])
            .arg(&out)
            .current_dir(&dir)
            .output()
            .unwrap();
        ok(run);
        let log = swesph_engine::record::RunLog::read(&out.join("run.mcap")).unwrap();
        let text = &log.metadata["scene"]["text"];
        assert!(
            text.contains(&format!("cfl: {cfl}")) && text.contains("10.1"),
            "{text}"
        );
        depths.push(log.gauges.last().unwrap().depth.clone());
    }
    // The walls came from their file. At the dam Ritter's depth is the critical 4/9 d0
    // whatever the Courant number, which changes only the steps.
    let critical = 4.0 / 9.0 * 0.005;
    for d in &depths {
        let error = (d[0] - critical).abs() / critical;
        println!(
            "depth at the dam at 4 s: {:.6e} m against {critical:.6e} (relative {error:.1e})",
            d[0]
        );
        // Measured 5.4e-4 at dx 0.02 m.
        assert!(error < 1.5e-3, "{d:?}");
    }
    assert_ne!(
        depths[0], depths[1],
        "the set Courant number made no difference"
    );
}
