//! The run log opens in an independent reader: the Python `mcap` package, with the
//! `jsonschema` package to check every message against its channel's schema (installed
//! by `common::python`).

mod common;

use std::path::Path;
use std::process::Command;

use swesph_engine::record::RunLog;

#[test]
fn python_mcap_reads_the_run_log() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("python-reader");
    let _ = std::fs::remove_dir_all(&dir);
    let run = Command::new(env!("CARGO_BIN_EXE_swesph"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "run",
            "scenes/dam_break_wet_1d.ron",
            "--dx",
            "0.02",
            "--until",
            "2",
        ])
        .args(["--out", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let log_path = dir.join("run.mcap");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/read_run.py");
    let seen = common::python::json(&[script.as_os_str(), log_path.as_os_str()]);
    println!("Python mcap reader: {}", seen["counts"]);
    let ours = RunLog::read(&log_path).unwrap();
    assert_eq!(seen["counts"]["/particles"], ours.frames.len());
    assert_eq!(seen["counts"]["/gauges"], ours.gauges.len());
    assert_eq!(seen["counts"]["/diagnostics"], ours.diagnostics.len());
    assert_eq!(ours.frames.len(), 5, "frames at 0, 0.5, 1, 1.5, 2 s");
    assert_eq!(ours.gauges.len(), 41, "gauges every 0.05 s");
    assert_eq!(seen["counts"]["/keyframes"], ours.keyframes.len());
    assert_eq!(ours.keyframes.len(), 1, "a keyframe at the end");
    assert_eq!(seen["counts"]["/foxglove/walls"], ours.frames.len());
    // Frames and wall updates; gauges, diagnostics, keyframes.
    let total =
        2 * ours.frames.len() + ours.gauges.len() + ours.diagnostics.len() + ours.keyframes.len();
    assert_eq!(seen["statistics_messages"], total);
    assert_eq!(seen["compression"], serde_json::json!(["zstd"]));
    assert_eq!(
        seen["invalid_messages"], 0,
        "messages out of their schema: {}",
        seen["first_invalid"]
    );
    assert_eq!(
        seen["schemas"]["/particles"],
        serde_json::json!(["foxglove.PointCloud", "protobuf", "protobuf"])
    );
    assert_eq!(
        seen["schemas"]["/foxglove/walls"][0],
        "foxglove.SceneUpdate"
    );
    assert_eq!(seen["schemas"]["/keyframes"][2], "cbor");
    // The last frame, as protobuf's own decoder reads it: the 375 columns (250 deep, 125
    // at the shallow side's 2 dx) with the default fields, in f32 from the domain's
    // corner, as ours reads them.
    let last = ours.frames.last().unwrap();
    assert_eq!(seen["cloud_time"], 2.0);
    assert_eq!(seen["cloud_frame_id"], "swesph");
    assert_eq!(
        seen["cloud_fields"],
        serde_json::json!(["x", "y", "depth", "vx", "vy", "h", "mass", "bed"])
    );
    let column = |name: &str| -> Vec<f64> {
        (seen["cloud"][name].as_array().unwrap().iter())
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    assert_eq!(last.x.len(), 375);
    assert_eq!(column("x"), last.x);
    assert_eq!(column("depth"), last.depth);
    assert_eq!(column("h"), last.h);
    // The keyframe, from cbor2: exact.
    let keyframe = ours.keyframes.last().unwrap();
    assert_eq!(seen["keyframe_time"], keyframe.time);
    let x: Vec<f64> = (seen["keyframe_fluid_x"].as_array().unwrap().iter())
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(x, keyframe.fluid.x);
    assert_eq!(
        seen["metadata"],
        serde_json::json!(["command_line", "program", "scene"])
    );
    assert!(
        seen["scene_starts"]
            .as_str()
            .unwrap()
            .starts_with("// Stoker")
    );
}

/// A log whose run was killed (SIGKILL) reads in the Python reader's streaming mode up
/// to its last complete chunk: the same messages ours reads.
#[test]
fn python_mcap_reads_a_killed_run_to_its_last_chunk() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("python-killed");
    let log = common::killed_run(&dir, 1_500_000);
    let script = r#"
import json, sys
from mcap.reader import NonSeekingReader
counts = {}
try:
    for schema, channel, message in NonSeekingReader(open(sys.argv[1], "rb")).iter_messages(log_time_order=False):
        counts[channel.topic] = counts.get(channel.topic, 0) + 1
except Exception as e:
    counts["stopped"] = type(e).__name__
print(json.dumps(counts))
"#;
    let seen = common::python::json(&["-c".as_ref(), script.as_ref(), log.as_os_str()]);
    println!("Python mcap reader on a killed run: {seen}");
    let ours = RunLog::read(&log).unwrap();
    assert!(ours.truncated.is_some() && ours.frames.len() >= 2);
    assert_eq!(seen["/particles"], ours.frames.len());
    assert_eq!(seen["/gauges"], ours.gauges.len());
    assert!(
        seen["stopped"].is_string(),
        "the reader meets the unfinished chunk"
    );
}
