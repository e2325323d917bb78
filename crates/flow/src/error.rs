//! Errors of the flow engine. Variants carry the data needed to diagnose the failure.

/// A failure of the piecewise-linear flow: never a silent NaN.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FlowError {
    /// A state vector has the wrong length for the system.
    #[error("state has length {found}, system dimension is {expected}")]
    DimensionMismatch {
        /// The system's augmented dimension.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// A state or matrix entry became NaN or infinite.
    #[error("non-finite state at t = {t} (the motion diverged or the input holds NaN/inf)")]
    NonFinite {
        /// Time of the failure (NaN when not known).
        t: f64,
    },
    /// The matrix exponential needed more squarings than the bound allows (|Omega| too large).
    #[error("matrix exponential scaling overflow: norm {norm:e} needs {squarings} squarings")]
    ExpOverflow {
        /// The 1-norm of the exponent.
        norm: f64,
        /// Squarings (or substeps, as a power of 2) it needs.
        squarings: u32,
    },
    /// The cell count that meets the tolerance exceeds the allowed maximum.
    #[error("propagator tolerance {tol:e} not reached with {cells} cells per period (last change {change:e})")]
    ToleranceNotReached {
        /// The tolerance asked for.
        tol: f64,
        /// The largest count tried.
        cells: usize,
        /// The error estimate at that count.
        change: f64,
    },
    /// The root finder could not locate a boundary crossing inside its bracket.
    #[error("crossing of clearance {clearance} not located in [{t_lo}, {t_hi}]")]
    CrossingNotLocated {
        /// Index of the clearance.
        clearance: usize,
        /// Start of the bracket (absolute time).
        t_lo: f64,
        /// End of the bracket (absolute time).
        t_hi: f64,
    },
    /// More boundary crossings inside one period than the budget allows (chattering).
    #[error("more than {max} boundary crossings in the period starting at t = {t} (chattering?)")]
    TooManyCrossings {
        /// The budget.
        max: usize,
        /// Start of the period.
        t: f64,
    },
    /// A crossing with (numerically) zero normal velocity where a saltation matrix is needed.
    #[error("tangential crossing of clearance {clearance} at t = {t}: saltation matrix undefined")]
    TangentialSaltation {
        /// Index of the clearance.
        clearance: usize,
        /// Time of the crossing.
        t: f64,
    },
    /// A count computed from the inputs (cells, samples, periods) is not finite, negative,
    /// or above its limit.
    #[error("{what}: {value:e} is not a count in 0..={max} (an input out of range?)")]
    BadCount {
        /// What was being counted.
        what: &'static str,
        /// The computed value.
        value: f64,
        /// The largest count allowed.
        max: usize,
    },
    /// The multipliers of a monodromy could not be computed.
    #[error("Floquet multipliers of a {dim} x {dim} monodromy: {why}")]
    Eigenvalues {
        /// The matrix's row count.
        dim: usize,
        /// What went wrong.
        why: &'static str,
    },
    /// An option is out of its valid range.
    #[error("invalid solver option `{name}`: {why}")]
    InvalidOption {
        /// The option.
        name: &'static str,
        /// Its valid range.
        why: String,
    },
}

impl FlowError {
    /// True when the input is at fault (an option out of range), false for failures of
    /// the computation.
    pub fn is_bad_input(&self) -> bool {
        matches!(self, FlowError::InvalidOption { .. })
    }
}
