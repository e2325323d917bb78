//! Integration tests of geardyn: one test binary (see Cargo.toml).

mod chart;
mod cli;
mod common;
mod engine_brute_force;
mod engine_closed_form;
mod engine_crossings;
mod engine_monodromy;
mod engine_order;
mod fuzz;
mod hostile;
mod lyapunov;
mod paper;
mod physical;
mod props;
mod reference;
mod rotor_lti;
