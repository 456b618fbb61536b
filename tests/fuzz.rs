//! Fuzzing the readers of everything a user hands the program: scenes (every scene of
//! `scenes/`, by bytes and by the tokens RON is made of), rasters and series, and run
//! logs (truncated, bytes flipped, and their messages' bodies, JSON, protobuf point
//! clouds and CBOR keyframes, mutated and written back into a log), through the scene
//! loader, the estimate, the warnings and the spawn, the raster and series parsers, and
//! the log reader, `info`, the CSV exports, `compare` and `resume`. None may panic: each must give its answer or an error.
//!
//! `SWESPH_FUZZ_CASES` sets the cases per target (default 1,000, a few seconds); the long
//! run of the closing notes is `SWESPH_FUZZ_CASES=1000000 cargo test --release --test
//! fuzz`. A case that panics is shrunk by proptest and printed; keep it as a regression
//! case in `regressions` below.

mod common;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use swesph::engine::record::RunLog;
use swesph::engine::scene::{Raster, Series, parse_scene, spawn_scene};

/// Cases per target.
fn cases() -> u32 {
    std::env::var("SWESPH_FUZZ_CASES")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(1_000)
}

/// A change to a text or a log.
#[derive(Debug, Clone)]
enum Mutation {
    /// XOR the byte at a position with a value.
    Flip(usize, u8),
    /// Remove a run of bytes.
    Delete(usize, usize),
    /// Insert bytes, or one of RON's tokens.
    Insert(usize, Vec<u8>),
    /// Cut the rest off.
    Truncate(usize),
    /// Replace the k-th number with an awkward one.
    Number(usize, &'static str),
    /// Remove, or repeat, the k-th line.
    DropLine(usize),
    DuplicateLine(usize),
}

const NUMBERS: &[&str] = &[
    "0",
    "-0.0",
    "-1",
    "1e308",
    "-1e308",
    "1e-320",
    "NaN",
    "inf",
    "-inf",
    "18446744073709551616",
    "4294967296",
    "0.5",
    "7",
    "1e9",
];

const TOKENS: &[&str] = &[
    "(",
    ")",
    "[",
    "]",
    ",",
    ":",
    "\"",
    "Box(min: (1.0, 1.0), max: (0.0, 0.0))",
    "Circle(centre: (0.0, 0.0), radius: 1e9)",
    "Include(\"missing.ron\")",
    "base: \"missing.ron\",",
    "Some(",
    "None",
    "//",
    "/*",
    "{",
    "}",
    "points: [],",
    "Polygon(points: [(0.0, 0.0), (0.0, 0.0), (0.0, 0.0)])",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 1..=255u8).prop_map(|(p, b)| Mutation::Flip(p, b)),
        (any::<usize>(), 1..64usize).prop_map(|(p, n)| Mutation::Delete(p, n)),
        (any::<usize>(), prop::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(p, b)| Mutation::Insert(p, b)),
        (any::<usize>(), prop::sample::select(TOKENS))
            .prop_map(|(p, t)| Mutation::Insert(p, t.as_bytes().to_vec())),
        any::<usize>().prop_map(Mutation::Truncate),
        (any::<usize>(), prop::sample::select(NUMBERS)).prop_map(|(k, n)| Mutation::Number(k, n)),
        any::<usize>().prop_map(Mutation::DropLine),
        any::<usize>().prop_map(Mutation::DuplicateLine),
    ]
}

/// The spans of the numbers in `text`.
fn numbers(text: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut i = 0;
    while i < text.len() {
        if text[i].is_ascii_digit() {
            let start = i;
            while i < text.len() && (text[i].is_ascii_digit() || b".eE-+".contains(&text[i])) {
                i += 1;
            }
            spans.push((start, i));
        } else {
            i += 1;
        }
    }
    spans
}

/// The spans of the lines of `text`, their ends included.
fn lines(text: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut start = 0;
    for (i, &b) in text.iter().enumerate() {
        if b == b'\n' {
            spans.push((start, i + 1));
            start = i + 1;
        }
    }
    spans.push((start, text.len()));
    spans
}

fn apply(bytes: &mut Vec<u8>, m: &Mutation) {
    let at = |p: usize, len: usize| p % (len + 1);
    match m {
        Mutation::Flip(p, b) if !bytes.is_empty() => {
            let i = p % bytes.len();
            bytes[i] ^= b;
        }
        Mutation::Delete(p, n) => {
            let i = at(*p, bytes.len());
            let end = (i + n).min(bytes.len());
            bytes.drain(i..end);
        }
        Mutation::Insert(p, b) => {
            let i = at(*p, bytes.len());
            bytes.splice(i..i, b.iter().copied());
        }
        Mutation::Truncate(p) => bytes.truncate(at(*p, bytes.len())),
        Mutation::Number(k, n) => {
            let spans = numbers(bytes);
            if let Some(&(a, b)) = spans.get(k % spans.len().max(1)) {
                bytes.splice(a..b, n.bytes());
            }
        }
        Mutation::DropLine(k) | Mutation::DuplicateLine(k) => {
            let spans = lines(bytes);
            let (a, b) = spans[k % spans.len()];
            if matches!(m, Mutation::DropLine(_)) {
                bytes.drain(a..b);
            } else {
                let line = bytes[a..b].to_vec();
                bytes.splice(b..b, line);
            }
        }
        Mutation::Flip(..) => {}
    }
}

fn mutations() -> impl Strategy<Value = Vec<Mutation>> {
    prop::collection::vec(mutation(), 1..6)
}

fn runner() -> TestRunner {
    TestRunner::new(Config {
        cases: cases(),
        failure_persistence: None,
        ..Config::default()
    })
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Every scene of `scenes/`: its path and text.
fn scenes() -> &'static [(PathBuf, Vec<u8>)] {
    static SCENES: OnceLock<Vec<(PathBuf, Vec<u8>)>> = OnceLock::new();
    SCENES.get_or_init(|| {
        let mut all: Vec<_> = std::fs::read_dir(root().join("scenes"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "ron"))
            .map(|p| {
                let text = std::fs::read(&p).unwrap();
                (p, text)
            })
            .collect();
        all.sort();
        all
    })
}

/// A scene through everything that reads one before it runs: parsed, validated,
/// estimated, warned about and, when small, spawned.
fn load_scene_text(path: &Path, bytes: &[u8]) {
    let text = String::from_utf8_lossy(bytes);
    let Ok(scene) = parse_scene(&text, &path.display().to_string()) else {
        return;
    };
    let Ok(estimate) = scene.estimate() else {
        return;
    };
    let _ = scene.warnings();
    let size = estimate.fluid_particles + estimate.wall_particles + estimate.bed_particles;
    if size < 20_000.0 {
        let mut world = bevy_ecs::world::World::new();
        let spawned = spawn_scene(&mut world, &scene);
        let _ = swesph::run::warnings(&scene, &spawned);
    }
}

#[test]
fn mutated_scenes_never_panic() {
    let all = scenes();
    runner()
        .run(&(0..all.len(), mutations()), |(k, changes)| {
            let (path, text) = &all[k];
            let mut bytes = text.clone();
            for m in &changes {
                apply(&mut bytes, m);
            }
            load_scene_text(path, &bytes);
            Ok(())
        })
        .unwrap();
    println!(
        "fuzz: {} mutated scenes from {} in scenes/, no panic",
        cases(),
        all.len()
    );
}

/// A small ESRI ASCII grid, an x y z grid and a series, as the readers take them.
const GRID: &str = "ncols 4\nnrows 3\nxllcorner 0.0\nyllcorner 0.0\ncellsize 0.5\nNODATA_value -9999\n1 2 3 4\n5 -9999 7 8\n9 10 11 12\n";
const XYZ: &str = "x y z\n0 0 1\n0.5 0 2\n0 0.5 3\n0.5 0.5 4\n";
const SERIES: &str = "time(s) level(m) flow\n0 0.1 1\n1, 0.2, 2\n\n2 0.3 3\n";

/// A small GeoTIFF, as flood maps are written (and beds read).
fn geotiff() -> Vec<u8> {
    let grid = Raster::parse(GRID)
        .unwrap()
        .with_crs(Some(swesph_engine::scene::Crs::Epsg(32633)));
    swesph_engine::scene::geotiff::encode(&grid).unwrap()
}

#[test]
fn mutated_rasters_and_series_never_panic() {
    let inputs = [GRID.into(), XYZ.into(), SERIES.into(), geotiff()];
    runner()
        .run(
            &(0..inputs.len(), mutations(), 0..4usize),
            |(k, changes, column)| {
                let mut bytes: Vec<u8> = inputs[k].clone();
                for m in &changes {
                    apply(&mut bytes, m);
                }
                if let Ok(r) = swesph_engine::scene::geotiff::decode(&bytes) {
                    let _ = r.sample(r.bounds().0);
                }
                let text = String::from_utf8_lossy(&bytes);
                if let Ok(r) = Raster::parse(&text) {
                    let (lo, hi) = r.bounds();
                    let _ = r.sample(0.5 * (lo + hi));
                }
                if let Ok(r) = Raster::parse_xyz(&text) {
                    let _ = r.sample(r.bounds().0);
                }
                let _ = Series::parse(&text, column, 0.01);
                Ok(())
            },
        )
        .unwrap();
    println!(
        "fuzz: {} mutated grids (ESRI ASCII, x y z, GeoTIFF) and series, no panic",
        cases()
    );
}

/// A small real log, with gauges, line gauges and keyframes: Ritter's channel at dx =
/// 0.05 m for 2 s.
fn sample_log() -> &'static (PathBuf, Vec<u8>) {
    static LOG: OnceLock<(PathBuf, Vec<u8>)> = OnceLock::new();
    LOG.get_or_init(|| {
        let dir = common::cli::scratch(&format!("fuzz_log_{}", std::process::id()));
        let out = dir.join("run");
        common::cli::ok(common::cli::swesph(&[
            "run",
            "scenes/dam_break_dry_1d.ron",
            "--dx",
            "0.05",
            "--until",
            "2",
            "--set",
            "outputs.keyframe_interval=0.5",
            "--set",
            "outputs.lines=[(name: \"channel\", from: (0.0, 0.0), to: (10.0, 0.0), points: 11)]",
            "--out",
            out.to_str().unwrap(),
        ]));
        let path = out.join("run.mcap");
        let bytes = std::fs::read(&path).unwrap();
        (path, bytes)
    })
}

/// The log's messages in order: channel topic, schema name, log time, body (JSON, a
/// protobuf point cloud, CBOR).
type Messages = Vec<(String, String, u64, Vec<u8>)>;

fn messages(bytes: &[u8]) -> (Messages, Vec<mcap::records::Metadata>) {
    let messages = mcap::MessageStream::new(bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            let schema = m
                .channel
                .schema
                .as_ref()
                .map_or(String::new(), |s| s.name.clone());
            (m.channel.topic.clone(), schema, m.log_time, m.data.to_vec())
        })
        .collect();
    let metadata = mcap::read::LinearReader::new(bytes)
        .unwrap()
        .filter_map(|r| match r.unwrap() {
            mcap::records::Record::Metadata(m) => Some(m),
            _ => None,
        })
        .collect();
    (messages, metadata)
}

/// A log holding `messages` (the channels' metadata as the original's), uncompressed.
fn log_of(original: &[u8], messages: &Messages, metadata: &[mcap::records::Metadata]) -> Vec<u8> {
    let summary = mcap::Summary::read(original).unwrap().unwrap();
    let mut out = std::io::Cursor::new(Vec::new());
    let mut writer = mcap::WriteOptions::new()
        .compression(None)
        .profile("")
        .create(&mut out)
        .unwrap();
    let mut ids = std::collections::BTreeMap::new();
    for channel in summary.channels.values() {
        let s = (channel.schema.as_ref()).map_or(0, |schema| {
            writer
                .add_schema(&schema.name, &schema.encoding, &schema.data)
                .unwrap()
        });
        let id = writer
            .add_channel(
                s,
                &channel.topic,
                &channel.message_encoding,
                &channel.metadata,
            )
            .unwrap();
        ids.insert(channel.topic.clone(), id);
    }
    for m in metadata {
        writer.write_metadata(m).unwrap();
    }
    for (k, (topic, _, time, body)) in messages.iter().enumerate() {
        let header = mcap::records::MessageHeader {
            channel_id: ids[topic],
            sequence: k as u32,
            log_time: *time,
            publish_time: *time,
        };
        writer.write_to_known_channel(&header, body).unwrap();
    }
    writer.finish().unwrap();
    drop(writer);
    out.into_inner()
}

/// A log through everything that reads one: the reader, `info`, the CSV and ParaView exports,
/// `compare` against a made-up record of its gauges, and, from its last keyframe, one
/// step of `resume`.
fn read_log(bytes: &[u8], scratch: &Path, resume: bool) {
    let _ = swesph::info::LogInfo::parse(bytes, "fuzzed.mcap");
    let Ok(log) = RunLog::parse(bytes, "fuzzed.mcap") else {
        return;
    };
    for frame in log.frames.iter().take(3) {
        let _ = swesph::export::frame_csv(frame);
    }
    if !log.frames.is_empty() {
        let _ = log.frame_nearest(1.0);
    }
    let _ = swesph::export::gauges_csv(&log);
    let _ = swesph::export::lines_csv(&log);
    // The ParaView export with the walls of the scene the log records (its bed is left
    // out: a mutated scene may ask for any number of bed particles).
    let scene = swesph::run::RecordedScene::of(&log, Path::new("fuzzed.mcap")).ok();
    let _ = swesph::paraview::export(&log, scene.as_ref().map(|s| &s.scene), None);
    let measured = swesph::compare::Measured {
        names: log.gauge_names.clone(),
        time: vec![0.0, 1.0, 2.0],
        depth: vec![vec![0.0, 0.004, 0.002]; log.gauge_names.len()],
    };
    let _ = swesph::compare::score(&log, &measured, &swesph::compare::Scoring::depth(0.001));
    if let (true, Some(k)) = (resume, log.keyframes.last()) {
        let path = scratch.join("fuzzed.mcap");
        std::fs::write(&path, bytes).unwrap();
        let out = scratch.join("resumed");
        let _ = std::fs::remove_dir_all(&out);
        let options = swesph::run::RunOptions {
            out,
            until: Some(k.time + 1e-3),
            threads: Some(1),
            ..Default::default()
        };
        let _ = swesph::run::resume(&path, &options);
    }
}

#[test]
fn mutated_logs_never_panic() {
    let (_, original) = sample_log();
    // A folder of its own per process: long runs go as several processes at once.
    let scratch = common::cli::scratch(&format!("fuzz_resume_{}", std::process::id()));
    // By bytes: truncated, flipped, cut into (most land in compressed chunks).
    runner()
        .run(&mutations(), |changes| {
            let mut bytes = original.clone();
            for m in &changes {
                apply(&mut bytes, m);
            }
            read_log(&bytes, &scratch, false);
            Ok(())
        })
        .unwrap();
    // By structure: one message's body mutated (JSON, protobuf or CBOR), written back
    // into a log.
    let (messages, metadata) = messages(original);
    runner()
        .run(
            &(0..messages.len(), mutations(), 0..20u8),
            |(k, changes, resume)| {
                let mut changed = messages.clone();
                for m in &changes {
                    apply(&mut changed[k].3, m);
                }
                let bytes = log_of(original, &changed, &metadata);
                // Resume (a simulation's worth of work) for a twentieth of the cases.
                read_log(&bytes, &scratch, resume == 0);
                Ok(())
            },
        )
        .unwrap();
    println!(
        "fuzz: {} logs mutated by bytes and {} by their messages' bodies ({} messages), no panic",
        cases(),
        cases(),
        messages.len()
    );
}

/// A keyframe's CBOR body changed by `edit` on it as a JSON value.
fn edit_keyframe(body: &mut Vec<u8>, edit: impl FnOnce(&mut serde_json::Value)) {
    let mut keyframe: serde_json::Value = ciborium::from_reader(&body[..]).unwrap();
    edit(&mut keyframe);
    body.clear();
    ciborium::into_writer(&keyframe, body).unwrap();
}

/// What the long runs found, kept: each was a panic or an abort.
#[test]
fn regressions() {
    // A bed extent reaching 1e308 m: its particle count wrapped round to none and the
    // spawn indexed an empty grid (scenes/solitary_wave_beach_breaking.ron, mutated).
    let (path, text) = (scenes().iter())
        .find(|(p, _)| p.ends_with("solitary_wave_beach_breaking.ron"))
        .unwrap();
    let text = String::from_utf8_lossy(text).replace("max: (10.3, 0.0)", "max: (1e308, 0.0)");
    let err = parse_scene(&text, &path.display().to_string())
        .unwrap_err()
        .to_string();
    assert!(err.contains("bed: inf x 1 bed particles"), "{err}");
    // A bed spacing of 1e308 m left one bed particle, whose fit found no neighbour and
    // panicked (scenes/monai_valley.ron, mutated).
    let monai = root().join("scenes/monai_valley.ron");
    let set = ["bed.spacing=1e308".to_string()];
    let err = swesph::engine::scene::load_scene_with(&monai, &set).unwrap_err();
    assert!(
        err.to_string()
            .contains("bed.spacing: 1e308 m leaves 1 x 1 bed particles"),
        "{err}"
    );
    // A line gauge of 1.1e9 points (a log's recorded scene with a byte flipped, resumed)
    // was allocated for at its first sample, 54 GB; a density solve could be given 4e9
    // iterations. Both are bounded now.
    for (field, value) in [
        ("outputs.lines[0].points", "1100000000"),
        ("numerics.newton_max_iterations", "4000000000"),
    ] {
        let set = [format!("{field}={value}")];
        let obstacle = root().join("scenes/soares_frazao_2007_obstacle.ron");
        let err = swesph::engine::scene::load_scene_with(&obstacle, &set).unwrap_err();
        assert!(err.to_string().contains(field), "{err}");
    }
    // Keyframes that resumed into a panic: a wall particle moved to 1e308 m (the
    // neighbour grid's cell count wrapped round) and a fluid density of -1e308 (the
    // density solve's bracket inverted). Both are refused, naming the particle.
    let (_, original) = sample_log();
    let scratch = common::cli::scratch(&format!("fuzz_regressions_{}", std::process::id()));
    let (messages, metadata) = messages(original);
    let at = (messages.iter())
        .rposition(|m| m.0 == "/keyframes")
        .unwrap();
    for (array, value, says) in [
        (
            "walls",
            "x",
            "puts wall particle 2 at (1e308, 0.0) m, beyond where",
        ),
        (
            "fluid",
            "density",
            "has density = -1e308 at fluid particle 2",
        ),
    ] {
        let mut changed = messages.clone();
        let number = if array == "walls" { 1e308 } else { -1e308 };
        edit_keyframe(&mut changed[at].3, |k| {
            k[array][value][2] = serde_json::json!(number)
        });
        let path = scratch.join("keyframe.mcap");
        std::fs::write(&path, log_of(original, &changed, &metadata)).unwrap();
        let options = swesph::run::RunOptions {
            out: scratch.join("resumed"),
            until: Some(10.0),
            threads: Some(1),
            ..Default::default()
        };
        let err = format!("{:#}", swesph::run::resume(&path, &options).unwrap_err());
        assert!(err.contains(says), "{err}");
    }
    // A keyframe whose neighbour lists were "built from" a wall particle at 1e308 m (a
    // number of the section replaced): the grid's cell count wrapped round. It resumes.
    let mut changed = messages.clone();
    edit_keyframe(&mut changed[at].3, |k| {
        k["sections"]["neighbour_lists"]["built_from"]["wall_x"][2] = serde_json::json!(1e308)
    });
    let path = scratch.join("lists.mcap");
    std::fs::write(&path, log_of(original, &changed, &metadata)).unwrap();
    let options = swesph::run::RunOptions {
        out: scratch.join("resumed_lists"),
        until: Some(2.01),
        threads: Some(1),
        ..Default::default()
    };
    swesph::run::resume(&path, &options).unwrap();
    // The raster header of 1e9 columns and the logs whose lengths made the reader
    // allocate petabytes are unit tests of their readers (engine/src/scene/raster.rs,
    // engine/src/record/reader.rs).
}
