//! The filtered patterns (`filterwidth`, `aastep`, `pulse`, `stripes`,
//! `checker`) through the VM at footprints above 0, where the reference
//! evaluator does not follow (it uses the sample's footprint unchanged).

use texl::check::MemoryLoader;
use texl::eval::Sample;
use texl::eval::agree::compare_with_vm;
use texl::vm::compile_source;

/// Every output lane of the texture in `source` at each (x, footprint),
/// with P = (x, 0.5, 0.5), through the VM in f64.
fn vm_values(source: &str, points: &[(f64, f64)]) -> Vec<Vec<f64>> {
    let compiled = compile_source("t.texl", source, &MemoryLoader::default(), None)
        .unwrap_or_else(|error| panic!("{error:?}"));
    let samples: Vec<Sample<f64>> = points
        .iter()
        .map(|&(x, footprint)| Sample {
            p: [x, 0.5, 0.5],
            footprint,
            ..Sample::default()
        })
        .collect();
    compare_with_vm::<16>(&compiled, &samples)
        .unwrap()
        .vm
        .unwrap()
}

#[test]
fn filterwidth_is_the_footprint_rule_of_band_limited_noise() {
    let values = vm_values(
        "texture t() -> { a: float, b: float, c: float, d: float } {\n\
         { a: filterwidth(P), b: filterwidth(4.0 * P.x), c: filterwidth(P.x * P.x), d: filterwidth(2.5) }\n}",
        &[(3.0, 0.01), (-1.0, 0.5)],
    );
    assert_eq!(values[0], vec![0.01, 0.04, 2.0 * 3.0 * 0.01, 0.0]);
    assert_eq!(values[1], vec![0.5, 2.0, 2.0 * 1.0 * 0.5, 0.0]);
}

#[test]
fn aastep_is_monotone_and_equals_step_beyond_half_its_width() {
    let source = "texture t() -> float { aastep(0.3, P.x) }";
    for footprint in [1e-3, 0.05, 0.4, 3.0] {
        let xs: Vec<f64> = (0..=400).map(|i| -1.0 + i as f64 * 0.005).collect();
        let points: Vec<(f64, f64)> = xs.iter().map(|&x| (x, footprint)).collect();
        let values = vm_values(source, &points);
        assert!(values.len() == xs.len() && !xs.is_empty());
        for (pair, x) in values.windows(2).zip(&xs) {
            assert!(
                pair[0][0] <= pair[1][0],
                "not monotone at x = {x}, w = {footprint}"
            );
        }
        for (value, &x) in values.iter().zip(&xs) {
            assert!((0.0..=1.0).contains(&value[0]));
            if (x - 0.3).abs() >= footprint / 2.0 {
                let step = if x < 0.3 { 0.0 } else { 1.0 };
                assert_eq!(value[0], step, "x = {x}, w = {footprint}");
            }
        }
    }
}

/// Over many footprints, a filtered pattern's value at the centre of a box
/// is the box's mean of the unfiltered pattern, measured by a fine sum.
/// The footprint is isotropic, so the checker's box spans y and z too: at
/// y = z = 0.5 and widths below 1 it stays inside one cell there.
#[test]
fn filtered_patterns_are_the_box_means_of_their_unfiltered_selves() {
    let boxes: &[(f64, f64)] = &[(0.1, 0.3), (0.55, 0.9), (123.4, 0.05), (-2.3, 2.7)];
    let cases = [
        ("pulse(0.2, 0.7, P.x)", "pulse(0.2, 0.7, P.x)", boxes),
        ("stripes(P.x, 0.3)", "stripes(P.x, 0.3)", boxes),
        ("checker(P, 1.0)", "checker3(P, 1.0)", &boxes[..3]),
    ];
    for (filtered, unfiltered, boxes) in cases {
        let filtered = format!("texture t() -> float {{ {filtered} }}");
        let unfiltered = format!("texture t() -> float {{ {unfiltered} }}");
        for &(x, w) in boxes {
            let got = vm_values(&filtered, &[(x, w)])[0][0];
            // The unfiltered pattern at 20,000 midpoints of the box.
            let n = 20_000;
            let points: Vec<(f64, f64)> = (0..n)
                .map(|i| (x - w / 2.0 + (i as f64 + 0.5) * w / n as f64, 0.0))
                .collect();
            let mean = vm_values(&unfiltered, &points)
                .iter()
                .map(|v| v[0])
                .sum::<f64>()
                / n as f64;
            assert!(
                (got - mean).abs() < 1e-3,
                "{filtered} at x = {x}, w = {w}: {got} vs the box mean {mean}"
            );
        }
    }
}
