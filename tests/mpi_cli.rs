//! `mpirun -np N swesph run` and `resume` (E15), with the feature `mpi`: the log of 3
//! ranks is one process's byte for byte, it resumes on 2 ranks as on one process, and an
//! unstable run stops every rank with one process's message and a readable log. Run by
//! `.ci/run` (`cargo test --release --features mpi --test mpi_cli`), which installs Open
//! MPI first.

#![cfg(feature = "mpi")]

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::cli::{scratch, text};
use swesph_engine::record::RunLog;

/// `swesph ARGS` on `ranks` ranks by `mpirun`, as root where the tests run as root.
fn on_ranks(ranks: usize, args: &[&str]) -> Output {
    Command::new("mpirun")
        .args(["--oversubscribe", "-np", &ranks.to_string()])
        .arg(env!("CARGO_BIN_EXE_swesph"))
        .args(args)
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("mpirun runs")
}

/// Ritter's dam break at dx 0.02 m to 1 s, keyframes every 0.4 s, into `out`.
fn ritter<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "run",
        "scenes/dam_break_dry_1d.ron",
        "--dx",
        "0.02",
        "--until",
        "1",
        "--set",
        "outputs.keyframe_interval=Some(0.4)",
        "--out",
        out,
    ];
    args.extend(extra);
    args
}

fn log(dir: &Path, name: &str) -> std::path::PathBuf {
    dir.join(name).join("run.mcap")
}

#[test]
fn a_run_on_three_ranks_logs_one_process_bytes_and_resumes_on_two() {
    let dir = scratch("mpi_cli");
    let path = |name: &str| dir.join(name).display().to_string();
    let (one, three) = (path("one"), path("three"));
    common::cli::ok(common::cli::swesph(&ritter(&one, &[])));
    let out = on_ranks(3, &ritter(&three, &[]));
    assert!(out.status.success(), "{}", text(&out));
    let printed = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        printed.matches("wrote ").count(),
        1,
        "rank 0 alone tells: {printed}"
    );
    let counts = common::same_logs(&log(&dir, "one"), &log(&dir, "three"));
    println!(
        "mpirun -np 3 swesph run: the same {} frames, {} diagnostics, {} gauge samples and {} keyframes as one process",
        counts[0], counts[1], counts[2], counts[3]
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("three/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["ranks"], 3);
    let resume = |name: &str| {
        let out = path(name);
        let three = log(&dir, "three").display().to_string();
        vec![
            "resume".to_string(),
            three,
            "--until".into(),
            "1.5".into(),
            "--out".into(),
            out,
        ]
    };
    let args = resume("resumed_one");
    common::cli::ok(common::cli::swesph(
        &args.iter().map(String::as_str).collect::<Vec<_>>(),
    ));
    let args = resume("resumed_two");
    let out = on_ranks(2, &args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(out.status.success(), "{}", text(&out));
    let counts = common::same_logs(&log(&dir, "resumed_one"), &log(&dir, "resumed_two"));
    println!(
        "its keyframe at t = 1 s resumed to 1.5 s on 2 ranks and on one process: the same {} frames",
        counts[0]
    );
}

#[test]
fn an_unstable_run_stops_every_rank_with_one_process_message() {
    let dir = scratch("mpi_cli_unstable");
    let path = |name: &str| dir.join(name).display().to_string();
    // A speed limit far below the front's: the stability check stops the run.
    let limit = ["--set", "numerics.max_speed=Some(0.2)"];
    let (one, three) = (path("one"), path("three"));
    let alone = common::cli::swesph(&ritter(&one, &limit));
    assert!(!alone.status.success());
    let out = on_ranks(3, &ritter(&three, &limit));
    assert!(!out.status.success());
    // From "unstable at" to the line's end: mpirun may break into rank 0's line before.
    let message = |o: &Output| {
        let e = String::from_utf8_lossy(&o.stderr).to_string();
        let at = e.find("unstable at").expect("the instability told");
        let line = e[at..].lines().next().unwrap().to_string();
        (line, e.matches("unstable at").count())
    };
    let ((a, _), (b, times)) = (message(&alone), message(&out));
    println!("one process: {a}\n3 ranks:     {b}");
    assert_eq!(a.replace(&one, "OUT"), b.replace(&three, "OUT"));
    assert_eq!(times, 1, "rank 0 alone tells");
    let counts = common::same_logs(&log(&dir, "one"), &log(&dir, "three"));
    assert!(
        RunLog::read(&log(&dir, "three"))
            .unwrap()
            .truncated
            .is_none()
    );
    println!("the logs up to the fault: the same {} frames", counts[0]);
}
