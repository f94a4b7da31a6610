//! Splines: OSL `spline` semantics, indices always in range (pbrt-v3's
//! marble clamped its segment index to 1 instead of n_segments − 1).

use proptest::prelude::*;
use texl::noise::*;

const KNOTS9: [f64; 9] = [0.0, 0.1, 0.25, 0.3, 0.5, 0.55, 0.7, 0.9, 1.0];

#[test]
fn catmull_rom_passes_through_the_interior_knots() {
    // 9 knots: 6 segments, from knots[1] at t = 0 to knots[7] at t = 1,
    // passing knots[1 + i] at t = i/6.
    for i in 0..=6 {
        let t = i as f64 / 6.0;
        let v = spline_catmull_rom(t, &KNOTS9);
        assert!((v - KNOTS9[1 + i]).abs() < 1e-12, "t = {t}: {v}");
    }
}

#[test]
fn last_segment_is_reached_regression_for_pbrt_v3_marble_index() {
    // pbrt-v3 used `first = min(1, floor(t * nseg))`, so every t ≥ 2/6 was
    // evaluated on segment 1 (between knots 2 and 3, extrapolated). With the
    // correct clamp, t = 0.95 lies on the last segment, between knots[6]
    // and knots[7] (the knots are increasing and the segment monotone here).
    let v = spline_catmull_rom(0.95, &KNOTS9);
    assert!(v > KNOTS9[6] && v < KNOTS9[7], "{v}");
    let buggy_segment = 1;
    let local = 0.95 * 6.0 - buggy_segment as f64;
    let p = &KNOTS9[buggy_segment..buggy_segment + 4];
    let buggy = p[1]
        + 0.5
            * local
            * (p[2] - p[0]
                + local
                    * (2.0 * p[0] - 5.0 * p[1] + 4.0 * p[2] - p[3]
                        + local * (3.0 * (p[1] - p[2]) + p[3] - p[0])));
    assert!(
        (v - buggy).abs() > 0.1,
        "matches the buggy pbrt-v3 value {buggy}"
    );
}

#[test]
fn fewer_than_four_knots_use_the_documented_fallbacks() {
    assert_eq!(spline_catmull_rom(0.5, &[] as &[f64]), 0.0);
    assert_eq!(spline_catmull_rom(0.5, &[0.7]), 0.7);
    assert_eq!(spline_catmull_rom(0.5, &[0.0, 1.0]), 0.5);
    assert_eq!(spline_catmull_rom(0.25, &[0.0, 1.0, 3.0]), 0.5);
    assert_eq!(spline_catmull_rom(0.75, &[0.0, 1.0, 3.0]), 2.0);
    assert_eq!(
        spline_catmull_rom_rgb(0.5, &[[0.0, 1.0, 2.0]]),
        [0.0, 1.0, 2.0]
    );
}

#[test]
fn linear_spline_uses_all_knots() {
    let knots = [0.0, 1.0, 0.0, 2.0];
    assert_eq!(spline_linear(0.0, &knots), 0.0);
    assert_eq!(spline_linear(1.0 / 3.0, &knots), 1.0);
    assert_eq!(spline_linear(0.5, &knots), 0.5);
    assert_eq!(spline_linear(1.0, &knots), 2.0);
}

#[test]
fn colour_spline_is_the_float_spline_per_channel() {
    let rgb: Vec<[f64; 3]> = KNOTS9.iter().map(|&k| [k, 1.0 - k, k * k]).collect();
    for i in 0..=20 {
        let t = i as f64 / 20.0;
        let c = spline_catmull_rom_rgb(t, &rgb);
        for ch in 0..3 {
            let channel: Vec<f64> = rgb.iter().map(|k| k[ch]).collect();
            assert_eq!(c[ch], spline_catmull_rom(t, &channel));
        }
    }
}

proptest! {
    #[test]
    fn parameter_is_clamped_and_never_indexes_out_of_range(
        t in prop_oneof![
            -10.0..10.0f64, Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY),
            Just(1.0), Just(0.0), Just(-0.0), Just(1.0 - 1e-16), Just(f64::MAX)
        ],
        n in 0usize..12
    ) {
        let knots: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let v = spline_catmull_rom(t, &knots);
        let l = spline_linear(t, &knots);
        prop_assert!(v.is_finite() && l.is_finite());
        let clamped = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        prop_assert_eq!(v.to_bits(), spline_catmull_rom(clamped, &knots).to_bits());
        prop_assert_eq!(l.to_bits(), spline_linear(clamped, &knots).to_bits());
        let rgb: Vec<[f32; 3]> = knots.iter().map(|&k| [k as f32; 3]).collect();
        prop_assert!(spline_catmull_rom_rgb(t as f32, &rgb).iter().all(|c| c.is_finite()));
    }
}
