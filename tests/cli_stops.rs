//! Runs that stop before their end: killed (SIGKILL), interrupted (Ctrl-C), and
//! resumed from a keyframe to the same bytes as a run made in one go.

mod common;

use std::path::Path;
use std::process::Command;

use common::cli::{ok, resume, scratch, start, swesph, text};

/// A run killed with SIGKILL leaves a log that `info`, `replay` and the log reader read
/// up to its last complete chunk, and that says it is truncated.
#[test]
fn a_killed_run_leaves_a_log_readable_to_its_last_chunk() {
    let dir = scratch("killed");
    let log = common::killed_run(&dir, 1_500_000);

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

/// Starts the 2-D raster scene for far longer than it is let run, sends `signal` once
/// its log has grown past 2 MB, and returns its exit code and what it printed.
fn stopped_by(signal: &str, out: &Path) -> (Option<i32>, String) {
    let child = start(
        &["run", "scenes/dem_example.ron", "--until", "100"],
        out,
        true,
    );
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
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let done = child.wait_with_output().unwrap();
    let said = format!(
        "{}{}",
        String::from_utf8_lossy(&done.stdout),
        String::from_utf8_lossy(&done.stderr)
    );
    (done.status.code(), said)
}

/// A run stopped by a signal: exit code 130, the log closed with a last frame and a
/// keyframe there, summary.json and the flood map written, the resume command printed.
/// Returns the log and its last frame's time.
fn check_stopped_run(signal: &str, out: &Path) -> (std::path::PathBuf, f64) {
    let (code, said) = stopped_by(signal, out);
    assert_eq!(code, Some(130), "{signal}: {said}");
    assert!(said.contains("interrupted at t = "), "{signal}: {said}");
    let log = out.join("run.mcap");
    let resume = format!("continue it with: swesph resume {}", log.display());
    assert!(said.contains(&resume), "{signal}: {said}");
    let info = ok(swesph(&["info", log.to_str().unwrap()]));
    assert!(
        info.contains("complete") && !info.contains("TRUNCATED"),
        "{signal}: {info}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let status = summary["status"].as_str().unwrap();
    assert!(status.starts_with("interrupted at t = "), "{status}");
    assert!(out.join("max_depth.tif").exists(), "{signal}: no flood map");
    let read = swesph_engine::record::RunLog::read(&log).unwrap();
    let last = read.frames.last().unwrap();
    assert_eq!(Some(last.time), summary["simulated_time"].as_f64());
    assert!(last.time < 100.0);
    assert_eq!(read.keyframes.last().map(|k| k.time), Some(last.time));
    println!("{signal}: {status}; {} frames", read.frames.len());
    (log, last.time)
}

/// Ctrl-C (SIGINT) stops a run after the step in hand, and the run resumes from there.
#[test]
fn ctrl_c_stops_a_run_and_closes_its_log() {
    let dir = scratch("interrupted");
    let (log, last) = check_stopped_run("INT", &dir.join("run"));
    let until = (last + 0.1).to_string();
    resume(&log, &until, &dir.join("more"));
}

/// SIGTERM (what `timeout`, batch schedulers and container stops send) and SIGHUP stop
/// a run as Ctrl-C does.
#[test]
fn sigterm_and_sighup_stop_a_run_as_ctrl_c_does() {
    let dir = scratch("terminated");
    for signal in ["TERM", "HUP"] {
        check_stopped_run(signal, &dir.join(signal));
    }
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
/// one go: from the end of a shorter run, and from the last keyframe of a killed one;
/// and its flood maps, run-up and reach, which the keyframes keep, cover the whole run.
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
            "--set",
            "outputs.runup=[(name: \"mound\", region: Box(min: (1.5, 0.5), max: (2.5, 1.5)))]",
            "--set",
            "outputs.runup_lines=[(name: \"centre\", from: (0.5, 1.0), to: (4.0, 1.0))]",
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
    // The resumed run's summary counts what it ran, from where it started.
    let summary = |run: &str| -> serde_json::Value {
        let text = std::fs::read_to_string(dir.join(run).join("summary.json")).unwrap();
        serde_json::from_str(&text).unwrap()
    };
    let (whole_steps, short_steps) = (
        summary("whole")["steps"].as_u64(),
        summary("short")["steps"].as_u64(),
    );
    let resumed = summary("short-resumed");
    assert_eq!(resumed["resumed_from"]["step"].as_u64(), short_steps);
    assert_eq!(
        resumed["steps"].as_u64(),
        Some(whole_steps.unwrap() - short_steps.unwrap())
    );
    assert_eq!(
        resumed["fluid_particles"],
        summary("whole")["fluid_particles"]
    );

    let killed = common::killed_run(&dir.join("killed"), 1_500_000);
    let keyframes = swesph_engine::record::RunLog::read(&killed)
        .unwrap()
        .keyframes;
    let from = keyframes.last().expect("a keyframe before the kill").time;
    assert!(
        whole == resume_to_1(&killed, "killed-resumed"),
        "resumed from t = {from} s of a killed run"
    );
    // The maps of both resumed runs are those of the run made in one go, to the byte
    // (before keyframes kept them, they covered only the steps after the keyframe).
    let maps = |run: &str| -> Vec<Vec<u8>> {
        let names = ["max_depth", "max_speed", "max_hazard", "max_surface"];
        (names.iter().chain(&["arrival_time", "duration"]))
            .map(|m| std::fs::read(dir.join(run).join(format!("{m}.tif"))).unwrap())
            .collect()
    };
    for resumed in ["short-resumed", "killed-resumed"] {
        assert!(maps(resumed) == maps("whole"), "{resumed}: its maps differ");
    }
    for key in ["runup", "reach", "maps"] {
        assert_eq!(
            summary("short-resumed")[key],
            summary("whole")[key],
            "{key}"
        );
    }
    println!(
        "resume: from the end of a 0.5 s run and from t = {from} s of a killed run, both equal the 1 s run byte for byte, their six flood maps too; run-up {}",
        summary("whole")["runup"][0]["reached"]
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

/// A run killed outright (SIGKILL) with no keyframe interval in its scene still resumes,
/// from its last wall-clock checkpoint, to the same bytes as a run made in one go.
#[test]
fn a_killed_run_resumes_from_its_last_checkpoint() {
    let dir = scratch("checkpoint");
    let out = dir.join("killed");
    let run = [
        "run",
        "scenes/radial_dam_break.ron",
        "--until",
        "3",
        "--checkpoint-every",
        "0.3",
    ];
    let mut child = start(&run, &out, false);
    let log = out.join("run.mcap");
    let started = std::time::Instant::now();
    let keyframe = loop {
        assert!(started.elapsed().as_secs() < 300, "no checkpoint written");
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        let read = swesph_engine::record::RunLog::read_any(&log);
        if let Some(k) = read.ok().and_then(|r| r.keyframes.last().cloned()) {
            break k;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        keyframe.time < 0.3,
        "the first checkpoint came at t = {} s",
        keyframe.time
    );
    let whole = dir.join("whole");
    ok(swesph(&[
        "run",
        "scenes/radial_dam_break.ron",
        "--out",
        whole.to_str().unwrap(),
    ]));
    let resumed = dir.join("resumed");
    let said = resume(&log, "0.3", &resumed);
    println!(
        "killed at a checkpoint at t = {} s (step {}): {said}",
        keyframe.time, keyframe.step
    );
    assert!(
        final_csv(&dir, &whole.join("run.mcap"), 0.3)
            == final_csv(&dir, &resumed.join("run.mcap"), 0.3),
        "resumed from the checkpoint at t = {} s",
        keyframe.time
    );
}

/// A second run into a folder that a run is writing is refused, and leaves the first
/// one's log alone even with --force.
#[test]
fn a_second_run_into_a_folder_in_use_is_refused() {
    let dir = scratch("locked");
    let out = dir.join("run");
    let mut child = start(
        &["run", "scenes/dem_example.ron", "--until", "100"],
        &out,
        false,
    );
    let log = out.join("run.mcap");
    // Its first chunks on disk, so that its log reads back after the kill.
    while std::fs::metadata(&log).map_or(0, |m| m.len()) < 1_000_000 {
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let second = swesph(&[
        "run",
        "scenes/radial_dam_break.ron",
        "--force",
        "--out",
        out.to_str().unwrap(),
    ]);
    let said = text(&second);
    child.kill().unwrap();
    child.wait().unwrap();
    println!("{said}");
    assert!(!second.status.success());
    assert!(said.contains("another run is writing there"), "{said}");
    let first = swesph_engine::record::RunLog::read_any(&log).unwrap();
    assert!(
        first.metadata["scene"]["text"].contains("dem_example"),
        "the first run's log was replaced"
    );
}

/// A log that cannot be written any further (here a file-size limit, the same write
/// error a full disk gives) stops the run with a one-line error naming the log and the
/// time; the log reads to its last complete chunk and resumes from its last keyframe;
/// nothing else is written.
#[test]
fn a_full_disk_stops_the_run_with_its_log_readable() {
    let dir = scratch("full");
    let out = dir.join("run");
    // SIGXFSZ ignored: a write past 3,000 KiB fails with EFBIG instead of killing.
    let limited = format!(
        "trap '' XFSZ; ulimit -f 3000; exec {} run scenes/dem_example.ron --out {}",
        env!("CARGO_BIN_EXE_swesph"),
        out.display()
    );
    let done = Command::new("bash")
        .args(["-c", &limited])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&done.stderr).to_string();
    println!("{said}");
    assert_eq!(done.status.code(), Some(1), "{said}");
    // Besides the batch log's progress lines.
    let said: String = (said.lines())
        .filter(|l| !l.starts_with("progress: "))
        .collect();
    assert_eq!(said.trim().lines().count(), 1, "{said}");
    let log = out.join("run.mcap");
    for expected in [
        format!("error: {}", log.display()),
        "File too large".into(),
        "the run stopped at t = ".into(),
        format!("continue it with: swesph resume {}", log.display()),
    ] {
        assert!(said.contains(&expected), "{expected}: {said}");
    }
    let files: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(files, ["run.mcap"], "only the log was written");
    let read = swesph_engine::record::RunLog::read(&log).unwrap();
    assert!(read.truncated.is_some());
    let from = read
        .keyframes
        .last()
        .expect("a keyframe before the limit")
        .time;
    resume(&log, &(from + 0.1).to_string(), &dir.join("more"));
}
