//! Stage 6: the momentum equation on a flat bed, dv_i/dt = -t_i (E5), with
//! t_i = sum_j m_j [ (g/(2 rho_w alpha_j) + Pi_ij/2) gradW(r_ij, h_j)
//!                 + (g/(2 rho_w alpha_i) + Pi_ij/2) gradW(r_ij, h_i) ]
//! and the Lax-Friedrichs-type term of Ata & Soulaimani,
//! Pi_ij = -cbar_ij (v_i - v_j).(x_i - x_j) / (rhobar_ij sqrt(r_ij^2 + eta^2)),
//! eta = 0.1 hbar_ij, c = sqrt(g d). Pi acts only on approaching pairs and not against
//! wall particles, as in PySPH's SWE module. On all pairs it was 2.8x less accurate on
//! the 1-D dam breaks at 5 mm when measured (docs/validation.md, "Dam breaks"), as the
//! prototype of method.md also found.
//! A wall pair takes its distance as no less than half the walls' spacing, as in the
//! density sum (E8).
//! The bed terms of E5 are added by the bed stage, not here.

use bevy_ecs::prelude::*;
use glam::DVec2;
use rayon::prelude::*;
use swesph_engine::components::{
    Acceleration, Alpha, Density, DensityRate, FluidColumn, Mass, Position, SmoothingLength,
    SphState, Velocity, WallParticle,
};
use swesph_engine::grid::NeighbourGrid;
use swesph_engine::kernel::{KernelAt, dw_dr_over_r_x4, sum_lanes};
use swesph_engine::parallel::MIN_PARALLEL_LEN;
use swesph_engine::resources::Physics;
use swesph_engine::scene::Discretisation;
use swesph_engine::tables::one_table;
use wide::f64x4;

/// The state of one particle that E5 reads, with the factors that depend on it alone
/// computed once per evaluation rather than once per pair.
#[derive(Clone, Copy, Debug, Default)]
pub struct PairSide {
    /// x (m).
    pub x: DVec2,
    /// v (m/s).
    pub v: DVec2,
    /// m (kg).
    pub m: f64,
    /// rho (kg/m^2).
    pub rho: f64,
    /// h (m).
    pub h: f64,
    /// g / (2 rho_w alpha): the pressure factor of E5.
    pub pressure: f64,
    /// c = sqrt(g d), d = rho / rho_w.
    pub c: f64,
    /// The kernel at this particle's h.
    pub kernel: KernelAt,
}

impl PairSide {
    /// The side of a particle of this state, with its pressure factor, wave speed and kernel.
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

/// Whether i and j are out of each other's support: then both kernel gradients vanish.
#[inline]
fn apart(i: &PairSide, j: &PairSide) -> bool {
    (i.x - j.x).length_squared() >= i.kernel.support_sq.max(j.kernel.support_sq)
}

/// List entries within the support are gathered this many at a time before their
/// vector sums: a stack buffer, so the step allocates nothing. A multiple of 4, and
/// above the 18 or so of a 2-D list, whose groups then run back to back once gathered
/// (8 interleaved gathering and summing: forces 5 % slower on the radial dam break).
const NEAR: usize = 32;

/// Which particles a neighbour list holds, and so how their pairs are summed.
#[derive(Clone, Copy, Debug)]
enum Against {
    /// Fluid columns: Pi_ij acts on approaching pairs.
    Fluid,
    /// Wall particles: no Pi_ij, and the distance taken as no less than `nearest`
    /// ([`crate::density::wall_nearest`]).
    Walls { nearest: f64 },
}

/// Four partial sums of t_i and of alpha_i drho_i/dt.
#[derive(Default)]
struct PairSums {
    tx: f64x4,
    ty: f64x4,
    compression: f64x4,
}

impl PairSums {
    /// Adds the contributions of four neighbours j, one per lane, as vector operations
    /// (AVX2 where the build has it): to t_i (E5), with Pi_ij on fluid pairs and
    /// not against walls, and to alpha_i drho_i/dt,
    /// m_j (v_i - v_j).gradW(r_ij, h_i) ([`DensityRate`]). gradW = (dW/dr / r) x_ij, so
    /// there is no division by r, and i itself as a neighbour adds exact zeros.
    #[inline(always)]
    fn add_four(&mut self, me: &PairSide, o: &[&PairSide; 4], against: Against) {
        let splat = f64x4::splat;
        // Four plain loads a field: through `o.map(f)` the forces ran 9-12 % slower.
        let lanes =
            |f: fn(&PairSide) -> f64| f64x4::from_array([f(o[0]), f(o[1]), f(o[2]), f(o[3])]);
        let dx = splat(me.x.x) - lanes(|s| s.x.x);
        let dy = splat(me.x.y) - lanes(|s| s.x.y);
        let r2 = dx * dx + dy * dy;
        let r = match against {
            Against::Fluid => r2.sqrt(),
            Against::Walls { nearest } => r2.sqrt().max(splat(nearest)),
        };
        let approach =
            (splat(me.v.x) - lanes(|s| s.v.x)) * dx + (splat(me.v.y) - lanes(|s| s.v.y)) * dy;
        // Pi_ij, positive when i and j approach; min(approach, 0) makes it zero for a
        // separating pair without a branch.
        let pi = if let Against::Fluid = against {
            let c_bar = splat(0.5) * (splat(me.c) + lanes(|s| s.c));
            let rho_bar = splat(0.5) * (splat(me.rho) + lanes(|s| s.rho));
            let eta = splat(0.05) * (splat(me.h) + lanes(|s| s.h));
            -c_bar * approach.min(splat(0.0)) / (rho_bar * (r2 + eta * eta).sqrt())
        } else {
            splat(0.0)
        };
        let f_j = dw_dr_over_r_x4(lanes(|s| s.kernel.inv_h), lanes(|s| s.kernel.a), r);
        let f_i = dw_dr_over_r_x4(splat(me.kernel.inv_h), splat(me.kernel.a), r);
        let m = lanes(|s| s.m);
        let half_pi = splat(0.5) * pi;
        let scale =
            m * ((lanes(|s| s.pressure) + half_pi) * f_j + (splat(me.pressure) + half_pi) * f_i);
        self.tx += scale * dx;
        self.ty += scale * dy;
        self.compression += m * approach * f_i;
    }
}

/// The sums of t_i and alpha_i drho_i/dt over one neighbour list of particle i. The
/// entries within the support are gathered in list order, then summed four at a time
/// ([`PairSums::add_four`]) in four partial sums, added in a fixed order; the last group
/// of four is filled up with i itself, which adds exact zeros (x_ij = 0). The entries
/// beyond the support never enter, so the sums depend on the interacting pairs alone,
/// not on what else the list held when it was built (resume stays bit-exact).
#[inline]
fn sum_pairs(me: &PairSide, others: &[PairSide], list: &[u32], against: Against) -> (DVec2, f64) {
    if list.is_empty() {
        return (DVec2::ZERO, 0.0);
    }
    let mut sums = PairSums::default();
    let mut near = [me; NEAR];
    let mut n = 0;
    let add = |near: &[&PairSide], sums: &mut PairSums| {
        for four in near.as_chunks::<4>().0 {
            sums.add_four(me, four, against);
        }
    };
    for &j in list {
        let other = &others[j as usize];
        near[n] = other;
        n += !apart(me, other) as usize;
        if n == NEAR {
            add(&near, &mut sums);
            n = 0;
        }
    }
    let filled = n.next_multiple_of(4);
    near[n..filled].fill(me);
    add(&near[..filled], &mut sums);
    (
        DVec2::new(sum_lanes(sums.tx), sum_lanes(sums.ty)),
        sum_lanes(sums.compression),
    )
}

/// What E5 reads and writes of each column (its acceleration and density rate).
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

/// What E5 reads of each wall particle.
pub type WallMomentumQuery<'w, 's> =
    Query<'w, 's, SphState, (With<WallParticle>, Without<FluidColumn>)>;

/// Per-particle factors of the fluid and the walls, kept between evaluations.
#[derive(Default)]
pub struct Sides {
    fluid: Vec<PairSide>,
    walls: Vec<PairSide>,
}

/// The columns of one particle table that E5 reads.
type SideColumns<'a> = (
    &'a [Position],
    &'a [Velocity],
    &'a [Mass],
    &'a [Density],
    &'a [SmoothingLength],
    &'a [Alpha],
);

/// Makes the per-particle factors of one particle table.
fn fill_sides(sides: &mut Vec<PairSide>, physics: &Physics, columns: SideColumns) {
    let (x, v, m, rho, h, alpha) = columns;
    sides.resize(x.len(), PairSide::default());
    (&mut **sides, x, v, m, rho, h, alpha)
        .into_par_iter()
        .with_min_len(MIN_PARALLEL_LEN)
        .for_each(|(side, x, v, m, rho, h, alpha)| {
            *side = PairSide::new(physics, x.0, v.0, m.0, rho.0, h.0, alpha.0);
        });
}

/// Sets the acceleration of every fluid column to -t_i (E5, flat bed) and its
/// [`DensityRate`] from the same pairs.
pub fn compute_momentum(
    physics: Res<Physics>,
    grid: Res<NeighbourGrid>,
    mut fluid: FluidMomentumQuery,
    walls: WallMomentumQuery,
    lattice: Res<Discretisation>,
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
    fill_sides(fluid_sides, physics, (x, v, m, rho, h, alpha));
    fill_sides(wall_sides, physics, (wx, wv, wm, wrho, wh, walpha));
    let (fluid_sides, wall_sides) = (&*fluid_sides, &*wall_sides);
    let walls = Against::Walls {
        nearest: crate::density::wall_nearest(&lattice),
    };
    (
        acc.bypass_change_detection(),
        rate.bypass_change_detection(),
        fluid_sides,
        alpha,
    )
        .into_par_iter()
        .with_min_len(MIN_PARALLEL_LEN)
        .enumerate()
        .for_each(|(i, (acc_i, rate_i, me, alpha_i))| {
            let (t_fluid, c_fluid) =
                sum_pairs(me, fluid_sides, grid.fluid_fluid.of(i), Against::Fluid);
            let (t_walls, c_walls) = sum_pairs(me, wall_sides, grid.fluid_wall.of(i), walls);
            let (t, compression) = (t_fluid + t_walls, c_fluid + c_walls);
            acc_i.0 = -t;
            rate_i.0 = compression / alpha_i.0;
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    const WALLS: Against = Against::Walls { nearest: 0.0 };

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

    /// t_i and alpha_i drho_i/dt of `me` against `others`, every one listed.
    fn sums(me: &PairSide, others: &[PairSide], against: Against) -> (DVec2, f64) {
        let list: Vec<u32> = (0..others.len() as u32).collect();
        sum_pairs(me, others, &list, against)
    }

    #[test]
    fn pair_terms_are_antisymmetric_and_repulsive() {
        let (a, b) = (side(0.0, 0.1), side(0.01, -0.1));
        // A particle as its own neighbour adds zeros (the last group of four is filled
        // up with it; the fluid lists leave it out).
        let (t_ab, c_ab) = sums(&a, &[a, b], Against::Fluid);
        let (t_ba, c_ba) = sums(&b, &[a, b], Against::Fluid);
        assert_eq!(t_ab, -t_ba);
        assert_eq!(t_ab, sums(&a, &[b], Against::Fluid).0);
        // dv/dt = -t pushes a (left of b) to the left.
        assert!(-t_ab.x < 0.0);
        // An approaching pair compresses both (equal h and mass: equal rates).
        assert!(c_ab > 0.0 && c_ab == c_ba, "{c_ab} {c_ba}");
        // Pi_ij pushes an approaching pair apart harder, and leaves a separating one be.
        assert!(t_ab.x.abs() > sums(&a, &[b], WALLS).0.x.abs());
        let (c, d) = (side(0.0, -0.1), side(0.01, 0.1));
        assert_eq!(sums(&c, &[d], Against::Fluid), sums(&c, &[d], WALLS));
        assert!(sums(&c, &[d], Against::Fluid).1 < 0.0);
        // Out of both supports (2h = 0.024 m): nothing.
        assert_eq!(
            sums(&a, &[side(0.03, 0.0)], Against::Fluid),
            (DVec2::ZERO, 0.0)
        );
    }

    #[test]
    fn sums_do_not_depend_on_entries_beyond_the_support() {
        let near: Vec<PairSide> = (0..11)
            .map(|k| side(0.002 * k as f64, 0.01 * k as f64))
            .collect();
        let mut padded = near.clone();
        for k in 0..7 {
            padded.insert(2 * k, side(1.0 + k as f64, 0.0));
        }
        // 11 within reach, then 18 with 7 far ones among them: the groups of four differ.
        assert_eq!(
            sums(&near[5], &near, Against::Fluid),
            sums(&near[5], &padded, Against::Fluid)
        );
    }
}
