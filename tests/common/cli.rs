//! Running the `texl` binary from a test: its output, its stderr as text,
//! a scratch directory per test, and paths as arguments.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// `texl ARGS…` run to completion.
pub fn texl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_texl"))
        .args(args)
        .output()
        .unwrap()
}

pub fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// A path as a command-line argument.
pub fn path(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// A fresh directory under the system's temporary one, named after the
/// test binary's `suite`, the `test` and this process.
pub fn scratch_dir(suite: &str, test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("texl-{suite}-{test}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
