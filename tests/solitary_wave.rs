//! Validation: a solitary wave running up a plane beach (NTHMP BP4, Synolakis 1987),
//! against the run-up law and the laboratory's run-up and surface profiles.

mod common;

use std::path::Path;

use swesph::validation::{CaseResult, beach_profiles, solitary_beach};

/// The laboratory data of BP4, beside the checkout.
fn data() -> &'static Path {
    Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/solitary_wave_simple_beach_bp1_bp4"
    ))
}

/// Runs the case at dx, prints its figures and checks that mass is exact and that every
/// lab profile was compared (and lies within `profile_bound` H on average).
fn run(scene: &str, dx: f64, lab_runup: f64, times: &[u32], case: &str) -> CaseResult {
    let profiles = beach_profiles(data(), case, times).unwrap();
    let r = solitary_beach(common::scene(scene), dx, 19.85, lab_runup, &profiles).unwrap();
    let figures: Vec<String> = (r.figures.iter())
        .map(|f| format!("{} {:.4}", f.name, f.value))
        .collect();
    println!(
        "{scene}, dx = {dx} m: {} {:+.3}; {}; {} steps in {:.2} s",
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

/// H/d = 0.0185: the run-up within 10 % of the run-up law at two resolutions. The lab
/// measured R/d 0.074-0.078 near H/d = 0.0185 (0.0758 between them), 12 % below the law:
/// a frictionless, non-dispersive model lands near the law, so against the lab the
/// bound is 15 %.
#[test]
fn a_non_breaking_solitary_wave_runs_up_as_the_law_says() {
    let lab = 0.0758;
    for dx in [0.02, 0.01] {
        let r = run(
            "solitary_wave_beach.ron",
            dx,
            lab,
            &[30, 40, 50, 60, 70],
            "0_0185",
        );
        assert!(r.error.abs() < 0.1, "R off the law by {:+.3}", r.error);
        let against_lab = r.figure("R against the lab").unwrap();
        assert!(
            against_lab.abs() < 0.15,
            "R off the lab by {against_lab:+.3}"
        );
        assert!(
            worst_profile(&r) < 0.25,
            "profile error {}",
            worst_profile(&r)
        );
    }
}

/// H/d = 0.3 breaks before the shore; the run stays stable through it and runs up
/// within 20 % of the lab's R/d = 0.54-0.55.
#[test]
fn a_breaking_solitary_wave_stays_stable_and_runs_up_near_the_lab() {
    let r = run(
        "solitary_wave_beach_breaking.ron",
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
}
