//! The stability check after each step: a non-finite state, a non-positive depth or a
//! runaway speed stops the run with the particle, the time and the quantity named.

use bevy_ecs::prelude::*;
use rayon::prelude::*;
use swesph_engine::components::{Density, FluidColumn, Position, Velocity};
use swesph_engine::parallel::MIN_PARALLEL_LEN;
use swesph_engine::resources::{Instability, Numerics, Physics, SimClock};
use swesph_engine::tables::one_table;

use crate::distributed::Ranks;

/// What is wrong with one particle's state, if anything.
pub fn fault(
    x: &Position,
    v: &Velocity,
    rho: &Density,
    rho_w: f64,
    max_speed: f64,
) -> Option<String> {
    if !x.0.is_finite() {
        return Some(format!("position = {:?}", x.0));
    }
    if !v.0.is_finite() {
        return Some(format!("velocity = {:?}", v.0));
    }
    let depth = rho.0 / rho_w;
    if depth.is_nan() || depth <= 0.0 {
        return Some(format!("depth = {depth} m"));
    }
    let speed = v.0.length();
    if speed > max_speed {
        return Some(format!(
            "speed = {speed} m/s exceeds the limit {max_speed} m/s"
        ));
    }
    None
}

/// What the stability check reads of each column.
pub type StateQuery<'w, 's> =
    Query<'w, 's, (&'static Position, &'static Velocity, &'static Density), With<FluidColumn>>;

/// Records an [`Instability`] for the first faulty particle (lowest index). A search for
/// whether any is faulty comes first: rayon's search for the first one costs 3-4x as
/// much (0.27 ms per step on 40,000 particles on 2 threads, against 0.09), and it only
/// runs when there is one.
pub fn check_stability(
    mut instability: ResMut<Instability>,
    physics: Res<Physics>,
    numerics: Res<Numerics>,
    clock: Res<SimClock>,
    fluid: StateQuery,
    ranks: Option<ResMut<Ranks>>,
) {
    let (x, v, rho) = one_table(fluid.contiguous_iter().expect("dense query")).unwrap_or_default();
    let fault = |x, v, rho| fault(x, v, rho, physics.water_density, numerics.max_speed);
    let particles = || (x, v, rho).into_par_iter().with_min_len(MIN_PARALLEL_LEN);
    if !particles().any(|(x, v, rho)| fault(x, v, rho).is_some()) {
        return;
    }
    let faulty = |(i, (x, v, rho))| fault(x, v, rho).map(|what| (i, what, x.0));
    // On several ranks the particle is named by its global row, as one process names it,
    // the lowest of the rank's (an exchange at the open boundaries leaves the local rows
    // out of global order until the next build), and the ranks keep the report of the
    // lowest (E15).
    let found = match &ranks {
        None => particles().enumerate().find_map_first(faulty),
        Some(ranks) => (particles().enumerate().filter_map(faulty))
            .min_by_key(|&(i, _, _)| ranks.global_row(i)),
    };
    if let Some((i, what, at)) = found {
        let row = ranks.map_or(i as u64, |mut ranks| ranks.faulty(i));
        instability.report(|| {
            format!(
                "unstable at t = {:.6} s (step {}): fluid particle {row} at ({:.4}, {:.4}) m: {what}",
                clock.time, clock.step, at.x, at.y
            )
        });
    }
}
