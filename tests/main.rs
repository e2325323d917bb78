//! Integration tests of geardyn: one test binary (see Cargo.toml).

mod common;
mod engine_closed_form;
