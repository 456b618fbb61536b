//! A scene schedules only what it needs, in the order of the method.

mod common;

use swesph::simulation::Simulation;
use swesph_engine::schedule::{EvaluateForces, Step, system_names};

fn short(names: Vec<String>) -> Vec<String> {
    names
        .into_iter()
        .map(|n| n.rsplit("::").next().unwrap().to_string())
        .collect()
}

#[test]
fn walls_are_scheduled_only_where_a_scene_has_them() {
    let mut open = Simulation::new(common::with(
        common::scene("radial_dam_break.ron"),
        Some(0.05),
        None,
    ));
    let mut closed = Simulation::new(common::with(
        common::scene("dam_break_dry_1d.ron"),
        Some(0.05),
        None,
    ));
    let open_names = short(system_names(&mut open.world, EvaluateForces));
    let closed_names = short(system_names(&mut closed.world, EvaluateForces));
    println!("no walls: {open_names:?}\nwalls:    {closed_names:?}");
    assert_eq!(
        open_names,
        [
            "rebuild_neighbour_grid",
            "solve_density",
            "compute_momentum"
        ]
    );
    assert_eq!(
        closed_names,
        [
            "rebuild_neighbour_grid",
            "solve_density",
            "extrapolate_wall_particles",
            "compute_momentum"
        ]
    );
    let step = short(system_names(&mut closed.world, Step));
    println!("step:     {step:?}");
    assert_eq!(
        step,
        [
            "evaluate_forces",
            "choose_time_step",
            "predict_half_step",
            "evaluate_forces",
            "correct_full_step",
            "check_stability"
        ]
    );
}

#[test]
fn stage_timers_account_for_the_step_without_changing_it() {
    use swesph_engine::timing::{STAGES, StageTimes, install_stage_timers};
    let scene = common::with(common::scene("dam_break_wet_1d.ron"), Some(0.02), Some(0.5));
    let (_, plain) = common::run_to_end(scene.clone());
    let mut timed = Simulation::new(scene);
    install_stage_timers(&mut timed.world);
    let started = std::time::Instant::now();
    while !timed.finished() {
        timed.due_outputs();
        timed.step().unwrap();
    }
    let elapsed = started.elapsed().as_secs_f64();
    assert_eq!(timed.frame(), plain, "timers changed the result");
    let times = timed.world.resource::<StageTimes>().seconds;
    for (stage, s) in STAGES.iter().zip(times) {
        println!("{stage:<26} {:.3} ms", s * 1e3);
    }
    let index = |name: &str| STAGES.iter().position(|s| *s == name).unwrap();
    for stage in [
        "neighbour grid",
        "density",
        "wall extrapolation",
        "forces",
        "time step and integration",
    ] {
        assert!(times[index(stage)] > 0.0, "{stage} not timed");
    }
    assert!(times.iter().sum::<f64>() <= elapsed);
}
