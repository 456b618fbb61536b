//! `swesph run`, `resume`, `check` and the default run: the library's run driver
//! (`swesph::run`) with a progress bar, Ctrl-C and a printed summary.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::Result;
use bevy_ecs::world::World;
use swesph::engine::scene::{load_scene_with, parse_scene, spawn_scene};
use swesph::run::{
    Interrupted, LogWriteFailed, RunOptions, Summary, apply_overrides, check_capacity, describe,
    resume_on_ranks, run_scene, run_scene_on_ranks, stop_on_signals,
};
use swesph::scenes::DEFAULT_SCENE;

use crate::command_line;
use crate::ranks::{Launched, launched};

/// Runs `go` under `options` with a Ctrl-C that stops the run cleanly and, where `shown`
/// (one process, or rank 0 of several), its progress (a bar, or lines in a batch log)
/// and then the summary.
fn attended(
    mut options: RunOptions,
    shown: bool,
    go: impl FnOnce(&RunOptions) -> Result<Option<Summary>>,
) -> Result<()> {
    options.stop = Some(stop_on_signals()?);
    if !shown {
        return go(&options).map(|_| ());
    }
    let (progress, bar) = crate::progress::shown();
    options.progress = Some(progress);
    let above = bar.clone();
    options.warn = Some(Arc::new(move |w| {
        above.suspend(|| eprintln!("warning: {w}"))
    }));
    let summary = go(&options);
    bar.finish_and_clear();
    let resume = format!(
        "continue it with: swesph resume {}",
        options.out.join("run.mcap").display()
    );
    match summary {
        Ok(summary) => {
            summary.iter().for_each(|s| print_summary(&options.out, s));
            Ok(())
        }
        Err(e) if e.is::<Interrupted>() => Err(Interrupted(format!("{e}; {resume}")).into()),
        Err(e) if e.is::<LogWriteFailed>() => Err(LogWriteFailed(format!(
            "{e}; once there is room, {resume} (from its last keyframe)"
        ))
        .into()),
        Err(e) => Err(e),
    }
}

/// Whether this process shows the run: it runs alone, or is rank 0.
fn shows(ranks: Option<&Launched>) -> bool {
    ranks.is_none_or(|r| r.transport.rank() == 0)
}

/// `swesph run SCENE`: into `out`, by default `runs/<scene name>/`; on the ranks of
/// `mpirun -np N`, split among them (E15).
pub fn run(
    scene_path: &Path,
    sets: &[String],
    out: Option<PathBuf>,
    mut options: RunOptions,
) -> Result<()> {
    let (scene, text) = load_scene_with(scene_path, sets)?;
    (options.source_terms.check(&scene, scene_path)).map_err(anyhow::Error::msg)?;
    options.out = out.unwrap_or_else(|| Path::new("runs").join(&scene.name));
    let sized = apply_overrides(scene.clone(), options.dx, options.until)?;
    let ranks = launched()?;
    let shown = shows(ranks.as_ref());
    let estimate = check_capacity(&sized, &options.out, options.no_size_check)?;
    if shown {
        println!("{}: {}", sized.name, describe(&estimate));
    }
    let folder = scene_path.parent().unwrap_or(Path::new(""));
    options.scene_folder = std::fs::canonicalize(folder).unwrap_or(folder.to_path_buf());
    attended(options, shown, |options| match &ranks {
        None => run_scene(scene, &text, options).map(Some),
        Some(r) => run_scene_on_ranks(scene, &text, options, r.transport.clone()),
    })
}

/// `swesph resume RUN`: into `out`, by default the run's folder with `-resumed`.
pub fn resume(log: &Path, out: Option<PathBuf>, mut options: RunOptions) -> Result<()> {
    options.out = out.unwrap_or_else(|| {
        let folder = log.parent().unwrap_or(Path::new("."));
        let name = folder
            .file_name()
            .map_or("run".into(), |n| n.to_string_lossy());
        folder.with_file_name(format!("{name}-resumed"))
    });
    let ranks = launched()?;
    attended(options, shows(ranks.as_ref()), |options| match &ranks {
        None => swesph::run::resume(log, options).map(Some),
        Some(r) => resume_on_ranks(log, options, r.transport.clone()),
    })
}

fn print_summary(out: &Path, s: &Summary) {
    let unit = volume_unit(s.dimension);
    let from = match s.resumed_from {
        Some(k) => format!(" from t = {} s (step {})", k.time, k.step),
        None => String::new(),
    };
    println!(
        "{}: {} fluid particles, {} steps{from} to t = {} s in {:.2} s ({:.3e} particle-steps/s); water {:.6} -> {:.6} {unit}",
        s.scene,
        s.fluid_particles,
        s.steps,
        s.simulated_time,
        s.wall_seconds,
        s.particle_steps_per_second,
        s.volume_initial,
        s.volume_final
    );
    if let Some(acted) = swesph::safeguards::describe(&s.safeguards) {
        println!("safeguards: {acted}");
    }
    for line in swesph::safeguards::notable(&s.safeguards, s.fluid_particles) {
        println!("warning: {line}");
    }
    if let Some(b) = &s.mass_budget {
        println!(
            "open boundaries: {:.6} {unit} in ({} particles), {:.6} {unit} out ({} particles); unaccounted {:.3e} kg",
            b.volume_in, b.particles_in, b.volume_out, b.particles_out, b.imbalance
        );
        for (i, r) in b.boundaries.iter().enumerate() {
            let asked = match r.asked {
                Some(a) if a != 0.0 => format!(
                    ", against {a:.6} {unit} asked ({:+.2} %)",
                    100.0 * (r.delivered / a - 1.0)
                ),
                Some(a) => format!(", against {a} {unit} asked"),
                None => String::new(),
            };
            println!(
                "  open_boundaries[{i}]: delivered {:.6} {unit}{asked}",
                r.delivered
            );
        }
    }
    for r in &s.runup {
        match r.reached {
            Some(p) => println!(
                "maximum run-up in {}: bed elevation {:.4} m at ({:.4}, {:.4}) m, t = {:.3} s",
                r.zone, p.elevation, p.x, p.y, p.time
            ),
            None => println!("maximum run-up in {}: no water reached it", r.zone),
        }
    }
    for r in &s.reach {
        match r.reached {
            Some(e) => println!(
                "furthest reach along {}: {:.4} m from its start, at ({:.4}, {:.4}) m, bed elevation {:.4} m, t = {:.3} s",
                r.line, e.distance, e.x, e.y, e.elevation, e.time
            ),
            None => println!("furthest reach along {}: no water reached it", r.line),
        }
    }
    for m in &s.maps {
        let greatest = m
            .greatest
            .map_or("no data".into(), |g| format!("greatest {g:.4}"));
        println!(
            "{:?} map: {} of {} cells wet, {greatest}",
            m.field, m.cells_with_data, m.cells
        );
    }
    let maps = s.maps.iter().flat_map(|m| &m.files);
    let extras: Vec<String> = (std::iter::once("runup_lines.csv").map(String::from))
        .filter(|name| out.join(name).exists())
        .chain(maps.cloned())
        .map(|name| out.join(name).display().to_string())
        .collect();
    match extras.as_slice() {
        [] => println!("wrote {0}/run.mcap and {0}/summary.json", out.display()),
        _ => println!(
            "wrote {0}/run.mcap, {0}/summary.json, {1}",
            out.display(),
            extras.join(", ")
        ),
    }
}

/// The default job: the built-in scene into the first free `runs/<name>[-k]/`.
pub fn run_default() -> Result<()> {
    let (path, text) = DEFAULT_SCENE;
    let scene = parse_scene(text, path)?;
    let base = Path::new("runs").join(&scene.name);
    let out = (0..)
        .map(|k| {
            if k == 0 {
                base.clone()
            } else {
                PathBuf::from(format!("{}-{k}", base.display()))
            }
        })
        .find(|dir| !dir.join("run.mcap").exists())
        .expect("some folder is free");
    println!(
        "swesph with no command runs the built-in scene {path} (Ritter's dam break) into {}/; `swesph --help` lists the commands",
        out.display()
    );
    let options = RunOptions {
        out: out.clone(),
        command_line: command_line(),
        ..Default::default()
    };
    attended(options, true, |options| {
        run_scene(scene, text, options).map(Some)
    })?;
    println!(
        "next: swesph replay {}/run.mcap --at 6 --csv final.csv",
        out.display()
    );
    Ok(())
}

/// `swesph check SCENE`: what the scene will cost and its particle counts, or what is
/// wrong with it.
pub fn check(path: &Path, sets: &[String], dx: Option<f64>, no_size_check: bool) -> Result<()> {
    let (scene, _) = load_scene_with(path, sets)?;
    let scene = apply_overrides(scene, dx, None)?;
    let out = Path::new("runs").join(&scene.name);
    let estimate = check_capacity(&scene, &out, no_size_check)?;
    println!("{}: {}", path.display(), describe(&estimate));
    let mut world = World::new();
    let report = spawn_scene(&mut world, &scene);
    swesph::run::require_fluid(&report, &scene.name)?;
    for w in swesph::run::warnings(&scene, &report) {
        println!("warning: {w}");
    }
    if let Err(e) = swesph::source_terms::CustomTerms::default().check(&scene, path) {
        println!("warning: {e}; swesph itself cannot run it");
    }
    println!(
        "{}: valid; {}-D, dx = {} m, {} fluid particles, {} wall particles, {} bed particles, {} gauges, end time {} s",
        path.display(),
        scene.dimension,
        scene.numerics.particle_spacing,
        report.fluid_particles,
        report.wall_particles,
        report.bed_particles,
        scene.outputs.gauges.len(),
        scene.end_time
    );
    let (unit, sum) = (volume_unit(scene.dimension), report.lattice_sum);
    println!(
        "water: the scene places {:.6} {unit} by its depths; its columns weigh {:.6} kg, rho_w times that over the lattice sum {sum:.5} (docs/method.md)",
        report.nominal_volume, report.fluid_mass
    );
    if !scene.open_boundaries.is_empty() {
        println!(
            "open boundaries: {}, each with a buffer {} m deep behind it",
            scene.open_boundaries.len(),
            swesph::engine::scene::buffer_layers(scene.numerics.h_over_dx) as f64
                * scene.numerics.particle_spacing
        );
    }
    Ok(())
}

/// Volumes are areas in 1-D.
fn volume_unit(dimension: usize) -> &'static str {
    if dimension == 1 { "m^2" } else { "m^3" }
}
