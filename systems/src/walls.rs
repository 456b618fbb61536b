//! Stage 4: wall boundary particles take their depth and velocity from the fluid (E8),
//! by a Shepard-normalised scatter sum with each fluid particle's own h_j:
//! rho_w = sum_j rho_j W(r, h_j) V_j / sum_j W(r, h_j) V_j,
//! v_w = -sum_j v_j W(r, h_j) V_j / sum_j W(r, h_j) V_j (mirrored: no slip),
//! with V_j = m_j / rho_j; the wall's mass is then rho_w V (method.md notes the source's
//! typo m = rho/V; its normalisation "W / sum W" is read as the Shepard sum over W V_j,
//! the form that returns a density). The method leaves the wall's alpha (E4) open: it is
//! extrapolated the same way, so that E5 weighs a wall particle as it would the fluid it
//! stands in for (alpha = 1 against an uncalibrated lattice value near 0.93 pushes still
//! water off the walls).

use bevy_ecs::prelude::*;
use glam::DVec2;
use rayon::prelude::*;
use swesph_engine::components::{
    Alpha, Density, FluidColumn, Mass, Position, Safeguarded, SphState, StepStart, Velocity,
    Volume, WallParticle, tally,
};
use swesph_engine::grid::NeighbourGrid;
use swesph_engine::parallel::MIN_PARALLEL_LEN;
use swesph_engine::resources::{Physics, Safeguards, WallGeometry};
use swesph_engine::tables::one_table;

use crate::distributed::Ranks;

/// What E8 reads of each column.
pub type FluidStateQuery<'w, 's> = Query<'w, 's, SphState, With<FluidColumn>>;

/// What E8 writes to each wall particle.
pub type WallStateQuery<'w, 's> = Query<
    'w,
    's,
    (
        &'static Position,
        &'static Volume,
        &'static mut Velocity,
        &'static mut Mass,
        &'static mut Density,
        &'static mut Alpha,
    ),
    (With<WallParticle>, Without<FluidColumn>),
>;

/// Extrapolates depth, velocity, alpha and mass onto every wall particle (E8).
pub fn extrapolate_wall_particles(
    physics: Res<Physics>,
    grid: Res<NeighbourGrid>,
    fluid: FluidStateQuery,
    mut walls: WallStateQuery,
) {
    let Some((wx, volume, mut wv, mut wm, mut wrho, mut walpha)) =
        one_table(walls.contiguous_iter_mut().expect("dense query"))
    else {
        return;
    };
    let (x, v, m, rho, h, alpha) =
        one_table(fluid.contiguous_iter().expect("dense query")).unwrap_or_default();
    let kernel = physics.kernel;
    (
        wv.bypass_change_detection(),
        wm.bypass_change_detection(),
        wrho.bypass_change_detection(),
        walpha.bypass_change_detection(),
    )
        .into_par_iter()
        .with_min_len(MIN_PARALLEL_LEN)
        .enumerate()
        .for_each(|(k, (v_k, m_k, rho_k, alpha_k))| {
            let (mut weight, mut mass, mut momentum, mut alpha_sum) = (0.0, 0.0, DVec2::ZERO, 0.0);
            for &j in grid.wall_fluid.of(k) {
                let j = j as usize;
                let w = kernel.w((wx[k].0 - x[j].0).length(), h[j].0);
                let wv_j = w * m[j].0 / rho[j].0;
                weight += wv_j;
                mass += w * m[j].0;
                momentum += wv_j * v[j].0;
                alpha_sum += wv_j * alpha[j].0;
            }
            if weight > 0.0 {
                rho_k.0 = mass / weight;
                v_k.0 = -momentum / weight;
                alpha_k.0 = alpha_sum / weight;
            } else {
                rho_k.0 = 0.0;
                v_k.0 = DVec2::ZERO;
                alpha_k.0 = 1.0;
            }
            m_k.0 = rho_k.0 * volume[k].0;
        });
}

/// What the wall contact reads and moves of each column.
pub type ContactQuery<'w, 's> = Query<
    'w,
    's,
    (
        &'static StepStart,
        &'static Mass,
        &'static mut Position,
        &'static mut Velocity,
        &'static mut Safeguarded,
    ),
    With<FluidColumn>,
>;

/// What the contact did to one column in one step: m |v - v'| (kg m/s) and
/// m (|v|^2 - |v'|^2) / 2 (J), summed afterwards in column order.
type Removed = (f64, f64);

/// Keeps fluid out of walls: a column whose path in the step entered a wall (it ends
/// inside one, or beyond a thin one it crossed; the path is searched at
/// [`WallGeometry::stride`]) is put back outside the face it crossed, as far from that
/// face as it was at the start of the step (at least twice the clearance of
/// [`WallGeometry::containing`]), and the part of its velocity into the wall (relative to
/// the wall's own) is removed: an inelastic contact that leaves the motion along the wall
/// alone. The face is found where the straight path from the step's start enters the
/// wall (bisection), not as the face nearest to the column, which near a thin wall's end
/// can be another face. Holding the start's normal distance, rather than placing the
/// column on the face, keeps columns that arrive one behind another from landing on one
/// point. E8's wall particles push fluid away by the pressure of the depth they mirror,
/// which a thin, fast sheet does not have: without this, dam-break tips went through
/// 0.1 m walls, and a 1-D tip crossed a wall three particles thick in one step (a random
/// scene) before the path was searched. A column still inside after a few faces (a
/// corner between walls) goes back to where the step started, at rest. Both are counted
/// in [`Safeguards`], with the momentum and kinetic energy they removed (summed in column
/// order, so that the figure does not depend on the threads).
pub fn keep_fluid_out_of_walls(
    walls: Res<WallGeometry>,
    mut fluid: ContactQuery,
    mut safeguards: ResMut<Safeguards>,
    mut removed: Local<Vec<Removed>>,
    ranks: Option<Res<Ranks>>,
) {
    let ranks = ranks.as_deref();
    let Some((start, m, mut x, mut v, mut marks)) =
        one_table(fluid.contiguous_iter_mut().expect("dense query"))
    else {
        return;
    };
    removed.clear();
    removed.resize(start.len(), (0.0, 0.0));
    let ((pushes, new_pushed), (resets, new_reset)) = (
        start,
        m,
        x.bypass_change_detection(),
        v.bypass_change_detection(),
        marks.bypass_change_detection(),
        &mut *removed,
    )
        .into_par_iter()
        .with_min_len(MIN_PARALLEL_LEN)
        .enumerate()
        .map(|(i, (start, m, x, v, mark, removed))| {
            let before = v.0;
            let (pushed, reset) = push_out_of_walls(&walls, start, x, v);
            let counted = Ranks::counts(ranks, i);
            *removed = if counted {
                (
                    m.0 * (before - v.0).length(),
                    0.5 * m.0 * (before.length_squared() - v.0.length_squared()),
                )
            } else {
                (0.0, 0.0)
            };
            let acted = (
                mark.mark(pushed, Safeguarded::WALL_CONTACT),
                mark.mark(reset, Safeguarded::WALL_CONTACT_RESET),
            );
            if counted { acted } else { ((0, 0), (0, 0)) }
        })
        .reduce(
            || ((0, 0), (0, 0)),
            |a, b| (tally(a.0, b.0), tally(a.1, b.1)),
        );
    safeguards.wall_contact.add((pushes, new_pushed));
    safeguards.wall_contact_reset.add((resets, new_reset));
    let acted = pushes + resets > 0;
    // On several ranks every rank adds every rank's in global order, as one process does.
    let removed = match ranks {
        None if acted => removed.clone(),
        Some(ranks) if ranks.any(acted) => ranks.in_global_order(&removed),
        _ => return,
    };
    for (momentum, energy) in removed {
        safeguards.contact_momentum_removed += momentum;
        safeguards.contact_energy_removed += energy;
    }
}

/// The contact on one column, as [`keep_fluid_out_of_walls`] describes it: whether it
/// pushed the column out, and whether it had to put it back at its start, at rest.
fn push_out_of_walls(
    walls: &WallGeometry,
    start: &StepStart,
    x: &mut Position,
    v: &mut Velocity,
) -> (bool, bool) {
    let mut pushed = false;
    for _ in 0..4 {
        let Some(hit) = walls.first_inside(start.position, x.0) else {
            return (pushed, false);
        };
        let entry = entry_point(walls, start.position, hit);
        let Some(wall) = walls.containing(entry) else {
            return (pushed, false);
        };
        pushed = true;
        let (face, normal) = walls.nearest_exit(wall, entry);
        // At least twice the clearance that `containing` allows, so that the rounding of
        // this move cannot leave it an ulp inside: where two walls touch, the seam
        // between them is only 2 clearances wide, and a column put back at exactly one
        // clearance out of one came out an ulp inside the other (a random scene).
        let gap = (start.position - face)
            .dot(normal)
            .max(2.0 * walls.clearance);
        x.0 += ((face - x.0).dot(normal) + gap) * normal;
        let into = (v.0 - walls.velocity(wall)).dot(normal);
        if into < 0.0 {
            v.0 -= into * normal;
        }
    }
    if walls.first_inside(start.position, x.0).is_some() {
        x.0 = start.position;
        v.0 = DVec2::ZERO;
        return (pushed, true);
    }
    (pushed, false)
}

/// The first point inside a wall on the segment from `from` to `to` (inside a wall), to
/// within 1e-9 of the segment's length; `to` itself when `from` is inside a wall too.
fn entry_point(walls: &WallGeometry, from: DVec2, to: DVec2) -> DVec2 {
    if walls.containing(from).is_some() {
        return to;
    }
    let (mut outside, mut inside) = (0.0, 1.0);
    for _ in 0..30 {
        let mid = 0.5 * (outside + inside);
        if walls.containing(from + mid * (to - from)).is_some() {
            inside = mid;
        } else {
            outside = mid;
        }
    }
    from + inside * (to - from)
}
