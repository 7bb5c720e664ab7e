//! `mrr`: the command line of the modular and reconfigurable robot toolkit.
//!
//! The binary owns arguments, files, output formats and exit codes; every
//! computation and every rule lives in the library crates. `cli.rs` is the
//! top-level command enum, `cmd/` holds one file per subcommand (its own
//! arguments and `run`), `args.rs` the options every command shares,
//! `output/` the shared rendering and the folders commands write,
//! `input.rs` the shared input helpers, and `failure.rs` the one place
//! where an error gets its exit code (docs/cli.md, "Exit codes"). The
//! imports point one way: main, cli, cmd, then input, output, args and
//! failure.

mod args;
mod cli;
mod cmd;
mod failure;
mod input;
mod output;

use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = cli::parse();
    match cli.run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            let (code, err) = f.into_parts();
            eprintln!("error: {err}");
            for cause in err.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::from(code)
        }
    }
}
