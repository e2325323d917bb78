//! Errors of the gear analyses: bad parameters (from the model), engine failures with
//! the point they happened at, and sweep points naming the swept parameter.

use geardyn_flow::FlowError;
use geardyn_model::ModelError;

/// An analysis failure; every variant names where it happened.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum AnalysisError {
    /// Bad parameters or case.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The engine failed on the system at mesh frequency `omega`.
    #[error("solver failure at omega = {omega}: {source}")]
    FlowAt {
        /// Mesh frequency W of the system.
        omega: f64,
        /// The engine's error.
        #[source]
        source: FlowError,
    },
    /// A point of a sweep in parameter `param` failed at `param = value`.
    #[error("sweep in {param}: point {param} = {value}: {source}")]
    SweepPoint {
        /// The swept parameter's name (as given to [`geardyn_model::Params::set`]).
        param: String,
        /// Its value at the failed point.
        value: f64,
        /// Why the point failed.
        #[source]
        source: Box<AnalysisError>,
    },
}

impl AnalysisError {
    /// `FlowAt` at `omega`: the wrapper of every engine call on one system.
    pub fn flow(omega: f64) -> impl Fn(FlowError) -> Self {
        move |source| Self::FlowAt { omega, source }
    }
}
