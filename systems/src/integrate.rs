//! The symplectic predictor-corrector and its time step (E9).
//!
//! dt = min(C min_i h_i / (c_i + |v_i|), min_i sqrt(h_i / |a_i|), C / r), c = sqrt(g d), r
//! the source terms' fastest rate, shortened so that the step lands on the next output
//! time without leaving a sliver behind.

use bevy_ecs::prelude::*;
use rayon::prelude::*;
use swesph_engine::components::{
    Acceleration, Density, DensityRate, FluidColumn, Position, Safeguarded, SmoothingLength,
    StepStart, Velocity, tally,
};
use swesph_engine::parallel::MIN_PARALLEL_LEN;
use swesph_engine::resources::{Numerics, Physics, Safeguards, SimClock};
use swesph_engine::tables::one_table;

use crate::distributed::Ranks;

/// The step size that lands on `stop` from `time`: the whole remainder when dt reaches
/// it, half of it when one full dt would leave less than half a step.
pub fn landing_step(dt: f64, time: f64, stop: f64) -> (f64, bool) {
    let remaining = stop - time;
    if dt >= remaining {
        (remaining, true)
    } else if dt > 0.75 * remaining {
        (0.5 * remaining, false)
    } else {
        (dt, false)
    }
}

/// What the time step (E9) reads of each column.
pub type StepLimitQuery<'w, 's> = Query<
    'w,
    's,
    (
        &'static Velocity,
        &'static Density,
        &'static SmoothingLength,
        &'static Acceleration,
    ),
    With<FluidColumn>,
>;

/// Chooses dt from a^n (E9).
pub fn choose_time_step(
    physics: Res<Physics>,
    numerics: Res<Numerics>,
    mut clock: ResMut<SimClock>,
    fluid: StepLimitQuery,
    ranks: Option<Res<Ranks>>,
) {
    let (v, rho, h, a) =
        one_table(fluid.contiguous_iter().expect("dense query")).unwrap_or_default();
    let g_over_rho_w = physics.gravity / physics.water_density;
    let limit = (v, rho, h, a)
        .into_par_iter()
        .with_min_len(MIN_PARALLEL_LEN)
        .map(|(v, rho, h, a)| {
            let wave = h.0 / ((g_over_rho_w * rho.0).sqrt() + v.0.length());
            let force = (h.0 / a.0.length()).sqrt();
            (numerics.cfl * wave).min(force)
        })
        .reduce(|| f64::INFINITY, f64::min)
        .min(numerics.cfl / numerics.source_rate);
    // On several ranks, the least of them all (E15).
    let limit = ranks.map_or(limit, |ranks| ranks.least(limit));
    let (dt, lands) = landing_step(limit, clock.time, clock.next_stop);
    clock.dt = dt;
    clock.step_start = clock.time;
    clock.step_end = if lands {
        clock.next_stop
    } else {
        clock.time + dt
    };
}

/// What a half-step of the predictor-corrector reads and writes of each column.
pub type KickQuery<'w, 's> = Query<
    'w,
    's,
    (
        &'static Acceleration,
        &'static mut Position,
        &'static mut Velocity,
        &'static mut StepStart,
    ),
    With<FluidColumn>,
>;

/// Predictor: v^{n+1/2} = v^n + dt/2 a^n, x^{n+1/2} = x^n + dt/2 v^n (E9).
pub fn predict_half_step(mut clock: ResMut<SimClock>, mut fluid: KickQuery) {
    let half = 0.5 * clock.dt;
    if let Some((a, mut x, mut v, mut start)) =
        one_table(fluid.contiguous_iter_mut().expect("dense query"))
    {
        (
            a,
            x.bypass_change_detection(),
            v.bypass_change_detection(),
            start.bypass_change_detection(),
        )
            .into_par_iter()
            .with_min_len(MIN_PARALLEL_LEN)
            .for_each(|(a, x, v, start)| {
                *start = StepStart {
                    position: x.0,
                    velocity: v.0,
                };
                x.0 += half * v.0;
                v.0 += half * a.0;
            });
    }
    clock.time = clock.step_start + half;
}

/// Corrector: v^{n+1} = v^n + dt a^{n+1/2}, x^{n+1} = x^n + dt (v^{n+1} + v^n)/2 (E9).
pub fn correct_full_step(mut clock: ResMut<SimClock>, mut fluid: KickQuery) {
    let dt = clock.dt;
    if let Some((a, mut x, mut v, start)) =
        one_table(fluid.contiguous_iter_mut().expect("dense query"))
    {
        (
            a,
            x.bypass_change_detection(),
            v.bypass_change_detection(),
            &*start,
        )
            .into_par_iter()
            .with_min_len(MIN_PARALLEL_LEN)
            .for_each(|(a, x, v, start)| {
                v.0 = start.velocity + dt * a.0;
                x.0 = start.position + 0.5 * dt * (v.0 + start.velocity);
            });
    }
    clock.time = clock.step_end;
    clock.step += 1;
}

/// Carries rho over the half-step just taken with the continuity equation,
/// rho += dt/2 drho/dt, as the warm start of the next solve (E2-E4); the solve then
/// corrects it. A change is held within 10 %: a CFL-limited half-step changes rho by far
/// less where the rate is to be trusted, and a column struck against a wall, whose rate
/// is not, kept a factor 2 and was thrown out of the splash at 17 m/s.
/// Each time the 10 % holds is counted in [`Safeguards`].
pub fn extrapolate_density(
    clock: Res<SimClock>,
    mut safeguards: ResMut<Safeguards>,
    mut fluid: Query<(&DensityRate, &mut Density, &mut Safeguarded), With<FluidColumn>>,
    ranks: Option<Res<Ranks>>,
) {
    let ranks = ranks.as_deref();
    let half = 0.5 * clock.dt;
    let Some((rate, mut rho, mut marks)) =
        one_table(fluid.contiguous_iter_mut().expect("dense query"))
    else {
        return;
    };
    let held = (
        rate,
        rho.bypass_change_detection(),
        marks.bypass_change_detection(),
    )
        .into_par_iter()
        .with_min_len(MIN_PARALLEL_LEN)
        .enumerate()
        .map(|(i, (rate, rho, mark))| {
            let change = half * rate.0;
            let limit = 0.1 * rho.0;
            rho.0 += change.clamp(-limit, limit);
            let held = mark.mark(change.abs() > limit, Safeguarded::WARM_START_LIMIT);
            if Ranks::counts(ranks, i) {
                held
            } else {
                (0, 0)
            }
        })
        .reduce(|| (0, 0), tally);
    safeguards.warm_start_limit.add(held);
}

#[cfg(test)]
mod tests {
    use super::landing_step;

    #[test]
    fn steps_land_on_the_stop_without_slivers() {
        assert_eq!(landing_step(0.1, 0.0, 1.0), (0.1, false));
        assert_eq!(landing_step(0.1, 0.95, 1.0), (0.050000000000000044, true));
        let (dt, lands) = landing_step(0.1, 0.88, 1.0);
        assert!(!lands && (dt - 0.06).abs() < 1e-12);
    }
}
