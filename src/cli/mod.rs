//! The `rnpipe` command line: a thin layer that turns commands into calls to the study, the
//! runner and the store. [`flags`] declares the commands and their options, [`commands`] holds
//! one function per command, [`run`] dispatches. Exit codes: 0 success, 1 a failed build or
//! runtime error, 2 bad input (configuration, arguments, files handed in).

mod commands;
pub mod error;
pub mod flags;
pub mod netcdf;
pub mod output;
pub mod progress;
pub mod stdout;

pub use error::CliError;
pub use flags::{Cli, Command};

/// Run a parsed command line.
pub fn run(cli: Cli) -> Result<(), CliError> {
    use commands::*;
    match &cli.command {
        Command::Build(a) => build::build(&cli, a),
        Command::Status(a) => inspect::status(&cli, a),
        Command::Show(a) => inspect::show(&cli, a),
        Command::Why(a) => inspect::why(&cli, a),
        Command::Dag(a) => inspect::dag(&cli, a),
        Command::Export(a) => export::export(&cli, a),
        Command::Report(a) => figures::report(&cli, a),
        Command::Plot(a) => figures::plot(&cli, a),
        Command::Sweep(a) => sweep::sweep(&cli, a),
        Command::Store(a) => store::sync(&cli, a),
        Command::Gc(a) => store::gc(&cli, a),
        Command::Clean(a) => store::clean(&cli, a),
    }
}
