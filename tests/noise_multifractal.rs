//! The controlled fractal sums (`texl::noise::controlled_fractal3`):
//!
//! - a fractional octave count is continuous: animating it never pops (the
//!   sum at n − ε and n + ε agree to O(ε) across every integer n);
//! - band-limiting is continuous in the footprint, and a zero footprint
//!   keeps every requested octave;
//! - ridged and turbulence are non-negative; the ridged sum at gain g and
//!   offset 1 stays below 1/(1 − g);
//! - analytic partials equal central differences (away from kinks);
//! - the batch form equals the scalar form bit for bit on every dispatch
//!   path (NaN matching NaN), with extreme controls and footprints mixed
//!   lane by lane.

use proptest::prelude::*;
use texl::noise::{
    BatchDispatchPath, FractalControls, FractalKind, Real, controlled_fractal3,
    controlled_fractal3_batch, controlled_fractal3_with_gradient, force_batch_dispatch_path,
};

const KINDS: [FractalKind; 4] = [
    FractalKind::Fbm,
    FractalKind::Turbulence,
    FractalKind::Ridged,
    FractalKind::Hybrid,
];

fn controls(octaves: f64, lacunarity: f64, gain: f64) -> FractalControls<f64> {
    FractalControls {
        octaves,
        lacunarity,
        gain,
        offset: 0.9,
    }
}

fn point3() -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(-20.0f64..20.0)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    #[test]
    fn a_fractional_octave_count_has_no_pops(
        p in point3(), whole in 1u32..8, lacunarity in 1.5f64..3.0, gain in 0.3f64..0.7,
    ) {
        let eps = 1e-7;
        for kind in KINDS {
            let at = |n: f64| controlled_fractal3(kind, p, &controls(n, lacunarity, gain), 0.0);
            let n = f64::from(whole);
            prop_assert!((at(n - eps) - at(n + eps)).abs() < 1e-5, "{kind:?} jumps at {n}");
        }
    }

    #[test]
    fn band_limiting_is_continuous_in_the_footprint(p in point3(), log_w in -8.0f64..0.0) {
        let w = log_w.exp2();
        for kind in KINDS {
            let at = |w: f64| controlled_fractal3(kind, p, &controls(7.5, 2.0, 0.5), w);
            prop_assert!((at(w) - at(w * (1.0 + 1e-7))).abs() < 1e-4, "{kind:?} jumps at {w}");
        }
    }

    #[test]
    fn ridged_and_turbulence_are_bounded(p in point3(), gain in 0.0f64..0.9, n in 0.0f64..12.0) {
        let c = FractalControls { offset: 1.0, ..controls(n, 2.0, gain) };
        let ridged = controlled_fractal3(FractalKind::Ridged, p, &c, 0.0);
        let turbulence = controlled_fractal3(FractalKind::Turbulence, p, &c, 0.0);
        prop_assert!(ridged >= 0.0 && ridged < 1.0 / (1.0 - gain), "{ridged}");
        prop_assert!(turbulence >= 0.0 && turbulence < 1.0 / (1.0 - gain), "{turbulence}");
    }

    #[test]
    fn partials_match_central_differences(p in point3(), n in 1.0f64..6.0, w in 0.0f64..0.02) {
        let h = 1e-6;
        for kind in KINDS {
            let c = controls(n, 2.0, 0.5);
            let (_, gradient) = controlled_fractal3_with_gradient(kind, p, &c, w);
            for axis in 0..3 {
                let at = |d: f64| {
                    let mut q = p;
                    q[axis] += d;
                    controlled_fractal3(kind, q, &c, w)
                };
                let (minus, centre, plus) = (at(-h), at(0.0), at(h));
                // Skip kinks (|noise| = 0, the ridged weight's clamp).
                if ((plus - centre) - (centre - minus)).abs() / h > 1e-3 {
                    continue;
                }
                let central = (plus - minus) / (2.0 * h);
                prop_assert!(
                    (gradient[axis] - central).abs() < 1e-4 * (1.0 + central.abs()),
                    "{kind:?} axis {axis}: {} vs {central}", gradient[axis]
                );
            }
        }
    }
}

#[test]
fn a_zero_footprint_keeps_every_requested_octave() {
    // The 8th octave changes the sum; a footprint too small to drop it
    // leaves the sum bit for bit.
    let p = [0.37, -1.25, 2.5];
    for kind in KINDS {
        let c7 = controls(7.0, 2.0, 0.5);
        let c8 = controls(8.0, 2.0, 0.5);
        assert_ne!(
            controlled_fractal3(kind, p, &c7, 0.0),
            controlled_fractal3(kind, p, &c8, 0.0)
        );
        assert_eq!(
            controlled_fractal3(kind, p, &c8, 0.0),
            controlled_fractal3(kind, p, &c8, 1e-9),
            "{kind:?}"
        );
    }
}

#[test]
fn batch_equals_scalar_on_every_dispatch_path() {
    fn check<R: Real>(to_bits: impl Fn(R) -> u64) {
        // 150 lanes: two whole 64-lane chunks and a partial one.
        let n = 150;
        let pick = |i: usize, values: &[f64]| R::from_f64(values[i % values.len()]);
        let inf = f64::INFINITY;
        let nan = f64::NAN;
        let column = |f: &dyn Fn(usize) -> R| -> Vec<R> { (0..n).map(f).collect() };
        let xs = column(&|i| R::from_f64((i as f64 * 0.37).sin() * 9.0));
        let ys = column(&|i| R::from_f64((i as f64 * 0.91).cos() * 9.0));
        let zs = column(&|i| pick(i, &[0.3, -2.5, 1.0e9, 7.75, nan]));
        let varied = [
            column(&|i| pick(i, &[8.0, 3.5, 0.0, 16.0, 100.0, nan, 1.25, -1.0, 8.0])),
            column(&|i| pick(i, &[2.0, 1.9, inf, 1.0, 0.5, nan, 2.0, 3.0, 0.0, 2.0, 2.0])),
            column(&|i| pick(i, &[0.5, 0.7, 1.5, 0.0, nan, 0.5, 0.5])),
            column(&|i| pick(i, &[1.0, 0.9, -0.5, 1.2, inf])),
            column(&|i| pick(i, &[0.0, 0.0, 1.0e-3, -0.0, 0.2, nan, inf, 0.0, 0.04])),
        ];
        // Controls the same in every lane (a script's constants) take the
        // chunk's uniform path: fractional counts, a footprint that drops
        // octaves, and degenerate values.
        let uniform = [
            [8.0, 2.0, 0.5, 1.0, 0.0],
            [3.5, 1.9, 0.7, 0.9, 1.0e-3],
            [16.0, 2.0, 0.5, 1.2, 0.04],
            [0.0, 2.0, 0.5, 1.0, 0.0],
            [nan, inf, nan, inf, nan],
            [100.0, 0.5, 1.5, -0.5, 0.2],
        ]
        .map(|values| values.map(|v| column(&|_| R::from_f64(v))));
        for [octaves, lacunarity, gain, offset, footprint] in
            std::iter::once(&varied).chain(&uniform)
        {
            for kind in KINDS {
                let mut out = vec![R::ZERO; n];
                controlled_fractal3_batch(
                    kind, &xs, &ys, &zs, octaves, lacunarity, gain, offset, footprint, &mut out,
                );
                for l in 0..n {
                    let c = FractalControls {
                        octaves: octaves[l],
                        lacunarity: lacunarity[l],
                        gain: gain[l],
                        offset: offset[l],
                    };
                    let scalar = controlled_fractal3(kind, [xs[l], ys[l], zs[l]], &c, footprint[l]);
                    // NaN matches NaN (the noise kernels' NaN signs may differ).
                    let same = if scalar.to_f64().is_nan() {
                        out[l].to_f64().is_nan()
                    } else {
                        to_bits(out[l]) == to_bits(scalar)
                    };
                    assert!(same, "{kind:?} lane {l}: {} vs {scalar}", out[l]);
                }
            }
        }
    }
    let mut run = 0;
    for path in [
        BatchDispatchPath::Portable,
        BatchDispatchPath::Sse41,
        BatchDispatchPath::Avx2,
        BatchDispatchPath::Avx512Vl,
    ] {
        if !force_batch_dispatch_path(Some(path)) {
            continue;
        }
        check::<f32>(|x| u64::from(x.to_bits()));
        check::<f64>(f64::to_bits);
        run += 1;
    }
    assert!(force_batch_dispatch_path(None));
    assert!(run >= 1);
}
