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
    Acceleration, Alpha, Density, DensityRate, FluidColumn, Mass, Position, SmoothingLength,
    Velocity, WallParticle,
};
use swesph_engine::grid::NeighbourGrid;
use swesph_engine::kernel::KernelAt;
use swesph_engine::resources::Physics;
use swesph_engine::tables::one_table;

/// The state of one particle that E5 reads, with the factors that depend on it alone
/// computed once per evaluation rather than once per pair.
#[derive(Clone, Copy, Debug, Default)]
pub struct PairSide {
    pub x: DVec2,
    pub v: DVec2,
    pub m: f64,
    pub rho: f64,
    pub h: f64,
    /// g / (2 rho_w alpha): the pressure factor of E5.
    pub pressure: f64,
    /// c = sqrt(g d), d = rho / rho_w.
    pub c: f64,
    /// The kernel at this particle's h.
    pub kernel: KernelAt,
}

impl PairSide {
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub fn new(
        physics: &Physics,
        x: DVec2,
        v: DVec2,
        m: f64,
        rho: f64,
        h: f64,
        alpha: f64,
    ) -> Self {
        let (g, rho_w) = (physics.gravity, physics.water_density);
        Self {
            x,
            v,
            m,
            rho,
            h,
            pressure: g / (2.0 * rho_w * alpha),
            c: (g * rho / rho_w).sqrt(),
            kernel: physics.kernel.at(h),
        }
    }
}

/// Pi_ij of E5 for a pair whose (v_i - v_j).(x_i - x_j) is `approach` and whose
/// |x_i - x_j|^2 is `r2`: positive when i and j approach, zero when they separate.
#[inline]
pub fn lax_friedrichs(i: &PairSide, j: &PairSide, approach: f64, r2: f64) -> f64 {
    if approach >= 0.0 {
        return 0.0;
    }
    let c_bar = 0.5 * (i.c + j.c);
    let rho_bar = 0.5 * (i.rho + j.rho);
    let eta = 0.05 * (i.h + j.h);
    -c_bar * approach / (rho_bar * (r2 + eta * eta).sqrt())
}

/// The contributions of neighbour j to t_i (E5), with Pi_ij on fluid pairs
/// (`stabilised`) and not against walls, and to alpha_i drho_i/dt, m_j (v_i - v_j).gradW(h_i)
/// ([`DensityRate`]). gradW = (dW/dr / r) x_ij, so no division by r.
#[inline]
pub fn pair_terms(i: &PairSide, j: &PairSide, stabilised: bool) -> (DVec2, f64) {
    let x_ij = i.x - j.x;
    let r2 = x_ij.length_squared();
    let r = r2.sqrt();
    let approach = (i.v - j.v).dot(x_ij);
    let pi = if stabilised {
        lax_friedrichs(i, j, approach, r2)
    } else {
        0.0
    };
    let f_j = j.kernel.dw_dr_over_r(r);
    let f_i = i.kernel.dw_dr_over_r(r);
    let scale = (j.pressure + 0.5 * pi) * f_j + (i.pressure + 0.5 * pi) * f_i;
    ((j.m * scale) * x_ij, j.m * approach * f_i)
}

/// Whether i and j are out of each other's support: then both kernel gradients vanish.
#[inline]
fn apart(i: &PairSide, j: &PairSide) -> bool {
    (i.x - j.x).length_squared() >= i.kernel.support_sq.max(j.kernel.support_sq)
}

/// The sums of [`pair_terms`] over one neighbour list of particle i.
#[inline]
fn sum_pairs(me: &PairSide, others: &[PairSide], list: &[u32], stabilised: bool) -> (DVec2, f64) {
    let (mut t, mut compression) = (DVec2::ZERO, 0.0);
    for &j in list {
        let other = &others[j as usize];
        if !apart(me, other) {
            let (t_ij, c_ij) = pair_terms(me, other, stabilised);
            t += t_ij;
            compression += c_ij;
        }
    }
    (t, compression)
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
        &'static mut DensityRate,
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

/// Per-particle factors of the fluid and the walls, kept between evaluations.
#[derive(Default)]
pub struct Sides {
    fluid: Vec<PairSide>,
    walls: Vec<PairSide>,
}

/// Sets the acceleration of every fluid column to -t_i (E5, flat bed) and its
/// [`DensityRate`] from the same pairs.
pub fn compute_momentum(
    physics: Res<Physics>,
    grid: Res<NeighbourGrid>,
    mut fluid: FluidMomentumQuery,
    walls: WallMomentumQuery,
    mut sides: Local<Sides>,
) {
    let Some((x, v, m, rho, h, alpha, mut acc, mut rate)) =
        one_table(fluid.contiguous_iter_mut().expect("dense query"))
    else {
        return;
    };
    let (wx, wv, wm, wrho, wh, walpha) =
        one_table(walls.contiguous_iter().expect("dense query")).unwrap_or_default();
    let physics = &*physics;
    let Sides {
        fluid: fluid_sides,
        walls: wall_sides,
    } = &mut *sides;
    fluid_sides.resize(x.len(), PairSide::default());
    fluid_sides
        .par_iter_mut()
        .enumerate()
        .for_each(|(j, side)| {
            *side = PairSide::new(
                physics, x[j].0, v[j].0, m[j].0, rho[j].0, h[j].0, alpha[j].0,
            );
        });
    wall_sides.resize(wx.len(), PairSide::default());
    wall_sides.par_iter_mut().enumerate().for_each(|(k, side)| {
        *side = PairSide::new(
            physics,
            wx[k].0,
            wv[k].0,
            wm[k].0,
            wrho[k].0,
            wh[k].0,
            walpha[k].0,
        );
    });
    let (fluid_sides, wall_sides) = (&*fluid_sides, &*wall_sides);
    (&mut *acc, &mut *rate)
        .into_par_iter()
        .enumerate()
        .for_each(|(i, (acc_i, rate_i))| {
            let me = &fluid_sides[i];
            let (t_fluid, c_fluid) = sum_pairs(me, fluid_sides, grid.fluid_fluid.of(i), true);
            let (t_walls, c_walls) = sum_pairs(me, wall_sides, grid.fluid_wall.of(i), false);
            let (t, compression) = (t_fluid + t_walls, c_fluid + c_walls);
            acc_i.0 = -t;
            rate_i.0 = compression / alpha[i].0;
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn side(x: f64, v: f64) -> PairSide {
        let physics = Physics::new(1, 9.81);
        PairSide::new(
            &physics,
            DVec2::new(x, 0.0),
            DVec2::new(v, 0.0),
            1.0,
            5.0,
            0.012,
            1.0,
        )
    }

    #[test]
    fn pair_terms_are_antisymmetric_and_repulsive() {
        let (a, b) = (side(0.0, 0.1), side(0.01, -0.1));
        let (t_ab, c_ab) = pair_terms(&a, &b, true);
        let (t_ba, c_ba) = pair_terms(&b, &a, true);
        assert_eq!(t_ab, -t_ba);
        // dv/dt = -t pushes a (left of b) to the left.
        assert!(-t_ab.x < 0.0);
        // An approaching pair compresses both (equal h and mass: equal rates).
        assert!(c_ab > 0.0 && c_ab == c_ba, "{c_ab} {c_ba}");
        // Pi_ij only for an approaching pair, the same from either side.
        let pi = lax_friedrichs(&a, &b, (a.v - b.v).dot(a.x - b.x), 1e-4);
        assert!(pi > 0.0 && pi == lax_friedrichs(&b, &a, (b.v - a.v).dot(b.x - a.x), 1e-4));
        let (c, d) = (side(0.0, -0.1), side(0.01, 0.1));
        assert_eq!(
            lax_friedrichs(&c, &d, (c.v - d.v).dot(c.x - d.x), 1e-4),
            0.0
        );
        assert!(pair_terms(&c, &d, true).1 < 0.0);
    }
}
