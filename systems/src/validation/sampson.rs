//! Sampson's damped oscillation in a parabolic bowl: the linear drag of E13 against the
//! exact solution (SWASHES 1-D).

use super::thacker::bowl_of;
use super::*;
use crate::analytic::Sampson;
use swesph_engine::scene::SourceTerm;

/// Sampson's solution that a scene sets up: Thacker's bowl, the drag rate of its
/// `LinearFriction`, and the amplitude B from its planar surface at rest, whose slope is
/// -B s / g. Refuses a scene whose level is not that solution's.
pub fn sampson_of(scene: &Scene) -> Result<Sampson> {
    let (centre, a, h0) = bowl_of(scene)?;
    let tau = (scene.source_terms.iter())
        .find_map(|t| match *t {
            SourceTerm::LinearFriction { k } => Some(k),
            _ => None,
        })
        .with_context(|| format!("{}: Sampson's case needs LinearFriction", scene.name))?;
    let region = &scene.fluid[0];
    let (Some(level), Some(slope)) = (region.level, region.surface_slope) else {
        bail!(
            "{}: Sampson's case starts from a level and a surface slope",
            scene.name
        );
    };
    let mut exact = Sampson {
        gravity: scene.gravity,
        centre: centre.x,
        h0,
        a,
        tau,
        amplitude: 1.0,
    };
    exact.amplitude = -slope.x * scene.gravity / exact.frequency();
    let at_rest = exact.surface(0.0, 0.0);
    if (level - at_rest).abs() > 1e-9 * h0 {
        bail!(
            "{}: the level at x = 0 is {level} m, where Sampson's surface for B = {} m/s is {at_rest} m",
            scene.name,
            exact.amplitude
        );
    }
    Ok(exact)
}

/// Sampson's case (`scene`, at spacing dx) run for two undamped periods: the relative
/// L1 depth error then, over the bowl; the uniform velocity's error (the mean velocity
/// against u(t), relative to B) and the exact velocity beside it.
pub fn sampson(scene: Scene, dx: f64) -> Result<CaseResult> {
    let exact = sampson_of(&scene)?;
    let end = 2.0 * exact.undamped_period();
    let scene = apply_overrides(scene, Some(dx), Some(end))?;
    let mut run = TimedRun::to(scene, end)?;
    let f = &run.frame;
    let particles: Vec<(f64, f64)> = (0..f.x.len()).map(|i| (f.x[i], f.depth[i])).collect();
    let span = (exact.centre - 2.0 * exact.a, exact.centre + 2.0 * exact.a);
    let error = relative_l1(&particles, |x| exact.depth(x, end), span, (true, true));
    let (mass, momentum) = run.sim.totals();
    let u = exact.velocity(end);
    let velocity_error = (momentum.x / mass - u).abs() / exact.amplitude;
    Ok(run.result(
        error,
        relative("relative L1 depth after two periods"),
        vec![
            figure("velocity error", 100.0 * velocity_error, "%"),
            figure("exact velocity", u, "m/s"),
        ],
    ))
}
