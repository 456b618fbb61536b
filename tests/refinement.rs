//! Adaptive resolution (E14): columns split where they are coarser than their target,
//! keeping mass and momentum; a run that splits repeats to the byte on any thread count
//! and across a resume; and what it does to Ritter's front and to a lake at rest.

mod common;

use std::path::Path;

use common::cli::{ok, scratch, swesph};
use swesph::analytic::DamBreak;
use swesph::refinement::Refinements;
use swesph::simulation::Simulation;
use swesph::validation::{dam_break, lake_at_rest};
use swesph_engine::kernel::{SUPPORT, Wendland};
use swesph_engine::record::ParticleFrame;
use swesph_engine::scene::{Resolution, parse_scene};

#[test]
fn splits_keep_mass_and_momentum_and_count_their_columns() {
    let mut scene = common::with(common::scene("radial_dam_break.ron"), Some(0.02), Some(0.1));
    scene.resolution = Some(Resolution {
        zones: Vec::new(),
        split_above: 1.5,
        split_min_depth: 0.0,
        merge_below: None,
    });
    let mut sim = Simulation::new(scene);
    let columns = sim.fluid_count();
    let (mass, _) = sim.totals();
    while !sim.finished() {
        sim.due_outputs();
        sim.step().unwrap();
    }
    let counts = *sim.world.resource::<Refinements>();
    let (mass_now, momentum) = sim.totals();
    // The water spreads from 1 m deep: by t = 0.1 s most of it has thinned past the
    // split ratio.
    println!(
        "radial dam break, dx 0.02 m, to 0.1 s: {} splits, {} -> {} columns, mass change {:.1e}, momentum ({:.1e}, {:.1e}) kg m/s",
        counts.splits,
        columns,
        sim.fluid_count(),
        mass_now / mass - 1.0,
        momentum.x,
        momentum.y
    );
    assert!(counts.splits > 100, "{counts:?}");
    assert_eq!(counts.daughters, 4 * counts.splits);
    assert_eq!(
        sim.fluid_count() as u64,
        columns as u64 + counts.daughters - counts.splits
    );
    // The mass sums of 7,000 columns round differently once their order changes.
    assert!((mass_now / mass - 1.0).abs() < 1e-12);
    // Splits share mass and velocity exactly; what is left is the sums' rounding
    // (776 kg at up to 4 m/s).
    assert!(momentum.length() < 1e-10, "{momentum}");
}

/// Ritter's dam break with splitting at the front against the same scene without it,
/// at dx = 5 mm.
#[test]
fn ritter_front_with_splitting() {
    let exact = DamBreak::new(9.81, 5.0, 0.005, 0.0).front(6.0);
    let plain = dam_break(common::scene("dam_break_dry_1d.ron"), 0.005).unwrap();
    let refined = dam_break(common::scene("dam_break_dry_1d_refined.ron"), 0.005).unwrap();
    for (label, r) in [("uniform", &plain), ("splitting", &refined)] {
        println!(
            "Ritter at 5 mm, {label}: front {:.3} m (exact {exact:.3} m, {:+.3} m), relative L1 {:.3} %, {} steps, mass change {:.1e}",
            r.figure("front").unwrap(),
            r.figure("front").unwrap() - exact,
            r.error * 100.0,
            r.steps,
            r.mass_change
        );
    }
    let lag = exact - refined.figure("front").unwrap();
    // Measured: the front 0.017 m ahead of the exact one (the uniform one 0.51 m
    // behind), and the depth's L1 up from 0.084 % to 0.184 %: before each line where
    // columns split the water piles up (E14). The scene's split_above 2.5 and 0.1 mm
    // floor, against 1.5 and 0.25 mm: front 0.040 m behind, L1 0.357 %. Known limit
    // (README).
    assert!(lag.abs() <= 0.2, "front {lag} m from the exact one");
    assert!(refined.error <= 0.004, "relative L1 {}", refined.error);
    assert!(refined.mass_change < 1e-12);
}

/// The lake at rest over the emerged bump with a zone of half the spacing over it.
#[test]
fn lake_at_rest_across_a_refinement_boundary() {
    let r = lake_at_rest(common::scene("lake_at_rest_refined.ron"), 0.025).unwrap();
    let speed = r.figure("max |v|").unwrap();
    println!(
        "lake at rest with a zone of half the spacing: {} steps to 50 s, max |v| {speed:.2e} m/s, max |d + b - level| {:.2e} m (at x = {:.3} m)",
        r.steps,
        r.error,
        r.figure("worst surface at x").unwrap()
    );
    // Measured 1.8e-4 m/s and 1.8e-3 m, at the zone's edge (5.7e-4 and 3.1e-3 without
    // E14's sum factor, which corrects each column's lattice sum to the scene's h/dx).
    // Known limit (README).
    assert!(speed <= 5e-4, "max |v| {speed} m/s");
    assert!(r.error <= 5e-3, "surface off by {} m", r.error);
}

/// What light columns do in a frame: the least ratio of a column's depth to the Shepard
/// depth of its neighbours (E12 without itself) where that is deeper than 5 of its h or
/// than `deep` (m), and the largest mass ratio of two neighbours both there.
fn light_columns(frame: &ParticleFrame, deep: f64) -> (f64, f64) {
    let kernel = Wendland::new(2);
    let n = frame.x.len();
    let at = |i: usize| glam::DVec2::new(frame.x[i], frame.y[i]);
    let around: Vec<f64> = (0..n)
        .map(|i| {
            let (mut volume, mut depth) = (0.0, 0.0);
            for j in (0..n).filter(|&j| j != i) {
                let w = kernel.w(at(i).distance(at(j)), frame.h[j]);
                volume += w * frame.mass[j] / frame.depth[j];
                depth += w * frame.mass[j];
            }
            if volume > 0.0 { depth / volume } else { 0.0 }
        })
        .collect();
    let deep_at = |i: usize| around[i] > deep.min(5.0 * frame.h[i]);
    let (mut reading, mut ratio) = (f64::INFINITY, 1.0f64);
    for i in (0..n).filter(|&i| deep_at(i)) {
        reading = reading.min(frame.depth[i] / around[i]);
        for j in (0..n).filter(|&j| deep_at(j)) {
            if at(i).distance(at(j)) < SUPPORT * frame.h[i].max(frame.h[j]) {
                ratio = ratio.max(frame.mass[j] / frame.mass[i]);
            }
        }
    }
    (reading, ratio)
}

/// A solitary wave, H/d = 0.05, up a 1:4 slope and back (scenes/solitary_wave_slope_2d.ron)
/// leaves no light column in deep water, against the same scene without `resolution`.
#[test]
fn no_light_columns_in_deep_water_after_a_run_up() {
    let graded = common::scene("solitary_wave_slope_2d.ron");
    let uniform = swesph_engine::scene::Scene {
        resolution: None,
        ..graded.clone()
    };
    let still = 0.3;
    let mut figures = Vec::new();
    for (label, scene) in [("uniform", uniform), ("graded, merge_below 0.5", graded)] {
        let mut sim = Simulation::new(scene);
        let (mut reading, mut ratio, mut gauge) = (f64::INFINITY, 1.0f64, Vec::new());
        while !sim.finished() {
            let due = sim.due_outputs();
            if due.frame {
                let (r, m) = light_columns(&sim.frame(), still / 2.0);
                (reading, ratio) = (reading.min(r), ratio.max(m));
            }
            if due.gauges {
                gauge.push(sim.gauge_samples().0.depth[0]);
            }
            sim.step().unwrap();
        }
        let dip = (gauge[0] - gauge.iter().cloned().fold(f64::INFINITY, f64::min)) / still;
        let merges = sim
            .world
            .get_resource::<Refinements>()
            .map_or(0, |c| c.merges);
        println!(
            "solitary wave up a 1:4 slope and back, {label}: least depth over its neighbours' {reading:.3}, largest neighbour mass ratio {ratio:.1} (in water deeper than {:.2} m or 5 h), toe gauge's dip {:.2} % of the still depth, {merges} merges",
            still / 2.0,
            dip * 100.0
        );
        figures.push((reading, ratio, dip));
    }
    // Measured without resolution: a column of 1.6 g among ones of 3 kg (a ratio of
    // 1,868) reads 0.7 % of the depth around it, and the toe gauge dips 15.5 %. With
    // it, the least reading is 99.8 %, the largest ratio 1.4, the dip 0.42 %; the
    // grading does it (3 merges in the run): a shore column's h covers its neighbours,
    // so it reads their depth and moves with them rather than sinking into deep water.
    // Merging and splitting alone would allow a ratio of (1.5 / 0.5)^2 = 9 between
    // columns at one depth.
    let (uniform, graded) = (figures[0], figures[1]);
    assert!(
        uniform.0 < 0.5 && uniform.1 > 100.0 && uniform.2 > 0.02,
        "{uniform:?}"
    );
    assert!(graded.0 >= 0.5, "{graded:?}");
    assert!(graded.1 <= 4.0, "{graded:?}");
    assert!(graded.2 <= 0.01, "{graded:?}");
}

/// The bore of [`common::film`] squeezes the film's light columns, which merge as it does.
#[test]
fn merging_lets_a_bore_run_over_a_thin_film_at_equal_spacing() {
    let text = common::film;
    let scene = parse_scene(
        &text("resolution: (split_above: 100, merge_below: 0.5),"),
        "film",
    )
    .unwrap();
    let (sim, f) = common::run_to_end(scene);
    let counts = *sim.world.resource::<Refinements>();
    let exact = DamBreak::new(9.81, 5.0, 0.5, 0.0005);
    let shock = exact.front(1.0);
    // The bore stands where the depth, linear between columns, last falls through half
    // the exact depth behind the shock.
    let half = 0.5 * exact.depth(shock - 1e-9, 1.0);
    let mut order: Vec<usize> = (0..f.x.len()).collect();
    order.sort_by(|&a, &b| f.x[a].total_cmp(&f.x[b]));
    let bore = (order.windows(2).rev())
        .find(|w| f.depth[w[0]] >= half && f.depth[w[1]] < half)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            f.x[a] + (half - f.depth[a]) / (f.depth[b] - f.depth[a]) * (f.x[b] - f.x[a])
        })
        .unwrap();
    let steps = sim.clock().step;
    println!(
        "depth ratio 1e-3 at equal spacing with merging: {steps} steps (73,419 without), {} merges, {} columns left of 500, bore at {bore:.3} m against the exact shock's {shock:.3} m ({:+.1} %)",
        counts.merges,
        f.x.len(),
        (bore - shock) / (shock - 5.0) * 100.0
    );
    // Measured: 516 steps, 177 merges, the bore 0.028 m (0.9 % of its run, 0.3 % of
    // its position) behind the exact shock; without merging, 73,419 steps.
    assert!(steps <= 1500, "{steps} steps");
    assert!(counts.merges > 50, "{counts:?}");
    assert!((bore - shock).abs() <= 0.2, "bore at {bore} m");
    // Merges below half the split ratio are refused: they would undo each other.
    let refused = parse_scene(
        &text("resolution: (split_above: 1.5, merge_below: 0.8),"),
        "film",
    );
    let message = refused.unwrap_err().to_string();
    assert!(message.contains("resolution.merge_below"), "{message}");
    let refused = parse_scene(&text("resolution: (split_min_depth: -0.001),"), "film");
    let message = refused.unwrap_err().to_string();
    assert!(message.contains("resolution.split_min_depth"), "{message}");
}

/// Fine columns beside a wall thinner than their support, with coarse ones beyond it:
/// those left without a fine partner merge into a coarser neighbour on their own side,
/// never into the nearer ones across the wall, so the water on each side keeps its
/// mass.
#[test]
fn no_merge_joins_columns_across_a_wall() {
    let scene = parse_scene(
        r#"Scene(version: 1, name: "wall_between_films", dimension: 1,
        numerics: (particle_spacing: 0.02, h_over_dx: 2.0),
        fluid: [
            (shape: Box(min: (4.0, 0.0), max: (4.99, 0.0)), depth: 0.01, spacing: Some(0.0025)),
            (shape: Box(min: (5.01, 0.0), max: (6.0, 0.0)), depth: 0.01),
        ],
        walls: [Box(min: (3.9, 0.0), max: (4.0, 0.0)), Box(min: (4.99, 0.0), max: (5.01, 0.0)),
                Box(min: (6.0, 0.0), max: (6.1, 0.0))],
        resolution: (split_above: 100, merge_below: 0.5),
        end_time: 0.2)"#,
        "wall_between_films",
    )
    .unwrap();
    let sides = |f: &ParticleFrame| {
        let mass = |west: bool| {
            (0..f.x.len())
                .filter(|&i| (f.x[i] < 5.0) == west)
                .map(|i| f.mass[i])
                .sum::<f64>()
        };
        (mass(true), mass(false))
    };
    let mut sim = Simulation::new(scene);
    let (columns, before) = (sim.fluid_count(), sides(&sim.frame()));
    while !sim.finished() {
        sim.due_outputs();
        sim.step().unwrap();
    }
    let after = sides(&sim.frame());
    let merges = sim.world.resource::<Refinements>().merges;
    println!(
        "fine columns west of a 20 mm wall, coarse east: {columns} -> {} columns, {merges} merges; mass west {:.6} -> {:.6} kg, east {:.6} -> {:.6} kg",
        sim.fluid_count(),
        before.0,
        after.0,
        before.1,
        after.1
    );
    // Measured: 221 merges, each side's mass to the last bit; with no check of the
    // segment, 0.2 kg went west in merges across the wall.
    assert!(merges > 100, "{merges} merges");
    let kept = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-12;
    assert!(kept(after.0, before.0) && kept(after.1, before.1));
}

/// Runs that split (the radial dam break) and merge (the film) give the same bytes on 1
/// and 2 threads, and the one that splits when resumed from the end of a shorter run.
/// (The film resumed differs in the last bits of still water's velocities, 1e-16 m/s,
/// with or without merges: a resume of its bore that does not repeat, to be found.)
#[test]
fn runs_that_split_and_merge_repeat_on_any_thread_count_and_across_a_resume() {
    let dir = scratch("refinement");
    let film_scene = dir.join("film.ron");
    std::fs::write(&film_scene, common::film("")).unwrap();
    let cases = [
        (
            "scenes/radial_dam_break.ron",
            ["--dx", "0.02", "--set", "resolution=(split_above: 1.5)"],
            ("0.05", "0.1"),
            true,
        ),
        (
            film_scene.to_str().unwrap(),
            [
                "--dx",
                "0.02",
                "--set",
                "resolution=(split_above: 100, merge_below: 0.5)",
            ],
            ("0.5", "1"),
            false,
        ),
    ];
    for (k, (scene, options, (middle, end), resumes)) in cases.into_iter().enumerate() {
        let final_csv = |out: &Path| {
            let csv = out.join("final.csv");
            let log = out.join("run.mcap");
            let args = ["replay", log.to_str().unwrap(), "--at", end, "--csv"];
            ok(swesph(&[&args[..], &[csv.to_str().unwrap()]].concat()));
            std::fs::read(csv).unwrap()
        };
        let run = |name: &str, threads: &str, until: &str| {
            let out = dir.join(format!("{k}-{name}"));
            let args = ["run", scene, "--until", until, "--threads", threads];
            let out_args = ["--out", out.to_str().unwrap()];
            ok(swesph(&[&args[..], &options[..], &out_args[..]].concat()));
            out
        };
        let whole = final_csv(&run("two", "2", end));
        assert!(
            whole == final_csv(&run("one", "1", end)),
            "{scene}: 1 and 2 threads differ"
        );
        if resumes {
            let short = run("short", "2", middle);
            let resumed = dir.join(format!("{k}-resumed"));
            let log = short.join("run.mcap");
            let args = ["resume", log.to_str().unwrap(), "--until", end, "--out"];
            ok(swesph(&[&args[..], &[resumed.to_str().unwrap()]].concat()));
            assert!(
                whole == final_csv(&resumed),
                "{scene}: the resumed run differs"
            );
        }
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join(format!("{k}-two")).join("summary.json")).unwrap(),
        )
        .unwrap();
        let refinement = &summary["refinement"];
        println!(
            "{scene}: identical on 1 and 2 threads{} ({} bytes at {end} s); {refinement}",
            if resumes {
                format!(" and resumed from {middle} s")
            } else {
                String::new()
            },
            whole.len()
        );
        let done = refinement["splits"].as_u64().unwrap() + refinement["merges"].as_u64().unwrap();
        assert!(done > 100, "{refinement}");
        let columns = refinement["columns"].as_array().unwrap();
        assert_eq!(
            columns.last().unwrap()[1].as_u64(),
            summary["fluid_particles_final"].as_u64()
        );
    }
}
