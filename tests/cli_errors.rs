//! Bad input and unstable runs through the command line: one-line errors that say
//! where, and runs that stop naming the particle, the time and the quantity while
//! keeping their log.

mod common;

use std::path::Path;

use common::cli::{ok, scratch, swesph, variant};

#[test]
fn bad_input_is_a_one_line_error_naming_where() {
    let dir = scratch("bad");
    let good = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/dam_break_dry_1d.ron"),
    )
    .unwrap();
    let with_terms = |terms: &str| {
        let end = good.rfind(')').unwrap();
        format!("{}    source_terms: [{terms}],\n)", &good[..end])
    };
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
        // Source terms (E13): unknown, out of range, or meaningless in the scene.
        (
            variant(&dir, "tides.ron", &with_terms("Tides(period: 12.0)")),
            "Tides",
        ),
        (
            variant(&dir, "drag.ron", &with_terms("LinearFriction(k: -1.0)")),
            "source_terms[0].k: a drag rate must be 0 or more (1/s), got -1",
        ),
        (
            variant(&dir, "no_k.ron", &with_terms("LinearFriction()")),
            "k",
        ),
        (
            variant(&dir, "coriolis_1d.ron", &with_terms("Coriolis(f: 1e-4)")),
            "source_terms[0]: Coriolis turns the flow sideways: it needs dimension 2",
        ),
        (
            variant(
                &dir,
                "damping.ron",
                &with_terms("Damping(from: (2.0, 0.0), to: (2.0, 0.0), rate: 1.0)"),
            ),
            "source_terms[0].to: must differ from `from`",
        ),
        (
            variant(&dir, "nameless.ron", &with_terms("Custom(name: \"\")")),
            "source_terms[0].name: a custom term needs the name",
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
