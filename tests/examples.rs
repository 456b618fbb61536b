//! The programs of `examples/`, run as a user runs them (cargo builds them with the
//! tests): a source term of the program's own that a scene names, run to a log and
//! resumed from its keyframe to the same bytes as a run made in one go, and the
//! discharge that the log reader computes from a log of Ritter's dam break.

mod common;

use std::path::Path;
use std::process::Command;

use common::cli::{ok, scratch, swesph, text, variant};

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

/// The last frame of a log as CSV (equal states give equal bytes), the front (the
/// furthest column wetter than 0.1 mm), and the energy the stems had taken by then,
/// from the last keyframe's section of the term's plugin.
fn last_frame(log: &Path) -> (f64, String, f64, f64) {
    let log = RunLog::read(log).unwrap();
    let frame = log.frames.last().unwrap();
    let keyframe = log.keyframes.last().unwrap();
    assert_eq!(keyframe.time, frame.time);
    let front = (frame.x.iter().zip(&frame.depth))
        .filter(|&(_, &d)| d > 1e-4)
        .map(|(&x, _)| x)
        .fold(f64::MIN, f64::max);
    let dissipated = keyframe
        .sections
        .get("vegetation")
        .and_then(|s| s["dissipated_energy"].as_f64())
        .unwrap_or(f64::NAN);
    (frame.time, frame_csv(frame), front, dissipated)
}

const SCENE: &str = "examples/vegetation.ron";

#[test]
fn a_term_of_the_programs_own_named_by_a_scene_runs_and_resumes_to_the_same_bytes() {
    let dir = scratch("example-vegetation");
    let run = |name: &str, from: &str, extra: &[&str]| {
        let out = dir.join(name);
        ok(example("vegetation")
            .arg(from)
            .arg(&out)
            .args(extra)
            .output()
            .unwrap());
        out.join("run.mcap")
    };
    // The front reaches the stems (x = 6.5 m) after about 3.4 s.
    let whole = run("whole", SCENE, &[]);
    let first = run("first", SCENE, &["--until", "5"]);
    let resumed = run(
        "resumed",
        first.to_str().unwrap(),
        &["--resume", "--until", "8"],
    );
    let (t, state, front, dissipated) = last_frame(&whole);
    assert_eq!(t, 8.0);
    let (_, resumed_state, _, resumed_dissipated) = last_frame(&resumed);
    assert!(
        resumed_state == state,
        "the resumed run's last frame differs from the run made in one go"
    );
    // The term's own state went through the keyframe: the count goes on from 5 s.
    let (_, _, _, at_5) = last_frame(&first);
    assert_eq!(resumed_dissipated.to_bits(), dissipated.to_bits());
    // The stems cannot take more than the reservoir's potential energy, rho g d0^2 L / 2.
    let available = 0.5 * 1000.0 * 9.81 * 0.005f64.powi(2) * 5.0;
    println!(
        "energy taken by the stems: {at_5:.4e} J/m by 5 s, {dissipated:.4e} by 8 s, of {available:.4e} in the reservoir"
    );
    assert!(0.0 < at_5 && at_5 < dissipated && dissipated < available);

    // swesph itself has no such term: it refuses the scene in one line naming the file,
    // the entry and the example, before anything is written; its check warns.
    let refused = swesph(&["run", SCENE, "--out", dir.join("cli").to_str().unwrap()]);
    let said = text(&refused);
    assert!(!refused.status.success(), "{said}");
    assert_eq!(said.trim().lines().count(), 1, "{said}");
    assert!(
        said.contains(
            "examples/vegetation.ron: source_terms[0]: \"vegetation\" is no built-in source term"
        ) && said.contains("as examples/vegetation.rs does"),
        "{said}"
    );
    assert!(
        !dir.join("cli").exists(),
        "the refused run wrote {}",
        dir.join("cli").display()
    );
    let checked = ok(swesph(&["check", SCENE]));
    assert!(
        checked.contains("warning: examples/vegetation.ron: source_terms[0]: \"vegetation\""),
        "{checked}"
    );
    // Nor can it resume the log, which names the term.
    let out = swesph(&[
        "resume",
        whole.to_str().unwrap(),
        "--out",
        dir.join("x").to_str().unwrap(),
    ]);
    let said = text(&out);
    assert!(
        !out.status.success() && said.contains("the scene's source_terms[0]"),
        "{said}"
    );
    // Its info lists the term with its parameters.
    let info = ok(swesph(&["info", whole.to_str().unwrap()]));
    assert!(
        info.contains("source terms: Custom \"vegetation\""),
        "{info}"
    );

    // The stems act: without them the front is further on.
    let plain = dir.join("plain");
    ok(swesph(&[
        "run",
        SCENE,
        "--set",
        "source_terms=[]",
        "--out",
        plain.to_str().unwrap(),
    ]));
    let (_, undamped, free_front, none) = last_frame(&plain.join("run.mcap"));
    println!("front at 8 s: {front:.3} m through the stems, {free_front:.3} m without them");
    assert!(none.is_nan(), "a run without the term has no section of it");
    assert_ne!(undamped, state);
    assert!(front < free_front - 0.1, "{front} against {free_front}");
}

#[test]
fn a_custom_terms_parameters_are_checked_before_anything_is_written() {
    let dir = scratch("example-vegetation-params");
    let body = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(SCENE)).unwrap();
    for (name, from, to, expected) in [
        (
            "missing",
            "drag: 1.0, ",
            "",
            "source_terms[0].params: Unexpected missing field named `drag`",
        ),
        (
            "negative",
            "drag: 1.0",
            "drag: -1.0",
            "source_terms[0].params: drag: must be 0 or more, got -1",
        ),
        (
            "unknown",
            "drag: 1.0",
            "drag: 1.0, height: 2.0",
            "source_terms[0].params: Unexpected field named `height`",
        ),
    ] {
        let scene = variant(&dir, &format!("{name}.ron"), &body.replace(from, to));
        let out = dir.join(name);
        let refused = example("vegetation")
            .arg(&scene)
            .arg(&out)
            .env("RUST_BACKTRACE", "0")
            .output()
            .unwrap();
        let said = text(&refused);
        assert!(!refused.status.success(), "{said}");
        assert!(
            said.contains(&format!("{scene}: {expected}")),
            "{name}: {said}"
        );
        assert!(
            !out.exists(),
            "{name}: the refused run wrote {}",
            out.display()
        );
    }
}

#[test]
fn the_log_reader_finds_ritters_discharge_through_the_dam() {
    let dir = scratch("example-volume");
    let out = dir.join("run");
    ok(swesph(&[
        "run",
        "scenes/dam_break_dry_1d.ron",
        "--dx",
        "0.01",
        "--until",
        "6",
        "--out",
        out.to_str().unwrap(),
    ]));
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
    // Measured 5.9e-6 at dx = 1 cm; the bound leaves room for the columns crossing at
    // the window's ends.
    assert!(error < 2e-5, "discharge {discharge} against {exact}");
    // Volume past the line only grows while water flows out of the reservoir.
    let volumes: Vec<f64> = (text.lines().skip(1))
        .filter_map(|l| l.split(',').nth(1)?.parse().ok())
        .collect();
    assert!(volumes.len() >= 12, "{text}");
    assert!(volumes.windows(2).all(|w| w[1] >= w[0]), "{volumes:?}");
}
