//! Batch == scalar, bit for bit, for every batch function, both precisions,
//! lengths around every SIMD width and chunk size, and inputs that include
//! extremes. (The batch functions take the fastest path this CPU has; the
//! result must not depend on it.) `every_dispatch_path_*` force each path
//! (portable, SSE4.1, AVX2, AVX2 + AVX-512VL) through the hidden hook
//! `force_batch_dispatch_path` and check that they agree bit for bit.

mod noise_common;

use noise_common::SplitMix64;
use std::sync::Mutex;
use texl::noise::*;

/// Serialises the tests that force a dispatch path (the hook is
/// process-wide; the other tests here pass on any path, so they may run
/// meanwhile).
static FORCED_PATH_LOCK: Mutex<()> = Mutex::new(());

const ALL_PATHS: [BatchDispatchPath; 4] = [
    BatchDispatchPath::Portable,
    BatchDispatchPath::Sse41,
    BatchDispatchPath::Avx2,
    BatchDispatchPath::Avx512Vl,
];

const LENGTHS: [usize; 12] = [0, 1, 3, 4, 7, 8, 9, 16, 17, 63, 64, 200];

/// Points: mostly ordinary, with some extremes mixed in.
fn points<R: Real>(rng: &mut SplitMix64, n: usize) -> Vec<R> {
    const SPECIAL: [f64; 12] = [
        0.0,
        -0.0,
        1e12,
        -1e12,
        5e-324,
        0.5,
        -0.5,
        255.999,
        256.0,
        -1e-9,
        1e6 + 0.25,
        3.0,
    ];
    (0..n)
        .map(|i| {
            let v = if i % 11 == 5 {
                SPECIAL[(rng.next_u64() % SPECIAL.len() as u64) as usize]
            } else {
                rng.range(-300.0, 300.0)
            };
            R::from_f64(v)
        })
        .collect()
}

fn footprints<R: Real>(rng: &mut SplitMix64, n: usize) -> Vec<R> {
    const SPECIAL: [f64; 7] = [0.0, 5e-324, 1e300, f64::INFINITY, f64::NAN, -0.01, 0.3];
    (0..n)
        .map(|i| {
            let v = if i % 7 == 3 {
                SPECIAL[(rng.next_u64() % SPECIAL.len() as u64) as usize]
            } else {
                10f64.powf(rng.range(-4.0, 0.5))
            };
            R::from_f64(v)
        })
        .collect()
}

fn assert_bits_equal<R: Real>(batch: &[R], scalar: impl Fn(usize) -> R, what: &str) {
    for (i, &b) in batch.iter().enumerate() {
        let s = scalar(i);
        // Compare bit patterns via f64 widening (exact), treating NaN == NaN.
        let (b64, s64) = (b.to_f64(), s.to_f64());
        assert!(
            b64.to_bits() == s64.to_bits() || (b64.is_nan() && s64.is_nan()),
            "{what} ({}) lane {i}: batch {b64:e} != scalar {s64:e}",
            R::NAME
        );
    }
}

fn check_all<R: Real>(seed: u64) {
    let mut rng = SplitMix64(seed);
    let param_sets = [
        FractalParams::default(),
        FractalParams {
            max_octaves: 5,
            lacunarity: 1.99,
            gain: 0.6,
            basis: NoiseBasis::GradientCubicFade,
        },
        FractalParams {
            max_octaves: 3,
            basis: NoiseBasis::ValueLinear,
            ..FractalParams::default()
        },
        FractalParams {
            max_octaves: 2,
            basis: NoiseBasis::ValueCubic,
            ..FractalParams::default()
        },
    ];
    for n in LENGTHS {
        let (xs, ys, zs, ts) = (
            points::<R>(&mut rng, n),
            points::<R>(&mut rng, n),
            points::<R>(&mut rng, n),
            points::<R>(&mut rng, n),
        );
        let ws = footprints::<R>(&mut rng, n);
        let mut out = vec![R::ZERO; n];

        improved_noise3_batch(&xs, &ys, &zs, &mut out);
        assert_bits_equal(&out, |i| improved_noise3(xs[i], ys[i], zs[i]), "noise3");
        improved_noise4_batch(&xs, &ys, &zs, &ts, &mut out);
        assert_bits_equal(
            &out,
            |i| improved_noise4(xs[i], ys[i], zs[i], ts[i]),
            "noise4",
        );
        for basis in NoiseBasis::ALL {
            basis_noise3_batch(basis, &xs, &ys, &zs, &mut out);
            assert_bits_equal(&out, |i| basis_noise3(basis, xs[i], ys[i], zs[i]), "basis3");
            basis_noise4_batch(basis, &xs, &ys, &zs, &ts, &mut out);
            assert_bits_equal(
                &out,
                |i| basis_noise4(basis, xs[i], ys[i], zs[i], ts[i]),
                "basis4",
            );
        }
        for params in &param_sets {
            let p = |i: usize| [xs[i], ys[i], zs[i]];
            turbulence3_batch(&xs, &ys, &zs, params, &mut out);
            assert_bits_equal(&out, |i| turbulence3(p(i), params), "turbulence3");
            fbm3_batch(&xs, &ys, &zs, params, &mut out);
            assert_bits_equal(&out, |i| fbm3(p(i), params), "fbm3");
            turbulence4_batch(&xs, &ys, &zs, &ts, params, &mut out);
            assert_bits_equal(&out, |i| turbulence4(p(i), ts[i], params), "turbulence4");
            fbm4_batch(&xs, &ys, &zs, &ts, params, &mut out);
            assert_bits_equal(&out, |i| fbm4(p(i), ts[i], params), "fbm4");
            turbulence3_bandlimited_batch(&xs, &ys, &zs, &ws, params, &mut out);
            assert_bits_equal(
                &out,
                |i| turbulence3_bandlimited(p(i), ws[i], params),
                "turbulence3_bandlimited",
            );
            fbm3_bandlimited_batch(&xs, &ys, &zs, &ws, params, &mut out);
            assert_bits_equal(
                &out,
                |i| fbm3_bandlimited(p(i), ws[i], params),
                "fbm3_bandlimited",
            );
            turbulence4_bandlimited_batch(&xs, &ys, &zs, &ts, &ws, params, &mut out);
            assert_bits_equal(
                &out,
                |i| turbulence4_bandlimited(p(i), ts[i], ws[i], params),
                "turbulence4_bandlimited",
            );
            fbm4_bandlimited_batch(&xs, &ys, &zs, &ts, &ws, params, &mut out);
            assert_bits_equal(
                &out,
                |i| fbm4_bandlimited(p(i), ts[i], ws[i], params),
                "fbm4_bandlimited",
            );
        }
        let knots: Vec<R> = [0.1, 0.9, 0.3, 0.7, 0.2, 0.5].map(R::from_f64).to_vec();
        let spline_ts: Vec<R> = (0..n).map(|_| R::from_f64(rng.range(-0.2, 1.2))).collect();
        spline_catmull_rom_batch(&spline_ts, &knots, &mut out);
        assert_bits_equal(&out, |i| spline_catmull_rom(spline_ts[i], &knots), "spline");
    }
}

#[test]
fn every_batch_function_equals_its_scalar_form_bit_for_bit_f32() {
    check_all::<f32>(1);
}

#[test]
fn every_batch_function_equals_its_scalar_form_bit_for_bit_f64() {
    check_all::<f64>(2);
}

#[test]
fn dispatch_path_is_reported() {
    let path = batch_dispatch_path();
    assert!(ALL_PATHS.iter().any(|known| known.name() == path), "{path}");
}

#[test]
#[should_panic(expected = "every input slice must have the output's length")]
fn mismatched_lengths_panic_with_a_message() {
    let mut out = [0.0f32; 4];
    improved_noise3_batch(&[0.0; 4], &[0.0; 3], &[0.0; 4], &mut out);
}

/// Runs `body` once with each dispatch path forced (skipping, with a note,
/// any path this CPU lacks), then restores automatic dispatch.
fn on_every_path(mut body: impl FnMut(BatchDispatchPath)) {
    let _guard = FORCED_PATH_LOCK
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    for path in ALL_PATHS {
        if !force_batch_dispatch_path(Some(path)) {
            eprintln!(
                "dispatch path {} not supported by this CPU: skipped",
                path.name()
            );
            continue;
        }
        assert_eq!(batch_dispatch_path(), path.name());
        body(path);
    }
    assert!(force_batch_dispatch_path(None));
}

#[test]
fn every_dispatch_path_equals_the_scalar_form_bit_for_bit() {
    let mut paths_run = 0;
    on_every_path(|_| {
        check_all::<f32>(11);
        check_all::<f64>(12);
        paths_run += 1;
    });
    // Portable always runs, so at least one path was checked.
    assert!(paths_run >= 1);
}

/// Inputs for the cross-path comparison: random, cell borders, huge, tiny,
/// signed zeros, NaN and ±∞ (whose NaN results must agree as NaN).
fn hard_points<R: Real>(rng: &mut SplitMix64, n: usize) -> Vec<R> {
    const SPECIAL: [f64; 14] = [
        0.0,
        -0.0,
        1e12,
        -1e12,
        5e-324,
        -1e-9,
        1e-9,
        255.999_999,
        -256.0,
        16_777_217.0,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        2.5e9,
    ];
    (0..n)
        .map(|i| {
            let v = if i % 13 == 7 {
                SPECIAL[(rng.next_u64() % SPECIAL.len() as u64) as usize]
            } else {
                rng.range(-1000.0, 1000.0)
            };
            R::from_f64(v)
        })
        .collect()
}

/// The 3D and 4D noise batches (all bases) on each forced path, compared
/// bit for bit with the portable path's output.
fn paths_agree<R: Real>(seed: u64) {
    const N: usize = 999; // not a multiple of 8: every kernel has a tail
    let mut rng = SplitMix64(seed);
    let (xs, ys, zs, ts) = (
        hard_points::<R>(&mut rng, N),
        hard_points::<R>(&mut rng, N),
        hard_points::<R>(&mut rng, N),
        hard_points::<R>(&mut rng, N),
    );
    let params = FractalParams::default();
    let run_all = || {
        let mut outputs: Vec<(String, Vec<R>)> = Vec::new();
        let mut out = vec![R::ZERO; N];
        improved_noise3_batch(&xs, &ys, &zs, &mut out);
        outputs.push(("noise3".into(), out.clone()));
        improved_noise4_batch(&xs, &ys, &zs, &ts, &mut out);
        outputs.push(("noise4".into(), out.clone()));
        for basis in NoiseBasis::ALL {
            basis_noise3_batch(basis, &xs, &ys, &zs, &mut out);
            outputs.push((format!("basis3 {basis:?}"), out.clone()));
            basis_noise4_batch(basis, &xs, &ys, &zs, &ts, &mut out);
            outputs.push((format!("basis4 {basis:?}"), out.clone()));
        }
        turbulence4_batch(&xs, &ys, &zs, &ts, &params, &mut out);
        outputs.push(("turbulence4".into(), out.clone()));
        outputs
    };
    let mut reference: Option<Vec<(String, Vec<R>)>> = None;
    on_every_path(|path| {
        let outputs = run_all();
        match &reference {
            None => reference = Some(outputs),
            Some(expected) => {
                for ((what, got), (_, want)) in outputs.iter().zip(expected) {
                    assert_bits_equal(got, |i| want[i], &format!("{what} on {}", path.name()));
                }
            }
        }
    });
    assert!(reference.is_some());
}

#[test]
fn every_dispatch_path_agrees_bit_for_bit_on_hard_inputs_f32() {
    paths_agree::<f32>(21);
}

#[test]
fn every_dispatch_path_agrees_bit_for_bit_on_hard_inputs_f64() {
    paths_agree::<f64>(22);
}
