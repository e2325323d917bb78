//! Floquet multipliers: the eigenvalues of a monodromy matrix, in one representation
//! (complex values, largest modulus first), with the spectral radius and the stability
//! verdict every analysis needs.

use crate::FlowError;
use nalgebra::{Complex, DMatrix};

/// The Floquet multipliers of a monodromy, sorted by decreasing modulus (a complex
/// pair: positive imaginary part first).
#[derive(Debug, Clone, PartialEq)]
pub struct Multipliers(Vec<Complex<f64>>);

impl Multipliers {
    /// The eigenvalues of `m` (square): in closed form for 2 x 2 (the smaller real root
    /// without cancellation), else by faer's eigenvalue iteration.
    ///
    /// # Errors
    /// [`FlowError::Eigenvalues`] when `m` is not square, holds NaN or infinity, or the
    /// iteration fails.
    pub fn from_monodromy(m: &DMatrix<f64>) -> Result<Self, FlowError> {
        let n = m.nrows();
        let fail = |why| FlowError::Eigenvalues { dim: n, why };
        if m.ncols() != n {
            return Err(fail("the matrix is not square"));
        }
        if m.iter().any(|x| !x.is_finite()) {
            return Err(fail("the matrix holds NaN or infinity"));
        }
        let values = if n == 2 {
            two_by_two(m)
        } else {
            let a = faer::Mat::<f64>::from_fn(n, n, |i, j| m[(i, j)]);
            let ev = a
                .eigenvalues()
                .map_err(|_| fail("the eigenvalue iteration did not converge"))?;
            ev.iter().map(|c| Complex::new(c.re, c.im)).collect()
        };
        Ok(Self::from_values(values))
    }

    /// Multipliers given directly (sorted here).
    pub fn from_values(mut values: Vec<Complex<f64>>) -> Self {
        values.sort_by(|a, b| b.norm().total_cmp(&a.norm()).then(b.im.total_cmp(&a.im)));
        Self(values)
    }

    /// The multipliers, largest modulus first.
    pub fn values(&self) -> &[Complex<f64>] {
        &self.0
    }

    /// The multipliers as `[re, im]` pairs (the JSON form), largest modulus first.
    pub fn pairs(&self) -> Vec<[f64; 2]> {
        self.0.iter().map(|c| [c.re, c.im]).collect()
    }

    /// Largest modulus (0 for none).
    pub fn spectral_radius(&self) -> f64 {
        self.0.iter().map(|z| z.norm()).fold(0.0, f64::max)
    }

    /// Asymptotically stable: every multiplier strictly inside the unit circle.
    pub fn is_stable(&self) -> bool {
        self.spectral_radius() < 1.0
    }

    /// True when a complex pair lies on the unit circle (imaginary part and distance to
    /// the circle both measured against `tol`).
    pub fn has_unit_complex_pair(&self, tol: f64) -> bool {
        self.0
            .iter()
            .any(|m| m.im.abs() > tol && (m.norm() - 1.0).abs() <= tol)
    }
}

/// Eigenvalues of a 2 x 2 matrix from its trace and determinant.
fn two_by_two(m: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let (tr, det) = (m[(0, 0)] + m[(1, 1)], m.determinant());
    let disc = 0.25 * tr * tr - det;
    if disc >= 0.0 {
        let r = disc.sqrt();
        // avoid cancellation in the smaller root
        let big = 0.5 * tr + r.copysign(tr);
        let small = if big != 0.0 { det / big } else { 0.0 };
        vec![Complex::new(big, 0.0), Complex::new(small, 0.0)]
    } else {
        let im = (-disc).sqrt();
        vec![Complex::new(0.5 * tr, im), Complex::new(0.5 * tr, -im)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_and_damped_rotation() {
        let (c, s) = (0.3f64.cos(), 0.3f64.sin());
        let r = DMatrix::from_row_slice(2, 2, &[c, -s, s, c]);
        let mu = Multipliers::from_monodromy(&r).unwrap();
        assert!((mu.values()[0] - Complex::new(c, s)).norm() < 1e-15);
        assert!((mu.spectral_radius() - 1.0).abs() < 1e-15);
        assert!(mu.has_unit_complex_pair(1e-12) && !mu.is_stable());
        let d = &r * 0.9;
        let mu = Multipliers::from_monodromy(&d).unwrap();
        assert!((mu.spectral_radius() - 0.9).abs() < 1e-15 && mu.is_stable());
    }

    #[test]
    fn three_by_three_by_faer_sorted_by_modulus() {
        // block diag(2, rotation scaled by 0.5): multipliers 2, 0.5 e^{+-i}
        let (c, s) = (0.5 * 1f64.cos(), 0.5 * 1f64.sin());
        let m = DMatrix::from_row_slice(3, 3, &[2.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c]);
        let mu = Multipliers::from_monodromy(&m).unwrap();
        let v = mu.pairs();
        assert!((v[0][0] - 2.0).abs() < 1e-14 && v[0][1].abs() < 1e-14);
        assert!((v[1][0] - c).abs() < 1e-14 && (v[1][1] - s).abs() < 1e-14);
        assert!((v[2][1] + s).abs() < 1e-14);
        assert_eq!(mu.spectral_radius(), v[0][0].hypot(v[0][1]));
    }

    #[test]
    fn small_real_root_without_cancellation_and_bad_input() {
        // eigenvalues 1e8 and 1e-8: the small one from det / big
        let m = DMatrix::from_row_slice(2, 2, &[1e8 + 1e-8, 0.0, 0.0, 1e-8]);
        let mu = Multipliers::from_monodromy(&m).unwrap();
        assert!((mu.values()[1].re - 1e-8).abs() < 1e-22);
        let nan = DMatrix::from_row_slice(2, 2, &[f64::NAN, 0.0, 0.0, 1.0]);
        assert!(matches!(
            Multipliers::from_monodromy(&nan),
            Err(FlowError::Eigenvalues { dim: 2, .. })
        ));
        let rect = DMatrix::<f64>::zeros(2, 3);
        assert!(Multipliers::from_monodromy(&rect).is_err());
    }
}
