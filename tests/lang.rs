//! The annotated-program runner: every `tests/lang/**/*.texl` is checked,
//! and its own comments say what must happen.
//!
//! - `// expect: ok` — the program checks without diagnostics.
//! - `// expect error: <fragment>` — a diagnostic must start on this line,
//!   and its message, label or hint must contain the fragment. Every
//!   diagnostic must be expected by such a line: no unexpected errors.
//!
//! A file must have at least one annotation. Imports resolve relative to the
//! file through the real file system.

use std::path::{Path, PathBuf};
use texl::check::{FileSystemLoader, check_source};
use texl::syntax::diagnostic::line_col;

struct Expectation {
    line: usize,
    fragment: String,
}

fn texl_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()))
        .map(|entry| entry.expect("directory entry").path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            texl_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "texl") {
            out.push(path);
        }
    }
}

/// Returns a description of every way the file failed its annotations.
fn run_file(path: &Path) -> Vec<String> {
    let source = std::fs::read_to_string(path).expect("test programs are UTF-8");
    let mut expect_ok = false;
    let mut expectations = Vec::new();
    for (index, line) in source.lines().enumerate() {
        if line.contains("// expect: ok") {
            expect_ok = true;
        }
        if let Some(position) = line.find("// expect error:") {
            let fragment = line[position + "// expect error:".len()..].trim();
            expectations.push(Expectation {
                line: index + 1,
                fragment: fragment.to_string(),
            });
        }
    }
    let name = path.to_string_lossy().into_owned();
    let mut failures = Vec::new();
    if !expect_ok && expectations.is_empty() {
        failures.push(format!(
            "{name}: no `// expect: ok` or `// expect error:` annotation"
        ));
        return failures;
    }
    let result = check_source(&name, &source, &FileSystemLoader);
    match result {
        Ok(_) if expectations.is_empty() => {}
        Ok(_) => {
            for e in &expectations {
                failures.push(format!(
                    "{name}:{}: expected an error containing {:?}, but the program checked",
                    e.line, e.fragment
                ));
            }
        }
        Err(diagnostics) => {
            let rendered = diagnostics.render(false);
            let mut matched = vec![false; expectations.len()];
            for diagnostic in &diagnostics.items {
                let file = &diagnostics.files[diagnostic.file.0 as usize];
                let (line, _) = line_col(&file.text, diagnostic.span.start);
                let texts = [
                    Some(diagnostic.message.as_str()),
                    diagnostic.label.as_deref(),
                    diagnostic.hint.as_deref(),
                ];
                let in_this_file = file.name == name;
                let found = expectations.iter().enumerate().find(|(_, e)| {
                    in_this_file
                        && e.line == line
                        && texts.iter().flatten().any(|t| t.contains(&e.fragment))
                });
                match found {
                    Some((index, _)) => matched[index] = true,
                    None => failures.push(format!(
                        "{name}: unexpected diagnostic at {}:{line}: {}",
                        file.name, diagnostic.message
                    )),
                }
            }
            for (e, ok) in expectations.iter().zip(&matched) {
                if !ok {
                    failures.push(format!(
                        "{name}:{}: expected an error containing {:?}; got:\n{rendered}",
                        e.line, e.fragment
                    ));
                }
            }
        }
    }
    failures
}

#[test]
fn annotated_programs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/lang");
    let mut files = Vec::new();
    texl_files(&root, &mut files);
    assert!(
        files.len() >= 20,
        "expected the test programs under {}",
        root.display()
    );
    let failures: Vec<String> = files.iter().flat_map(|f| run_file(f)).collect();
    assert!(
        failures.is_empty(),
        "{} of {} programs failed:\n{}",
        failures.len(),
        files.len(),
        failures.join("\n")
    );
}

#[test]
fn the_runner_notices_a_wrong_expectation() {
    // The runner itself must be able to fail: a fragment that does not
    // match, and an error with no expectation, are both reported.
    let dir = std::env::temp_dir().join(format!("texl-lang-runner-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let wrong = dir.join("wrong.texl");
    std::fs::write(
        &wrong,
        "texture t() -> float {\n    nosuch // expect error: a message that never appears\n}\n",
    )
    .expect("write");
    let failures = run_file(&wrong);
    assert_eq!(failures.len(), 2, "{failures:?}");
    let unannotated = dir.join("unannotated.texl");
    std::fs::write(&unannotated, "texture t() -> float { 1.0 }\n").expect("write");
    assert_eq!(run_file(&unannotated).len(), 1);
    let _ = std::fs::remove_dir_all(&dir);
}
