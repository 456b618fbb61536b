//! A run to its end: a scene (and any extra plugins) to `DIR/run.mcap`, `DIR/summary.json`
//! and the maps and tables the scene asks for, stopped cleanly by a flag (Ctrl-C,
//! SIGTERM, SIGHUP), checkpointed on the wall clock, and resumable from its keyframes.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail, ensure};
use serde::{Deserialize, Serialize};
use swesph_engine::record::{Keyframe, Recorder, RunInfo, RunLog};
use swesph_engine::resources::{MassBudget, Safeguards, SimClock};
use swesph_engine::scene::{
    DEFAULT_CHECKPOINT_EVERY, Discretisation, MapField, Scene, SpawnReport,
};
use swesph_engine::schedule::Plugin;

mod capacity;
mod part;

pub use capacity::{available_disk, available_memory, check_capacity, describe};

use crate::distributed::{Transport, first_error};
use crate::inundation::Inundation;
use crate::open_boundaries::OpenBoundaries;
use crate::refinement::Refinements;
use crate::simulation::{Due, Simulation};
use crate::source_terms::CustomTerms;
use part::Part;

/// How far a run has come, told after each step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunProgress {
    /// Simulated time now (s).
    pub time: f64,
    /// Where this run started: 0, or a resumed run's keyframe (s).
    pub start: f64,
    /// Where it ends (s).
    pub end: f64,
    /// Steps taken since it started.
    pub steps: u64,
    /// The fluid columns of each of those steps, summed.
    pub particle_steps: u64,
}

impl RunProgress {
    /// The share of the simulated time done, 0 to 1.
    pub fn done(&self) -> f64 {
        let span = self.end - self.start;
        if span > 0.0 {
            ((self.time - self.start) / span).clamp(0.0, 1.0)
        } else {
            1.0
        }
    }
}

/// Told how far the run has come after each step.
pub type Progress = Arc<dyn Fn(&RunProgress) + Send + Sync>;

/// Told a warning about the scene, one line.
pub type Warn = Arc<dyn Fn(&str) + Send + Sync>;

/// How a run is made.
#[derive(Clone, Default)]
pub struct RunOptions {
    /// The output folder.
    pub out: PathBuf,
    /// Overrides the scene's particle spacing.
    pub dx: Option<f64>,
    /// Overrides the scene's end time.
    pub until: Option<f64>,
    /// Worker threads; default one per core.
    pub threads: Option<usize>,
    /// Replace an existing run in `out`.
    pub force: bool,
    /// Told how far the run has come after each step (a progress bar, a log line).
    pub progress: Option<Progress>,
    /// Plugins of the program's own, installed after the scene's; a resumed run needs
    /// the same ones to continue the same way.
    pub plugins: Vec<Arc<dyn Plugin>>,
    /// Source terms of the program's own, for a scene's `Custom` entries to name; a
    /// resumed run needs them again.
    pub source_terms: CustomTerms,
    /// The command line, recorded in the log.
    pub command_line: String,
    /// Once set (by Ctrl-C, SIGTERM or SIGHUP), the run stops after the step in hand and
    /// closes its log.
    pub stop: Option<Arc<AtomicBool>>,
    /// Overrides the scene's `outputs.checkpoint_every`: wall-clock seconds between
    /// keyframes.
    pub checkpoint_every: Option<f64>,
    /// The folder the scene's rasters are read from, recorded for `resume`.
    pub scene_folder: PathBuf,
    /// Continue from this keyframe of an earlier run of the same scene.
    pub start: Option<Arc<Keyframe>>,
    /// Run even where the estimate says the run needs more memory or disk than there is.
    pub no_size_check: bool,
    /// Told each of the scene's [`warnings`] before the first step.
    pub warn: Option<Warn>,
}

/// The scene a log records, as run (overrides applied), its rasters read from the
/// original scene's folder.
pub struct RecordedScene {
    /// The scene as run.
    pub scene: Scene,
    /// The scene's text as written.
    pub text: String,
    /// The folder its paths are relative to.
    pub folder: PathBuf,
}

impl RecordedScene {
    /// The scene of `recorded`, read from `log`.
    pub fn of(recorded: &RunLog, log: &Path) -> Result<Self> {
        let scene_meta = recorded.metadata.get("scene");
        let field = |key: &str| scene_meta.and_then(|m| m.get(key)).cloned();
        let (Some(text), Some(as_run)) = (field("text"), field("as_run")) else {
            bail!("{}: does not record the scene as run", log.display());
        };
        let folder = PathBuf::from(field("folder").unwrap_or_default());
        let file = folder.join("scene.ron").display().to_string();
        let scene = swesph_engine::scene::parse_scene(&as_run, &file)
            .with_context(|| format!("{}: the recorded scene", log.display()))?;
        Ok(Self {
            scene,
            text,
            folder,
        })
    }
}

/// Continues the run recorded in `log` from its last keyframe, as `options` say (`until`
/// the new end time); the continuation is a run of its own in `options.out`.
pub fn resume(log: &Path, options: &RunOptions) -> Result<Summary> {
    let (scene, text, options) = resumed(log, options)?;
    run_scene(scene, &text, &options)
}

/// Continues the run recorded in `log` as [`resume`] does, on the ranks of `transport`
/// (E15), whatever number of ranks made it: rank 0 returns the summary.
pub fn resume_on_ranks(
    log: &Path,
    options: &RunOptions,
    transport: Arc<dyn Transport>,
) -> Result<Option<Summary>> {
    let (scene, text, options) = resumed(log, options)?;
    run_scene_on_ranks(scene, &text, &options, transport)
}

/// The scene recorded in `log`, its text, and `options` to continue it from its last
/// keyframe.
fn resumed(log: &Path, options: &RunOptions) -> Result<(Scene, String, RunOptions)> {
    let recorded = RunLog::read(log)?;
    let keyframe = (recorded.keyframes.last())
        .with_context(|| format!("{}: holds no keyframe to resume from", log.display()))?
        .clone();
    let RecordedScene {
        scene,
        text,
        folder,
    } = RecordedScene::of(&recorded, log)?;
    (options.source_terms.plugins_for(&scene))
        .map_err(|e| anyhow::anyhow!("{}: the scene's {e}", log.display()))?;
    // A plugin's systems change the run, with state of their own or not: resume only
    // with the ones the run was made with.
    let made_with: Vec<String> = (recorded.metadata.get("program"))
        .and_then(|m| m.get("plugins"))
        .map_or(Ok(Vec::new()), |names| serde_json::from_str(names))
        .with_context(|| format!("{}: the recorded plugins", log.display()))?;
    let given: Vec<String> = options.plugins.iter().map(|p| p.name()).collect();
    if made_with != given {
        bail!(
            "{}: the run was made with the plugins {made_with:?}, this resume has {given:?}; resume it from the program that made it, with the same plugins",
            log.display()
        );
    }
    if options.until.is_some_and(|t| t <= keyframe.time) {
        bail!(
            "--until must be later than the keyframe at t = {} s",
            keyframe.time
        );
    }
    let options = RunOptions {
        dx: None,
        scene_folder: folder,
        start: Some(Arc::new(keyframe)),
        ..options.clone()
    };
    Ok((scene, text, options))
}

/// How a run ended.
enum Ending {
    Completed,
    Unstable(String),
    Interrupted(String),
}

/// The error of a run stopped by its `stop` flag: its log and summary are complete up to
/// the time it names.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct Interrupted(pub String);

/// A flag that Ctrl-C (SIGINT), SIGTERM (sent by `timeout`, batch schedulers and
/// container stops) and SIGHUP set; a second signal ends the process at once (exit code
/// 130).
pub fn stop_on_signals() -> Result<Arc<AtomicBool>> {
    let flag = Arc::new(AtomicBool::new(false));
    let set = Arc::clone(&flag);
    ctrlc::set_handler(move || {
        if set.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
    })
    .context("cannot catch Ctrl-C, SIGTERM and SIGHUP")?;
    Ok(flag)
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// The scene's name.
    pub scene: String,
    /// 1 or 2.
    pub dimension: usize,
    /// dx (m).
    pub particle_spacing: f64,
    /// Fluid columns at the start of this run (of a resumed run: at its keyframe).
    pub fluid_particles: usize,
    /// Fluid columns at the end.
    pub fluid_particles_final: usize,
    /// Wall particles at the start.
    pub wall_particles: usize,
    /// Steps this run made (a resumed run: since its keyframe).
    pub steps: u64,
    /// Of a resumed run, the keyframe it continued from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resumed_from: Option<ResumedFrom>,
    /// Time reached (s).
    pub simulated_time: f64,
    /// The scene's end time (s).
    pub end_time: f64,
    /// Wall time of the run (s).
    pub wall_seconds: f64,
    /// Of that, the time spent writing the log's frames, diagnostics, gauges and
    /// keyframes (on ranks: with gathering them to rank 0) (s).
    #[serde(default)]
    pub recording_seconds: f64,
    /// Of the wall time too, the time the run-up zones and lines and the flood maps spent
    /// taking in the state after the steps (on ranks: with gathering it to rank 0) (s).
    #[serde(default)]
    pub observing_seconds: f64,
    /// The fluid columns of each step, summed over this run's steps.
    #[serde(default)]
    pub particle_steps: u64,
    /// The same over the run's wall time.
    pub particle_steps_per_second: f64,
    /// The columns' mass at the start (kg): 1/lattice_sum of rho_w times the water they
    /// stand for (docs/method.md, "The initial lattice and its masses").
    pub mass_initial: f64,
    /// The columns' mass at the end (kg).
    pub mass_final: f64,
    /// The kernel sum of the initial lattice, S, that the masses were divided by.
    pub lattice_sum: f64,
    /// The water the scene places by its own depths (m^3; m^2 in 1-D; a resumed run:
    /// the scene's, not the keyframe's).
    pub volume_nominal: f64,
    /// The water the columns stand for at the start by the depths they read,
    /// mass_initial S / rho_w (m^3; m^2 in 1-D): the volume every report gives.
    pub volume_initial: f64,
    /// The same at the end.
    pub volume_final: f64,
    /// Total momentum at the end (kg m/s).
    pub momentum_final: [f64; 2],
    /// Worker threads (of each rank).
    pub threads: usize,
    /// Ranks the run was split among (E15).
    #[serde(default = "one_rank")]
    pub ranks: usize,
    /// "completed", or the instability message.
    pub status: String,
    /// The maximum run-up of each of the scene's run-up zones (over this run's steps).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub runup: Vec<crate::inundation::Runup>,
    /// The furthest reach along each run-up line (over this run's steps).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub reach: Vec<crate::inundation::Reach>,
    /// The flood maps written (over this run's steps).
    #[serde(default)]
    pub maps: Vec<crate::maps::MapReport>,
    /// Every safeguard that changed the physics where it acted, with how often and on
    /// how many columns (over this run's steps).
    pub safeguards: Safeguards,
    /// What the scene may get wrong though valid, one line each.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
    /// What adaptive resolution did, when the scene has it (E14).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refinement: Option<RefinementReport>,
    /// The water through the open boundaries, when the scene has any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_budget: Option<MassBudgetReport>,
}

/// The splits and merges of a run with adaptive resolution (E14): all run long (a resumed run: with
/// those before its keyframe), and the number of columns at each frame of this run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RefinementReport {
    /// Columns split.
    pub splits: u64,
    /// Daughters they made.
    pub daughters: u64,
    /// Pairs merged into one column.
    pub merges: u64,
    /// (t (s), columns) at each frame.
    pub columns: Vec<(f64, usize)>,
}

/// Runs written before runs on ranks ran in one process.
fn one_rank() -> usize {
    1
}

/// Where a resumed run started: its keyframe's time and step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ResumedFrom {
    /// Simulated time (s).
    pub time: f64,
    /// The step count of the run it continues.
    pub step: u64,
}

/// Fluid mass that came in and went out through the open boundaries over the run (a
/// resumed run: since it resumed) (kg), the water it stands for (m^3; m^2 in 1-D), and
/// what is left unaccounted: mass_final - (mass_initial + inflow - outflow).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MassBudgetReport {
    /// Mass in (kg).
    pub inflow: f64,
    /// Mass out (kg).
    pub outflow: f64,
    /// Water in, by depth (inflow S / rho_w).
    pub volume_in: f64,
    /// Water out, by depth.
    pub volume_out: f64,
    /// Columns in.
    pub particles_in: u64,
    /// Columns out.
    pub particles_out: u64,
    /// mass_final - (mass_initial + inflow - outflow) (kg).
    pub imbalance: f64,
    /// Each open boundary's share, in the scene's order.
    pub boundaries: Vec<BoundaryReport>,
}

/// The water one open boundary let in and out, by depth (m^3; m^2 in 1-D), and what a
/// discharge asked over the same time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BoundaryReport {
    /// In.
    pub volume_in: f64,
    /// Out.
    pub volume_out: f64,
    /// volume_in - volume_out.
    pub delivered: f64,
    /// The integral of its discharge over the times it imposes one; absent for a level,
    /// an outflow or a non-reflecting boundary.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub asked: Option<f64>,
}

impl MassBudgetReport {
    /// The budget of `sim` since `start`, over which the fluid went from `initial` to
    /// `now` kg and the boundaries' discharges asked `asked`.
    fn of(
        sim: &Simulation,
        start: &MassBudget,
        (initial, now): (f64, f64),
        asked: &[Option<f64>],
    ) -> Self {
        let end = sim.world.resource::<MassBudget>();
        let volume = |m: f64| sim.water_volume(m);
        let (inflow, outflow) = (end.created - start.created, end.removed - start.removed);
        let buffers = (sim.world.get_resource::<OpenBoundaries>()).map_or(&[][..], |b| &b.buffers);
        let boundaries = (buffers.iter().zip(asked))
            .map(|(b, &asked)| BoundaryReport {
                volume_in: volume(b.inflow),
                volume_out: volume(b.outflow),
                delivered: volume(b.inflow - b.outflow),
                asked,
            })
            .collect();
        Self {
            inflow,
            outflow,
            volume_in: volume(inflow),
            volume_out: volume(outflow),
            particles_in: end.particles_created - start.particles_created,
            particles_out: end.particles_removed - start.particles_removed,
            imbalance: now - (initial + inflow - outflow),
            boundaries,
        }
    }
}

/// Applies the command-line overrides and checks the result again.
pub fn apply_overrides(mut scene: Scene, dx: Option<f64>, until: Option<f64>) -> Result<Scene> {
    if let Some(dx) = dx {
        // The whole model is refined: region, bed and target spacings keep their ratio
        // to dx.
        let ratio = dx / scene.numerics.particle_spacing;
        scene.numerics.particle_spacing = dx;
        let zones = (scene.resolution.iter_mut()).flat_map(|r| r.zones.iter_mut());
        let spacings = (scene.fluid.iter_mut().filter_map(|r| r.spacing.as_mut()))
            .chain(scene.bed.spacing.as_mut())
            .chain(zones.map(|z| &mut z.spacing));
        for spacing in spacings {
            *spacing *= ratio;
        }
    }
    if let Some(t) = until {
        scene.end_time = t;
    }
    scene
        .validate()
        .map_err(|(field, message)| anyhow::anyhow!("override: {field}: {message}"))?;
    Ok(scene)
}

/// Each fluid region that placed no water, and why.
fn empty_regions(spawned: &SpawnReport) -> impl Iterator<Item = String> + '_ {
    (spawned.regions.iter().enumerate())
        .filter_map(|(i, r)| r.why_empty().map(|why| format!("fluid[{i}] {why}")))
}

/// A scene must put some water in the world; the error says what became of each
/// region.
pub fn require_fluid(spawned: &SpawnReport, scene: &str) -> Result<()> {
    if spawned.fluid_particles == 0 {
        let why: Vec<String> = empty_regions(spawned).collect();
        bail!("scene {scene}: no fluid particle: {}", why.join("; "));
    }
    Ok(())
}

/// What the scene may get wrong though valid ([`Scene::warnings`]), and the fluid
/// regions that placed no water, one line each.
pub fn warnings(scene: &Scene, spawned: &SpawnReport) -> Vec<String> {
    let mut lines = scene.warnings();
    lines.extend(empty_regions(spawned));
    lines
}

/// The files a run writes into its folder: those it always writes, the run-up lines and
/// every flood map it might.
fn run_files() -> impl Iterator<Item = String> {
    let maps = (MapField::ALL.iter())
        .flat_map(|f| ["tif", "asc", "prj"].map(|ext| format!("{}.{ext}", f.file_stem())));
    ["run.mcap", "summary.json", "runup_lines.csv"]
        .map(String::from)
        .into_iter()
        .chain(maps)
}

/// Refuses an output folder that holds a run, unless `force`.
fn refuse_existing_run(out: &Path, force: bool) -> Result<()> {
    for name in run_files() {
        let path = out.join(name);
        if path.exists() && !force {
            bail!(
                "{}: a run already exists there; pass --force to replace it or --out to write elsewhere",
                path.display()
            );
        }
    }
    Ok(())
}

/// The output folder, held by one run at a time: a second run into it is refused while
/// the first writes there (an advisory lock on the folder itself, released when the
/// process ends however it ends). A folder the run created stays only if it wrote there.
struct OutputLock {
    folder: PathBuf,
    created: bool,
    _held: std::fs::File,
}

impl OutputLock {
    fn take(out: &Path) -> Result<Self> {
        let created = !out.exists();
        std::fs::create_dir_all(out)
            .with_context(|| format!("{}: cannot create", out.display()))?;
        let lock = Self {
            folder: out.to_path_buf(),
            created,
            _held: std::fs::File::open(out)
                .with_context(|| format!("{}: cannot open", out.display()))?,
        };
        match lock._held.try_lock() {
            Ok(()) => Ok(lock),
            Err(std::fs::TryLockError::WouldBlock) => bail!(
                "{}: another run is writing there; wait for it to end or pass --out to write elsewhere",
                out.display()
            ),
            Err(std::fs::TryLockError::Error(e)) => {
                Err(e).with_context(|| format!("{}: cannot lock", out.display()))
            }
        }
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        if self.created {
            // Only an empty folder goes: a run refused before it wrote anything.
            let _ = std::fs::remove_dir(&self.folder);
        }
    }
}

/// Removes the run being replaced (`--force`) from the output folder.
fn prepare_out_dir(out: &Path) -> Result<()> {
    for name in run_files() {
        let path = out.join(name);
        if path.exists() {
            std::fs::remove_file(&path)
                .with_context(|| format!("{}: cannot replace", path.display()))?;
        }
    }
    Ok(())
}

/// Runs `scene` (whose source text is `scene_text`) under `options`. An unstable run
/// keeps its log, closed properly, and its summary, and returns the instability as the
/// error.
pub fn run_scene(scene: Scene, scene_text: &str, options: &RunOptions) -> Result<Summary> {
    let summary = run_among(scene, scene_text, options, None)?;
    Ok(summary.expect("one process writes the summary"))
}

/// Runs `scene` as [`run_scene`] does, on the ranks of `transport` (E15): every rank
/// calls it at once, and rank 0 writes the log and the summary, one process's byte for
/// byte, and returns the summary; the others return none. Where one rank cannot go on,
/// all stop: the others with [`StoppedElsewhere`].
pub fn run_scene_on_ranks(
    scene: Scene,
    scene_text: &str,
    options: &RunOptions,
    transport: Arc<dyn Transport>,
) -> Result<Option<Summary>> {
    run_among(scene, scene_text, options, Some(transport))
}

/// The error of a rank whose run another rank stopped, which says why.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct StoppedElsewhere(pub String);

/// `result`, where it holds on every rank; else the error of the lowest rank where it
/// does not, which rank 0 returns as its own and the others as [`StoppedElsewhere`].
/// Every rank calls it at once.
fn agreed<T>(transport: Option<&Arc<dyn Transport>>, result: Result<T>) -> Result<T> {
    let Some(t) = transport else {
        return result;
    };
    let mine = result.as_ref().err().map(|e| format!("{e:#}"));
    match (first_error(t.as_ref(), mine.as_deref()), t.rank()) {
        (None, _) => result,
        (Some(_), 0) if result.is_err() => result,
        (Some(first), 0) => Err(anyhow::Error::msg(first)),
        (Some(first), _) => Err(StoppedElsewhere(first).into()),
    }
}

/// The scene with the options' overrides, and the options, checked; on `ranks`, the
/// scene's support there too.
fn checked(scene: Scene, options: &RunOptions, ranks: bool) -> Result<Scene> {
    let scene = apply_overrides(scene, options.dx, options.until)?;
    let terms = (options.source_terms.plugins_for(&scene))
        .map_err(|e| anyhow::anyhow!("scene {}: {e}", scene.name))?;
    if let Some(every) = options.checkpoint_every {
        ensure!(
            every.is_finite() && every > 0.0,
            "--checkpoint-every must be a positive number of seconds, got {every}"
        );
    }
    if let Some(n) = options.threads {
        swesph_engine::parallel::check_threads(n).map_err(anyhow::Error::msg)?;
    }
    if ranks {
        // Rank 0's whole run would keep such a plugin's state as it was built (E15).
        if let Some(p) = (options.plugins.iter().chain(&terms)).find(|p| p.state().is_some()) {
            bail!(
                "the program's plugin {} keeps state of its own, which does not run on several ranks yet; run it on one",
                p.name()
            );
        }
    }
    Ok(scene)
}

/// A run in this process or on the ranks of `transport`.
fn run_among(
    scene: Scene,
    scene_text: &str,
    options: &RunOptions,
    transport: Option<Arc<dyn Transport>>,
) -> Result<Option<Summary>> {
    // The process that writes the run takes its folder; the others learn whether it could.
    let writes = transport.as_ref().is_none_or(|t| t.rank() == 0);
    let checked = checked(scene, options, transport.is_some()).and_then(|scene| {
        let lock = writes
            .then(|| {
                check_capacity(&scene, &options.out, options.no_size_check)?;
                let lock = OutputLock::take(&options.out)?;
                refuse_existing_run(&options.out, options.force)?;
                Ok::<_, anyhow::Error>(lock)
            })
            .transpose()?;
        Ok((scene, lock))
    });
    let (scene, _lock) = agreed(transport.as_ref(), checked)?;
    swesph_engine::parallel::in_worker_pool(options.threads, || {
        run_in_pool(scene, scene_text, options, transport)
    })
    .context("cannot start the worker threads")?
}

/// A run log for `sim` at `path`, which must not exist yet: the scene as written
/// (`scene_text`) and as run, where its rasters are read from, and the command line.
pub fn create_recorder(
    path: &Path,
    sim: &Simulation,
    scene_text: &str,
    scene_folder: &Path,
    command_line: &str,
) -> Result<Recorder> {
    let scene_as_run = ron::ser::to_string_pretty(&sim.scene, ron::ser::PrettyConfig::default())
        .context("the scene serialises")?;
    let outputs = &sim.scene.outputs;
    let gauge_names: Vec<String> = outputs.gauges.iter().map(|g| g.name.clone()).collect();
    let line_names: Vec<String> = outputs.lines.iter().map(|l| l.name.clone()).collect();
    let plugins = serde_json::to_string(&sim.program_plugins()).context("names serialise")?;
    Ok(Recorder::create(
        path,
        &RunInfo {
            scene_text,
            scene_as_run: &scene_as_run,
            scene_folder: &scene_folder.display().to_string(),
            program_version: concat!("swesph ", env!("CARGO_PKG_VERSION")),
            program_plugins: &plugins,
            command_line,
            gauge_names: &gauge_names,
            line_names: &line_names,
            frames: sim.cloud_layout(),
        },
    )?)
}

/// Writes the outputs that are due: a frame with its diagnostics, the point and line
/// gauges, a keyframe (holding the run's maxima so far, where given).
pub fn write_due_outputs(
    recorder: &mut Recorder,
    sim: &mut Simulation,
    due: Due,
    inundation: Option<&Inundation>,
) -> Result<()> {
    if due.frame {
        write_frame(recorder, sim)?;
        recorder.write_diagnostics(sim.diagnostics())?;
    }
    if due.gauges {
        let (points, lines) = sim.gauge_samples();
        recorder.write_gauges(points)?;
        for line in lines {
            recorder.write_line(line)?;
        }
    }
    if due.keyframe {
        let mut keyframe = sim.keyframe();
        keyframe.inundation = inundation.map(Inundation::state);
        recorder.write_keyframe(keyframe)?;
    }
    Ok(())
}

/// A frame of the run, and for Foxglove the walls where they are.
fn write_frame(recorder: &mut Recorder, sim: &mut Simulation) -> Result<()> {
    let time = sim.clock().time;
    recorder.write_frame(sim.frame())?;
    if let Some(walls) = sim.wall_update() {
        recorder.write_walls(time, walls)?;
    }
    Ok(())
}

/// The steps of a run and what they record, to the end, an instability or a stop; the
/// error of a log that cannot be written.
struct Recording<'a> {
    /// The log, where this process writes it.
    recorder: Option<Recorder>,
    part: Part,
    inundation: Inundation,
    options: &'a RunOptions,
    checkpoint_every: Duration,
    /// The fluid columns of each step, summed.
    particle_steps: u64,
    /// The clock where the run started.
    start: SimClock,
    /// The number of columns at each frame, in a scene that splits them.
    columns: Vec<(f64, usize)>,
    /// Wall time spent writing the outputs, on ranks with gathering them (s).
    recording_seconds: f64,
    /// Wall time spent taking the state into the run-up and the maps (s).
    observing_seconds: f64,
}

impl Recording<'_> {
    fn steps(&mut self, sim: &mut Simulation) -> Result<Ending> {
        let mut last_keyframe = Instant::now();
        // A checkpoint: a keyframe the wall clock asks for (on any rank: all take it).
        let mut checkpoint = false;
        loop {
            let mut due = sim.due_outputs();
            due.keyframe |= checkpoint;
            if due.keyframe {
                last_keyframe = Instant::now();
            }
            self.write(sim, due, |recorder, view, inundation| {
                write_due_outputs(recorder, view, due, Some(inundation))
            })?;
            let columns = self.part.columns(sim);
            if due.frame && sim.world.contains_resource::<Refinements>() {
                self.columns.push((sim.clock().time, columns));
            }
            if due.gauges && !self.inundation.reach.is_empty() {
                let reach = &mut self.inundation.reach;
                if let Some(whole) = self.part.view(sim, Due::default()) {
                    whole.observe_reach(reach, true);
                }
            }
            if sim.finished() {
                return Ok(Ending::Completed);
            }
            self.particle_steps += columns as u64;
            if let Err(message) = self.part.step(sim) {
                let frame = Due {
                    frame: true,
                    ..Due::default()
                };
                self.write(sim, frame, |recorder, view, _| write_frame(recorder, view))?;
                return Ok(Ending::Unstable(message));
            }
            self.observe(sim);
            let asked = (self.options.stop.as_ref()).is_some_and(|f| f.load(Ordering::SeqCst));
            let late = last_keyframe.elapsed() >= self.checkpoint_every;
            let stop;
            [stop, checkpoint] = self.part.any(sim, [asked, late]);
            if stop {
                // A frame and a keyframe, so that the run can be resumed from here.
                let last = Due {
                    frame: true,
                    gauges: false,
                    keyframe: true,
                };
                self.write(sim, last, |recorder, view, inundation| {
                    write_due_outputs(recorder, view, last, Some(inundation))
                })?;
                let clock = sim.clock();
                return Ok(Ending::Interrupted(format!(
                    "interrupted at t = {} s (step {})",
                    clock.time, clock.step
                )));
            }
            if let Some(progress) = &self.options.progress {
                let clock = sim.clock();
                progress(&RunProgress {
                    time: clock.time,
                    start: self.start.time,
                    end: sim.end_time(),
                    steps: clock.step - self.start.step,
                    particle_steps: self.particle_steps,
                });
            }
        }
    }

    /// Takes the state now into the run's maxima, where the scene asks for any: on
    /// ranks, rank 0's of the whole run (every rank calls this at once).
    fn observe(&mut self, sim: &mut Simulation) {
        if !self.inundation.watches() {
            return;
        }
        let started = Instant::now();
        if let Some(whole) = self.part.view(sim, Due::default()) {
            self.inundation.observe(whole);
        }
        self.observing_seconds += started.elapsed().as_secs_f64();
    }

    /// Writes what `write` writes of the whole run where outputs are `due`, on ranks
    /// from rank 0's whole run; where rank 0 cannot, every rank stops.
    fn write(
        &mut self,
        sim: &mut Simulation,
        due: Due,
        write: impl FnOnce(&mut Recorder, &mut Simulation, &Inundation) -> Result<()>,
    ) -> Result<()> {
        if !(due.frame || due.gauges || due.keyframe) {
            return Ok(());
        }
        let started = Instant::now();
        let written = match (self.part.view(sim, due), self.recorder.as_mut()) {
            (Some(view), Some(recorder)) => write(recorder, view, &self.inundation),
            _ => Ok(()),
        };
        let [failed] = self.part.any(sim, [written.is_err()]);
        self.recording_seconds += started.elapsed().as_secs_f64();
        match failed {
            true if written.is_ok() => {
                Err(StoppedElsewhere("rank 0 could not write the log".into()).into())
            }
            _ => written,
        }
    }
}

/// The error of a run whose log could not be written (a full disk): the log is readable
/// up to its last complete chunk and resumes from the last keyframe there; nothing else
/// was written.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct LogWriteFailed(pub String);

/// The run itself, inside its worker pool: on ranks, this rank's part of it, the
/// summary on rank 0.
fn run_in_pool(
    scene: Scene,
    scene_text: &str,
    options: &RunOptions,
    transport: Option<Arc<dyn Transport>>,
) -> Result<Option<Summary>> {
    let started = Instant::now();
    let checkpoint_every = (options.checkpoint_every)
        .or(scene.outputs.checkpoint_every)
        .unwrap_or(DEFAULT_CHECKPOINT_EVERY);
    let build = || -> Result<Simulation> {
        let mut sim = Simulation::builder(scene.clone())
            .custom_terms(options.source_terms.clone())
            .plugins(options.plugins.iter().cloned())
            .try_build()
            .map_err(anyhow::Error::msg)?;
        require_fluid(&sim.spawned, &sim.scene.name)?;
        if let Some(k) = &options.start {
            sim.restore(k)
                .map_err(|e| anyhow::anyhow!("cannot resume: {e}"))?;
        }
        Ok(sim)
    };
    let mut sim = build()?;
    let mut inundation = Inundation::of(&sim);
    // The maxima go on from the keyframe's, which took the state there in already (one
    // written before keyframes kept them has none: they start afresh, from the state at
    // the keyframe).
    let mut seen = false;
    if let Some(saved) = options.start.as_ref().and_then(|k| k.inundation.as_ref()) {
        (inundation.restore(saved)).map_err(|e| anyhow::anyhow!("cannot resume: {e}"))?;
        seen = true;
    }
    let mut part = Part::of(&mut sim, transport.clone(), build)?;
    let warnings = warnings(&sim.scene, &sim.spawned);
    if let Some(warn) = options.warn.as_ref().filter(|_| part.writes()) {
        warnings.iter().for_each(|w| warn(w));
    }
    let start = sim.clock();
    let mcap_path = options.out.join("run.mcap");
    // The whole run as it starts, where this process writes it.
    let opened = match part.view(&mut sim, Due::default()) {
        Some(whole) => {
            let (mass_initial, _) = whole.totals();
            let budget_start = whole.world.get_resource::<MassBudget>().copied();
            // Only now, with a scene that runs, may an old run be replaced.
            let recorder = prepare_out_dir(&options.out).and_then(|()| {
                let mut recorder = create_recorder(
                    &mcap_path,
                    whole,
                    scene_text,
                    &options.scene_folder,
                    &options.command_line,
                )?;
                if let Some(bed) = whole.bed_cloud() {
                    recorder.write_bed(start.time, bed)?;
                }
                Ok(recorder)
            });
            recorder.map(|r| Some((r, mass_initial, whole.fluid_count(), budget_start)))
        }
        None => Ok(None),
    };
    let opened = agreed(transport.as_ref(), opened)?;
    let (recorder, opening) = match opened {
        Some((recorder, mass, columns, budget)) => (Some(recorder), Some((mass, columns, budget))),
        None => (None, None),
    };
    let mut recording = Recording {
        recorder,
        part,
        inundation,
        options,
        checkpoint_every: Duration::from_secs_f64(checkpoint_every),
        particle_steps: 0,
        start,
        columns: Vec::new(),
        recording_seconds: 0.0,
        observing_seconds: 0.0,
    };
    if !seen {
        recording.observe(&mut sim);
    }
    let ending = recording.steps(&mut sim);
    let Recording {
        recorder,
        mut part,
        inundation,
        particle_steps,
        columns,
        recording_seconds,
        observing_seconds,
        ..
    } = recording;
    let lost = |e: anyhow::Error, clock: SimClock| {
        LogWriteFailed(format!(
            "{e:#}; the run stopped at t = {} s (step {}), its log readable up to its last complete chunk",
            clock.time, clock.step
        ))
    };
    let ending = match ending {
        Err(e) if e.is::<StoppedElsewhere>() => return Err(e),
        ending => ending.map_err(|e| lost(e, sim.clock()))?,
    };
    let ranks = match &transport {
        Some(t) => t.ranks(),
        None => 1,
    };
    let (Some(recorder), Some((mass_initial, fluid_start, budget_start)), Some(sim)) =
        (recorder, opening, part.view(&mut sim, Due::default()))
    else {
        // A rank other than 0: rank 0 tells how the run ended.
        return match ending {
            Ending::Completed => Ok(None),
            Ending::Unstable(why) | Ending::Interrupted(why) => Err(StoppedElsewhere(why).into()),
        };
    };
    recorder.finish().map_err(|e| lost(e.into(), sim.clock()))?;
    let maps = match &inundation.maps {
        Some(maps) => maps.write(&options.out)?,
        None => Vec::new(),
    };
    if !inundation.reach.is_empty() {
        let path = options.out.join("runup_lines.csv");
        std::fs::write(&path, inundation.reach.csv())
            .with_context(|| format!("{}: cannot write", path.display()))?;
    }
    let clock = sim.clock();
    let (mass_final, momentum) = sim.totals();
    let wall_seconds = started.elapsed().as_secs_f64();
    let summary = Summary {
        scene: sim.scene.name.clone(),
        dimension: sim.scene.dimension,
        particle_spacing: sim.scene.numerics.particle_spacing,
        fluid_particles: fluid_start,
        fluid_particles_final: sim.fluid_count(),
        wall_particles: sim.spawned.wall_particles,
        steps: clock.step - start.step,
        resumed_from: options.start.as_ref().map(|_| ResumedFrom {
            time: start.time,
            step: start.step,
        }),
        simulated_time: clock.time,
        end_time: sim.scene.end_time,
        wall_seconds,
        recording_seconds,
        observing_seconds,
        particle_steps,
        particle_steps_per_second: particle_steps as f64 / wall_seconds,
        mass_initial,
        mass_final,
        lattice_sum: sim.world.resource::<Discretisation>().lattice_sum,
        volume_nominal: sim.spawned.nominal_volume,
        volume_initial: sim.water_volume(mass_initial),
        volume_final: sim.water_volume(mass_final),
        momentum_final: [momentum.x, momentum.y],
        threads: rayon::current_num_threads(),
        ranks,
        status: match &ending {
            Ending::Completed => "completed".into(),
            Ending::Unstable(why) | Ending::Interrupted(why) => why.clone(),
        },
        runup: inundation.runup.runup(),
        safeguards: *sim.world.resource::<Safeguards>(),
        warnings,
        reach: inundation.reach.reach(),
        maps,
        refinement: (sim.world.get_resource::<Refinements>()).map(|&counts| RefinementReport {
            splits: counts.splits,
            daughters: counts.daughters,
            merges: counts.merges,
            columns,
        }),
        mass_budget: budget_start.map(|budget| {
            let asked: Vec<_> = (sim.scene.open_boundaries.iter())
                .map(|b| b.asked_volume(start.time, clock.time))
                .collect();
            MassBudgetReport::of(sim, &budget, (mass_initial, mass_final), &asked)
        }),
    };
    let summary_path = options.out.join("summary.json");
    std::fs::write(
        &summary_path,
        serde_json::to_string_pretty(&summary)? + "\n",
    )
    .with_context(|| format!("{}: cannot write", summary_path.display()))?;
    let log = mcap_path.display();
    match ending {
        Ending::Completed => {}
        Ending::Unstable(why) => bail!("{why}; the log up to here is in {log}"),
        Ending::Interrupted(why) => {
            return Err(
                Interrupted(format!("{why}; the log up to here is closed in {log}")).into(),
            );
        }
    }
    Ok(Some(summary))
}

#[cfg(test)]
mod tests {
    use super::apply_overrides;
    use swesph_engine::scene::parse_scene;

    #[test]
    fn a_spacing_override_refines_regions_and_bed_alike() {
        let scene = parse_scene(
            r#"Scene(version: 1, name: "t", dimension: 1, numerics: (particle_spacing: 0.05),
                fluid: [(shape: Box(min: (0.0, 0.0), max: (1.0, 0.0)), depth: 0.1),
                        (shape: Box(min: (1.0, 0.0), max: (5.0, 0.0)), depth: 0.01, spacing: 0.2)],
                bed: (elevation: Shapes([Plane(elevation: 0.0, slope: (0.01, 0.0))]), spacing: 0.1),
                end_time: 1.0)"#,
            "t.ron",
        )
        .unwrap();
        let refined = apply_overrides(scene, Some(0.025), None).unwrap();
        assert_eq!(refined.numerics.particle_spacing, 0.025);
        assert_eq!(refined.fluid[0].spacing, None);
        assert_eq!(refined.fluid[1].spacing, Some(0.1));
        assert_eq!(refined.bed.spacing, Some(0.05));
    }
}
