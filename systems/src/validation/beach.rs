//! The solitary wave on a plane beach (NTHMP BP4): run-up and surface profiles.

use super::*;

/// A measured surface profile of the solitary-wave benchmark: at t / T, points
/// (x / d, eta / d).
pub struct BeachProfile {
    /// t / T of the profile.
    pub t_over_period: f64,
    /// (x / d, eta / d) measured.
    pub points: Vec<(f64, f64)>,
}

/// Reads the BP4 laboratory profile files `BP4_Case<case>_t<k>.txt` (two columns,
/// x/d and eta/d) for each k of `times` (t / T) from `dir`.
pub fn beach_profiles(dir: &Path, case: &str, times: &[u32]) -> Result<Vec<BeachProfile>> {
    times
        .iter()
        .map(|&k| {
            Ok(BeachProfile {
                t_over_period: k as f64,
                points: read_profile(&dir.join(format!("BP4_Case{case}_t{k}.txt")))?,
            })
        })
        .collect()
}

/// Run-up law of non-breaking solitary waves (Synolakis 1987):
/// R/d = 2.831 sqrt(cot beta) (H/d)^(5/4).
pub fn runup_law(height_over_depth: f64, cot_beta: f64) -> f64 {
    2.831 * cot_beta.sqrt() * height_over_depth.powf(1.25)
}

/// Waves higher than this (H/d) break on the 1:19.85 beach (BP4_Lab_runup.txt), and
/// the run-up law, which is for non-breaking waves, does not hold.
const BREAKS_ABOVE: f64 = 0.045;

/// The solitary wave on a plane beach (NTHMP BP4) at spacing dx: the maximum run-up R
/// (of the scene's first run-up zone: the highest bed elevation under a column there,
/// over every step) against
/// the run-up law and `lab_runup` (R/d), and the surface at each profile's time against
/// it: mean |eta - eta_lab| / H over the measured points on wet sim ground. The error is
/// R against the law, relative, or against the lab for a breaking wave. x is seaward in
/// the scene, as in the benchmark.
pub fn solitary_beach(
    scene: Scene,
    dx: f64,
    cot_beta: f64,
    lab_runup: f64,
    profiles: &[BeachProfile],
) -> Result<CaseResult> {
    let scene = apply_overrides(scene, Some(dx), None)?;
    let Some(swesph_engine::scene::Wave::Solitary { height, depth, .. }) =
        scene.fluid.first().and_then(|f| f.wave.clone())
    else {
        bail!("the solitary-wave case needs a Solitary wave on its first fluid region");
    };
    let period = (depth / scene.gravity).sqrt();
    let end = scene.end_time;
    let mut tracker = crate::inundation::RunupTracker::new(&scene);
    if tracker.is_empty() {
        bail!("the solitary-wave case needs a run-up zone over its beach");
    }
    let mut sim = Simulation::new(scene);
    let mut wall_seconds = 0.0;
    let mut profile_errors = Vec::new();
    loop {
        // At each frame time, the profiles measured then (to 1 % of T).
        // The frame is read only when one is due, not every step.
        if sim.due_outputs().frame {
            let f = sim.frame();
            let t = sim.clock().time / period;
            for p in (profiles.iter()).filter(|p| (p.t_over_period - t).abs() < 0.01) {
                if !profile_errors.iter().any(|&(k, _)| k == p.t_over_period) {
                    profile_errors.push((p.t_over_period, profile_error(&f, p, depth, height)));
                }
            }
        }
        if sim.clock().time >= end - 1e-12 {
            break;
        }
        let started = Instant::now();
        sim.step().map_err(anyhow::Error::msg)?;
        wall_seconds += started.elapsed().as_secs_f64();
        sim.observe_runup(&mut tracker);
    }
    let reached = tracker.runup()[0]
        .reached
        .context("water never reached the run-up zone")?;
    let runup = reached.elevation;
    let frame = sim.frame();
    let law = runup_law(height / depth, cot_beta);
    let mut run = TimedRun {
        sim,
        frame,
        wall_seconds,
    };
    let mut figures = vec![
        figure("R/d", runup / depth, ""),
        figure("law R/d", law, ""),
        figure("lab R/d", lab_runup, ""),
        figure("R against the lab", runup / depth / lab_runup - 1.0, ""),
        figure("time of the maximum run-up t/T", reached.time / period, ""),
    ];
    for (t, e) in profile_errors {
        figures.push(figure(format!("profile L1/H at t/T {t}"), e, ""));
    }
    Ok(if height / depth <= BREAKS_ABOVE {
        run.result(
            runup / depth / law - 1.0,
            relative("maximum run-up R / R of the run-up law - 1"),
            figures,
        )
    } else {
        run.result(
            runup / depth / lab_runup - 1.0,
            relative("maximum run-up R / R measured - 1 (breaking)"),
            figures,
        )
    })
}

/// Mean |eta - eta_lab| / H over the measured points where the run is wet, eta the
/// surface (depth + bed) linear between the particles, x in units of d.
fn profile_error(f: &ParticleFrame, profile: &BeachProfile, depth: f64, height: f64) -> f64 {
    let mut order: Vec<usize> = (0..f.x.len()).collect();
    order.sort_by(|&a, &b| f.x[a].total_cmp(&f.x[b]));
    let surface: Vec<(f64, f64)> = (order.iter())
        .map(|&i| (f.x[i], f.depth[i] + f.bed[i]))
        .collect();
    let (lo, hi) = (surface[0].0, surface[surface.len() - 1].0);
    let errors: Vec<f64> = (profile.points.iter())
        .map(|&(x, eta)| (x * depth, eta * depth))
        .filter(|&(x, _)| x >= lo && x <= hi)
        .map(|(x, eta)| {
            let k = surface
                .partition_point(|p| p.0 <= x)
                .clamp(1, surface.len() - 1);
            let (a, b) = (surface[k - 1], surface[k]);
            let s = if b.0 > a.0 {
                (x - a.0) / (b.0 - a.0)
            } else {
                0.0
            };
            (a.1 + s * (b.1 - a.1) - eta).abs() / height
        })
        .collect();
    errors.iter().sum::<f64>() / errors.len().max(1) as f64
}
