//! Integration tests of geardyn: one test binary (see Cargo.toml).

mod basins;
mod brute_force_rotor;
mod brute_ref;
mod chaos_ref;
mod chart;
mod cli;
mod cli_ux;
mod cli_values;
mod common;
mod engine_brute_force;
mod engine_closed_form;
mod engine_crossings;
mod engine_monodromy;
mod engine_order;
mod formats;
mod fuzz;
mod hostile;
mod lyapunov;
mod paper;
mod period_k;
mod period_map;
mod physical;
mod props;
mod reference;
mod rotor_lti;
mod stability_ref;
