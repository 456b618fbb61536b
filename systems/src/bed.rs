//! The bed under the columns: stage 5 samples it (E6), stage 7 adds its slope term to the
//! momentum equation, in one of two models chosen by the scene (E5):
//! - classical shallow water: dv/dt = -t - g grad b;
//! - bed-following (Rodriguez-Paz & Bonet 2005):
//!   dv/dt = -t - [(g + v . k v - t . grad b) / (1 + grad b . grad b)] grad b.
//!
//! Both read t_i from the acceleration that stage 6 set (a = -t), so they run before any
//! source term adds to it.

use bevy_ecs::prelude::*;
use rayon::prelude::*;
use swesph_engine::bed::BedFit;
use swesph_engine::components::{
    Acceleration, BedParticle, BedSample, FluidColumn, Position, Velocity,
};
use swesph_engine::parallel::MIN_PARALLEL_LEN;
use swesph_engine::resources::{Instability, Physics, SimClock};
use swesph_engine::tables::one_table;

/// What the bed sampling (E6) reads and writes of each column.
pub type BedSampleQuery<'w, 's> = Query<
    'w,
    's,
    (&'static Position, &'static mut BedSample),
    (With<FluidColumn>, Without<BedParticle>),
>;

/// b, grad b and k at every column from the bed particles' fit (E6). A column outside
/// the bed particles has left the bed, and the run stops.
pub fn sample_bed(
    mut instability: ResMut<Instability>,
    fit: Res<BedFit>,
    clock: Res<SimClock>,
    mut fluid: BedSampleQuery,
) {
    let Some((x, mut sample)) = one_table(fluid.contiguous_iter_mut().expect("dense query")) else {
        return;
    };
    let outside = (x, sample.bypass_change_detection())
        .into_par_iter()
        .with_min_len(MIN_PARALLEL_LEN)
        .enumerate()
        .filter_map(|(i, (x, sample))| match fit.at(x.0) {
            Some(point) => {
                sample.0 = point;
                None
            }
            None => Some((i, x.0)),
        })
        .min_by_key(|(i, _)| *i);
    if let Some((i, at)) = outside {
        let (lo, hi) = fit.grid.bounds();
        instability.report(|| {
            format!(
                "fluid particle {i} at ({:.4}, {:.4}) m left the bed at t = {:.6} s: the bed particles cover x {:.3} to {:.3} m, y {:.3} to {:.3} m; widen bed.extent",
                at.x, at.y, clock.time, lo.x, hi.x, lo.y, hi.y
            )
        });
    }
}

/// What the bed-slope term (E5) reads and adds to of each column.
pub type BedForceQuery<'w, 's> = Query<
    'w,
    's,
    (
        &'static Velocity,
        &'static BedSample,
        &'static mut Acceleration,
    ),
    With<FluidColumn>,
>;

/// The classical bed-slope term: a += -g grad b.
pub fn add_classical_bed_slope(physics: Res<Physics>, mut fluid: BedForceQuery) {
    let g = physics.gravity;
    if let Some((_, bed, mut a)) = one_table(fluid.contiguous_iter_mut().expect("dense query")) {
        (bed, a.bypass_change_detection())
            .into_par_iter()
            .with_min_len(MIN_PARALLEL_LEN)
            .for_each(|(bed, a)| a.0 -= g * bed.0.gradient);
    }
}

/// The bed-following term of E5: a += -[(g + v . k v - t . grad b) / (1 + |grad b|^2)] grad b,
/// with t = -a on entry.
pub fn add_bed_following_slope(physics: Res<Physics>, mut fluid: BedForceQuery) {
    let g = physics.gravity;
    if let Some((v, bed, mut a)) = one_table(fluid.contiguous_iter_mut().expect("dense query")) {
        (v, bed, a.bypass_change_detection())
            .into_par_iter()
            .with_min_len(MIN_PARALLEL_LEN)
            .for_each(|(v, bed, a)| {
                let grad = bed.0.gradient;
                let t = -a.0;
                let centripetal = v.0.dot(bed.0.curvature * v.0);
                a.0 -= ((g + centripetal - t.dot(grad)) / (1.0 + grad.length_squared())) * grad;
            });
    }
}
