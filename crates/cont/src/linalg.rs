//! Small dense linear algebra: nalgebra for solves and determinants, faer for the
//! eigenvalues of the monodromy matrix (all conversion happens here).

use nalgebra::{DMatrix, DVector};

/// Eigenvalues of a real square matrix as `(re, im)` pairs, sorted by decreasing modulus.
/// `None` when faer's QR iteration does not converge.
pub fn eigenvalues(m: &DMatrix<f64>) -> Option<Vec<[f64; 2]>> {
    let n = m.nrows();
    let a = faer::Mat::<f64>::from_fn(n, n, |i, j| m[(i, j)]);
    let ev = a.eigenvalues().ok()?;
    let mut out: Vec<[f64; 2]> = ev.iter().map(|c| [c.re, c.im]).collect();
    out.sort_by(|a, b| {
        let (ma, mb) = (a[0].hypot(a[1]), b[0].hypot(b[1]));
        mb.total_cmp(&ma).then(b[1].total_cmp(&a[1]))
    });
    Some(out)
}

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
        let mut ev: Vec<f64> = eigenvalues(&c).unwrap().iter().map(|e| e[0]).collect();
        ev.sort_by(f64::total_cmp);
        for (e, want) in ev.iter().zip([6.0, 10.0, 15.0]) {
            assert!((e - want).abs() < 1e-12, "{e} vs {want}");
        }
        assert!((det_shifted(&a, -1.0) - 8.0).abs() < 1e-12);
    }

    #[test]
    fn eigenvalues_of_rotation() {
        let (c, s) = (0.3f64.cos(), 0.3f64.sin());
        let a = DMatrix::from_row_slice(2, 2, &[c, -s, s, c]);
        let ev = eigenvalues(&a).unwrap();
        assert!((ev[0][0] - c).abs() < 1e-14 && (ev[0][1] - s).abs() < 1e-14);
        assert!((ev[1][1] + s).abs() < 1e-14);
    }
}
