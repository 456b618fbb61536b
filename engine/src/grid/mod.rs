//! Neighbour search for variable smoothing lengths.
//!
//! A pair (i, j) interacts when r_ij < max(2 h_i, 2 h_j): the gather of E2-E4 uses h_i, the
//! scatter of E8 uses h_j and E5 uses both. At dry fronts h grows 10-100x, so one grid
//! sized by the largest h would put the whole bulk in a few cells. Instead points are
//! binned into levels by radius, level L holding radii in [R_min q^L, R_min q^(L+1)),
//! and each level has its own cell-linked grid with cells half as wide as the level's
//! largest radius. A query visits, in each level, the cells within max(own radius, level
//! radius): 5^D or 6^D cells in the usual case, whose points are contiguous row by row.
//! Among the fluid particles themselves, each pair is found from one side: a query covers
//! only its own radius and the levels up to its own, and the pairs only the other side
//! found are added after ([`NeighbourLists::rebuild_within`]).
//!
//! Lists are built with a skin, particle k's radius R_k = 2 h0_k (1 + s_k) at the h0 of
//! the build, and kept while they still hold every interacting pair (Verlet lists).
//! Displacements are measured against each particle's own h0, since a step moves a
//! particle a fraction of its own h (E9) and h spans decades at a front. With
//! u_k = |x_k - x0_k| / h0_k since the build and g_k = h_k / h0_k, a pair left out had
//! r0 >= max(R_i, R_j) >= 2 (1 + s_m) M0, m the one of larger h0 and M0 = h0_m, and is
//! now at r >= r0 - (u_i + u_j) M0, while it interacts only at r < 2 max(g_i, g_j) M0.
//! So the lists stay complete while every particle has g_k <= 1 + s_k - (u_k + U) / 2,
//! U the largest u: for the pair take k the one of larger g, then u_j <= U, and
//! s_k <= s_m because the skin never falls as h0 grows (`skin_at`). Each particle's own
//! u enters its bound beside U: the fastest particle (in units of its h, often at a
//! front) takes from the others' bounds half what it takes from its own, and the one
//! that moves most need not be the one that grows most (radial dam break: 41 -> 39
//! builds in 100 steps, against the bound with U alone). The grid stage rebuilds when
//! the bound fails; the density solve, which changes h, checks it again and rebuilds
//! when not. Wall particles keep their h (g = 1).
//!
//! The skin grows with h0 because the columns that spoil the lists first are at fronts,
//! where the water thins (h grows) and moves fastest: there a wider skin keeps the lists
//! for more steps at the cost of a few more entries, where in the bulk it would cost
//! entries everywhere.
//!
//! Each list is sorted by particle index, and pairs beyond the support add exact zeros,
//! so what the sums hold does not depend on when the lists were built. How they round
//! does, where entries are summed four at a time in list order (the density sum), so
//! a keyframe keeps what the lists were built from and a resumed run rebuilds the same
//! ones ([`NeighbourGrid::built_from`]).

mod cells;
mod lists;

pub use cells::PointGrid;
pub use lists::NeighbourLists;

use crate::parallel::MIN_PARALLEL_LEN;
use glam::DVec2;
use rayon::prelude::*;

use crate::components::{Position, SmoothingLength};

/// The skin at sqrt(SKIN_GROWTH) times the median h0, and above, is SKIN_GROWTH times the
/// skin at the median and below. On the radial dam break at 40k particles (`swesph bench`,
/// 2 threads): 39 -> 22 builds in 200 force evaluations, 30.6 -> 35.1 entries per
/// particle, 2.70e6 -> 2.86e6 particle-steps per second (medians of six).
const SKIN_GROWTH: f64 = 2.0;

/// At most this many h0 sampled (at a fixed stride) for their median.
const MEDIAN_SAMPLE: usize = 4096;

/// The stride at which the median of h samples `n` particles: at most [`MEDIAN_SAMPLE`]
/// of them, particles 0, s, 2 s, ... of the fluid (of the walls where there is none).
pub fn median_stride(n: usize) -> usize {
    n.div_ceil(MEDIAN_SAMPLE).max(1)
}

/// The list radius R = 2 h (1 + s) of a particle of smoothing length h at a build whose
/// median h is `h_ref`, for lists of relative skin `skin` ([`NeighbourGrid::new`]).
pub fn list_radius(skin: f64, h_ref: f64, h: f64) -> f64 {
    crate::kernel::SUPPORT * (1.0 + skin_at(skin, h_ref, h)) * h
}

/// The median of a sample of h, its element of rank len / 2 (1 where it is empty): a
/// value of the sample, whatever its order.
pub fn median(sample: &mut [f64]) -> f64 {
    if sample.is_empty() {
        return 1.0;
    }
    let mid = sample.len() / 2;
    *sample.select_nth_unstable_by(mid, f64::total_cmp).1
}

/// Skin of a particle of smoothing length h at the build: `skin` up to `h_ref`, growing
/// as (h / h_ref)^2 to SKIN_GROWTH x skin. Never falling as h grows, as the bound of
/// the module doc needs.
fn skin_at(skin: f64, h_ref: f64, h: f64) -> f64 {
    skin * (h / h_ref).powi(2).clamp(1.0, SKIN_GROWTH)
}

/// The positions and smoothing lengths that neighbour lists were built from, as a
/// keyframe keeps them.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ListsBuiltFrom {
    /// x of each fluid particle at the build (m).
    pub fluid_x: Vec<f64>,
    /// y of each fluid particle at the build (m).
    pub fluid_y: Vec<f64>,
    /// h of each fluid particle at the build (m).
    pub fluid_h: Vec<f64>,
    /// x of each wall particle at the build (m).
    pub wall_x: Vec<f64>,
    /// y of each wall particle at the build (m).
    pub wall_y: Vec<f64>,
    /// h of each wall particle at the build (m).
    pub wall_h: Vec<f64>,
}

/// The neighbour structure of the particle system: fluid-fluid and fluid-wall lists for
/// E2-E5, wall-fluid lists for E8. Walls never neighbour walls.
#[derive(bevy_ecs::resource::Resource, Default, Debug)]
pub struct NeighbourGrid {
    fluid: PointGrid,
    walls: PointGrid,
    fluid_radii: Vec<f64>,
    wall_radii: Vec<f64>,
    /// Neighbours of each fluid particle among the other fluid particles: a particle's
    /// own term (E2's m_i W(0, h_i)) is added apart, and in E5 it would add zeros.
    pub fluid_fluid: NeighbourLists,
    /// Neighbours of each fluid particle among the walls.
    pub fluid_wall: NeighbourLists,
    /// Neighbours of each wall particle among the fluid.
    pub wall_fluid: NeighbourLists,
    /// u_i = |x_i - x0_i| / h0_i of each fluid particle at the last refresh, and the
    /// largest u of all particles: they bound each h ([`NeighbourGrid::h_limit`]).
    fluid_moved: Vec<f64>,
    moved_max: f64,
    /// The skin at and below the median h at the last build, `h_ref`: a particle's skin
    /// follows from its h there (`skin_at`).
    skin: f64,
    h_ref: f64,
    /// Scratch for the median of h.
    h_sample: Vec<f64>,
    /// Positions and h at the last build.
    fluid_built_at: Vec<DVec2>,
    wall_built_at: Vec<DVec2>,
    fluid_h_built: Vec<f64>,
    wall_h_built: Vec<f64>,
    /// Builds since the start: the benchmark counts them, and none means no lists to keep.
    pub builds: u64,
    /// The particles changed since the build (see [`NeighbourGrid::invalidate`]).
    stale: bool,
}

impl NeighbourGrid {
    /// An empty grid whose lists are built with relative skin `skin` at the median h.
    pub fn new(skin: f64) -> Self {
        Self {
            skin,
            ..Default::default()
        }
    }

    /// The relative skin at and below the median h.
    pub fn skin(&self) -> f64 {
        self.skin
    }

    /// The list radius of each fluid particle at the last build (m).
    pub fn fluid_radii(&self) -> &[f64] {
        &self.fluid_radii
    }

    /// The list radius of each wall particle at the last build (m).
    pub fn wall_radii(&self) -> &[f64] {
        &self.wall_radii
    }

    /// The largest h of fluid particle i that its lists are complete for now.
    #[inline]
    pub fn h_limit(&self, i: usize) -> f64 {
        let h0 = self.fluid_h_built[i];
        (1.0 + skin_at(self.skin, self.h_ref, h0) - 0.5 * (self.fluid_moved[i] + self.moved_max))
            * h0
    }

    /// Keeps the lists if they still hold every interacting pair of the given positions
    /// and smoothing lengths, and updates [`NeighbourGrid::h_limit`] for what the
    /// particles have moved; otherwise rebuilds them. Returns whether it rebuilt.
    pub fn refresh(
        &mut self,
        fluid_x: &[Position],
        fluid_h: &[SmoothingLength],
        wall_x: &[Position],
        wall_h: &[SmoothingLength],
    ) -> bool {
        if self.keeps(fluid_x, fluid_h, wall_x, |m| m) {
            return false;
        }
        self.rebuild(fluid_x, fluid_h, wall_x, wall_h);
        true
    }

    /// Whether the lists still hold every interacting pair, updating
    /// [`NeighbourGrid::h_limit`] for what the particles have moved. `combine` turns this
    /// process's largest u and slack into those of all particles: on one of several
    /// ranks, the largest over the ranks (E15), so that all keep or rebuild together and
    /// bound h alike; particles the lists were not built for count as an infinite slack.
    pub fn keeps(
        &mut self,
        fluid_x: &[Position],
        fluid_h: &[SmoothingLength],
        wall_x: &[Position],
        combine: impl FnOnce([f64; 2]) -> [f64; 2],
    ) -> bool {
        let mut moved = std::mem::take(&mut self.fluid_moved);
        let local = self.local_worst(fluid_x, fluid_h, wall_x, Some(&mut moved));
        self.fluid_moved = moved;
        let [moved_max, worst] = combine(local);
        self.moved_max = moved_max;
        worst + moved_max <= 2.0
    }

    /// This process's largest u and slack (`worst`), or none to keep where the lists
    /// were built for other particles.
    fn local_worst(
        &self,
        fluid_x: &[Position],
        fluid_h: &[SmoothingLength],
        wall_x: &[Position],
        moved: Option<&mut Vec<f64>>,
    ) -> [f64; 2] {
        if self.same_particles(fluid_x, wall_x) {
            let (moved_max, worst) = self.worst(fluid_x, fluid_h, wall_x, moved);
            [moved_max, worst]
        } else {
            [0.0, f64::INFINITY]
        }
    }

    /// The median h of the last build.
    pub fn h_ref(&self) -> f64 {
        self.h_ref
    }

    /// Whether [`NeighbourGrid::refresh`] would keep the lists for these positions and
    /// smoothing lengths.
    pub fn holds(
        &self,
        fluid_x: &[Position],
        fluid_h: &[SmoothingLength],
        wall_x: &[Position],
    ) -> bool {
        self.holds_over(fluid_x, fluid_h, wall_x, |local| local)
    }

    /// [`NeighbourGrid::holds`] on several ranks, the largest u and slack combined over
    /// them (`combine`, as [`NeighbourGrid::keeps`] takes them).
    pub fn holds_over(
        &self,
        fluid_x: &[Position],
        fluid_h: &[SmoothingLength],
        wall_x: &[Position],
        combine: impl FnOnce([f64; 2]) -> [f64; 2],
    ) -> bool {
        let [moved_max, worst] = combine(self.local_worst(fluid_x, fluid_h, wall_x, None));
        worst + moved_max <= 2.0
    }

    /// Whether the lists were built for these particles.
    fn same_particles(&self, fluid_x: &[Position], wall_x: &[Position]) -> bool {
        !self.stale
            && fluid_x.len() == self.fluid_built_at.len()
            && wall_x.len() == self.wall_built_at.len()
    }

    /// The largest u_k = |x_k - x0_k| / h0_k and the largest 2 (g_k - s_k) + u_k of all
    /// particles, in one pass, keeping each fluid particle's u in `moved` where given:
    /// the lists hold while the second plus the first stays within 2.
    fn worst(
        &self,
        fluid_x: &[Position],
        fluid_h: &[SmoothingLength],
        wall_x: &[Position],
        moved: Option<&mut Vec<f64>>,
    ) -> (f64, f64) {
        let (skin, h_ref) = (self.skin, self.h_ref);
        let slack = |x: &Position, x0: &DVec2, h0: f64, g: f64| {
            let u = (x.0 - *x0).length() / h0;
            (u, 2.0 * (g - skin_at(skin, h_ref, h0)) + u)
        };
        let none = || (0.0, f64::NEG_INFINITY);
        let most = |a: (f64, f64), b: (f64, f64)| (a.0.max(b.0), a.1.max(b.1));
        let fluid = (
            fluid_x,
            &self.fluid_built_at,
            (&self.fluid_h_built, fluid_h),
        )
            .into_par_iter()
            .with_min_len(MIN_PARALLEL_LEN)
            .map(|(x, x0, (h0, h))| slack(x, x0, *h0, h.0 / h0));
        let fluid = match moved {
            Some(moved) => {
                moved.resize(fluid_x.len(), 0.0);
                (fluid.zip(moved.par_iter_mut()))
                    .map(|(s, u)| {
                        *u = s.0;
                        s
                    })
                    .reduce(none, most)
            }
            None => fluid.reduce(none, most),
        };
        let walls = (wall_x, &self.wall_built_at, &self.wall_h_built)
            .into_par_iter()
            .with_min_len(MIN_PARALLEL_LEN)
            .map(|(x, x0, h0)| slack(x, x0, *h0, 1.0))
            .reduce(none, most);
        most(fluid, walls)
    }

    /// Makes the next refresh rebuild: particles were created or removed, so rows no
    /// longer name the particles the lists were built for.
    pub fn invalidate(&mut self) {
        self.stale = true;
    }

    /// Whether particles were created or removed since the lists were built, so that
    /// rows no longer name the particles the lists hold.
    pub fn is_stale(&self) -> bool {
        self.stale
    }

    /// What the lists in use were built from, none where the next refresh rebuilds
    /// anyway: a resumed run rebuilds the same lists from it ([`NeighbourGrid::restore`]),
    /// since the sums' rounding follows the lists' layout.
    pub fn built_from(&self) -> Option<ListsBuiltFrom> {
        if self.stale || self.builds == 0 {
            return None;
        }
        let xy = |p: &[DVec2]| {
            (
                p.iter().map(|p| p.x).collect(),
                p.iter().map(|p| p.y).collect(),
            )
        };
        let (fluid_x, fluid_y) = xy(&self.fluid_built_at);
        let (wall_x, wall_y) = xy(&self.wall_built_at);
        Some(ListsBuiltFrom {
            fluid_x,
            fluid_y,
            fluid_h: self.fluid_h_built.clone(),
            wall_x,
            wall_y,
            wall_h: self.wall_h_built.clone(),
        })
    }

    /// Rebuilds the lists that [`NeighbourGrid::built_from`] described.
    pub fn restore(&mut self, from: &ListsBuiltFrom) -> Result<(), String> {
        let places = |x: &[f64], y: &[f64], h: &[f64]| {
            if x.len() != y.len() || x.len() != h.len() {
                return Err(format!(
                    "the lists were built from {} x, {} y and {} h",
                    x.len(),
                    y.len(),
                    h.len()
                ));
            }
            let bad = (0..x.len()).find(|&i| {
                !(x[i].is_finite() && y[i].is_finite() && h[i] > 0.0 && h[i].is_finite())
            });
            if let Some(i) = bad {
                return Err(format!(
                    "the lists were built from ({:?}, {:?}) m with h = {:?} m at particle {i}",
                    x[i], y[i], h[i]
                ));
            }
            let p = x.iter().zip(y).map(|(&x, &y)| Position(DVec2::new(x, y)));
            Ok((
                p.collect::<Vec<_>>(),
                h.iter().map(|&h| SmoothingLength(h)).collect::<Vec<_>>(),
            ))
        };
        let (fx, fh) = places(&from.fluid_x, &from.fluid_y, &from.fluid_h)?;
        let (wx, wh) = places(&from.wall_x, &from.wall_y, &from.wall_h)?;
        self.rebuild(&fx, &fh, &wx, &wh);
        Ok(())
    }

    /// The median of (at most [`MEDIAN_SAMPLE`] of) the given h: particles 0, s, 2 s, ..
    /// for the stride s of [`median_stride`].
    fn median_h(&mut self, h: &[SmoothingLength]) -> f64 {
        self.h_sample.clear();
        (self.h_sample).extend(h.iter().step_by(median_stride(h.len())).map(|h| h.0));
        median(&mut self.h_sample)
    }

    /// Rebuilds all lists for the given positions and smoothing lengths.
    pub fn rebuild(
        &mut self,
        fluid_x: &[Position],
        fluid_h: &[SmoothingLength],
        wall_x: &[Position],
        wall_h: &[SmoothingLength],
    ) {
        let h_ref = self.median_h(if fluid_h.is_empty() { wall_h } else { fluid_h });
        self.rebuild_about(h_ref, fluid_x, fluid_h, wall_x, wall_h);
    }

    /// [`NeighbourGrid::rebuild`] with the median h given: on one of several ranks, the
    /// median of the sample of every rank's particles (E15), so that each rank's lists
    /// take the skins that one process would.
    pub fn rebuild_about(
        &mut self,
        h_ref: f64,
        fluid_x: &[Position],
        fluid_h: &[SmoothingLength],
        wall_x: &[Position],
        wall_h: &[SmoothingLength],
    ) {
        self.stale = false;
        self.h_ref = h_ref;
        let skin = self.skin;
        let radius = |h: &SmoothingLength| list_radius(skin, h_ref, h.0);
        self.fluid_radii.clear();
        self.fluid_radii.extend(fluid_h.iter().map(radius));
        self.wall_radii.clear();
        self.wall_radii.extend(wall_h.iter().map(radius));
        self.fluid_moved.clear();
        self.fluid_moved.resize(fluid_x.len(), 0.0);
        self.moved_max = 0.0;
        self.fluid_h_built.clear();
        self.fluid_h_built.extend(fluid_h.iter().map(|h| h.0));
        self.fluid_built_at.clear();
        self.fluid_built_at.extend(fluid_x.iter().map(|x| x.0));
        self.wall_built_at.clear();
        self.wall_built_at.extend(wall_x.iter().map(|x| x.0));
        self.wall_h_built.clear();
        self.wall_h_built.extend(wall_h.iter().map(|h| h.0));
        self.builds += 1;
        self.fluid.rebuild(|i| fluid_x[i].0, &self.fluid_radii);
        self.walls.rebuild(|i| wall_x[i].0, &self.wall_radii);

        let (fluid, walls) = (&self.fluid, &self.walls);
        let (fr, wr) = (&self.fluid_radii, &self.wall_radii);
        self.fluid_fluid.rebuild_within(fluid, |i| fluid_x[i].0, fr);
        self.fluid_wall.rebuild(fluid_x.len(), |i, out| {
            walls.for_each_within(fluid_x[i].0, fr[i], |j| out.push(j))
        });
        self.wall_fluid.rebuild(wall_x.len(), |k, out| {
            fluid.for_each_within(wall_x[k].0, wr[k], |j| out.push(j))
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::SUPPORT;

    /// A deterministic scatter of points with radii spanning two decades.
    fn cloud(n: usize) -> (Vec<DVec2>, Vec<f64>) {
        let mut s = 12345u64;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let pts: Vec<DVec2> = (0..n).map(|_| DVec2::new(next(), next())).collect();
        let radii = (0..n).map(|_| 0.01 * 100f64.powf(next())).collect();
        (pts, radii)
    }

    /// Points spread far apart for their radii, out to 1e308 m and to an extent that
    /// overflows: the grid takes wider cells and still finds exactly the pairs.
    #[test]
    fn points_far_apart_find_their_pairs_in_a_grid_it_can_hold() {
        for far in [1e6, 1e308, -1e308] {
            let mut pts: Vec<DVec2> = (0..20).map(|i| DVec2::new(0.01 * i as f64, 0.0)).collect();
            pts.extend([DVec2::new(far, 1.0), DVec2::new(1e308, -1e308)]);
            let radii = vec![0.025; pts.len()];
            let mut grid = PointGrid::default();
            grid.rebuild(|i| pts[i], &radii);
            for i in 0..pts.len() {
                let mut found = Vec::new();
                grid.for_each_within(pts[i], radii[i], |j| found.push(j));
                found.sort();
                let expected: Vec<u32> = (0..pts.len())
                    .filter(|&j| (pts[i] - pts[j]).length() < radii[i])
                    .map(|j| j as u32)
                    .collect();
                assert_eq!(found, expected, "{far}: point {i}");
            }
        }
    }

    #[test]
    fn finds_exactly_the_pairs_of_a_brute_force_search() {
        let (pts, radii) = cloud(600);
        let mut grid = PointGrid::default();
        grid.rebuild(|i| pts[i], &radii);
        for i in (0..pts.len()).step_by(7) {
            let mut found = Vec::new();
            grid.for_each_within(pts[i], radii[i], |j| found.push(j));
            found.sort();
            let expected: Vec<u32> = (0..pts.len())
                .filter(|&j| (pts[i] - pts[j]).length() < radii[i].max(radii[j]))
                .map(|j| j as u32)
                .collect();
            assert_eq!(found, expected, "point {i}");
        }
    }

    #[test]
    fn fluid_lists_are_exactly_the_pairs_within_either_radius() {
        // Radii over two decades: some twenty levels, each pair across them found by its
        // point of higher level alone.
        let (pts, radii) = cloud(600);
        let x: Vec<Position> = pts.iter().map(|&p| Position(p)).collect();
        let h: Vec<SmoothingLength> = radii.iter().map(|r| SmoothingLength(0.3 * r)).collect();
        let mut grid = NeighbourGrid::new(0.3);
        grid.rebuild(&x, &h, &[], &[]);
        assert!(grid.fluid.occupied_levels() > 10);
        let r = &grid.fluid_radii;
        for i in 0..pts.len() {
            let expected: Vec<u32> = (0..pts.len())
                .filter(|&j| j != i && (pts[i] - pts[j]).length() < r[i].max(r[j]))
                .map(|j| j as u32)
                .collect();
            assert_eq!(grid.fluid_fluid.of(i), expected, "point {i}");
        }
    }

    #[test]
    fn the_order_of_neighbours_does_not_depend_on_earlier_rebuilds() {
        let (pts, radii) = cloud(400);
        let narrow: Vec<f64> = radii.iter().map(|r| 0.02 + 0.1 * r).collect();
        let mut used = PointGrid::default();
        used.rebuild(|i| pts[i], &radii);
        used.rebuild(|i| pts[i], &narrow);
        let mut fresh = PointGrid::default();
        fresh.rebuild(|i| pts[i], &narrow);
        for i in 0..pts.len() {
            let (mut a, mut b) = (Vec::new(), Vec::new());
            used.for_each_within(pts[i], narrow[i], |j| a.push(j));
            fresh.for_each_within(pts[i], narrow[i], |j| b.push(j));
            assert_eq!(a, b, "point {i}");
        }
    }

    #[test]
    fn rebuilds_after_levels_empty_out() {
        let (pts, radii) = cloud(300);
        let mut grid = PointGrid::default();
        grid.rebuild(|i| pts[i], &radii);
        // Uniform radii: every level above the first is now empty.
        let uniform = vec![0.05; pts.len()];
        for _ in 0..2 {
            grid.rebuild(|i| pts[i], &uniform);
        }
        let mut found = 0;
        grid.for_each_within(pts[0], 0.05, |_| found += 1);
        let expected = pts
            .iter()
            .filter(|p| (**p - pts[0]).length() < 0.05)
            .count();
        assert_eq!(found, expected);
    }

    #[test]
    fn kept_lists_hold_every_interacting_pair_until_they_are_rebuilt() {
        let (pts, radii) = cloud(300);
        let h: Vec<SmoothingLength> = radii.iter().map(|r| SmoothingLength(0.5 * r)).collect();
        let mut x: Vec<Position> = pts.iter().map(|&p| Position(p)).collect();
        let mut grid = NeighbourGrid::new(0.2);
        grid.rebuild(&x, &h, &[], &[]);
        let mut kept = 0;
        for step in 0..20 {
            // A particle moves 0, 3 or 6 % of its h a step, each in its own direction: a
            // fast one may approach a slow one, whose own motion leaves it most room.
            for (i, p) in x.iter_mut().enumerate() {
                p.0 += 0.03 * (i % 3) as f64 * h[i].0 * DVec2::from_angle(2.4 * i as f64);
            }
            kept += !grid.refresh(&x, &h, &[], &[]) as usize;
            // Every particle grown to its own limit, as far as a density solve may take
            // it: the lists must still hold every pair that then interacts.
            let limit: Vec<f64> = (0..x.len()).map(|i| grid.h_limit(i)).collect();
            for i in 0..x.len() {
                assert!(h[i].0 <= limit[i] && limit[i] <= (1.0 + 0.2 * SKIN_GROWTH) * h[i].0);
                let list = grid.fluid_fluid.of(i);
                assert!(list.is_sorted());
                assert!(!list.contains(&(i as u32)), "{i} on its own list");
                for j in (0..x.len()).filter(|&j| j != i) {
                    if (x[i].0 - x[j].0).length() < SUPPORT * limit[i].max(limit[j]) {
                        assert!(
                            list.contains(&(j as u32)),
                            "step {step}: {j} missing from {i}"
                        );
                    }
                }
            }
        }
        // 0.03 h a step against a skin of 0.2: kept for several evaluations, not all.
        assert!((12..20).contains(&kept), "kept {kept} times of 20");
        // h grown past the skin: rebuilt at once; grown within it: kept.
        let grown: Vec<SmoothingLength> = h.iter().map(|h| SmoothingLength(1.25 * h.0)).collect();
        assert!(grid.refresh(&x, &grown, &[], &[]));
        let grown: Vec<SmoothingLength> =
            grown.iter().map(|h| SmoothingLength(1.1 * h.0)).collect();
        assert!(!grid.refresh(&x, &grown, &[], &[]));
    }

    #[test]
    fn lists_rebuilt_from_what_a_keyframe_keeps_are_the_same_lists() {
        let (pts, radii) = cloud(400);
        let h: Vec<SmoothingLength> = radii.iter().map(|r| SmoothingLength(0.3 * r)).collect();
        let x0: Vec<Position> = pts.iter().map(|&p| Position(p)).collect();
        let (wx, wh) = (x0[..40].to_vec(), h[..40].to_vec());
        let mut grid = NeighbourGrid::new(0.3);
        assert_eq!(grid.built_from(), None);
        grid.rebuild(&x0, &h, &wx, &wh);
        // Moved since the build, the lists kept: the keyframe holds the build's places.
        let x: Vec<Position> = (x0.iter().enumerate())
            .map(|(i, p)| Position(p.0 + 0.02 * h[i].0 * DVec2::from_angle(i as f64)))
            .collect();
        assert!(!grid.refresh(&x, &h, &wx, &wh));
        let from = grid.built_from().expect("lists in use");
        let mut resumed = NeighbourGrid::new(0.3);
        resumed.restore(&from).unwrap();
        assert!(!resumed.refresh(&x, &h, &wx, &wh));
        for i in 0..x.len() {
            assert_eq!(
                resumed.fluid_fluid.of(i),
                grid.fluid_fluid.of(i),
                "fluid {i}"
            );
            assert_eq!(resumed.fluid_wall.of(i), grid.fluid_wall.of(i), "fluid {i}");
            assert_eq!(resumed.h_limit(i), grid.h_limit(i), "fluid {i}");
        }
        for k in 0..wx.len() {
            assert_eq!(resumed.wall_fluid.of(k), grid.wall_fluid.of(k), "wall {k}");
        }
        // A fresh build differs in what lies beyond the support.
        let mut fresh = NeighbourGrid::new(0.3);
        fresh.rebuild(&x, &h, &wx, &wh);
        assert!((0..x.len()).any(|i| fresh.fluid_fluid.of(i) != grid.fluid_fluid.of(i)));
        // Lists that the next refresh rebuilds anyway are not kept.
        grid.invalidate();
        assert_eq!(grid.built_from(), None);
        let mut short = from;
        short.fluid_h.pop();
        assert!(resumed.restore(&short).is_err());
    }

    /// Every pair within 2 max(h_i, h_j) at each particle's h limit is on both lists.
    fn assert_complete(grid: &NeighbourGrid, x: &[Position]) {
        let limit: Vec<f64> = (0..x.len()).map(|i| grid.h_limit(i)).collect();
        for i in 0..x.len() {
            for j in (0..x.len()).filter(|&j| j != i) {
                if (x[i].0 - x[j].0).length() < SUPPORT * limit[i].max(limit[j]) {
                    assert!(
                        grid.fluid_fluid.of(i).contains(&(j as u32)),
                        "{j} not on {i}"
                    );
                }
            }
        }
    }

    #[test]
    fn columns_of_large_h_keep_their_lists_further_than_the_bulk() {
        // A lattice of h = dx, the right-hand tenth of it thinned to h = 1.5 dx, as at a
        // front.
        let dx = 0.01;
        let mut x = Vec::new();
        let mut h = Vec::new();
        for iy in 0..10 {
            for ix in 0..30 {
                x.push(Position(DVec2::new(ix as f64, iy as f64) * dx));
                h.push(SmoothingLength(if ix >= 27 { 1.5 * dx } else { dx }));
            }
        }
        let front = |i: usize| i % 30 >= 27;
        let mut grid = NeighbourGrid::new(0.3);
        grid.rebuild(&x, &h, &[], &[]);
        // The front moves 0.35 of its h: beyond the bulk's skin (0.3, where g <= 1.3 -
        // 0.35 fails), within its own (0.6).
        let mut moved = x.clone();
        for (i, p) in moved.iter_mut().enumerate().filter(|(i, _)| front(*i)) {
            p.0.x += 0.35 * h[i].0;
        }
        assert!(!grid.refresh(&moved, &h, &[], &[]));
        assert_complete(&grid, &moved);
        // The same move of one bulk column spoils the lists.
        let mut bulk_moved = x.clone();
        bulk_moved[45].0.x += 0.35 * dx;
        grid.rebuild(&x, &h, &[], &[]);
        assert!(grid.refresh(&bulk_moved, &h, &[], &[]));
        assert_complete(&grid, &bulk_moved);
    }

    #[test]
    fn one_dimensional_points_and_lists() {
        let pts: Vec<Position> = (0..50)
            .map(|i| Position(DVec2::new(i as f64 * 0.15, 0.0)))
            .collect();
        let h = vec![SmoothingLength(0.1); 50];
        let mut grid = NeighbourGrid::new(0.0);
        grid.rebuild(&pts, &h, &[], &[]);
        // 2h = 0.2: neighbours at distance 0.15, not 0.3, and not the particle itself.
        assert_eq!(grid.fluid_fluid.of(10), &[9, 11]);
        assert_eq!(grid.fluid_fluid.of(0), &[1]);
        assert!(grid.fluid_wall.of(3).is_empty());
        assert_eq!(grid.fluid_fluid.pairs(), 50 * 2 - 2);
    }
}
