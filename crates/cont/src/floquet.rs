//! Floquet multipliers (one type, [`Multipliers`] of `geardyn_flow`), and the smooth test
//! functions of the special points:
//!
//! ```text
//! fold:             det(Phi - I)        = prod (mu_i - 1)
//! period doubling:  det(Phi + I)        = prod (mu_i + 1)
//! Neimark-Sacker:   det(Phi (.) Phi - I) = prod_{i<j} (mu_i mu_j - 1)   (second compound)
//! ```
//!
//! Branch points keep the multipliers as `[re, im]` pairs ([`Multipliers::pairs`], the
//! JSON form); [`of_pairs`] turns them back into the type.

use crate::linalg::{det_shifted, second_compound};
use crate::ContError;
pub use geardyn_flow::floquet::Multipliers;
use nalgebra::{Complex, DMatrix};

/// The Floquet multipliers of the monodromy `mono` at parameter `param`.
///
/// # Errors
/// [`ContError::Flow`] when they cannot be computed (a non-finite monodromy, faer's
/// eigenvalue iteration failing).
pub fn multipliers(mono: &DMatrix<f64>, param: f64) -> Result<Multipliers, ContError> {
    Multipliers::from_monodromy(mono).map_err(|source| ContError::Flow { param, source })
}

/// The multipliers of `[re, im]` pairs.
pub fn of_pairs(mu: &[[f64; 2]]) -> Multipliers {
    Multipliers::from_values(mu.iter().map(|m| Complex::new(m[0], m[1])).collect())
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
