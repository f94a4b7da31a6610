//! The controlled fractal sums (`texl::noise::controlled_fractal3`):
//!
//! - a fractional octave count is continuous: animating it never pops (the
//!   sum at n − ε and n + ε agree to O(ε) across every integer n);
//! - band-limiting is continuous in the footprint, and a zero footprint
//!   keeps every requested octave;
//! - ridged and turbulence are non-negative; the ridged sum at gain g and
//!   offset 1 stays below 1/(1 − g);
//! - analytic partials equal central differences (away from kinks).

use proptest::prelude::*;
use texl::noise::{
    FractalControls, FractalKind, controlled_fractal3, controlled_fractal3_with_gradient,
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
