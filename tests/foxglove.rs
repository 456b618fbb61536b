//! The Foxglove channels of a run log hold the run: every point cloud decodes to the
//! frame recorded beside it, and the walls' scene updates follow a moving wall and drop
//! a gate once it has opened.

use std::collections::BTreeMap;

use base64::Engine as _;
use serde_json::Value;
use swesph_engine::record::RunLog;
use swesph_engine::record::foxglove::{BED_TOPIC, CLOUD_TOPIC, POINT_STRIDE, WALLS_TOPIC};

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
    outputs: (frame_interval: 0.1),
)"#;

/// Every message of `topic`, as JSON, by log time (ns).
fn messages(bytes: &[u8], topic: &str) -> BTreeMap<u64, Value> {
    (mcap::MessageStream::new(bytes).unwrap())
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == topic)
        .map(|m| (m.log_time, serde_json::from_slice(&m.data).unwrap()))
        .collect()
}

/// The float field `name` of every point of a cloud.
fn field(cloud: &Value, name: &str) -> Vec<f32> {
    let data = base64::engine::general_purpose::STANDARD
        .decode(cloud["data"].as_str().unwrap())
        .unwrap();
    let stride = cloud["point_stride"].as_u64().unwrap() as usize;
    assert_eq!(stride, POINT_STRIDE as usize);
    assert_eq!(data.len() % stride, 0);
    let f = (cloud["fields"].as_array().unwrap().iter())
        .find(|f| f["name"] == name)
        .unwrap_or_else(|| panic!("no field {name}"));
    assert_eq!(f["type"], 7, "{name} is FLOAT32");
    let offset = f["offset"].as_u64().unwrap() as usize;
    (data.chunks(stride))
        .map(|p| f32::from_le_bytes(p[offset..offset + 4].try_into().unwrap()))
        .collect()
}

/// The `kind` (u8) of every point of a cloud: 0 fluid, 1 wall.
fn kinds(cloud: &Value) -> Vec<u8> {
    let data = base64::engine::general_purpose::STANDARD
        .decode(cloud["data"].as_str().unwrap())
        .unwrap();
    let f = (cloud["fields"].as_array().unwrap().iter())
        .find(|f| f["name"] == "kind")
        .unwrap();
    assert_eq!(f["type"], 1, "kind is UINT8");
    let offset = f["offset"].as_u64().unwrap() as usize;
    (data.chunks(POINT_STRIDE as usize))
        .map(|p| p[offset])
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

    let clouds = messages(&bytes, CLOUD_TOPIC);
    assert_eq!(clouds.len(), log.frames.len());
    for (frame, (&time, cloud)) in log.frames.iter().zip(&clouds) {
        assert_eq!(time, (frame.time * 1e9).round() as u64);
        let n = frame.x.len();
        let (x, z) = (field(cloud, "x"), field(cloud, "z"));
        let kind = kinds(cloud);
        assert!(kind[..n].iter().all(|&k| k == 0), "fluid first");
        let walls = kind[n..].iter().filter(|&&k| k == 1).count();
        assert_eq!(walls, x.len() - n, "then wall particles");
        // The gate's particles go with it.
        let gate_open = frame.time > 0.3 + 1e-9;
        assert_eq!(
            walls < summary.wall_particles,
            gate_open,
            "t = {} s",
            frame.time
        );
        for i in 0..n {
            assert_eq!(x[i], frame.x[i] as f32, "x of particle {i} at {time} ns");
            assert_eq!(z[i], (frame.depth[i] + frame.bed[i]) as f32);
        }
        let speed = field(cloud, "speed");
        assert_eq!(speed[0], frame.vx[0].hypot(frame.vy[0]) as f32);
    }
    assert!(
        messages(&bytes, BED_TOPIC).is_empty(),
        "a flat bed has none"
    );

    let updates = messages(&bytes, WALLS_TOPIC);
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
        "{} clouds of {} fluid + {} wall particles, {} wall updates",
        clouds.len(),
        summary.fluid_particles,
        summary.wall_particles,
        updates.len()
    );
    std::fs::remove_dir_all(&out).unwrap();
}
