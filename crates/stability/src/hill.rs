//! An independent reference: Mathieu characteristic values from Hill's method, and the
//! tongue boundaries of the undamped gear pair `p'' + (1 - eps cos W t) p = 0` from them.
//!
//! With `tau = W t / 2`, `d/dt = (W/2) d/dtau`, the gear pair becomes Mathieu's equation
//!
//! ```text
//! (W^2/4) p_tt + (1 - eps cos 2 tau) p = 0   <=>   p_tt + (a - 2 q cos 2 tau) p = 0,
//! a = 4 / W^2,   q = 2 eps / W^2.
//! ```
//!
//! A period pi in tau is the mesh period T, so boundaries with T-periodic solutions are
//! `a_{2m}(q)`, `b_{2m}(q)` and those with 2T-periodic ones `a_{2m+1}(q)`, `b_{2m+1}(q)`;
//! tongue `r` (W = 2/r at eps = 0) lies between `b_r(q)` and `a_r(q)`.
//!
//! The characteristic values are eigenvalues of the truncated symmetric tridiagonal
//! Hill matrices of the Fourier recurrences (DLMF 28.4, Abramowitz & Stegun 20.2):
//!
//! | value | series | diagonal | off-diagonal |
//! |---|---|---|---|
//! | `a_{2m}` | `sum A_2k cos 2k tau` | `0, 4, 16, ...` | `sqrt(2) q, q, q, ...` |
//! | `a_{2m+1}` | `sum A_{2k+1} cos (2k+1) tau` | `1 + q, 9, 25, ...` | `q` |
//! | `b_{2m+1}` | `sum B_{2k+1} sin (2k+1) tau` | `1 - q, 9, 25, ...` | `q` |
//! | `b_{2m+2}` | `sum B_{2k+2} sin (2k+2) tau` | `4, 16, 36, ...` | `q` |
//!
//! Each eigenvalue is found by Sturm-sequence bisection to the last bit, and the
//! truncation is doubled until the value no longer changes.

use geardyn_flow::count::ceil_count_capped;

/// Which Mathieu characteristic value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// `a_r(q)`, even solutions `ce_r`.
    A,
    /// `b_r(q)`, odd solutions `se_r` (r >= 1).
    B,
}

/// Diagonal and off-diagonal of the `size`-truncated Hill matrix for `(family, r)`, and
/// the index of the wanted eigenvalue in ascending order.
fn hill_matrix(family: Family, r: usize, q: f64, size: usize) -> (Vec<f64>, Vec<f64>, usize) {
    let even = r.is_multiple_of(2);
    let (diag, off, index): (Vec<f64>, Vec<f64>, usize) = match (family, even) {
        (Family::A, true) => (
            (0..size).map(|k| (2 * k) as f64).map(|m| m * m).collect(),
            (0..size - 1)
                .map(|k| if k == 0 { 2f64.sqrt() * q } else { q })
                .collect(),
            r / 2,
        ),
        (Family::A, false) | (Family::B, false) => {
            let sign = if family == Family::A { 1.0 } else { -1.0 };
            (
                (0..size)
                    .map(|k| {
                        let m = (2 * k + 1) as f64;
                        m * m + if k == 0 { sign * q } else { 0.0 }
                    })
                    .collect(),
                vec![q; size - 1],
                r / 2,
            )
        }
        (Family::B, true) => (
            (0..size)
                .map(|k| (2 * k + 2) as f64)
                .map(|m| m * m)
                .collect(),
            vec![q; size - 1],
            r / 2 - 1,
        ),
    };
    (diag, off, index)
}

/// Number of eigenvalues of the symmetric tridiagonal matrix below `x` (Sturm count).
fn count_below(diag: &[f64], off: &[f64], x: f64) -> usize {
    let mut count = 0;
    let mut d = 1.0;
    for k in 0..diag.len() {
        let b2 = if k == 0 { 0.0 } else { off[k - 1] * off[k - 1] };
        d = diag[k] - x - if k == 0 { 0.0 } else { b2 / d };
        if d == 0.0 {
            d = f64::EPSILON * (diag[k].abs() + x.abs()).max(f64::MIN_POSITIVE);
        }
        if d < 0.0 {
            count += 1;
        }
    }
    count
}

/// The `index`-th (ascending) eigenvalue by bisection to adjacent floats.
fn eigenvalue(diag: &[f64], off: &[f64], index: usize) -> f64 {
    // Gershgorin bounds
    let n = diag.len();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..n {
        let r =
            if k > 0 { off[k - 1].abs() } else { 0.0 } + if k + 1 < n { off[k].abs() } else { 0.0 };
        lo = lo.min(diag[k] - r);
        hi = hi.max(diag[k] + r);
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if count_below(diag, off, mid) > index {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The Mathieu characteristic value `a_r(q)` or `b_r(q)` (`b_0` does not exist: NaN;
/// NaN also if the truncation needed exceeds [`MAX_HILL_SIZE`]).
pub fn characteristic_value(family: Family, r: usize, q: f64) -> f64 {
    if family == Family::B && r == 0 || !q.is_finite() {
        return f64::NAN;
    }
    // enough terms that the tail coefficients are negligible, then double until stable
    // a huge q asks for more than the limit: then the loop below does not run (NaN)
    let tail = (2.0 * q.abs().sqrt()).floor();
    let tail = ceil_count_capped(tail, "Hill matrix size", MAX_HILL_SIZE).unwrap_or(MAX_HILL_SIZE);
    let mut size = (16 + tail).saturating_add(r);
    let mut prev = f64::NAN;
    while size <= MAX_HILL_SIZE {
        let (d, o, i) = hill_matrix(family, r, q, size);
        let v = eigenvalue(&d, &o, i);
        if (v - prev).abs() <= 4.0 * f64::EPSILON * v.abs().max(1.0) {
            return v;
        }
        prev = v;
        size *= 2;
    }
    f64::NAN
}

/// Largest truncation of the Hill matrices; beyond it (|q| ~ 1e8) the value is NaN.
pub const MAX_HILL_SIZE: usize = 1 << 16;

/// `a_r(q)`.
pub fn mathieu_a(r: usize, q: f64) -> f64 {
    characteristic_value(Family::A, r, q)
}

/// `b_r(q)`, r >= 1.
pub fn mathieu_b(r: usize, q: f64) -> f64 {
    characteristic_value(Family::B, r, q)
}

/// The mesh frequency W where the gear pair `p'' + (1 - eps cos W t) p = 0` meets the
/// Mathieu curve `a = a_r(q)` or `b_r(q)` at the given `eps > 0`: the point `(q, a)`
/// moves on the ray `a = (2 / eps) q`, so solve `(2 / eps) q - c_r(q) = 0` for `q` and
/// return `W = sqrt(2 eps / q)`. The root is bracketed from the eps = 0 position
/// `q = eps r^2 / 2` and refined by bisection to adjacent floats.
///
/// Returns NaN if no bracket is found in `q` within `(0, 4 r^2 / eps]`.
pub fn gear_pair_boundary(family: Family, r: usize, eps: f64) -> f64 {
    if eps.is_nan() || eps <= 0.0 || (family == Family::B && r == 0) {
        return f64::NAN;
    }
    let f = |q: f64| 2.0 / eps * q - characteristic_value(family, r, q);
    let q0 = eps * (r * r) as f64 / 2.0;
    // bracket: f is negative near q = 0+ (for r >= 1; a_r(0) = r^2 > 0) and grows
    let (mut lo, mut hi) = (q0.max(1e-300), q0.max(1e-300));
    while f(lo) > 0.0 {
        lo *= 0.5;
        if lo < 1e-12 * q0 {
            return f64::NAN;
        }
    }
    while f(hi) < 0.0 {
        hi *= 1.5;
        if hi > 8.0 * q0 + 1.0 {
            return f64::NAN;
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (2.0 * eps / (0.5 * (lo + hi))).sqrt()
}

/// Both boundaries `(W_left, W_right)` of tongue `r` of the undamped gear pair at `eps`.
/// The right one (larger W, smaller a) is on `b_r`, the left one on `a_r`.
pub fn gear_pair_tongue(r: usize, eps: f64) -> (f64, f64) {
    (
        gear_pair_boundary(Family::A, r, eps),
        gear_pair_boundary(Family::B, r, eps),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Abramowitz & Stegun, Table 20.1 (q = 1, 5), ten digits.
    #[test]
    fn characteristic_values_match_tables() {
        let table = [
            (Family::A, 0, 1.0, -0.455_138_604_3),
            (Family::A, 1, 1.0, 1.859_108_072_2),
            (Family::B, 1, 1.0, -0.110_248_816_9),
            (Family::A, 2, 1.0, 4.371_300_982_5),
            (Family::B, 2, 1.0, 3.917_024_772_9),
            (Family::A, 3, 1.0, 9.078_368_847_3),
            (Family::B, 3, 1.0, 9.047_739_259_1),
            (Family::A, 0, 5.0, -5.800_046_020_5),
            (Family::B, 1, 5.0, -5.790_080_598_8),
            (Family::B, 2, 5.0, 2.099_460_445_5),
        ];
        for (f, r, q, want) in table {
            let got = characteristic_value(f, r, q);
            assert!(
                (got - want).abs() < 2e-9,
                "{f:?}_{r}({q}) = {got}, table {want}"
            );
        }
        // q = 0: a_r = b_r = r^2
        for r in 1..6 {
            let r2 = (r * r) as f64;
            assert!((mathieu_a(r, 0.0) - r2).abs() <= 4.0 * f64::EPSILON * r2);
            assert!((mathieu_b(r, 0.0) - r2).abs() <= 4.0 * f64::EPSILON * r2);
        }
    }

    /// Tongue r = 20 of the undamped gear pair at eps = 0.1 (q ~ 20): for large r
    /// both a_r and b_r are `r^2 + q^2 / (2 (r^2 - 1)) + (5 r^2 + 7) q^4 / (32 (r^2 -
    /// 1)^3 (r^2 - 4)) + (9 r^4 + 58 r^2 + 29) q^6 / (64 (r^2 - 1)^5 (r^2 - 4) (r^2 -
    /// 9))` (Abramowitz & Stegun 20.2.25; a_20 - b_20 ~ 1e-19 here), so the boundary
    /// solves `(2 / eps) q = a_20(q)` from that series, by Newton's method written out.
    #[test]
    fn a_high_tongue_is_the_large_order_series() {
        let (r, eps) = (20.0f64, 0.1);
        let r2 = r * r;
        let c2 = 1.0 / (2.0 * (r2 - 1.0));
        let c4 = (5.0 * r2 + 7.0) / (32.0 * (r2 - 1.0).powi(3) * (r2 - 4.0));
        let c6 = (9.0 * r2 * r2 + 58.0 * r2 + 29.0)
            / (64.0 * (r2 - 1.0).powi(5) * (r2 - 4.0) * (r2 - 9.0));
        let g = |q: f64| 2.0 / eps * q - (r2 + c2 * q * q + c4 * q.powi(4) + c6 * q.powi(6));
        let dg = |q: f64| 2.0 / eps - (2.0 * c2 * q + 4.0 * c4 * q.powi(3) + 6.0 * c6 * q.powi(5));
        let mut q = eps * r2 / 2.0;
        for _ in 0..20 {
            q -= g(q) / dg(q);
        }
        assert!(g(q).abs() < 1e-10 && (q - 20.025).abs() < 1e-3, "{q}");
        let want = (2.0 * eps / q).sqrt();
        let (left, right) = gear_pair_tongue(20, eps);
        for w in [left, right] {
            assert!((w - want).abs() < 1e-8 * want, "{w} vs {want}");
        }
    }
}
