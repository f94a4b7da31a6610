//! The VM agrees with the reference evaluator on every example script and
//! on annotated programs: bit for bit in f64 (footprint 0, where the two
//! band-limit identically), over random points including huge ones; and a
//! loop over the trip limit is a runtime error carrying the loop's span in
//! both.
//!
//! The documented results of degenerate operations (division by zero,
//! wrapping, out-of-domain maths, normalize of zero, spline clamping) are
//! annotated programs under `tests/lang/run/`, which the runner evaluates
//! through the same harness, as is the loop error at line precision.

use proptest::prelude::*;
use texl::check::MemoryLoader;
use texl::eval::Sample;
use texl::eval::agree::compare_with_vm;
use texl::vm::compile_source;

/// Evaluate `source` at the points (x, y, z, time) through both, returning
/// the mismatches. Neither may report a runtime error.
fn compare(name: &str, source: &str, points: &[[f64; 4]]) -> Vec<String> {
    let compiled = compile_source(name, source, &MemoryLoader::default(), None)
        .unwrap_or_else(|e| panic!("{name} does not compile: {e}"));
    let samples: Vec<Sample<f64>> = points
        .iter()
        .map(|p| Sample {
            p: [p[0], p[1], p[2]],
            time: p[3],
            ..Sample::default()
        })
        .collect();
    let comparison = compare_with_vm::<16>(&compiled, &samples).unwrap();
    if let Err(error) = &comparison.vm {
        panic!("{name}: the VM failed: {error}");
    }
    for (expected, p) in comparison.evaluator.iter().zip(points) {
        if let Err(error) = expected {
            panic!("{name} at {p:?}: the evaluator failed: {error:?}");
        }
    }
    comparison
        .mismatches()
        .iter()
        .map(|m| {
            format!(
                "{name} at {:?} lane {}: vm {} evaluator {}",
                points[m.sample], m.lane, m.vm, m.evaluator
            )
        })
        .collect()
}

#[test]
fn every_example_agrees() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut checked = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("texl") {
            continue;
        }
        let source = std::fs::read_to_string(&path).unwrap();
        let points: Vec<[f64; 4]> = (0..100)
            .map(|i| {
                let f = i as f64;
                [
                    f * 0.173 - 8.0,
                    (f * 0.731).sin() * 5.0,
                    f * -0.05 + 1e6 * (i % 7 == 0) as i32 as f64,
                    f * 0.01,
                ]
            })
            .collect();
        let mismatches = compare(&path.display().to_string(), &source, &points);
        assert!(
            mismatches.is_empty(),
            "{}",
            mismatches[..mismatches.len().min(5)].join("\n")
        );
        checked += 1;
    }
    assert!(checked >= 3, "only {checked} examples found");
}

const PROGRAMS: &[&str] = &[
    // Early return inside a loop, divergent per lane.
    "fn f(x: float) -> float { for i in 0..8 { if i > x { return i * 0.5; } } -1.0 }
     texture t() -> float { f(P.x) + f(P.y) }",
    // Mutable accumulation with a data-dependent trip count.
    "texture t() -> float { let mut s = 0.0; let n = int(abs(P.x)) % 20; for i in 0..n { s = s + noise(P * i); } s }",
    // Integer wrapping, division by zero, normalize of zero.
    "texture t() -> color { let big = 2147483647 + int(P.x); let q = 7 / (int(P.y) - int(P.y));
       let v = normalize(P - P); rgb(big, q, v.x + 1.0 / (P.z - P.z)) }",
    // The small builtins, unsigned and 1-D noise, and the filtered patterns
    // (at footprint 0, their unfiltered selves).
    "texture t() -> { a: float, b: float, c: vec3, d: color, e: int, f: float } {
       { a: fmod(P.x, P.y), b: log2(abs(P.z) + 0.5), c: fmod(P, vec3(1.5, -2.0, 0.7)),
         d: rgb(unoise(P) + noise(P.x) + unoise(P.xy) + unoise(P, P.y) + unoise(P.z)),
         e: clamp(int(P.x), -3, int(P.y)) + max(int(P.z), 2) + abs(int(P.y)),
         f: aastep(0.0, P.x) + checker(P, 0.5) + stripes(P.y, 0.3) + pulse(-1.0, 1.0, P.z)
            + filterwidth(P) + filterwidth(P.x * P.y) + vec3(P.z).y } }",
    // Constant tables read at computed (clamped, huge, NaN-derived)
    // indices, a record helper taken apart, and a mode compared.
    "const PERM: [int; 5] = [3, 7, 1, 2, 0];
     const PALETTE: [color; 3] = [rgb(1.0, 0.5, 0.0), rgb(0.0, 1.0, 0.0), #0000ff];
     fn parts(x: float) -> { whole: int, part: float } { { part: fract(x), whole: int(floor(x)) } }
     texture t(profile: mode(a, b) = b) -> color {
       let { whole, part } = parts(P.x);
       let local = [vec2(0.5, 1.0), vec2(-2.0, 3.0)];
       let c = PALETTE[PERM[whole & 7] - 1] * part + local[int(P.y)].y;
       if profile == a { c } else { c + PERM[whole] } }",
    // Nested ifs with vector results.
    "texture t() -> vec3 { if P.x > 0.0 { if P.y > 0.0 { P * 2.0 } else { -P } } else { cross(P, vec3(1.0, 2.0, 3.0)) } }",
];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]
    #[test]
    fn annotated_programs_agree(points in proptest::collection::vec(
        (prop_oneof![4 => -30.0f64..30.0, 1 => Just(1e12), 1 => Just(-0.0)], -30.0f64..30.0, -30.0f64..30.0, 0.0f64..10.0), 1..50)) {
        let points: Vec<[f64; 4]> = points.into_iter().map(|(x, y, z, t)| [x, y, z, t]).collect();
        for (index, source) in PROGRAMS.iter().enumerate() {
            let mismatches = compare(&format!("program{index}.texl"), source, &points);
            prop_assert!(mismatches.is_empty(), "{}", mismatches[..mismatches.len().min(5)].join("\n"));
        }
    }
}

/// What cannot be an annotation in `tests/lang/run/`: the error's exact
/// byte offset (the `for` keyword, not just its line), and a batch of
/// several samples of which one is over the limit.
#[test]
fn loops_over_the_trip_limit_are_errors_with_the_loop_span() {
    let source = "texture t() -> float {\n    let mut s = 0.0;\n    for i in 0..int(P.x) { s = s + 1.0; }\n    s\n}\n";
    let compiled = compile_source("loop.texl", source, &MemoryLoader::default(), None).unwrap();
    let at_x = |xs: [f64; 2]| {
        xs.map(|x| Sample {
            p: [x, 0.0, 0.0],
            ..Sample::default()
        })
    };
    let loop_start = source.find("for").unwrap();
    let over = compare_with_vm::<8>(&compiled, &at_x([5.0, 1e9])).unwrap();
    let error = over.vm.unwrap_err();
    assert_eq!(error.span.start as usize, loop_start, "{error}");
    assert!(error.message.contains("more than the maximum"), "{error}");
    // The evaluator reports the same span.
    let error = over.evaluator[1].clone().unwrap_err();
    assert_eq!(error.span.start as usize, loop_start);
    // Below the limit the same loop runs.
    let below = compare_with_vm::<8>(&compiled, &at_x([5.0, 6.0])).unwrap();
    assert!(below.mismatches().is_empty(), "{:?}", below.mismatches());
    assert_eq!(below.vm.unwrap(), [[5.0], [6.0]]);
}
