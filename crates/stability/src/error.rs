//! Errors of the stability maps. Every variant names what is wrong.

use crate::AxisError;
use geardyn_flow::FlowError;
use std::sync::Arc;

/// Largest number of points allowed on one axis of a map.
pub const MAX_AXIS_POINTS: usize = 4000;

/// A failure of a stability computation.
#[derive(Debug, Clone, thiserror::Error)]
#[non_exhaustive]
pub enum StabilityError {
    /// A bad axis.
    #[error(transparent)]
    Axis(#[from] AxisError),
    /// Both axes name the same parameter.
    #[error("both axes are `{name}`: choose two different parameters")]
    SameParameter {
        /// The parameter.
        name: String,
    },
    /// A value of a parameter that the map cannot use (e.g. omega <= 0).
    #[error("parameter `{name}` = {value} at a grid point: {rule}")]
    BadValue {
        /// The parameter.
        name: String,
        /// Its value at the grid point.
        value: f64,
        /// The rule it breaks.
        rule: String,
    },
    /// The chosen region does not exist for this system.
    #[error("region {region} does not exist: the system has {n_regions} regions")]
    InvalidRegion {
        /// The region asked for.
        region: usize,
        /// Regions of the system.
        n_regions: usize,
    },
    /// The model has a dimension the kernel does not support.
    #[error(
        "{dof} degrees of freedom: only 2 x 2 (1-DOF) and 6 x 6 (3-DOF) systems are supported"
    )]
    UnsupportedDimension {
        /// Degrees of freedom of the model.
        dof: usize,
    },
    /// An option is out of range.
    #[error("invalid option `{name}`: {why}")]
    InvalidOption {
        /// The option.
        name: &'static str,
        /// Its valid range.
        why: String,
    },
    /// The cell count that meets the tolerance exceeds the allowed maximum.
    #[error("monodromy tolerance {tol:e} not reached with {cells} cells per period at {x_name} = {x}, {y_name} = {y} (last change {change:e})")]
    ToleranceNotReached {
        /// The tolerance asked for.
        tol: f64,
        /// The largest count tried.
        cells: usize,
        /// The last relative change.
        change: f64,
        /// Name of the x parameter.
        x_name: String,
        /// The x value.
        x: f64,
        /// Name of the y parameter.
        y_name: String,
        /// The y value.
        y: f64,
    },
    /// The monodromy became non-finite (overflow deep inside a tongue).
    #[error("non-finite monodromy at {x_name} = {x}, {y_name} = {y}")]
    NonFinite {
        /// Name of the x parameter.
        x_name: String,
        /// The x value.
        x: f64,
        /// Name of the y parameter.
        y_name: String,
        /// The y value.
        y: f64,
    },
    /// The caller's family could not give the system at a point (its own error, kept as
    /// the source: e.g. a bad parameter of the model it is built from).
    #[error("{0}")]
    System(#[source] Arc<dyn std::error::Error + Send + Sync>),
    /// The flow engine failed.
    #[error(transparent)]
    Flow(#[from] FlowError),
}
