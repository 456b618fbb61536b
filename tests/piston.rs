//! A moving wall: a piston started at constant speed U into still water of depth h0
//! pushes a bore ahead of it. Behind the bore the water moves with the piston, at depth
//! h1 and the bore runs at S, as the shallow-water shock relations give:
//! mass S (h1 - h0) = U h1, momentum S^2 = g h1 (h1 + h0) / (2 h0).

use swesph::simulation::Simulation;
use swesph_engine::resources::WallGeometry;
use swesph_engine::scene::parse_scene;

const G: f64 = 9.81;
const H0: f64 = 0.5;

/// (h1, S) from the shock relations, by bisection on h1 > h0.
fn bore(u: f64) -> (f64, f64) {
    let speed_by_mass = |h1: f64| u * h1 / (h1 - H0);
    let speed_by_momentum = |h1: f64| (G * h1 * (h1 + H0) / (2.0 * H0)).sqrt();
    let (mut lo, mut hi) = (H0 * (1.0 + 1e-12), 10.0 * H0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if speed_by_mass(mid) > speed_by_momentum(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo, speed_by_momentum(lo))
}

/// Runs the piston at speed u to t_end; returns the measured (h1, S) and the exact ones.
fn piston(u: f64, t_end: f64) -> ((f64, f64), (f64, f64)) {
    let dx = 0.02;
    let text = format!(
        r#"Scene(version: 1, name: "piston", dimension: 1,
            numerics: (particle_spacing: {dx}),
            fluid: [(shape: Box(min: (0.0, 0.0), max: (14.0, 0.0)), depth: {H0})],
            walls: [Box(min: (14.0, 0.0), max: (14.2, 0.0))],
            moving_walls: [(shape: Box(min: (-0.2, 0.0), max: (0.0, 0.0)),
                            path: [(0.0, (0.0, 0.0)), (100.0, ({}, 0.0))])],
            end_time: {t_end})"#,
        100.0 * u
    );
    let mut sim = Simulation::new(parse_scene(&text, "piston").unwrap_or_else(|e| panic!("{e}")));
    while !sim.finished() {
        sim.due_outputs();
        sim.step()
            .unwrap_or_else(|e| panic!("piston at {u} m/s: {e}"));
        let f = sim.frame();
        let walls = sim.world.resource::<WallGeometry>();
        for (i, &x) in f.x.iter().enumerate() {
            assert!(
                walls.containing(glam::DVec2::new(x, 0.0)).is_none(),
                "particle {i} inside a wall at x = {x} m, t = {} s",
                sim.clock().time
            );
        }
    }
    let (mass, _) = sim.totals();
    assert!((mass - sim.spawned.fluid_mass).abs() < 1e-12 * mass);
    let exact = bore(u);
    let f = sim.frame();
    let piston_at = u * t_end;
    // The bore: the furthest column above the mean of the two depths.
    let mid = 0.5 * (H0 + exact.0);
    let front = (f.x.iter().zip(&f.depth))
        .filter(|&(_, &d)| d > mid)
        .map(|(&x, _)| x)
        .fold(f64::NEG_INFINITY, f64::max);
    // The plateau: the middle half between the piston and the bore.
    let (a, b) = (
        piston_at + 0.25 * (front - piston_at),
        front - 0.25 * (front - piston_at),
    );
    let plateau: Vec<f64> = (f.x.iter().zip(&f.depth))
        .filter(|&(&x, _)| x > a && x < b)
        .map(|(_, &d)| d)
        .collect();
    let h1 = plateau.iter().sum::<f64>() / plateau.len() as f64;
    let speed = front / t_end;
    println!(
        "piston U = {u} m/s, t = {t_end} s, dx = {dx} m: h1 = {h1:.5} m (exact {:.5}, {:+.3} %), \
         bore speed {speed:.4} m/s (exact {:.4}, {:+.3} %), {} steps",
        exact.0,
        100.0 * (h1 / exact.0 - 1.0),
        exact.1,
        100.0 * (speed / exact.1 - 1.0),
        sim.clock().step
    );
    ((h1, speed), exact)
}

fn assert_within(measured: f64, exact: f64, tolerance: f64, what: &str) {
    assert!(
        (measured / exact - 1.0).abs() < tolerance,
        "{what}: {measured} against {exact}"
    );
}

#[test]
fn a_piston_makes_the_bore_of_the_shock_relations() {
    for (u, t_end) in [(0.5, 3.0), (1.5, 2.5)] {
        let ((h1, speed), (h1_exact, speed_exact)) = piston(u, t_end);
        assert_within(h1 - H0, h1_exact - H0, 0.05, "bore height above h0");
        assert_within(speed, speed_exact, 0.05, "bore speed");
    }
}
