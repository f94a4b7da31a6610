//! `texl check FILE.texl`: diagnostics only.
//!
//! Exit 0 and nothing on stdout for a good script (its warnings, if any, on
//! stderr); exit 1 with diagnostics on stderr for a bad one; exit 2 for a usage or I/O error (missing file, not
//! UTF-8, a directory).

use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use texl::check::{FileSystemLoader, check_source, lint};
use texl::files::{InputKind, read_text_bounded};

#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    /// The texture script to check.
    pub file: PathBuf,
}

pub fn run(args: CheckArgs) -> ExitCode {
    let name = args.file.to_string_lossy().into_owned();
    let source = match read_text_bounded(&args.file, InputKind::Script) {
        Ok(source) => source,
        Err(error) => {
            eprintln!("error: cannot read {error}");
            return ExitCode::from(2);
        }
    };
    match check_source(&name, &source, &FileSystemLoader) {
        Ok(program) => {
            let warnings = lint::warnings(&program);
            if !warnings.is_empty() {
                let colour = std::io::stderr().is_terminal();
                let _ = std::io::stderr().write_all(warnings.render(colour).as_bytes());
            }
            ExitCode::SUCCESS
        }
        Err(diagnostics) => {
            let colour = std::io::stderr().is_terminal();
            let mut stderr = std::io::stderr().lock();
            let _ = stderr.write_all(diagnostics.render(colour).as_bytes());
            let count = diagnostics.len();
            let _ = writeln!(
                stderr,
                "error: {name}: {count} error{}",
                if count == 1 { "" } else { "s" }
            );
            ExitCode::from(1)
        }
    }
}
