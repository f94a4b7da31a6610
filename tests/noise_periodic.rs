//! Periodic noise and fractals (`noise::periodic`): equal at p and
//! p + k·period bit for bit for dyadic p (where the sum is exact), in f32
//! and f64, for noise, turbulence and fBm in 3D and 4D, band-limited or
//! not; equal to plain noise where they must be (period 0, and inside the
//! first period); batch == scalar on every dispatch path; analytic partials
//! against central differences; extremes.

mod common;

use common::rng::SplitMix64;
use texl::noise::*;

/// A dyadic coordinate in [-64, 64) with 1/1024 steps: p + k·P is exact in
/// f32 for every |k·P| below 2^13.
fn dyadic(rng: &mut SplitMix64) -> f64 {
    (rng.range(-65536.0, 65536.0)).floor() / 1024.0
}

/// A period in 1..=40 (the odd ones do not divide 256).
fn period(rng: &mut SplitMix64) -> f64 {
    1.0 + (rng.next_u64() % 40) as f64
}

fn params(octaves: u32) -> FractalParams {
    FractalParams {
        max_octaves: octaves,
        ..FractalParams::default()
    }
}

/// Every periodic function of one precision at a point and periods, as
/// bits: noise 3D and 4D, turbulence and fBm 3D and 4D, unfiltered and
/// band-limited.
fn all_forms<R: Real>(p: [f64; 4], period: [f64; 4], footprint: f64) -> Vec<f64> {
    let r = |v: f64| R::from_f64(v);
    let p3 = [r(p[0]), r(p[1]), r(p[2])];
    let period3 = [r(period[0]), r(period[1]), r(period[2])];
    let period4 = period.map(r);
    let mut out = vec![
        periodic_noise3(p3, period3).to_f64(),
        periodic_noise4(p3, r(p[3]), period4).to_f64(),
    ];
    for turbulence in [true, false] {
        for fp in [0.0, footprint] {
            out.push(periodic_fractal3(p3, period3, r(fp), &params(6), turbulence).to_f64());
            let v = periodic_fractal4(p3, r(p[3]), period4, r(fp), &params(6), turbulence);
            out.push(v.to_f64());
        }
    }
    out
}

fn periodic_bit_for_bit<R: Real>() {
    let mut rng = SplitMix64(0x7E5E_11A7);
    for _ in 0..3000 {
        let p = [0; 4].map(|_| dyadic(&mut rng));
        let period = [0; 4].map(|_| period(&mut rng));
        let k = [0; 4].map(|_| (rng.next_u64() % 9) as f64 - 4.0);
        let shifted: [f64; 4] = core::array::from_fn(|a| p[a] + k[a] * period[a]);
        let here = all_forms::<R>(p, period, 0.013);
        let there = all_forms::<R>(shifted, period, 0.013);
        for (form, (a, b)) in here.iter().zip(&there).enumerate() {
            assert_eq!(
                a.to_bits(),
                b.to_bits(),
                "{} form {form} at {p:?} vs {shifted:?}, period {period:?}",
                R::NAME
            );
        }
    }
}

#[test]
fn periodic_forms_repeat_bit_for_bit_f32() {
    periodic_bit_for_bit::<f32>();
}

#[test]
fn periodic_forms_repeat_bit_for_bit_f64() {
    periodic_bit_for_bit::<f64>();
}

/// A fractal repeats with the base period even though octave i wraps at
/// period · 2^i: checked with a shift by one base period along one axis.
#[test]
fn every_octave_is_periodic_with_the_base_period() {
    let mut rng = SplitMix64(3);
    for octaves in 1..=10 {
        for _ in 0..200 {
            let p = [dyadic(&mut rng), dyadic(&mut rng), dyadic(&mut rng)];
            let period = [3.0, 5.0, 7.0];
            let a = periodic_fractal3(p, period, 0.0, &params(octaves), true);
            let b = periodic_fractal3(
                [p[0] + 3.0, p[1], p[2]],
                period,
                0.0,
                &params(octaves),
                true,
            );
            let c = periodic_fractal3(
                [p[0], p[1] - 5.0, p[2]],
                period,
                0.0,
                &params(octaves),
                true,
            );
            assert_eq!(a.to_bits(), b.to_bits(), "{octaves} octaves at {p:?}");
            assert_eq!(a.to_bits(), c.to_bits(), "{octaves} octaves at {p:?}");
        }
    }
}

/// Period 0 (or any component outside [1, MAX_PERIOD]) is Perlin's lattice:
/// exactly `noise`, `turbulence` and `fbm`.
#[test]
fn non_periodic_axes_are_the_plain_functions() {
    let mut rng = SplitMix64(5);
    let big = f64::from(MAX_PERIOD) + 1.0;
    for outside in [0.0, -3.0, 0.5, f64::NAN, f64::INFINITY, big] {
        for _ in 0..300 {
            let p = [0; 3].map(|_| rng.range(-1000.0, 1000.0));
            let t = rng.range(-10.0, 10.0);
            let period = [outside; 3];
            let noise = improved_noise3(p[0], p[1], p[2]);
            assert_eq!(periodic_noise3(p, period).to_bits(), noise.to_bits());
            let noise4 = improved_noise4(p[0], p[1], p[2], t);
            assert_eq!(
                periodic_noise4(p, t, [outside; 4]).to_bits(),
                noise4.to_bits()
            );
            for fp in [0.0, 0.02] {
                let turbulence = turbulence3_bandlimited(p, fp, &params(8));
                let periodic = periodic_fractal3(p, period, fp, &params(8), true);
                assert_eq!(periodic.to_bits(), turbulence.to_bits(), "{outside} {p:?}");
                let fbm = fbm4_bandlimited(p, t, fp, &params(8));
                let periodic = periodic_fractal4(p, t, [outside; 4], fp, &params(8), false);
                assert_eq!(periodic.to_bits(), fbm.to_bits(), "{outside} {p:?}");
            }
        }
    }
}

/// Inside the first period (cells 0 ..= P − 2 on every axis) periodic noise
/// is plain noise: the wrap only changes the last cell.
#[test]
fn inside_the_first_period_pnoise_is_noise() {
    let mut rng = SplitMix64(7);
    for _ in 0..2000 {
        let period = [period(&mut rng) + 1.0, period(&mut rng) + 1.0, 9.0];
        let p = period.map(|n| rng.range(0.0, n - 1.0));
        let plain = improved_noise3(p[0], p[1], p[2]);
        assert_eq!(
            periodic_noise3(p, period).to_bits(),
            plain.to_bits(),
            "{p:?} {period:?}"
        );
    }
}

/// The period is `floor(period)`; period 1 is a valid (if plain-looking)
/// lattice of one cell, continuous across its wrap.
#[test]
fn fractional_periods_floor_and_period_one_is_continuous() {
    let p = [0.3f64, 1.7, 2.2];
    assert_eq!(
        periodic_noise3(p, [4.9, 5.5, 6.01]).to_bits(),
        periodic_noise3(p, [4.0, 5.0, 6.0]).to_bits()
    );
    let one = [1.0; 3];
    let below = periodic_noise3([1.0 - 1e-9, 0.4, 0.6], one);
    let above = periodic_noise3([1.0, 0.4, 0.6], one);
    assert!((below - above).abs() < 1e-6, "{below} vs {above}");
}

/// Continuity across the wrap of a period that does not divide 256.
#[test]
fn periodic_noise_is_continuous_across_the_wrap() {
    let mut rng = SplitMix64(11);
    for _ in 0..500 {
        let (y, z) = (rng.range(0.0, 7.0), rng.range(0.0, 7.0));
        let period = [7.0, 7.0, 7.0];
        let below = periodic_noise3([7.0 - 1e-10, y, z], period);
        let at = periodic_noise3([7.0, y, z], period);
        assert!((below - at).abs() < 1e-8, "{below} vs {at}");
        let below = periodic_fractal3([7.0 - 1e-10, y, z], period, 0.0, &params(8), false);
        let at = periodic_fractal3([7.0, y, z], period, 0.0, &params(8), false);
        assert!((below - at).abs() < 1e-7, "{below} vs {at}");
    }
}

/// NaN or infinite coordinates give NaN; huge finite ones stay finite and
/// periodic (cells beyond 2^23 take the exact fmod path).
#[test]
fn extremes() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(periodic_noise3([bad, 0.5, 0.5], [8.0; 3]).is_nan());
        assert!(periodic_noise4([0.5, 0.5, 0.5], bad, [8.0; 4]).is_nan());
        assert!(periodic_fractal3([0.5, bad, 0.5], [8.0; 3], 0.0, &params(8), false).is_nan());
    }
    for huge in [1e9f32, 3.0e9, -7.5e12, 3.4e38] {
        let period = [6.0f32, 6.0, 6.0];
        let a = periodic_noise3([huge, 0.25, 0.5], period);
        assert!(a.is_finite(), "{huge}");
        // huge is an integer multiple of 2 at least; 6 · 2^k steps are exact.
        let step = 6.0 * (huge.abs() / 2f32.powi(23)).max(1.0).log2().ceil().exp2();
        let b = periodic_noise3([huge + step, 0.25, 0.5], period);
        assert_eq!(a.to_bits(), b.to_bits(), "{huge} + {step}");
        let t = periodic_fractal3([huge, 0.25, 0.5], period, 0.0, &params(8), true);
        assert!(t.is_finite(), "{huge}");
    }
    // f64: a cell far beyond 2^52.
    let far = 1.0e17f64;
    let a = periodic_noise3([far + 0.5, 0.25, 0.5], [10.0; 3]);
    assert!(a.is_finite());
}

/// Bit for bit, except that any NaN matches any NaN (the sign of a NaN
/// depends on operand order, which the compiler may swap).
fn same<R: Real>(batch: R, scalar: R) {
    let (b, s) = (batch.to_f64(), scalar.to_f64());
    assert!(
        b.to_bits() == s.to_bits() || (b.is_nan() && s.is_nan()),
        "{b} vs {s}"
    );
}

/// Runs `run` once on each batch dispatch path this CPU has (then back to
/// the detected one); returns how many ran.
fn on_every_dispatch_path(mut run: impl FnMut()) -> usize {
    let mut ran = 0;
    for path in [
        BatchDispatchPath::Portable,
        BatchDispatchPath::Sse41,
        BatchDispatchPath::Avx2,
        BatchDispatchPath::Avx512Vl,
    ] {
        if force_batch_dispatch_path(Some(path)) {
            run();
            ran += 1;
        }
    }
    force_batch_dispatch_path(None);
    ran
}

#[test]
fn batch_equals_scalar_on_every_dispatch_path() {
    // Lane indices address several parallel columns at once.
    #[allow(clippy::needless_range_loop)]
    fn check<R: Real>(n: usize, rng: &mut SplitMix64) {
        let lane = |rng: &mut SplitMix64, lo: f64, hi: f64| -> Vec<R> {
            (0..n).map(|_| R::from_f64(rng.range(lo, hi))).collect()
        };
        let mut points: [Vec<R>; 4] = core::array::from_fn(|_| lane(rng, -50.0, 50.0));
        // Extremes in some lanes: a cell beyond 2^23 (the vector kernel's
        // scalar fallback), NaN, infinity, the largest finite f32.
        let special = [1.0e9, f64::NAN, f64::NEG_INFINITY, 3.0e38, -8_388_607.5];
        for (k, &value) in special.iter().enumerate() {
            if 5 * k + 3 < n {
                points[k % 3][5 * k + 3] = R::from_f64(value);
            }
        }
        let periods: [Vec<R>; 4] = core::array::from_fn(|_| lane(rng, -2.0, 20.0));
        let footprints = lane(rng, 0.0, 0.05);
        let p3 = [&points[0][..], &points[1][..], &points[2][..]];
        let p4 = [
            &points[0][..],
            &points[1][..],
            &points[2][..],
            &points[3][..],
        ];
        let q3 = [&periods[0][..], &periods[1][..], &periods[2][..]];
        let q4 = [
            &periods[0][..],
            &periods[1][..],
            &periods[2][..],
            &periods[3][..],
        ];
        let at = |v: &[Vec<R>; 4], l: usize| [v[0][l], v[1][l], v[2][l], v[3][l]];
        let mut out = vec![R::ZERO; n];
        periodic_noise3_batch(p3, q3, &mut out);
        for l in 0..n {
            let (p, q) = (at(&points, l), at(&periods, l));
            let scalar = periodic_noise3([p[0], p[1], p[2]], [q[0], q[1], q[2]]);
            same(out[l], scalar);
        }
        periodic_noise4_batch(p4, q4, &mut out);
        for l in 0..n {
            let (p, q) = (at(&points, l), at(&periods, l));
            let scalar = periodic_noise4([p[0], p[1], p[2]], p[3], q);
            same(out[l], scalar);
        }
        for turbulence in [true, false] {
            for band in [None, Some(&footprints[..])] {
                let fp = |l: usize| band.map_or(R::ZERO, |f| f[l]);
                periodic_fractal3_batch(p3, q3, band, &params(7), turbulence, &mut out);
                for l in 0..n {
                    let (p, q) = (at(&points, l), at(&periods, l));
                    let scalar = periodic_fractal3(
                        [p[0], p[1], p[2]],
                        [q[0], q[1], q[2]],
                        fp(l),
                        &params(7),
                        turbulence,
                    );
                    same(out[l], scalar);
                }
                periodic_fractal4_batch(p4, q4, band, &params(7), turbulence, &mut out);
                for l in 0..n {
                    let (p, q) = (at(&points, l), at(&periods, l));
                    let scalar = periodic_fractal4(
                        [p[0], p[1], p[2]],
                        p[3],
                        q,
                        fp(l),
                        &params(7),
                        turbulence,
                    );
                    same(out[l], scalar);
                }
            }
        }
    }
    let mut rng = SplitMix64(13);
    on_every_dispatch_path(|| {
        for n in [0, 1, 7, 8, 9, 17, 64, 65] {
            check::<f32>(n, &mut rng);
            check::<f64>(n, &mut rng);
        }
    });
}

/// The analytic partials (what AD bump uses) against central differences
/// in f64, and the value bit-identical to the plain function's.
#[test]
fn analytic_partials_match_central_differences() {
    let mut rng = SplitMix64(17);
    let h = 1e-6;
    for _ in 0..300 {
        let p = [0; 3].map(|_| rng.range(-20.0, 20.0));
        let t = rng.range(-5.0, 5.0);
        let period = [5.0, 6.0, 7.0];
        let period4 = [5.0, 6.0, 7.0, 3.0];
        let (value, grad) = periodic_noise3_with_gradient(p, period);
        assert_eq!(value.to_bits(), periodic_noise3(p, period).to_bits());
        let (value4, grad4) = periodic_noise4_with_gradient(p, t, period4);
        assert_eq!(value4.to_bits(), periodic_noise4(p, t, period4).to_bits());
        let (fractal, fractal_grad) =
            periodic_fractal3_with_gradient(p, period, 0.0, &params(4), false);
        assert_eq!(
            fractal.to_bits(),
            periodic_fractal3(p, period, 0.0, &params(4), false).to_bits()
        );
        let (fractal4, fractal4_grad) =
            periodic_fractal4_with_gradient(p, t, period4, 0.01, &params(4), true);
        let v = periodic_fractal4(p, t, period4, 0.01, &params(4), true);
        assert_eq!(fractal4.to_bits(), v.to_bits());
        for axis in 0..4 {
            let mut plus = [p[0], p[1], p[2], t];
            let mut minus = plus;
            plus[axis] += h;
            minus[axis] -= h;
            let p3 = |q: [f64; 4]| [q[0], q[1], q[2]];
            let diff4 = (periodic_noise4(p3(plus), plus[3], period4)
                - periodic_noise4(p3(minus), minus[3], period4))
                / (2.0 * h);
            assert!((diff4 - grad4[axis]).abs() < 1e-5, "noise4 axis {axis}");
            let diff = (periodic_fractal4(p3(plus), plus[3], period4, 0.01, &params(4), true)
                - periodic_fractal4(p3(minus), minus[3], period4, 0.01, &params(4), true))
                / (2.0 * h);
            // |turbulence| has kinks where an octave crosses 0.
            if diff.abs() < 50.0 {
                assert!((diff - fractal4_grad[axis]).abs() < 1e-3 || diff.abs() > 20.0);
            }
            if axis < 3 {
                let diff = (periodic_noise3(p3(plus), period) - periodic_noise3(p3(minus), period))
                    / (2.0 * h);
                assert!((diff - grad[axis]).abs() < 1e-5, "noise3 axis {axis}");
                let diff = (periodic_fractal3(p3(plus), period, 0.0, &params(4), false)
                    - periodic_fractal3(p3(minus), period, 0.0, &params(4), false))
                    / (2.0 * h);
                assert!((diff - fractal_grad[axis]).abs() < 1e-4, "fbm axis {axis}");
            }
        }
    }
}

/// Octave periods above `MAX_PERIOD` (a base period near 2^16 doubled):
/// the octave-major batch hands them to the vector kernel as lattice
/// periods, not as a script's periods to normalise (which would turn them
/// into 256), so the batch still equals the scalar sum bit for bit, on
/// every path, f32 and f64.
#[test]
fn periodic_fractal_batch_keeps_octave_periods_beyond_max_period() {
    fn check<R: Real>(to_bits: impl Fn(R) -> u64) {
        let mut rng = SplitMix64(29);
        let n = 70;
        let lane = |rng: &mut SplitMix64, lo: f64, hi: f64| -> Vec<R> {
            (0..n).map(|_| R::from_f64(rng.range(lo, hi))).collect()
        };
        let points: [Vec<R>; 3] = core::array::from_fn(|_| lane(&mut rng, -70_000.0, 70_000.0));
        let periods: [Vec<R>; 3] =
            core::array::from_fn(|_| lane(&mut rng, 40_000.0, f64::from(MAX_PERIOD)));
        let p = [&points[0][..], &points[1][..], &points[2][..]];
        let q = [&periods[0][..], &periods[1][..], &periods[2][..]];
        let mut out = vec![R::ZERO; n];
        periodic_fractal3_batch(p, q, None, &params(6), true, &mut out);
        for l in 0..n {
            let scalar = periodic_fractal3(
                [p[0][l], p[1][l], p[2][l]],
                [q[0][l], q[1][l], q[2][l]],
                R::ZERO,
                &params(6),
                true,
            );
            assert_eq!(to_bits(out[l]), to_bits(scalar), "lane {l}");
        }
    }
    let ran = on_every_dispatch_path(|| {
        check::<f32>(|x| u64::from(x.to_bits()));
        check::<f64>(f64::to_bits);
    });
    assert!(ran >= 1, "no dispatch path ran");
}

/// A period the same in every lane (what a script's constant period gives
/// the VM) takes the vector kernel's once-per-call wrap: a power of two by
/// the cell's low bits, any other by a reciprocal and two corrections. Both
/// against the scalar functions, bit for bit, on cells next to multiples
/// of the period up to 2^23 (where a quotient one off must be corrected),
/// with one axis per lane in some calls, for noise and the fractal sums.
#[test]
fn uniform_period_batches_equal_scalar() {
    #[allow(clippy::needless_range_loop)]
    fn check<R: Real>(period: f64, rng: &mut SplitMix64) {
        let n = 67;
        let whole = period.floor();
        let base = if (1.0..=f64::from(MAX_PERIOD)).contains(&whole) {
            whole
        } else {
            256.0
        };
        // Near a multiple k·P of the (lattice) period, k up to 2^23 / P,
        // either sign; a few lanes far beyond, at ±2^23 or NaN.
        let lane = |rng: &mut SplitMix64| -> R {
            let k = (rng.range(-1.0, 1.0) * 8_388_608.0 / base).trunc();
            let v = match rng.next_u64() % 8 {
                0 => rng.range(-50.0, 50.0),
                1 => 8_388_607.5 * rng.range(-1.0, 1.0).signum(),
                _ => k * base + rng.range(-1.5, 1.5),
            };
            R::from_f64(v)
        };
        let mut points: [Vec<R>; 3] = core::array::from_fn(|_| (0..n).map(|_| lane(rng)).collect());
        points[1][9] = R::from_f64(f64::NAN);
        points[2][20] = R::from_f64(-8_388_608.25);
        let uniform = vec![R::from_f64(period); n];
        let mixed: Vec<R> = (0..n)
            .map(|l| R::from_f64(period + (l % 3) as f64))
            .collect();
        let p = [&points[0][..], &points[1][..], &points[2][..]];
        let footprints: Vec<R> = (0..n).map(|_| R::from_f64(rng.range(0.0, 0.05))).collect();
        for q in [[&uniform[..]; 3], [&uniform[..], &mixed[..], &uniform[..]]] {
            let at = |l: usize| ([p[0][l], p[1][l], p[2][l]], [q[0][l], q[1][l], q[2][l]]);
            let mut out = vec![R::ZERO; n];
            periodic_noise3_batch(p, q, &mut out);
            for l in 0..n {
                let (pl, ql) = at(l);
                same(out[l], periodic_noise3(pl, ql));
            }
            for band in [None, Some(&footprints[..])] {
                periodic_fractal3_batch(p, q, band, &params(7), true, &mut out);
                for l in 0..n {
                    let (pl, ql) = at(l);
                    let fp = band.map_or(R::ZERO, |f| f[l]);
                    same(out[l], periodic_fractal3(pl, ql, fp, &params(7), true));
                }
            }
        }
    }
    let mut rng = SplitMix64(41);
    let periods = [
        1.0,
        2.0,
        3.0,
        5.0,
        7.9,
        16.0,
        40.0,
        255.0,
        256.0,
        300.0,
        4096.0,
        49_999.0,
        65_536.0,
        65_537.0,
        0.0,
        -3.0,
        f64::NAN,
    ];
    on_every_dispatch_path(|| {
        for &period in &periods {
            check::<f32>(period, &mut rng);
            check::<f64>(period, &mut rng);
        }
    });
}
