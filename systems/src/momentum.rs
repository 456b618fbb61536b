//! Stage 6: the momentum equation on a flat bed, dv_i/dt = -t_i (E5), with
//! t_i = sum_j m_j [ (g/(2 rho_w alpha_j) + Pi_ij/2) gradW(r_ij, h_j)
//!                 + (g/(2 rho_w alpha_i) + Pi_ij/2) gradW(r_ij, h_i) ]
//! and the Lax-Friedrichs-type term of Ata & Soulaimani,
//! Pi_ij = -cbar_ij (v_i - v_j).(x_i - x_j) / (rhobar_ij sqrt(r_ij^2 + eta^2)),
//! eta = 0.1 hbar_ij, c = sqrt(g d). Pi acts only on approaching pairs and not against
//! wall particles, as in PySPH's SWE module. On all pairs it is 2.8x less accurate on
//! the 1-D dam breaks at 5 mm (relative L1 0.354 % against 0.127 % for Ritter, 0.192 %
//! against 0.068 % for Stoker), as the prototype of method.md also found.
//! The bed terms of E5 are added by the bed stage, not here.

use bevy_ecs::prelude::*;
use glam::DVec2;
use rayon::prelude::*;
use swesph_engine::components::{
    Acceleration, Alpha, Density, FluidColumn, Mass, Position, SmoothingLength, Velocity,
    WallParticle,
};
use swesph_engine::grid::NeighbourGrid;
use swesph_engine::kernel::Wendland;
use swesph_engine::resources::Physics;
use swesph_engine::tables::one_table;

/// The state of one particle that E5 reads.
#[derive(Clone, Copy, Debug)]
pub struct PairSide {
    pub x: DVec2,
    pub v: DVec2,
    pub m: f64,
    pub rho: f64,
    pub h: f64,
    pub alpha: f64,
}

/// Pi_ij of E5: positive when i and j approach, zero when they separate.
#[inline]
pub fn lax_friedrichs(i: &PairSide, j: &PairSide, g: f64, rho_w: f64) -> f64 {
    let x_ij = i.x - j.x;
    let approach = (i.v - j.v).dot(x_ij);
    if approach >= 0.0 {
        return 0.0;
    }
    let c_bar = 0.5 * ((g * i.rho / rho_w).sqrt() + (g * j.rho / rho_w).sqrt());
    let rho_bar = 0.5 * (i.rho + j.rho);
    let eta = 0.05 * (i.h + j.h);
    -c_bar * approach / (rho_bar * (x_ij.length_squared() + eta * eta).sqrt())
}

/// The contribution of neighbour j to t_i (E5), for a given Pi_ij.
#[inline]
pub fn pair_term(kernel: &Wendland, i: &PairSide, j: &PairSide, pi: f64, g_half: f64) -> DVec2 {
    let x_ij = i.x - j.x;
    let r = x_ij.length();
    if r == 0.0 {
        return DVec2::ZERO;
    }
    let dw_j = kernel.dw_dr(r, j.h);
    let dw_i = kernel.dw_dr(r, i.h);
    let scale = (g_half / j.alpha + 0.5 * pi) * dw_j + (g_half / i.alpha + 0.5 * pi) * dw_i;
    (j.m * scale / r) * x_ij
}

pub type FluidMomentumQuery<'w, 's> = Query<
    'w,
    's,
    (
        &'static Position,
        &'static Velocity,
        &'static Mass,
        &'static Density,
        &'static SmoothingLength,
        &'static Alpha,
        &'static mut Acceleration,
    ),
    With<FluidColumn>,
>;

pub type WallMomentumQuery<'w, 's> = Query<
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
    (With<WallParticle>, Without<FluidColumn>),
>;

/// Sets the acceleration of every fluid column to -t_i (E5, flat bed).
pub fn compute_momentum(
    physics: Res<Physics>,
    grid: Res<NeighbourGrid>,
    mut fluid: FluidMomentumQuery,
    walls: WallMomentumQuery,
) {
    let Some((x, v, m, rho, h, alpha, mut acc)) =
        one_table(fluid.contiguous_iter_mut().expect("dense query"))
    else {
        return;
    };
    let (wx, wv, wm, wrho, wh, walpha) =
        one_table(walls.contiguous_iter().expect("dense query")).unwrap_or_default();
    let fluid_side = |j: usize| PairSide {
        x: x[j].0,
        v: v[j].0,
        m: m[j].0,
        rho: rho[j].0,
        h: h[j].0,
        alpha: alpha[j].0,
    };
    let wall_side = |k: usize| PairSide {
        x: wx[k].0,
        v: wv[k].0,
        m: wm[k].0,
        rho: wrho[k].0,
        h: wh[k].0,
        alpha: walpha[k].0,
    };
    let kernel = physics.kernel;
    let g = physics.gravity;
    let rho_w = physics.water_density;
    let g_half = g / (2.0 * rho_w);
    acc.par_iter_mut().enumerate().for_each(|(i, acc_i)| {
        let me = fluid_side(i);
        let mut t = DVec2::ZERO;
        for &j in grid.fluid_fluid.of(i) {
            let other = fluid_side(j as usize);
            let pi = lax_friedrichs(&me, &other, g, rho_w);
            t += pair_term(&kernel, &me, &other, pi, g_half);
        }
        for &k in grid.fluid_wall.of(i) {
            t += pair_term(&kernel, &me, &wall_side(k as usize), 0.0, g_half);
        }
        acc_i.0 = -t;
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn side(x: f64, v: f64) -> PairSide {
        PairSide {
            x: DVec2::new(x, 0.0),
            v: DVec2::new(v, 0.0),
            m: 1.0,
            rho: 5.0,
            h: 0.012,
            alpha: 1.0,
        }
    }

    #[test]
    fn pair_terms_are_antisymmetric_and_repulsive() {
        let k = Wendland::new(1);
        let (a, b) = (side(0.0, 0.1), side(0.01, -0.1));
        let pi = lax_friedrichs(&a, &b, 9.81, 1000.0);
        assert!(pi > 0.0, "approaching pair: Pi = {pi}");
        assert_eq!(lax_friedrichs(&b, &a, 9.81, 1000.0), pi);
        let t_ab = pair_term(&k, &a, &b, pi, 9.81 / 2000.0);
        let t_ba = pair_term(&k, &b, &a, pi, 9.81 / 2000.0);
        assert_eq!(t_ab, -t_ba);
        // dv/dt = -t pushes a (left of b) to the left.
        assert!(-t_ab.x < 0.0);
        assert_eq!(
            lax_friedrichs(&side(0.0, -0.1), &side(0.01, 0.1), 9.81, 1000.0),
            0.0
        );
    }
}
