//! # geardyn (command line)
//!
//! Reads a case file, runs a subcommand, writes JSON. Errors in the input exit with
//! code 2 and a message naming the field; solver failures exit with code 1, after
//! writing whatever was computed with `"status": "failed"`.

pub mod args;
mod cases;
mod commands;
mod error;
mod format;
mod help;
mod output;
mod render;
mod shard;

pub use commands::run;
pub use error::{CliError, CliResult};
