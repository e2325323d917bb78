//! Floquet multipliers (eigenvalues of the monodromy matrix, via faer), stability, and
//! the smooth test functions of the special points:
//!
//! ```text
//! fold:             det(Phi - I)        = prod (mu_i - 1)
//! period doubling:  det(Phi + I)        = prod (mu_i + 1)
//! Neimark-Sacker:   det(Phi (.) Phi - I) = prod_{i<j} (mu_i mu_j - 1)   (second compound)
//! ```

use crate::linalg::{det_shifted, eigenvalues, second_compound};
use crate::ContError;
use nalgebra::DMatrix;

/// Floquet multipliers as `(re, im)` pairs, largest modulus first.
///
/// # Errors
/// [`ContError::Eigen`] when faer's eigenvalue iteration fails.
pub fn multipliers(mono: &DMatrix<f64>, param: f64) -> Result<Vec<[f64; 2]>, ContError> {
    eigenvalues(mono).ok_or(ContError::Eigen { param })
}

/// Largest multiplier modulus.
pub fn spectral_radius(mu: &[[f64; 2]]) -> f64 {
    mu.iter().map(|m| m[0].hypot(m[1])).fold(0.0, f64::max)
}

/// Asymptotically stable: every multiplier strictly inside the unit circle.
pub fn is_stable(mu: &[[f64; 2]]) -> bool {
    spectral_radius(mu) < 1.0
}

/// The three test functions `(fold, period_doubling, neimark_sacker)` of a monodromy.
pub fn test_functions(mono: &DMatrix<f64>) -> [f64; 3] {
    let ns = if mono.nrows() >= 2 {
        det_shifted(&second_compound(mono), -1.0)
    } else {
        -1.0
    };
    [det_shifted(mono, -1.0), det_shifted(mono, 1.0), ns]
}

/// True when the multipliers hold a complex pair on the unit circle (to `tol`).
pub fn has_unit_complex_pair(mu: &[[f64; 2]], tol: f64) -> bool {
    mu.iter()
        .any(|m| m[1].abs() > tol && (m[0].hypot(m[1]) - 1.0).abs() <= tol)
}
