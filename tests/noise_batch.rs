//! Batch == scalar, bit for bit, for every batch function, both precisions,
//! lengths around every SIMD width and chunk size, and inputs that include
//! extremes. (The batch functions take the fastest path this CPU has; the
//! result must not depend on it.)

mod noise_common;

use noise_common::SplitMix64;
use texl::noise::*;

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
    assert!(["avx2", "sse4.1", "portable"].contains(&path), "{path}");
}

#[test]
#[should_panic(expected = "every input slice must have the output's length")]
fn mismatched_lengths_panic_with_a_message() {
    let mut out = [0.0f32; 4];
    improved_noise3_batch(&[0.0; 4], &[0.0; 3], &[0.0; 4], &mut out);
}
