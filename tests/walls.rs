//! Wall boundary particles (E8) hold still water: a closed tank stays still to round-off.

use swesph::simulation::Simulation;
use swesph::validation::advance;
use swesph_engine::scene::parse_scene;

const TANK: &str = r#"Scene(
    version: 1,
    name: "still_tank",
    dimension: 2,
    numerics: (particle_spacing: 0.01),
    fluid: [(shape: Box(min: (0.0, 0.0), max: (1.0, 0.5)), depth: 0.1)],
    walls: [
        Box(min: (-0.05, -0.05), max: (1.05, 0.0)),
        Box(min: (-0.05, 0.5), max: (1.05, 0.55)),
        Box(min: (-0.05, 0.0), max: (0.0, 0.5)),
        Box(min: (1.0, 0.0), max: (1.05, 0.5)),
    ],
    end_time: 2.0,
)"#;

#[test]
fn a_closed_tank_of_still_water_stays_still() {
    let scene = parse_scene(TANK, "still_tank").unwrap();
    let mut sim = Simulation::new(scene);
    advance(&mut sim, 2.0).unwrap();
    let frame = sim.frame();
    let speed = (0..frame.x.len())
        .map(|i| frame.vx[i].hypot(frame.vy[i]))
        .fold(0.0, f64::max);
    let (lo, hi) = frame
        .depth
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &d| (a.min(d), b.max(d)));
    let inside = (0..frame.x.len())
        .all(|i| (-1e-9..=1.0).contains(&frame.x[i]) && (-1e-9..=0.5).contains(&frame.y[i]));
    let c = (9.81f64 * 0.1).sqrt();
    println!(
        "still tank after 2 s: max |v| = {speed:.2e} m/s ({:.2e} of sqrt(g d)), depth {lo:.5}-{hi:.5} m, all inside: {inside}",
        speed / c
    );
    assert!(inside, "a particle left the tank");
    // Round-off level: the hexagonal lattice is the stable arrangement, and the walls
    // weigh what the fluid they stand in for would.
    assert!(speed < 1e-10, "max |v| = {speed} m/s");
    assert!(
        (lo - 0.1).abs() < 1e-9 && (hi - 0.1).abs() < 1e-9,
        "depth varies over {lo}-{hi} m"
    );
}
