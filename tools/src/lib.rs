//! swesph: the command line and the run driver, on top of `swesph-engine` (the frame)
//! and `swesph-systems` (the physics).

pub mod analytic;
pub mod bench;
pub mod metrics;
pub mod replay;
pub mod run;
pub mod simulation;
pub mod validation;

/// The scene that `swesph` runs when called with no arguments.
pub const DEFAULT_SCENE: (&str, &str) = (
    "scenes/dam_break_dry_1d.ron",
    include_str!("../../scenes/dam_break_dry_1d.ron"),
);

/// Stoker's dam break, for the validation table.
pub const WET_DAM_BREAK: (&str, &str) = (
    "scenes/dam_break_wet_1d.ron",
    include_str!("../../scenes/dam_break_wet_1d.ron"),
);

/// The scene that `swesph bench` scales, and the radial case of the validation table.
pub const BENCH_SCENE: (&str, &str) = (
    "scenes/radial_dam_break.ron",
    include_str!("../../scenes/radial_dam_break.ron"),
);

/// A worker pool of `threads` threads (default one per core): every parallel loop of a
/// run executes inside it.
pub fn thread_pool(threads: Option<usize>) -> anyhow::Result<rayon::ThreadPool> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        builder = builder.num_threads(n);
    }
    Ok(builder.build()?)
}
