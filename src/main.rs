//! The `rnpipe` binary: parse, run, map errors to exit codes (2 = bad input, 1 = failure).

use rnpipe::cli::{run, Cli, CliError};

fn main() {
    let cli = Cli::parse_checked();
    match run(cli) {
        Ok(()) => {}
        Err(CliError::Input(msg)) => {
            eprintln!("{msg}");
            std::process::exit(2);
        }
        Err(CliError::Failed(msg)) => {
            eprintln!("{msg}");
            std::process::exit(1);
        }
        Err(CliError::ClosedPipe) => {}
    }
}
