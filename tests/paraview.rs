//! A run for ParaView, checked with VTK's own XML readers (tests/vtk_check.py): every
//! frame of `replay --vtk` opens with its columns and fields as the log holds them, to
//! the bit, at the log's times; the bed and the walls open beside them.

mod common;

use std::path::Path;

use common::cli::{ok, scratch, swesph, text};
use swesph_engine::record::RunLog;
use swesph_engine::scene::{build_bed, load_scene};

#[test]
fn a_run_exported_for_paraview_reads_back_in_vtk_as_logged() {
    let dir = scratch("paraview");
    let run = dir.join("run");
    ok(swesph(&[
        "run",
        "scenes/dem_example.ron",
        "--until",
        "0.3",
        "--set",
        "outputs.maps=[]",
        "--out",
        run.to_str().unwrap(),
    ]));
    let log_path = run.join("run.mcap");
    let vtk = dir.join("vtk");
    let args = [
        "replay",
        log_path.to_str().unwrap(),
        "--vtk",
        vtk.to_str().unwrap(),
    ];
    let printed = ok(swesph(&args));
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/vtk_check.py");
    let seen = common::python::json(&[script.as_os_str(), "read".as_ref(), vtk.as_os_str()]);
    let log = RunLog::read(&log_path).unwrap();
    let frames = seen["frames"].as_array().unwrap();
    assert_eq!(frames.len(), log.frames.len());
    for (read, frame) in frames.iter().zip(&log.frames) {
        let t = frame.time;
        assert_eq!(
            read["time"].as_f64(),
            Some(t),
            "the series' times are the frames'"
        );
        let n = frame.x.len() as u64;
        assert_eq!(
            (read["points"].as_u64(), read["verts"].as_u64()),
            (Some(n), Some(n)),
            "{t}"
        );
        let names = ["bed", "depth", "h", "mass", "speed", "surface", "velocity"];
        assert_eq!(read["arrays"], serde_json::json!(names), "{t}");
        assert_eq!(read["velocity_components"], 3);
        assert_eq!(
            read["z_is_surface"], true,
            "{t}: a column stands at its surface"
        );
        let depth: Vec<f64> = serde_json::from_value(read["depth"].clone()).unwrap();
        assert_eq!(depth, frame.depth, "{t}: the depths to the bit");
    }
    let (scene, _) = load_scene(Path::new("scenes/dem_example.ron")).unwrap();
    let bed = build_bed(&scene).unwrap().unwrap();
    let (nx, ny) = (bed.grid.nx as i64 - 1, bed.grid.ny as i64 - 1);
    assert_eq!(
        seen["bed"]["extent"],
        serde_json::json!([0, nx, 0, ny, 0, 0])
    );
    let range = |f: fn(f64, f64) -> f64| bed.elevation.iter().copied().reduce(f).unwrap();
    assert_eq!(
        seen["bed"]["elevation"],
        serde_json::json!([range(f64::min), range(f64::max)])
    );
    assert_eq!(seen["bed"]["z_is_elevation"], true);
    let outlines: usize = scene
        .wall_pieces()
        .iter()
        .map(|(s, _)| s.outlines().len())
        .sum();
    assert_eq!(seen["walls"]["lines"].as_u64(), Some(outlines as u64));
    println!(
        "{printed}VTK read {} frames of {} columns, the depths to the bit, a bed of {} x {} and {} wall outlines",
        frames.len(),
        log.frames[0].x.len(),
        nx + 1,
        ny + 1,
        outlines
    );
    // A second export into the same folder is refused and changes nothing.
    let series = std::fs::read(vtk.join("run.pvd")).unwrap();
    let refused = swesph(&args);
    assert!(!refused.status.success());
    assert!(
        text(&refused).contains("run.pvd: exists; pass --force"),
        "{}",
        text(&refused)
    );
    assert_eq!(std::fs::read(vtk.join("run.pvd")).unwrap(), series);
}
