//! The measured dam break against an isolated obstacle (Soares-Frazao & Zech 2007;
//! scenes/soares_frazao_2007_obstacle.ron) at dx = 0.05 m over its first 10 s, run to a
//! log and scored against the measured depths at G1-G6 by `swesph compare`'s scores
//! (E10). The full 30 s and dx = 0.025 m are the benchmark in README.

mod common;

use std::path::Path;

use glam::DVec2;
use swesph::compare::{Measured, Scoring, score, table};
use swesph::run::{RunOptions, run_scene};
use swesph_engine::record::RunLog;
use swesph_engine::resources::WallGeometry;
use swesph_engine::scene::spawn_scene;

const MEASURED: &str = "data/soares_frazao_2007/building_gauges_h.txt";

#[test]
fn the_obstacle_dam_break_follows_the_measured_gauges() {
    let mut scene = common::with(
        common::scene("soares_frazao_2007_obstacle.ron"),
        None,
        Some(10.0),
    );
    // Frames to the bit: a column on a wall's face stays on it (f32 puts one 2e-7 m in).
    scene.outputs.precision = swesph_engine::scene::Precision::F64;
    let out = std::env::temp_dir().join(format!("swesph-soares-{}", std::process::id()));
    let options = RunOptions {
        out: out.clone(),
        force: true,
        ..Default::default()
    };
    let summary = run_scene(scene.clone(), "", &options).unwrap_or_else(|e| panic!("{e:#}"));
    assert_eq!(summary.mass_final, summary.mass_initial);
    let log = RunLog::read(&out.join("run.mcap")).unwrap();

    // No recorded particle inside a wall, the building or the dam.
    let mut world = bevy_ecs::world::World::new();
    spawn_scene(&mut world, &scene);
    let mut walls = world.resource::<WallGeometry>().clone();
    walls.remove(&[scene.first_gate_piece() as u32]);
    for frame in &log.frames {
        for i in 0..frame.x.len() {
            let p = DVec2::new(frame.x[i], frame.y[i]);
            assert!(
                walls.containing(p).is_none(),
                "particle {i} inside a wall at {p} m, t = {} s",
                frame.time
            );
        }
    }

    let measured = Measured::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join(MEASURED))
        .unwrap_or_else(|e| panic!("{e:#}"));
    let scores = score(&log, &measured, &Scoring::depth(0.005)).unwrap();
    println!(
        "Soares-Frazao obstacle, dx = 0.05 m, first 10 s: {} fluid particles, {} steps, {:.0} s\n{}",
        summary.fluid_particles,
        summary.steps,
        summary.wall_seconds,
        table(&scores)
    );
    assert_eq!(scores.len(), 6);
    // Measured at this resolution (gauge, A_s, P_s, arrival error in s): the reservoir
    // gauge G6 follows the drawdown closely; downstream the wave is 0.5-0.6 s late.
    // Each bound is the figure plus a small margin, so that a change for the worse
    // fails and one for the better passes.
    let measured = [
        ("G1", 0.988, 0.277, 0.46),
        ("G2", 1.019, 0.342, 0.50),
        ("G3", 1.275, 0.350, 0.55),
        ("G4", 1.127, 0.316, 0.64),
        ("G5", 1.211, 0.353, 0.54),
        ("G6", 1.008, 0.014, 0.00),
    ];
    for (s, (gauge, a_s, p_s, arrival)) in scores.iter().zip(measured) {
        assert_eq!(s.gauge, gauge);
        let late = s.arrival_error().expect("the wave reaches every gauge");
        assert!(
            (s.a_s - 1.0).abs() <= (a_s - 1.0f64).abs() + 0.03
                && s.p_s <= p_s + 0.03
                && late.abs() <= arrival + 0.1,
            "{gauge}: A_s {:.3}, P_s {:.3}, arrival {late:+.2} s",
            s.a_s,
            s.p_s
        );
    }
    std::fs::remove_dir_all(&out).unwrap();
}
