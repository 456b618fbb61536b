//! Error figures against reference solutions.

/// The relative L1 error of the validation tables: (1/L) times the integral over [a, b]
/// of |d_sph(x) - d_ref(x)|, divided by the mean of d_ref over [a, b]. d_sph is linear
/// through the particles `(x, depth)` (sorted here); beyond the first and the last one it
/// is zero where that side is dry (`dry = (left, right)`) and constant otherwise.
pub fn relative_l1(
    particles: &[(f64, f64)],
    reference: impl Fn(f64) -> f64,
    (a, b): (f64, f64),
    (dry_left, dry_right): (bool, bool),
) -> f64 {
    let mut p = particles.to_vec();
    p.sort_by(|u, v| u.0.total_cmp(&v.0));
    let n = 200_000;
    let dx = (b - a) / n as f64;
    let (mut err, mut total, mut k) = (0.0, 0.0, 0usize);
    for s in 0..n {
        let x = a + (s as f64 + 0.5) * dx;
        while k + 1 < p.len() && p[k + 1].0 <= x {
            k += 1;
        }
        let sph = if x < p[0].0 {
            if dry_left { 0.0 } else { p[0].1 }
        } else if k + 1 >= p.len() {
            if dry_right { 0.0 } else { p[k].1 }
        } else {
            let (x0, d0) = p[k];
            let (x1, d1) = p[k + 1];
            d0 + (d1 - d0) * (x - x0) / (x1 - x0)
        };
        let exact = reference(x);
        err += (sph - exact).abs();
        total += exact;
    }
    err / total
}

#[cfg(test)]
mod tests {
    use super::relative_l1;

    #[test]
    fn linear_interpolation_is_exact_on_a_line_and_counts_a_missing_tip() {
        let pts: Vec<(f64, f64)> = (0..11).map(|i| (i as f64 / 10.0, 1.0 + i as f64)).collect();
        let e = relative_l1(&pts, |x| 1.0 + 10.0 * x, (0.0, 1.0), (false, true));
        assert!(e < 1e-9, "{e}");
        // Reference 1 on [0, 2], particles only on [0, 1] and dry beyond: half is missing.
        let flat: Vec<(f64, f64)> = (0..11).map(|i| (i as f64 / 10.0, 1.0)).collect();
        let e = relative_l1(&flat, |_| 1.0, (0.0, 2.0), (false, true));
        assert!((e - 0.5).abs() < 1e-4, "{e}");
        // The same particles on [0.5, 1.5], dry on both sides: half of [0, 2] is missing.
        let middle: Vec<(f64, f64)> = flat.iter().map(|&(x, d)| (x + 0.5, d)).collect();
        let e = relative_l1(&middle, |_| 1.0, (0.0, 2.0), (true, true));
        assert!((e - 0.5).abs() < 1e-4, "{e}");
    }
}
