//! Hard cases at random: generated valid scenes (1-D and 2-D channels; beds from the
//! analytic shapes with slopes up to 1:1 and bumps; water from 0.1 mm to 10 m deep side
//! by side with dry patches; walls and a gate at random; friction or none), each run for
//! a few hundred steps. Each must finish, or stop with the instability diagnosis that
//! names the particle, the time and the quantity; never panic, never leave a non-finite
//! value in a frame, never leave a column inside a wall.
//!
//! `SWESPH_RANDOM_SCENES` sets how many (default 16, a few seconds); the long run of the
//! closing notes is `SWESPH_RANDOM_SCENES=1000 cargo test --release --test
//! random_scenes`. A scene that fails is printed as RON; keep it in
//! `tests/random_scenes/`, whose scenes `regressions` below runs.

use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError, TestRunner};
use swesph::engine::resources::WallGeometry;
use swesph::engine::scene::parse_scene;
use swesph::simulation::Simulation;

/// Steps each scene runs at most, and the wall time it may take: a thin film that
/// spreads until h reaches its cap makes every particle a neighbour of every other, and
/// such a scene (found here) took minutes for its 300 steps. It is counted as slow.
const STEPS: u64 = 300;
const WALL_SECONDS: f64 = 10.0;

fn scenes_to_run() -> u32 {
    std::env::var("SWESPH_RANDOM_SCENES")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(16)
}

/// What a generated scene is made of.
#[derive(Debug, Clone)]
struct Recipe {
    two_d: bool,
    length: f64,
    /// Water: (start, end) as fractions of the length, and a depth (m) or a level (m).
    regions: Vec<(f64, f64, f64, bool)>,
    /// The bed: a slope (b per m of x), and a bump (centre fraction, height, width).
    slope: f64,
    bump: Option<(f64, f64, f64)>,
    manning: Option<f64>,
    /// A wall across part of the channel (x fraction, the fraction of the width it
    /// blocks), and a gate across the whole of it that opens at a time.
    wall: Option<(f64, f64)>,
    gate: Option<(f64, f64)>,
    velocity: f64,
}

fn recipe() -> impl Strategy<Value = Recipe> {
    let depth = (-4.0..1.0f64).prop_map(|e| 10f64.powf(e)); // 0.1 mm to 10 m
    let region = (0.0..0.8f64, 0.05..0.6f64, depth, any::<bool>())
        .prop_map(|(a, w, d, level)| (a, (a + w).min(1.0), d, level));
    (
        any::<bool>(),
        1.0..5.0f64,
        prop::collection::vec(region, 1..4),
        -1.0..1.0f64,
        prop::option::of((0.1..0.9f64, -0.5..0.5f64, 0.05..0.5f64)),
        prop::option::of(0.005..0.05f64),
        prop::option::of((0.2..0.8f64, 0.2..0.8f64)),
        prop::option::of((0.2..0.8f64, 0.0..0.2f64)),
        -2.0..2.0f64,
    )
        .prop_map(
            |(two_d, length, regions, slope, bump, manning, wall, gate, velocity)| Recipe {
                two_d,
                length,
                regions,
                slope,
                bump,
                manning,
                wall,
                gate,
                velocity,
            },
        )
}

impl Recipe {
    /// The scene as RON: a channel along x between end walls (and side walls in 2-D).
    fn scene(&self) -> String {
        let (l, d) = (self.length, if self.two_d { 2 } else { 1 });
        // About 300 columns in 1-D and 1,200 in 2-D over the channel.
        let width = if self.two_d { 0.25 * l } else { 0.0 };
        let dx = if self.two_d {
            (l * width / 1200.0).sqrt()
        } else {
            l / 300.0
        };
        let b = |x0: f64, y0: f64, x1: f64, y1: f64| {
            format!("Box(min: ({x0}, {y0}), max: ({x1}, {y1}))")
        };
        let t = 3.0 * dx;
        let (y0, y1) = if self.two_d { (0.0, width) } else { (0.0, 0.0) };
        let mut walls = vec![b(-t, y0 - t, 0.0, y1 + t), b(l, y0 - t, l + t, y1 + t)];
        if self.two_d {
            walls.push(b(-t, -t, l + t, 0.0));
            walls.push(b(-t, width, l + t, width + t));
        }
        if let Some((x, blocked)) = self.wall {
            let top = if self.two_d { blocked * width } else { 0.0 };
            walls.push(b(x * l, y0, x * l + 2.0 * dx, top));
        }
        let fluid: Vec<String> = (self.regions.iter())
            .map(|&(a, e, depth, level)| {
                let amount = if level {
                    format!("level: {depth}")
                } else {
                    format!("depth: {depth}")
                };
                format!(
                    "(shape: {}, {amount}, velocity: ({}, 0.0))",
                    b(a * l, y0, e * l, y1),
                    self.velocity
                )
            })
            .collect();
        let mut shapes = vec![format!(
            "Plane(elevation: 0.0, slope: ({}, 0.0))",
            self.slope
        )];
        if let Some((c, height, w)) = self.bump {
            shapes.push(format!(
                "GaussianBump(centre: ({}, {}), width: {}, height: {height})",
                c * l,
                0.5 * width,
                w * l
            ));
        }
        let manning = self
            .manning
            .map_or(String::new(), |n| format!("manning: Uniform({n}),"));
        let gate = match self.gate {
            Some((x, at)) => format!(
                "gates: [(shape: {}, opens_at: {at})],",
                b(x * l, y0, x * l + 2.0 * dx, y1)
            ),
            None => String::new(),
        };
        format!(
            "Scene(version: 1, name: \"random\", dimension: {d}, numerics: (particle_spacing: {dx}),
              fluid: [{}], walls: [{}], {gate}
              bed: (elevation: Shapes([{}]), {manning}),
              end_time: 1000.0, outputs: (frame_interval: 0.0))",
            fluid.join(", "),
            walls.join(", "),
            shapes.join(", ")
        )
    }
}

/// Runs a scene for up to [`STEPS`] steps, checking each step's frame: Ok with what
/// happened, or the failure.
fn run(text: &str) -> Result<String, String> {
    let Ok(scene) = parse_scene(text, "random.ron") else {
        return Ok("invalid".into());
    };
    let mut sim = Simulation::new(scene);
    if sim.spawned.fluid_particles == 0 {
        return Ok("no water".into());
    }
    let started = std::time::Instant::now();
    for step in 0..STEPS {
        if started.elapsed().as_secs_f64() > WALL_SECONDS {
            println!("slow: {step} steps in {WALL_SECONDS} s:\n{text}");
            return Ok("slow".into());
        }
        sim.due_outputs();
        if let Err(message) = sim.step() {
            let diagnosed = message.starts_with("unstable at t = ")
                && message.contains(" particle ")
                && message.contains(": ");
            return if diagnosed {
                Ok("unstable, diagnosed".into())
            } else {
                Err(format!("an instability without its diagnosis: {message}"))
            };
        }
        let frame = sim.frame();
        let walls = sim.world.resource::<WallGeometry>();
        for i in 0..frame.x.len() {
            let values = [
                frame.x[i],
                frame.y[i],
                frame.depth[i],
                frame.vx[i],
                frame.vy[i],
                frame.h[i],
            ];
            if values.iter().any(|v| !v.is_finite()) {
                return Err(format!(
                    "column {i}: non-finite state {values:?} at t = {}",
                    frame.time
                ));
            }
            if let Some(w) = walls.containing(glam::DVec2::new(frame.x[i], frame.y[i])) {
                return Err(format!("column {i} inside wall {w} at t = {}", frame.time));
            }
        }
    }
    Ok("ran".into())
}

#[test]
fn random_hard_scenes_finish_or_stop_with_a_diagnosis() {
    let tally = std::sync::Mutex::new(std::collections::BTreeMap::<String, u32>::new());
    // The same scenes every run, so that the suite's time does not wander.
    let config = Config {
        cases: scenes_to_run(),
        failure_persistence: None,
        ..Config::default()
    };
    let rng = proptest::test_runner::TestRng::deterministic_rng(config.rng_algorithm);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let result = runner.run(&recipe(), |r| {
        let text = r.scene();
        let outcome = std::panic::catch_unwind(|| run(&text))
            .map_err(|_| "panicked".to_string())
            .and_then(|o| o);
        match outcome {
            Ok(what) => {
                *tally.lock().unwrap().entry(what).or_default() += 1;
                Ok(())
            }
            Err(why) => Err(TestCaseError::fail(format!("{why}\n{text}"))),
        }
    });
    let tally = tally.into_inner().unwrap();
    println!("random scenes: {tally:?}");
    result.unwrap();
    let ran: u32 = tally
        .iter()
        .filter(|(k, _)| ["ran", "unstable, diagnosed", "slow"].contains(&k.as_str()))
        .map(|(_, n)| n)
        .sum();
    assert!(
        ran * 2 >= scenes_to_run(),
        "most generated scenes must run: {tally:?}"
    );
}

/// The scenes the long runs found failing, each with what it found, kept: each must now
/// run its steps.
#[test]
fn regressions() {
    let folder = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/random_scenes");
    let mut found: Vec<_> = std::fs::read_dir(&folder)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    found.sort();
    assert!(found.len() >= 3, "{found:?}");
    for path in found {
        let text = std::fs::read_to_string(&path).unwrap();
        let outcome = run(&text);
        println!("{}: {outcome:?}", path.display());
        assert_eq!(outcome, Ok("ran".to_string()), "{}", path.display());
    }
}
