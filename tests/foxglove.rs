//! The Foxglove channels of a run log hold the run: every frame is a point cloud of the
//! fluid columns with the fields the scene asks for, and the walls' scene updates follow
//! a moving wall and drop a gate once it has opened.

use std::collections::BTreeMap;

use serde_json::Value;
use swesph_engine::record::cloud::unpack;
use swesph_engine::record::foxglove::{BED_TOPIC, WALLS_TOPIC};
use swesph_engine::record::{PARTICLES_TOPIC, RunLog};

const SCENE: &str = r#"Scene(version: 1, name: "foxglove", dimension: 2,
    numerics: (particle_spacing: 0.025),
    fluid: [(shape: Box(min: (0.0, 0.0), max: (1.0, 0.5)), depth: 0.1)],
    walls: [
        Box(min: (-0.2, -0.075), max: (2.0, 0.0)),
        Box(min: (-0.2, 0.5), max: (2.0, 0.575)),
    ],
    moving_walls: [(
        shape: Box(min: (-0.075, 0.0), max: (0.0, 0.5)),
        path: [(0.0, (0.0, 0.0)), (0.6, (0.12, 0.0))],
    )],
    gates: [(shape: Box(min: (1.0, 0.0), max: (1.075, 0.5)), opens_at: 0.3)],
    end_time: 0.6,
    outputs: (frame_interval: 0.1, fields: [Depth, Velocity, Surface, Speed]),
)"#;

/// Every message of `topic`, as its bytes, by log time (ns).
fn messages(bytes: &[u8], topic: &str) -> BTreeMap<u64, Vec<u8>> {
    (mcap::MessageStream::new(bytes).unwrap())
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == topic)
        .map(|m| (m.log_time, m.data.to_vec()))
        .collect()
}

/// Every message of `topic`, as JSON, by log time (ns).
fn json_messages(bytes: &[u8], topic: &str) -> BTreeMap<u64, Value> {
    (messages(bytes, topic).into_iter())
        .map(|(t, m)| (t, serde_json::from_slice(&m).unwrap()))
        .collect()
}

#[test]
fn the_foxglove_channels_show_the_particles_and_the_walls_as_they_move() {
    let out = std::env::temp_dir().join(format!("swesph-foxglove-{}", std::process::id()));
    let scene = swesph_engine::scene::parse_scene(SCENE, "foxglove").unwrap();
    let options = swesph::run::RunOptions {
        out: out.clone(),
        force: true,
        ..Default::default()
    };
    let summary = swesph::run::run_scene(scene, SCENE, &options).unwrap();
    let bytes = std::fs::read(out.join("run.mcap")).unwrap();
    let log = RunLog::read(&out.join("run.mcap")).unwrap();

    let clouds = messages(&bytes, PARTICLES_TOPIC);
    assert_eq!(clouds.len(), log.frames.len());
    for (frame, (&time, cloud)) in log.frames.iter().zip(&clouds) {
        assert_eq!(time, (frame.time * 1e9).round() as u64);
        let (stamp, fields) = unpack(cloud).unwrap();
        assert_eq!((stamp * 1e9).round() as u64, time);
        // x and y, then the scene's fields in its order, velocity as two: the fluid only.
        let names: Vec<&str> = fields.keys().map(String::as_str).collect();
        assert_eq!(names, ["depth", "speed", "vx", "vy", "x", "y", "z"]);
        let n = frame.x.len();
        assert_eq!(fields["x"].len(), n);
        assert!(frame.h.is_empty() && frame.mass.is_empty(), "not asked for");
        // The speed, rounded from f64, against the rounded velocity's.
        for ((s, u), v) in fields["speed"].iter().zip(&frame.vx).zip(&frame.vy) {
            let speed = u.hypot(*v);
            assert!((s - speed).abs() <= 2.0 * speed * f32::EPSILON as f64);
        }
        assert_eq!(n, summary.fluid_particles, "the fluid columns, no walls");
        // A flat bed: the surface is the depth, and the bed read back from it is 0.
        assert_eq!(fields["z"], frame.depth);
        assert!(frame.bed.iter().all(|&b| b == 0.0));
    }
    assert!(
        messages(&bytes, BED_TOPIC).is_empty(),
        "a flat bed has none"
    );

    let updates = json_messages(&bytes, WALLS_TOPIC);
    assert_eq!(updates.len(), log.frames.len());
    let entity = |u: &Value, id: &str| {
        (u["entities"].as_array().unwrap().iter())
            .find(|e| e["id"] == id)
            .cloned()
    };
    for (&time, update) in &updates {
        let t = time as f64 * 1e-9;
        // Pieces: two walls, the moving wall (2), the gate (3).
        let piston = entity(update, "piece 2").expect("the moving wall is drawn");
        let xs: Vec<f64> = (piston["lines"][0]["points"].as_array().unwrap().iter())
            .map(|p| p["x"].as_f64().unwrap())
            .collect();
        let front = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        // Where the last step placed it (its wall particles are there too): at most a
        // step's travel, 0.2 m/s x dt, behind its path at t.
        assert!(
            (front - 0.2 * t).abs() < 0.2 * 0.01,
            "the moving wall's face at t = {t} s is at {front} m"
        );
        let gate_deleted = (update["deletions"].as_array().unwrap().iter())
            .any(|d| d["id"] == "piece 3" && d["type"] == 0);
        let open = t > 0.3 + 1e-9;
        assert_eq!(entity(update, "piece 3").is_none(), open, "t = {t} s");
        assert_eq!(gate_deleted, open, "t = {t} s");
        assert!(entity(update, "piece 0").is_some() && entity(update, "piece 1").is_some());
    }
    println!(
        "{} clouds of {} fluid particles, {} wall updates",
        clouds.len(),
        summary.fluid_particles,
        updates.len()
    );
    std::fs::remove_dir_all(&out).unwrap();
}
