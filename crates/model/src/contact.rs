//! The contact pattern of the mesh over an orbit: which sides of the backlash it
//! touches, read from the regions of the piecewise-linear flow.

use crate::system::GearSystem;
use geardyn_flow::{state_of, BACK, DRIVE, FREE};
use serde::{Deserialize, Serialize};

/// Which sides of the backlash the orbit touches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Contact {
    /// Always in drive-side contact (or no backlash).
    NoImpact,
    /// Separates, never touches the back side.
    SingleSided,
    /// Reaches back-side contact too.
    DoubleSided,
    /// Never in contact.
    NoContact,
}

/// Contact pattern of the mesh from the regions an orbit visits.
pub fn contact_of(sys: &GearSystem, regions: impl IntoIterator<Item = usize>) -> Contact {
    let Some(j) = sys.mesh_clearance() else {
        return Contact::NoImpact;
    };
    let (mut drive, mut free, mut back) = (false, false, false);
    for r in regions {
        match state_of(r, j) {
            DRIVE => drive = true,
            FREE => free = true,
            BACK => back = true,
            _ => {}
        }
    }
    match (drive, free, back) {
        (_, _, true) => Contact::DoubleSided,
        (true, true, false) => Contact::SingleSided,
        (false, _, false) => Contact::NoContact,
        _ => Contact::NoImpact,
    }
}
