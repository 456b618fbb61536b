//! Walls hold: no fluid particle is ever inside a wall, even where a thin, fast sheet
//! strikes it, and mass is conserved.

mod common;

use swesph::simulation::Simulation;
use swesph_engine::resources::Safeguards;
use swesph_engine::scene::parse_scene;

/// Steps `sim` to its end, checking after every step that no particle is inside a wall
/// (deeper than the contact's tolerance of 1e-6 dx: a particle on a face is not inside);
/// returns the steps taken, the largest speed seen and what the safeguards did.
fn run_checking_walls(mut sim: Simulation, label: &str) -> (u64, f64, Safeguards) {
    let mut fastest: f64 = 0.0;
    let mut where_fastest = (0.0, glam::DVec2::ZERO, 0.0);
    while !sim.finished() {
        sim.due_outputs();
        sim.step().unwrap_or_else(|e| panic!("{label}: {e}"));
        let f = sim.frame();
        for i in 0..f.x.len() {
            let p = glam::DVec2::new(f.x[i], f.y[i]);
            let speed = f.vx[i].hypot(f.vy[i]);
            if speed > fastest {
                fastest = speed;
                where_fastest = (sim.clock().time, p, f.depth[i]);
            }
            let walls = sim
                .world
                .resource::<swesph_engine::resources::WallGeometry>();
            if let Some(w) = walls.containing(p) {
                panic!(
                    "{label}: particle {i} inside wall {w} at ({:.4}, {:.4}) m, t = {} s",
                    p.x,
                    p.y,
                    sim.clock().time
                );
            }
        }
    }
    let (mass, _) = sim.totals();
    let change = (mass - sim.spawned.fluid_mass).abs() / sim.spawned.fluid_mass;
    println!(
        "{label}: {} particles, {} steps to t = {} s, none ever inside a wall; fastest {fastest:.3} m/s (t = {:.3} s at ({:.3}, {:.3}) m, depth {:.2e} m), mass change {change:.1e}",
        sim.spawned.fluid_particles,
        sim.clock().step,
        sim.clock().time,
        where_fastest.0,
        where_fastest.1.x,
        where_fastest.1.y,
        where_fastest.2
    );
    assert!(change < 1e-12);
    let safeguards = *sim.world.resource::<Safeguards>();
    println!(
        "{label}: safeguards: {}",
        swesph::safeguards::describe(&safeguards).unwrap_or("none acted".into())
    );
    (sim.clock().step, fastest, safeguards)
}

/// A jet 0.2 m wide and 5 cm deep at 3 m/s (Froude number 4.3) straight at a wall three particles thick, and
/// past its ends at a slanted polygon and a rotated rectangle.
#[test]
fn a_fast_jet_never_enters_a_thin_wall() {
    let scene = parse_scene(
        r#"Scene(version: 1, name: "jet", dimension: 2,
            numerics: (particle_spacing: 0.01),
            fluid: [(shape: Box(min: (0.0, 0.4), max: (0.4, 0.6)), depth: 0.05, velocity: (3.0, 0.0))],
            walls: [
                Box(min: (0.8, 0.3), max: (0.83, 0.7)),
                Polygon(points: [(0.6, 0.75), (0.9, 0.95), (0.88, 0.98), (0.58, 0.78)]),
                Rectangle(centre: (0.7, 0.2), size: (0.3, 0.03), angle: -30.0),
            ],
            end_time: 0.6)"#,
        "jet",
    )
    .unwrap();
    let (_, fastest, acted) = run_checking_walls(Simulation::new(scene), "jet at a thin wall");
    // The contact acts, on the columns that strike the walls, and takes little of the
    // jet's 18 J: measured 5415 pushes on 281 columns removing 3.29 J; within 3x of that.
    let contact = acted.wall_contact;
    assert!((92..=830).contains(&contact.columns), "{contact:?}");
    assert!((1_800..=16_500).contains(&contact.times), "{contact:?}");
    assert!(
        (1.1..9.9).contains(&acted.contact_energy_removed),
        "{acted:?}"
    );
    assert_eq!(acted.wall_contact_reset.times, 0, "{acted:?}");
    assert_eq!(acted.density_unconverged.times, 0, "{acted:?}");
    assert_eq!(acted.h_cap.times, 0, "{acted:?}");
    // No column outruns the jet's dry front, u + 2c = 3 + 2 sqrt(g 0.05) = 4.40 m/s, the
    // fastest the shallow-water equations allow here: measured 3.94 m/s. Before wall
    // pairs were softened (E8), a column pressed on a wall particle 0.6 mm inside the
    // face ran its density up 70-fold and was thrown back at 13.7 m/s.
    let dry_front = 3.0 + 2.0 * (9.81f64 * 0.05).sqrt();
    assert!(
        fastest < dry_front,
        "a column outran the dry front ({dry_front:.2} m/s) at {fastest} m/s"
    );
}

/// Ritter's dam break run on until its tip has struck the end wall and reflected: the
/// thin tip used to pass through the 0.1 m wall to x = 12.4 m.
#[test]
fn a_dam_break_tip_stays_in_its_channel() {
    let scene = common::with(
        common::scene("dam_break_dry_1d.ron"),
        Some(0.01),
        Some(20.0),
    );
    let (_, _, acted) = run_checking_walls(Simulation::new(scene), "Ritter to 20 s");
    // Only the tip's column meets the end wall hard enough (measured: 4 pushes, 1
    // column, 8.2 mJ); pressure from the wall particles holds the rest.
    assert!(acted.wall_contact.columns <= 3, "{acted:?}");
    assert!(acted.contact_energy_removed < 0.025, "{acted:?}");
    assert_eq!(acted.wall_contact_reset.times, 0, "{acted:?}");
}
