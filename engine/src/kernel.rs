//! E1: the Wendland C2 kernel, W(r, h) = a_D (1 - q/2)^4 (2q + 1) for q = r/h in [0, 2],
//! with a_1 = 3/(4h) and a_2 = 7/(4 pi h^2). Support radius 2h.

use std::f64::consts::PI;
use wide::f64x4;

/// Support radius in units of h.
pub const SUPPORT: f64 = 2.0;

/// The Wendland C2 kernel in D = 1 or 2 dimensions (E1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wendland {
    /// a_D h^D: the normalisation without its h dependence.
    norm: f64,
    dim: i32,
}

impl Wendland {
    /// The kernel in `dim` dimensions (1 or 2).
    pub fn new(dim: usize) -> Self {
        let norm = match dim {
            1 => 3.0 / 4.0,
            2 => 7.0 / (4.0 * PI),
            _ => panic!("the Wendland kernel is defined here for D = 1 or 2, not {dim}"),
        };
        Self {
            norm,
            dim: dim as i32,
        }
    }

    /// Its dimension.
    pub fn dim(&self) -> usize {
        self.dim as usize
    }

    /// The kernel at smoothing length h, its factors computed once for many r.
    #[inline]
    pub fn at(&self, h: f64) -> KernelAt {
        let inv_h = 1.0 / h;
        let a = if self.dim == 1 {
            self.norm * inv_h
        } else {
            self.norm * inv_h * inv_h
        };
        KernelAt {
            inv_h,
            a,
            support_sq: SUPPORT * SUPPORT * h * h,
        }
    }

    /// W(r, h).
    #[inline]
    pub fn w(&self, r: f64, h: f64) -> f64 {
        self.at(h).w(r)
    }

    /// dW/dr(r, h), never positive.
    #[inline]
    pub fn dw_dr(&self, r: f64, h: f64) -> f64 {
        self.at(h).dw_dr(r)
    }

    /// W and dW/dr together.
    #[inline]
    pub fn w_and_dw_dr(&self, r: f64, h: f64) -> (f64, f64) {
        self.at(h).w_and_dw_dr(r)
    }
}

/// The Wendland kernel at one smoothing length h: 1/h and a_D(h) computed once, so that
/// a sum over neighbours multiplies rather than divides.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct KernelAt {
    /// 1 / h.
    pub inv_h: f64,
    /// a_D(h).
    pub a: f64,
    /// (2 h)^2: pairs at r^2 at or beyond it do not interact.
    pub support_sq: f64,
}

impl KernelAt {
    /// q = r / h, held at the support's edge beyond it, where W and dW/dr are exactly
    /// zero.
    #[inline]
    fn q(&self, r: f64) -> f64 {
        (r * self.inv_h).min(SUPPORT)
    }

    /// W(r) = a_D (1 - q/2)^4 (2q + 1).
    #[inline]
    pub fn w(&self, r: f64) -> f64 {
        let q = self.q(r);
        let s = 1.0 - 0.5 * q;
        let s2 = s * s;
        self.a * s2 * s2 * (2.0 * q + 1.0)
    }

    /// dW/dr(r) = -5 a_D q (1 - q/2)^3 / h.
    #[inline]
    pub fn dw_dr(&self, r: f64) -> f64 {
        let q = self.q(r);
        let s = 1.0 - 0.5 * q;
        -5.0 * self.a * self.inv_h * q * s * s * s
    }

    /// W and dW/dr together, sharing the common factors.
    #[inline]
    pub fn w_and_dw_dr(&self, r: f64) -> (f64, f64) {
        let q = self.q(r);
        let s = 1.0 - 0.5 * q;
        let s3 = s * s * s;
        (
            self.a * s3 * s * (2.0 * q + 1.0),
            -5.0 * self.a * self.inv_h * q * s3,
        )
    }

    /// W and r dW/dr = -5 a_D q^2 (1 - q/2)^3 at four distances, exactly zero from the
    /// support's edge on: the terms of E2 and E4.
    #[inline(always)]
    pub fn w_and_r_dw_dr_x4(&self, r: f64x4) -> (f64x4, f64x4) {
        let splat = f64x4::splat;
        let q = (r * splat(self.inv_h)).min(splat(SUPPORT));
        let s = splat(1.0) - splat(0.5) * q;
        let s3 = s * s * s;
        (
            splat(self.a) * s3 * s * (splat(2.0) * q + splat(1.0)),
            splat(-5.0 * self.a) * q * q * s3,
        )
    }
}

/// The four lanes of a partial sum of kernel terms added in a fixed order,
/// (0 + 1) + (2 + 3), so that a sum rounds the same on every run.
#[inline(always)]
pub fn sum_lanes(v: f64x4) -> f64 {
    let a = v.to_array();
    (a[0] + a[1]) + (a[2] + a[3])
}

/// dW/dr / r = -5 a_D (1 - q/2)^3 / h^2 at four distances, from the lanes' 1/h and a_D(h):
/// the factor of a kernel gradient, gradW = (dW/dr / r) x_ij, without a division by r,
/// finite at r = 0 and zero from the support's edge on.
#[inline(always)]
pub fn dw_dr_over_r_x4(inv_h: f64x4, a: f64x4, r: f64x4) -> f64x4 {
    let s = f64x4::splat(1.0) - f64x4::splat(0.5) * (r * inv_h).min(f64x4::splat(SUPPORT));
    f64x4::splat(-5.0) * a * inv_h * inv_h * s * s * s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integral of W over the plane (or line) by a fine midpoint rule.
    fn integral(k: &Wendland, h: f64) -> f64 {
        let n = 2000;
        let dr = SUPPORT * h / n as f64;
        (0..n)
            .map(|i| {
                let r = (i as f64 + 0.5) * dr;
                let shell = if k.dim() == 1 { 2.0 } else { 2.0 * PI * r };
                k.w(r, h) * shell * dr
            })
            .sum()
    }

    #[test]
    fn kernel_is_normalised_in_1d_and_2d() {
        for dim in [1, 2] {
            let k = Wendland::new(dim);
            let i = integral(&k, 0.37);
            assert!((i - 1.0).abs() < 1e-6, "D = {dim}: integral {i}");
        }
    }

    #[test]
    fn derivative_matches_finite_difference() {
        let k = Wendland::new(2);
        let h = 0.8;
        for r in [0.1, 0.5, 1.0, 1.5, 1.9] {
            let e = 1e-6;
            let fd = (k.w(r + e, h) - k.w(r - e, h)) / (2.0 * e);
            assert!((k.dw_dr(r, h) - fd).abs() < 1e-7, "r = {r}");
            let (w, dw) = k.w_and_dw_dr(r, h);
            assert!((w - k.w(r, h)).abs() < 1e-12 && (dw - k.dw_dr(r, h)).abs() < 1e-12);
            // dW/dr / r in four lanes, finite at r = 0 and zero from the support's edge.
            let at = k.at(h);
            let edge = f64x4::from_array([r, 0.0, 2.0 * h, f64::INFINITY]);
            let four = dw_dr_over_r_x4(f64x4::splat(at.inv_h), f64x4::splat(at.a), edge);
            let [f_r, f_0, f_edge, f_far] = four.to_array();
            assert!((f_r * r - dw).abs() < 1e-12);
            assert!((f_0 + 5.0 * at.a * at.inv_h * at.inv_h).abs() < 1e-12);
            assert_eq!((f_edge, f_far), (0.0, 0.0));
            let (w4, r_dw4) = at.w_and_r_dw_dr_x4(edge);
            let ([w_r, w_0, w_edge, w_far], [rdw_r, rdw_0, rdw_edge, rdw_far]) =
                (w4.to_array(), r_dw4.to_array());
            assert!((w_r - w).abs() < 1e-12 && (rdw_r - r * dw).abs() < 1e-12);
            assert_eq!((w_0, rdw_0), (at.w(0.0), 0.0));
            assert_eq!((w_edge, w_far, rdw_edge, rdw_far), (0.0, 0.0, 0.0, 0.0));
        }
        assert_eq!(k.w(2.0 * h, h), 0.0);
        assert_eq!(k.dw_dr(3.0 * h, h), 0.0);
    }
}
