//! The cell-linked grids of the neighbour search: points binned into levels by radius,
//! each level a grid of cells half as wide as its largest radius (the module doc of
//! `grid`).

use crate::parallel::MIN_PARALLEL_LEN;
use glam::DVec2;
use rayon::prelude::*;

/// Ratio of the largest to the smallest radius of a level: a fine ratio keeps the
/// candidates near the neighbours (q = 2 gave 11x).
const LEVEL_RATIO: f64 = 1.25;

/// Cells per level radius. A query of radius R covers (2 R + R / CELLS_PER_RADIUS)^2 of
/// candidates for its pi R^2 of neighbours: 4.5x with one cell per radius, 2x with two.
const CELLS_PER_RADIUS: f64 = 2.0;

/// Cells per point of a level at most, beyond a million: points spread far apart for
/// their radii get wider cells rather than a table the machine cannot hold (a wall
/// particle put at 1e308 m made the cell count wrap round).
const MAX_CELLS_PER_POINT: f64 = 64.0;
const MAX_CELLS_ANYWAY: f64 = 1_048_576.0;

/// A cell-linked grid over points with individual search radii.
#[derive(Default, Debug)]
pub struct PointGrid {
    levels: Vec<Level>,
    pub(super) level_of: Vec<u8>,
    /// Each point's cell in its level.
    cell_of: Vec<u32>,
}

#[derive(Default, Debug)]
pub(super) struct Level {
    /// The largest radius of the level's points.
    radius: f64,
    cell: f64,
    inv_cell: f64,
    origin: DVec2,
    nx: usize,
    ny: usize,
    /// Points of cell c are entries cell_start[c]..cell_start[c + 1] below.
    cell_start: Vec<u32>,
    /// Summed-area table of the points per cell: entry (iy, ix) of the (ny + 1) x (nx + 1)
    /// table counts the points in cells [0, ix) x [0, iy).
    counted: Vec<u32>,
    ids: Vec<u32>,
    points: Vec<DVec2>,
    /// The points' radii squared: max(R, R_j)^2 is max(R^2, R_j^2), to the bit.
    radii_sq: Vec<f64>,
    lo: DVec2,
    hi: DVec2,
    count: usize,
}

impl PointGrid {
    /// The levels holding any point.
    #[cfg(test)]
    pub(super) fn occupied_levels(&self) -> usize {
        self.levels.iter().filter(|l| l.count > 0).count()
    }
}

impl PointGrid {
    /// Bins `points` (with support radii `radii`) into the levels. Allocates only when the
    /// grid grows.
    pub fn rebuild(&mut self, points: impl Fn(usize) -> DVec2 + Sync, radii: &[f64]) {
        for level in &mut self.levels {
            level.empty_out();
        }
        if radii.is_empty() {
            return;
        }
        // Each point's level, then (after the levels' extents) its cell, in parallel: the
        // logarithms and the cell indices are most of a serial binning's cost.
        let base = radii.par_iter().copied().reduce(|| f64::INFINITY, f64::min);
        self.level_of.resize(radii.len(), 0);
        (&mut self.level_of, radii)
            .into_par_iter()
            .with_min_len(MIN_PARALLEL_LEN)
            .for_each(|(l, &r)| {
                let level = ((r / base).ln() / LEVEL_RATIO.ln()).floor().max(0.0) as usize;
                *l = level.min(255) as u8;
            });
        for (i, &l) in self.level_of.iter().enumerate() {
            let l = l as usize;
            if l >= self.levels.len() {
                // A new level starts as an emptied one, its bounds unset (not at the
                // origin, which would tie the cells to the history of the grid).
                self.levels.resize_with(l + 1, || {
                    let mut level = Level::default();
                    level.empty_out();
                    level
                });
            }
            self.levels[l].add(points(i), radii[i]);
        }
        for level in &mut self.levels {
            level.prepare();
        }
        self.cell_of.resize(radii.len(), 0);
        let levels = &self.levels;
        (&mut self.cell_of, &self.level_of)
            .into_par_iter()
            .with_min_len(MIN_PARALLEL_LEN)
            .enumerate()
            .for_each(|(i, (c, &l))| *c = levels[l as usize].cell_of(points(i)) as u32);
        for (&c, &l) in self.cell_of.iter().zip(&self.level_of) {
            self.levels[l as usize].cell_start[c as usize + 1] += 1;
        }
        for level in self.levels.iter_mut().filter(|l| l.count > 0) {
            level.count_areas();
            for c in 1..level.cell_start.len() {
                level.cell_start[c] += level.cell_start[c - 1];
            }
        }
        // Counting sort, stable in particle order; cell_start[c] serves as the fill cursor
        // of cell c and ends as the start of cell c + 1, so shift it back afterwards.
        for (i, (&c, &l)) in self.cell_of.iter().zip(&self.level_of).enumerate() {
            let level = &mut self.levels[l as usize];
            let slot = level.cell_start[c as usize] as usize;
            level.cell_start[c as usize] += 1;
            level.ids[slot] = i as u32;
            level.points[slot] = points(i);
            level.radii_sq[slot] = radii[i] * radii[i];
        }
        for level in self.levels.iter_mut().filter(|l| l.count > 0) {
            level.cell_start.rotate_right(1);
            level.cell_start[0] = 0;
        }
    }

    /// Calls `f(j)` for every point j with |x - x_j| < max(radius, radius_j), in a fixed
    /// order (level, row, cell, particle index).
    #[inline]
    pub fn for_each_within(&self, x: DVec2, radius: f64, mut f: impl FnMut(u32)) {
        let radius_sq = radius * radius;
        let levels = self.levels.len();
        let reach = |level: &Level| radius.max(level.radius);
        self.for_each_candidate(x, levels, reach, |j, _, r_sq, r_sq_j| {
            if r_sq < radius_sq.max(r_sq_j) {
                f(j)
            }
        });
    }

    /// Calls `f(j, level, r^2, R_j^2)` for every point j of levels 0..levels in the cells
    /// within `reach(level)` of x, in the order of [`PointGrid::for_each_within`].
    #[inline]
    pub(super) fn for_each_candidate(
        &self,
        x: DVec2,
        levels: usize,
        reach: impl Fn(&Level) -> f64,
        mut f: impl FnMut(u32, usize, f64, f64),
    ) {
        let below = self.levels.iter().take(levels).enumerate();
        for (l, level) in below.filter(|(_, level)| level.count > 0) {
            let reach = reach(level);
            let lo = x - DVec2::splat(reach);
            let hi = x + DVec2::splat(reach);
            if lo.x > level.hi.x || lo.y > level.hi.y || hi.x < level.lo.x || hi.y < level.lo.y {
                continue;
            }
            let (ix0, iy0) = level.clamped_cell(lo);
            let (ix1, iy1) = level.clamped_cell(hi);
            // A level of few points (the large radii at a front) often has none in reach;
            // one look at its table then spares a visit to each row.
            if iy1 > iy0 && level.none_in(ix0, iy0, ix1, iy1) {
                continue;
            }
            for iy in iy0..=iy1 {
                let row = iy * level.nx;
                let cells =
                    level.cell_start[row + ix0] as usize..level.cell_start[row + ix1 + 1] as usize;
                let candidates = (level.points[cells.clone()].iter())
                    .zip(&level.radii_sq[cells.clone()])
                    .zip(&level.ids[cells]);
                for ((&p, &r_sq), &id) in candidates {
                    f(id, l, (p - x).length_squared(), r_sq);
                }
            }
        }
    }
}

impl Level {
    /// No points yet: count and radius zero, bounds inverted for the min/max that follow.
    fn empty_out(&mut self) {
        self.count = 0;
        self.radius = 0.0;
        self.lo = DVec2::splat(f64::INFINITY);
        self.hi = DVec2::splat(f64::NEG_INFINITY);
    }

    /// Counts a point of radius r at p in the level.
    fn add(&mut self, p: DVec2, r: f64) {
        self.count += 1;
        self.radius = self.radius.max(r);
        self.lo = self.lo.min(p);
        self.hi = self.hi.max(p);
    }

    fn prepare(&mut self) {
        let cell = self.radius / CELLS_PER_RADIUS;
        self.cell = cell;
        self.cell_start.clear();
        if self.count == 0 {
            return;
        }
        self.origin = self.lo;
        let extent = self.hi - self.lo;
        let cells = |c: f64| ((extent.x / c).floor() + 1.0) * ((extent.y / c).floor() + 1.0);
        let most = (MAX_CELLS_PER_POINT * self.count as f64).max(MAX_CELLS_ANYWAY);
        let cell = if cells(cell) <= most {
            cell
        } else {
            // Points far apart for their radii: wider cells, about sqrt(most) a side (one
            // cell, inv_cell 0, where the extent overflows).
            cell.max(extent.x.max(extent.y) / most.sqrt())
        };
        self.cell = cell;
        self.inv_cell = 1.0 / cell;
        self.nx = (extent.x / cell).floor() as usize + 1;
        self.ny = (extent.y / cell).floor() as usize + 1;
        self.cell_start.resize(self.nx * self.ny + 1, 0);
        self.ids.resize(self.count, 0);
        self.points.resize(self.count, DVec2::ZERO);
        self.radii_sq.resize(self.count, 0.0);
    }

    /// Fills the summed-area table from the per-cell counts that `cell_start[c + 1]` holds
    /// before its prefix sum.
    fn count_areas(&mut self) {
        let w = self.nx + 1;
        self.counted.clear();
        self.counted.resize(w * (self.ny + 1), 0);
        for iy in 0..self.ny {
            let mut row = 0;
            for ix in 0..self.nx {
                row += self.cell_start[iy * self.nx + ix + 1];
                self.counted[(iy + 1) * w + ix + 1] = self.counted[iy * w + ix + 1] + row;
            }
        }
    }

    /// Whether cells [ix0, ix1] x [iy0, iy1] hold no point.
    #[inline]
    fn none_in(&self, ix0: usize, iy0: usize, ix1: usize, iy1: usize) -> bool {
        let w = self.nx + 1;
        let at = |ix: usize, iy: usize| self.counted[iy * w + ix];
        at(ix1 + 1, iy1 + 1) + at(ix0, iy0) == at(ix0, iy1 + 1) + at(ix1 + 1, iy0)
    }

    #[inline]
    fn clamped_cell(&self, p: DVec2) -> (usize, usize) {
        let c = ((p - self.origin) * self.inv_cell).floor();
        let ix = c.x.clamp(0.0, (self.nx - 1) as f64) as usize;
        let iy = c.y.clamp(0.0, (self.ny - 1) as f64) as usize;
        (ix, iy)
    }

    #[inline]
    fn cell_of(&self, p: DVec2) -> usize {
        let (ix, iy) = self.clamped_cell(p);
        iy * self.nx + ix
    }
}
