//! The `swesph` command line.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use bevy_ecs::world::World;
use clap::{Args, Parser, Subcommand};
use swesph::plan_view::{View, frame_image};
use swesph::replay::{frame_csv, gauges_csv, lines_csv, write_new};
use swesph::run::{RunOptions, run_scene};
use swesph::{DEFAULT_SCENE, bench};
use swesph_engine::record::RunLog;
use swesph_engine::scene::{load_scene, parse_scene, parse_scene_layout, spawn_scene};

#[derive(Args)]
struct ReplayArgs {
    run: PathBuf,
    /// Time of the frame to export (the nearest recorded one is taken).
    #[arg(long)]
    at: Option<f64>,
    /// Write the particles of that frame: x,y,depth,vx,vy,h,mass,bed.
    #[arg(long, requires = "at")]
    csv: Option<PathBuf>,
    /// Draw that frame as a PNG: a plan view of the depth in 2-D (walls, gauges, colour
    /// bar), the water surface and bed along the channel in 1-D.
    #[arg(long, requires = "at")]
    png: Option<PathBuf>,
    /// Draw only x in [MIN, MAX] (m) in --png, --frames and --gif.
    #[arg(long, num_args = 2, value_names = ["MIN", "MAX"], allow_negative_numbers = true)]
    x_range: Option<Vec<f64>>,
    /// Draw only y in [MIN, MAX] (m; the elevation in 1-D) in --png, --frames and --gif.
    #[arg(long, num_args = 2, value_names = ["MIN", "MAX"], allow_negative_numbers = true)]
    y_range: Option<Vec<f64>>,
    /// A measured surface profile to draw over a 1-D --png: two columns, x and surface
    /// elevation, separated by a comma or spaces.
    #[arg(long, requires = "png")]
    measured: Option<PathBuf>,
    /// Multiplies both columns of --measured (for non-dimensional data: the depth d).
    #[arg(long, default_value_t = 1.0, requires = "measured")]
    measured_scale: f64,
    /// Write the gauge series: t, depth at each gauge, then <gauge>_vx,<gauge>_vy.
    #[arg(long)]
    gauges: Option<PathBuf>,
    /// Write the line gauges, one row per point and time: t,line,x,y,depth,surface,vx,vy.
    #[arg(long)]
    lines: Option<PathBuf>,
    /// Draw the gauge depths against time as a PNG, a panel per gauge.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Draw the wet/dry edge's bed elevation on each run-up line against time as a PNG,
    /// from the runup_lines.csv beside the log.
    #[arg(long)]
    runup: Option<PathBuf>,
    /// Draw every recorded frame as a picture (as --png does) into DIR/frame_NNNN.png,
    /// all on the same axes and depth scale.
    #[arg(long, value_name = "DIR")]
    frames: Option<PathBuf>,
    /// Animate every recorded frame into one looping GIF, on the axes of --frames.
    #[arg(long)]
    gif: Option<PathBuf>,
    /// Playback speed of --gif: simulated seconds shown per second.
    #[arg(long, default_value_t = 1.0, requires = "gif")]
    speed: f64,
    /// Replace existing output files.
    #[arg(long)]
    force: bool,
}

#[derive(Args)]
struct CompareArgs {
    run: PathBuf,
    /// Measured depths: tab-separated, gauge names on line 1, units on line 2, then
    /// rows of t and one depth per gauge (0 = no reading yet); with --columns, rows
    /// only.
    measured: PathBuf,
    /// The measured file has no header lines: these are its gauges, in column order
    /// after the time (e.g. --columns g5,g7,g9).
    #[arg(long, value_delimiter = ',')]
    columns: Option<Vec<String>>,
    /// Multiplies every measured value (0.01 for centimetres).
    #[arg(long, default_value_t = 1.0)]
    scale: f64,
    /// Score the water-level anomaly (depth minus the gauge's depth at t = 0) against a
    /// measured water level, as tide gauges over still water record it.
    #[arg(long)]
    anomaly: bool,
    /// Score only readings from this time (s).
    #[arg(long, requires = "to")]
    from: Option<f64>,
    /// Score only readings up to this time (s).
    #[arg(long, requires = "from")]
    to: Option<f64>,
    /// Rise above its initial depth that marks the wave's arrival at a simulated gauge
    /// (m).
    #[arg(long, default_value_t = 0.005)]
    rise: f64,
    /// Draw simulated against measured depth, every gauge on one figure.
    #[arg(long)]
    png: Option<PathBuf>,
    /// Write the scores as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Replace existing output files.
    #[arg(long)]
    force: bool,
}

/// Depth-averaged (shallow-water) SPH: dam breaks, floods, tsunami inundation.
/// With no command, runs the built-in default scene (Ritter's dam break).
#[derive(Parser)]
#[command(name = "swesph", version)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene: writes DIR/run.mcap and DIR/summary.json.
    Run {
        scene: PathBuf,
        /// Output folder [default: runs/<scene name>/].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override the particle spacing (m); the scene's region and bed spacings keep
        /// their ratio to it.
        #[arg(long)]
        dx: Option<f64>,
        /// Override the end time (s).
        #[arg(long)]
        until: Option<f64>,
        /// Worker threads [default: one per core].
        #[arg(long)]
        threads: Option<usize>,
        /// Replace an existing run in the output folder.
        #[arg(long)]
        force: bool,
    },
    /// Continue a recorded run from its last keyframe: writes DIR/run.mcap and
    /// DIR/summary.json [default DIR: the run's folder with -resumed].
    Resume {
        run: PathBuf,
        /// The new end time (s) [default: the scene's].
        #[arg(long)]
        until: Option<f64>,
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long)]
        threads: Option<usize>,
        /// Replace an existing run in the output folder.
        #[arg(long)]
        force: bool,
    },
    /// Validate a scene and print its particle counts.
    Check { scene: PathBuf },
    /// Export a recorded run as CSV, or its gauges as a figure.
    Replay(ReplayArgs),
    /// What a run log holds: channels, message counts, time range, scene, program.
    Info { run: PathBuf },
    /// Score a run's point gauges against measured depth series (E10: A_s, P_s), with
    /// the arrival and peak errors; optionally plot every gauge into one PNG.
    Compare(CompareArgs),
    /// Time the step on the radial dam break, or tabulate error against wall time for
    /// every validation case (--validation).
    Bench {
        /// Fluid particles (about) of the radial dam break.
        #[arg(long, default_value_t = 40_000)]
        particles: usize,
        /// Time this scene instead of the radial dam break (`--dx` refines it).
        #[arg(long)]
        scene: Option<PathBuf>,
        /// Override the scene's particle spacing (m).
        #[arg(long, requires = "scene")]
        dx: Option<f64>,
        /// Steps to time.
        #[arg(long, default_value_t = 100)]
        steps: u64,
        #[arg(long)]
        threads: Option<usize>,
        /// Run the validation cases at 3-4 resolutions instead; writes
        /// DIR/validation.md, DIR/validation.json and DIR/validation.png (error against
        /// wall time).
        #[arg(long, value_name = "DIR")]
        validation: Option<PathBuf>,
        /// Folder of the radial dam break's digitised reference profiles.
        #[arg(
            long,
            default_value = "../shared/data/cylindrical_dambreak_reference_pysph"
        )]
        reference_dir: PathBuf,
        /// Folder of the solitary wave's laboratory profiles (NTHMP BP4).
        #[arg(
            long,
            default_value = "../shared/data/solitary_wave_simple_beach_bp1_bp4"
        )]
        beach_dir: PathBuf,
        /// Replace existing tables.
        #[arg(long)]
        force: bool,
    },
}

fn command_line() -> String {
    std::env::args().collect::<Vec<_>>().join(" ")
}

fn run(scene_path: &Path, out: Option<PathBuf>, mut options: RunOptions) -> Result<()> {
    let (scene, text) = load_scene(scene_path)?;
    options.out = out.unwrap_or_else(|| Path::new("runs").join(&scene.name));
    options.stop = Some(swesph::run::stop_on_ctrl_c()?);
    let folder = scene_path.parent().unwrap_or(Path::new(""));
    options.scene_folder = std::fs::canonicalize(folder).unwrap_or(folder.to_path_buf());
    let summary = run_scene(scene, &text, &options)?;
    print_summary(&options.out, &summary);
    Ok(())
}

fn resume(
    log: &Path,
    out: Option<PathBuf>,
    until: Option<f64>,
    threads: Option<usize>,
    force: bool,
) -> Result<()> {
    let out = out.unwrap_or_else(|| {
        let folder = log.parent().unwrap_or(Path::new("."));
        let name = folder
            .file_name()
            .map_or("run".into(), |n| n.to_string_lossy());
        folder.with_file_name(format!("{name}-resumed"))
    });
    let options = RunOptions {
        out: out.clone(),
        until,
        threads,
        force,
        progress: true,
        command_line: command_line(),
        stop: Some(swesph::run::stop_on_ctrl_c()?),
        ..Default::default()
    };
    let summary = swesph::run::resume(log, &options)?;
    print_summary(&out, &summary);
    Ok(())
}

fn print_summary(out: &Path, s: &swesph::run::Summary) {
    println!(
        "{}: {} fluid particles, {} steps to t = {} s in {:.2} s ({:.3e} particle-steps/s); mass {} -> {} kg",
        s.scene,
        s.fluid_particles,
        s.steps,
        s.simulated_time,
        s.wall_seconds,
        s.particle_steps_per_second,
        s.mass_initial,
        s.mass_final
    );
    if let Some(b) = &s.mass_budget {
        println!(
            "open boundaries: {} kg in ({} particles), {} kg out ({} particles); unaccounted {:.3e} kg",
            b.inflow, b.particles_in, b.outflow, b.particles_out, b.imbalance
        );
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
    let extras: Vec<String> = ["max_depth.asc", "runup_lines.csv"]
        .iter()
        .map(|name| out.join(name))
        .filter(|path| path.exists())
        .map(|path| path.display().to_string())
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
fn run_default() -> Result<()> {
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
    println!("running the built-in scene {path} (Ritter's dam break)");
    let options = RunOptions {
        out: out.clone(),
        progress: true,
        command_line: command_line(),
        stop: Some(swesph::run::stop_on_ctrl_c()?),
        ..Default::default()
    };
    let summary = run_scene(scene, text, &options)?;
    print_summary(&out, &summary);
    println!(
        "next: swesph replay {}/run.mcap --at 6 --csv final.csv",
        out.display()
    );
    Ok(())
}

fn check(path: &Path) -> Result<()> {
    let (scene, _) = load_scene(path)?;
    let mut world = World::new();
    let report = spawn_scene(&mut world, &scene);
    swesph::run::require_fluid(&report, &scene.name)?;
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
    if !scene.open_boundaries.is_empty() {
        println!(
            "open boundaries: {}, each with a buffer {} m deep behind it",
            scene.open_boundaries.len(),
            swesph_engine::scene::buffer_layers(scene.numerics.h_over_dx) as f64
                * scene.numerics.particle_spacing
        );
    }
    Ok(())
}

fn replay(args: &ReplayArgs) -> Result<()> {
    let log = RunLog::read(&args.run)?;
    if let (Some(t), Some(path)) = (args.at, &args.csv) {
        let frame = log.frame_nearest(t);
        write_new(path, frame_csv(frame), args.force)?;
        println!(
            "wrote {} ({} particles at t = {} s)",
            path.display(),
            frame.x.len(),
            frame.time
        );
    }
    let scene = (log.metadata.get("scene"))
        .and_then(|m| m.get("text"))
        .and_then(|text| parse_scene_layout(text, "the log's scene").ok());
    let range = |r: &Option<Vec<f64>>, flag: &str| -> Result<Option<(f64, f64)>> {
        match r.as_deref() {
            Some(&[a, b]) if a.is_finite() && b.is_finite() && a < b => Ok(Some((a, b))),
            Some(r) => bail!("{flag} needs MIN < MAX, got {r:?}"),
            None => Ok(None),
        }
    };
    let (x_range, y_range) = (
        range(&args.x_range, "--x-range")?,
        range(&args.y_range, "--y-range")?,
    );
    let measured: Vec<(f64, f64)> = match &args.measured {
        Some(path) => (swesph::validation::read_profile(path)?.into_iter())
            .map(|(x, z)| (x * args.measured_scale, z * args.measured_scale))
            .collect(),
        None => Vec::new(),
    };
    if let (Some(t), Some(path)) = (args.at, &args.png) {
        let frame = log.frame_nearest(t);
        let view =
            (View::of([frame], scene.as_ref(), x_range).including(&measured)).with_y_range(y_range);
        let picture = frame_image(frame, scene.as_ref(), &view, &measured)?;
        write_new(path, picture.png()?, args.force)?;
        println!("wrote {} (t = {} s)", path.display(), frame.time);
    }
    let view = View::of(&log.frames, scene.as_ref(), x_range).with_y_range(y_range);
    let image = |frame| frame_image(frame, scene.as_ref(), &view, &[]);
    if let Some(dir) = &args.frames {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create", dir.display()))?;
        let bar = indicatif::ProgressBar::new(log.frames.len() as u64);
        for (i, frame) in log.frames.iter().enumerate() {
            let path = dir.join(format!("frame_{i:04}.png"));
            write_new(&path, image(frame)?.png()?, args.force)?;
            bar.inc(1);
        }
        bar.finish_and_clear();
        println!("wrote {} frames to {}", log.frames.len(), dir.display());
    }
    if let Some(path) = &args.gif {
        if !(args.speed.is_finite() && args.speed > 0.0) {
            bail!("--speed must be a positive number, not {}", args.speed);
        }
        let times: Vec<f64> = log.frames.iter().map(|f| f.time).collect();
        let delays = swesph::replay::frame_delays(&times, args.speed);
        let bar = indicatif::ProgressBar::new(log.frames.len() as u64);
        let animation = swesph::plot::gif(log.frames.iter().zip(delays).map(|(frame, delay)| {
            bar.inc(1);
            Ok((image(frame)?, delay))
        }))?;
        bar.finish_and_clear();
        write_new(path, animation, args.force)?;
        println!(
            "wrote {} ({} frames at {}x real time)",
            path.display(),
            log.frames.len(),
            args.speed
        );
    }
    if let Some(path) = &args.gauges {
        write_new(path, gauges_csv(&log), args.force)?;
        println!(
            "wrote {} ({} gauges, {} samples)",
            path.display(),
            log.gauge_names.len(),
            log.gauges.len()
        );
    }
    if let Some(path) = &args.runup {
        let csv_path = (args.run.parent())
            .unwrap_or(Path::new("."))
            .join("runup_lines.csv");
        let csv = std::fs::read_to_string(&csv_path).with_context(|| {
            format!(
                "{}: cannot read (the scene needs outputs.runup_lines)",
                csv_path.display()
            )
        })?;
        let png = swesph::replay::runup_png(&csv, &csv_path.display().to_string())?;
        write_new(path, png, args.force)?;
        println!("wrote {}", path.display());
    }
    if let Some(path) = &args.plot {
        write_new(path, swesph::replay::gauges_png(&log)?, args.force)?;
        println!(
            "wrote {} ({} gauges)",
            path.display(),
            log.gauge_names.len()
        );
    }
    if let Some(path) = &args.lines {
        write_new(path, lines_csv(&log), args.force)?;
        println!(
            "wrote {} ({} lines, {} samples)",
            path.display(),
            log.line_names.len(),
            log.lines.len()
        );
    }
    Ok(())
}

/// The scene `swesph bench` times: a scene file, refined to dx, or the radial dam break.
fn bench_scene_of(
    path: Option<&Path>,
    dx: Option<f64>,
    particles: usize,
) -> Result<swesph_engine::scene::Scene> {
    match path {
        Some(path) => swesph::run::apply_overrides(load_scene(path)?.0, dx, None),
        None => bench::radial_scene(particles),
    }
}

fn compare(args: &CompareArgs) -> Result<()> {
    if !(args.rise.is_finite() && args.rise > 0.0) {
        anyhow::bail!("--rise must be a positive depth (m), got {}", args.rise);
    }
    if !(args.scale.is_finite() && args.scale != 0.0) {
        anyhow::bail!("--scale must be a non-zero number, got {}", args.scale);
    }
    let window = args.from.zip(args.to);
    if let Some((from, to)) = window
        && !(from.is_finite() && to.is_finite() && from < to)
    {
        anyhow::bail!("--from must come before --to, got {from} and {to}");
    }
    let scoring = swesph::compare::Scoring {
        rise: args.rise,
        anomaly: args.anomaly,
        window,
    };
    let log = RunLog::read(&args.run)?;
    let measured = match &args.columns {
        Some(names) => swesph::compare::Measured::read_columns(&args.measured, names)?,
        None => swesph::compare::Measured::read(&args.measured)?,
    }
    .scaled(args.scale);
    let scores = swesph::compare::score(&log, &measured, &scoring)?;
    print!("{}", swesph::compare::table(&scores));
    if let Some(path) = &args.json {
        write_new(
            path,
            serde_json::to_string_pretty(&scores)? + "\n",
            args.force,
        )?;
        println!("wrote {}", path.display());
    }
    if let Some(path) = &args.png {
        write_new(
            path,
            swesph::compare::plot(&log, &measured, &scores, &scoring)?,
            args.force,
        )?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

fn validation_table(
    dir: &Path,
    data: &bench::ValidationData,
    threads: Option<usize>,
    force: bool,
) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))?;
    let (md_path, json_path, png_path) = (
        dir.join("validation.md"),
        dir.join("validation.json"),
        dir.join("validation.png"),
    );
    for path in [&md_path, &json_path, &png_path] {
        if path.exists() && !force {
            anyhow::bail!("{}: exists; pass --force to replace it", path.display());
        }
    }
    let rows = bench::validation_table(data, threads)?;
    let used = threads.unwrap_or_else(rayon::current_num_threads);
    let md = bench::validation_markdown(&rows, used);
    print!("{md}");
    write_new(&md_path, &md, force)?;
    write_new(
        &json_path,
        &(serde_json::to_string_pretty(&rows)? + "\n"),
        force,
    )?;
    write_new(&png_path, bench::validation_plot(&rows, used)?, force)?;
    println!(
        "wrote {}, {} and {}",
        md_path.display(),
        json_path.display(),
        png_path.display()
    );
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => run_default(),
        Some(Command::Run {
            scene,
            out,
            dx,
            until,
            threads,
            force,
        }) => run(
            &scene,
            out,
            RunOptions {
                dx,
                until,
                threads,
                force,
                progress: true,
                command_line: command_line(),
                ..Default::default()
            },
        ),
        Some(Command::Resume {
            run,
            until,
            out,
            threads,
            force,
        }) => resume(&run, out, until, threads, force),
        Some(Command::Check { scene }) => check(&scene),
        Some(Command::Replay(args)) => replay(&args),
        Some(Command::Info { run }) => {
            swesph::info::LogInfo::read(&run).map(|info| print!("{info}"))
        }
        Some(Command::Compare(args)) => compare(&args),
        Some(Command::Bench {
            validation: Some(dir),
            reference_dir,
            beach_dir,
            threads,
            force,
            ..
        }) => validation_table(
            &dir,
            &bench::ValidationData {
                radial: &reference_dir,
                beach: &beach_dir,
            },
            threads,
            force,
        ),
        Some(Command::Bench {
            particles,
            scene,
            dx,
            steps,
            threads,
            ..
        }) => bench_scene_of(scene.as_deref(), dx, particles)
            .and_then(|s| bench::bench_scene(s, steps, threads))
            .and_then(|r| {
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
            println!("{}", serde_json::to_string(&r).context("result serialises")?);
            Ok(())
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.is::<swesph::run::Interrupted>() => {
            eprintln!("{e:#}");
            ExitCode::from(130)
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
