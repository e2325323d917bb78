//! All drawing of the binary: SVG line charts ([`plot`]), the panels of the paper's
//! figures ([`paper`]), regime charts ([`chart`]), basin maps ([`basins`]) and Floquet maps ([`floquet_map`]).

pub(crate) mod basins;
pub(crate) mod chart;
pub(crate) mod floquet_map;
pub(crate) mod paper;
pub(crate) mod plot;
