//! A scene schedules only what it needs, in the order of the method.

mod common;

use bevy_ecs::prelude::*;
use swesph::simulation::Simulation;
use swesph_engine::components::{Acceleration, FluidColumn};
use swesph_engine::schedule::{EvaluateForces, ForceStage, Step, add_systems, system_names};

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
            "refresh_neighbour_lists",
            "solve_density",
            "compute_momentum"
        ]
    );
    assert_eq!(
        closed_names,
        [
            "refresh_neighbour_lists",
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
            "extrapolate_density",
            "keep_fluid_out_of_walls",
            "evaluate_forces",
            "correct_full_step",
            "extrapolate_density",
            "keep_fluid_out_of_walls",
            "check_stability"
        ]
    );
    let open_step = short(system_names(&mut open.world, Step));
    assert!(!open_step.contains(&"keep_fluid_out_of_walls".to_string()));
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

fn bed_particles(sim: &mut Simulation) -> usize {
    use bevy_ecs::prelude::With;
    use swesph_engine::components::{BedParticle, Position};
    sim.world
        .query_filtered::<&Position, With<BedParticle>>()
        .iter(&sim.world)
        .count()
}

#[test]
fn bed_and_friction_are_scheduled_only_where_a_scene_has_them() {
    // Flat and frictionless: no bed particle, no bed or friction system.
    let mut flat = Simulation::new(common::with(
        common::scene("dam_break_dry_1d.ron"),
        Some(0.05),
        None,
    ));
    let forces = short(system_names(&mut flat.world, EvaluateForces)).join(" ");
    let step = short(system_names(&mut flat.world, Step)).join(" ");
    println!("flat bed: {forces} | {step}");
    assert_eq!(bed_particles(&mut flat), 0);
    for name in ["bed", "manning", "friction"] {
        assert!(!forces.contains(name) && !step.contains(name), "{name}");
    }
    // A slope with friction: the classical slope term and Manning's friction.
    let mut slope = Simulation::new(common::with(
        common::scene("normal_flow_slope.ron"),
        Some(0.1),
        None,
    ));
    let forces = short(system_names(&mut slope.world, EvaluateForces));
    let step = short(system_names(&mut slope.world, Step));
    println!("slope with friction: {forces:?} | {step:?}");
    assert!(bed_particles(&mut slope) > 0);
    assert_eq!(
        forces,
        [
            "refresh_neighbour_lists",
            "solve_density",
            "extrapolate_wall_particles",
            "sample_bed",
            "compute_momentum",
            "add_classical_bed_slope"
        ]
    );
    assert!(step.contains(&"apply_manning_friction".to_string()));
    // A bowl without friction, bed-following model: its slope term and no friction.
    let mut scene = common::scene("thacker_1d.ron");
    scene.bed.model = swesph_engine::scene::BedModel::FollowingBed;
    let mut bowl = Simulation::new(common::with(scene, Some(0.05), None));
    let forces = short(system_names(&mut bowl.world, EvaluateForces));
    let step = short(system_names(&mut bowl.world, Step)).join(" ");
    assert!(
        forces.contains(&"add_bed_following_slope".to_string()),
        "{forces:?}"
    );
    assert!(!forces.contains(&"add_classical_bed_slope".to_string()));
    assert!(!step.contains("friction"));
}

#[test]
fn open_boundaries_are_scheduled_only_where_a_scene_has_them() {
    let mut open = Simulation::new(common::scene("open_channel_level_2d.ron"));
    let forces = short(system_names(&mut open.world, EvaluateForces));
    let step = short(system_names(&mut open.world, Step));
    println!("open boundaries: {forces:?} | {step:?}");
    assert_eq!(
        forces,
        [
            "advance_buffers",
            "refresh_neighbour_lists",
            "solve_density",
            "extrapolate_wall_particles",
            "impose_buffer_state",
            "compute_momentum"
        ]
    );
    assert_eq!(
        step[step.len() - 2..],
        ["exchange_particles", "check_stability"]
    );
    let mut closed = Simulation::new(common::with(
        common::scene("dam_break_dry_1d.ron"),
        Some(0.05),
        None,
    ));
    let all = (short(system_names(&mut closed.world, EvaluateForces)).into_iter())
        .chain(short(system_names(&mut closed.world, Step)))
        .collect::<Vec<_>>()
        .join(" ");
    assert!(
        !all.contains("buffer") && !all.contains("exchange"),
        "{all}"
    );
}

/// Every scene's schedules, and one with gates, a moving wall and an open boundary
/// together, build with bevy's ambiguity detection set to error: systems of one set that
/// touch the same data run in an order the plugins state.
#[test]
fn every_schedule_states_the_order_of_systems_that_share_data() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut scenes: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 18, "{scenes:?}");
    let together = swesph_engine::scene::parse_scene(
        r#"Scene(version: 1, name: "together", dimension: 1, numerics: (particle_spacing: 0.05),
            fluid: [(shape: Box(min: (0.0, 0.0), max: (2.0, 0.0)), depth: 0.1)],
            walls: [Box(min: (4.0, 0.0), max: (4.2, 0.0))],
            gates: [(shape: Box(min: (2.0, 0.0), max: (2.2, 0.0)), opens_at: 0.1)],
            moving_walls: [(shape: Box(min: (3.5, 0.0), max: (3.7, 0.0)),
                            path: [(0.0, (0.0, 0.0)), (1.0, (-0.2, 0.0))])],
            open_boundaries: [(from: (0.0, 0.0), inward: (1.0, 0.0), condition: Outflow)],
            end_time: 0.2)"#,
        "together.ron",
    )
    .unwrap();
    let mut built = 0;
    for scene in scenes
        .iter()
        .map(|p| swesph_engine::scene::load_scene(p).unwrap().0)
        .chain([together])
    {
        // Simulation::new builds both schedules and panics where an order is left open.
        let mut sim = Simulation::new(scene);
        sim.due_outputs();
        sim.step().unwrap();
        built += 1;
    }
    println!("{built} scenes' schedules built with ambiguity detection as an error");

    // The detection is on: two systems writing the acceleration in one set, unordered.
    fn push(mut fluid: Query<&mut Acceleration, With<FluidColumn>>) {
        fluid.iter_mut().for_each(|mut a| a.0.x += 1.0);
    }
    fn pull(mut fluid: Query<&mut Acceleration, With<FluidColumn>>) {
        fluid.iter_mut().for_each(|mut a| a.0.x -= 1.0);
    }
    let scene = common::with(common::scene("dam_break_dry_1d.ron"), Some(0.05), None);
    let refused = std::panic::catch_unwind(|| {
        Simulation::builder(scene)
            .plugin(|world: &mut World| {
                add_systems(
                    world,
                    EvaluateForces,
                    (push, pull).in_set(ForceStage::SourceTerms),
                )
            })
            .build()
    });
    let message = refused.err().expect("an ambiguous order is refused");
    let message = message.downcast_ref::<String>().unwrap();
    assert!(
        message.contains("push") && message.contains("pull"),
        "{message}"
    );
}
