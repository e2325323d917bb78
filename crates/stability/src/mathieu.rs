//! The damped Mathieu equation `p'' + 2 zeta p' + (1 - eps cos W t) p = 0` as a
//! [`LtvFamily`] over the plane `(W, eps)`: the reference system of the examples, tests
//! and bench (the undamped one is the subject of [`crate::hill`]).

use crate::{Excitation, LtvFamily, LtvMatrices, StabilityError};
use nalgebra::DMatrix;

/// `x = [p, p']`, `A0 = [[0, 1], [0, -2 zeta]]`, `A1 = [[0, 0], [-1, 0]]` and
/// `kappa(t) = 1 + eps cos(W t + pi)`; natural frequency 1. Points are `(W, eps)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mathieu {
    /// Damping ratio.
    pub zeta: f64,
}

impl Mathieu {
    /// The matrices.
    pub fn parts(&self) -> LtvMatrices {
        LtvMatrices {
            a0: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, -2.0 * self.zeta]),
            a1: DMatrix::from_row_slice(2, 2, &[0.0, 0.0, -1.0, 0.0]),
            natural_frequencies: vec![1.0],
        }
    }

    /// The excitation at `(W, eps)`.
    pub fn excitation(omega: f64, eps: f64) -> Excitation {
        Excitation {
            omega,
            e: vec![eps],
            phases: vec![std::f64::consts::PI],
        }
    }
}

impl LtvFamily for Mathieu {
    fn matrices(&self, _: f64, _: f64) -> Result<LtvMatrices, StabilityError> {
        Ok(self.parts())
    }
    fn excitation(&self, omega: f64, eps: f64) -> Result<Excitation, StabilityError> {
        Ok(Self::excitation(omega, eps))
    }
    fn base(&self) -> Result<LtvMatrices, StabilityError> {
        Ok(self.parts())
    }
    fn fixed_matrices(&self) -> bool {
        true
    }
}
