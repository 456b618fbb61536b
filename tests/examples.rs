//! The programs of `examples/`, run as a user runs them (cargo builds them with the
//! tests): a user-written damping zone run to a log, resumed from its keyframe to the
//! same bytes as a run made in one go, and the discharge that the log reader computes
//! from that log against Ritter's.

mod common;

use std::path::Path;
use std::process::Command;

use common::cli::{ok, scratch};

use swesph::engine::record::RunLog;
use swesph::export::frame_csv;

/// An example's binary, which `cargo test` builds into `examples/` beside the tests.
fn example(name: &str) -> Command {
    let deps = std::env::current_exe().expect("the test's path");
    let path = deps
        .parent()
        .and_then(Path::parent)
        .expect("target/<profile>/deps")
        .join("examples")
        .join(name);
    assert!(path.exists(), "{} is not built", path.display());
    let mut command = Command::new(path);
    command.current_dir(env!("CARGO_MANIFEST_DIR"));
    command
}

/// The last frame of a log as CSV (equal states give equal bytes), and the energy the
/// damping zone had absorbed by then, from the last keyframe's section of its plugin.
fn last_frame(log: &Path) -> (f64, String, f64) {
    let log = RunLog::read(log).unwrap();
    let frame = log.frames.last().unwrap();
    let keyframe = log.keyframes.last().unwrap();
    assert_eq!(keyframe.time, frame.time);
    let absorbed = keyframe
        .sections
        .get("damping_zone")
        .and_then(|s| s["absorbed_energy"].as_f64())
        .unwrap_or(f64::NAN);
    (frame.time, frame_csv(frame), absorbed)
}

#[test]
fn a_user_system_runs_to_a_log_and_resumes_to_the_same_bytes() {
    let dir = scratch("example-damping");
    let run = |name: &str, extra: &[&str]| {
        let out = dir.join(name);
        ok(example("damping_zone")
            .arg(&out)
            .args(extra)
            .output()
            .unwrap());
        out.join("run.mcap")
    };
    // The reflected bore reaches the zone (x > 9 m) after about 11 s.
    let whole = run("whole", &["--until", "16"]);
    let first = run("first", &["--until", "12"]);
    let first_log = first.to_str().unwrap();
    let resumed = run("resumed", &["--resume", first_log, "--until", "16"]);
    let (t, state, absorbed) = last_frame(&whole);
    assert_eq!(t, 16.0);
    let (_, resumed_state, resumed_absorbed) = last_frame(&resumed);
    assert!(
        resumed_state == state,
        "the resumed run's last frame differs from the run made in one go"
    );
    // The plugin's own state went through the keyframe: the count goes on from 12 s.
    let (_, _, at_12) = last_frame(&first);
    println!("energy absorbed by the zone: {at_12:.6e} J/m by 12 s, {absorbed:.6e} by 16 s");
    assert!(at_12 > 0.0 && absorbed > at_12, "{at_12} then {absorbed}");
    assert_eq!(resumed_absorbed.to_bits(), absorbed.to_bits());

    // The zone acts: the same run without it ends elsewhere.
    let plain = dir.join("plain");
    let args = [
        "run",
        "scenes/dam_break_dry_1d.ron",
        "--dx",
        "0.01",
        "--until",
        "16",
        "--out",
    ];
    let out = Command::new(env!("CARGO_BIN_EXE_swesph"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .arg(&plain)
        .output()
        .unwrap();
    ok(out);
    let (_, undamped, no_zone) = last_frame(&plain.join("run.mcap"));
    assert!(
        no_zone.is_nan(),
        "a run without the zone has no section of it"
    );
    assert_ne!(undamped, state, "the damping zone changed nothing");

    // swesph resume, which has no such plugin, refuses the zone's log rather than
    // continuing without it.
    let out = Command::new(env!("CARGO_BIN_EXE_swesph"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["resume", whole.to_str().unwrap(), "--out"])
        .arg(dir.join("without"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{text}");
    assert!(
        text.contains("the run was made with the plugins [\"damping_zone::DampingZonePlugin\"]"),
        "{text}"
    );
}

#[test]
fn the_log_reader_finds_ritters_discharge_through_the_dam() {
    let dir = scratch("example-volume");
    let out = dir.join("run");
    ok(example("damping_zone")
        .arg(&out)
        .args(["--until", "6"])
        .output()
        .unwrap());
    let log = out.join("run.mcap");
    let text = ok(example("volume_past_line")
        .arg(&log)
        .args(["5", "1", "6"])
        .output()
        .unwrap());
    let discharge: f64 = text
        .lines()
        .find_map(|l| l.strip_prefix("discharge "))
        .and_then(|l| l.split_whitespace().next())
        .expect("a discharge line")
        .parse()
        .unwrap();
    // Ritter: the dam section stays critical, q = (8/27) d0 sqrt(g d0), until the
    // rarefaction, reflected at the back wall (5 m / sqrt(g d0) = 23 s away), returns.
    let d0: f64 = 0.005;
    let exact = 8.0 / 27.0 * d0 * (9.81 * d0).sqrt();
    let error = (discharge - exact).abs() / exact;
    println!(
        "discharge through the dam, 1-6 s: {discharge:.5e} m^2/s against {exact:.5e} (relative {error:.1e})"
    );
    // Measured 2e-4; the bound leaves room for the columns crossing at the window's ends.
    assert!(error < 1e-3, "discharge {discharge} against {exact}");
    // Volume past the line only grows while water flows out of the reservoir.
    let volumes: Vec<f64> = (text.lines().skip(1))
        .filter_map(|l| l.split(',').nth(1)?.parse().ok())
        .collect();
    assert!(volumes.len() >= 12, "{text}");
    assert!(volumes.windows(2).all(|w| w[1] >= w[0]), "{volumes:?}");
}
