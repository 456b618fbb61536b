//! The `SourceTerms` set: a system placed there only adds to the acceleration. A free
//! column (no walls) under a constant body force a_b: the SPH forces of E5 are
//! antisymmetric in each pair, so the centre of mass moves exactly as
//! x_cm(t) = x_cm(0) + a_b t^2 / 2 and the momentum is M a_b t, whatever the flow
//! inside; the predictor-corrector integrates a constant acceleration exactly.

mod common;

use bevy_ecs::prelude::*;
use glam::DVec2;
use swesph::simulation::Simulation;
use swesph_engine::components::{Acceleration, FluidColumn, Mass, Position};
use swesph_engine::schedule::{EvaluateForces, ForceStage, system_names};

const BODY_FORCE: DVec2 = DVec2::new(0.3, -0.2);

fn add_body_force(mut fluid: Query<&mut Acceleration, With<FluidColumn>>) {
    fluid.par_iter_mut().for_each(|mut a| a.0 += BODY_FORCE);
}

fn centre_of_mass(sim: &mut Simulation) -> DVec2 {
    let mut q = sim
        .world
        .query_filtered::<(&Mass, &Position), With<FluidColumn>>();
    let (m, mx) = q
        .iter(&sim.world)
        .fold((0.0, DVec2::ZERO), |(m, mx), (mi, xi)| {
            (m + mi.0, mx + mi.0 * xi.0)
        });
    mx / m
}

#[test]
fn constant_body_force_moves_the_centre_of_mass_exactly() {
    let mut scene = common::with(common::scene("radial_dam_break.ron"), Some(0.04), Some(0.2));
    scene.outputs.gauges.clear();
    let mut sim = Simulation::new(scene);
    sim.add_systems(
        EvaluateForces,
        add_body_force.in_set(ForceStage::SourceTerms),
    );
    let names = system_names(&mut sim.world, EvaluateForces);
    assert!(
        names.iter().any(|n| n.ends_with("add_body_force")),
        "{names:?}"
    );
    let x0 = centre_of_mass(&mut sim);
    while !sim.finished() {
        sim.due_outputs();
        sim.step().unwrap();
    }
    let t = sim.clock().time;
    let expected = x0 + 0.5 * BODY_FORCE * t * t;
    let moved = centre_of_mass(&mut sim);
    let (mass, momentum) = sim.totals();
    let error = (moved - expected).length() / (0.5 * BODY_FORCE.length() * t * t);
    let momentum_error =
        (momentum - mass * BODY_FORCE * t).length() / (mass * BODY_FORCE.length() * t);
    println!(
        "body force: centre of mass {moved:?} vs exact {expected:?} (relative {error:.1e}), momentum relative error {momentum_error:.1e} after {} steps",
        sim.clock().step
    );
    assert!(error < 1e-9, "centre of mass off by {error}");
    assert!(momentum_error < 1e-9, "momentum off by {momentum_error}");
}

/// A run made with a program's plugin, even one without state, resumes only with it: the
/// log records the program's plugins by name, and a resume without them is refused
/// rather than continued without the body force.
#[test]
fn a_run_with_a_plugin_resumes_only_with_it() {
    use std::sync::Arc;
    use swesph::run::{RunOptions, resume, run_scene};
    use swesph_engine::schedule::{Plugin, add_systems};
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("plugin-resume");
    let _ = std::fs::remove_dir_all(&dir);
    let force: Arc<dyn Plugin> = Arc::new(|world: &mut World| {
        add_systems(
            world,
            EvaluateForces,
            add_body_force.in_set(ForceStage::SourceTerms),
        )
    });
    let mut scene = common::with(common::scene("radial_dam_break.ron"), Some(0.04), Some(0.1));
    scene.outputs.gauges.clear();
    let options = |out: &str, plugins: Vec<Arc<dyn Plugin>>| RunOptions {
        out: dir.join(out),
        plugins,
        ..RunOptions::default()
    };
    run_scene(scene.clone(), "", &options("first", vec![force.clone()])).unwrap();
    let log = dir.join("first/run.mcap");
    let refused = resume(
        &log,
        &RunOptions {
            until: Some(0.2),
            ..options("bare", vec![])
        },
    )
    .unwrap_err()
    .to_string();
    assert!(
        refused.contains("the run was made with the plugins [")
            && refused.contains("this resume has []"),
        "{refused}"
    );
    let resumed = resume(
        &log,
        &RunOptions {
            until: Some(0.2),
            ..options("again", vec![force])
        },
    );
    assert_eq!(resumed.unwrap().simulated_time, 0.2);
}
