//! The `texl` command line: argument parsing, files, progress and exit codes.
//! No rendering or compiling logic lives here; each subcommand is a thin
//! module under `src/cli/` that calls the library.

mod cli;

use clap::Parser;

fn main() -> std::process::ExitCode {
    let args = cli::Cli::parse();
    cli::run(args)
}
