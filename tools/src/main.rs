//! The `swesph` command line: a thin layer over the library `swesph`. Each command's
//! body is in the module of its name.

mod bench;
mod compare;
mod map_view;
mod plan_view;
mod plot;
mod progress;
mod ranks;
mod replay;
mod run;
mod validation_docs;
mod validation_table;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use swesph::run::RunOptions;

use crate::compare::CompareArgs;
use crate::map_view::MapArgs;
use crate::replay::ReplayArgs;

/// Depth-averaged (shallow-water) SPH: dam breaks, floods, tsunami inundation.
/// With no command, runs the built-in default scene (Ritter's dam break).
#[derive(Parser)]
#[command(name = "swesph", version)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

/// The help of `--set`, which run, check and bench take.
const SET_HELP: &str = "Set a scene field, as PATH=VALUE in RON (numerics.cfl=0.15, \
    bed.manning=Uniform(0.02), fluid[0].depth=0.2); repeatable";

/// The help of `--checkpoint-every`, which run and resume take.
const CHECKPOINT_HELP: &str = "Wall-clock seconds between keyframes, so that a run killed \
    outright resumes losing at most that much [default: the scene's \
    outputs.checkpoint_every, else 300]";

/// The help of `--no-size-check`, which run, resume and check take.
const SIZE_HELP: &str = "Go on where the estimate says the run needs more memory (or, \
    for its log, more disk) than there is";

/// `--threads`: 1 to 8 per core.
fn threads(text: &str) -> Result<usize, String> {
    let n = text.parse::<usize>().map_err(|e| e.to_string())?;
    swesph::engine::parallel::check_threads(n)
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene: writes DIR/run.mcap and DIR/summary.json.
    Run {
        scene: PathBuf,
        /// Output folder [default: runs/NAME/, NAME the scene's name].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override the particle spacing (m); the scene's region and bed spacings keep
        /// their ratio to it.
        #[arg(long)]
        dx: Option<f64>,
        /// Override the end time (s).
        #[arg(long)]
        until: Option<f64>,
        #[arg(long = "set", value_name = "PATH=VALUE", help = SET_HELP)]
        sets: Vec<String>,
        /// Worker threads [default: one per core].
        #[arg(long, value_parser = threads)]
        threads: Option<usize>,
        /// Replace an existing run in the output folder.
        #[arg(long)]
        force: bool,
        #[arg(long, value_name = "SECONDS", help = CHECKPOINT_HELP)]
        checkpoint_every: Option<f64>,
        #[arg(long, help = SIZE_HELP)]
        no_size_check: bool,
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
        #[arg(long, value_parser = threads)]
        threads: Option<usize>,
        /// Replace an existing run in the output folder.
        #[arg(long)]
        force: bool,
        #[arg(long, value_name = "SECONDS", help = CHECKPOINT_HELP)]
        checkpoint_every: Option<f64>,
        #[arg(long, help = SIZE_HELP)]
        no_size_check: bool,
    },
    /// Validate a scene and print its particle counts, with what it will cost (particles,
    /// memory, log size) first.
    Check {
        scene: PathBuf,
        /// Override the particle spacing (m), as `run --dx` does.
        #[arg(long)]
        dx: Option<f64>,
        #[arg(long = "set", value_name = "PATH=VALUE", help = SET_HELP)]
        sets: Vec<String>,
        #[arg(long, help = SIZE_HELP)]
        no_size_check: bool,
    },
    /// Export a recorded run as CSV, or its gauges as a figure.
    Replay(ReplayArgs),
    /// What a run log holds: channels, message counts, time range, scene, program.
    Info { run: PathBuf },
    /// Draw a raster (a flood map, a DEM; GeoTIFF or ESRI ASCII) as a PNG.
    Map(MapArgs),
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
        #[arg(long = "set", value_name = "PATH=VALUE", help = SET_HELP, requires = "scene")]
        sets: Vec<String>,

        /// Steps to time.
        #[arg(long, default_value_t = 100)]
        steps: u64,
        #[arg(long, value_parser = threads)]
        threads: Option<usize>,
        /// Run the validation cases at 3-4 resolutions instead; writes
        /// DIR/validation.md, DIR/validation.json and DIR/validation.png (error against
        /// wall time).
        #[arg(long, value_name = "DIR")]
        validation: Option<PathBuf>,
        /// Folder of the radial dam break's digitised reference profiles.
        #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/data/radial_dam_break_reference"))]
        reference_dir: PathBuf,
        /// Folder of the solitary wave's laboratory profiles (NTHMP BP4).
        #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/data/solitary_wave_beach"))]
        beach_dir: PathBuf,
        /// Replace existing tables.
        #[arg(long)]
        force: bool,
        /// With --validation: rewrite the generated validation blocks of ROOT/README.md
        /// and ROOT/docs/validation.md, and put the JSON and the plot in ROOT/docs.
        #[arg(long, value_name = "ROOT", requires = "validation")]
        docs: Option<PathBuf>,
    },
}

/// The command line as typed, recorded in the log.
pub fn command_line() -> String {
    std::env::args().collect::<Vec<_>>().join(" ")
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => run::run_default(),
        Some(Command::Run {
            scene,
            out,
            dx,
            until,
            sets,
            threads,
            force,
            checkpoint_every,
            no_size_check,
        }) => run::run(
            &scene,
            &sets,
            out,
            RunOptions {
                dx,
                until,
                threads,
                force,
                checkpoint_every,
                no_size_check,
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
            checkpoint_every,
            no_size_check,
        }) => run::resume(
            &run,
            out,
            RunOptions {
                until,
                threads,
                force,
                checkpoint_every,
                no_size_check,
                command_line: command_line(),
                ..Default::default()
            },
        ),
        Some(Command::Check {
            scene,
            dx,
            sets,
            no_size_check,
        }) => run::check(&scene, &sets, dx, no_size_check),
        Some(Command::Replay(args)) => replay::replay(&args),
        Some(Command::Info { run }) => {
            swesph::info::LogInfo::read(&run).map(|info| print!("{info}"))
        }
        Some(Command::Compare(args)) => compare::compare(&args),
        Some(Command::Map(args)) => map_view::map(&args),
        Some(Command::Bench {
            validation: Some(dir),
            reference_dir,
            beach_dir,
            threads,
            force,
            docs,
            ..
        }) => validation_table::write_validation_table(
            &dir,
            &validation_table::ValidationData {
                radial: &reference_dir,
                beach: &beach_dir,
            },
            threads,
            force,
            docs.as_deref(),
        ),
        Some(Command::Bench {
            particles,
            scene,
            dx,
            sets,
            steps,
            threads,
            ..
        }) => bench::bench_scene_of(scene.as_deref(), dx, &sets, particles)
            .and_then(|s| bench::bench_scene(s, steps, threads))
            .and_then(|r| bench::print(&r)),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // Another rank stopped the run and said why.
        Err(e) if e.is::<swesph::run::StoppedElsewhere>() => ExitCode::FAILURE,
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
