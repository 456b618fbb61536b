//! Gates: nothing passes a gate before it opens, water flows once it has, and no particle
//! is ever inside a wall or a closed gate.

use swesph::simulation::Simulation;
use swesph_engine::resources::WallGeometry;
use swesph_engine::scene::parse_scene;

/// Steps to the end; before `opens_at` no particle may reach `x_gate`, and at no step may a
/// particle be inside a wall or gate present then. Returns the furthest x at the end.
fn run(text: &str, label: &str, opens_at: f64, x_gate: f64) -> f64 {
    let scene = parse_scene(text, label).unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(scene);
    while !sim.finished() {
        sim.due_outputs();
        sim.step().unwrap_or_else(|e| panic!("{label}: {e}"));
        let t = sim.clock().time;
        let f = sim.frame();
        let walls = sim.world.resource::<WallGeometry>();
        for i in 0..f.x.len() {
            let p = glam::DVec2::new(f.x[i], f.y[i]);
            assert!(
                t >= opens_at || p.x < x_gate,
                "{label}: particle {i} at x = {} m before the gate opened (t = {t} s)",
                p.x
            );
            assert!(
                walls.containing(p).is_none(),
                "{label}: particle {i} inside a wall at ({}, {}) m, t = {t} s",
                p.x,
                p.y
            );
        }
    }
    let f = sim.frame();
    let (mass, _) = sim.totals();
    assert!((mass - sim.spawned.fluid_mass).abs() < 1e-12 * mass);
    let front = f.x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    println!(
        "{label}: held until {opens_at} s; at t = {} s the front is at x = {front:.3} m ({} steps)",
        sim.clock().time,
        sim.clock().step
    );
    front
}

#[test]
fn a_removed_gate_holds_the_reservoir_until_its_time() {
    let front = run(
        r#"Scene(version: 1, name: "gate", dimension: 1,
            numerics: (particle_spacing: 0.01),
            fluid: [(shape: Box(min: (0.0, 0.0), max: (5.0, 0.0)), depth: 0.1)],
            walls: [Box(min: (-0.1, 0.0), max: (0.0, 0.0)), Box(min: (10.0, 0.0), max: (10.1, 0.0))],
            gates: [(shape: Box(min: (5.0, 0.0), max: (5.1, 0.0)), opens_at: 1.0)],
            end_time: 2.0)"#,
        "removed gate",
        1.0,
        5.0,
    );
    // One second after the opening, Ritter's front is 2 sqrt(g d) = 1.98 m downstream.
    assert!(
        front > 6.0,
        "the water did not flow through: front at {front} m"
    );
}

#[test]
fn a_sliding_gate_opens_over_its_duration() {
    let front = run(
        r#"Scene(version: 1, name: "sliding_gate", dimension: 2,
            numerics: (particle_spacing: 0.02),
            fluid: [(shape: Box(min: (0.0, 0.0), max: (1.0, 1.0)), depth: 0.1)],
            walls: [
                Box(min: (-0.1, -0.1), max: (3.0, 0.0)),
                Box(min: (-0.1, 1.0), max: (3.0, 1.1)),
                Box(min: (-0.1, 0.0), max: (0.0, 1.0)),
            ],
            gates: [(shape: Box(min: (1.0, 0.0), max: (1.06, 1.0)), opens_at: 0.5, slide: (0.0, 1.2), duration: 0.2)],
            end_time: 1.2)"#,
        "sliding gate",
        0.5,
        1.0,
    );
    assert!(
        front > 1.5,
        "the water did not flow through: front at {front} m"
    );
}
