//! A run on several ranks (E15), ranks as threads: the radial dam break, alone and
//! against a wall, and Ritter's dam break between walls, on 2, 3 and 4 ranks end in the
//! same bytes as on one process, every column owned by one rank, with the safeguards and
//! the solver's iterations counted as one process counts them.

mod common;

use std::sync::atomic::{AtomicU64, Ordering};

use glam::DVec2;
use swesph::distributed::{RankRun, run_on_ranks, run_on_ranks_rebalanced};
use swesph_engine::decomposition::imbalance;
use swesph_engine::geometry::Shape;
use swesph_engine::resources::{Safeguards, StepStats};
use swesph_engine::scene::Scene;

/// Runs `scene` on 2, 3 and 4 ranks as threads and checks each final state against one
/// process's, byte for byte, printing what each rank owned, held and sent; returns how
/// often the halo was widened mid-solve, over all the runs and ranks.
fn same_bytes_on_any_number_of_ranks(name: &str, scene: Scene) -> u64 {
    let (sim, one) = common::run_to_end(scene.clone());
    let steps = sim.clock().step;
    let safeguards = sim.world.resource::<Safeguards>().counts();
    let iterations = sim.world.resource::<StepStats>().newton_iterations_total;
    let sums = sim.world.resource::<Safeguards>();
    let removed = (sums.contact_momentum_removed, sums.contact_energy_removed);
    let acted: Vec<String> = (safeguards.iter().filter(|(_, c)| c.times > 0))
        .map(|(n, c)| format!("{n} {} times on {} columns", c.times, c.columns))
        .collect();
    println!(
        "{name}: {iterations} Newton iterations; safeguards: {acted:?}; contact removed {:.6e} kg m/s, {:.6e} J",
        removed.0, removed.1
    );
    let mut widenings = 0;
    for ranks in 2..=4 {
        let runs: Vec<RankRun> = common::on_thread_ranks(ranks, |transport| {
            run_on_ranks(scene.clone(), transport).unwrap_or_else(|e| panic!("{e}"))
        });
        let frame = &runs[0].frame;
        let per_step = |bytes: &AtomicU64| bytes.load(Ordering::Relaxed) as f64 / steps as f64;
        println!(
            "{name} ({steps} steps, {} columns) on {ranks} ranks:",
            frame.x.len(),
        );
        for (r, run) in runs.iter().enumerate() {
            println!(
                "  rank {r}: owns {} columns, holds {} halo copies; {} redistributions, {} rebalances, {} widenings; sent {:.0} bytes a step keeping the halo and walls, {:.0} handing on and sending halos",
                run.own_columns,
                run.halo_copies,
                run.traffic.redistributions,
                run.traffic.rebalances,
                run.traffic.widenings,
                per_step(&run.traffic.halo_bytes),
                per_step(&run.traffic.redistribution_bytes),
            );
            assert_eq!(run.steps, steps);
            widenings += run.traffic.widenings;
        }
        assert_eq!(frame.x.len(), one.x.len());
        assert!(
            frame.same_bytes(&one),
            "{name}, {ranks} ranks: the final state differs"
        );
        assert!(runs[1..].iter().all(|r| r.frame.x.is_empty()));
        for run in &runs {
            assert_eq!(run.safeguards, safeguards, "{name}, {ranks} ranks");
            assert_eq!(run.newton_iterations, iterations, "{name}, {ranks} ranks");
            assert!(run.contact_removed == removed, "{name}, {ranks} ranks");
        }
        let counts: Vec<usize> = runs.iter().map(|r| r.own_columns).collect();
        assert_eq!(
            counts.iter().sum::<usize>(),
            one.x.len(),
            "every column owned once"
        );
        // The regions are cut anew past 1.1 (the radial case on 3 ranks drifted to 1.30
        // without).
        assert!(
            imbalance(&counts) < 1.15,
            "{name}, {ranks} ranks: {counts:?}"
        );
    }
    widenings
}

#[test]
fn the_radial_dam_break_ends_in_the_same_bytes_on_any_number_of_ranks() {
    let scene = common::with(common::scene("radial_dam_break.ron"), Some(0.02), None);
    let widenings =
        same_bytes_on_any_number_of_ranks("radial dam break, dx 0.02 m, to 0.3 s", scene);
    // The front's h grows past the lists' skin, and the solve's rebuilds reach beyond the
    // halo sent at the last redistribution.
    assert!(widenings > 0, "no widening tested");
}

#[test]
fn regions_kept_from_the_start_drift_and_cutting_them_anew_holds_the_load() {
    // The radial dam break on 3 ranks: its load drifts to 1.30 with the regions of the
    // start; cut anew past 1.1 (the default), it ends at 1.08 (method E15).
    let scene = common::with(common::scene("radial_dam_break.ron"), Some(0.02), None);
    let mut loads = Vec::new();
    for above in [f64::INFINITY, swesph::distributed::REBALANCE_ABOVE] {
        let runs: Vec<RankRun> = common::on_thread_ranks(3, |transport| {
            run_on_ranks_rebalanced(scene.clone(), transport, above).unwrap()
        });
        let counts: Vec<usize> = runs.iter().map(|r| r.own_columns).collect();
        let rebalances = runs[0].traffic.rebalances;
        println!(
            "regions cut anew past {above}: {rebalances} rebalances, final load {:.3} ({counts:?})",
            imbalance(&counts)
        );
        loads.push((rebalances, imbalance(&counts)));
    }
    assert_eq!(loads[0].0, 0);
    assert!(loads[0].1 > 1.2, "{loads:?}");
    assert!(loads[1].0 > 0 && loads[1].1 < 1.15, "{loads:?}");
}

#[test]
fn dam_breaks_against_walls_end_in_the_same_bytes_on_any_number_of_ranks() {
    // Ritter's dam break, its front reaching the far wall by 2 s at 0.02 m.
    let ritter = common::with(common::scene("dam_break_dry_1d.ron"), Some(0.02), Some(2.0));
    same_bytes_on_any_number_of_ranks("Ritter's dam break, dx 0.02 m, to 2 s", ritter);
    // The radial dam break against a wall 0.1 m thick across its path.
    let mut radial = common::with(common::scene("radial_dam_break.ron"), Some(0.02), None);
    radial.walls.push(Shape::Box {
        min: DVec2::new(0.6, -0.4),
        max: DVec2::new(0.7, 0.4),
    });
    same_bytes_on_any_number_of_ranks("radial dam break against a wall", radial);
}

#[test]
fn moving_walls_and_gates_end_in_the_same_bytes_on_any_number_of_ranks() {
    let piston = common::with(common::scene("piston_bore_1d.ron"), Some(0.04), Some(1.0));
    same_bytes_on_any_number_of_ranks("the piston, dx 0.04 m, to 1 s", piston);
    let gate = common::parse(
        r#"Scene(version: 1, name: "gate", dimension: 1,
            numerics: (particle_spacing: 0.02),
            fluid: [(shape: Box(min: (0.0, 0.0), max: (5.0, 0.0)), depth: 0.1)],
            walls: [Box(min: (-0.1, 0.0), max: (0.0, 0.0)), Box(min: (10.0, 0.0), max: (10.1, 0.0))],
            gates: [(shape: Box(min: (5.0, 0.0), max: (5.1, 0.0)), opens_at: 0.5)],
            end_time: 1.2)"#,
    );
    same_bytes_on_any_number_of_ranks("a gate removed at 0.5 s, to 1.2 s", gate);
    let sliding = common::parse(
        r#"Scene(version: 1, name: "sliding_gate", dimension: 2,
            numerics: (particle_spacing: 0.04),
            fluid: [(shape: Box(min: (0.0, 0.0), max: (1.0, 1.0)), depth: 0.1)],
            walls: [
                Box(min: (-0.1, -0.1), max: (3.0, 0.0)),
                Box(min: (-0.1, 1.0), max: (3.0, 1.1)),
                Box(min: (-0.1, 0.0), max: (0.0, 1.0)),
            ],
            gates: [(shape: Box(min: (1.0, 0.0), max: (1.06, 1.0)), opens_at: 0.1, slide: (0.0, 1.2), duration: 0.2)],
            end_time: 0.5)"#,
    );
    same_bytes_on_any_number_of_ranks("a gate sliding open from 0.1 s, to 0.5 s", sliding);
}

#[test]
fn open_boundaries_end_in_the_same_bytes_on_any_number_of_ranks() {
    let cases = [
        (
            "open_channel_level_1d.ron",
            0.02,
            3.0,
            "a level in, out through a non-reflecting end",
        ),
        (
            "open_channel_discharge_1d.ron",
            0.02,
            3.0,
            "a discharge in, out through a non-reflecting end",
        ),
        (
            "hydrograph_channel_2d.ron",
            0.2,
            2.0,
            "a hydrograph into a 2-D channel",
        ),
    ];
    for (file, dx, until, name) in cases {
        let scene = common::with(common::scene(file), Some(dx), Some(until));
        same_bytes_on_any_number_of_ranks(&format!("{name}, dx {dx} m, to {until} s"), scene);
    }
}

#[test]
fn columns_split_into_the_same_bytes_on_any_number_of_ranks() {
    // Splits at the thinning front, and at the first step across a zone of half the
    // spacing over a bump.
    let front = common::with(
        common::scene("dam_break_dry_1d_refined.ron"),
        Some(0.02),
        Some(3.0),
    );
    same_bytes_on_any_number_of_ranks("Ritter's front splitting, dx 0.02 m, to 3 s", front);
    let zone = common::with(
        common::scene("lake_at_rest_refined.ron"),
        Some(0.1),
        Some(1.0),
    );
    same_bytes_on_any_number_of_ranks("a zone of half the spacing, dx 0.1 m, to 1 s", zone);
}

#[test]
fn columns_merge_into_the_same_bytes_on_any_number_of_ranks() {
    // A bore squeezes a film's light columns, which merge; their h jumps past the halo
    // sent, which is widened mid-solve (E15).
    let text = common::film("resolution: (split_above: 100, merge_below: 0.5),");
    let widenings = same_bytes_on_any_number_of_ranks(
        "a bore over a 0.5 mm film, merging, to 1 s",
        common::parse(&text),
    );
    assert!(widenings > 0, "no widening tested");
    // The shore's light columns merge into their neighbours in 2-D (3 merges by 1 s).
    let slope = common::with(common::scene("solitary_wave_slope_2d.ron"), None, Some(2.0));
    same_bytes_on_any_number_of_ranks("the solitary wave up a slope, merging, to 2 s", slope);
    // Splits and merges in one run: a split leaves the local rows out of global order
    // until the next redistribution, which merging's look-up of rows must survive.
    let both = common::parse(&common::film(
        "resolution: (split_above: 1.5, merge_below: 0.5),",
    ));
    let (sim, _) = common::run_to_end(both.clone());
    let made = *sim.world.resource::<swesph::refinement::Refinements>();
    println!("splitting and merging: {made:?}");
    assert!(made.splits > 0 && made.merges > 0, "{made:?}");
    same_bytes_on_any_number_of_ranks(
        "a bore over a 0.5 mm film, splitting and merging, to 1 s",
        both,
    );
}

#[test]
fn beds_friction_and_source_terms_end_in_the_same_bytes_on_any_number_of_ranks() {
    let cases = [
        ("thacker_2d.ron", 0.05, 0.5, "Thacker's 2-D basin (a bed)"),
        (
            "solitary_wave_beach.ron",
            0.02,
            2.0,
            "the solitary wave on a beach (a bed, walls)",
        ),
        (
            "wind_setup_1d.ron",
            0.05,
            2.0,
            "wind set-up (wind stress, walls)",
        ),
        (
            "rossby_adjustment.ron",
            0.4,
            2.0,
            "Rossby's adjustment (Coriolis, walls)",
        ),
        (
            "dem_example.ron",
            0.05,
            0.5,
            "the raster scene (a bed, friction, walls)",
        ),
    ];
    for (file, dx, until, name) in cases {
        let scene = common::with(common::scene(file), Some(dx), Some(until));
        same_bytes_on_any_number_of_ranks(&format!("{name}, dx {dx} m, to {until} s"), scene);
    }
}

#[test]
fn every_rank_stops_with_the_message_one_process_gives() {
    // A speed limit the dam break passes within its first steps, and first a still
    // pond 1 mm deep, so that the first column to fail is not the first row.
    let mut scene = common::with(common::scene("radial_dam_break.ron"), Some(0.02), None);
    scene.numerics.max_speed = Some(0.5);
    let mut pond = scene.fluid[0].clone();
    (pond.shape, pond.depth) = (
        Shape::Circle {
            centre: DVec2::new(3.0, 0.0),
            radius: 0.1,
        },
        Some(0.001),
    );
    scene.fluid.insert(0, pond);
    let mut sim = swesph::Simulation::new(scene.clone());
    let one = loop {
        sim.due_outputs();
        if let Err(e) = sim.step() {
            break e;
        }
    };
    println!("one process: {one}");
    assert!(!one.contains("fluid particle 0 "), "{one}");
    for ranks in 2..=4 {
        let messages: Vec<String> = common::on_thread_ranks(ranks, |transport| {
            run_on_ranks(scene.clone(), transport).unwrap_err()
        });
        assert!(
            messages.iter().all(|m| *m == one),
            "{ranks} ranks: {messages:?}"
        );
    }
}
