//! Bed particles (E6): a fixed uniform grid of particles carrying the bed elevation b and
//! the Manning coefficient n, and the interpolation of the bed at any point. The grid is
//! regular, so the bed particles near a point are found by index arithmetic; they are
//! spawned row by row, so that a bed particle's row in its table is its grid index.
//!
//! At a point x, over the bed particles k within 2 h_b (d_k = x_k - x, W_k = W(|d_k|, h_b)):
//! - n (and any other bed field) by the Shepard sum sum_k n_k W_k / sum_k W_k;
//! - b, grad b and the curvature tensor k = grad grad b together, by the kernel-weighted
//!   least-squares fit of a quadratic, b_k ~ b + grad b . d_k + d_k . k d_k / 2
//!   (moving least squares; Dilts 1999). This is the kernel correction of Bonet & Lok
//!   (1999) carried to second order: their corrected gradient is exact for a linear bed,
//!   this fit for a quadratic one, whatever the offset of x from the bed grid. (With the
//!   first-order correction, the O(h) gradient error on the parabolic bump of the lake
//!   at rest drove currents of 1e-3 m/s.) Its second derivatives take the place of the
//!   integral curvature of Cleary & Monaghan (1999), which on the bed lattice is off by
//!   the lattice error of its kernel moment (about 3 % at h_b = 1.2 dx).
//!   Where the bed particles in reach cannot carry a quadratic (the grid's edge), the
//!   fit drops to a plane, then to the Shepard value.
//!
//! The bed does not change during a run, so the fit is made once, at every bed particle
//! ([`BedFit`]). A column between bed particles blends the quadratics of the 2^D around
//! it with bilinear weights w_c: b = sum_c w_c Q_c(x), grad b = sum_c w_c grad Q_c(x),
//! k = sum_c w_c k_c. On a quadratic bed every Q_c is the bed itself, so the blend is
//! exact wherever the fit is; elsewhere it differs from a fit at x by O(h^3) in b. It
//! costs 2^D quadratic evaluations per column instead of a fit over some 20 bed
//! particles and a 6 x 6 solve.

use crate::parallel::MIN_PARALLEL_LEN;
use bevy_ecs::prelude::*;
use glam::{DMat2, DVec2};
use rayon::prelude::*;

use crate::kernel::{SUPPORT, Wendland};

/// The layout of the bed particles: particle (i, j) sits at origin + spacing (i, j) and
/// is row j nx + i of the bed table. In 1-D, ny = 1 and y = 0.
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct BedGrid {
    /// Position of bed particle (0, 0) (m).
    pub origin: DVec2,
    /// Their spacing (m).
    pub spacing: f64,
    /// Bed particles along x.
    pub nx: usize,
    /// Bed particles along y (1 in 1-D).
    pub ny: usize,
    /// Smoothing length h_b of the bed interpolation (m).
    pub h: f64,
    /// The kernel of the bed interpolation.
    pub kernel: Wendland,
}

/// The bed as a fluid particle sees it. The default is a flat bed at 0 (glam's default
/// DMat2 is the identity, not zero, so it is spelt out).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BedPoint {
    /// b (m).
    pub elevation: f64,
    /// grad b.
    pub gradient: DVec2,
    /// k = grad grad b (1/m); only the xx entry in 1-D.
    pub curvature: DMat2,
}

impl Default for BedPoint {
    fn default() -> Self {
        Self {
            elevation: 0.0,
            gradient: DVec2::ZERO,
            curvature: DMat2::ZERO,
        }
    }
}

impl BedGrid {
    /// Bed particles.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// True for a grid of none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// 1 where the grid is one row, else 2.
    pub fn dimension(&self) -> usize {
        self.kernel.dim()
    }

    /// Position of bed particle k.
    pub fn position(&self, k: usize) -> DVec2 {
        let (i, j) = (k % self.nx, k / self.nx);
        self.origin + self.spacing * DVec2::new(i as f64, j as f64)
    }

    /// Lower and upper corners of the grid.
    pub fn bounds(&self) -> (DVec2, DVec2) {
        (self.origin, self.position(self.len() - 1))
    }

    /// Calls f(k, x - x_k) for every bed particle k with |x - x_k| < 2 h_b, row by row.
    #[inline]
    fn for_each_near(&self, x: DVec2, mut f: impl FnMut(usize, DVec2)) {
        let reach = SUPPORT * self.h;
        let range = |centre: f64, origin: f64, n: usize| {
            let lo = ((centre - reach - origin) / self.spacing).ceil().max(0.0);
            let hi = ((centre + reach - origin) / self.spacing)
                .floor()
                .min(n as f64 - 1.0);
            (lo as usize, hi)
        };
        let (i0, i1) = range(x.x, self.origin.x, self.nx);
        let (j0, j1) = if self.ny == 1 {
            (0, 0.0)
        } else {
            range(x.y, self.origin.y, self.ny)
        };
        if i1 < i0 as f64 || j1 < j0 as f64 {
            return;
        }
        for j in j0..=j1 as usize {
            for i in i0..=i1 as usize {
                let k = j * self.nx + i;
                let d = x - self.position(k);
                if d.length_squared() < reach * reach {
                    f(k, d);
                }
            }
        }
    }

    /// The Shepard-normalised value of a bed field at x; None where no bed particle is
    /// within reach.
    pub fn shepard(&self, x: DVec2, field: impl Fn(usize) -> f64) -> Option<f64> {
        let (mut weight, mut sum) = (0.0, 0.0);
        self.for_each_near(x, |k, d| {
            let w = self.kernel.w(d.length(), self.h);
            weight += w;
            sum += w * field(k);
        });
        (weight > 0.0).then(|| sum / weight)
    }

    /// b, grad b and k at x (see the module notes); None where no bed particle is within
    /// reach.
    pub fn sample(&self, x: DVec2, elevation: impl Fn(usize) -> f64) -> Option<BedPoint> {
        let one_d = self.dimension() == 1;
        // The basis in s = (x_k - x) / h_b, so that the normal equations are of order one.
        // 1-D: 1, s, s^2/2; 2-D: 1, s_x, s_y, s_x^2/2, s_x s_y, s_y^2/2.
        let n = if one_d { 3 } else { 6 };
        let basis = |s: DVec2| -> [f64; 6] {
            if one_d {
                [1.0, s.x, 0.5 * s.x * s.x, 0.0, 0.0, 0.0]
            } else {
                [1.0, s.x, s.y, 0.5 * s.x * s.x, s.x * s.y, 0.5 * s.y * s.y]
            }
        };
        let mut normal = [[0.0; 6]; 6];
        let mut rhs = [0.0; 6];
        self.for_each_near(x, |k, d| {
            let w = self.kernel.w(d.length(), self.h);
            let p = basis(-d / self.h);
            let b = elevation(k);
            for r in 0..n {
                rhs[r] += w * p[r] * b;
                for c in 0..n {
                    normal[r][c] += w * p[r] * p[c];
                }
            }
        });
        if normal[0][0] == 0.0 {
            return None;
        }
        let plane = 1 + self.dimension();
        let (c, order) = match solve(normal, rhs, n) {
            Some(c) => (c, 2),
            None => match solve(normal, rhs, plane) {
                Some(c) => (c, 1),
                None => ([rhs[0] / normal[0][0], 0.0, 0.0, 0.0, 0.0, 0.0], 0),
            },
        };
        let (h, h2) = (self.h, self.h * self.h);
        let curved = if order == 2 { 1.0 } else { 0.0 };
        Some(if one_d {
            BedPoint {
                elevation: c[0],
                gradient: DVec2::new(c[1] / h, 0.0),
                curvature: DMat2::from_diagonal(DVec2::new(curved * c[2] / h2, 0.0)),
            }
        } else {
            let (kxx, kxy, kyy) = (c[3] / h2, c[4] / h2, c[5] / h2);
            BedPoint {
                elevation: c[0],
                gradient: DVec2::new(c[1], c[2]) / h,
                curvature: curved * DMat2::from_cols(DVec2::new(kxx, kxy), DVec2::new(kxy, kyy)),
            }
        })
    }
}

/// The bed fitted at every bed particle, for sampling between them (see the module
/// notes).
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct BedFit {
    /// The bed particles the fit was made on.
    pub grid: BedGrid,
    nodes: Vec<BedPoint>,
}

impl BedFit {
    /// Fits the bed `elevation` (by grid index) at every bed particle.
    pub fn new(grid: BedGrid, elevation: impl Fn(usize) -> f64 + Sync) -> Self {
        let nodes = (0..grid.len())
            .into_par_iter()
            .with_min_len(MIN_PARALLEL_LEN)
            .map(|k| {
                grid.sample(grid.position(k), &elevation)
                    .expect("a bed particle is within reach of itself")
            })
            .collect();
        Self { grid, nodes }
    }

    /// b, grad b and k at x, blended from the bed particles around it; None more than
    /// half a bed spacing beyond the outermost bed particles. Within that margin the edge
    /// particles' quadratics reach out: a column at an open boundary can cross the
    /// segment, where the bed particles end, and come back within a step.
    pub fn at(&self, x: DVec2) -> Option<BedPoint> {
        const MARGIN: f64 = 0.5;
        let g = &self.grid;
        let s = (x - g.origin) / g.spacing;
        // The cell [i, i + 1] holding s along an axis of n particles, and the offset in it.
        let cell = |s: f64, n: usize| -> Option<(usize, f64)> {
            if !(s >= -MARGIN && s <= (n - 1) as f64 + MARGIN) {
                return None;
            }
            let i = (s.floor().max(0.0) as usize).min(n.saturating_sub(2));
            Some((i, (s - i as f64).clamp(0.0, 1.0)))
        };
        let (i, fx) = cell(s.x, g.nx)?;
        let (j, fy) = if g.ny == 1 {
            (0, 0.0)
        } else {
            cell(s.y, g.ny)?
        };
        let mut blend = BedPoint::default();
        let corners = [
            (0, 0, (1.0 - fx) * (1.0 - fy)),
            (1, 0, fx * (1.0 - fy)),
            (0, 1, (1.0 - fx) * fy),
            (1, 1, fx * fy),
        ];
        for (di, dj, w) in corners {
            if w == 0.0 {
                continue;
            }
            let k = (j + dj) * g.nx + i + di;
            let node = &self.nodes[k];
            let d = x - g.position(k);
            let slope = node.gradient + node.curvature * d;
            blend.elevation +=
                w * (node.elevation + node.gradient.dot(d) + 0.5 * d.dot(node.curvature * d));
            blend.gradient += w * slope;
            blend.curvature += w * node.curvature;
        }
        Some(blend)
    }
}

/// Solves the leading m x m block of `a` c = `r` by Gaussian elimination with partial
/// pivoting; None when the block is (near) singular.
fn solve(mut a: [[f64; 6]; 6], mut r: [f64; 6], m: usize) -> Option<[f64; 6]> {
    let scale = a[0][0];
    for col in 0..m {
        let pivot = (col..m).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col].abs() <= 1e-9 * scale {
            return None;
        }
        a.swap(col, pivot);
        r.swap(col, pivot);
        let (top, below) = a.split_at_mut(col + 1);
        let pivot_row = &top[col];
        for (offset, row) in below[..m - col - 1].iter_mut().enumerate() {
            let f = row[col] / pivot_row[col];
            for (x, p) in row[col..m].iter_mut().zip(&pivot_row[col..m]) {
                *x -= f * p;
            }
            r[col + 1 + offset] -= f * r[col];
        }
    }
    let mut c = [0.0; 6];
    for row in (0..m).rev() {
        let tail: f64 = (row + 1..m).map(|k| a[row][k] * c[k]).sum();
        c[row] = (r[row] - tail) / a[row][row];
    }
    Some(c)
}
#[cfg(test)]
mod tests {
    use super::*;

    fn grid(dimension: usize, n: usize) -> BedGrid {
        BedGrid {
            origin: DVec2::ZERO,
            spacing: 0.1,
            nx: n,
            ny: if dimension == 1 { 1 } else { n },
            h: 0.12,
            kernel: Wendland::new(dimension),
        }
    }

    #[test]
    fn linear_bed_has_exact_gradient_and_no_curvature() {
        for dim in [1, 2] {
            let g = grid(dim, 40);
            let bed = |p: DVec2| 0.3 + 0.7 * p.x - if dim == 2 { 0.4 * p.y } else { 0.0 };
            let values: Vec<f64> = (0..g.len()).map(|k| bed(g.position(k))).collect();
            let x = DVec2::new(1.234, if dim == 2 { 2.071 } else { 0.0 });
            let s = g.sample(x, |k| values[k]).unwrap();
            assert!((s.elevation - bed(x)).abs() < 1e-12, "{dim}-D: {s:?}");
            let expected = DVec2::new(0.7, if dim == 2 { -0.4 } else { 0.0 });
            assert!((s.gradient - expected).length() < 1e-12, "{dim}-D: {s:?}");
            assert!(s.curvature.abs().to_cols_array().iter().all(|c| *c < 1e-9));
        }
    }

    #[test]
    fn quadratic_bed_is_fitted_exactly() {
        let g = grid(2, 60);
        let bed = |p: DVec2| 0.5 * (p.x - 3.0).powi(2) + 0.25 * (p.y - 3.0).powi(2);
        let values: Vec<f64> = (0..g.len()).map(|k| bed(g.position(k))).collect();
        let x = DVec2::new(3.37, 2.81);
        let s = g.sample(x, |k| values[k]).unwrap();
        assert!((s.elevation - bed(x)).abs() < 1e-12, "{s:?}");
        assert!((s.curvature.x_axis.x - 1.0).abs() < 1e-9, "{s:?}");
        assert!((s.curvature.y_axis.y - 0.5).abs() < 1e-9, "{s:?}");
        assert!(s.curvature.x_axis.y.abs() < 1e-9, "{s:?}");
        assert!(
            (s.gradient - DVec2::new(0.37, -0.095)).length() < 1e-10,
            "{s:?}"
        );
        let line = grid(1, 60);
        let bed1 = |p: DVec2| 0.5 * (p.x - 3.0).powi(2);
        let values: Vec<f64> = (0..line.len()).map(|k| bed1(line.position(k))).collect();
        let s = line.sample(DVec2::new(3.37, 0.0), |k| values[k]).unwrap();
        assert!((s.curvature.x_axis.x - 1.0).abs() < 1e-9, "{s:?}");
        assert!((s.gradient.x - 0.37).abs() < 1e-10, "{s:?}");
        // At the grid's edge the fit still holds a plane.
        let edge = line.sample(DVec2::new(5.95, 0.0), |k| values[k]).unwrap();
        assert!((edge.gradient.x - 2.95).abs() < 0.1, "{edge:?}");
    }

    #[test]
    fn nothing_beyond_the_grid() {
        let g = grid(2, 10);
        assert!(g.sample(DVec2::new(5.0, 5.0), |_| 0.0).is_none());
        assert!(g.shepard(DVec2::new(0.95, 0.5), |_| 2.0).unwrap() == 2.0);
    }

    #[test]
    fn the_blended_fit_is_exact_on_a_quadratic_and_close_to_a_fit_elsewhere() {
        let g = grid(2, 60);
        let quadratic = |p: DVec2| 0.5 * (p.x - 3.0).powi(2) + 0.25 * (p.y - 3.0).powi(2);
        let fit = BedFit::new(g.clone(), |k| quadratic(g.position(k)));
        let x = DVec2::new(3.37, 2.81);
        let s = fit.at(x).unwrap();
        assert!((s.elevation - quadratic(x)).abs() < 1e-12, "{s:?}");
        assert!(
            (s.gradient - DVec2::new(0.37, -0.095)).length() < 1e-10,
            "{s:?}"
        );
        assert!((s.curvature.x_axis.x - 1.0).abs() < 1e-9, "{s:?}");
        // A Gaussian hill 0.12 m wide on the 0.1 m grid: blend and point fit agree to
        // O(h^3).
        let hill =
            |p: DVec2| (-(p - DVec2::splat(3.0)).length_squared() / (2.0 * 0.25f64.powi(2))).exp();
        let values: Vec<f64> = (0..g.len()).map(|k| hill(g.position(k))).collect();
        let fit = BedFit::new(g.clone(), |k| values[k]);
        let x = DVec2::new(3.13, 2.94);
        let (blend, point) = (fit.at(x).unwrap(), g.sample(x, |k| values[k]).unwrap());
        assert!(
            (blend.elevation - point.elevation).abs() < 5e-3,
            "{blend:?} {point:?}"
        );
        assert!((blend.elevation - hill(x)).abs() < 1e-2, "{blend:?}");
        assert!(
            fit.at(DVec2::new(6.0, 1.0)).is_none(),
            "beyond the last bed particle"
        );
    }
}
