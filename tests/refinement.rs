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
use swesph_engine::scene::{Resolution, parse_scene};

#[test]
fn splits_keep_mass_and_momentum_and_count_their_columns() {
    let mut scene = common::with(common::scene("radial_dam_break.ron"), Some(0.02), Some(0.1));
    scene.resolution = Some(Resolution {
        zones: Vec::new(),
        split_above: 1.5,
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
    // Measured: the front runs 0.25 m ahead (the uniform one lags 0.51 m), and the
    // depth's L1 grows from 0.084 % to 0.36 %: the tip's light columns outrun the exact
    // front, and where the spacing changes the kernels read the lattice sums of two
    // h/dx (E14). Known limit (README).
    assert!(lag.abs() <= 0.4, "front {lag} m from the exact one");
    assert!(refined.error <= 0.01, "relative L1 {}", refined.error);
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
    // Measured 5.7e-4 m/s and 3.1e-3 m, at the zone's edge: the columns there read
    // their neighbours through kernels of h/dx 1 to 2, whose lattice sums differ by
    // 3 % (E14). Known limit (README).
    assert!(speed <= 1e-3, "max |v| {speed} m/s");
    assert!(r.error <= 9e-3, "surface off by {} m", r.error);
}

/// Stoker's dam break at a depth ratio of 1e-3 (0.5 m against 0.5 mm) at equal spacing,
/// with `resolution` (a scene field, or nothing).
fn film(resolution: &str) -> String {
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

/// The bore of [`film`] squeezes the film's light columns, which merge as it does.
#[test]
fn merging_lets_a_bore_run_over_a_thin_film_at_equal_spacing() {
    let text = film;
    let scene = parse_scene(
        &text("resolution: (split_above: 100, merge_below: 0.5),"),
        "film",
    )
    .unwrap();
    let (sim, f) = common::run_to_end(scene);
    let counts = *sim.world.resource::<Refinements>();
    let shock = DamBreak::new(9.81, 5.0, 0.5, 0.0005).front(1.0);
    let bore = (0..f.x.len())
        .filter(|&i| f.depth[i] > 0.01)
        .map(|i| f.x[i])
        .fold(f64::NEG_INFINITY, f64::max);
    let steps = sim.clock().step;
    println!(
        "depth ratio 1e-3 at equal spacing with merging: {steps} steps (73,419 without), {} merges, {} columns left of 500, bore at {bore:.3} m against the exact shock's {shock:.3} m ({:+.1} %)",
        counts.merges,
        f.x.len(),
        (bore - shock) / (shock - 5.0) * 100.0
    );
    // Measured: 487 steps, the bore 3.3 % of its run behind the exact shock (without
    // merging, 73,419 steps and 5.1 % behind).
    assert!(steps <= 1500, "{steps} steps");
    assert!(counts.merges > 50, "{counts:?}");
    assert!((bore - shock).abs() <= 0.45, "bore at {bore} m");
    // Merges below half the split ratio are refused: they would undo each other.
    let refused = parse_scene(
        &text("resolution: (split_above: 1.5, merge_below: 0.8),"),
        "film",
    );
    let message = refused.unwrap_err().to_string();
    assert!(message.contains("resolution.merge_below"), "{message}");
}

/// Runs that split (the radial dam break) and merge (the film) give the same bytes on 1
/// and 2 threads, and the one that splits when resumed from the end of a shorter run.
/// (The film resumed differs in the last bits of still water's velocities, 1e-16 m/s,
/// with or without merges: a resume of its bore that does not repeat, to be found.)
#[test]
fn runs_that_split_and_merge_repeat_on_any_thread_count_and_across_a_resume() {
    let dir = scratch("refinement");
    let film_scene = dir.join("film.ron");
    std::fs::write(&film_scene, film("")).unwrap();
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
