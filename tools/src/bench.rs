//! `swesph bench`: particle-steps per second of the radial dam break at a chosen size,
//! and the validation table of error against wall time.

use std::path::Path;
use std::time::Instant;

use anyhow::Result;
use serde::Serialize;
use swesph_engine::scene::parse_scene;
use swesph_engine::timing::{STAGES, StageTimes, install_stage_timers};

use crate::simulation::Simulation;
use crate::validation::{
    CaseResult, builtin_scene, dam_break, lake_at_rest, normal_flow, piston, radial_dam_break,
    radial_reference, thacker,
};
use crate::{
    BENCH_SCENE, DEFAULT_SCENE, LAKE_EMERGED, LAKE_IMMERSED, NORMAL_FLOW, PISTON, THACKER_1D,
    THACKER_1D_MILD, THACKER_2D, WET_DAM_BREAK, thread_pool,
};
use swesph_engine::scene::{BedModel, Scene};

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

/// The radial dam break at about `particles` particles.
pub fn radial_scene(particles: usize) -> Result<Scene> {
    let mut scene = parse_scene(BENCH_SCENE.1, BENCH_SCENE.0)?;
    let radius = 0.5;
    scene.numerics.particle_spacing = radius * (std::f64::consts::PI / particles as f64).sqrt();
    Ok(scene)
}

/// Runs `steps` steps of `scene` after its set-up, writing nothing, and times them,
/// stage by stage.
pub fn bench_scene(mut scene: Scene, steps: u64, threads: Option<usize>) -> Result<BenchResult> {
    scene.outputs.gauges.clear();
    scene.outputs.lines.clear();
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
        for lake in [LAKE_IMMERSED, LAKE_EMERGED] {
            for dx in [0.05, 0.025, 0.0125] {
                rows.push(lake_at_rest(builtin_scene(lake)?, dx)?);
            }
        }
        for model in [BedModel::Classical, BedModel::FollowingBed] {
            for dx in [0.02, 0.01, 0.005, 0.0025] {
                rows.push(thacker(
                    with_model(builtin_scene(THACKER_1D)?, model),
                    dx,
                    3,
                )?);
            }
            for dx in [0.1, 0.05] {
                rows.push(thacker(
                    with_model(builtin_scene(THACKER_1D_MILD)?, model),
                    dx,
                    3,
                )?);
            }
        }
        for dx in [0.04, 0.03, 0.02] {
            rows.push(thacker(builtin_scene(THACKER_2D)?, dx, 1)?);
        }
        for dx in [0.1, 0.05, 0.02] {
            rows.push(normal_flow(builtin_scene(NORMAL_FLOW)?, dx)?);
        }
        for dx in [0.04, 0.02, 0.01] {
            rows.push(piston(builtin_scene(PISTON)?, dx)?);
        }
        Ok(rows)
    })
}

/// Four significant figures, in scientific notation below 0.01.
fn number(x: f64) -> String {
    if x != 0.0 && x.abs() < 0.01 {
        format!("{x:.3e}")
    } else {
        format!("{x:.4}")
    }
}

/// `scene` under bed model `model`, named for it.
fn with_model(mut scene: Scene, model: BedModel) -> Scene {
    if model != scene.bed.model {
        scene.name = format!("{}-{model:?}", scene.name);
        scene.bed.model = model;
    }
    scene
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
            .map(|f| {
                format!("{} {} {}", f.name, number(f.value), f.unit)
                    .trim_end()
                    .to_string()
            })
            .collect();
        let error = if r.error_measure.relative {
            format!("{:.3} %", r.error * 100.0)
        } else {
            number(r.error)
        };
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {:.2} s |\n",
            r.case,
            r.particle_spacing,
            r.fluid_particles,
            r.steps,
            error,
            r.error_measure.name.replace('|', "\\|"),
            extra.join("; ").replace('|', "\\|"),
            r.wall_seconds
        ));
    }
    md
}
