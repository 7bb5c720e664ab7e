//! `mrr`: the command line of the modular and reconfigurable robot toolkit.
//!
//! The binary owns arguments, files, output formats and exit codes; every
//! computation and every rule lives in the library crates. `cli.rs` is the
//! top-level command enum, `cmd/` holds one file per subcommand (its own
//! arguments and `run`), `output/` the shared rendering, `input.rs` the
//! shared input helpers. Exit codes: 0 success, 2 bad input (the message
//! names file, line and field, or the limit of an impossible request), 1
//! internal failure, 3 a run that ended in a safety reaction (its report
//! still printed), 4 a run that could not start.

mod cli;
mod cmd;
mod input;
mod output;

use clap::Parser;
use std::process::ExitCode;

/// A failure, classified for the exit code.
#[derive(Debug)]
pub enum Failure {
    /// The user's input is wrong: exit 2.
    Input(anyhow::Error),
    /// Something failed that input cannot explain: exit 1.
    Internal(anyhow::Error),
    /// A run ended in a safety reaction; its report was printed: exit 3.
    Reaction(anyhow::Error),
    /// A run could not start (a failed boot, no drive answering): exit 4.
    NotStarted(anyhow::Error),
    /// A search found nothing (`mrr ik` with no solution); its report was
    /// printed: exit 5.
    NotFound(anyhow::Error),
}

impl<E: Into<anyhow::Error>> From<E> for Failure {
    fn from(e: E) -> Self {
        Failure::Input(e.into())
    }
}

impl Failure {
    /// An internal failure from any error.
    pub fn internal(e: impl Into<anyhow::Error>) -> Failure {
        Failure::Internal(e.into())
    }
}

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    match cli.run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            let (code, err) = match f {
                Failure::Input(e) => (2, e),
                Failure::Internal(e) => (1, e),
                Failure::Reaction(e) => (3, e),
                Failure::NotStarted(e) => (4, e),
                Failure::NotFound(e) => (5, e),
            };
            eprintln!("error: {err}");
            for cause in err.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::from(code)
        }
    }
}
