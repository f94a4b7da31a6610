//! Runtime errors as the user meets them on the command line: `texl eval`
//! shows the error at `file:line:col` with the source line, in the file the
//! failing code was written in (an imported function's own file);
//! `texl render` says how many samples hit one and shows the first; and
//! `texl eval --trace` prints the VM's instructions.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A loop whose bound is over the trip limit (2^20) for every sample, so it
/// fails at run time without running any iteration.
const LOCAL_LOOP: &str = "\
texture t(n: float = 2000000.0) -> float {
    let mut s = 0.0;
    for i in 0..int(n + P.x) { s = s + 1.0; }
    s
}
";

/// The same loop in a function of an imported file.
const LIBRARY: &str = "\
// A helper whose loop bound comes from its argument.
fn count(n: float) -> float {
    let mut s = 0.0;
    for i in 0..int(n) { s = s + 1.0; }
    s
}
";

const IMPORTING: &str = "\
import \"library.texl\";

texture t(n: float = 2000000.0) -> float {
    count(n + P.x)
}
";

/// A texture a render can show, over the trip limit at every sample.
const COLOUR_LOOP: &str = "\
texture t() -> color {
    let mut s = 0.0;
    for i in 0..int(2000000.0 + P.x) { s = s + 1.0; }
    rgb(s, s, s)
}
";

fn scratch_dir(test: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("texl-runtime-error-{test}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn texl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_texl"))
        .args(args)
        .output()
        .unwrap()
}

fn path(path: &Path) -> &str {
    path.to_str().unwrap()
}

#[test]
fn eval_shows_a_runtime_error_at_its_line() {
    let dir = scratch_dir("eval");
    let script = dir.join("loop.texl");
    std::fs::write(&script, LOCAL_LOOP).unwrap();
    let output = texl(&["eval", path(&script), "--at", "0,0,0"]);
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("more than the maximum of 1048576"),
        "{stderr}"
    );
    assert!(
        stderr.contains(&format!("{}:3:5", path(&script))),
        "{stderr}"
    );
    assert!(stderr.contains("for i in 0..int(n + P.x)"), "{stderr}");
    assert!(!stderr.contains("bytes"), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_runtime_error_in_an_imported_function_points_at_its_file() {
    let dir = scratch_dir("import");
    std::fs::write(dir.join("library.texl"), LIBRARY).unwrap();
    let script = dir.join("main.texl");
    std::fs::write(&script, IMPORTING).unwrap();
    let output = texl(&["eval", path(&script), "--at", "0,0,0"]);
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    let library = path(&dir.join("library.texl")).to_string();
    assert!(stderr.contains(&format!("{library}:4:5")), "{stderr}");
    assert!(stderr.contains("for i in 0..int(n)"), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn eval_trace_prints_the_instructions_it_runs() {
    let dir = scratch_dir("trace");
    let script = dir.join("trace.texl");
    std::fs::write(&script, "texture t() -> float { P.x * 2.0 + P.y }\n").unwrap();
    let output = texl(&["eval", path(&script), "--at", "1,2,3", "--trace"]);
    assert!(output.status.success(), "{output:?}");
    assert_eq!(String::from_utf8_lossy(&output.stdout), "value = 4\n");
    let stderr = String::from_utf8_lossy(&output.stderr);
    let trace: Vec<&str> = stderr.lines().filter(|l| l.starts_with("trace")).collect();
    assert!(trace.len() >= 2, "{stderr}");
    assert!(trace.iter().any(|l| l.contains("mulf")), "{stderr}");

    // Without --trace the VM is silent.
    let quiet = texl(&["eval", path(&script), "--at", "1,2,3"]);
    assert!(quiet.stderr.is_empty(), "{quiet:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn render_reports_how_many_samples_hit_a_runtime_error_and_the_first() {
    let dir = scratch_dir("render");
    let script = dir.join("colour.texl");
    std::fs::write(&script, COLOUR_LOOP).unwrap();
    let image = dir.join("out.png");
    let output = texl(&[
        "render",
        path(&script),
        "--size",
        "8x8",
        "--spp",
        "1",
        "-o",
        path(&image),
    ]);
    // Reported, not fatal: the exit code and the image are as before.
    assert!(output.status.success(), "{output:?}");
    let stderr = String::from_utf8_lossy(&output.stderr);
    let warning = stderr
        .lines()
        .find(|l| l.contains("hit a runtime error"))
        .unwrap_or_else(|| panic!("{stderr}"));
    assert!(warning.starts_with("warning: "), "{stderr}");
    assert!(warning.ends_with("samples hit a runtime error; the first:"));
    let samples: u64 = warning["warning: ".len()..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(samples > 0, "{stderr}");
    assert_eq!(stderr.matches("hit a runtime error").count(), 1, "{stderr}");
    assert!(
        stderr.contains(&format!("{}:3:5", path(&script))),
        "{stderr}"
    );
    assert!(
        stderr.contains("for i in 0..int(2000000.0 + P.x)"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
