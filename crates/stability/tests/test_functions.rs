//! The boundary test functions and the excitation's definitions against closed forms:
//! `det(M ⊙ M - I) = prod_{i<j} (l_i l_j - 1)` from the multipliers written out, also
//! deep inside a tongue where its logarithm passes the overflow-safe branch, and
//! `T = 2 pi / W`.

use geardyn_stability::{test_function, BoundaryTest, Excitation};
use nalgebra::DMatrix;
use std::f64::consts::PI;

/// `prod_{i<j} (l_i l_j - 1)` of real multipliers.
fn bialternate(l: &[f64]) -> f64 {
    let mut p = 1.0;
    for i in 0..l.len() {
        for j in i + 1..l.len() {
            p *= l[i] * l[j] - 1.0;
        }
    }
    p
}

#[test]
fn complex_pair_test_is_the_bialternate_product_also_when_huge() {
    // the logarithm of the product: about 0.2, 18 and 101 (past the branch at 30)
    for l in [
        [0.9, 0.8, 0.5, 0.25],
        [3e3, 2e3, 0.5, 0.25],
        [1e8, 2e7, 0.5, 0.25],
    ] {
        // a non-diagonal matrix with these eigenvalues: S diag(l) S^-1
        let s = DMatrix::from_row_slice(
            4,
            4,
            &[
                1.0, 0.2, 0.0, 0.1, 0.0, 1.0, 0.3, 0.0, 0.1, 0.0, 1.0, 0.2, 0.0, 0.1, 0.0, 1.0,
            ],
        );
        let m = &s
            * DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&l))
            * s.clone().try_inverse().unwrap();
        let want = bialternate(&l);
        let got = test_function(&m, BoundaryTest::ComplexPair);
        // the small multipliers come out of the eigensolver to about eps |M| / |l|
        // (4e-8 relative beside 1e8)
        assert!(
            (got - want).abs() <= 1e-6 * want.abs(),
            "{l:?}: {got:e} vs {want:e}"
        );
    }
}

#[test]
fn the_excitation_period_is_two_pi_over_w() {
    for w in [0.3, 1.0, 2.5] {
        let ex = Excitation {
            omega: w,
            e: vec![0.2],
            phases: vec![0.0],
        };
        assert!((ex.period() - 2.0 * PI / w).abs() <= 1e-15 * ex.period());
    }
}

#[test]
fn mathieu_characteristic_values_match_the_tables() {
    // Abramowitz & Stegun, Table 20.1 (8 decimals), at q = 5 and q = 25 (where the
    // Hill matrices need about 30 terms)
    use geardyn_stability::hill::{mathieu_a, mathieu_b};
    for (q, a0, a1, b1, b2) in [
        (5.0, -5.80004602, 1.85818754, -5.79008060, 2.09946045),
        (25.0, -40.25677955, -21.31489969, -40.25677898, -21.31486062),
    ] {
        for (got, want, name) in [
            (mathieu_a(0, q), a0, "a0"),
            (mathieu_a(1, q), a1, "a1"),
            (mathieu_b(1, q), b1, "b1"),
            (mathieu_b(2, q), b2, "b2"),
        ] {
            assert!(
                (got - want).abs() < 6e-9,
                "{name}({q}) = {got}, table {want}"
            );
        }
    }
}

#[test]
fn the_stiffness_bounds_are_one_minus_and_plus_the_swing() {
    let ex = Excitation {
        omega: 1.0,
        e: vec![0.2, -0.05, 0.01],
        phases: vec![0.0, 1.0, 2.0],
    };
    let (lo, hi) = ex.kappa_bounds();
    assert!(
        (lo - 0.74).abs() < 1e-15 && (hi - 1.26).abs() < 1e-15,
        "({lo}, {hi})"
    );
}
