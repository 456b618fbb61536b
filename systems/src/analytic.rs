//! Analytic solutions of the validation cases (SWASHES, Delestre et al. 2013).

/// The 1-D dam break on a flat frictionless bed: depth `left` for x < x0 and `right`
/// beyond at t = 0. `right = 0` is Ritter's dry-bed solution, `right > 0` Stoker's.
#[derive(Clone, Copy, Debug)]
pub struct DamBreak {
    /// g (m/s^2).
    pub gravity: f64,
    /// The dam's position (m).
    pub x0: f64,
    /// Depth behind the dam (m).
    pub left: f64,
    /// Depth in front of it (m); 0 for a dry bed.
    pub right: f64,
    /// c_m of Stoker's solution (the speed sqrt(g h_m) of the middle state).
    cm: f64,
}

impl DamBreak {
    /// The dam break of these depths, with Stoker's middle state solved for where the bed is wet.
    pub fn new(gravity: f64, x0: f64, left: f64, right: f64) -> Self {
        let cm = if right > 0.0 {
            stoker_cm(gravity, left, right)
        } else {
            0.0
        };
        Self {
            gravity,
            x0,
            left,
            right,
            cm,
        }
    }

    /// Depth at x, time t > 0.
    pub fn depth(&self, x: f64, t: f64) -> f64 {
        let g = self.gravity;
        let c0 = (g * self.left).sqrt();
        let xi = x - self.x0;
        let rarefaction = |xi: f64| {
            let s = c0 - xi / (2.0 * t);
            4.0 / (9.0 * g) * s * s
        };
        if xi <= -c0 * t {
            return self.left;
        }
        if self.right == 0.0 {
            return if xi < 2.0 * c0 * t {
                rarefaction(xi)
            } else {
                0.0
            };
        }
        let cm = self.cm;
        let x_b = (2.0 * c0 - 3.0 * cm) * t;
        let x_c = 2.0 * cm * cm * (c0 - cm) / (cm * cm - g * self.right) * t;
        if xi <= x_b {
            rarefaction(xi)
        } else if xi <= x_c {
            cm * cm / g
        } else {
            self.right
        }
    }

    /// The part of the channel the dam break has set moving at time t: from the
    /// rarefaction's head, x0 - sqrt(g left) t, to the front.
    pub fn moving_region(&self, t: f64) -> (f64, f64) {
        (
            self.x0 - (self.gravity * self.left).sqrt() * t,
            self.front(t),
        )
    }

    /// Position of the dry front (Ritter) or the shock (Stoker) at time t.
    pub fn front(&self, t: f64) -> f64 {
        let c0 = (self.gravity * self.left).sqrt();
        if self.right == 0.0 {
            self.x0 + 2.0 * c0 * t
        } else {
            let cm = self.cm;
            self.x0 + 2.0 * cm * cm * (c0 - cm) / (cm * cm - self.gravity * self.right) * t
        }
    }
}

/// Root of -8 g h_r c_m^2 (c0 - c_m)^2 + (c_m^2 - g h_r)^2 (c_m^2 + g h_r) = 0 between
/// sqrt(g h_r) and c0, by bisection.
fn stoker_cm(g: f64, left: f64, right: f64) -> f64 {
    let c0 = (g * left).sqrt();
    let gr = g * right;
    let f = |cm: f64| {
        let c2 = cm * cm;
        -8.0 * gr * c2 * (c0 - cm).powi(2) + (c2 - gr).powi(2) * (c2 + gr)
    };
    let (mut lo, mut hi) = (gr.sqrt(), c0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if (f(lo) < 0.0) == (f(mid) < 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ritter_front_and_mass() {
        let r = DamBreak::new(9.81, 5.0, 0.005, 0.0);
        assert!((r.front(6.0) - 7.6576).abs() < 1e-3);
        // Mass is conserved: the integral of the depth stays 5 * 0.005.
        let n = 200_000;
        let dx = 10.0 / n as f64;
        let m: f64 = (0..n)
            .map(|i| r.depth((i as f64 + 0.5) * dx, 6.0) * dx)
            .sum();
        assert!((m - 0.025).abs() < 1e-6, "{m}");
    }

    #[test]
    fn stoker_conserves_mass_and_satisfies_the_shock_relation() {
        let s = DamBreak::new(9.81, 5.0, 0.005, 0.001);
        let n = 200_000;
        let dx = 10.0 / n as f64;
        let m: f64 = (0..n)
            .map(|i| s.depth((i as f64 + 0.5) * dx, 6.0) * dx)
            .sum();
        assert!((m - 0.03).abs() < 1e-6, "{m}");
        let hm = s.cm * s.cm / 9.81;
        assert!(hm > 0.001 && hm < 0.005);
    }
}

/// A converged reference for the radial dam break: the axisymmetric shallow-water
/// equations d(rh)/dt + d(rhu)/dr = 0, d(rhu)/dt + d(r(hu^2 + gh^2/2))/dr = gh^2/2,
/// solved by a second-order finite-volume scheme (MUSCL: h and u reconstructed with the
/// minmod limiter, HLL fluxes, Heun's two-stage step) on `cells` cells of [0, r_max]
/// (the axis carries no flux, the outer edge lets water out). Beside a dry cell the HLL
/// speeds are those of the wet/dry Riemann problem: the dry front runs at u + 2c (Ritter),
/// not u + c. Returns the cell-centre depths at each of `times`.
pub fn radial_dam_break_reference(
    gravity: f64,
    radius: f64,
    depth: f64,
    r_max: f64,
    cells: usize,
    times: &[f64],
) -> RadialProfile {
    let g = gravity;
    let dr = r_max / cells as f64;
    let centre = |i: usize| (i as f64 + 0.5) * dr;
    let mut h: Vec<f64> = (0..cells)
        .map(|i| if centre(i) < radius { depth } else { 0.0 })
        .collect();
    let mut q = vec![0.0; cells];
    let mut t = 0.0;
    let mut profiles = Vec::new();
    let mut rate = (vec![0.0; cells], vec![0.0; cells]);
    for &target in times {
        while t < target - 1e-12 {
            let fastest = (0..cells)
                .map(|i| velocity(h[i], q[i]).abs() + 2.0 * (g * h[i]).sqrt())
                .fold(0.0, f64::max);
            let dt = (0.4 * dr / fastest).min(target - t);
            // Heun: a full step from the rates now, then the mean of the two rates.
            radial_rates(g, dr, &h, &q, &mut rate);
            let h1: Vec<f64> = (0..cells).map(|i| h[i] + dt * rate.0[i]).collect();
            let q1: Vec<f64> = (0..cells).map(|i| q[i] + dt * rate.1[i]).collect();
            let (h1, q1) = dry_below_zero(h1, q1);
            let (dh0, dq0) = (rate.0.clone(), rate.1.clone());
            radial_rates(g, dr, &h1, &q1, &mut rate);
            for i in 0..cells {
                h[i] += 0.5 * dt * (dh0[i] + rate.0[i]);
                q[i] += 0.5 * dt * (dq0[i] + rate.1[i]);
            }
            (h, q) = dry_below_zero(h, q);
            t += dt;
        }
        profiles.push(h.clone());
    }
    RadialProfile {
        dr,
        depths: profiles,
    }
}

/// u = q / h, 0 in a dry cell.
fn velocity(h: f64, q: f64) -> f64 {
    if h > 1e-12 { q / h } else { 0.0 }
}

/// A cell left with no water (or, by round-off at the front, less than none) is dry.
fn dry_below_zero(mut h: Vec<f64>, mut q: Vec<f64>) -> (Vec<f64>, Vec<f64>) {
    for (h, q) in h.iter_mut().zip(q.iter_mut()) {
        if *h < 1e-12 {
            (*h, *q) = (0.0, 0.0);
        }
    }
    (h, q)
}

/// The HLL flux (of h and hu) between a left and a right state (h, u).
fn hll(g: f64, (hl, ul): (f64, f64), (hr, ur): (f64, f64)) -> (f64, f64) {
    let (cl, cr) = ((g * hl).sqrt(), (g * hr).sqrt());
    let (sl, sr) = if hr == 0.0 {
        (ul - cl, ul + 2.0 * cl)
    } else if hl == 0.0 {
        (ur - 2.0 * cr, ur + cr)
    } else {
        ((ul - cl).min(ur - cr), (ul + cl).max(ur + cr))
    };
    let (ql, qr) = (hl * ul, hr * ur);
    let fl = (ql, ql * ul + 0.5 * g * hl * hl);
    let fr = (qr, qr * ur + 0.5 * g * hr * hr);
    if sl >= 0.0 {
        fl
    } else if sr <= 0.0 {
        fr
    } else {
        (
            (sr * fl.0 - sl * fr.0 + sl * sr * (hr - hl)) / (sr - sl),
            (sr * fl.1 - sl * fr.1 + sl * sr * (qr - ql)) / (sr - sl),
        )
    }
}

/// dh/dt and dq/dt of every cell: the r-weighted flux differences and the geometric
/// source g h^2 / (2 r), with h and u reconstructed to the faces (minmod).
fn radial_rates(g: f64, dr: f64, h: &[f64], q: &[f64], (dh, dq): &mut (Vec<f64>, Vec<f64>)) {
    let n = h.len();
    let u: Vec<f64> = (0..n).map(|i| velocity(h[i], q[i])).collect();
    let minmod = |a: f64, b: f64| {
        if a * b <= 0.0 {
            0.0
        } else if a.abs() < b.abs() {
            a
        } else {
            b
        }
    };
    // One-sided at both ends: the axis face carries no flux (r = 0), the outer one
    // lets the water out.
    let slope = |v: &[f64], i: usize| {
        if i == 0 || i + 1 == n {
            0.0
        } else {
            minmod(v[i] - v[i - 1], v[i + 1] - v[i])
        }
    };
    let (sh, su): (Vec<f64>, Vec<f64>) = (0..n).map(|i| (slope(h, i), slope(&u, i))).unzip();
    let face = |i: usize, side: f64| {
        let hf = h[i] + side * 0.5 * sh[i];
        if hf > 1e-12 {
            (hf, u[i] + side * 0.5 * su[i])
        } else {
            (0.0, 0.0)
        }
    };
    // flux[i] is across the face at r = i dr; the axis's is multiplied by r = 0.
    let flux: Vec<(f64, f64)> = (0..=n)
        .map(|i| match i {
            0 => (0.0, 0.0),
            _ if i == n => hll(g, face(n - 1, 1.0), face(n - 1, 1.0)),
            _ => hll(g, face(i - 1, 1.0), face(i, -1.0)),
        })
        .collect();
    for i in 0..n {
        let (rl, rr, rc) = (i as f64 * dr, (i + 1) as f64 * dr, (i as f64 + 0.5) * dr);
        dh[i] = -(rr * flux[i + 1].0 - rl * flux[i].0) / (rc * dr);
        dq[i] = -(rr * flux[i + 1].1 - rl * flux[i].1) / (rc * dr) + 0.5 * g * h[i] * h[i] / rc;
    }
}

/// Depth profiles on a uniform radial grid.
pub struct RadialProfile {
    /// Width of the radial cells (m).
    pub dr: f64,
    /// One profile per requested time, cell-centre depths.
    pub depths: Vec<Vec<f64>>,
}

impl RadialProfile {
    /// Depth of profile k at radius r, linear between cell centres.
    pub fn depth(&self, k: usize, r: f64) -> f64 {
        let h = &self.depths[k];
        let s = (r / self.dr - 0.5).max(0.0);
        let i = (s.floor() as usize).min(h.len() - 2);
        let f = (s - i as f64).min(1.0);
        h[i] * (1.0 - f) + h[i + 1] * f
    }
}

#[cfg(test)]
mod radial_tests {
    use super::radial_dam_break_reference;

    #[test]
    fn radial_reference_conserves_volume() {
        let p = radial_dam_break_reference(9.81, 0.5, 1.0, 3.0, 600, &[0.3]);
        let volume: f64 = p.depths[0]
            .iter()
            .enumerate()
            .map(|(i, h)| 2.0 * std::f64::consts::PI * (i as f64 + 0.5) * p.dr * p.dr * h)
            .sum();
        let exact = std::f64::consts::PI * 0.25;
        assert!((volume / exact - 1.0).abs() < 1e-3, "{volume} vs {exact}");
        // Centre depth near 0.176 m at t = 0.3 s (converged result of this scheme).
        assert!(
            (p.depth(0, 0.0) - 0.177).abs() < 0.005,
            "{}",
            p.depth(0, 0.0)
        );
    }
}

/// Thacker's planar oscillation in a paraboloid (SWASHES 1-D "planar surface in a
/// parabola" and 2-D "planar surface in a paraboloid", no friction), for the classical
/// shallow-water equations over b = h0 (|x - c|^2 / a^2 - 1). The water is the lens
/// h = h0 (1 - |x - c - X(t)|^2 / a^2) (where positive) carried rigidly by a uniform
/// velocity: X(t) = -A cos(w t) along x in 1-D (released from rest), and
/// X(t) = A (cos w t, sin w t) in 2-D, with w = sqrt(2 g h0) / a.
#[derive(Clone, Copy, Debug)]
pub struct Thacker {
    /// 1 or 2.
    pub dimension: usize,
    /// Centre of the bowl.
    pub centre: glam::DVec2,
    /// h0: depth at the centre of the still lens (m).
    pub h0: f64,
    /// a: radius of the still lens's shoreline (m).
    pub a: f64,
    /// A: amplitude of the lens's motion (m).
    pub amplitude: f64,
    /// w = sqrt(2 g h0) / a (1/s).
    pub omega: f64,
}

impl Thacker {
    /// The oscillation of a bowl with these parameters under gravity g.
    pub fn new(
        dimension: usize,
        gravity: f64,
        centre: glam::DVec2,
        h0: f64,
        a: f64,
        amplitude: f64,
    ) -> Self {
        Self {
            dimension,
            centre,
            h0,
            a,
            amplitude,
            omega: (2.0 * gravity * h0).sqrt() / a,
        }
    }

    /// The period 2 pi / w (s).
    pub fn period(&self) -> f64 {
        std::f64::consts::TAU / self.omega
    }

    /// X(t): the displacement of the lens from the bowl's centre.
    pub fn offset(&self, t: f64) -> glam::DVec2 {
        let (s, c) = (self.omega * t).sin_cos();
        if self.dimension == 1 {
            glam::DVec2::new(-self.amplitude * c, 0.0)
        } else {
            self.amplitude * glam::DVec2::new(c, s)
        }
    }

    /// The uniform velocity dX/dt.
    pub fn velocity(&self, t: f64) -> glam::DVec2 {
        let (s, c) = (self.omega * t).sin_cos();
        let aw = self.amplitude * self.omega;
        if self.dimension == 1 {
            glam::DVec2::new(aw * s, 0.0)
        } else {
            aw * glam::DVec2::new(-s, c)
        }
    }

    /// Depth at p, time t.
    pub fn depth(&self, p: glam::DVec2, t: f64) -> f64 {
        let mut d = p - self.centre - self.offset(t);
        if self.dimension == 1 {
            d.y = 0.0;
        }
        (self.h0 * (1.0 - d.length_squared() / (self.a * self.a))).max(0.0)
    }

    /// Centre of the wet lens: the shoreline is the circle (in 1-D the two points) at
    /// distance a from it.
    pub fn lens_centre(&self, t: f64) -> glam::DVec2 {
        self.centre + self.offset(t)
    }
}

/// Sampson's planar surface in a parabola with linear friction (Sampson, Easton & Singh
/// 2006; SWASHES 1-D "planar surface in a parabola with friction"), for the classical
/// shallow-water equations with the drag -tau u over Thacker's bowl
/// b = h0 ((x - c)^2 / a^2 - 1). The velocity is uniform, u = B e^{-tau t / 2} sin(s t)
/// with s = sqrt(p^2 - tau^2) / 2 and p = sqrt(8 g h0) / a, and the surface a plane,
///
///   z = a^2 B^2 e^{-tau t} / (8 g^2 h0) (-s tau sin 2st + (tau^2 / 4 - s^2) cos 2st)
///       - B^2 e^{-tau t} / (4 g) - e^{-tau t / 2} (B s cos st + (tau B / 2) sin st) (x - c) / g,
///
/// SWASHES's surface less h0, whose bed lies h0 higher.
#[derive(Clone, Copy, Debug)]
pub struct Sampson {
    /// g (m/s^2).
    pub gravity: f64,
    /// c: the bowl's centre (m).
    pub centre: f64,
    /// h0: the bowl's depth below its rim at distance a (m).
    pub h0: f64,
    /// a (m).
    pub a: f64,
    /// tau, the drag rate (1/s).
    pub tau: f64,
    /// B, the velocity's amplitude (m/s).
    pub amplitude: f64,
}

impl Sampson {
    /// s (1/s): the damped oscillation's angular frequency.
    pub fn frequency(&self) -> f64 {
        let p = (8.0 * self.gravity * self.h0).sqrt() / self.a;
        0.5 * (p * p - self.tau * self.tau).sqrt()
    }

    /// The period of the undamped oscillation, 2 pi a / sqrt(2 g h0) (s).
    pub fn undamped_period(&self) -> f64 {
        std::f64::consts::TAU * self.a / (2.0 * self.gravity * self.h0).sqrt()
    }

    /// u(t) (m/s), the same at every wet x.
    pub fn velocity(&self, t: f64) -> f64 {
        self.amplitude * (-0.5 * self.tau * t).exp() * (self.frequency() * t).sin()
    }

    /// The surface z at x, t (m): the plane `level + slope (x - c)`.
    pub fn surface(&self, x: f64, t: f64) -> f64 {
        let (g, b, tau, s) = (self.gravity, self.amplitude, self.tau, self.frequency());
        let decay = (-tau * t).exp();
        let (sin1, cos1) = (s * t).sin_cos();
        let (sin2, cos2) = (2.0 * s * t).sin_cos();
        let level = self.a * self.a * b * b * decay / (8.0 * g * g * self.h0)
            * (-s * tau * sin2 + (0.25 * tau * tau - s * s) * cos2)
            - b * b * decay / (4.0 * g);
        let slope = -decay.sqrt() * (b * s * cos1 + 0.5 * tau * b * sin1) / g;
        level + slope * (x - self.centre)
    }

    /// The bed at x (m).
    pub fn bed(&self, x: f64) -> f64 {
        let r = (x - self.centre) / self.a;
        self.h0 * (r * r - 1.0)
    }

    /// The depth at x, t (m).
    pub fn depth(&self, x: f64, t: f64) -> f64 {
        (self.surface(x, t) - self.bed(x)).max(0.0)
    }
}

#[cfg(test)]
mod sampson_tests {
    use super::Sampson;

    /// SWASHES's case: the solution satisfies the equations it solves, continuity
    /// h_t + u h_x = 0 (u uniform) and momentum u_t + g z_x = -tau u, by centred
    /// differences.
    #[test]
    fn sampson_s_solution_solves_the_damped_equations() {
        let case = Sampson {
            gravity: 9.81,
            centre: 5000.0,
            h0: 10.0,
            a: 3000.0,
            tau: 0.001,
            amplitude: 5.0,
        };
        let (dt, dx) = (1e-2, 1e-2);
        for t in [0.0, 300.0, 1000.0, 2500.0] {
            let t = t + 1.0;
            for x in [4000.0, 5000.0, 6500.0] {
                let h = |x: f64, t: f64| case.surface(x, t) - case.bed(x);
                let h_t = (h(x, t + dt) - h(x, t - dt)) / (2.0 * dt);
                let h_x = (h(x + dx, t) - h(x - dx, t)) / (2.0 * dx);
                let u = case.velocity(t);
                assert!(
                    (h_t + u * h_x).abs() < 1e-8,
                    "continuity at {x}, {t}: {}",
                    h_t + u * h_x
                );
                let u_t = (case.velocity(t + dt) - case.velocity(t - dt)) / (2.0 * dt);
                let z_x = (case.surface(x + dx, t) - case.surface(x - dx, t)) / (2.0 * dx);
                let residual = u_t + case.gravity * z_x + case.tau * u;
                assert!(residual.abs() < 1e-9, "momentum at {x}, {t}: {residual}");
            }
        }
        assert!(
            (case.undamped_period() - 1345.71).abs() < 0.01,
            "{}",
            case.undamped_period()
        );
    }
}

/// Rossby's adjustment of a step in the surface at rest on depth H under Coriolis f: the
/// linear shallow-water equations in x alone, u across the step and v along it,
///
///   eta_t = -H u_x,   u_t = f v - g eta_x,   v_t = -f u,
///
/// from eta = -eta0 sign(x). Its steady state is geostrophic: eta = -eta0 sign(x) (1 -
/// e^{-|x| / R}) and v = (g / f) eta_x = -eta0 sqrt(g / H) e^{-|x| / R}, with the
/// deformation radius R = sqrt(g H) / f.
#[derive(Clone, Copy, Debug)]
pub struct Rossby {
    /// g (m/s^2).
    pub gravity: f64,
    /// H (m).
    pub depth: f64,
    /// f (1/s).
    pub f: f64,
    /// eta0 (m): the surface stands eta0 above H for x < 0 and below it for x > 0.
    pub eta0: f64,
}

/// The surface and the along-step velocity of Rossby's adjustment at one time, on a grid.
pub struct RossbyProfile {
    /// Cell centres (m).
    pub x: Vec<f64>,
    /// eta at the centres (m).
    pub eta: Vec<f64>,
    /// v at the centres (m/s).
    pub v: Vec<f64>,
}

impl Rossby {
    /// R = sqrt(g H) / f (m).
    pub fn radius(&self) -> f64 {
        (self.gravity * self.depth).sqrt() / self.f
    }

    /// The steady (geostrophic) surface and along-step velocity at x.
    pub fn steady(&self, x: f64) -> (f64, f64) {
        let decay = (-x.abs() / self.radius()).exp();
        let v = -self.eta0 * (self.gravity / self.depth).sqrt() * decay;
        (-self.eta0 * x.signum() * (1.0 - decay), v)
    }

    /// The transient solution at t: the linear equations on `cells` cells over (-half,
    /// half) with walls at both ends, staggered (eta at the centres, u and v at the
    /// faces), stepped by the classical Runge-Kutta scheme at a Courant number of 0.5.
    pub fn at(&self, t: f64, half: f64, cells: usize) -> RossbyProfile {
        let (g, depth, f) = (self.gravity, self.depth, self.f);
        let dx = 2.0 * half / cells as f64;
        let x: Vec<f64> = (0..cells).map(|i| -half + (i as f64 + 0.5) * dx).collect();
        // [eta; u; v], u and v on the cells + 1 faces, u held at 0 on the end walls.
        let rate = |s: &[f64]| {
            let (eta, rest) = s.split_at(cells);
            let (u, v) = rest.split_at(cells + 1);
            let mut out = vec![0.0; s.len()];
            for i in 0..cells {
                out[i] = -depth * (u[i + 1] - u[i]) / dx;
            }
            for k in 1..cells {
                out[cells + k] = f * v[k] - g * (eta[k] - eta[k - 1]) / dx;
            }
            for k in 0..=cells {
                out[2 * cells + 1 + k] = -f * u[k];
            }
            out
        };
        let mut s = vec![0.0; 3 * cells + 2];
        for (i, &xi) in x.iter().enumerate() {
            s[i] = -self.eta0 * xi.signum();
        }
        let steps = (t / (0.5 * dx / (g * depth).sqrt())).ceil().max(1.0) as usize;
        let dt = t / steps as f64;
        let along = |s: &[f64], k: &[f64], h: f64| -> Vec<f64> {
            s.iter().zip(k).map(|(a, b)| a + h * b).collect()
        };
        for _ in 0..steps {
            let k1 = rate(&s);
            let k2 = rate(&along(&s, &k1, 0.5 * dt));
            let k3 = rate(&along(&s, &k2, 0.5 * dt));
            let k4 = rate(&along(&s, &k3, dt));
            for (j, value) in s.iter_mut().enumerate() {
                *value += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
        }
        let v = &s[2 * cells + 1..];
        RossbyProfile {
            eta: s[..cells].to_vec(),
            v: (0..cells).map(|i| 0.5 * (v[i] + v[i + 1])).collect(),
            x,
        }
    }
}

#[cfg(test)]
mod rossby_tests {
    use super::Rossby;

    /// The linear solution keeps the volume, and approaches the geostrophic one near
    /// the step as the inertia-gravity waves run off: its surface first, its jet more
    /// slowly (the inertial oscillation left behind decays as t^{-1/2}).
    #[test]
    fn rossby_s_transient_settles_on_the_geostrophic_step() {
        let case = Rossby {
            gravity: 9.81,
            depth: 0.1,
            f: 1.0,
            eta0: 0.001,
        };
        let r = case.radius();
        let distance = |t: f64| {
            let profile = case.at(t, 1.2 * t * r + 5.0 * r, (40.0 * (1.2 * t + 5.0)) as usize);
            let volume: f64 = profile.eta.iter().sum();
            assert!(volume.abs() < 1e-12, "{volume}");
            let (mut eta, mut v) = (0.0f64, 0.0f64);
            for (i, &x) in profile
                .x
                .iter()
                .enumerate()
                .filter(|(_, x)| x.abs() < 3.0 * r)
            {
                let (eta_s, v_s) = case.steady(x);
                eta = eta.max((profile.eta[i] - eta_s).abs() / case.eta0);
                v = v.max((profile.v[i] - v_s).abs() / case.steady(0.0).1.abs());
            }
            (eta, v)
        };
        let (early, late) = (distance(10.0), distance(80.0));
        println!(
            "linear Rossby adjustment, worst distance from the geostrophic state over |x| < 3 R (surface, jet): {early:.4?} at f t = 10, {late:.4?} at 80"
        );
        // Measured: 6.1 % and 16 % at f t = 10, 0.27 % and 5.5 % at 80.
        assert!(late.0 < 0.008 && late.1 < 0.16, "{late:?}");
        assert!(
            late.0 < early.0 && late.1 < early.1,
            "{early:?} then {late:?}"
        );
    }
}

/// The bore a piston pushes into still water of depth h0 at constant speed u: behind it
/// the water moves with the piston at depth h1, and it runs at S, by the shallow-water
/// shock relations: mass S (h1 - h0) = u h1, momentum S^2 = g h1 (h1 + h0) / (2 h0).
/// Returns (h1, S), found by bisection on h1 > h0.
pub fn piston_bore(g: f64, h0: f64, u: f64) -> (f64, f64) {
    let speed_by_mass = |h1: f64| u * h1 / (h1 - h0);
    let speed_by_momentum = |h1: f64| (g * h1 * (h1 + h0) / (2.0 * h0)).sqrt();
    let (mut lo, mut hi) = (
        h0 * (1.0 + 1e-12),
        h0 * (1.0 + 10.0 * (1.0 + u * u / (g * h0))),
    );
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if speed_by_mass(mid) > speed_by_momentum(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo, speed_by_momentum(lo))
}
