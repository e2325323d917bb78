//! The `geardyn` binary: a thin shell over [`geardyn::run`].

use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = <geardyn::args::Cli as clap::Parser>::parse();
    match geardyn::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {}", err.message());
            ExitCode::from(err.exit_code())
        }
    }
}
