//! Numerical stability at the extremes: huge and tiny coordinates, signed
//! zeros, NaN and infinities, and footprints of 0, tiny, huge, NaN and ∞.
//! Documented results; never a panic; never NaN for a finite input.

use texl::noise::*;

const FINITE_EXTREMES: [f64; 14] = [
    1e12,
    -1e12,
    1e12 + 0.5,
    -1e12 - 0.25,
    5e-324,
    -5e-324,
    0.0,
    -0.0,
    2147483648.5, // 2^31 + ½: the reference's (int) cast saturates here
    -2147483649.5,
    9.007199254740993e15,
    1e300,
    f64::MAX,
    f64::MIN_POSITIVE,
];

fn all_noise3(x: f64, y: f64, z: f64) -> Vec<f64> {
    let mut values: Vec<f64> = NoiseBasis::ALL
        .iter()
        .map(|&b| basis_noise3(b, x, y, z))
        .collect();
    values.push(improved_noise4(x, y, z, x));
    values.push(value_noise4_linear(x, y, z, y));
    let params = FractalParams::default();
    values.push(turbulence3([x, y, z], &params));
    values.push(fbm3([x, y, z], &params));
    values.push(turbulence4_bandlimited([x, y, z], z, 0.01, &params));
    values
}

#[test]
fn finite_extremes_never_give_nan_f64_and_f32() {
    for &x in &FINITE_EXTREMES {
        for &y in &[0.3, x, -x] {
            for v in all_noise3(x, y, 0.7) {
                assert!(v.is_finite(), "noise at ({x}, {y}, 0.7) = {v}");
            }
            let (x32, y32) = (x as f32, y as f32);
            if x32.is_finite() && y32.is_finite() {
                let v = improved_noise3(x32, y32, 0.7f32);
                assert!(v.is_finite(), "f32 noise at ({x32}, {y32}) = {v}");
                assert!(turbulence3([x32, y32, 0.7], &FractalParams::default()).is_finite());
            }
        }
    }
}

#[test]
fn large_coordinates_wrap_exactly_modulo_256() {
    // 1e12 = 256 · 3906250000, so the lattice index of 1e12 + f is that of
    // f; the cell offset is exact (1e12 + 0.5 is representable). The
    // reference's saturating (int) cast would instead use index 255.
    for f in [0.5, 0.25, 0.125, 0.75] {
        assert_eq!(
            improved_noise3(1e12 + f, 0.3, 0.6),
            improved_noise3(f, 0.3, 0.6)
        );
        assert_eq!(
            improved_noise3(-1e12 + f, 0.3, 0.6),
            improved_noise3(f, 0.3, 0.6)
        );
        let shifted = 2f64.powi(40) + 256.0 * 12345.0;
        assert_eq!(
            improved_noise3(0.3, shifted + f, 0.6),
            improved_noise3(0.3, f, 0.6)
        );
        // f32: 2^30 is a multiple of 256 and 2^30 + 64.5 is representable? No
        // (ulp 128); use a coordinate whose fraction f32 keeps: 2^20 + f.
        let big32 = 1048576.0f32 + f as f32;
        assert_eq!(
            improved_noise3(big32, 0.3f32, 0.6f32),
            improved_noise3(f as f32, 0.3f32, 0.6f32)
        );
    }
}

#[test]
fn fractals_of_integer_sized_coordinates_do_not_overflow() {
    // 2^i · f64::MAX would overflow to ∞; the exact mod-256 reduction of
    // integer-sized coordinates keeps the value the mathematical one.
    let params = FractalParams::default();
    let big = 2f64.powi(53) + 256.0 * 7.0 + 4.0; // exact (ulp 2), ≡ 4 (mod 256)
    assert_eq!(
        turbulence3([big, 0.3, 0.6], &params),
        turbulence3([4.0, 0.3, 0.6], &params)
    );
    assert!(turbulence3([f64::MAX, 0.3, 0.6], &params).is_finite());
    assert!(fbm4([0.1, f64::MIN, 0.6], f64::MAX, &params).is_finite());
}

#[test]
fn tiny_and_signed_zero_coordinates() {
    // ±0 is a lattice point: exactly 0.
    assert_eq!(improved_noise3(0.0, 0.0, 0.0), 0.0);
    assert_eq!(improved_noise3(-0.0, -0.0, -0.0), 0.0);
    assert_eq!(
        improved_noise3(-0.0, 0.5, 0.5),
        improved_noise3(0.0, 0.5, 0.5)
    );
    // 5e-324 is inside cell 0, indistinguishable from 0 in value.
    assert!(improved_noise3(5e-324, 0.0, 0.0).abs() < 1e-300);
    // −5e-324 lies in cell −1 (index 255) with offset 1 − 5e-324 = 1.0
    // after rounding: the same value as the lattice point, 0.
    assert_eq!(improved_noise3(-5e-324, 0.0, 0.0), 0.0);
}

#[test]
fn nan_and_infinite_coordinates_give_nan_without_panicking() {
    let params = FractalParams::default();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for v in all_noise3(bad, 0.5, 0.5) {
            assert!(v.is_nan(), "non-finite input gave {v}");
        }
        assert!(improved_noise3(0.5, 0.5, bad).is_nan());
        assert!(improved_noise4(0.5, 0.5, 0.5, bad).is_nan());
        assert!(improved_noise3(bad as f32, 0.5, 0.5).is_nan());
        // With every octave dropped no noise is evaluated: the documented
        // footprint rule wins even for a non-finite point.
        let all_dropped = turbulence3_bandlimited([bad, 0.5, 0.5], f64::INFINITY, &params);
        assert_eq!(all_dropped, expected_all_dropped_turbulence(&params));
    }
    let mut out = [0.0f64; 8];
    improved_noise3_batch(&[f64::NAN; 8], &[0.0; 8], &[0.0; 8], &mut out);
    assert!(out.iter().all(|v| v.is_nan()));
}

/// mean|noise| · Σ_{i<octaves} gain^i.
fn expected_all_dropped_turbulence(params: &FractalParams) -> f64 {
    let mut sum = 0.0;
    let mut amp = 1.0;
    for _ in 0..params.max_octaves {
        sum += amp * params.basis.mean_abs();
        amp *= params.gain;
    }
    sum
}

#[test]
fn footprint_extremes() {
    let params = FractalParams::default();
    let p = [1.3, -2.7, 0.45];
    let full_t = turbulence3(p, &params);
    let full_f = fbm3(p, &params);
    // 0 and tiny footprints: every octave (n clamps to max_octaves).
    for w in [0.0, -0.0, 5e-324, 1e-300, 1e-12] {
        assert_eq!(turbulence3_bandlimited(p, w, &params), full_t, "w = {w}");
        assert_eq!(fbm3_bandlimited(p, w, &params), full_f, "w = {w}");
        assert_eq!(bandlimited_octave_count(w, &params), 8.0);
    }
    // Huge, infinite and NaN footprints: every octave dropped.
    for w in [
        1.0,
        1e300,
        f64::MAX,
        f64::INFINITY,
        f64::NAN,
        -f64::INFINITY,
    ] {
        assert_eq!(bandlimited_octave_count(w, &params), 0.0, "w = {w}");
        assert_eq!(
            turbulence3_bandlimited(p, w, &params),
            expected_all_dropped_turbulence(&params)
        );
        assert_eq!(fbm3_bandlimited(p, w, &params), 0.0);
        assert_eq!(fbm4_bandlimited(p, 0.5, w, &params), 0.0);
    }
    // Negative footprints act as their magnitude.
    assert_eq!(
        turbulence3_bandlimited(p, -0.01, &params),
        turbulence3_bandlimited(p, 0.01, &params)
    );
    // f32 likewise.
    let p32 = p.map(|c| c as f32);
    let dropped32 = turbulence3_bandlimited(p32, f32::NAN, &params) as f64;
    assert!((dropped32 - expected_all_dropped_turbulence(&params)).abs() < 1e-6);
    assert_eq!(
        turbulence3_bandlimited(p32, 0.0f32, &params),
        turbulence3(p32, &params)
    );
}

#[test]
fn octave_count_formula_matches_the_rule() {
    // L = 2, K = 1: n = −log2 w. Octave k is summed in full while
    // 2^k ≤ 1/(2w) (Nyquist of the sample spacing) and gone once
    // 2^k ≥ 1/w (noise::fractal; chosen by tests/band_limit.rs's study).
    let params = FractalParams::default();
    for (w, n) in [(1.0, 0.0), (0.5, 1.0), (1.0 / 8.0, 3.0), (1.0 / 256.0, 8.0)] {
        assert_eq!(bandlimited_octave_count(w, &params), n, "w = {w}");
    }
    // Degenerate lacunarity: keep all when w ≤ K = 1, drop all otherwise.
    let flat = FractalParams {
        lacunarity: 1.0,
        ..params
    };
    assert_eq!(bandlimited_octave_count(0.9, &flat), 8.0);
    assert_eq!(bandlimited_octave_count(1.1, &flat), 0.0);
}
