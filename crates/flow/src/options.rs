//! Solver options of the flow engine, with their documented defaults.

use crate::magnus::MagnusOrder;
use crate::FlowError;
use serde::{Deserialize, Serialize};

/// Smallest `tol`: the one-period products carry rounding of about 4 eps sqrt(cells)
/// (>= 3e-15 relative), which the Richardson estimate subtracts, so a smaller tolerance
/// is met only where that subtraction happens to leave nothing (fig04 meets 2e-18 but
/// not 5e-18): no cell count reaches it by resolving the truncation error.
pub const TOL_MIN: f64 = 1e-15;

/// Options of [`crate::Engine`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FlowOptions {
    /// Magnus order (default 6).
    pub order: MagnusOrder,
    /// Tolerance on the one-period propagator: the cell count is chosen so that its
    /// estimated error (Richardson, from the products over `N` and `N / 2` cells) is
    /// below it (default 1e-12).
    pub tol: f64,
    /// A fixed cell count per period, overriding `tol` (default: none).
    pub cells: Option<usize>,
    /// Fewest cells per period of the fastest free oscillation (default 24): keeps a
    /// boundary function from having two interior extrema inside one cell.
    pub cells_per_oscillation: usize,
    /// Largest cell count `tol` may ask for (default 65536).
    pub max_cells: usize,
    /// Largest number of boundary crossings in one period (default 2000).
    pub max_crossings_per_period: usize,
    /// Absolute tolerance on a crossing time (default 1e-14).
    pub time_tol: f64,
}

impl Default for FlowOptions {
    fn default() -> Self {
        Self {
            order: MagnusOrder::Six,
            tol: 1e-12,
            cells: None,
            cells_per_oscillation: 24,
            max_cells: 1 << 16,
            max_crossings_per_period: 2000,
            time_tol: 1e-14,
        }
    }
}

impl FlowOptions {
    /// Check every option once, before any work.
    ///
    /// # Errors
    /// [`FlowError::InvalidOption`] naming the option.
    pub fn validate(&self) -> Result<(), FlowError> {
        let bad = |name, why: &str| {
            Err(FlowError::InvalidOption {
                name,
                why: why.to_string(),
            })
        };
        if !(self.tol.is_finite() && self.tol > 0.0) {
            return bad("tol", "must be a finite number > 0");
        }
        if self.tol < TOL_MIN {
            return bad(
                "tol",
                "must be >= 1e-15: below it the propagator's rounding hides the error estimate, so no cell count reaches it",
            );
        }
        if let Some(c) = self.cells {
            if c == 0 || c > self.max_cells {
                return bad("cells", "must be between 1 and max_cells");
            }
        }
        if self.cells_per_oscillation < 4 {
            return bad("cells_per_oscillation", "must be >= 4");
        }
        if self.max_crossings_per_period == 0 {
            return bad("max_crossings_per_period", "must be >= 1");
        }
        if !(self.time_tol.is_finite() && self.time_tol > 0.0) {
            return bad("time_tol", "must be a finite number > 0");
        }
        Ok(())
    }
}
