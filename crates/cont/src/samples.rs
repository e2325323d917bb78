//! Reference problems with closed forms, for tests and examples.

use crate::problem::{OrbitInfo, PeriodicProblem, Propagation};
use crate::ContError;
use nalgebra::{DMatrix, DVector};

/// The logistic map `x -> r x (1 - x)` seen as a period map (parameter `r`).
///
/// Closed forms (May, Nature 261, 1976): the fixed point `x* = 1 - 1/r` has multiplier
/// `2 - r`, so it period-doubles at `r = 3`; the period-2 orbit is
/// `x = ((r + 1) +- sqrt((r + 1)(r - 3))) / (2 r)`.
#[derive(Debug, Clone)]
pub struct LogisticMap {
    /// The parameter `r`.
    pub r: f64,
}

impl LogisticMap {
    /// The period-2 orbit `(x_lo, x_hi)` for `r > 3`.
    pub fn period_two(r: f64) -> (f64, f64) {
        let d = ((r + 1.0) * (r - 3.0)).sqrt();
        ((r + 1.0 - d) / (2.0 * r), (r + 1.0 + d) / (2.0 * r))
    }
}

impl PeriodicProblem for LogisticMap {
    type Summary = ();
    fn dim(&self) -> usize {
        1
    }
    fn param(&self) -> f64 {
        self.r
    }
    fn set_param(&mut self, value: f64) -> Result<(), ContError> {
        self.r = value;
        Ok(())
    }
    fn period(&self) -> f64 {
        1.0
    }
    fn propagate(
        &mut self,
        x: &DVector<f64>,
        periods: usize,
        monodromy: bool,
    ) -> Result<Propagation, ContError> {
        let (mut y, mut d) = (x[0], 1.0);
        for _ in 0..periods {
            d *= self.r * (1.0 - 2.0 * y);
            y = self.r * y * (1.0 - y);
        }
        Ok(Propagation {
            x: DVector::from_element(1, y),
            monodromy: monodromy.then(|| DMatrix::from_element(1, 1, d)),
            crossings: 0,
        })
    }
    fn orbit_info(
        &mut self,
        _x: &DVector<f64>,
        _periods: usize,
    ) -> Result<OrbitInfo<()>, ContError> {
        Ok(OrbitInfo {
            margins: Vec::new(),
            summary: (),
        })
    }
}
