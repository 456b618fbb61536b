//! Shared helpers of the validation tests: run a scene of `scenes/` to its end.

#![allow(dead_code)]

use std::path::Path;

use swesph::run::apply_overrides;
use swesph::simulation::Simulation;
use swesph_engine::record::ParticleFrame;
use swesph_engine::scene::{Scene, load_scene};

pub fn scene(name: &str) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name);
    load_scene(&path).unwrap_or_else(|e| panic!("{e}")).0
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
