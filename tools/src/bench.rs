//! `swesph bench`: particle-steps per second of the radial dam break at a chosen size, or
//! of any scene, stage by stage.

use std::path::Path;
use std::time::Instant;

use anyhow::Result;
use bevy_ecs::prelude::*;
use bevy_ecs::system::RunSystemOnce;
use glam::DVec2;
use serde::Serialize;
use swesph::Simulation;
use swesph::engine::components::{FluidColumn, Position, SmoothingLength};
use swesph::engine::grid::NeighbourGrid;
use swesph::engine::kernel::SUPPORT;
use swesph::engine::parallel::in_worker_pool;
use swesph::engine::resources::{Safeguards, StepStats};
use swesph::engine::scene::{Scene, load_scene_with, parse_scene};
use swesph::engine::timing::{STAGES, StageTimes, install_stage_timers};
use swesph::inundation::Inundation;
use swesph::neighbours::refresh_neighbour_lists;
use swesph::refinement::Refinements;
use swesph::run::{apply_overrides, create_recorder, write_due_outputs};
use swesph::scenes::BENCH_SCENE;

#[derive(Debug, Clone, Serialize)]
pub struct BenchResult {
    /// The processor and its logical cores ([`machine`]).
    pub machine: String,
    pub scene: String,
    pub particle_spacing: f64,
    /// Fluid particles at the start, and after the timed steps (splits and merges
    /// change their number).
    pub fluid_particles: usize,
    pub fluid_particles_final: usize,
    pub steps: u64,
    /// Fluid particles summed over the timed steps.
    pub particle_steps: u64,
    pub threads: usize,
    pub wall_seconds: f64,
    pub particle_steps_per_second: f64,
    /// Wall time per stage over the timed steps (s), in schedule order; stages the scene
    /// does not schedule show zero.
    pub stage_seconds: Vec<(String, f64)>,
    /// Neighbour-list builds over the timed steps (two force evaluations a step).
    pub list_builds: u64,
    /// Of those, the builds that the density solve forced, repeating its solve.
    pub forced_builds: u64,
    /// Fluid-fluid list entries per fluid particle at the end.
    pub pairs_per_particle: f64,
    /// Other fluid particles within 2 h of a particle, on average at the end.
    pub neighbours_per_particle: f64,
    /// Newton iterations per column and density solve, on average.
    pub newton_iterations_mean: f64,
    /// The safeguards that acted over the timed steps.
    pub safeguards: Safeguards,
    /// Splits and merges over the timed steps, where the scene has `resolution`.
    pub refinement: Option<Refinements>,
}

/// The radial dam break at about `particles` particles.
pub fn radial_scene(particles: usize) -> Result<Scene> {
    let mut scene = parse_scene(BENCH_SCENE.1, BENCH_SCENE.0)?;
    let radius = 0.5;
    scene.numerics.particle_spacing = radius * (std::f64::consts::PI / particles as f64).sqrt();
    Ok(scene)
}

/// Runs `steps` steps of `scene` after its set-up, or fewer where the scene ends first,
/// writing its outputs as `swesph run` does to a log in the temporary folder (removed
/// after) and taking its run-up and flood maps as it does, and times them, stage by
/// stage, the writing as the stage "recording" and the run-up and maps as "observing".
pub fn bench_scene(scene: Scene, steps: u64, threads: Option<usize>) -> Result<BenchResult> {
    in_worker_pool(threads, || {
        let mut sim = Simulation::new(scene);
        install_stage_timers(&mut sim.world);
        let log = TemporaryLog::new();
        let text = ron::ser::to_string_pretty(&sim.scene, ron::ser::PrettyConfig::default())?;
        let mut recorder = create_recorder(&log.0, &sim, &text, Path::new("."), "swesph bench")?;
        let builds_before = sim.world.resource::<NeighbourGrid>().builds;
        let stats_before = *sim.world.resource::<StepStats>();
        let mut inundation = Inundation::of(&sim);
        let (mut recording, mut observing) = (0.0, 0.0);
        let started = Instant::now();
        let refined_before = sim.world.get_resource::<Refinements>().copied();
        let (mut taken, mut particle_steps) = (0, 0);
        loop {
            let due = sim.due_outputs();
            let writing = Instant::now();
            write_due_outputs(&mut recorder, &mut sim, due, None)?;
            recording += writing.elapsed().as_secs_f64();
            if taken == steps || sim.finished() {
                break;
            }
            particle_steps += sim.fluid_count() as u64;
            sim.step().map_err(anyhow::Error::msg)?;
            taken += 1;
            if inundation.watches() {
                let looking = Instant::now();
                inundation.observe(&mut sim);
                observing += looking.elapsed().as_secs_f64();
            }
        }
        let steps = taken;
        let closing = Instant::now();
        recorder.finish()?;
        recording += closing.elapsed().as_secs_f64();
        let wall_seconds = started.elapsed().as_secs_f64();
        let n = sim.spawned.fluid_particles;
        let stats = *sim.world.resource::<StepStats>();
        let iterations = stats.newton_iterations_total - stats_before.newton_iterations_total;
        let list_builds = sim.world.resource::<NeighbourGrid>().builds - builds_before;
        let neighbours = within_support(&mut sim);
        let pairs = sim.world.resource::<NeighbourGrid>().fluid_fluid.pairs();
        let now = sim.fluid_count();
        Ok(BenchResult {
            machine: machine(),
            scene: sim.scene.name.clone(),
            particle_spacing: sim.scene.numerics.particle_spacing,
            fluid_particles: n,
            fluid_particles_final: now,
            steps,
            particle_steps,
            threads: rayon::current_num_threads(),
            wall_seconds,
            particle_steps_per_second: particle_steps as f64 / wall_seconds,
            stage_seconds: (STAGES.iter())
                .zip(sim.world.resource::<StageTimes>().seconds)
                .map(|(name, s)| (name.to_string(), s))
                .chain([
                    ("recording".to_string(), recording),
                    ("observing".to_string(), observing),
                ])
                .collect(),
            list_builds,
            forced_builds: stats.forced_rebuilds - stats_before.forced_rebuilds,
            pairs_per_particle: pairs as f64 / now.max(1) as f64,
            neighbours_per_particle: neighbours as f64 / now.max(1) as f64,
            // At least two solves a step; forced rebuilds repeat one.
            newton_iterations_mean: iterations as f64 / (2 * particle_steps.max(1)) as f64,
            safeguards: *sim.world.resource::<Safeguards>(),
            refinement: (refined_before.zip(sim.world.get_resource::<Refinements>())).map(
                |(before, now)| Refinements {
                    splits: now.splits - before.splits,
                    daughters: now.daughters - before.daughters,
                    merges: now.merges - before.merges,
                },
            ),
        })
    })?
}

/// A log file of its own in the temporary folder, removed when dropped.
struct TemporaryLog(std::path::PathBuf);

impl TemporaryLog {
    fn new() -> Self {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        let name = format!("swesph-bench-{}-{nanos}.mcap", std::process::id());
        Self(std::env::temp_dir().join(name))
    }
}

impl Drop for TemporaryLog {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// The processor model (from /proc/cpuinfo where there is one) and the logical cores
/// this process may use: the hardware line of a timing.
pub fn machine() -> String {
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|info| {
            (info.lines())
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, m)| m.trim().to_string())
        })
        .unwrap_or_else(|| format!("unknown {} processor", std::env::consts::ARCH));
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("{model}, {cores} logical cores")
}

/// Fluid-fluid list entries within r < 2 max(h_i, h_j): the pairs that interact. The lists
/// are first brought up to the last step's particles, which an exchange after the last
/// evaluation may have changed.
fn within_support(sim: &mut Simulation) -> usize {
    sim.world
        .run_system_once(refresh_neighbour_lists)
        .expect("the grid system runs");
    let mut q = (sim.world).query_filtered::<(&Position, &SmoothingLength), With<FluidColumn>>();
    let rows: Vec<(DVec2, f64)> = q.iter(&sim.world).map(|(x, h)| (x.0, h.0)).collect();
    let grid = sim.world.resource::<NeighbourGrid>();
    (0..rows.len())
        .map(|i| {
            (grid.fluid_fluid.of(i).iter())
                .filter(|&&j| {
                    let (xj, hj) = rows[j as usize];
                    (rows[i].0 - xj).length() < SUPPORT * rows[i].1.max(hj)
                })
                .count()
        })
        .sum()
}

/// The scene `swesph bench` times: a scene file, refined to dx, or the radial dam break.
pub fn bench_scene_of(
    path: Option<&Path>,
    dx: Option<f64>,
    sets: &[String],
    particles: usize,
) -> Result<Scene> {
    match path {
        Some(path) => apply_overrides(load_scene_with(path, sets)?.0, dx, None),
        None => radial_scene(particles),
    }
}

/// Prints a benchmark: the rate, the machine, the stages and the lists, then the result as JSON.
pub fn print(r: &BenchResult) -> Result<()> {
    println!(
        "{}: {} fluid particles (dx = {:.5} m), {} steps on {} threads in {:.3} s: {:.3e} particle-steps/s",
        r.scene,
        r.fluid_particles,
        r.particle_spacing,
        r.steps,
        r.threads,
        r.wall_seconds,
        r.particle_steps_per_second
    );
    println!("  machine: {}", r.machine);
    for (stage, seconds) in &r.stage_seconds {
        println!(
            "  {stage:<26} {:>8.3} ms/step  {:>5.1} %",
            seconds / r.steps as f64 * 1e3,
            seconds / r.wall_seconds * 100.0
        );
    }
    println!(
        "  neighbour lists: {} builds ({} forced by the density solve) in {} force evaluations; per particle {:.1} list entries, {:.1} within 2h; {:.2} Newton iterations per column and solve",
        r.list_builds,
        r.forced_builds,
        2 * r.steps,
        r.pairs_per_particle,
        r.neighbours_per_particle,
        r.newton_iterations_mean
    );
    if let Some(c) = &r.refinement {
        println!(
            "  refinement: {} splits into {} daughters, {} columns merged away; {} -> {} fluid particles, {} particle-steps",
            c.splits,
            c.daughters,
            c.merges,
            r.fluid_particles,
            r.fluid_particles_final,
            r.particle_steps
        );
    }
    println!(
        "  safeguards: {}",
        swesph::safeguards::describe(&r.safeguards).unwrap_or("none acted".into())
    );
    println!("{}", serde_json::to_string(&r)?);
    Ok(())
}
