//! `mpirun -np N swesph run` and `resume` (E15), with the feature `mpi`: the log of 3
//! ranks is one process's byte for byte, it resumes on 2 ranks as on one process, an
//! unstable run stops every rank with one process's message and a readable log, and a
//! panic on one rank ends them all with the log readable to its last keyframe. Run by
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

/// Set for the ranks that [`a_panic_on_one_rank_ends_every_rank`] starts: this test
/// binary, run by mpirun, as the program that fails.
const FAULT_CHILD: &str = "SWESPH_MPI_FAULT_CHILD";

/// The radial dam break at dx 0.02 m, keyframes every 0.05 s, on the ranks of this
/// process's MPI job, with a system of the program's own that panics on the last rank at
/// step 100 (t = 0.17 s).
#[test]
#[ignore = "run by mpirun for a_panic_on_one_rank_ends_every_rank"]
fn fault_child() {
    use swesph::bevy_ecs::prelude::*;
    use swesph::engine::resources::SimClock;
    use swesph::engine::schedule::{Step, StepStage, add_systems};
    let Ok(out) = std::env::var(FAULT_CHILD) else {
        return;
    };
    let (_universe, transport) = swesph::distributed::mpi::join().unwrap();
    let failing = transport.ranks() - 1;
    let rank = transport.rank();
    let mut scene = common::with(common::scene("radial_dam_break.ron"), Some(0.02), None);
    scene.outputs.keyframe_interval = Some(0.05);
    let fails = move |world: &mut World| {
        let system = move |clock: Res<SimClock>| {
            if rank == failing && clock.step == 100 {
                panic!(
                    "a program's own system failed on rank {rank} at step {}",
                    clock.step
                );
            }
        };
        add_systems(world, Step, system.in_set(StepStage::Diagnostics));
    };
    let options = swesph::run::RunOptions {
        out: out.into(),
        plugins: vec![std::sync::Arc::new(fails)],
        checkpoint_every: Some(1e9),
        ..Default::default()
    };
    let text = std::fs::read_to_string("scenes/radial_dam_break.ron").unwrap();
    let _ = swesph::run::run_scene_on_ranks(scene, &text, &options, transport);
}

#[test]
fn a_panic_on_one_rank_ends_every_rank() {
    let dir = scratch("mpi_cli_panic");
    let out = dir.join("run");
    let child = Command::new("timeout")
        .args(["300", "mpirun", "--oversubscribe", "-np", "3"])
        .arg(std::env::current_exe().unwrap())
        .args([
            "--ignored",
            "--exact",
            "fault_child",
            "--nocapture",
            "--test-threads",
            "1",
        ])
        .env(FAULT_CHILD, &out)
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("mpirun runs");
    let told = text(&child);
    let code = child.status.code();
    assert!(code != Some(124), "a rank was left waiting: {told}");
    assert!(!child.status.success(), "{told}");
    assert!(
        told.contains("a program's own system failed on rank 2 at step 100"),
        "{told}"
    );
    let log = RunLog::read(&out.join("run.mcap")).unwrap();
    let last = log.keyframes.last().expect("a keyframe before the panic");
    println!(
        "a panic on rank 2 at step 100: mpirun ended with {code:?}; the log is readable to t = {} s ({} frames, the last keyframe at t = {} s, step {})",
        log.time_range.unwrap().1,
        log.frames.len(),
        last.time,
        last.step
    );
    assert!(
        last.step >= 60 && last.step < 100,
        "keyframe at step {}",
        last.step
    );
}
