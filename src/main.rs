//! `mrr`: the command line of the modular and reconfigurable robot toolkit.
//!
//! The binary owns arguments, files, output formats and exit codes; every
//! computation lives in the library crates. Exit codes: 0 success, 2 bad
//! input (the message names file, line and field), 1 internal failure.

mod args;
mod commands;
mod demo;
mod dyncmd;
mod experiment;
mod output;
mod realtime;
mod screen;

use clap::Parser;
use std::process::ExitCode;

/// A failure, classified for the exit code.
#[derive(Debug)]
pub enum Failure {
    /// The user's input is wrong: exit 2.
    Input(anyhow::Error),
    /// Something failed that input cannot explain: exit 1.
    Internal(anyhow::Error),
}

impl<E: Into<anyhow::Error>> From<E> for Failure {
    fn from(e: E) -> Self {
        Failure::Input(e.into())
    }
}

fn main() -> ExitCode {
    let cli = args::Cli::parse();
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            let (code, err) = match f {
                Failure::Input(e) => (2, e),
                Failure::Internal(e) => (1, e),
            };
            eprintln!("error: {err}");
            for cause in err.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::from(code)
        }
    }
}
