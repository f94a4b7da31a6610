//! The annotated-program runner: every `tests/lang/**/*.texl` is checked,
//! and its own comments say what must happen.
//!
//! - `// expect: ok` — the program checks without diagnostics.
//! - `// expect error: <fragment>` — a diagnostic must start on this line,
//!   and its message, label or hint must contain the fragment. Every
//!   diagnostic must be expected by such a line: no unexpected errors.
//! - `// expect warning: <fragment>` — the program checks, and a warning
//!   (`texl::check::lint`) must start on this line, its message, label or
//!   hint containing the fragment. Every warning must be expected by such
//!   a line, in every program that checks.
//! - `// expect: <value> at P=(x, y, z)` (optionally followed by
//!   `, time=t`) — the program checks, and its last texture, evaluated at
//!   that sample (every other global zero) with its parameter defaults,
//!   gives `<value>`. It is evaluated by the VM in f64 and by the reference
//!   evaluator, which must agree bit for bit (`texl::eval::agree`).
//!   `<value>` is one number for a one-lane output, or a parenthesised list
//!   of every output lane in order (`(r, g, b)` for a colour, a record's
//!   fields concatenated in declaration order). Numbers are written as
//!   Rust reads an `f64` (`0.25`, `-2147483648`, `1e9`, `nan`, `inf`,
//!   `-inf`).
//!
//!   **Tolerance:** none by default: each lane must equal (`==`) the `f64`
//!   nearest the written number, so `-0` matches `0` and `nan` matches any
//!   NaN. A result that is not an exact decimal is written with an absolute
//!   tolerance for every lane, `<value> ± <tolerance>` (or `+-`).
//! - `// expect runtime error: <fragment>` (optionally followed by
//!   `at P=(x, y, z)` and `, time=t`; P is 0 otherwise) — evaluating at
//!   that sample stops with a runtime error whose message contains the
//!   fragment and whose span starts on this line, in the VM and in the
//!   evaluator alike.
//!
//! Every program that checks, whatever its annotations, also runs each of
//! its textures through the VM and the reference evaluator at
//! [`AGREEMENT_POINTS`]: in f64 they must agree bit for bit, in f32 within
//! [`F32_AGREEMENT`] (a folded constant is the f64 result rounded once), and
//! a runtime error on one side must be one on the other, with the same
//! message and span.
//!
//! A file must have at least one annotation. Imports resolve relative to the
//! file through the real file system.

use std::path::{Path, PathBuf};
use texl::check::{FileSystemLoader, check_source};
use texl::eval::Sample;
use texl::eval::agree::{Comparison, compare_with_vm, compare_with_vm_in};
use texl::syntax::diagnostic::line_col;
use texl::vm::compile_source;

/// An expected diagnostic or runtime error: a fragment of its message on a line.
struct Expectation {
    line: usize,
    fragment: String,
}

/// An `// expect: <value> at P=…` line.
struct ValueExpectation {
    line: usize,
    lanes: Vec<f64>,
    tolerance: f64,
    sample: Sample<f64>,
}

/// An `// expect runtime error:` line.
struct RuntimeErrorExpectation {
    expected: Expectation,
    sample: Sample<f64>,
}

/// Every annotation of one file.
#[derive(Default)]
struct Annotations {
    ok: bool,
    errors: Vec<Expectation>,
    warnings: Vec<Expectation>,
    values: Vec<ValueExpectation>,
    runtime_errors: Vec<RuntimeErrorExpectation>,
}

impl Annotations {
    fn is_empty(&self) -> bool {
        !self.ok
            && self.errors.is_empty()
            && self.warnings.is_empty()
            && self.values.is_empty()
            && self.runtime_errors.is_empty()
    }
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

/// `1.5` or `(0, -1e9, nan)`.
fn parse_numbers(text: &str) -> Result<Vec<f64>, String> {
    let text = text.trim();
    let list = match text.strip_prefix('(') {
        Some(rest) => rest
            .strip_suffix(')')
            .ok_or_else(|| format!("unclosed list {text:?}"))?,
        None => text,
    };
    list.split(',')
        .map(|number| {
            number
                .trim()
                .parse::<f64>()
                .map_err(|_| format!("{:?} is not a number", number.trim()))
        })
        .collect()
}

/// `P=(x, y, z)`, optionally followed by `, time=t` or ` time=t`.
fn parse_sample(text: &str) -> Result<Sample<f64>, String> {
    let point = text
        .trim()
        .strip_prefix("P=")
        .ok_or_else(|| format!("expected `P=(x, y, z)`, found {text:?}"))?;
    let close = point
        .find(')')
        .ok_or_else(|| format!("unclosed point {point:?}"))?;
    let p: [f64; 3] = parse_numbers(&point[..=close])?
        .try_into()
        .map_err(|_| format!("P needs three coordinates: {point:?}"))?;
    let rest = point[close + 1..].trim_start_matches([',', ' ']);
    let time = match rest.strip_prefix("time=") {
        Some(time) => parse_numbers(time)?[0],
        None if rest.trim().is_empty() => 0.0,
        None => return Err(format!("unexpected {rest:?} after the point")),
    };
    Ok(Sample {
        p,
        time,
        ..Sample::default()
    })
}

/// The text after `// expect:` when it is not `ok`: `<value> [± tol] at P=…`.
fn parse_value(line: usize, text: &str) -> Result<ValueExpectation, String> {
    let (value, sample) = text
        .rsplit_once(" at ")
        .ok_or_else(|| format!("expected `<value> at P=(x, y, z)`, found {text:?}"))?;
    let (value, tolerance) = match value.split_once('±').or_else(|| value.split_once("+-")) {
        Some((value, tolerance)) => (value, parse_numbers(tolerance)?[0]),
        None => (value, 0.0),
    };
    Ok(ValueExpectation {
        line,
        lanes: parse_numbers(value)?,
        tolerance,
        sample: parse_sample(sample)?,
    })
}

/// The text after `// expect runtime error:`: `<fragment> [at P=…]`.
fn parse_runtime_error(line: usize, text: &str) -> Result<RuntimeErrorExpectation, String> {
    let (fragment, sample) = match text.rsplit_once(" at P=") {
        Some((fragment, point)) => (fragment, parse_sample(&format!("P={point}"))?),
        None => (text, Sample::default()),
    };
    Ok(RuntimeErrorExpectation {
        expected: Expectation {
            line,
            fragment: fragment.trim().to_string(),
        },
        sample,
    })
}

/// Reads the annotations; a line that cannot be parsed is a failure.
fn annotations(name: &str, source: &str, failures: &mut Vec<String>) -> Annotations {
    const VALUE: &str = "// expect:";
    const ERROR: &str = "// expect error:";
    const RUNTIME_ERROR: &str = "// expect runtime error:";
    const WARNING: &str = "// expect warning:";
    let mut found = Annotations::default();
    for (index, text) in source.lines().enumerate() {
        let line = index + 1;
        let mut parsed = Ok(());
        if let Some(position) = text.find(VALUE) {
            let value = text[position + VALUE.len()..].trim();
            if value == "ok" {
                found.ok = true;
            } else {
                parsed = parse_value(line, value).map(|value| found.values.push(value));
            }
        }
        if let Some(position) = text.find(ERROR) {
            found.errors.push(Expectation {
                line,
                fragment: text[position + ERROR.len()..].trim().to_string(),
            });
        }
        if let Some(position) = text.find(WARNING) {
            found.warnings.push(Expectation {
                line,
                fragment: text[position + WARNING.len()..].trim().to_string(),
            });
        }
        if let Some(position) = text.find(RUNTIME_ERROR) {
            parsed = parse_runtime_error(line, text[position + RUNTIME_ERROR.len()..].trim())
                .map(|expected| found.runtime_errors.push(expected));
        }
        if let Err(error) = parsed {
            failures.push(format!("{name}:{line}: bad annotation: {error}"));
        }
    }
    found
}

/// Returns a description of every way the file failed its annotations.
fn run_file(path: &Path) -> Vec<String> {
    let source = std::fs::read_to_string(path).expect("test programs are UTF-8");
    let name = path.to_string_lossy().into_owned();
    let mut failures = Vec::new();
    let annotations = annotations(&name, &source, &mut failures);
    if annotations.is_empty() {
        failures.push(format!(
            "{name}: no `// expect: ok`, `// expect error:`, `// expect: <value>` or \
             `// expect runtime error:` annotation"
        ));
        return failures;
    }
    let expectations = &annotations.errors;
    let result = check_source(&name, &source, &FileSystemLoader);
    match result {
        Ok(program) if expectations.is_empty() => {
            let warnings = texl::check::lint::warnings(&program);
            failures.extend(unmatched_diagnostics(
                &name,
                &warnings,
                &annotations.warnings,
                "warning",
            ));
            for &texture in &program.textures {
                let texture = &program.function(texture).name;
                failures.extend(run_agreement(&name, &source, texture));
            }
            if !annotations.values.is_empty() || !annotations.runtime_errors.is_empty() {
                failures.extend(run_evaluations(&name, &source, &annotations));
            }
        }
        Ok(_) => {
            for e in expectations {
                failures.push(format!(
                    "{name}:{}: expected an error containing {:?}, but the program checked",
                    e.line, e.fragment
                ));
            }
        }
        Err(diagnostics) => {
            failures.extend(unmatched_diagnostics(
                &name,
                &diagnostics,
                expectations,
                "error",
            ));
        }
    }
    failures
}

/// Every diagnostic not expected by an `expectations` line, and every
/// expectation no diagnostic met (`kind`: "error" or "warning").
fn unmatched_diagnostics(
    name: &str,
    diagnostics: &texl::check::Diagnostics,
    expectations: &[Expectation],
    kind: &str,
) -> Vec<String> {
    let mut failures = Vec::new();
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
                "{name}: unexpected {kind} at {}:{line}: {}",
                file.name, diagnostic.message
            )),
        }
    }
    for (e, ok) in expectations.iter().zip(&matched) {
        if !ok {
            failures.push(format!(
                "{name}:{}: expected {kind} containing {:?}; got:\n{rendered}",
                e.line, e.fragment
            ));
        }
    }
    failures
}

/// The points every program that checks is evaluated at: (x, y, z, time),
/// both signs, both sides of the unit cube's faces, a large coordinate and
/// the origin.
const AGREEMENT_POINTS: [[f64; 4]; 6] = [
    [0.0, 0.0, 0.0, 0.0],
    [0.25, -1.5, 3.0, 0.5],
    [0.2, 0.2, 0.2, 1.0],
    [-3.7, 2.1, -0.5, 2.25],
    [10.5, -0.3, 7.25, -1.0],
    [1234.5, 0.75, -98.0, 0.125],
];

/// In f32 the VM and the evaluator must agree within this fraction of the
/// larger magnitude (at least 1): the VM runs constants folded in f64 and
/// rounded once, the evaluator computes them in f32.
const F32_AGREEMENT: f64 = 1e-4;

/// `texture` of a file that checked, through the VM and the evaluator at
/// [`AGREEMENT_POINTS`], in f64 and f32.
fn run_agreement(name: &str, source: &str, texture: &str) -> Vec<String> {
    let compiled = match compile_source(name, source, &FileSystemLoader, Some(texture)) {
        Ok(compiled) => compiled,
        Err(error) => {
            return vec![format!(
                "{name}: texture `{texture}` does not compile: {error}"
            )];
        }
    };
    let mut failures = Vec::new();
    for point in AGREEMENT_POINTS {
        let sample = [Sample {
            p: [point[0], point[1], point[2]],
            time: point[3],
            ..Sample::default()
        }];
        let at = format!(
            "{name}: texture `{texture}` at P={:?}, time={}",
            sample[0].p, point[3]
        );
        let specialise = |result: Result<Comparison, _>| {
            result.unwrap_or_else(|error| panic!("{at}: the defaults do not specialise: {error}"))
        };
        let wide = specialise(compare_with_vm::<8>(&compiled, &sample));
        let narrow = specialise(compare_with_vm_in::<f32, 8>(&compiled, &sample));
        for (precision, comparison, tolerance) in
            [("f64", &wide, 0.0), ("f32", &narrow, F32_AGREEMENT)]
        {
            if let Some(failure) = disagreement(comparison, tolerance) {
                failures.push(format!("{at} in {precision}: {failure}"));
            }
        }
    }
    failures
}

/// How the one-sample `comparison` shows the VM and the evaluator
/// disagreeing, if it does: a lane further apart than `tolerance` times the
/// larger magnitude (0: bit for bit), or a runtime error on one side only
/// or with another message or span.
fn disagreement(comparison: &Comparison, tolerance: f64) -> Option<String> {
    match (&comparison.vm, &comparison.evaluator[0]) {
        (Ok(vm), Ok(evaluator)) => {
            let vm = &vm[0];
            let close = |(&a, &b): (&f64, &f64)| {
                texl::eval::agree::same_result(a, b)
                    || (a - b).abs() <= tolerance * a.abs().max(b.abs()).max(1.0)
            };
            (vm.len() != evaluator.len() || !vm.iter().zip(evaluator).all(close))
                .then(|| format!("vm {vm:?}, evaluator {evaluator:?}"))
        }
        (Err(vm), Err(evaluator)) => (vm.message != evaluator.message || vm.span != evaluator.span)
            .then(|| format!("different runtime errors: vm {vm:?}, evaluator {evaluator:?}")),
        (vm, evaluator) => Some(format!(
            "a runtime error on one side only: vm {:?}, evaluator {:?}",
            vm.as_ref().err(),
            evaluator.as_ref().err()
        )),
    }
}

/// The value and runtime-error expectations of a file that checked.
fn run_evaluations(name: &str, source: &str, annotations: &Annotations) -> Vec<String> {
    let compiled = match compile_source(name, source, &FileSystemLoader, None) {
        Ok(compiled) => compiled,
        Err(error) => return vec![format!("{name}: does not compile: {error}")],
    };
    let compare = |sample: Sample<f64>| {
        compare_with_vm::<8>(&compiled, &[sample])
            .unwrap_or_else(|error| panic!("{name}: the defaults do not specialise: {error}"))
    };
    let mut failures = Vec::new();
    for expected in &annotations.values {
        let at = format!("{name}:{} at {:?}", expected.line, expected.sample.p);
        let comparison = compare(expected.sample);
        let (vm, evaluator) = match (&comparison.vm, &comparison.evaluator[0]) {
            (Ok(vm), Ok(evaluator)) => (&vm[0], evaluator),
            (vm, evaluator) => {
                failures.push(format!(
                    "{at}: a runtime error: vm {:?}, evaluator {:?}",
                    vm.as_ref().err(),
                    evaluator.as_ref().err()
                ));
                continue;
            }
        };
        if let Some(mismatch) = comparison.mismatches().first() {
            failures.push(format!(
                "{at}: the VM and the evaluator disagree: {mismatch} (evaluator {evaluator:?})"
            ));
        }
        let lane_matches = |(&got, &want): (&f64, &f64)| {
            if want.is_nan() {
                got.is_nan()
            } else {
                got == want || (got - want).abs() <= expected.tolerance
            }
        };
        if vm.len() != expected.lanes.len() || !vm.iter().zip(&expected.lanes).all(lane_matches) {
            failures.push(format!(
                "{at}: expected {:?} (± {}), got {vm:?}",
                expected.lanes, expected.tolerance
            ));
        }
    }
    for RuntimeErrorExpectation { expected, sample } in &annotations.runtime_errors {
        let at = format!("{name}:{} at {:?}", expected.line, sample.p);
        let comparison = compare(*sample);
        let errors = [
            (
                "the VM",
                comparison.vm.as_ref().err().map(|e| (&e.message, e.span)),
            ),
            (
                "the evaluator",
                comparison.evaluator[0]
                    .as_ref()
                    .err()
                    .map(|e| (&e.message, e.span)),
            ),
        ];
        for (who, error) in errors {
            match error {
                None => failures.push(format!(
                    "{at}: expected a runtime error containing {:?} from {who}, but it ran",
                    expected.fragment
                )),
                Some((message, span)) => {
                    let (line, _) = line_col(source, span.start as usize);
                    if line != expected.line || !message.contains(&expected.fragment) {
                        failures.push(format!(
                            "{at}: expected a runtime error containing {:?} from {who}; \
                             got {message:?} on line {line}",
                            expected.fragment
                        ));
                    }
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
    let run = files
        .iter()
        .filter(|f| f.parent().is_some_and(|dir| dir.ends_with("run")))
        .count();
    assert!(
        run >= 5,
        "expected the evaluated programs under tests/lang/run"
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
fn the_agreement_check_notices_a_disagreement() {
    use texl::eval::EvalError;
    use texl::vm::RuntimeError;
    let span = texl::ir::SourceSpan::default();
    let values = |vm: f64, evaluator: f64| Comparison {
        vm: Ok(vec![vec![1.0, vm]]),
        evaluator: vec![Ok(vec![1.0, evaluator])],
    };
    assert_eq!(disagreement(&values(0.5, 0.5), 0.0), None);
    assert_eq!(disagreement(&values(f64::NAN, -f64::NAN), 0.0), None);
    assert!(disagreement(&values(0.5, 0.5 + f64::EPSILON), 0.0).is_some());
    assert_eq!(disagreement(&values(1000.0, 1000.05), 1e-4), None);
    assert!(disagreement(&values(1000.0, 1000.2), 1e-4).is_some());
    assert!(disagreement(&values(0.0, f64::NAN), 1e-4).is_some());
    let vm_error = |message: &str| RuntimeError {
        message: message.into(),
        span,
    };
    let evaluator_error = |message: &str| EvalError {
        message: message.into(),
        span,
    };
    let errors = |vm: &str, evaluator: &str| Comparison {
        vm: Err(vm_error(vm)),
        evaluator: vec![Err(evaluator_error(evaluator))],
    };
    assert_eq!(disagreement(&errors("too many", "too many"), 0.0), None);
    assert!(disagreement(&errors("too many", "other"), 0.0).is_some());
    let one_sided = Comparison {
        vm: Err(vm_error("too many")),
        evaluator: vec![Ok(vec![1.0])],
    };
    assert!(disagreement(&one_sided, 0.0).is_some());
}

#[test]
fn the_runner_notices_a_wrong_expectation() {
    // The runner itself must be able to fail: each file below breaks its
    // annotations in one way, and the runner must report exactly that.
    let dir = std::env::temp_dir().join(format!("texl-lang-runner-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let failures_of = |file: &str, source: &str| {
        let path = dir.join(file);
        std::fs::write(&path, source).expect("write");
        run_file(&path)
    };
    // A fragment that does not match, and an error with no expectation.
    let failures = failures_of(
        "wrong.texl",
        "texture t() -> float {\n    nosuch // expect error: a message that never appears\n}\n",
    );
    assert_eq!(failures.len(), 2, "{failures:?}");
    let failures = failures_of("unannotated.texl", "texture t() -> float { 1.0 }\n");
    assert_eq!(failures.len(), 1, "{failures:?}");
    // Right values, with a tolerance and a time, pass...
    let failures = failures_of(
        "right_values.texl",
        "// expect: 0.25 at P=(4, 0, 0)\n// expect: 0.333 ± 0.001 at P=(3, 0, 0)\n\
         // expect: 0.75 at P=(1, 0, 0), time=0.25\ntexture t() -> float { 1.0 / P.x - time }\n",
    );
    assert!(failures.is_empty(), "{failures:?}");
    // ...and a wrong value, a wrong lane count, a value outside its
    // tolerance and an unreadable value fail, one failure each.
    let failures = failures_of(
        "wrong_values.texl",
        "// expect: 0.5 at P=(4, 0, 0)\n// expect: (0.25, 0.25) at P=(4, 0, 0)\n\
         // expect: 0.3 ± 0.01 at P=(3, 0, 0)\n// expect: banana at P=(4, 0, 0)\n\
         texture t() -> float { 1.0 / P.x }\n",
    );
    assert_eq!(failures.len(), 4, "{failures:?}");
    // A loop over the trip limit is reported by the VM and the evaluator on
    // its line: the right line passes; a wrong line, a wrong fragment and a
    // sample below the limit fail, once for each of the two.
    let looping = |annotation_line: usize, annotation: &str| {
        let mut lines = [
            "texture t() -> float {",
            "    let mut s = 0.0;",
            "    for i in 0..int(P.x) { s = s + 1.0; }",
            "    s",
            "}",
        ];
        let annotated = format!("{}{annotation}", lines[annotation_line - 1]);
        lines[annotation_line - 1] = &annotated;
        failures_of("looping.texl", &(lines.join("\n") + "\n"))
    };
    let limit = " // expect runtime error: more than the maximum at P=(1e9, 0, 0)";
    let wrong = " // expect runtime error: a message that never appears at P=(1e9, 0, 0)";
    let below = " // expect runtime error: more than the maximum at P=(5, 0, 0)";
    for (line, annotation, n_failures) in
        [(3, limit, 0), (2, limit, 2), (3, wrong, 2), (3, below, 2)]
    {
        let failures = looping(line, annotation);
        assert_eq!(
            failures.len(),
            n_failures,
            "line {line}{annotation}: {failures:?}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
