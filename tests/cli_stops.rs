//! Runs that stop before their end: killed (SIGKILL), interrupted (Ctrl-C), and
//! resumed from a keyframe to the same bytes as a run made in one go.

mod common;

use std::path::Path;
use std::process::Command;

use common::cli::{ok, scratch, swesph, text};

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
