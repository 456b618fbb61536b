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
    Alpha, Density, FluidColumn, Mass, Position, SmoothingLength, Velocity, Volume, WallParticle,
};
use swesph_engine::grid::NeighbourGrid;
use swesph_engine::resources::Physics;
use swesph_engine::tables::one_table;

pub type FluidStateQuery<'w, 's> = Query<
    'w,
    's,
    (
        &'static Position,
        &'static Velocity,
        &'static Mass,
        &'static Density,
        &'static SmoothingLength,
        &'static Alpha,
    ),
    With<FluidColumn>,
>;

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
    (&mut *wv, &mut *wm, &mut *wrho, &mut *walpha)
        .into_par_iter()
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
