//! Validation: a solitary wave running up a plane beach (NTHMP BP4, Synolakis 1987),
//! against the run-up law and the laboratory's run-up and surface profiles.

mod common;

use std::path::Path;

use swesph::validation::{CaseResult, beach_profiles, solitary_beach};
use swesph_engine::scene::{Roughness, Scene};

/// The laboratory data of BP4, beside the checkout.
fn data() -> &'static Path {
    Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/solitary_wave_beach"
    ))
}

/// Runs the case at dx, prints its figures and checks that mass is exact and that every
/// lab profile was compared.
fn run(scene: Scene, dx: f64, lab_runup: f64, times: &[u32], case: &str) -> CaseResult {
    let profiles = beach_profiles(data(), case, times).unwrap();
    let friction = scene.bed.manning.clone();
    let name = scene.name.clone();
    let r = solitary_beach(scene, dx, 19.85, lab_runup, &profiles).unwrap();
    let figures: Vec<String> = (r.figures.iter())
        .map(|f| format!("{} {:.4}", f.name, f.value))
        .collect();
    println!(
        "{name}, Manning {friction:?}, dx = {dx} m: {} {:+.3}; {}; {} steps in {:.2} s",
        r.error_measure.name,
        r.error,
        figures.join("; "),
        r.steps,
        r.wall_seconds
    );
    assert!(r.mass_change < 1e-12, "mass changed by {}", r.mass_change);
    for t in times {
        assert!(
            r.figure(&format!("profile L1/H at t/T {t}")).is_some(),
            "no profile compared at t/T = {t}"
        );
    }
    r
}

/// The worst of the profile errors (mean |eta - eta_lab| / H).
fn worst_profile(r: &CaseResult) -> f64 {
    (r.figures.iter())
        .filter(|f| f.name.starts_with("profile"))
        .map(|f| f.value)
        .fold(0.0, f64::max)
}

/// The lab measured R/d 0.074-0.078 near H/d = 0.0185 (0.0758 between them).
const LAB_RUNUP_0185: f64 = 0.0758;

/// H/d = 0.0185 on a frictionless bed: the run-up within 10 % of the run-up law (which
/// is for a frictionless bed) at two resolutions, at the time of BP1's highest run-up.
#[test]
fn a_non_breaking_solitary_wave_runs_up_as_the_law_says() {
    for dx in [0.02, 0.01] {
        let r = run(
            common::scene("solitary_wave_beach.ron"),
            dx,
            LAB_RUNUP_0185,
            &[30, 40, 50, 60, 70],
            "0_0185",
        );
        // Measured: -2.8 % (dx 0.02 m) and +0.4 % (0.01 m).
        assert!(r.error.abs() < 0.08, "R off the law by {:+.3}", r.error);
        assert!(
            worst_profile(&r) < 0.25,
            "profile error {}",
            worst_profile(&r)
        );
        // BP1's analytic solution (H/d = 0.019) reaches its highest at t = 55 T.
        let at = r.figure("time of the maximum run-up t/T").unwrap();
        assert!((52.0..59.0).contains(&at), "maximum run-up at t = {at} T");
    }
}

/// The same wave on the lab tank's smooth bed (Manning n = 0.01): the run-up within
/// 10 % of the lab's at two resolutions, below the frictionless law as the lab is.
#[test]
fn on_the_lab_beds_friction_the_run_up_is_the_labs() {
    for dx in [0.02, 0.01] {
        let mut scene = common::scene("solitary_wave_beach.ron");
        scene.bed.manning = Some(Roughness::Uniform(0.01));
        let r = run(scene, dx, LAB_RUNUP_0185, &[30, 70], "0_0185");
        let against_lab = r.figure("R against the lab").unwrap();
        assert!(
            // Measured: +0.2 % (dx 0.02 m) and +2.7 % (0.01 m).
            against_lab.abs() < 0.08,
            "R off the lab by {against_lab:+.3}"
        );
        assert!(r.error < 0.0, "friction lowers R below the law");
    }
}

/// H/d = 0.3 breaks before the shore; on the tank's smooth bed (n = 0.01, in the scene)
/// the run stays stable through breaking and runs up within 20 % of the lab's R/d =
/// 0.54-0.55, before the run's end.
#[test]
fn a_breaking_solitary_wave_stays_stable_and_runs_up_near_the_lab() {
    let r = run(
        common::scene("solitary_wave_beach_breaking.ron"),
        0.01,
        0.545,
        &[15, 20, 25, 30],
        "0_3",
    );
    assert!(r.error.abs() < 0.2, "R off the lab by {:+.3}", r.error);
    assert!(
        worst_profile(&r) < 0.2,
        "profile error {}",
        worst_profile(&r)
    );
    let at = r.figure("time of the maximum run-up t/T").unwrap();
    assert!(at < 49.0, "maximum run-up at t = {at} T, the end");
}

/// The run-up line along the 1-D beach, run through `swesph run`: its furthest reach is
/// the zone's run-up (the beach rises landward, so the furthest column is the highest),
/// and its edge series, one row per gauge sample, moves up the beach and back. The two
/// agree to within a step, not to the bit: the zone ranks columns by the bed they sampled
/// at the half-step, the line by their positions at the step's end.
#[test]
fn a_run_up_line_follows_the_shoreline() {
    use swesph::run::{RunOptions, run_scene};
    use swesph_engine::scene::RunupLine;
    let mut scene = common::with(common::scene("solitary_wave_beach.ron"), Some(0.04), None);
    scene.outputs.runup_lines.push(RunupLine {
        name: "beach".into(),
        from: glam::DVec2::new(5.9, 0.0),
        to: glam::DVec2::new(-3.0, 0.0),
        width: None,
    });
    let out = std::env::temp_dir().join(format!("swesph-runup-line-{}", std::process::id()));
    let options = RunOptions {
        out: out.clone(),
        force: true,
        ..Default::default()
    };
    let summary = run_scene(scene, "", &options).unwrap_or_else(|e| panic!("{e:#}"));
    let zone = summary.runup[0].reached.expect("water on the beach");
    let edge = summary.reach[0].reached.expect("water on the line");
    println!("zone: {zone:?}\nline: {edge:?}");
    assert!(
        (edge.elevation - zone.elevation).abs() < 1e-6
            && (edge.x - zone.x).abs() < 1e-5
            && (edge.time - zone.time).abs() < 0.01,
        "line {edge:?} against zone {zone:?}"
    );
    assert!((edge.distance - (5.9 - edge.x)).abs() < 1e-12);
    let csv = std::fs::read_to_string(out.join("runup_lines.csv")).unwrap();
    let rows: Vec<Vec<f64>> = (csv.lines().skip(1))
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f[1], "beach");
            [0, 2, 5].iter().map(|&c| f[c].parse().unwrap()).collect()
        })
        .collect();
    // A row at t = 0 and at every gauge time to the end (the scene's 70 T, T apart).
    assert_eq!(rows.len(), 71, "{}", &csv[..200]);
    let highest = rows.iter().map(|r| r[2]).fold(f64::MIN, f64::max);
    let (first, last) = (rows[0][2], rows[rows.len() - 1][2]);
    println!(
        "edge elevation: {first:.4} m at t = 0, highest {highest:.4} m, {last:.4} m at the end"
    );
    assert!(
        highest > first + 0.02 && last < highest - 0.005,
        "{first} {highest} {last}"
    );
    assert!(highest <= edge.elevation);
    std::fs::remove_dir_all(&out).ok();
}
