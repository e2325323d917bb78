//! Errors of shooting and continuation. Variants carry the data needed to diagnose the
//! failure: the parameter value, the Newton residual history, the problem's own error.

use geardyn_flow::FlowError;

/// The error of a problem (a model that rejects a parameter value, ...), kept as the
/// source of [`ContError::Model`].
pub type ProblemError = Box<dyn std::error::Error + Send + Sync>;

/// A failure of shooting, continuation or a special-point search.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ContError {
    /// The flow engine failed.
    #[error("flow failure at parameter {param}: {source}")]
    Flow {
        /// Parameter value.
        param: f64,
        /// The engine's error.
        source: FlowError,
    },
    /// The problem rejected a parameter value or could not be built.
    #[error("model failure at parameter {param}: {source}")]
    Model {
        /// Parameter value.
        param: f64,
        /// The problem's own error.
        #[source]
        source: ProblemError,
    },
    /// Newton did not reach the residual tolerance.
    #[error(
        "Newton did not converge at parameter {param} after {} iterations (residuals {residuals:?})",
        residuals.len()
    )]
    NewtonNoConvergence {
        /// Parameter value at the last iterate.
        param: f64,
        /// Max-norm residual after each iteration (the first is the initial guess).
        residuals: Vec<f64>,
    },
    /// A Jacobian (shooting or bordered) was singular.
    #[error("singular Jacobian at parameter {param}")]
    Singular {
        /// Parameter value.
        param: f64,
    },
    /// An option is out of range.
    #[error("invalid continuation option `{name}`: {why}")]
    InvalidOption {
        /// Option name.
        name: &'static str,
        /// The rule it breaks.
        why: String,
    },
    /// The continuation step was halved below `ds_min` without an acceptable point: a
    /// failure of the computation (the branch turns faster than the step can follow, or
    /// the corrector leaves the predictor), not of the input.
    #[error(
        "continuation step fell below ds_min = {ds_min} at parameter {param}: the tangent \
         turns too fast or the corrector leaves the predictor"
    )]
    StepTooSmall {
        /// Parameter value of the last accepted point.
        param: f64,
        /// The smallest step allowed.
        ds_min: f64,
    },
    /// No periodic orbit of the requested period was found at the start.
    #[error("no period-{period} orbit found at parameter {param}: {why}")]
    NoStart {
        /// Parameter value.
        param: f64,
        /// Period in forcing periods.
        period: usize,
        /// Why.
        why: String,
    },
}

impl ContError {
    /// The problem's error at `param` as a [`ContError::Model`].
    pub fn model(param: f64, source: impl Into<ProblemError>) -> Self {
        ContError::Model {
            param,
            source: source.into(),
        }
    }

    /// True for errors of the input (an option out of range), false for failures of the
    /// computation. A [`ContError::Model`] is the problem's to judge: it counts as a
    /// failure here.
    pub fn is_bad_input(&self) -> bool {
        matches!(self, ContError::InvalidOption { .. })
    }
}
