//! The `texl` command line: argument parsing, files, progress and exit codes.
//! No rendering or compiling logic lives here; each subcommand is a thin
//! module under `src/cli/` that calls the library.

mod cli;

use clap::Parser;

fn main() -> std::process::ExitCode {
    cli::pipes::end_quietly_when_stdout_closes();
    let args = cli::Cli::parse();
    // Pending output temporaries are deleted on Ctrl-C / SIGTERM.
    if let Err(error) = texl::files::remove_temporaries_on_interrupt() {
        eprintln!(
            "warning: cannot watch for interrupts ({error}); an interrupted write may leave its temporary file"
        );
    }
    cli::run(args)
}
