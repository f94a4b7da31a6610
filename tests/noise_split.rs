//! Split evaluation (`noise::split`): noise, turbulence and fBm at an exact
//! f64 origin plus an f32 offset equal the f64 evaluation of the exact
//! point, for every basis, at origins up to 1e15; batch forms equal the
//! scalar ones bit for bit; a zero origin is the plain noise.
//!
//! The truth uses the lattice's period `T` (256 for Perlin's, 2^32 for the
//! long lattice): `origin mod T` is exact in f64, and `noise(origin + o) =
//! noise((origin mod T) + o)` (for the fractals with lacunarity 2 as well:
//! `2^i · T k` is a multiple of T), so the f64 evaluation at
//! `(origin mod T) + o` is the exact point's (to f64 rounding: below
//! 2^32 + 1 the spacing is 2^-20, so the truth's own position error is
//! 5e-7 before the octaves' factors; far inside the tolerance).

use proptest::prelude::*;
use texl::noise::*;

/// The tolerance the split form must meet against f64 (f32 offsets).
const TOLERANCE: f64 = 1e-5;

fn origin_coordinate() -> impl Strategy<Value = f64> {
    prop_oneof![
        (0.0..15.0f64, any::<bool>(), 0.0..1.0f64).prop_map(|(e, negative, m)| {
            (if negative { -1.0 } else { 1.0 }) * (1.0 + m) * 10f64.powf(e)
        }),
        (-1e15..1e15f64),
        Just(1e15),
        Just(-1e15),
        Just(0.0),
    ]
}

fn offset_coordinate() -> impl Strategy<Value = f32> {
    -1.0f32..1.0
}

fn exact(origin: [f64; 3]) -> [ExactCoordinate; 3] {
    origin.map(ExactCoordinate::new)
}

/// The point equivalent to `origin + offset` under the lattice's period,
/// in f64.
fn reduced(lattice: NoiseLattice, origin: f64, offset: f32) -> f64 {
    origin.rem_euclid(lattice.period()) + f64::from(offset)
}

fn params(basis: NoiseBasis, lattice: NoiseLattice, octaves: u32) -> FractalParams {
    FractalParams {
        max_octaves: octaves,
        basis,
        lattice,
        ..FractalParams::default()
    }
}

/// Every (basis, lattice) pair.
fn every_noise() -> Vec<(NoiseBasis, NoiseLattice)> {
    let pairs: Vec<_> = NoiseBasis::ALL
        .into_iter()
        .flat_map(|basis| NoiseLattice::ALL.map(|lattice| (basis, lattice)))
        .collect();
    assert_eq!(pairs.len(), 8);
    pairs
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn split_noise_turbulence_and_fbm_equal_f64_at_the_exact_point(
        ox in origin_coordinate(), oy in origin_coordinate(), oz in origin_coordinate(),
        ot in origin_coordinate(),
        dx in offset_coordinate(), dy in offset_coordinate(), dz in offset_coordinate(),
        dt in offset_coordinate(), footprint in 0.0f32..0.2,
    ) {
        let origin = [ox, oy, oz];
        let offset = [dx, dy, dz];
        for (basis, lattice) in every_noise() {
            let p = [reduced(lattice, ox, dx), reduced(lattice, oy, dy), reduced(lattice, oz, dz)];
            let t = reduced(lattice, ot, dt);
            let split = basis_noise3_split_on(lattice, basis, exact(origin), offset) as f64;
            let truth = basis_noise3_on(lattice, basis, p[0], p[1], p[2]);
            prop_assert!((split - truth).abs() <= TOLERANCE,
                "{basis:?} {lattice:?} noise at {origin:?} + {offset:?}: {split} vs {truth}");
            let origin4 = [ox, oy, oz, ot].map(ExactCoordinate::new);
            let split4 = basis_noise4_split_on(lattice, basis, origin4, [dx, dy, dz, dt]) as f64;
            let truth4 = basis_noise4_on(lattice, basis, p[0], p[1], p[2], t);
            prop_assert!((split4 - truth4).abs() <= TOLERANCE,
                "{basis:?} {lattice:?} noise4: {split4} vs {truth4}");
            let params = params(basis, lattice, 5);
            for turbulence in [true, false] {
                for band in [None, Some(footprint)] {
                    let kind = SplitFractal { turbulence, footprint: band };
                    let split = fractal3_split(exact(origin), offset, kind, &params) as f64;
                    let truth = match (turbulence, band) {
                        (true, None) => turbulence3(p, &params),
                        (false, None) => fbm3(p, &params),
                        (true, Some(w)) => turbulence3_bandlimited(p, f64::from(w), &params),
                        (false, Some(w)) => fbm3_bandlimited(p, f64::from(w), &params),
                    };
                    prop_assert!((split - truth).abs() <= TOLERANCE,
                        "{basis:?} {lattice:?} fractal {kind:?} at {origin:?} + {offset:?}: {split} vs {truth}");
                }
                let kind = SplitFractal { turbulence, footprint: None };
                let split = fractal4_split(origin4, [dx, dy, dz, dt], kind, &params) as f64;
                let truth = if turbulence { turbulence4(p, t, &params) } else { fbm4(p, t, &params) };
                prop_assert!((split - truth).abs() <= TOLERANCE,
                    "{basis:?} {lattice:?} 4D fractal: {split} vs {truth}");
            }
        }
    }

    #[test]
    fn split_gradients_equal_f64_gradients_at_the_exact_point(
        ox in origin_coordinate(), oy in origin_coordinate(), oz in origin_coordinate(),
        dx in offset_coordinate(), dy in offset_coordinate(), dz in offset_coordinate(),
    ) {
        let origin = [ox, oy, oz];
        for (basis, lattice) in every_noise() {
            let p = [reduced(lattice, ox, dx), reduced(lattice, oy, dy), reduced(lattice, oz, dz)];
            let (value, gradient) =
                basis_noise3_split_on_with_gradient(lattice, basis, exact(origin), [dx, dy, dz]);
            let (truth, truth_gradient) = basis_noise3_on_with_gradient(lattice, basis, p[0], p[1], p[2]);
            prop_assert!((f64::from(value) - truth).abs() <= TOLERANCE);
            for k in 0..3 {
                // Partials are ~8× the value's slope; the same relative bound.
                prop_assert!((f64::from(gradient[k]) - truth_gradient[k]).abs() <= 10.0 * TOLERANCE,
                    "{basis:?} {lattice:?} ∂{k}: {} vs {}", gradient[k], truth_gradient[k]);
            }
            let params = params(basis, lattice, 4);
            let kind = SplitFractal { turbulence: false, footprint: None };
            let (value, gradient) = fractal3_split_with_gradient(exact(origin), [dx, dy, dz], kind, &params);
            let (truth, truth_gradient) = fbm3_with_gradient(p, &params);
            prop_assert!((f64::from(value) - truth).abs() <= TOLERANCE);
            for k in 0..3 {
                prop_assert!((f64::from(gradient[k]) - truth_gradient[k]).abs() <= 100.0 * TOLERANCE);
            }
        }
    }
}

/// A zero origin is the plain evaluation, bit for bit.
#[test]
fn split_at_a_zero_origin_is_the_plain_noise() {
    let zero = [ExactCoordinate::ZERO; 3];
    for (basis, lattice) in every_noise() {
        for i in 0..200 {
            let p = [
                i as f32 * 0.173 - 17.0,
                i as f32 * 0.311 + 3.0,
                i as f32 * -0.07,
            ];
            assert_eq!(
                basis_noise3_split_on(lattice, basis, zero, p).to_bits(),
                basis_noise3_on(lattice, basis, p[0], p[1], p[2]).to_bits()
            );
            let params = params(basis, lattice, 6);
            let kind = SplitFractal {
                turbulence: true,
                footprint: None,
            };
            assert_eq!(
                fractal3_split(zero, p, kind, &params).to_bits(),
                turbulence3(p, &params).to_bits()
            );
        }
    }
}

/// Batch forms equal the scalar split forms bit for bit, on every dispatch
/// path this CPU has.
#[test]
fn split_batches_equal_split_scalars_on_every_path() {
    let n = 77;
    let xs: Vec<f32> = (0..n).map(|i| (i as f32 * 0.37).sin() * 3.0).collect();
    let ys: Vec<f32> = (0..n).map(|i| (i as f32 * 0.11).cos() * 2.0).collect();
    let zs: Vec<f32> = (0..n).map(|i| i as f32 * 0.05 - 1.0).collect();
    let ts: Vec<f32> = (0..n).map(|i| i as f32 * 0.01).collect();
    let fps: Vec<f32> = (0..n).map(|i| i as f32 * 0.003).collect();
    let origin3 = [1e9 + 0.25, -3.5e12, 7.0e14].map(ExactCoordinate::new);
    let origin4 = [1e9 + 0.25, -3.5e12, 7.0e14, 12345.678].map(ExactCoordinate::new);
    let paths = [
        BatchDispatchPath::Portable,
        BatchDispatchPath::Sse41,
        BatchDispatchPath::Avx2,
        BatchDispatchPath::Avx512Vl,
    ];
    let mut ran = 0;
    for path in paths {
        if !force_batch_dispatch_path(Some(path)) {
            continue;
        }
        ran += 1;
        for (basis, lattice) in every_noise() {
            let params = params(basis, lattice, 5);
            let mut out = vec![0.0f32; n];
            let lanes3 = SplitLanes {
                offsets: [&xs[..], &ys[..], &zs[..]],
                footprints: None,
            };
            basis_noise3_split_on_batch(lattice, basis, &origin3, &lanes3, &mut out);
            for i in 0..n {
                let scalar = basis_noise3_split_on(lattice, basis, origin3, [xs[i], ys[i], zs[i]]);
                assert_eq!(
                    out[i].to_bits(),
                    scalar.to_bits(),
                    "{path:?} {basis:?} {lattice:?} lane {i}"
                );
            }
            let lanes4 = SplitLanes {
                offsets: [&xs[..], &ys[..], &zs[..], &ts[..]],
                footprints: None,
            };
            basis_noise4_split_on_batch(lattice, basis, &origin4, &lanes4, &mut out);
            for i in 0..n {
                let scalar =
                    basis_noise4_split_on(lattice, basis, origin4, [xs[i], ys[i], zs[i], ts[i]]);
                assert_eq!(out[i].to_bits(), scalar.to_bits());
            }
            for turbulence in [true, false] {
                let banded = SplitLanes {
                    offsets: [&xs[..], &ys[..], &zs[..]],
                    footprints: Some(&fps[..]),
                };
                fractal3_split_batch(&origin3, &banded, turbulence, &params, &mut out);
                for i in 0..n {
                    let kind = SplitFractal {
                        turbulence,
                        footprint: Some(fps[i]),
                    };
                    let scalar = fractal3_split(origin3, [xs[i], ys[i], zs[i]], kind, &params);
                    assert_eq!(out[i].to_bits(), scalar.to_bits());
                }
                fractal4_split_batch(&origin4, &lanes4, turbulence, &params, &mut out);
                for i in 0..n {
                    let kind = SplitFractal {
                        turbulence,
                        footprint: None,
                    };
                    let scalar =
                        fractal4_split(origin4, [xs[i], ys[i], zs[i], ts[i]], kind, &params);
                    assert_eq!(out[i].to_bits(), scalar.to_bits());
                }
            }
        }
    }
    force_batch_dispatch_path(None);
    assert!(ran >= 1, "no dispatch path ran");
}

/// A non-dyadic scale keeps the product's rounding error: `hi + lo` of
/// `origin · 0.1` is the exact product of the two f64 (checked in integer
/// arithmetic), where `hi` alone is off by up to ½ ulp (1/128 at 1e14).
#[test]
fn scaled_origin_keeps_the_rounding_error_of_the_product() {
    let origin = 1e15 + 0.5; // exactly 2_000_000_000_000_001 / 2
    let factor = 0.1f64; // exactly 3602879701896397 / 2^55
    assert_eq!(factor, 3602879701896397.0 / 2f64.powi(55));
    let scaled = ExactCoordinate::new(origin).scaled(factor);
    // The exact product in units of 2^-56.
    let exact: i128 = 2_000_000_000_000_001i128 * 3602879701896397i128;
    let hi_units = (scaled.hi * 2f64.powi(56)) as i128;
    assert_eq!(
        hi_units as f64,
        scaled.hi * 2f64.powi(56),
        "hi is a whole number of units"
    );
    let missing = (exact - hi_units) as f64 / 2f64.powi(56);
    assert!(missing != 0.0, "the f64 product alone is inexact here");
    assert!(
        (scaled.lo - missing).abs() <= 1e-20,
        "lo {} vs {missing}",
        scaled.lo
    );
}
