//! swesph: the command line and the run driver, on top of `swesph-engine` (the frame)
//! and `swesph-systems` (the physics).

pub mod analytic;
pub mod bench;
pub mod compare;
pub mod foxglove;
pub mod info;
pub mod inundation;
pub mod metrics;
pub mod plan_view;
pub mod plot;
pub mod replay;
pub mod run;
pub mod simulation;
pub mod validation;

use anyhow::Context;
use swesph_engine::parallel::BusyWorkers;

/// A scene of `scenes/`, built into the program.
macro_rules! builtin {
    ($file:literal) => {
        (
            concat!("scenes/", $file),
            include_str!(concat!("../../scenes/", $file)),
        )
    };
}

/// The scene that `swesph` runs when called with no arguments.
pub const DEFAULT_SCENE: (&str, &str) = builtin!("dam_break_dry_1d.ron");

/// Stoker's dam break, for the validation table.
pub const WET_DAM_BREAK: (&str, &str) = builtin!("dam_break_wet_1d.ron");

/// The scene that `swesph bench` scales, and the radial case of the validation table.
pub const BENCH_SCENE: (&str, &str) = builtin!("radial_dam_break.ron");

/// The bed cases of the validation table.
pub const LAKE_IMMERSED: (&str, &str) = builtin!("lake_at_rest_immersed_bump.ron");
pub const LAKE_EMERGED: (&str, &str) = builtin!("lake_at_rest_emerged_bump.ron");
pub const THACKER_1D: (&str, &str) = builtin!("thacker_1d.ron");
pub const THACKER_1D_MILD: (&str, &str) = builtin!("thacker_1d_mild.ron");
pub const THACKER_2D: (&str, &str) = builtin!("thacker_2d.ron");
pub const NORMAL_FLOW: (&str, &str) = builtin!("normal_flow_slope.ron");

/// The moving-wall case of the validation table.
pub const PISTON: (&str, &str) = builtin!("piston_bore_1d.ron");

/// The solitary wave on a plane beach (NTHMP BP4), non-breaking and breaking.
pub const SOLITARY_BEACH: (&str, &str) = builtin!("solitary_wave_beach.ron");
pub const SOLITARY_BEACH_BREAKING: (&str, &str) = builtin!("solitary_wave_beach_breaking.ron");

/// A worker pool of `threads` threads (default one per core): every parallel loop of a
/// run executes inside it.
fn thread_pool(threads: Option<usize>) -> anyhow::Result<rayon::ThreadPool> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        builder = builder.num_threads(n);
    }
    Ok(builder.build()?)
}

/// Runs `f` in a worker pool of `threads` threads (default one per core), with the other
/// workers kept polling for work while it runs ([`BusyWorkers`]).
pub fn in_worker_pool<R: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> R + Send,
) -> anyhow::Result<R> {
    let pool = thread_pool(threads).context("cannot start the worker threads")?;
    Ok(pool.install(|| {
        let _busy = BusyWorkers::start();
        f()
    }))
}
