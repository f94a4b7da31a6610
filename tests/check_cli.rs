//! `texl check`: exit codes and streams.

use std::process::Command;

fn texl_check(path: &std::path::Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_texl"))
        .arg("check")
        .arg(path)
        .output()
        .expect("run texl")
}

fn temp_file(name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("texl-check-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(name);
    std::fs::write(&path, bytes).expect("write");
    path
}

#[test]
fn a_good_script_exits_0_and_prints_nothing() {
    let example = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/marble.texl");
    let output = texl_check(&example);
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(output.stdout.is_empty());
    assert!(output.stderr.is_empty());
}

#[test]
fn a_bad_script_exits_1_with_diagnostics_on_stderr() {
    let path = temp_file("bad.texl", b"texture t() -> float {\n    P\n}\n");
    let output = texl_check(&path);
    assert_eq!(output.status.code(), Some(1));
    assert!(output.stdout.is_empty());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("expected `float`, found `vec3`"),
        "{stderr}"
    );
    assert!(stderr.contains("bad.texl:2:5"), "{stderr}");
    // Not a terminal: no colour codes.
    assert!(!stderr.contains('\u{1b}'), "{stderr}");
}

#[test]
fn usage_and_io_errors_exit_2() {
    let missing = std::env::temp_dir().join("texl-definitely-missing.texl");
    assert_eq!(texl_check(&missing).status.code(), Some(2));
    let not_utf8 = temp_file("latin1.texl", b"texture t() -> float { 1.0 } // caf\xe9\n");
    let output = texl_check(&not_utf8);
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("not valid UTF-8"));
    let directory = std::env::temp_dir();
    assert_eq!(texl_check(&directory).status.code(), Some(2));
    let no_argument = Command::new(env!("CARGO_BIN_EXE_texl"))
        .arg("check")
        .output()
        .expect("run texl");
    assert_eq!(no_argument.status.code(), Some(2));
}

#[test]
fn arbitrary_bytes_never_crash_the_checker() {
    // Every byte value, including NUL and invalid UTF-8 sequences in UTF-8
    // context (they are rejected as I/O errors), and a valid-UTF-8 file of
    // control characters (diagnostics, exit 1).
    let all_bytes: Vec<u8> = (0u8..=255).collect();
    let output = texl_check(&temp_file("bytes.texl", &all_bytes));
    assert_eq!(output.status.code(), Some(2));
    let controls: Vec<u8> = (0u8..0x20).chain(0x7f..0x80).collect();
    let output = texl_check(&temp_file("controls.texl", &controls));
    assert_eq!(
        output.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

#[test]
fn a_script_with_warnings_exits_0_with_them_on_stderr() {
    let path = temp_file(
        "signed_noise.texl",
        b"texture t() -> float {\n    noise(P) - 0.5\n}\n",
    );
    let output = texl_check(&path);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{stderr}");
    assert!(output.stdout.is_empty());
    assert!(stderr.contains("Warning: `noise` is signed"), "{stderr}");
    assert!(stderr.contains("signed_noise.texl:2:5"), "{stderr}");
    assert!(stderr.contains("unoise(p) - 0.5"), "{stderr}");
}
