//! Stage 3: density, smoothing length and the variable-h correction of every fluid
//! column, by Newton-Raphson on rho (E2-E4).
//!
//! E2 rho_i = sum_j m_j W(r_ij, h_i) (gather over fluid and wall particles),
//! E3 h_i = h0_i (rho0_i / rho_i)^(1/D),
//! E4 alpha_i = -(1 / (rho_i D)) sum_j m_j r_ij dW/dr(r_ij, h_i).
//! With F(rho) = rho - sum_j m_j W(r_ij, h(rho)) and dh/drho = -h/(D rho), the Newton
//! derivative is F'(rho) = 1 - S/rho + alpha, S the kernel sum: at convergence F' = alpha.
//! Where refinement sets the law's sum factor c (E14), rho = c sum_j m_j W and F' = c alpha.
//! A wall particle counts as no nearer than half the walls' spacing (E8).

use bevy_ecs::prelude::*;
use glam::DVec2;
use rayon::prelude::*;
use swesph_engine::components::{
    Alpha, Density, FluidColumn, Mass, Position, Safeguarded, SmoothingLaw, SmoothingLength,
    WallParticle, tally,
};
use swesph_engine::grid::NeighbourGrid;
use swesph_engine::kernel::{KernelAt, sum_lanes};
use swesph_engine::parallel::MIN_PARALLEL_LEN;
use swesph_engine::resources::{Numerics, Physics, Safeguards, StepStats};
use swesph_engine::scene::Discretisation;
use swesph_engine::tables::one_table;
use wide::f64x4;

use crate::distributed::Ranks;

/// Kernel sums of one column at a trial h.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct KernelSums {
    /// S = sum_j m_j W(r_ij, h).
    pub density: f64,
    /// sum_j m_j r_ij dW/dr(r_ij, h): zero where no other column is inside the support.
    pub radial: f64,
}

/// The solved state of one column.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColumnSolve {
    /// rho (kg/m^2).
    pub rho: f64,
    /// h (m).
    pub h: f64,
    /// alpha (E4).
    pub alpha: f64,
    /// Kernel-sum loops the solve took.
    pub iterations: u32,
    /// h sits at the law's cap (alpha = 1).
    pub capped: bool,
    /// rho stopped at the limit of a factor 2 from the warm start, where E2 does not
    /// hold.
    pub limited: bool,
    /// rho met the tolerance, within the limit.
    pub converged: bool,
    /// No other particle lay inside the support (a zero radial sum): alpha = 1.
    pub isolated: bool,
    /// The largest h the solve took kernel sums at, or its result if larger: the solve
    /// is exact only where the neighbour lists hold every pair up to it.
    pub h_reached: f64,
}

/// Solves E2-E4 for one column from the warm start `rho_start`; `sums(h)` evaluates the
/// kernel sums at a trial h. Each iteration costs one neighbour loop and ends with a
/// Newton update, so a warm start within tolerance needs one loop. A capped or isolated
/// column (none other inside its support: a zero radial sum) takes alpha = 1 (alpha = 0
/// there would make E5 singular). One solve moves rho at most a factor 2 from its warm
/// start: within a CFL-limited half step the true density changes far less, and a
/// column squeezed hard against a wall otherwise ran away over several iterations (each
/// allowed to double rho) to a spurious dense root with h near zero, which threw it out
/// at 250 m/s.
pub fn solve_column(
    law: SmoothingLaw,
    dimension: usize,
    rho_start: f64,
    tolerance: f64,
    max_iterations: u32,
    sums: impl Fn(f64) -> KernelSums,
) -> ColumnSolve {
    let d = dimension as f64;
    let h_of = |rho: f64| {
        if dimension == 1 {
            law.scale / rho
        } else {
            law.scale / rho.sqrt()
        }
    };
    let mut rho = rho_start;
    let (mut alpha, mut limited, mut isolated) = (1.0, false, false);
    let mut h_reached: f64 = 0.0;
    for iteration in 1..=max_iterations {
        let h = h_of(rho);
        if h >= law.max {
            return ColumnSolve {
                rho: law.sum_factor * sums(law.max).density,
                h: law.max,
                alpha: 1.0,
                iterations: iteration,
                capped: true,
                limited: false,
                converged: true,
                isolated: false,
                h_reached: law.max,
            };
        }
        h_reached = h_reached.max(h);
        let s = sums(h);
        let (density, radial) = (law.sum_factor * s.density, law.sum_factor * s.radial);
        isolated = radial == 0.0;
        // The Newton derivative's alpha term is c alpha (E14: c the law's sum factor).
        let omega = if isolated { 1.0 } else { -radial / (d * rho) };
        alpha = if isolated {
            1.0
        } else {
            omega / law.sum_factor
        };
        let slope = 1.0 - density / rho + omega;
        let step = rho - density;
        let next = if slope > 1e-2 {
            rho - step / slope
        } else {
            density
        };
        let held = next.clamp(0.5 * rho_start, 2.0 * rho_start);
        limited = held != next;
        // Held at the limit twice running, the solve stops there, unconverged.
        let settled = (held - rho).abs() <= tolerance * rho;
        rho = held;
        if settled {
            let h = h_of(rho).min(law.max);
            return ColumnSolve {
                rho,
                h,
                alpha,
                iterations: iteration,
                capped: false,
                limited,
                converged: !limited,
                isolated,
                h_reached: h_reached.max(h),
            };
        }
    }
    let h = h_of(rho).min(law.max);
    ColumnSolve {
        rho,
        h,
        alpha,
        iterations: max_iterations,
        capped: false,
        limited,
        converged: false,
        isolated,
        h_reached: h_reached.max(h),
    }
}

/// Kernel sums over one neighbour list, at the trial h of `kernel` and at distances of
/// no less than `nearest` (0 for fluid neighbours, half the spacing for walls), four
/// entries at a time in list order (the last group filled up with massless copies of i), in four
/// partial sums added in a fixed order. Entries beyond the support add exact zeros.
/// Summing the whole list so, without first picking the entries within the support,
/// took the radial dam break's density stage from 5.2 to 4.3 ms per step; the rounding
/// then follows the list's layout, which is why keyframes keep what the lists were
/// built from.
#[inline(always)]
fn accumulate(
    kernel: &KernelAt,
    nearest: f64,
    xi: DVec2,
    list: &[u32],
    x: &[Position],
    m: &[Mass],
    sums: &mut KernelSums,
) {
    let splat = f64x4::splat;
    let (mut density, mut radial) = (f64x4::ZERO, f64x4::ZERO);
    let mut add = |px: [f64; 4], py: [f64; 4], pm: [f64; 4]| {
        let (dx, dy) = (splat(xi.x) - f64x4::from(px), splat(xi.y) - f64x4::from(py));
        let r2 = dx * dx + dy * dy;
        let (w, r_dw) = kernel.w_and_r_dw_dr_x4(r2.sqrt().max(splat(nearest)));
        let mass = r2.simd_lt(splat(kernel.support_sq)) & f64x4::from(pm);
        density += mass * w;
        radial += mass * r_dw;
    };
    let (fours, rest) = list.as_chunks::<4>();
    for f in fours {
        // Plain loads a lane: through `map` the forces ran 9-12 % slower.
        let p = [
            x[f[0] as usize].0,
            x[f[1] as usize].0,
            x[f[2] as usize].0,
            x[f[3] as usize].0,
        ];
        let pm = [
            m[f[0] as usize].0,
            m[f[1] as usize].0,
            m[f[2] as usize].0,
            m[f[3] as usize].0,
        ];
        add(
            [p[0].x, p[1].x, p[2].x, p[3].x],
            [p[0].y, p[1].y, p[2].y, p[3].y],
            pm,
        );
    }
    if !rest.is_empty() {
        let (mut px, mut py, mut pm) = ([xi.x; 4], [xi.y; 4], [0.0; 4]);
        for (k, &j) in rest.iter().enumerate() {
            (px[k], py[k], pm[k]) = (x[j as usize].0.x, x[j as usize].0.y, m[j as usize].0);
        }
        add(px, py, pm);
    }
    sums.density += sum_lanes(density);
    sums.radial += sum_lanes(radial);
}

/// The distance a wall particle counts at, at the least, in E2 and E5: half the walls'
/// spacing (E8). A wall row can lie anywhere from 0 to a pitch inside its face, and a
/// column pressed against the face on a wall particle just inside it otherwise took it
/// as a second self whose mirrored mass grows with the column's own density: E2 had no
/// root, and the column's density ran away. Columns on the lattice are at least a pitch
/// from any wall particle, so a still scene is not changed.
pub fn wall_nearest(lattice: &Discretisation) -> f64 {
    0.5 * lattice.spacing
}

/// What the density solve reads and writes of each column.
pub type FluidDensityQuery<'w, 's> = Query<
    'w,
    's,
    (
        &'static Position,
        &'static Mass,
        &'static SmoothingLaw,
        &'static mut Density,
        &'static mut SmoothingLength,
        &'static mut Alpha,
        &'static mut Safeguarded,
    ),
    With<FluidColumn>,
>;

/// What the density sum reads of each wall particle.
pub type WallMassQuery<'w, 's> = Query<
    'w,
    's,
    (&'static Position, &'static Mass, &'static SmoothingLength),
    (With<WallParticle>, Without<FluidColumn>),
>;

/// What the solve reads of the scene: the kernel, the solver's settings, the walls'
/// spacing.
#[derive(bevy_ecs::system::SystemParam)]
pub struct Settings<'w> {
    physics: Res<'w, Physics>,
    numerics: Res<'w, Numerics>,
    lattice: Res<'w, Discretisation>,
}

/// What a column's solve keeps for a repeat after a rebuild it forced.
#[derive(Clone, Copy, Debug, Default)]
pub struct Kept {
    /// rho as the evaluation found it: the warm start.
    start: f64,
    iterations: u32,
    capped: bool,
    limited: bool,
    converged: bool,
    isolated: bool,
    /// The solve took sums at an h beyond what the column's lists hold.
    outgrown: bool,
    /// The largest h the solve took sums at ([`ColumnSolve::h_reached`]).
    h_reached: f64,
}

/// What the density solve keeps between its calls: each column's last solve, and the h
/// its lists are rebuilt for. On several ranks a rebuild the solve forces may need
/// columns beyond the halo: the solve stops there, and resumes once the lists are
/// rebuilt, the halo widened first where they need it
/// ([`crate::distributed::widen_halo_for_density`]).
#[derive(Resource, Default)]
pub struct DensitySolve {
    kept: Vec<Kept>,
    reach: Vec<SmoothingLength>,
    /// The solve stopped for a rebuild of the lists on several ranks (E15).
    pub(crate) rebuild_on_ranks: bool,
    /// The lists were rebuilt for `reach`: the next call repeats the outgrown solves.
    resumes: bool,
}

impl DensitySolve {
    /// The h local column i's lists are to be rebuilt for, its warm start, whether its
    /// solve outgrew its lists and the h it reached: what a halo copy sent anew takes
    /// from its owner, so that its repeat is its owner's.
    pub(crate) fn copy_of(&self, i: usize) -> [f64; 4] {
        let k = &self.kept[i];
        let outgrown = f64::from(u8::from(k.outgrown));
        [self.reach[i].0, k.start, outgrown, k.h_reached]
    }

    /// The h every local column's lists are to be rebuilt for.
    pub(crate) fn reach(&self) -> &[SmoothingLength] {
        &self.reach
    }

    /// The columns held anew, each an earlier local column (`Ok(i)`) or a copy sent
    /// anew ([`DensitySolve::copy_of`] its owner's), in the new local order; the lists
    /// rebuilt for the reach, so the next call repeats the outgrown solves.
    pub(crate) fn resume_with(&mut self, held: impl Iterator<Item = Result<usize, [f64; 4]>>) {
        let (kept, reach) = held
            .map(|h| match h {
                Ok(i) => (self.kept[i], self.reach[i]),
                Err([reach, start, outgrown, h_reached]) => (
                    Kept {
                        start,
                        outgrown: outgrown > 0.0,
                        h_reached,
                        ..Kept::default()
                    },
                    SmoothingLength(reach),
                ),
            })
            .unzip();
        (self.kept, self.reach) = (kept, reach);
        (self.rebuild_on_ranks, self.resumes) = (false, true);
    }
}

/// What the solve counts: its iterations and rebuilds, and the safeguards that act.
#[derive(bevy_ecs::system::SystemParam)]
pub struct Tallies<'w> {
    stats: ResMut<'w, StepStats>,
    safeguards: ResMut<'w, Safeguards>,
}

/// Counts the safeguards that acted in the columns' last solves ([`Safeguards`]), of
/// the columns that count here ([`Ranks::counts`]).
fn count_safeguards(
    kept: &[Kept],
    marks: &mut [Safeguarded],
    safeguards: &mut Safeguards,
    ranks: Option<&Ranks>,
) {
    let none = || [(0, 0); 4];
    let [limited, unconverged, capped, isolated] = (kept, marks)
        .into_par_iter()
        .with_min_len(MIN_PARALLEL_LEN)
        .enumerate()
        .map(|(i, (k, mark))| {
            let acted = [
                mark.mark(k.limited, Safeguarded::DENSITY_LIMIT),
                mark.mark(!k.converged && !k.limited, Safeguarded::DENSITY_UNCONVERGED),
                mark.mark(k.capped, Safeguarded::H_CAP),
                mark.mark(k.isolated && !k.capped, Safeguarded::ISOLATED),
            ];
            if Ranks::counts(ranks, i) {
                acted
            } else {
                none()
            }
        })
        .reduce(none, |a, b| std::array::from_fn(|n| tally(a[n], b[n])));
    safeguards.density_limit.add(limited);
    safeguards.density_unconverged.add(unconverged);
    safeguards.h_cap.add(capped);
    safeguards.isolated.add(isolated);
}

/// Solves E2-E4 for every fluid column. Where a solve took its sums at an h beyond what
/// the column's neighbour lists hold, the lists are rebuilt for the largest h it took
/// and those columns are solved again from the same warm start, so that every sum holds
/// all the column's neighbours. The other columns' sums covered every neighbour, so
/// their results stand. Lists rebuilt for the solved h alone did not hold a column whose
/// first trial h (from its warm start) lay further above it than the lists' skin: the
/// repeat outgrew them again, without end (a random scene of a 7 m column beside a 1 mm
/// film hung in its first 0.05 s). On several ranks the solve stops for the rebuild,
/// which may need columns beyond the halo ([`DensitySolve`]).
pub fn solve_density(
    settings: Settings,
    mut grid: ResMut<NeighbourGrid>,
    mut tallies: Tallies,
    mut fluid: FluidDensityQuery,
    walls: WallMassQuery,
    mut solve: ResMut<DensitySolve>,
    ranks: Option<Res<Ranks>>,
) {
    let Some((x, m, law, mut rho, mut h, mut alpha, mut marks)) =
        one_table(fluid.contiguous_iter_mut().expect("dense query"))
    else {
        return;
    };
    let (wx, wm, wh) = one_table(walls.contiguous_iter().expect("dense query")).unwrap_or_default();
    let Settings {
        physics,
        numerics,
        lattice,
    } = settings;
    let (kernel, wall_nearest) = (physics.kernel, wall_nearest(&lattice));
    let mut repeat = std::mem::take(&mut solve.resumes);
    let DensitySolve {
        kept,
        reach,
        rebuild_on_ranks,
        ..
    } = &mut *solve;
    kept.resize(x.len(), Kept::default());
    let ranks_ref = ranks.as_deref();
    loop {
        let grid_ref = &*grid;
        let (iterations, total, capped, outgrown) = (
            rho.bypass_change_detection(),
            h.bypass_change_detection(),
            alpha.bypass_change_detection(),
            &mut **kept,
        )
            .into_par_iter()
            .with_min_len(MIN_PARALLEL_LEN)
            .enumerate()
            .map(|(i, (rho_i, h_i, alpha_i, kept))| {
                if !repeat {
                    kept.start = rho_i.0;
                } else if !kept.outgrown {
                    let counted = Ranks::counts(ranks_ref, i);
                    return (
                        kept.iterations * u32::from(counted),
                        0,
                        usize::from(counted && kept.capped),
                        false,
                    );
                }
                let solved = solve_column(
                    law[i],
                    physics.dimension,
                    kept.start,
                    numerics.newton_tolerance,
                    numerics.newton_max_iterations,
                    |trial| {
                        let kernel = kernel.at(trial);
                        // The column's own term; its list holds the others.
                        let mut s = KernelSums {
                            density: m[i].0 * kernel.w(0.0),
                            ..Default::default()
                        };
                        let (xi, fluid, walls) = (
                            x[i].0,
                            grid_ref.fluid_fluid.of(i),
                            grid_ref.fluid_wall.of(i),
                        );
                        accumulate(&kernel, 0.0, xi, fluid, x, m, &mut s);
                        accumulate(&kernel, wall_nearest, xi, walls, wx, wm, &mut s);
                        s
                    },
                );
                (rho_i.0, h_i.0, alpha_i.0) = (solved.rho, solved.h, solved.alpha);
                *kept = Kept {
                    iterations: solved.iterations,
                    capped: solved.capped,
                    limited: solved.limited,
                    converged: solved.converged,
                    isolated: solved.isolated,
                    outgrown: solved.h_reached > grid_ref.h_limit(i),
                    h_reached: solved.h_reached,
                    ..*kept
                };
                // The solver's work is counted by the rank that owns the column.
                let counted = u32::from(Ranks::counts(ranks_ref, i));
                (
                    solved.iterations * counted,
                    (solved.iterations * counted) as u64,
                    solved.capped as usize * counted as usize,
                    kept.outgrown,
                )
            })
            .reduce(
                || (0, 0, 0, false),
                |a, b| (a.0.max(b.0), a.1 + b.1, a.2 + b.2, a.3 || b.3),
            );
        let stats = &mut tallies.stats;
        stats.newton_iterations_max = iterations;
        stats.newton_iterations_total += total;
        stats.capped_particles = capped;
        // On several ranks a halo copy takes its owner's h and verdict, and all ranks
        // rebuild together (E15).
        let outgrown = match &ranks {
            None => outgrown,
            Some(ranks) => {
                let h = h.bypass_change_detection();
                let received = ranks.send_to_halos(|i| {
                    let k = &kept[i];
                    [h[i].0, f64::from(u8::from(k.outgrown)), k.h_reached]
                });
                ranks.take_from_owners(received, |i, [hi, outgrown, reached]| {
                    h[i].0 = hi;
                    (kept[i].outgrown, kept[i].h_reached) = (outgrown > 0.0, reached);
                });
                ranks.any(kept.iter().any(|k| k.outgrown))
            }
        };
        if !outgrown {
            let marks = marks.bypass_change_detection();
            count_safeguards(kept, marks, &mut tallies.safeguards, ranks.as_deref());
            return;
        }
        // The lists for the largest h each outgrown solve took, then those solves again.
        stats.forced_rebuilds += 1;
        reach.clear();
        reach.extend(h.iter().zip(kept.iter()).map(|(h, k)| {
            SmoothingLength(if k.outgrown {
                h.0.max(k.h_reached)
            } else {
                h.0
            })
        }));
        if ranks.is_some() {
            *rebuild_on_ranks = true;
            return;
        }
        grid.rebuild(x, reach, wx, wh);
        repeat = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swesph_engine::kernel::Wendland;

    /// Kernel sums of an infinite 1-D lattice of spacing dx and particle mass m at h.
    fn lattice(kernel: Wendland, dx: f64, m: f64) -> impl Fn(f64) -> KernelSums {
        move |h| {
            let mut s = KernelSums::default();
            for k in -100i32..=100 {
                let r = (k as f64 * dx).abs();
                let (w, dw) = kernel.w_and_dw_dr(r, h);
                s.density += m * w;
                s.radial += m * r * dw;
            }
            s
        }
    }

    /// A 1-D column of depth rho0 = 5 on a lattice dx = 0.01 m, h0 = 1.2 dx: its mass and law.
    fn column() -> (Wendland, f64, f64, f64, f64, SmoothingLaw) {
        let kernel = Wendland::new(1);
        let (dx, h0, rho0) = (0.01, 0.012, 5.0);
        let m = rho0 * dx / swesph_engine::scene::Lattice::new(1, dx).kernel_sum(&kernel, h0);
        let law = SmoothingLaw::new(h0 * rho0, 100.0 * h0);
        (kernel, dx, h0, rho0, m, law)
    }

    #[test]
    fn list_sums_four_at_a_time_are_the_pair_sums_within_the_support() {
        let at = Wendland::new(2).at(0.01);
        let xi = DVec2::new(0.3, 0.2);
        // Distances 0 to 2.53 h, the last three beyond the support.
        let x: Vec<Position> = (0..12)
            .map(|k| Position(xi + 0.0023 * k as f64 * DVec2::from_angle(0.9 * k as f64)))
            .collect();
        let m: Vec<Mass> = (0..12).map(|k| Mass(1.0 + 0.1 * k as f64)).collect();
        for n in 0..=x.len() {
            // The n furthest, the furthest first.
            let list: Vec<u32> = (x.len() - n..x.len()).rev().map(|j| j as u32).collect();
            let mut sums = KernelSums::default();
            accumulate(&at, 0.0, xi, &list, &x, &m, &mut sums);
            let (mut density, mut radial) = (0.0, 0.0);
            for &j in &list {
                let r2 = (xi - x[j as usize].0).length_squared();
                if r2 < at.support_sq {
                    let (w, dw) = at.w_and_dw_dr(r2.sqrt());
                    density += m[j as usize].0 * w;
                    radial += m[j as usize].0 * r2.sqrt() * dw;
                }
            }
            // Equal to rounding, over lists of whole groups of four and of 1-3 left over.
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-14 * b.abs();
            assert!(
                close(sums.density, density),
                "{n}: {sums:?} against {density}"
            );
            assert!(close(sums.radial, radial), "{n}: {sums:?} against {radial}");
            assert_eq!(sums.density == 0.0, n <= 3, "{n}: {sums:?}");
        }
    }

    #[test]
    fn newton_finds_the_density_of_a_compressed_lattice() {
        let (kernel, dx, h0, rho0, m, law) = column();
        // The lattice compressed to 0.8 dx: the exact answer is rho0 / 0.8 with h = 0.8 h0.
        let solved = solve_column(law, 1, rho0, 1e-10, 20, lattice(kernel, 0.8 * dx, m));
        assert!((solved.rho / (rho0 / 0.8) - 1.0).abs() < 1e-9, "{solved:?}");
        assert!((solved.h / (0.8 * h0) - 1.0).abs() < 1e-9);
        assert!(solved.iterations <= 6, "{solved:?}");
        // The first sums were taken at the warm start's h0, larger than the result: the
        // lists must hold the pairs up to it.
        assert_eq!(solved.h_reached, law.scale / rho0);
        assert!(solved.h_reached > 1.2 * solved.h, "{solved:?}");
        // alpha is the lattice form of -(1/D rho) integral of m r W' = 1: 0.93 at h/dx = 1.2.
        assert!((solved.alpha - 1.0).abs() < 0.1, "{solved:?}");
    }

    #[test]
    fn one_solve_moves_rho_at_most_a_factor_two_and_warm_starts_get_there() {
        let (kernel, dx, _, rho0, m, law) = column();
        // Squeezed to a fifth of its spacing: rho0 x 5 in truth.
        let squeezed = lattice(kernel, 0.2 * dx, m);
        let first = solve_column(law, 1, rho0, 1e-10, 20, &squeezed);
        assert!(first.rho <= 2.0 * rho0 + 1e-12, "{first:?}");
        // Held at the limit, E2 does not hold: the solve says so.
        assert!(first.limited && !first.converged, "{first:?}");
        let mut rho = first.rho;
        for _ in 0..10 {
            rho = solve_column(law, 1, rho, 1e-10, 20, &squeezed).rho;
        }
        assert!((rho / (5.0 * rho0) - 1.0).abs() < 1e-9, "rho = {rho}");
        let last = solve_column(law, 1, rho, 1e-10, 20, &squeezed);
        assert!(!last.limited && last.converged, "{last:?}");
    }

    #[test]
    fn a_wall_particle_counts_as_no_nearer_than_the_softening_distance() {
        let at = Wendland::new(2).at(0.004);
        let xi = DVec2::new(0.3, 0.2);
        let sums = |r: f64, nearest: f64| {
            let (x, m) = ([Position(xi + DVec2::new(r, 0.0))], [Mass(0.1)]);
            let mut s = KernelSums::default();
            accumulate(&at, nearest, xi, &[0], &x, &m, &mut s);
            s
        };
        // Nearer than 5 mm, as at 5 mm (to the rounding of the offset); beyond, as it is.
        let close = |a: KernelSums, b: KernelSums| {
            (a.density - b.density).abs() < 1e-12 * b.density
                && (a.radial - b.radial).abs() < 1e-12 * b.radial.abs()
        };
        assert!(close(sums(0.0006, 0.005), sums(0.005, 0.0)));
        assert!(close(sums(0.0, 0.005), sums(0.005, 0.0)));
        assert_eq!(sums(0.006, 0.005), sums(0.006, 0.0));
        assert!(sums(0.0006, 0.0).density > 2.0 * sums(0.005, 0.0).density);
    }

    #[test]
    fn an_isolated_column_spreads_to_the_cap_with_alpha_one() {
        let kernel = Wendland::new(2);
        let law = SmoothingLaw::new(0.01 * 10f64.sqrt(), 0.05);
        let lone = |h: f64| KernelSums {
            density: 1e-3 * kernel.w(0.0, h),
            radial: 0.0,
        };
        let mut rho = 10.0;
        for _ in 0..40 {
            let s = solve_column(law, 2, rho, 1e-3, 3, lone);
            assert_eq!(s.alpha, 1.0);
            assert!(s.isolated || s.capped, "{s:?}");
            rho = s.rho;
            if s.capped {
                assert_eq!(s.h, 0.05);
                return;
            }
        }
        panic!("never reached the cap: rho = {rho}");
    }
}
