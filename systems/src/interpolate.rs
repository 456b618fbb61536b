//! The fluid at points that are not particles: gauges, line gauges, flood maps. Each is
//! the Shepard-normalised SPH interpolation of a frame (docs/method.md, E12):
//! f(p) = sum_j f_j V_j W(|p - x_j|, h_j) / sum_j V_j W(|p - x_j|, h_j), V_j = m_j / rho_j,
//! for the depth, the surface and the velocity; it reproduces uniform fields exactly.
//! The denominator, the columns' volume fraction at p, is 1 inside the water and falls
//! through 1/2 at its edge.

use glam::DVec2;
use rayon::prelude::*;
use swesph_engine::kernel::{SUPPORT, Wendland};
use swesph_engine::record::ParticleFrame;
use swesph_engine::scene::FrameField;

/// What E12 reads of a frame's columns.
pub const NEEDS: [FrameField; 5] = [
    FrameField::Depth,
    FrameField::Velocity,
    FrameField::H,
    FrameField::Mass,
    FrameField::Bed,
];

/// The volume fraction from which a point is in the water (E12): 1 inside, 1/2 on its
/// edge.
pub const WET_VOLUME: f64 = 0.5;

/// Depth and velocity at a point, interpolated from a frame.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PointSample {
    /// Depth (m).
    pub depth: f64,
    /// Water surface, depth + bed, interpolated as a whole: still water reads level.
    pub surface: f64,
    /// Depth-averaged velocity (m/s).
    pub velocity: DVec2,
}

/// The sums of E12 at one point.
#[derive(Debug, Clone, Copy, Default)]
pub struct ShepardSum {
    /// sum_j V_j W: the volume fraction.
    pub volume: f64,
    weighted: PointSample,
}

/// What one column brings to the sums of E12.
struct Column {
    /// V_j = m_j / (rho_w d_j).
    volume: f64,
    fields: PointSample,
}

impl Column {
    /// Column j of `frame`.
    fn of(frame: &ParticleFrame, water_density: f64, j: usize) -> Self {
        Self {
            volume: frame.mass[j] / (water_density * frame.depth[j]),
            fields: PointSample {
                depth: frame.depth[j],
                surface: frame.depth[j] + frame.bed[j],
                velocity: DVec2::new(frame.vx[j], frame.vy[j]),
            },
        }
    }
}

impl ShepardSum {
    /// Takes column `c` in, whose kernel is `w` at the point.
    #[inline]
    fn add(&mut self, c: &Column, w: f64) {
        let wv = w * c.volume;
        self.volume += wv;
        self.weighted.depth += wv * c.fields.depth;
        self.weighted.surface += wv * c.fields.surface;
        self.weighted.velocity += wv * c.fields.velocity;
    }

    /// The interpolated fields; zero where no column reaches (a dry gauge).
    pub fn sample(&self) -> PointSample {
        if self.volume > 0.0 {
            PointSample {
                depth: self.weighted.depth / self.volume,
                surface: self.weighted.surface / self.volume,
                velocity: self.weighted.velocity / self.volume,
            }
        } else {
            PointSample::default()
        }
    }
}

/// E12 at p over every column of `frame`.
pub fn shepard_sample(
    frame: &ParticleFrame,
    kernel: &Wendland,
    water_density: f64,
    p: DVec2,
) -> PointSample {
    let mut sum = ShepardSum::default();
    for j in 0..frame.x.len() {
        let r = (p - DVec2::new(frame.x[j], frame.y[j])).length();
        sum.add(
            &Column::of(frame, water_density, j),
            kernel.w(r, frame.h[j]),
        );
    }
    sum.sample()
}

/// The columns of a frame binned in square cells at least as wide as the largest
/// support, so that E12 at a point reads only the columns of the 3 x 3 cells around it:
/// for the point gauges, which would otherwise each read the whole frame.
pub struct FrameIndex<'f> {
    frame: &'f ParticleFrame,
    origin: DVec2,
    cell: f64,
    ncols: usize,
    nrows: usize,
    /// Cell c holds `order[start[c]..start[c + 1]]`, in frame order.
    start: Vec<usize>,
    order: Vec<usize>,
}

impl<'f> FrameIndex<'f> {
    /// Bins every column of `frame` (a counting sort). The cells widen, where the support
    /// is small against the water's extent, to keep them at most about four per column.
    pub fn new(frame: &'f ParticleFrame) -> Self {
        let n = frame.x.len();
        let at = |j: usize| DVec2::new(frame.x[j], frame.y[j]);
        let (lo, hi) = (0..n).fold(
            (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
            |(lo, hi), j| (lo.min(at(j)), hi.max(at(j))),
        );
        let reach = SUPPORT * frame.h.iter().cloned().fold(0.0, f64::max);
        let extent = (hi - lo).max(DVec2::ZERO);
        let fewest = ((extent.x + reach) * (extent.y + reach) / (4.0 * n.max(1) as f64)).sqrt();
        let cell = reach.max(fewest).max(f64::MIN_POSITIVE);
        let (ncols, nrows) = if n == 0 {
            (0, 0)
        } else {
            let count = |e: f64| (e / cell).floor() as usize + 1;
            (count(extent.x), count(extent.y))
        };
        let mut index = Self {
            frame,
            origin: lo,
            cell,
            ncols,
            nrows,
            start: vec![0; ncols * nrows + 1],
            order: vec![0; n],
        };
        // A column with no cell (a position not finite) is left out.
        let cells: Vec<Option<usize>> = (0..n).map(|j| index.cell_of(at(j))).collect();
        cells
            .iter()
            .flatten()
            .for_each(|&c| index.start[c + 1] += 1);
        (0..ncols * nrows).for_each(|c| index.start[c + 1] += index.start[c]);
        let mut next = index.start.clone();
        for (j, c) in cells.iter().enumerate() {
            if let &Some(c) = c {
                index.order[next[c]] = j;
                next[c] += 1;
            }
        }
        index.order.truncate(index.start[ncols * nrows]);
        index
    }

    /// The cell holding p, if any does.
    fn cell_of(&self, p: DVec2) -> Option<usize> {
        let q = ((p - self.origin) / self.cell).floor();
        let inside = q.x >= 0.0 && q.y >= 0.0;
        let (col, row) = (q.x as usize, q.y as usize);
        (inside && col < self.ncols && row < self.nrows).then_some(row * self.ncols + col)
    }

    /// E12 at p: [`shepard_sample`] over the columns that can reach p, in frame order,
    /// so the same sums to the bit.
    pub fn sample(&self, kernel: &Wendland, water_density: f64, p: DVec2) -> PointSample {
        let q = ((p - self.origin) / self.cell).floor();
        let span = |c: f64, n: usize| {
            let (lo, hi) = ((c - 1.0).max(0.0), (c + 1.0).min(n as f64 - 1.0));
            (lo <= hi).then_some((lo as usize, hi as usize))
        };
        let mut near = Vec::new();
        if let (Some((c0, c1)), Some((r0, r1))) = (span(q.x, self.ncols), span(q.y, self.nrows)) {
            for row in r0..=r1 {
                let (a, b) = (row * self.ncols + c0, row * self.ncols + c1);
                near.extend_from_slice(&self.order[self.start[a]..self.start[b + 1]]);
            }
        }
        near.sort_unstable();
        let frame = self.frame;
        let mut sum = ShepardSum::default();
        for j in near {
            let r = (p - DVec2::new(frame.x[j], frame.y[j])).length();
            sum.add(
                &Column::of(frame, water_density, j),
                kernel.w(r, frame.h[j]),
            );
        }
        sum.sample()
    }
}

/// Points on a square grid: `ncols` x `nrows`, `cell` apart, the south-west one at
/// `origin`; in row-major order from the south-west.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointGrid {
    /// Points per row, west to east.
    pub ncols: usize,
    /// Rows, south to north.
    pub nrows: usize,
    /// The south-west point (m).
    pub origin: DVec2,
    /// The spacing (m).
    pub cell: f64,
}

/// The sums of E12 over a band of points, a vector per sum.
struct BandSums {
    volume: Vec<f64>,
    depth: Vec<f64>,
    surface: Vec<f64>,
    vx: Vec<f64>,
    vy: Vec<f64>,
}

impl BandSums {
    fn new(n: usize) -> Self {
        let zeros = || vec![0.0; n];
        Self {
            volume: zeros(),
            depth: zeros(),
            surface: zeros(),
            vx: zeros(),
            vy: zeros(),
        }
    }

    /// The sums at point k.
    fn at(&self, k: usize) -> ShepardSum {
        ShepardSum {
            volume: self.volume[k],
            weighted: PointSample {
                depth: self.depth[k],
                surface: self.surface[k],
                velocity: DVec2::new(self.vx[k], self.vy[k]),
            },
        }
    }
}

/// Rows of a grid per band, the unit of parallel work: a constant, so that no sum depends
/// on the thread count.
const BAND_ROWS: usize = 8;

impl PointGrid {
    /// Point (col, row).
    pub fn point(&self, col: usize, row: usize) -> DVec2 {
        self.origin + self.cell * DVec2::new(col as f64, row as f64)
    }

    /// The indices, clipped to `0..n`, of the points within `s` of `c` along an axis whose
    /// point 0 lies at `o`.
    fn span(&self, c: f64, s: f64, o: f64, n: usize) -> Option<(usize, usize)> {
        let lo = ((c - s - o) / self.cell).ceil().max(0.0);
        let hi = ((c + s - o) / self.cell).floor().min(n as f64 - 1.0);
        (lo <= hi).then_some((lo as usize, hi as usize))
    }

    /// E12 at every point: `take(item, sum)` for each of `items` (one per point, in the
    /// grid's order) with the sums at its point. Each column is scattered onto the points
    /// within its support, the columns in frame order, in bands of rows in parallel: a
    /// column costs the points it reaches, and the sums do not depend on the thread count.
    pub fn sums<T: Send>(
        &self,
        frame: &ParticleFrame,
        kernel: &Wendland,
        water_density: f64,
        items: &mut [T],
        take: impl Fn(&mut T, &ShepardSum) + Sync,
    ) {
        assert_eq!(items.len(), self.ncols * self.nrows, "one item per point");
        let rows =
            |j: usize| self.span(frame.y[j], SUPPORT * frame.h[j], self.origin.y, self.nrows);
        // The columns reaching each band, in frame order (a counting sort).
        let bands = self.nrows.div_ceil(BAND_ROWS);
        let mut start = vec![0; bands + 1];
        let reach = |j: usize| rows(j).map_or(0..0, |(r0, r1)| r0 / BAND_ROWS..r1 / BAND_ROWS + 1);
        (0..frame.x.len()).for_each(|j| reach(j).for_each(|b| start[b + 1] += 1));
        (0..bands).for_each(|b| start[b + 1] += start[b]);
        let mut next = start.clone();
        let mut order = vec![0; start[bands]];
        for j in 0..frame.x.len() {
            for b in reach(j) {
                order[next[b]] = j;
                next[b] += 1;
            }
        }
        let band_items = self.ncols * BAND_ROWS;
        (items.par_chunks_mut(band_items).enumerate()).for_each(|(b, items)| {
            let first = b * BAND_ROWS;
            let mut sums = BandSums::new(items.len());
            let last = first + items.len() / self.ncols - 1;
            for &j in &order[start[b]..start[b + 1]] {
                let (at, s) = (kernel.at(frame.h[j]), SUPPORT * frame.h[j]);
                let c = Column::of(frame, water_density, j);
                let x = DVec2::new(frame.x[j], frame.y[j]);
                let Some((r0, r1)) = rows(j) else { continue };
                for row in r0.max(first)..=r1.min(last) {
                    let dy = self.origin.y + row as f64 * self.cell - x.y;
                    // The points of this row inside the support's circle; W is exactly
                    // 0 at any the rounding lets in beyond it.
                    let half = (s * s - dy * dy).max(0.0).sqrt();
                    let Some((c0, c1)) = self.span(x.x, half, self.origin.x, self.ncols) else {
                        continue;
                    };
                    let at_row = (row - first) * self.ncols;
                    let range = at_row + c0..at_row + c1 + 1;
                    let BandSums {
                        volume,
                        depth,
                        surface,
                        vx,
                        vy,
                    } = &mut sums;
                    let lanes = (volume[range.clone()].iter_mut())
                        .zip(&mut depth[range.clone()])
                        .zip(&mut surface[range.clone()])
                        .zip(&mut vx[range.clone()])
                        .zip(&mut vy[range]);
                    // A loop without branches, which the compiler vectorises.
                    for (k, ((((v, d), z), u), w)) in lanes.enumerate() {
                        let dx = self.origin.x + (c0 + k) as f64 * self.cell - x.x;
                        let wv = at.w((dx * dx + dy * dy).sqrt()) * c.volume;
                        *v += wv;
                        *d += wv * c.fields.depth;
                        *z += wv * c.fields.surface;
                        *u += wv * c.fields.velocity.x;
                        *w += wv * c.fields.velocity.y;
                    }
                }
            }
            for (k, item) in items.iter_mut().enumerate() {
                take(item, &sums.at(k));
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A frame of a 1 m x 1 m square of still water 0.3 m deep at spacing 0.05 m, bed 0.1.
    fn square() -> ParticleFrame {
        let (dx, n) = (0.05, 20);
        let mut f = ParticleFrame::default();
        for k in 0..n * n {
            f.x.push((k % n) as f64 * dx + 0.5 * dx);
            f.y.push((k / n) as f64 * dx + 0.5 * dx);
            f.depth.push(0.3);
            f.vx.push(0.2);
            f.vy.push(-0.1);
            f.h.push(1.3 * dx);
            f.mass.push(1000.0 * 0.3 * dx * dx);
            f.bed.push(0.1);
        }
        f
    }

    #[test]
    fn the_indexed_sample_is_the_sample_over_every_column_to_the_bit() {
        let mut f = square();
        // A deeper, wider column off the square's corner, and one alone far away.
        f.x.extend([1.2, 9.0]);
        f.y.extend([1.1, -4.0]);
        f.depth.extend([0.5, 0.01]);
        f.vx.extend([-0.4, 1.0]);
        f.vy.extend([0.3, 0.0]);
        f.h.extend([0.2, 0.05]);
        f.mass.extend([20.0, 0.1]);
        f.bed.extend([0.0, 0.2]);
        let kernel = Wendland::new(2);
        let index = FrameIndex::new(&f);
        for k in 0..2000 {
            let p = DVec2::new(
                -0.3 + 0.0071 * (k % 50) as f64 * 5.0,
                -0.3 + 0.0093 * (k / 50) as f64 * 5.0,
            );
            for p in [p, DVec2::new(9.0 + 0.001 * k as f64, -4.0)] {
                let (all, near) = (
                    shepard_sample(&f, &kernel, 1000.0, p),
                    index.sample(&kernel, 1000.0, p),
                );
                assert_eq!(all, near, "{p}");
            }
        }
    }

    #[test]
    fn the_grid_sums_are_the_sums_over_every_column() {
        let f = square();
        let kernel = Wendland::new(2);
        // Points 0.05 m apart from (-0.2, -0.2) to (1.25, 1.2), four bands of rows.
        let grid = PointGrid {
            ncols: 30,
            nrows: 29,
            origin: DVec2::splat(-0.2),
            cell: 0.05,
        };
        let mut sums = vec![ShepardSum::default(); grid.ncols * grid.nrows];
        grid.sums(&f, &kernel, 1000.0, &mut sums, |item, sum| *item = *sum);
        let at = |col: usize, row: usize| (grid.point(col, row), sums[row * grid.ncols + col]);
        for (col, row) in (0..grid.nrows).flat_map(|row| (0..grid.ncols).map(move |c| (c, row))) {
            let (p, near) = at(col, row);
            let all = shepard_sample(&f, &kernel, 1000.0, p);
            let near = near.sample();
            assert!(
                (all.depth - near.depth).abs() < 1e-12,
                "{p}: {all:?} {near:?}"
            );
            assert!((all.velocity - near.velocity).length() < 1e-12, "{p}");
        }
        // Uniform fields come out exactly; the volume fraction is 1 inside, about 1/2 on
        // the water's edge, 0 beyond the support.
        let inside = at(14, 14).1;
        assert!((inside.sample().surface - 0.4).abs() < 1e-12);
        assert!((inside.volume - 1.0).abs() < 0.02, "{}", inside.volume);
        let edge = at(24, 14).1.volume;
        assert!((edge - 0.5).abs() < 0.05, "{edge}");
        assert_eq!(at(28, 14).1.volume, 0.0);
    }
}
