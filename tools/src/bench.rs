//! `swesph bench`: particle-steps per second of the radial dam break at a chosen size,
//! and the validation table of error against wall time.

use std::path::Path;
use std::time::Instant;

use anyhow::Result;
use bevy_ecs::prelude::*;
use bevy_ecs::system::RunSystemOnce;
use glam::DVec2;
use serde::Serialize;
use swesph_engine::components::{FluidColumn, Position, SmoothingLength};
use swesph_engine::grid::NeighbourGrid;
use swesph_engine::kernel::SUPPORT;
use swesph_engine::resources::StepStats;
use swesph_engine::scene::parse_scene;
use swesph_engine::timing::{STAGES, StageTimes, install_stage_timers};
use swesph_systems::neighbours::refresh_neighbour_lists;

use crate::plot::{Panel, Series, distinct_colour, log_log_panels};
use crate::run::{create_recorder, write_due_outputs};
use crate::simulation::Simulation;
use crate::validation::{
    CaseResult, beach_profiles, builtin_scene, dam_break, lake_at_rest, normal_flow, piston,
    radial_dam_break, radial_reference, solitary_beach, thacker,
};
use crate::{
    BENCH_SCENE, DEFAULT_SCENE, LAKE_EMERGED, LAKE_IMMERSED, NORMAL_FLOW, PISTON, SOLITARY_BEACH,
    SOLITARY_BEACH_BREAKING, THACKER_1D, THACKER_1D_MILD, THACKER_2D, WET_DAM_BREAK,
    in_worker_pool,
};
use swesph_engine::scene::{BedModel, Scene};

#[derive(Debug, Clone, Serialize)]
pub struct BenchResult {
    /// The processor and its logical cores ([`machine`]).
    pub machine: String,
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
/// after), and times them, stage by stage, the writing as the stage "recording".
pub fn bench_scene(scene: Scene, steps: u64, threads: Option<usize>) -> Result<BenchResult> {
    in_worker_pool(threads, || {
        let mut sim = Simulation::new(scene);
        install_stage_timers(&mut sim.world);
        let log = TemporaryLog::new();
        let text = ron::ser::to_string_pretty(&sim.scene, ron::ser::PrettyConfig::default())?;
        let mut recorder = create_recorder(&log.0, &sim, &text, Path::new("."), "swesph bench")?;
        let builds_before = sim.world.resource::<NeighbourGrid>().builds;
        let stats_before = *sim.world.resource::<StepStats>();
        let mut recording = 0.0;
        let started = Instant::now();
        let mut taken = 0;
        loop {
            let due = sim.due_outputs();
            let writing = Instant::now();
            write_due_outputs(&mut recorder, &mut sim, due)?;
            recording += writing.elapsed().as_secs_f64();
            if taken == steps || sim.finished() {
                break;
            }
            sim.step().map_err(anyhow::Error::msg)?;
            taken += 1;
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
        Ok(BenchResult {
            machine: machine(),
            scene: sim.scene.name.clone(),
            particle_spacing: sim.scene.numerics.particle_spacing,
            fluid_particles: n,
            steps,
            threads: rayon::current_num_threads(),
            wall_seconds,
            particle_steps_per_second: n as f64 * steps as f64 / wall_seconds,
            stage_seconds: (STAGES.iter())
                .zip(sim.world.resource::<StageTimes>().seconds)
                .map(|(name, s)| (name.to_string(), s))
                .chain([("recording".to_string(), recording)])
                .collect(),
            list_builds,
            forced_builds: stats.forced_rebuilds - stats_before.forced_rebuilds,
            pairs_per_particle: pairs as f64 / n.max(1) as f64,
            neighbours_per_particle: neighbours as f64 / n.max(1) as f64,
            // At least two solves a step; forced rebuilds repeat one.
            newton_iterations_mean: iterations as f64 / (2 * steps * n.max(1) as u64) as f64,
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
fn machine() -> String {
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

/// Where the validation cases' measured and reference data are.
pub struct ValidationData<'a> {
    /// The radial dam break's digitised profiles.
    pub radial: &'a Path,
    /// The solitary wave's laboratory profiles (NTHMP BP4).
    pub beach: &'a Path,
}

/// Every validation case at 2-4 resolutions: error and wall time.
pub fn validation_table(data: &ValidationData, threads: Option<usize>) -> Result<Vec<CaseResult>> {
    in_worker_pool(threads, || {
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
                data.radial,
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
        // Lab run-up near H/d = 0.0185 and 0.3 (BP4_Lab_runup.txt; tests/solitary_wave.rs).
        let profiles = beach_profiles(data.beach, "0_0185", &[30, 40, 50, 60, 70])?;
        for dx in [0.04, 0.02, 0.01] {
            rows.push(solitary_beach(
                builtin_scene(SOLITARY_BEACH)?,
                dx,
                19.85,
                0.0758,
                &profiles,
            )?);
        }
        let profiles = beach_profiles(data.beach, "0_3", &[15, 20, 25, 30])?;
        for dx in [0.02, 0.01] {
            rows.push(solitary_beach(
                builtin_scene(SOLITARY_BEACH_BREAKING)?,
                dx,
                19.85,
                0.545,
                &profiles,
            )?);
        }
        Ok(rows)
    })?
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

/// Error against wall time, a line per case through its resolutions: relative errors on
/// one panel, absolute ones (lakes at rest: speeds and surface deviations) on another.
pub fn validation_plot(rows: &[CaseResult], threads: usize) -> Result<Vec<u8>> {
    let mut cases: Vec<(&str, bool)> = Vec::new();
    for r in rows {
        if !cases.contains(&(r.case.as_str(), r.error_measure.relative)) {
            cases.push((r.case.as_str(), r.error_measure.relative));
        }
    }
    let panel = |relative: bool, title: String| Panel {
        title,
        series: (cases.iter().filter(|c| c.1 == relative).enumerate())
            .map(|(k, &(case, _))| Series {
                label: case.to_string(),
                colour: distinct_colour(k),
                points: (rows.iter())
                    .filter(|r| r.case == case && r.error != 0.0)
                    .map(|r| {
                        (
                            r.wall_seconds,
                            r.error.abs() * if relative { 100.0 } else { 1.0 },
                        )
                    })
                    .collect(),
            })
            .collect(),
    };
    let panels = [
        panel(
            true,
            format!("relative error (%) against wall time, {threads} threads"),
        ),
        panel(
            false,
            format!("absolute error against wall time, {threads} threads"),
        ),
    ];
    log_log_panels(&panels, ("wall time (s)", "error"))?.png()
}

/// The table as Markdown.
pub fn validation_markdown(rows: &[CaseResult], threads: usize) -> String {
    let mut md = format!(
        "| case | dx (m) | fluid particles | steps | error | measure | other figures | wall time ({threads} threads) | particle-steps/s |\n|---|---|---|---|---|---|---|---|---|\n"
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
            "| {} | {} | {} | {} | {} | {} | {} | {:.2} s | {:.2e} |\n",
            r.case,
            r.particle_spacing,
            r.fluid_particles,
            r.steps,
            error,
            r.error_measure.name.replace('|', "\\|"),
            extra.join("; ").replace('|', "\\|"),
            r.wall_seconds,
            r.particle_steps_per_second
        ));
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::validation::Measure;

    fn row(case: &str, relative: bool, wall_seconds: f64, error: f64) -> CaseResult {
        CaseResult {
            case: case.into(),
            particle_spacing: 0.01,
            fluid_particles: 100,
            steps: 10,
            wall_seconds,
            particle_steps_per_second: 1000.0 / wall_seconds,
            error,
            error_measure: Measure {
                name: "test",
                relative,
            },
            mass_change: 0.0,
            figures: Vec::new(),
        }
    }

    #[test]
    fn the_validation_table_gives_each_case_its_particle_steps_per_second() {
        let md = validation_markdown(&[row("a", true, 0.5, 0.01)], 2);
        let lines: Vec<&str> = md.lines().collect();
        assert!(lines[0].ends_with("| wall time (2 threads) | particle-steps/s |"));
        // 100 particles x 10 steps in 0.5 s.
        assert_eq!(
            lines[2],
            "| a | 0.01 | 100 | 10 | 1.000 % | test |  | 0.50 s | 2.00e3 |"
        );
    }

    #[test]
    fn the_validation_plot_draws_every_case_with_an_error() {
        let rows = [
            row("a", true, 0.1, 0.01),
            row("a", true, 1.0, 0.002),
            row("lake", false, 0.5, 1e-3),
            // A zero error has no place on log axes; it is left out, not drawn at 0.
            row("lake", false, 2.0, 0.0),
        ];
        // Pixels of strong colour: the series' lines, dots and legend swatches (axes,
        // grid and text are grey or black).
        let coloured = |rows: &[CaseResult]| {
            let png = validation_plot(rows, 2).unwrap();
            let mut reader = png::Decoder::new(std::io::Cursor::new(png))
                .read_info()
                .unwrap();
            let mut rgb = vec![0; reader.output_buffer_size().unwrap()];
            reader.next_frame(&mut rgb).unwrap();
            (rgb.chunks(3))
                .filter(|p| p.iter().max().unwrap() - p.iter().min().unwrap() > 60)
                .count()
        };
        let drawn = coloured(&rows);
        let blank = coloured(&[]);
        assert!(
            drawn > 1_000 && blank < 50,
            "{drawn} coloured pixels, {blank} blank"
        );
    }
}
