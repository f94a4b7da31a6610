//! Property tests (proptest) of the noise functions, plus statistics: the
//! invariance check of Watt §8.7.1 (mean ≈ 0, similar variance under
//! rotation and translation of the domain) and the mean of |noise| (the
//! constants band-limited turbulence uses for dropped octaves).

mod common;

use common::noise_statistics::{mean_abs3, mean_abs4};
use common::rng::SplitMix64;
use proptest::prelude::*;
use texl::noise::*;

/// The measured maxima (`cargo bench --bench noise_statistics_study -- max_abs`),
/// rounded up in the 4th digit: improved noise is not bounded by 1.
const MAX_ABS_NOISE3: f64 = 1.0359;
const MAX_ABS_NOISE4: f64 = 1.1967;

fn coordinate() -> impl Strategy<Value = f64> {
    prop_oneof![
        -300.0..300.0f64,
        -4.0..4.0f64,
        (-1000i64..1000).prop_map(|k| k as f64 + 0.5),
        -1e9..1e9f64,
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn improved_noise3_is_bounded_by_the_measured_maximum(
        x in coordinate(), y in coordinate(), z in coordinate()
    ) {
        let n = improved_noise3(x, y, z);
        prop_assert!(n.abs() <= MAX_ABS_NOISE3, "noise({x},{y},{z}) = {n}");
        let n32 = improved_noise3(x as f32, y as f32, z as f32);
        prop_assert!((n32 as f64).abs() <= MAX_ABS_NOISE3 + 1e-5);
    }

    #[test]
    fn improved_noise4_is_bounded(
        x in coordinate(), y in coordinate(), z in coordinate(), t in coordinate()
    ) {
        prop_assert!(improved_noise4(x, y, z, t).abs() <= MAX_ABS_NOISE4);
    }

    #[test]
    fn value_noise_is_bounded(x in coordinate(), y in coordinate(), z in coordinate()) {
        // Linear: a convex combination of values in [-1, 1]. Cubic: the
        // Catmull-Rom weights' absolute sum is at most 1.25 per axis.
        prop_assert!(value_noise3_linear(x, y, z).abs() <= 1.0);
        prop_assert!(value_noise3_cubic(x, y, z).abs() <= 1.25f64.powi(3));
    }

    #[test]
    fn gradient_noise_is_zero_at_lattice_points(
        i in -100_000i64..100_000, j in -100_000i64..100_000, k in -100_000i64..100_000,
        l in -1000i64..1000
    ) {
        let (x, y, z, t) = (i as f64, j as f64, k as f64, l as f64);
        prop_assert_eq!(improved_noise3(x, y, z), 0.0);
        prop_assert_eq!(gradient_noise3_cubic_fade(x, y, z), 0.0);
        prop_assert_eq!(improved_noise4(x, y, z, t), 0.0);
        prop_assert_eq!(improved_noise3(x as f32, y as f32, z as f32), 0.0);
    }

    #[test]
    fn value_noise_interpolates_the_lattice_values(
        i in -1000i64..1000, j in -1000i64..1000, k in -1000i64..1000
    ) {
        let (x, y, z) = (i as f64, j as f64, k as f64);
        prop_assert_eq!(value_noise3_linear(x, y, z), value_noise3_cubic(x, y, z));
    }

    #[test]
    fn noise_is_continuous_including_across_cell_borders(
        x in coordinate(), y in coordinate(), z in coordinate(),
        dx in -1e-6..1e-6f64, dy in -1e-6..1e-6f64, dz in -1e-6..1e-6f64,
        border in 0usize..3
    ) {
        // Snap one axis onto a lattice plane so half the steps cross it.
        let mut p = [x, y, z];
        p[border] = p[border].round();
        let q = [p[0] + dx, p[1] + dy, p[2] + dz];
        let step = dx.abs().max(dy.abs()).max(dz.abs());
        // Lipschitz bound: each of the 8 corner terms has gradient ≤ √2 and
        // value ≤ 2, the fade's slope ≤ 1.875: |∇n| ≤ 3·(√2 + 2·1.875) < 16.
        for basis in NoiseBasis::ALL {
            let change = (basis_noise3(basis, q[0], q[1], q[2])
                - basis_noise3(basis, p[0], p[1], p[2])).abs();
            prop_assert!(change <= 16.0 * step * 3.0 + 1e-12,
                "{basis:?}: step {step:e} changed noise by {change:e}");
        }
        let change4 = (improved_noise4(q[0], q[1], q[2], 0.3) - improved_noise4(p[0], p[1], p[2], 0.3)).abs();
        prop_assert!(change4 <= 64.0 * step + 1e-12);
    }

    #[test]
    fn turbulence_is_non_negative_and_fbm_bounded(
        x in coordinate(), y in coordinate(), z in coordinate(), t in coordinate(),
        w in prop_oneof![Just(0.0), 1e-6..2.0f64, Just(f64::INFINITY)]
    ) {
        let params = FractalParams::default();
        let p = [x, y, z];
        prop_assert!(turbulence3(p, &params) >= 0.0);
        prop_assert!(turbulence4(p, t, &params) >= 0.0);
        prop_assert!(turbulence3_bandlimited(p, w, &params) >= 0.0);
        // Σ 2^-i · max|n| < 2 · max|n|.
        prop_assert!(fbm3(p, &params).abs() < 2.0 * MAX_ABS_NOISE3);
        prop_assert!(fbm3_bandlimited(p, w, &params).abs() < 2.0 * MAX_ABS_NOISE3);
    }

    #[test]
    fn bandlimited_with_zero_footprint_is_the_full_sum_bit_for_bit(
        x in coordinate(), y in coordinate(), z in coordinate(), t in coordinate(),
        octaves in 0u32..12, basis_idx in 0usize..4
    ) {
        let params = FractalParams { max_octaves: octaves, basis: NoiseBasis::ALL[basis_idx], ..FractalParams::default() };
        let p = [x, y, z];
        prop_assert_eq!(turbulence3_bandlimited(p, 0.0, &params).to_bits(), turbulence3(p, &params).to_bits());
        prop_assert_eq!(fbm3_bandlimited(p, 0.0, &params).to_bits(), fbm3(p, &params).to_bits());
        prop_assert_eq!(turbulence4_bandlimited(p, t, 0.0, &params).to_bits(), turbulence4(p, t, &params).to_bits());
        prop_assert_eq!(fbm4_bandlimited(p, t, 0.0, &params).to_bits(), fbm4(p, t, &params).to_bits());
    }

    #[test]
    fn octave_count_is_monotone_non_increasing_in_footprint(
        a in 0.0..4.0f64, b in 0.0..4.0f64, lacunarity in 1.1..3.0f64
    ) {
        let params = FractalParams { lacunarity, ..FractalParams::default() };
        let (small, large) = if a <= b { (a, b) } else { (b, a) };
        prop_assert!(bandlimited_octave_count(small, &params) >= bandlimited_octave_count(large, &params));
    }

    #[test]
    fn bandlimited_turbulence_is_continuous_in_the_footprint(
        x in coordinate(), y in coordinate(), z in coordinate(), w in 1e-4..1.0f64
    ) {
        // A relative change of 1e-7 in w moves n by ~1.4e-7 octaves; the
        // smoothstep's slope is ≤ 3.75 per octave, so the sum moves < 1e-5.
        let params = FractalParams::default();
        let p = [x, y, z];
        let change = (turbulence3_bandlimited(p, w, &params) - turbulence3_bandlimited(p, w * (1.0 + 1e-7), &params)).abs();
        prop_assert!(change < 1e-5, "w = {w}: jump {change}");
    }
}

#[test]
fn lacunarity_two_gives_exactly_watts_sum() {
    // turbulence(p, n) = Σ_{i<n} |noise(2^i p)| / 2^i, term by term.
    let params = FractalParams::default();
    let mut rng = SplitMix64(3);
    for _ in 0..1000 {
        let p = [
            rng.range(-50.0, 50.0),
            rng.range(-50.0, 50.0),
            rng.range(-50.0, 50.0),
        ];
        let mut expected = 0.0;
        for i in 0..8 {
            let s = 2f64.powi(i);
            expected += improved_noise3(s * p[0], s * p[1], s * p[2]).abs() / s;
        }
        assert_eq!(turbulence3(p, &params), expected);
    }
}

/// Mean and variance of `f` over `n` points of the cube [lo, lo+size)^3
/// mapped through `transform`.
fn moments(f: impl Fn([f64; 3]) -> f64, transform: impl Fn([f64; 3]) -> [f64; 3]) -> (f64, f64) {
    let mut rng = SplitMix64(11);
    let n = 100_000;
    let (mut sum, mut sum_sq) = (0.0, 0.0);
    for _ in 0..n {
        let p = transform([
            rng.range(0.0, 64.0),
            rng.range(0.0, 64.0),
            rng.range(0.0, 64.0),
        ]);
        let v = f(p);
        sum += v;
        sum_sq += v * v;
    }
    let mean = sum / n as f64;
    (mean, sum_sq / n as f64 - mean * mean)
}

#[test]
fn statistics_are_invariant_under_rotation_and_translation() {
    // A rotation by 0.7 rad about the (1, 2, 3) axis (Rodrigues), then a
    // translation by a non-integer offset.
    let axis = {
        let l = (1.0f64 + 4.0 + 9.0).sqrt();
        [1.0 / l, 2.0 / l, 3.0 / l]
    };
    let (s, c) = 0.7f64.sin_cos();
    let rotate = move |p: [f64; 3]| {
        let dot = axis[0] * p[0] + axis[1] * p[1] + axis[2] * p[2];
        let cross = [
            axis[1] * p[2] - axis[2] * p[1],
            axis[2] * p[0] - axis[0] * p[2],
            axis[0] * p[1] - axis[1] * p[0],
        ];
        [0, 1, 2].map(|i| p[i] * c + cross[i] * s + axis[i] * dot * (1.0 - c))
    };
    let translate = |p: [f64; 3]| [p[0] + 1234.567, p[1] - 98.76, p[2] + 0.321];
    for basis in NoiseBasis::ALL {
        let f = |p: [f64; 3]| basis_noise3(basis, p[0], p[1], p[2]);
        let (mean0, var0) = moments(f, |p| p);
        let (mean_r, var_r) = moments(f, rotate);
        let (mean_t, var_t) = moments(f, translate);
        for (what, mean, var) in [
            ("identity", mean0, var0),
            ("rotated", mean_r, var_r),
            ("translated", mean_t, var_t),
        ] {
            assert!(mean.abs() < 0.01, "{basis:?} {what}: mean {mean}");
            assert!(
                (var / var0 - 1.0).abs() < 0.05,
                "{basis:?} {what}: variance {var} vs {var0}"
            );
        }
    }
}

#[test]
fn mean_abs_constants_match_a_fresh_measurement() {
    for basis in NoiseBasis::ALL {
        let measured3 = mean_abs3(basis, 200_000, 7);
        assert!(
            (measured3 - basis.mean_abs()).abs() < 3e-3,
            "{basis:?}: 3D mean |noise| measured {measured3}, constant {}",
            basis.mean_abs()
        );
        let measured4 = mean_abs4(basis, 200_000, 8);
        assert!(
            (measured4 - basis.mean_abs4()).abs() < 3e-3,
            "{basis:?}: 4D mean |noise| measured {measured4}, constant {}",
            basis.mean_abs4()
        );
    }
}
