//! Every subcommand that writes to stdout ends quietly when its reader has
//! gone (`texl disasm FILE | head`): no panic and no backtrace, and either
//! success or the conventional death by SIGPIPE (status 141 in a shell).

mod common;

use std::process::{Command, Stdio};

/// The subcommands that print to stdout, each with arguments that make it
/// print.
const STDOUT_WRITERS: &[&[&str]] = &[
    &["disasm", "examples/marble.texl"],
    &["disasm", "--ir", "examples/marble.texl"],
    &["eval", "examples/marble.texl", "--at", "0.1,0.2,0.3"],
    &["noise", "--at", "0.1,0.2,0.3"],
    &["params", "examples/marble.texl"],
    &["params", "--json", "examples/marble.texl"],
    &["check", "examples/marble.texl"],
    &[
        "render",
        "examples/marble.texl",
        "--size",
        "16x16",
        "--probe",
        "8,8",
    ],
    &["preview", "--port", "0", "examples/marble.texl"],
    &["--help"],
];

/// Runs `texl args` with its stdout closed before it writes anything.
fn run_with_stdout_closed(args: &[&str]) -> std::process::Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_texl"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    child.wait_with_output().unwrap()
}

#[test]
fn a_closed_stdout_ends_every_subcommand_quietly() {
    assert!(!STDOUT_WRITERS.is_empty());
    for args in STDOUT_WRITERS {
        let output = run_with_stdout_closed(args);
        let stderr = common::cli::stderr(&output);
        assert!(
            !stderr.contains("panicked") && !stderr.contains("Broken pipe"),
            "texl {args:?} complained about the closed pipe:\n{stderr}"
        );
        #[cfg(unix)]
        {
            use std::os::unix::process::ExitStatusExt;
            let by_sigpipe = output.status.signal() == Some(libc::SIGPIPE);
            assert!(
                output.status.success() || by_sigpipe,
                "texl {args:?} ended with {:?}:\n{stderr}",
                output.status
            );
        }
    }
}
