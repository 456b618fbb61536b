//! Analytic solutions of the validation cases (SWASHES, Delestre et al. 2013).

/// The 1-D dam break on a flat frictionless bed: depth `left` for x < x0 and `right`
/// beyond at t = 0. `right = 0` is Ritter's dry-bed solution, `right > 0` Stoker's.
#[derive(Clone, Copy, Debug)]
pub struct DamBreak {
    pub gravity: f64,
    pub x0: f64,
    pub left: f64,
    pub right: f64,
    /// c_m of Stoker's solution (the speed sqrt(g h_m) of the middle state).
    cm: f64,
}

impl DamBreak {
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
