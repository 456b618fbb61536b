//! Compact logs: frames as f32 point clouds by default (every bit with `precision: F64`),
//! in zstd chunks, under 24 bytes a column a frame; and a JSON log of an earlier swesph
//! still reads and resumes.

mod common;

use std::path::{Path, PathBuf};

use swesph::run::{RunOptions, run_scene};
use swesph_engine::record::{PARTICLES_TOPIC, RunLog};
use swesph_engine::scene::{Precision, Scene, domain};

fn scratch(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("swesph-compact-{name}-{}", std::process::id()))
}

/// Runs `scene` into `out` and reads its log back.
fn run(scene: Scene, out: &Path) -> RunLog {
    let options = RunOptions {
        out: out.to_path_buf(),
        force: true,
        ..Default::default()
    };
    run_scene(scene, "", &options).unwrap_or_else(|e| panic!("{e:#}"));
    RunLog::read(&out.join("run.mcap")).unwrap()
}

#[test]
fn f64_frames_hold_the_run_to_the_bit_and_f32_frames_to_f32_rounding() {
    let scene = common::with(common::scene("dem_example.ron"), None, Some(0.3));
    let mut exact = scene.clone();
    exact.outputs.precision = Precision::F64;
    let (a, b) = (scratch("f64"), scratch("f32"));
    let (wide, narrow) = (run(exact, &a), run(scene.clone(), &b));
    // The frames' format does not touch the run.
    assert_eq!(wide.keyframes, narrow.keyframes);
    // In f64 the last frame is the state its keyframe holds.
    let (k, f) = (wide.keyframes.last().unwrap(), wide.frames.last().unwrap());
    assert_eq!((f.time, f.step), (k.time, k.step));
    assert_eq!((&f.x, &f.y), (&k.fluid.x, &k.fluid.y));
    assert_eq!((&f.vx, &f.vy), (&k.fluid.vx, &k.fluid.vy));
    assert_eq!((&f.h, &f.mass), (&k.fluid.h, &k.fluid.mass));
    let rho_w = swesph_engine::resources::Physics::new(2, 9.81).water_density;
    let depth: Vec<f64> = k.fluid.density.iter().map(|r| r / rho_w).collect();
    assert_eq!(f.depth, depth);
    assert!(f.bed.iter().any(|&b| b > 0.0), "a raster bed");
    // In f32 each value is the f64 one rounded, positions from the domain's corner.
    let origin = domain(&scene).0;
    let mut worst = 0.0f64;
    for (p, q) in narrow.frames.iter().zip(&wide.frames) {
        assert_eq!(p.time, q.time);
        for i in 0..q.x.len() {
            assert_eq!(p.x[i], ((q.x[i] - origin.x) as f32) as f64 + origin.x);
            assert_eq!(p.y[i], ((q.y[i] - origin.y) as f32) as f64 + origin.y);
            worst = worst.max((p.x[i] - q.x[i]).abs());
        }
        let rounded = |v: &[f64]| v.iter().map(|&v| v as f32 as f64).collect::<Vec<_>>();
        assert_eq!(p.depth, rounded(&q.depth));
        assert_eq!(
            (p.vx.clone(), p.vy.clone()),
            (rounded(&q.vx), rounded(&q.vy))
        );
        assert_eq!(
            (p.h.clone(), p.mass.clone()),
            (rounded(&q.h), rounded(&q.mass))
        );
        assert_eq!(p.bed, rounded(&q.bed));
    }
    println!(
        "{} frames: f32 positions within {worst:.2e} m of the run's",
        narrow.frames.len()
    );
    for dir in [a, b] {
        std::fs::remove_dir_all(dir).unwrap();
    }
}

/// The particle channel's bytes a column a frame, each frame compressed alone by zstd
/// at the recorder's level (a frame of this size fills its own chunk).
#[test]
fn frames_take_under_24_bytes_a_column() {
    let mut scene = common::scene("radial_dam_break.ron");
    scene.outputs.frame_interval = 0.05;
    let out = scratch("size");
    let log = run(scene, &out);
    let bytes = std::fs::read(out.join("run.mcap")).unwrap();
    let (mut packed, mut raw) = (0, 0);
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        if message.channel.topic == PARTICLES_TOPIC {
            raw += message.data.len();
            packed += zstd::bulk::compress(&message.data, 3).unwrap().len();
        }
    }
    let columns: usize = log.frames.iter().map(|f| f.x.len()).sum();
    let (per_column, raw_per_column) =
        (packed as f64 / columns as f64, raw as f64 / columns as f64);
    let whole = bytes.len() as f64 / columns as f64;
    println!(
        "radial dam break, {} frames of {} columns: {per_column:.1} B a column a frame \
         compressed ({raw_per_column:.1} B packed), the whole log {whole:.1} B",
        log.frames.len(),
        log.frames[0].x.len()
    );
    // Eight f32 fields are 32 B (the flat bed's zeros and the still water compress).
    assert!((32.0..32.1).contains(&raw_per_column), "{raw_per_column}");
    assert!(per_column <= 24.0, "{per_column} B a column a frame");
    std::fs::remove_dir_all(out).unwrap();
}

/// `tests/data/json_log`: the wet dam break to 0.5 s as swesph wrote logs before (JSON
/// frames and keyframes, lz4). It reads, and resumed to 1 s it ends where a fresh run to
/// 1 s does, to the bit.
#[test]
fn a_json_log_of_an_earlier_swesph_reads_and_resumes_to_the_bit() {
    let old = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/json_log/run.mcap");
    let log = RunLog::read(&old).unwrap();
    assert!(log.truncated.is_none());
    assert_eq!(log.frames.len(), 2);
    let last = log.frames.last().unwrap();
    assert_eq!((last.time, last.x.len(), last.step), (0.5, 150, 20));
    for field in [&last.depth, &last.vx, &last.h, &last.mass, &last.bed] {
        assert_eq!(field.len(), 150);
    }
    assert_eq!(log.keyframes.len(), 1);
    assert_eq!(log.gauges.len(), 11);

    let (resumed, fresh) = (scratch("resumed"), scratch("fresh"));
    let options = RunOptions {
        out: resumed.clone(),
        until: Some(1.0),
        force: true,
        ..Default::default()
    };
    swesph::run::resume(&old, &options).unwrap_or_else(|e| panic!("{e:#}"));
    let scene = common::with(common::scene("dam_break_wet_1d.ron"), Some(0.05), Some(1.0));
    let whole = run(scene, &fresh);
    let continued = RunLog::read(&resumed.join("run.mcap")).unwrap();
    let (a, b) = (
        continued.keyframes.last().unwrap(),
        whole.keyframes.last().unwrap(),
    );
    assert_eq!(a.time, 1.0);
    assert_eq!(a, b, "resumed from the JSON keyframe, to 1 s");
    for dir in [resumed, fresh] {
        std::fs::remove_dir_all(dir).unwrap();
    }
}
