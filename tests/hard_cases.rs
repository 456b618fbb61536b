//! Hard cases that must stay stable: a 1:1 bed slope, a wet dam break with a depth ratio
//! of 1e-3, and a dam break onto a dry bed over a bump with friction. Each runs to its
//! end without the stability check stopping it, conserves mass, and keeps its water
//! where the physics puts it.

mod common;

use swesph_engine::scene::parse_scene;

fn run(
    text: &str,
    label: &str,
) -> (
    swesph::simulation::Simulation,
    swesph_engine::record::ParticleFrame,
) {
    let scene = parse_scene(text, label).unwrap_or_else(|e| panic!("{e}"));
    let started = std::time::Instant::now();
    let (mut sim, frame) = common::run_to_end(scene);
    let (mass, _) = sim.totals();
    let change = (mass - sim.spawned.fluid_mass).abs() / sim.spawned.fluid_mass;
    println!(
        "{label}: {} particles, {} steps to t = {} s in {:.2} s, mass change {change:.1e}, max |v| {:.3} m/s, min depth {:.2e} m",
        frame.x.len(),
        sim.clock().step,
        sim.clock().time,
        started.elapsed().as_secs_f64(),
        frame
            .vx
            .iter()
            .zip(&frame.vy)
            .map(|(u, v)| u.hypot(*v))
            .fold(0.0, f64::max),
        frame.depth.iter().copied().fold(f64::INFINITY, f64::min),
    );
    assert!(change < 1e-12, "{label}: mass changed by {change}");
    (sim, frame)
}

/// A V-shaped valley with 1:1 sides; a block of water released on one side sloshes in it.
#[test]
fn water_on_a_one_to_one_slope() {
    for model in ["Classical", "FollowingBed"] {
        let text = format!(
            r#"Scene(version: 1, name: "steep", dimension: 1,
                numerics: (particle_spacing: 0.005),
                fluid: [(shape: Box(min: (-0.8, 0.0), max: (-0.5, 0.0)), depth: 0.05)],
                bed: (
                    elevation: Shapes([Cone(centre: (0.0, 0.0), radius: 1.0, height: -1.0)]),
                    model: {model},
                    extent: (min: (-1.2, 0.0), max: (1.2, 0.0)),
                ),
                end_time: 3.0)"#
        );
        let (_, f) = run(&text, &format!("1:1 slope, {model}"));
        // The surface starts at most at b = -0.15 m; a dam-break front gains at most
        // (2 c0)^2 / 2g = 2 d0 = 0.1 m of run-up on top of that.
        let top = (0..f.x.len())
            .map(|i| f.bed[i])
            .fold(f64::NEG_INFINITY, f64::max);
        println!("1:1 slope, {model}: highest water at b = {top:.3} m");
        assert!(top < -0.05, "{model}: water climbed to b = {top}");
    }
}

/// Stoker's dam break at a depth ratio of 1e-3: 0.5 m against 0.5 mm, the thin layer at
/// ten times the spacing (with equal spacing the bore squeezes its light particles some
/// 400 times and the run takes 73k steps instead of a few thousand).
#[test]
fn wet_dam_break_with_depth_ratio_one_in_a_thousand() {
    let text = r#"Scene(version: 1, name: "ratio_1e-3", dimension: 1,
        numerics: (particle_spacing: 0.02),
        fluid: [
            (shape: Box(min: (0.0, 0.0), max: (5.0, 0.0)), depth: 0.5),
            (shape: Box(min: (5.0, 0.0), max: (10.0, 0.0)), depth: 0.0005, spacing: 0.2),
        ],
        walls: [Box(min: (-0.1, 0.0), max: (0.0, 0.0)), Box(min: (10.0, 0.0), max: (10.1, 0.0))],
        end_time: 1.0)"#;
    let (_, f) = run(text, "depth ratio 1e-3");
    let exact = swesph::analytic::DamBreak::new(9.81, 5.0, 0.5, 0.0005);
    // The bore has run out to near the exact shock position.
    let shock = exact.front(1.0);
    let reached = (0..f.x.len())
        .filter(|&i| f.depth[i] > 0.01)
        .map(|i| f.x[i])
        .fold(f64::NEG_INFINITY, f64::max);
    println!("depth ratio 1e-3: bore at {reached:.3} m, exact shock at {shock:.3} m");
    assert!(
        (reached - shock).abs() < 0.3,
        "bore at {reached} m against {shock} m"
    );
}

/// A dam break onto a dry bed over a Gaussian bump, with Manning friction: the thin,
/// fast front climbs and overtops the bump.
#[test]
fn dry_dam_break_over_a_bump_with_friction() {
    let text = r#"Scene(version: 1, name: "dry_bump", dimension: 1,
        numerics: (particle_spacing: 0.01),
        fluid: [(shape: Box(min: (0.0, 0.0), max: (4.0, 0.0)), level: 0.4)],
        walls: [Box(min: (-0.1, 0.0), max: (0.0, 0.0))],
        bed: (
            elevation: Shapes([GaussianBump(centre: (8.0, 0.0), width: 0.5, height: 0.15)]),
            manning: Uniform(0.03),
            extent: (min: (-0.2, 0.0), max: (30.0, 0.0)),
        ),
        end_time: 6.0)"#;
    let (_, f) = run(text, "dry dam break over a bump");
    let front = f.x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    println!("dry dam break over a bump: front at {front:.2} m");
    assert!(
        front > 9.0,
        "the water did not overtop the bump: front at {front} m"
    );
}
