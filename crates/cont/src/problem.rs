//! The problem the continuation crate sees: a periodically forced system with one scalar
//! parameter `lambda`, whose period map `x -> phi_{mT}(x; lambda)` and exact monodromy
//! `d phi / d x` it can evaluate.
//!
//! ```text
//! G(x, lambda) = phi_{mT}(x; lambda) - x = 0,   G_x = Phi - I,   G_lambda by differences of phi
//! ```

use crate::ContError;
use nalgebra::{DMatrix, DVector};

/// The end of a propagation over `m` forcing periods.
#[derive(Debug, Clone, PartialEq)]
pub struct Propagation {
    /// Physical state at `t = m T`.
    pub x: DVector<f64>,
    /// `dx(mT) / dx(0)` (physical block, saltation included), when asked for.
    pub monodromy: Option<DMatrix<f64>>,
    /// Boundary crossings over the `m` periods.
    pub crossings: usize,
}

/// What is measured on an orbit at accepted branch points and special points.
#[derive(Debug, Clone, PartialEq)]
pub struct OrbitInfo<S> {
    /// Continuous functions of the orbit whose sign changes where a crossing count
    /// changes (grazing): e.g. `min q - b` for every boundary level `b`.
    pub margins: Vec<f64>,
    /// Model-specific measures (amplitudes, contact pattern).
    pub summary: S,
}

/// A parameter-dependent periodically forced system, seen through its period map.
pub trait PeriodicProblem {
    /// Model-specific measures of an orbit.
    type Summary: Clone;

    /// Dimension of the physical state `x`.
    fn dim(&self) -> usize;
    /// The current parameter value.
    fn param(&self) -> f64;
    /// Set the parameter.
    ///
    /// # Errors
    /// A value the model rejects.
    fn set_param(&mut self, value: f64) -> Result<(), ContError>;
    /// The forcing period `T` at the current parameter.
    fn period(&self) -> f64;
    /// Choose the discretisation (e.g. cells per period) at the current parameter and
    /// hold it fixed until the next call, so that the period map is smooth in `lambda`
    /// between calls (finite differences in `lambda` need this). Default: nothing.
    ///
    /// # Errors
    /// A discretisation that cannot meet its tolerance.
    fn adapt(&mut self) -> Result<(), ContError> {
        Ok(())
    }
    /// Propagate `x` over `periods` forcing periods from the section `t = 0`.
    ///
    /// # Errors
    /// Engine failures.
    fn propagate(
        &mut self,
        x: &DVector<f64>,
        periods: usize,
        monodromy: bool,
    ) -> Result<Propagation, ContError>;
    /// The end states `phi_{mT}(x; lambda)` at the two parameter values `lambdas` (for the
    /// central difference of `G_lambda`), leaving the parameter at `lambdas[1]`. The
    /// default evaluates them one after the other; a model may evaluate them in parallel.
    ///
    /// # Errors
    /// Propagation failures.
    fn period_map_pair(
        &mut self,
        x: &DVector<f64>,
        periods: usize,
        lambdas: [f64; 2],
    ) -> Result<[DVector<f64>; 2], ContError> {
        self.set_param(lambdas[0])?;
        let a = self.propagate(x, periods, false)?.x;
        self.set_param(lambdas[1])?;
        let b = self.propagate(x, periods, false)?.x;
        Ok([a, b])
    }
    /// Measure the orbit through `x` over `periods` periods.
    ///
    /// # Errors
    /// Engine failures.
    fn orbit_info(
        &mut self,
        x: &DVector<f64>,
        periods: usize,
    ) -> Result<OrbitInfo<Self::Summary>, ContError>;
}
