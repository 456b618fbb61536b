//! Shared helpers of the validation tests: run a scene of `scenes/` to its end.

#![allow(dead_code)]

pub mod cli;
pub mod python;

use std::path::Path;

use swesph::run::apply_overrides;
use swesph::simulation::Simulation;
use swesph_engine::record::{ParticleFrame, RunLog};
use swesph_engine::scene::{Scene, load_scene};

pub fn scene(name: &str) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name);
    load_scene(&path).unwrap_or_else(|e| panic!("{e}")).0
}

/// The scene of a RON text.
pub fn parse(text: &str) -> Scene {
    swesph_engine::scene::parse_scene(text, "test.ron").unwrap_or_else(|e| panic!("{e}"))
}

/// Stoker's dam break at a depth ratio of 1e-3 (0.5 m against 0.5 mm) at equal spacing,
/// with `resolution` (a scene field, or nothing).
pub fn film(resolution: &str) -> String {
    format!(
        r#"Scene(version: 1, name: "film", dimension: 1,
        numerics: (particle_spacing: 0.02),
        fluid: [
            (shape: Box(min: (0.0, 0.0), max: (5.0, 0.0)), depth: 0.5),
            (shape: Box(min: (5.0, 0.0), max: (10.0, 0.0)), depth: 0.0005),
        ],
        walls: [Box(min: (-0.1, 0.0), max: (0.0, 0.0)), Box(min: (10.0, 0.0), max: (10.1, 0.0))],
        {resolution}
        end_time: 1.0)"#
    )
}

/// Runs `scene` to its end time (outputs skipped) and returns the final frame.
pub fn run_to_end(scene: Scene) -> (Simulation, ParticleFrame) {
    let mut sim = Simulation::new(scene);
    while !sim.finished() {
        sim.due_outputs();
        sim.step().unwrap_or_else(|e| panic!("{e}"));
    }
    let frame = sim.frame();
    (sim, frame)
}

/// `scene` with its spacing and end time overridden.
pub fn with(scene: Scene, dx: Option<f64>, until: Option<f64>) -> Scene {
    apply_overrides(scene, dx, until).unwrap()
}

/// Observed order of convergence between successive halvings of dx.
pub fn orders(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

/// Starts `swesph run` on the 2-D raster scene for far longer than it is let run, kills
/// it with SIGKILL once its log has grown past `bytes` (several 1 MB chunks), and returns
/// the log's path.
pub fn killed_run(dir: &Path, bytes: u64) -> std::path::PathBuf {
    let out = dir.join("run");
    let _ = std::fs::remove_dir_all(&out);
    let run = ["run", "scenes/dem_example.ron", "--until", "100"];
    let mut child = cli::start(&run, &out, false);
    let log = out.join("run.mcap");
    let started = std::time::Instant::now();
    while std::fs::metadata(&log).map_or(0, |m| m.len()) < bytes {
        assert!(
            started.elapsed().as_secs() < 300,
            "the run wrote too little"
        );
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    child.kill().expect("SIGKILL"); // Child::kill sends SIGKILL on Unix
    child.wait().unwrap();
    log
}

/// Every record of the logs at `a` and `b` the same bytes (frames, diagnostics, gauges,
/// keyframes); how many of each there were.
pub fn same_logs(a: &Path, b: &Path) -> [usize; 4] {
    let (a, b) = (RunLog::read(a).unwrap(), RunLog::read(b).unwrap());
    assert_eq!(a.frames.len(), b.frames.len());
    for (fa, fb) in a.frames.iter().zip(&b.frames) {
        assert!(fa.same_bytes(fb), "the frames at t = {} s differ", fa.time);
        assert_eq!(fa.step, fb.step);
    }
    assert_eq!(json(&a.diagnostics), json(&b.diagnostics));
    assert_eq!(json(&a.gauges), json(&b.gauges));
    assert_eq!(json(&a.lines), json(&b.lines));
    assert_eq!(json(&a.keyframes), json(&b.keyframes));
    [
        a.frames.len(),
        a.diagnostics.len(),
        a.gauges.len(),
        a.keyframes.len(),
    ]
}

/// JSON text of records, which keeps every bit and tells -0.0 from 0.0.
pub fn json(records: &impl serde::Serialize) -> String {
    serde_json::to_string(records).unwrap()
}

/// `go(transport)` on each of `ranks` ranks as threads of this process (E15), what each
/// returned, by rank.
pub fn on_thread_ranks<T: Send>(
    ranks: usize,
    go: impl Fn(std::sync::Arc<dyn swesph::distributed::Transport>) -> T + Sync,
) -> Vec<T> {
    std::thread::scope(|scope| {
        let handles: Vec<_> = (swesph::distributed::in_process::Threads::set(ranks).into_iter())
            .map(|rank| {
                let go = &go;
                scope.spawn(move || go(std::sync::Arc::new(rank)))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    })
}

/// A push of a test's own, which a scene names (`Custom(name: "push", params: (x, y))`):
/// a uniform acceleration from its parameters, in the set its place in the scene's list
/// gives it. `check(set)` sees that set.
pub fn push_term(
    check: impl Fn(swesph::source_terms::SceneSourceTerm) + Send + Sync + 'static,
) -> swesph::source_terms::CustomTerms {
    use bevy_ecs::prelude::*;
    use swesph_engine::components::{Acceleration, FluidColumn};

    #[derive(Resource, Clone, Copy, serde::Deserialize)]
    struct Push {
        x: f64,
        y: f64,
    }

    fn add_push(push: Res<Push>, mut fluid: Query<&mut Acceleration, With<FluidColumn>>) {
        let a = glam::DVec2::new(push.x, push.y);
        fluid.par_iter_mut().for_each(|mut acc| acc.0 += a);
    }

    let mut terms = swesph::source_terms::CustomTerms::default();
    terms.register("push", move |p: Push, set| {
        check(set);
        Ok(move |world: &mut World| {
            world.insert_resource(p);
            let evaluate = swesph_engine::schedule::EvaluateForces;
            swesph_engine::schedule::add_systems(world, evaluate, add_push.in_set(set));
        })
    });
    terms
}
