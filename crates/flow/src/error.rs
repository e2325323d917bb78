//! Errors of the flow engine. Variants carry the data needed to diagnose the failure.

/// A failure of the piecewise-linear flow: never a silent NaN.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FlowError {
    /// A state vector has the wrong length for the system.
    #[error("state has length {found}, system dimension is {expected}")]
    DimensionMismatch { expected: usize, found: usize },
    /// A state or matrix entry became NaN or infinite.
    #[error("non-finite state at t = {t} (the motion diverged or the input holds NaN/inf)")]
    NonFinite { t: f64 },
    /// The matrix exponential needed more squarings than the bound allows (|Omega| too large).
    #[error("matrix exponential scaling overflow: norm {norm:e} needs {squarings} squarings")]
    ExpOverflow { norm: f64, squarings: u32 },
    /// The cell count that meets the tolerance exceeds the allowed maximum.
    #[error("propagator tolerance {tol:e} not reached with {cells} cells per period (last change {change:e})")]
    ToleranceNotReached { tol: f64, cells: usize, change: f64 },
    /// The root finder could not locate a boundary crossing inside its bracket.
    #[error("crossing of clearance {clearance} not located in [{t_lo}, {t_hi}]")]
    CrossingNotLocated {
        clearance: usize,
        t_lo: f64,
        t_hi: f64,
    },
    /// More boundary crossings inside one period than the budget allows (chattering).
    #[error("more than {max} boundary crossings in the period starting at t = {t} (chattering?)")]
    TooManyCrossings { max: usize, t: f64 },
    /// A crossing with (numerically) zero normal velocity where a saltation matrix is needed.
    #[error("tangential crossing of clearance {clearance} at t = {t}: saltation matrix undefined")]
    TangentialSaltation { clearance: usize, t: f64 },
    /// A count computed from the inputs (cells, samples, periods) is not finite, negative,
    /// or above its limit.
    #[error("{what}: {value:e} is not a count in 0..={max} (an input out of range?)")]
    BadCount {
        what: &'static str,
        value: f64,
        max: usize,
    },
    /// The multipliers of a monodromy could not be computed.
    #[error("Floquet multipliers of a {dim} x {dim} monodromy: {why}")]
    Eigenvalues { dim: usize, why: &'static str },
    /// An option is out of its valid range.
    #[error("invalid solver option `{name}`: {why}")]
    InvalidOption { name: &'static str, why: String },
}
