//! Bed friction by Manning's formula (E7), S_f = -g n^2 |v| v / d^(4/3), integrated
//! point-implicitly after the corrector: v <- v / (1 + dt g n^2 |v| / d^(4/3)). The factor
//! only damps, so the update is stable however thin the water (d -> 0 at wet/dry fronts).

use bevy_ecs::prelude::*;
use rayon::prelude::*;
use swesph_engine::bed::BedGrid;
use swesph_engine::components::{BedParticle, Density, FluidColumn, Manning, Position, Velocity};
use swesph_engine::parallel::MIN_PARALLEL_LEN;
use swesph_engine::resources::{Physics, SimClock};
use swesph_engine::tables::one_table;

/// The bed particles' Manning coefficients.
pub type BedManningQuery<'w, 's> =
    Query<'w, 's, &'static Manning, (With<BedParticle>, Without<FluidColumn>)>;

/// Each column's position and Manning coefficient, sampled from the bed.
pub type FluidManningQuery<'w, 's> = Query<
    'w,
    's,
    (&'static Position, &'static mut Manning),
    (With<FluidColumn>, Without<BedParticle>),
>;

/// n at every column from a roughness map on the bed particles: the Shepard sum (E6).
pub fn sample_manning(grid: Res<BedGrid>, bed: BedManningQuery, mut fluid: FluidManningQuery) {
    let Some(n_bed) = one_table(bed.contiguous_iter().expect("dense query")) else {
        return;
    };
    if let Some((x, mut n)) = one_table(fluid.contiguous_iter_mut().expect("dense query")) {
        (x, n.bypass_change_detection())
            .into_par_iter()
            .with_min_len(MIN_PARALLEL_LEN)
            .for_each(|(x, n)| {
                // Off the bed the run stops at the bed sampling; keep the last n till then.
                if let Some(value) = grid.shepard(x.0, |k| n_bed[k].0) {
                    n.0 = value;
                }
            });
    }
}

/// What the friction update (E7) reads and writes of each column.
pub type FrictionQuery<'w, 's> =
    Query<'w, 's, (&'static Manning, &'static Density, &'static mut Velocity), With<FluidColumn>>;

/// The implicit Manning update of v^{n+1} (E7).
pub fn apply_manning_friction(
    physics: Res<Physics>,
    clock: Res<SimClock>,
    mut fluid: FrictionQuery,
) {
    let g_dt = physics.gravity * clock.dt;
    let rho_w = physics.water_density;
    if let Some((n, rho, mut v)) = one_table(fluid.contiguous_iter_mut().expect("dense query")) {
        (n, rho, v.bypass_change_detection())
            .into_par_iter()
            .with_min_len(MIN_PARALLEL_LEN)
            .for_each(|(n, rho, v)| {
                let depth = rho.0 / rho_w;
                let k = g_dt * n.0 * n.0 * v.0.length() / depth.powf(4.0 / 3.0);
                v.0 /= 1.0 + k;
            });
    }
}
