//! Small dense linear algebra on nalgebra: solves, determinants, the second compound.

use nalgebra::{DMatrix, DVector};

/// Solve `a x = b` by LU with partial pivoting; `None` if singular.
pub fn solve(a: &DMatrix<f64>, b: &DVector<f64>) -> Option<DVector<f64>> {
    let x = a.clone().lu().solve(b)?;
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// `det(a + shift I)`.
pub fn det_shifted(a: &DMatrix<f64>, shift: f64) -> f64 {
    let n = a.nrows();
    (a + DMatrix::identity(n, n) * shift).determinant()
}

/// The second compound (bialternate square) of `a`: the matrix of 2x2 minors, whose
/// eigenvalues are the products `mu_i mu_j`, `i < j`.
pub fn second_compound(a: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let pairs: Vec<(usize, usize)> = (0..n)
        .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
        .collect();
    DMatrix::from_fn(pairs.len(), pairs.len(), |r, c| {
        let (p, q) = pairs[r];
        let (u, v) = pairs[c];
        a[(p, u)] * a[(q, v)] - a[(p, v)] * a[(q, u)]
    })
}

/// Max norm of a vector.
pub fn amax(v: &DVector<f64>) -> f64 {
    v.iter().fold(0.0f64, |a, x| a.max(x.abs()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compound_eigenvalues_are_products() {
        let a = DMatrix::from_row_slice(3, 3, &[2.0, 1.0, 0.0, 0.0, 3.0, 1.0, 0.0, 0.0, 5.0]);
        let c = second_compound(&a);
        let mu = geardyn_flow::floquet::Multipliers::from_monodromy(&c).unwrap();
        let mut ev: Vec<f64> = mu.values().iter().map(|e| e.re).collect();
        ev.sort_by(f64::total_cmp);
        for (e, want) in ev.iter().zip([6.0, 10.0, 15.0]) {
            assert!((e - want).abs() < 1e-12, "{e} vs {want}");
        }
        assert!((det_shifted(&a, -1.0) - 8.0).abs() < 1e-12);
    }
}
