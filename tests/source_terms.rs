//! The `SourceTerms` set: a system placed there only adds to the acceleration. A free
//! column (no walls) under a constant body force a_b: the SPH forces of E5 are
//! antisymmetric in each pair, so the centre of mass moves exactly as
//! x_cm(t) = x_cm(0) + a_b t^2 / 2 and the momentum is M a_b t, whatever the flow
//! inside; the predictor-corrector integrates a constant acceleration exactly.

mod common;

use bevy_ecs::prelude::*;
use glam::DVec2;
use swesph::simulation::Simulation;
use swesph::validation::{CaseResult, inertial_circle, proudman, tilted_basin};
use swesph_engine::components::{Acceleration, FluidColumn};
use swesph_engine::scene::SourceTerm;
use swesph_engine::schedule::{EvaluateForces, ForceStage, system_names};

const BODY_FORCE: DVec2 = DVec2::new(0.3, -0.2);

fn add_body_force(mut fluid: Query<&mut Acceleration, With<FluidColumn>>) {
    fluid.par_iter_mut().for_each(|mut a| a.0 += BODY_FORCE);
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
    let x0 = sim.centre_of_mass();
    while !sim.finished() {
        sim.due_outputs();
        sim.step().unwrap();
    }
    let t = sim.clock().time;
    let expected = x0 + 0.5 * BODY_FORCE * t * t;
    let moved = sim.centre_of_mass();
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

/// A free patch given a uniform velocity u0 on a flat frictionless bed turns on the
/// inertial circle of `Coriolis(f: ...)`: the internal forces cancel in pairs, so the
/// centre of mass obeys dV/dt = -f k x V exactly, a circle of radius u0 / f and period
/// 2 pi / f, to the right of the initial velocity (f > 0). Measured over 5 periods at two
/// CFL numbers: the errors shrink at the integrator's order (E9, second).
#[test]
fn coriolis_turns_a_free_patch_on_its_inertial_circle() {
    // A rotating table's f, 0.5 1/s: the rate limit of E9 (f dt <= C / 20) sets most
    // steps.
    let scene = common::scene("inertial_circle.ron");
    let names = system_names(&mut Simulation::new(scene.clone()).world, EvaluateForces);
    assert!(
        names.iter().any(|n| n.ends_with("add_coriolis")),
        "{names:?}"
    );
    let run = |cfl: f64| {
        let mut scene = scene.clone();
        scene.numerics.cfl = cfl;
        let r = inertial_circle(scene, 0.01).unwrap();
        let period_error = r.figure("period error").unwrap() / 100.0;
        println!(
            "Coriolis, CFL {cfl}: {} steps, radius within {:.2e} of {} m, period within {period_error:.2e} over five turns",
            r.steps,
            r.error,
            r.figure("radius").unwrap()
        );
        (r.error, period_error)
    };
    let (coarse, fine) = (run(0.1), run(0.05));
    // Measured: radius 2.19e-5 and 5.5e-6, period 4.3e-6 and 1.1e-6, with f dt held to
    // C / 20 (E9; 0.005 and 0.0025 here) as the patch thins and its wave step lengthens.
    assert!(coarse.0 < 6e-5 && coarse.1 < 1.3e-5, "{coarse:?}");
    assert!(fine.0 < 1.6e-5 && fine.1 < 3.3e-6, "{fine:?}");
    let orders = ((coarse.0 / fine.0).log2(), (coarse.1 / fine.1).log2());
    println!(
        "observed orders: radius {:.2}, period {:.2}",
        orders.0, orders.1
    );
    assert!((1.7..2.3).contains(&orders.0), "{orders:?}");
    assert!((1.7..2.3).contains(&orders.1), "{orders:?}");
}

/// `LinearFriction(k: ...)` on a free patch moving at u0: the internal forces cancel in
/// pairs, so the momentum decays as M u0 exp(-k t) exactly; the integrator (E9) keeps it
/// to second order in k dt. `Damping` beyond the patch leaves it alone until it arrives.
#[test]
fn linear_drag_decays_the_momentum_exponentially() {
    let (k, u0, end) = (0.5, 0.05, 4.0f64);
    let text = format!(
        "Scene(version: 1, name: \"drag\", dimension: 2,
            numerics: (particle_spacing: 0.01),
            fluid: [(shape: Box(min: (0.0, 0.0), max: (0.2, 0.2)), depth: 0.05,
                     velocity: ({u0}, 0.0))],
            walls: [Box(min: (6.0, -1.0), max: (6.1, 1.0))], // far off: the domain
            source_terms: [LinearFriction(k: {k}), Damping(from: (5.0, 0.0), to: (6.0, 0.0), rate: 1.0)],
            end_time: {end})"
    );
    let scene = swesph_engine::scene::parse_scene(&text, "drag").unwrap();
    // Without the wall the zone would start outside the domain: refused, saying so.
    let alone = text.replace("walls: [Box(min: (6.0, -1.0), max: (6.1, 1.0))],", "");
    let refused = swesph_engine::scene::parse_scene(&alone, "drag")
        .unwrap_err()
        .to_string();
    assert!(
        refused.contains("source_terms[1].from") && refused.contains("outside the domain"),
        "{refused}"
    );
    let mut sim = Simulation::new(scene);
    let names = system_names(&mut sim.world, EvaluateForces);
    let at = |s: &str| names.iter().position(|n| n.ends_with(s)).unwrap();
    assert!(
        at("add_linear_friction") < at("add_damping"),
        "in the scene's order: {names:?}"
    );
    let (mass, _) = sim.totals();
    while !sim.finished() {
        sim.due_outputs();
        sim.step().unwrap();
    }
    let (_, momentum) = sim.totals();
    let exact = mass * u0 * (-k * end).exp();
    let error = (momentum.x / exact - 1.0).abs();
    println!(
        "linear drag k = {k}/s over {end} s ({} steps): momentum {:.9e} against {exact:.9e} ({error:.1e}), sideways {:.1e}",
        sim.clock().step,
        momentum.x,
        momentum.y.abs() / exact
    );
    // Measured 8.5e-4: second order in k dt, which reaches 0.012 here (163 steps).
    assert!(error < 2.5e-3, "{error}");
    assert!(momentum.y.abs() < 1e-9 * exact);
}

/// A custom term runs in its place among the scene's built-in ones: drag, then a push,
/// on a free patch, whose momentum then follows dP/dt = M a - k P exactly,
/// P = M (u0 e^{-kt} + a (1 - e^{-kt}) / k); an unregistered name builds nothing.
#[test]
fn a_custom_term_takes_its_place_among_the_scenes_terms() {
    use swesph::source_terms::SceneSourceTerm;
    let (k, u0, end) = (0.5, 0.05, 2.0f64);
    let push = DVec2::new(0.02, -0.01);
    let text = format!(
        "Scene(version: 1, name: \"push\", dimension: 2,
            numerics: (particle_spacing: 0.01),
            fluid: [(shape: Box(min: (0.0, 0.0), max: (0.2, 0.2)), depth: 0.05,
                     velocity: ({u0}, 0.0))],
            source_terms: [LinearFriction(k: {k}), Custom(name: \"push\", params: (x: {}, y: {}))],
            end_time: {end})",
        push.x, push.y
    );
    let scene = swesph_engine::scene::parse_scene(&text, "push").unwrap();
    let refused = Simulation::builder(scene.clone()).try_build().err();
    assert!(
        refused
            .as_deref()
            .is_some_and(|e| e.starts_with("source_terms[1]: \"push\" is no built-in source term")),
        "{refused:?}"
    );
    let terms = common::push_term(|set| {
        assert_eq!(set, SceneSourceTerm(1), "the second kind the scene names");
    });
    let mut sim = Simulation::builder(scene).custom_terms(terms).build();
    let names = system_names(&mut sim.world, EvaluateForces);
    let at = |s: &str| names.iter().position(|n| n.ends_with(s)).unwrap();
    assert!(at("add_linear_friction") < at("add_push"), "{names:?}");
    let (mass, _) = sim.totals();
    while !sim.finished() {
        sim.due_outputs();
        sim.step().unwrap();
    }
    let (_, momentum) = sim.totals();
    let decay = (-k * end).exp();
    let exact = mass * (DVec2::new(u0, 0.0) * decay + push * (1.0 - decay) / k);
    let error = (momentum - exact).length() / exact.length();
    println!(
        "linear drag then a custom push over {end} s ({} steps): momentum {momentum:?} against {exact:?} ({error:.1e})",
        sim.clock().step
    );
    // Measured 8.4e-6, the integrator's error in k dt.
    assert!(error < 3e-5, "{error}");
}

/// A scene's source terms go into its log with the scene as run: `swesph info` lists
/// them, and a run resumed from a keyframe ends where the run made in one go does.
#[test]
fn source_terms_are_recorded_listed_and_resumed_to_the_bit() {
    use swesph::run::{RunOptions, resume, run_scene};
    let text = "Scene(version: 1, name: \"forced\", dimension: 2,
        numerics: (particle_spacing: 0.02),
        fluid: [(shape: Box(min: (0.0, 0.0), max: (0.4, 0.4)), depth: 0.05,
                 velocity: (0.05, 0.0))],
        source_terms: [Coriolis(latitude: 45.0), LinearFriction(k: 0.1),
                       Damping(from: (0.2, 0.0), to: (0.4, 0.0), rate: 0.5)],
        end_time: 1.0,
        outputs: (frame_interval: 0.5, keyframe_interval: 0.5))";
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("forced");
    let _ = std::fs::remove_dir_all(&dir);
    let scene = swesph_engine::scene::parse_scene(text, "forced").unwrap();
    let options = |out: &str, until: Option<f64>| RunOptions {
        out: dir.join(out),
        until,
        ..Default::default()
    };
    run_scene(scene.clone(), text, &options("whole", None)).unwrap();
    run_scene(scene, text, &options("half", Some(0.5))).unwrap();
    resume(&dir.join("half/run.mcap"), &options("resumed", Some(1.0))).unwrap();
    let info = swesph::info::LogInfo::read(&dir.join("whole/run.mcap"))
        .unwrap()
        .to_string();
    println!("{info}");
    assert!(
        info.contains(
            "source terms: Coriolis (latitude 45 degrees, f = 1.0313e-4 1/s), \
             LinearFriction (k = 0.1 1/s), Damping ((0.2, 0) to (0.4, 0), rate 0.5 1/s)"
        ),
        "{info}"
    );
    let last = |run: &str| {
        let log = swesph_engine::record::RunLog::read(&dir.join(run).join("run.mcap")).unwrap();
        log.keyframes.last().unwrap().clone()
    };
    assert_eq!(last("resumed"), last("whole"));
}

/// The inverse barometer: a uniform pressure gradient tilts the water of a closed 10 m
/// basin, 0.1 m deep, by d eta / dx = -(d p_a / dx) / (rho_w g) (its seiches damped by a
/// linear drag, which holds nothing once the water is still).
#[test]
fn a_pressure_gradient_tilts_a_closed_basin() {
    let r = tilted_basin(common::scene("inverse_barometer_1d.ron"), 0.02).unwrap();
    println!(
        "inverse barometer, 10 Pa/m: slope {:.4e} against {:.4e} ({:.1e})",
        r.figure("slope").unwrap(),
        r.figure("exact slope").unwrap(),
        r.error
    );
    // Measured 8.2e-5 (1 % asked for).
    assert!(r.error < 2.5e-4, "{}", r.error);
}

/// Proudman's forced wave: a low raises the sea under it (the inverse barometer, Delta p
/// / (rho_w g) at rest), and a Gaussian low of Delta p moving at U over water of depth d
/// (1-D) carries a rise of Delta p / (rho_w g (1 - U^2 / (g d))), once the free waves its
/// start sent out have run off. At U / sqrt(g d) = 0.5 that is 4/3 of the static rise;
/// towards resonance (0.9) it keeps growing.
#[test]
fn a_moving_low_carries_proudman_s_forced_rise() {
    let half = proudman(common::scene("proudman_1d.ron"), 0.1).unwrap();
    // The same low at 0.9 sqrt(g d), over the same 25 s.
    let mut scene = common::scene("proudman_1d.ron");
    let SourceTerm::AtmosphericPressure { low: Some(low), .. } = &mut scene.source_terms[0] else {
        panic!("{:?}", scene.source_terms)
    };
    let (t0, x0) = low.path.0[0];
    low.path.0[1].1 = x0 + DVec2::new(0.9 * 9.81f64.sqrt() * (low.path.0[1].0 - t0), 0.0);
    let near = proudman(scene, 0.1).unwrap();
    let figure = |r: &CaseResult, name: &str| r.figure(name).unwrap();
    println!(
        "Proudman: rise {:.5} m against {:.5} m at Fr {:.3} ({:.1e}); at Fr {:.3} {:.5} m, {:.2} times the static rise",
        figure(&half, "rise"),
        figure(&half, "Proudman's rise"),
        figure(&half, "Froude number"),
        half.error,
        figure(&near, "Froude number"),
        figure(&near, "rise"),
        figure(&near, "rise over the static")
    );
    // Measured 1.3 % (3 % asked for); 3.62 times the static rise at 0.9.
    assert!(half.error < 0.03, "{}", half.error);
    assert!(
        figure(&near, "rise over the static") > 2.0,
        "the forced rise grows towards resonance"
    );
}

/// `WindStress` over a closed 1-D basin sets the surface up downwind until the pressure
/// gradient holds the stress: d eta / dx = tau / (rho_w g d), tau = rho_air C_d U10^2
/// (the seiches damped by a linear drag, which holds nothing once the water is still).
#[test]
fn wind_sets_the_surface_up_against_a_closed_basin() {
    let scene = common::scene("wind_setup_1d.ron");
    let names = system_names(&mut Simulation::new(scene.clone()).world, EvaluateForces);
    assert!(
        names.iter().any(|n| n.ends_with("add_wind_stress")),
        "{names:?}"
    );
    let r = tilted_basin(scene, 0.02).unwrap();
    println!(
        "wind set-up, U10 20 m/s, C_d 2e-3: slope {:.4e} against {:.4e} ({:.1e}), fastest column {:.1e} m/s after 40 s",
        r.figure("slope").unwrap(),
        r.figure("exact slope").unwrap(),
        r.error,
        r.figure("fastest column").unwrap()
    );
    // Measured 4.5e-4 (2 % asked for).
    assert!(r.error < 1.5e-3, "{}", r.error);
}

/// The wind's series can be files beside the scene, read as the open boundaries' are; a
/// file that does not parse is a one-line error naming the field and the line.
#[test]
fn a_wind_series_is_read_from_a_file_beside_the_scene() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("wind_file");
    let _ = std::fs::create_dir_all(&dir);
    std::fs::write(dir.join("wind.txt"), "t u10x u10y\n0 0 0\n10 15 -5\n").unwrap();
    let scene = |file: &str, column: usize| {
        format!(
            "Scene(version: 1, name: \"wind\", dimension: 2,
                numerics: (particle_spacing: 0.05),
                fluid: [(shape: Box(min: (0.0, 0.0), max: (1.0, 1.0)), depth: 0.1)],
                source_terms: [WindStress(x: File(file: \"{file}\"),
                                          y: File(file: \"{file}\", column: {column}))],
                end_time: 0.1)"
        )
    };
    std::fs::write(dir.join("wind.ron"), scene("wind.txt", 2)).unwrap();
    let (loaded, _) = swesph_engine::scene::load_scene(&dir.join("wind.ron")).unwrap();
    let swesph_engine::scene::SourceTerm::WindStress { x, y, .. } = &loaded.source_terms[0] else {
        panic!("{:?}", loaded.source_terms)
    };
    assert_eq!((x.at(5.0), y.at(5.0)), (7.5, -2.5));
    std::fs::write(dir.join("bad.txt"), "0 0 0\n10 fifteen 0\n").unwrap();
    std::fs::write(dir.join("bad.ron"), scene("bad.txt", 2)).unwrap();
    let err = swesph_engine::scene::load_scene(&dir.join("bad.ron"))
        .unwrap_err()
        .to_string();
    println!("{err}");
    assert!(
        err.contains("source_terms[0].x") && err.contains("bad.txt"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1);
}

/// Sampson's damped oscillation in a parabolic bowl (SWASHES 1-D) under LinearFriction,
/// at three resolutions: the depth error after two undamped periods and its order.
#[test]
fn linear_friction_damps_sampson_s_oscillation_in_a_bowl() {
    use swesph::validation::sampson;
    let runs: Vec<_> = [80.0, 40.0, 20.0]
        .into_iter()
        .map(|dx| sampson(common::scene("sampson_1d.ron"), dx).unwrap())
        .collect();
    for r in &runs {
        println!(
            "Sampson, dx = {} m: {} columns, {} steps, {:.2} s: depth L1 after two periods {:.4} %, velocity error {:.1e} % of B (u = {:.5} m/s exact)",
            r.particle_spacing,
            r.fluid_particles,
            r.steps,
            r.wall_seconds,
            100.0 * r.error,
            r.figure("velocity error").unwrap(),
            r.figure("exact velocity").unwrap()
        );
    }
    let order: Vec<f64> = runs
        .windows(2)
        .map(|w| (w[0].error / w[1].error).log2())
        .collect();
    println!("Sampson: observed order {order:.2?}");
    // Measured 0.12 / 0.034 / 0.0075 %, orders 1.84 and 2.18; velocity 1e-4 % of B at 20 m.
    assert!(runs[2].error < 2.2e-4, "{}", runs[2].error);
    assert!(order.iter().all(|&p| p > 1.5), "{order:?}");
    assert!(runs[2].figure("velocity error").unwrap() < 3e-4);
}

/// A damping zone before a wall takes in a solitary wave and sends back less than 2 % of
/// its energy (the left-going part of the flow between the wave's start and the zone,
/// once the wall's echo has had time to come back); the bare wall sends back most of it.
#[test]
fn a_damping_zone_absorbs_a_solitary_wave() {
    use swesph::validation::damping_zone;
    let scene = common::scene("damping_zone_1d.ron");
    let zone = damping_zone(scene.clone(), 0.4).unwrap();
    let mut bare = scene;
    let SourceTerm::Damping { rate, .. } = &mut bare.source_terms[0] else {
        panic!("{:?}", bare.source_terms)
    };
    *rate = 0.0;
    let wall = damping_zone(bare, 0.4).unwrap();
    println!(
        "damping zone, 160 m at up to 0.15 1/s: {:.2} % of the solitary wave's {:.1} J/m reflected ({} columns, {} steps), the bare wall {:.1} %",
        100.0 * zone.error,
        zone.figure("incident energy").unwrap(),
        zone.fluid_particles,
        zone.steps,
        100.0 * wall.error
    );
    // Measured 1.76 % (2 % asked for) and 36.7 % (the rest lost in the bore the wave
    // steepens into, the shallow-water equations having no dispersion).
    assert!(zone.error < 0.02, "{}", zone.error);
    assert!(wall.error > 0.12, "{}", wall.error);
}

/// Rossby's adjustment of a step in the surface under Coriolis, in a basin long enough
/// along the step that its middle sees no end for two inertial periods: the jet along
/// the step and the surface across it against the linear solution at that time, and
/// against the geostrophic state it settles towards.
#[test]
fn coriolis_adjusts_a_step_to_rossby_s_geostrophic_jet() {
    use swesph::validation::rossby_adjustment;
    let r = rossby_adjustment(common::scene("rossby_adjustment.ron"), 0.2).unwrap();
    let figure = |name: &str| r.figure(name).unwrap();
    println!(
        "Rossby adjustment, R = {:.3} m, dx = 0.2 m, h/dx 2 ({} columns, {} steps, {:.1} s), two inertial periods: along-step velocity {:.2} % (L1) from the linear solution, surface {:.2} %; from the geostrophic state {:.2} % and {:.2} %, where the linear solution's jet itself is {:.2} %",
        figure("deformation radius"),
        r.fluid_particles,
        r.steps,
        r.wall_seconds,
        100.0 * r.error,
        figure("surface against the linear solution"),
        figure("velocity against the steady state"),
        figure("surface against the steady state"),
        figure("linear solution against the steady state")
    );
    // Measured 6.6 % and 2.8 % at h/dx = 2.0; the method's 1.2 gives 73 % and 24 %
    // (docs/validation.md). The linear solution is still 57 % from the steady jet: its
    // inertial oscillation decays as t^{-1/2}.
    assert!(r.error < 0.2, "{}", r.error);
    assert!(figure("surface against the linear solution") < 8.4);
}
