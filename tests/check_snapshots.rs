//! Diagnostics snapshot-tested as rendered text (colour off): each
//! `tests/snapshots/diagnostics/NAME.texl` has its rendering in `NAME.txt`.
//! Run with `TEXL_UPDATE_SNAPSHOTS=1` to rewrite the `.txt` files, then review
//! the change as a git diff.

use std::path::Path;
use texl::check::{MemoryLoader, check_source};

#[test]
fn diagnostics_render_as_in_the_snapshots() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots/diagnostics");
    let update = std::env::var_os("TEXL_UPDATE_SNAPSHOTS").is_some();
    let mut inputs: Vec<_> = std::fs::read_dir(&dir)
        .expect("snapshot directory")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "texl"))
        .collect();
    inputs.sort();
    assert!(
        inputs.len() >= 5,
        "expected snapshot inputs in {}",
        dir.display()
    );
    let mut mismatches = Vec::new();
    for input in inputs {
        let source = std::fs::read_to_string(&input).expect("UTF-8 input");
        // A stable short name, independent of where the repository lives.
        let name = input
            .file_name()
            .expect("file name")
            .to_string_lossy()
            .into_owned();
        let rendered = match check_source(&name, &source, &MemoryLoader::new()) {
            Ok(_) => "(no diagnostics)\n".to_string(),
            Err(diagnostics) => diagnostics.render(false),
        };
        let snapshot = input.with_extension("txt");
        if update {
            std::fs::write(&snapshot, &rendered).expect("write snapshot");
            continue;
        }
        let expected = std::fs::read_to_string(&snapshot).unwrap_or_default();
        if expected != rendered {
            mismatches.push(format!(
                "{}:\n--- expected\n{expected}\n--- actual\n{rendered}",
                snapshot.display()
            ));
        }
    }
    assert!(
        mismatches.is_empty(),
        "snapshots differ (rerun with TEXL_UPDATE_SNAPSHOTS=1 and review the diff):\n{}",
        mismatches.join("\n")
    );
}

#[test]
fn colour_is_only_on_request() {
    let diagnostics = check_source("x.texl", "texture t() -> float { P }", &MemoryLoader::new())
        .expect_err("a type error");
    assert!(!diagnostics.render(false).contains('\u{1b}'));
    assert!(diagnostics.render(true).contains('\u{1b}'));
}
