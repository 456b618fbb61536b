//! `swesph bench`: particle-steps per second of the radial dam break at a chosen size.

use std::time::Instant;

use anyhow::Result;
use serde::Serialize;
use swesph_engine::scene::parse_scene;

use crate::BENCH_SCENE;
use crate::simulation::Simulation;

#[derive(Debug, Clone, Serialize)]
pub struct BenchResult {
    pub scene: String,
    pub particle_spacing: f64,
    pub fluid_particles: usize,
    pub steps: u64,
    pub threads: usize,
    pub wall_seconds: f64,
    pub particle_steps_per_second: f64,
}

/// Runs `steps` steps of the radial dam break at about `particles` particles, after the
/// set-up, and times them.
pub fn bench_radial(particles: usize, steps: u64, threads: Option<usize>) -> Result<BenchResult> {
    let mut scene = parse_scene(BENCH_SCENE.1, BENCH_SCENE.0)?;
    let radius = 0.5;
    scene.numerics.particle_spacing = radius * (std::f64::consts::PI / particles as f64).sqrt();
    scene.outputs.gauges.clear();
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        builder = builder.num_threads(n);
    }
    let pool = builder.build()?;
    pool.install(|| {
        let mut sim = Simulation::new(scene);
        let started = Instant::now();
        for _ in 0..steps {
            // Outputs are not written, but their schedule still shapes the steps.
            sim.due_outputs();
            sim.step().map_err(anyhow::Error::msg)?;
        }
        let wall_seconds = started.elapsed().as_secs_f64();
        let n = sim.spawned.fluid_particles;
        Ok(BenchResult {
            scene: sim.scene.name.clone(),
            particle_spacing: sim.scene.numerics.particle_spacing,
            fluid_particles: n,
            steps,
            threads: rayon::current_num_threads(),
            wall_seconds,
            particle_steps_per_second: n as f64 * steps as f64 / wall_seconds,
        })
    })
}
