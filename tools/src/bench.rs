//! `swesph bench`: particle-steps per second of the radial dam break at a chosen size,
//! and the validation table of error against wall time.

use std::path::Path;
use std::time::Instant;

use anyhow::Result;
use serde::Serialize;
use swesph_engine::scene::parse_scene;
use swesph_engine::timing::{STAGES, StageTimes, install_stage_timers};

use crate::simulation::Simulation;
use crate::validation::{CaseResult, builtin_scene, dam_break, radial_dam_break, radial_reference};
use crate::{BENCH_SCENE, DEFAULT_SCENE, WET_DAM_BREAK, thread_pool};

#[derive(Debug, Clone, Serialize)]
pub struct BenchResult {
    pub scene: String,
    pub particle_spacing: f64,
    pub fluid_particles: usize,
    pub steps: u64,
    pub threads: usize,
    pub wall_seconds: f64,
    pub particle_steps_per_second: f64,
    /// Wall time per stage over the timed steps (s), in schedule order; stages the scene
    /// does not schedule show zero.
    pub stage_seconds: Vec<(String, f64)>,
}

/// Runs `steps` steps of the radial dam break at about `particles` particles, after the
/// set-up, and times them.
pub fn bench_radial(particles: usize, steps: u64, threads: Option<usize>) -> Result<BenchResult> {
    let mut scene = parse_scene(BENCH_SCENE.1, BENCH_SCENE.0)?;
    let radius = 0.5;
    scene.numerics.particle_spacing = radius * (std::f64::consts::PI / particles as f64).sqrt();
    scene.outputs.gauges.clear();
    thread_pool(threads)?.install(|| {
        let mut sim = Simulation::new(scene);
        install_stage_timers(&mut sim.world);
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
            stage_seconds: STAGES
                .iter()
                .zip(sim.world.resource::<StageTimes>().seconds)
                .map(|(name, s)| (name.to_string(), s))
                .collect(),
        })
    })
}

/// Every validation case at 3-4 resolutions: error and wall time.
pub fn validation_table(reference_dir: &Path, threads: Option<usize>) -> Result<Vec<CaseResult>> {
    thread_pool(threads)?.install(|| {
        let mut rows = Vec::new();
        for scene in [DEFAULT_SCENE, WET_DAM_BREAK] {
            for dx in [0.02, 0.01, 0.005, 0.0025] {
                rows.push(dam_break(builtin_scene(scene)?, dx)?);
            }
        }
        let fv = radial_reference(&[0.3]);
        for dx in [0.02, 0.01, 0.005] {
            rows.push(radial_dam_break(
                builtin_scene(BENCH_SCENE)?,
                dx,
                &fv,
                reference_dir,
            )?);
        }
        Ok(rows)
    })
}

/// The table as Markdown.
pub fn validation_markdown(rows: &[CaseResult], threads: usize) -> String {
    let mut md = format!(
        "| case | dx (m) | fluid particles | steps | error | measure | other figures | wall time ({threads} threads) |\n|---|---|---|---|---|---|---|---|\n"
    );
    for r in rows {
        let extra: Vec<String> = r
            .figures
            .iter()
            .map(|f| format!("{} {:.4} {}", f.name, f.value, f.unit))
            .collect();
        let error = if r.error_measure.starts_with("relative") || r.error_measure.starts_with('|') {
            format!("{:.3} %", r.error * 100.0)
        } else {
            format!("{:.2e}", r.error)
        };
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {:.2} s |\n",
            r.case,
            r.particle_spacing,
            r.fluid_particles,
            r.steps,
            error,
            r.error_measure,
            extra.join("; "),
            r.wall_seconds
        ));
    }
    md
}
