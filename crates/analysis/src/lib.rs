//! # geardyn-analysis
//!
//! Everything gear-specific that combines the generic numerical crates
//! (`geardyn-flow`, `geardyn-cont`, `geardyn-stability`) with the gear models of
//! `geardyn-model`: steady responses, sweeps, regime grids, branches and jumps, Floquet
//! maps and regime charts of gear cases, and the paper's figure jobs. It returns numbers;
//! drawing and the command line live in the `geardyn` binary.
