//! Smooth test functions of a monodromy matrix `M` whose zeros are tongue boundaries.
//!
//! | test | zero where | function |
//! |---|---|---|
//! | [`BoundaryTest::PlusOne`] | a multiplier crosses +1 (T-periodic boundary) | `det(M - I)` |
//! | [`BoundaryTest::MinusOne`] | a multiplier crosses -1 (2T-periodic boundary) | `det(M + I)` |
//! | [`BoundaryTest::ComplexPair`] | a complex pair crosses the unit circle (damped) | `det(M ⊙ M - I) = prod_{i<j} (l_i l_j - 1)` |
//! | [`BoundaryTest::KreinCollision`] | two multipliers on the circle collide and leave it (undamped, n >= 2) | discriminant of the reduced characteristic polynomial |
//!
//! All are polynomials in the entries of `M` (symmetric functions of its eigenvalues),
//! hence smooth in the parameters, unlike `spectral radius - 1`, which is identically 0
//! in the stable region of an undamped system and kinks where multipliers collide.
//!
//! Without damping the multipliers come in pairs `l, 1/l`, so `det(M ⊙ M - I)` vanishes
//! identically; there the pairs are reduced to `s = l + 1/l` (the characteristic
//! polynomial is palindromic, `P(l) = l^n Q(l + 1/l)`), stability means every root of `Q`
//! real in `[-2, 2]`, and a combination tongue opens where two real roots of `Q` merge
//! and turn complex: the discriminant `prod_{i<j} (s_i - s_j)^2` changes sign. It is the
//! Hankel determinant of the power sums `P_k = sum_i s_i^k`, and
//! `P_k = 1/2 sum_j C(k, j) tr(M^(k - 2j))` (negative powers from `M^-1`).
//!
//! Values are returned through `slog(g) = sign(g) ln(1 + |g|)`: same sign, same zeros,
//! no overflow deep inside a tongue, and a tamer function for the root finder.

use geardyn_flow::floquet::Multipliers;
use nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};

/// Which smooth test function locates a boundary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundaryTest {
    /// `det(M - I)`: a multiplier at +1, a T-periodic solution on the boundary.
    PlusOne,
    /// `det(M + I)`: a multiplier at -1, a 2T-periodic solution on the boundary.
    MinusOne,
    /// `det(M ⊙ M - I)` (bialternate product): a complex pair on the unit circle.
    ComplexPair,
    /// Discriminant of the reduced polynomial in `l + 1/l` (undamped, several DOF).
    KreinCollision,
}

impl BoundaryTest {
    /// The formula, for output.
    pub fn formula(self) -> &'static str {
        match self {
            BoundaryTest::PlusOne => "det(M - I)",
            BoundaryTest::MinusOne => "det(M + I)",
            BoundaryTest::ComplexPair => "det(M (.) M - I)",
            BoundaryTest::KreinCollision => "disc Q(l + 1/l)",
        }
    }
}

/// `sign(g) ln(1 + |g|)`.
pub fn slog(g: f64) -> f64 {
    if g == 0.0 || g.is_nan() {
        g
    } else {
        g.signum() * g.abs().ln_1p()
    }
}

/// `sign * ln(1 + e^l)` for a value `sign * e^l`, without overflow.
fn slog_from_log(sign: f64, l: f64) -> f64 {
    let softplus = if l > 30.0 {
        l + (-l).exp().ln_1p()
    } else {
        l.exp().ln_1p()
    };
    sign * softplus
}

/// The multipliers of `M` ([`Multipliers`]), or `None` when they cannot be computed
/// (non-finite entries, a failed iteration).
fn multipliers(m: &DMatrix<f64>) -> Option<Multipliers> {
    Multipliers::from_monodromy(m).ok()
}

/// `det(M - s I)`, untransformed.
pub fn det_shift(m: &DMatrix<f64>, s: f64) -> f64 {
    if m.nrows() == 2 {
        return (m[(0, 0)] - s) * (m[(1, 1)] - s) - m[(0, 1)] * m[(1, 0)];
    }
    let n = m.nrows();
    (m - DMatrix::<f64>::identity(n, n) * s).determinant()
}

/// `det(M ⊙ M - I) = prod_{i<j} (l_i l_j - 1)` from the multipliers, as `slog`.
fn bialternate_slog(l: &[Complex<f64>]) -> f64 {
    let mut phase = Complex::new(1.0, 0.0);
    let mut log = 0.0;
    for i in 0..l.len() {
        for j in i + 1..l.len() {
            let f = l[i] * l[j] - 1.0;
            let r = f.norm();
            if r == 0.0 {
                return 0.0;
            }
            phase *= f / r;
            log += r.ln();
        }
    }
    slog_from_log(phase.re.signum(), log)
}

/// Discriminant of the reduced polynomial via the Hankel determinant of power sums.
fn krein_slog(m: &DMatrix<f64>) -> f64 {
    let n2 = m.nrows();
    let n = n2 / 2;
    let Some(inv) = m.clone().try_inverse() else {
        return f64::NAN;
    };
    let kmax = 2 * n - 2;
    // traces of M^p for p = -kmax ..= kmax
    let mut tr = vec![0.0; 2 * kmax + 1];
    tr[kmax] = n2 as f64;
    let (mut pos, mut neg) = (DMatrix::identity(n2, n2), DMatrix::identity(n2, n2));
    for p in 1..=kmax {
        pos = &pos * m;
        neg = &neg * &inv;
        tr[kmax + p] = pos.trace();
        tr[kmax - p] = neg.trace();
    }
    let binom = |k: usize, j: usize| -> f64 {
        (0..j).fold(1.0, |acc, i| acc * (k - i) as f64 / (i + 1) as f64)
    };
    let power_sum = |k: usize| -> f64 {
        0.5 * (0..=k)
            .map(|j| binom(k, j) * tr[(kmax as isize + k as isize - 2 * j as isize) as usize])
            .sum::<f64>()
    };
    let p: Vec<f64> = (0..=kmax).map(power_sum).collect();
    let h = DMatrix::from_fn(n, n, |i, j| p[i + j]);
    slog(h.determinant())
}

/// The values at one point: spectral radius and every test function (`slog`-scaled;
/// `NaN` where a test does not apply).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PointValues {
    pub radius: f64,
    pub g: [f64; 3],
}

/// Index of a test in [`PointValues::g`]: ComplexPair and KreinCollision share slot 2.
pub(crate) fn slot(t: BoundaryTest) -> usize {
    match t {
        BoundaryTest::PlusOne => 0,
        BoundaryTest::MinusOne => 1,
        _ => 2,
    }
}

/// Every value at once (one eigen-decomposition).
pub(crate) fn point_values(m: &DMatrix<f64>, undamped: bool) -> Option<PointValues> {
    let l = multipliers(m)?;
    let radius = l.spectral_radius();
    let mut g = [slog(det_shift(m, 1.0)), slog(det_shift(m, -1.0)), f64::NAN];
    if m.nrows() > 2 {
        g[2] = if undamped {
            krein_slog(m)
        } else {
            bialternate_slog(l.values())
        };
    }
    Some(PointValues { radius, g })
}

/// One test function (`slog`-scaled).
pub(crate) fn test_value(m: &DMatrix<f64>, t: BoundaryTest) -> f64 {
    match t {
        BoundaryTest::PlusOne => slog(det_shift(m, 1.0)),
        BoundaryTest::MinusOne => slog(det_shift(m, -1.0)),
        BoundaryTest::ComplexPair => {
            multipliers(m).map_or(f64::NAN, |l| bialternate_slog(l.values()))
        }
        BoundaryTest::KreinCollision => krein_slog(m),
    }
}

/// The value of test `t` at `m`, unscaled (`det(M ∓ I)`, `det(M ⊙ M - I)`, or the
/// discriminant), for callers that want the plain function.
///
/// Returns NaN when the multipliers cannot be computed.
pub fn test_function(m: &DMatrix<f64>, t: BoundaryTest) -> f64 {
    let v = test_value(m, t);
    v.signum() * v.abs().exp_m1()
}

/// Does some multiplier lie on the unit circle (to `tol`) off the real axis, as on a
/// complex-pair boundary? Filters zeros of `det(M ⊙ M - I)` that come from a real pair
/// with `l_i l_j = 1` inside an unstable region.
pub(crate) fn complex_on_circle(m: &DMatrix<f64>, tol: f64) -> bool {
    multipliers(m).is_some_and(|l| l.has_unit_complex_pair(tol))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bialternate_matches_the_explicit_product_and_krein_the_discriminant() {
        // block diagonal with known eigenvalues 2, 0.5 (pair), rotation e^{+-i 0.3}, 1.5, 0.4
        let mut m = DMatrix::zeros(6, 6);
        m[(0, 0)] = 2.0;
        m[(1, 1)] = 0.5;
        let (c, s) = (0.3f64.cos(), 0.3f64.sin());
        m[(2, 2)] = c;
        m[(2, 3)] = -s;
        m[(3, 2)] = s;
        m[(3, 3)] = c;
        m[(4, 4)] = 1.5;
        m[(5, 5)] = 1.0 / 1.5;
        let mu = multipliers(&m).unwrap();
        let l = mu.values();
        let mut prod = 1.0;
        for i in 0..6 {
            for j in i + 1..6 {
                prod *= (l[i] * l[j] - 1.0).re;
            }
        }
        // a reciprocal pair makes it vanish
        assert!(prod.abs() < 1e-12);
        assert!(test_function(&m, BoundaryTest::ComplexPair).abs() < 1e-10);
        // reduced s values: 2.5, 2 cos 0.3, 1.5 + 1/1.5
        let s = [2.5, 2.0 * c, 1.5 + 1.0 / 1.5];
        let disc: f64 = (0..3)
            .flat_map(|i| (i + 1..3).map(move |j| (i, j)))
            .map(|(i, j)| (s[i] - s[j]).powi(2))
            .product();
        let got = test_function(&m, BoundaryTest::KreinCollision);
        assert!(
            (got - disc).abs() < 1e-12 * disc.max(1.0),
            "{got} vs {disc}"
        );
        let dm = test_function(&m, BoundaryTest::PlusOne);
        let expect: f64 = [1.0, -0.5, 0.5, -1.0 / 3.0].iter().product::<f64>()
            * ((c - 1.0).powi(2) + 0.3f64.sin().powi(2));
        assert!((dm - expect).abs() < 1e-12, "{dm} vs {expect}");
    }
}
