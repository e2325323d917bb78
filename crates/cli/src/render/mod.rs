//! All drawing of the binary: SVG line charts ([`plot`]) and the panels of the paper's
//! figures ([`paper`]).

pub(crate) mod paper;
pub(crate) mod plot;
