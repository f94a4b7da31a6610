//! Batch == scalar, bit for bit, for every batch function, both precisions,
//! lengths around every SIMD width and chunk size, and inputs that include
//! extremes. (The batch functions take the fastest path this CPU has; the
//! result must not depend on it.) `every_dispatch_path_*` force each path
//! (portable, SSE4.1, AVX2, AVX2 + AVX-512VL) through the hidden hook
//! `force_batch_dispatch_path` and check that they agree bit for bit.
//! `every_basis_kernel_equals_its_scalar_function_*` check each basis's
//! kernels (the SIMD ones on the AVX2 paths) against the scalar functions
//! by name, on lattice points, their one-ulp neighbours, and huge, tiny,
//! NaN and infinite coordinates.

mod common;

use common::rng::SplitMix64;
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

/// Around every vector width (4 f64, 8 f32 lanes; 16 per AVX-512VL
/// iteration) and the fractal chunk (64).
const LENGTHS: [usize; 16] = [0, 1, 3, 4, 7, 8, 9, 15, 16, 17, 24, 25, 63, 64, 65, 200];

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
            lattice: NoiseLattice::Perlin,
        },
        FractalParams {
            max_octaves: 4,
            basis: NoiseBasis::ValueCubic,
            lattice: NoiseLattice::Long,
            ..FractalParams::default()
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

/// Spline parameters: random in and around [0, 1], the segment borders of
/// `n_segments` and their one-ulp neighbours, the clamps' edges, signed
/// zeros, NaN and ±∞.
fn spline_parameters<R: Real>(rng: &mut SplitMix64, n_segments: usize, n: usize) -> Vec<R> {
    let mut special: Vec<R> = [
        0.0,
        -0.0,
        1.0,
        -1e-30,
        1e-30,
        1.0 + 1e-7,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e30,
    ]
    .map(R::from_f64)
    .to_vec();
    for k in 1..n_segments.max(1) {
        let border = k as f64 / n_segments as f64;
        special.extend([
            R::from_f64(border),
            ulp_neighbour(border, true),
            ulp_neighbour(border, false),
        ]);
    }
    (0..n)
        .map(|i| {
            if i % 3 == 1 {
                special[(rng.next_u64() % special.len() as u64) as usize]
            } else {
                R::from_f64(rng.range(-0.1, 1.1))
            }
        })
        .collect()
}

/// The constant-knot spline batches (the VM's `spline` with literal knots)
/// on every path, every knot count from 0 (the scalar special cases) to 11
/// (f32: up to 8 knots in a register, more gathered),
/// against the scalar functions lane by lane.
fn spline_batches_equal_scalar<R: Real>(seed: u64) {
    let mut rng = SplitMix64(seed);
    let mut checked = 0;
    on_every_path(|path| {
        for n_knots in 0..12 {
            let knots: Vec<R> = (0..n_knots)
                .map(|_| R::from_f64(rng.range(-2.0, 2.0)))
                .collect();
            for n in LENGTHS {
                let ts = spline_parameters::<R>(&mut rng, n_knots.max(4) - 3, n);
                let mut out = vec![R::ZERO; n];
                spline_catmull_rom_batch(&ts, &knots, &mut out);
                let what = format!("catmull-rom, {n_knots} knots, {}", path.name());
                assert_bits_equal(&out, |i| spline_catmull_rom(ts[i], &knots), &what);
                let ts = spline_parameters::<R>(&mut rng, n_knots.max(2) - 1, n);
                spline_linear_batch(&ts, &knots, &mut out);
                let what = format!("linear, {n_knots} knots, {}", path.name());
                assert_bits_equal(&out, |i| spline_linear(ts[i], &knots), &what);
                checked += 1;
            }
        }
    });
    assert!(checked >= 12 * LENGTHS.len());
}

#[test]
fn spline_batches_equal_the_scalar_splines_on_every_path_f32() {
    spline_batches_equal_scalar::<f32>(31);
}

#[test]
fn spline_batches_equal_the_scalar_splines_on_every_path_f64() {
    spline_batches_equal_scalar::<f64>(32);
}

/// `v`'s neighbour one ulp away in the direction of `up` (`v` finite and
/// non-zero), in the precision of `R`. (Bit arithmetic: `next_up` needs a
/// newer Rust than the crate's MSRV.)
fn ulp_neighbour<R: Real>(v: f64, up: bool) -> R {
    let away_from_zero = up == (v > 0.0);
    if R::NAME == "f32" {
        let bits = (v as f32).to_bits();
        R::from_f64(f32::from_bits(if away_from_zero { bits + 1 } else { bits - 1 }) as f64)
    } else {
        let bits = v.to_bits();
        R::from_f64(f64::from_bits(if away_from_zero {
            bits + 1
        } else {
            bits - 1
        }))
    }
}

/// Coordinates that stress a kernel's lattice arithmetic: lattice points
/// (noise there is the lattice value, or 0 for gradient noise) and their
/// one-ulp neighbours on both sides (the floor and the wrap at 256 change
/// there), cell offsets, signed zeros, denormals, values past 2^24, 2^31
/// and 2^53 (where the reference's `(int)` cast would saturate), the f32
/// range's edge, NaN and ±∞ — mixed with ordinary points, each coordinate
/// drawn independently.
fn lattice_and_extreme_points<R: Real>(rng: &mut SplitMix64, n: usize) -> Vec<R> {
    const LATTICE: [f64; 15] = [
        -512.0, -257.0, -256.0, -255.0, -2.0, -1.0, 1.0, 2.0, 127.0, 255.0, 256.0, 257.0, 511.0,
        1000.0, 65_536.0,
    ];
    const SPECIAL: [f64; 28] = [
        0.0,
        -0.0,
        0.5,
        -0.5,
        0.25,
        255.75,
        -255.25,
        5e-324,
        -5e-324,
        1e-40,
        -1.4e-45,
        1e-300,
        16_777_215.0,
        16_777_216.0,
        16_777_218.0,
        2_147_483_648.0,
        -2_147_483_649.0,
        2.5e9,
        1e12,
        -1e12,
        9_007_199_254_740_992.0,
        9_007_199_254_740_994.0,
        3.4e38,
        -3.4e38,
        1e300,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    (0..n)
        .map(|_| {
            let pick = |len: usize, rng: &mut SplitMix64| (rng.next_u64() % len as u64) as usize;
            match rng.next_u64() % 5 {
                0 => R::from_f64(LATTICE[pick(LATTICE.len(), rng)]),
                1 => {
                    let v = LATTICE[pick(LATTICE.len(), rng)];
                    ulp_neighbour::<R>(v, rng.next_u64() % 2 == 0)
                }
                2 => R::from_f64(SPECIAL[pick(SPECIAL.len(), rng)]),
                _ => R::from_f64(rng.range(-300.0, 300.0)),
            }
        })
        .collect()
}

/// Each basis's batch against its scalar function, called by name, on
/// every dispatch path.
fn basis_kernels_equal_scalar<R: Real>(seed: u64) {
    const N: usize = 2001; // odd: every kernel runs its vector loop and a tail
    let mut rng = SplitMix64(seed);
    let (xs, ys, zs, ts) = (
        lattice_and_extreme_points::<R>(&mut rng, N),
        lattice_and_extreme_points::<R>(&mut rng, N),
        lattice_and_extreme_points::<R>(&mut rng, N),
        lattice_and_extreme_points::<R>(&mut rng, N),
    );
    type Scalar3<R> = fn(R, R, R) -> R;
    type Scalar4<R> = fn(R, R, R, R) -> R;
    let bases: [(NoiseBasis, Scalar3<R>, Scalar4<R>); 4] = [
        (
            NoiseBasis::ValueLinear,
            value_noise3_linear,
            value_noise4_linear,
        ),
        // There is no 4D tricubic value noise: the basis falls back to
        // quadrilinear (`basis_noise4`).
        (
            NoiseBasis::ValueCubic,
            value_noise3_cubic,
            value_noise4_linear,
        ),
        (
            NoiseBasis::GradientCubicFade,
            gradient_noise3_cubic_fade,
            gradient_noise4_cubic_fade,
        ),
        (
            NoiseBasis::GradientQuintic,
            improved_noise3,
            improved_noise4,
        ),
    ];
    let mut out = [R::ZERO; N];
    on_every_path(|path| {
        for (basis, scalar3, scalar4) in bases {
            for n in [N, 16, 9] {
                let what = format!("{basis:?} on {} ({n} lanes)", path.name());
                let out = &mut out[..n];
                basis_noise3_batch(basis, &xs[..n], &ys[..n], &zs[..n], out);
                assert_bits_equal(out, |i| scalar3(xs[i], ys[i], zs[i]), &format!("3D {what}"));
                basis_noise4_batch(basis, &xs[..n], &ys[..n], &zs[..n], &ts[..n], out);
                assert_bits_equal(
                    out,
                    |i| scalar4(xs[i], ys[i], zs[i], ts[i]),
                    &format!("4D {what}"),
                );
            }
        }
    });
}

#[test]
fn every_basis_kernel_equals_its_scalar_function_on_lattice_and_extreme_points_f32() {
    basis_kernels_equal_scalar::<f32>(31);
}

#[test]
fn every_basis_kernel_equals_its_scalar_function_on_lattice_and_extreme_points_f64() {
    basis_kernels_equal_scalar::<f64>(32);
}

/// At lattice points value noise is exactly the hashed lattice value
/// (`hash · 2/255 − 1`, so a multiple of 2/255 offset by −1) and gradient
/// noise is exactly 0, on every path: a check of the kernels' corner
/// values that does not go through the scalar functions.
#[test]
fn batch_noise_at_lattice_points_is_the_lattice_value_or_zero() {
    let lattice: Vec<f64> = (-300..300).map(f64::from).collect();
    let n = lattice.len();
    let mut rng = SplitMix64(41);
    let mut shuffled = || -> Vec<f64> {
        (0..n)
            .map(|_| lattice[(rng.next_u64() % n as u64) as usize])
            .collect()
    };
    let (xs, ys, zs, ts) = (shuffled(), shuffled(), shuffled(), shuffled());
    let mut out = vec![0.0f64; n];
    on_every_path(|path| {
        for basis in NoiseBasis::ALL {
            let what = format!("{basis:?} on {}", path.name());
            basis_noise3_batch(basis, &xs, &ys, &zs, &mut out);
            check_lattice_values(basis, &out, &format!("3D {what}"));
            basis_noise4_batch(basis, &xs, &ys, &zs, &ts, &mut out);
            check_lattice_values(basis, &out, &format!("4D {what}"));
        }
    });
}

fn check_lattice_values(basis: NoiseBasis, out: &[f64], what: &str) {
    let mut hashes_seen = std::collections::BTreeSet::new();
    for (i, &v) in out.iter().enumerate() {
        match basis {
            NoiseBasis::GradientCubicFade | NoiseBasis::GradientQuintic => {
                assert_eq!(v, 0.0, "{what} lane {i}")
            }
            NoiseBasis::ValueLinear | NoiseBasis::ValueCubic => {
                let hash = (v + 1.0) * 127.5;
                assert!(
                    (hash - hash.round()).abs() < 1e-9 && (0.0..=255.0).contains(&hash),
                    "{what} lane {i}: {v} is not a lattice value"
                );
                hashes_seen.insert(hash.round() as u32);
            }
        }
    }
    // 600 random lattice points hash to many distinct values (a kernel that
    // read one table entry for every lane would give one).
    if matches!(basis, NoiseBasis::ValueLinear | NoiseBasis::ValueCubic) {
        assert!(
            hashes_seen.len() > 150,
            "{what}: {} distinct",
            hashes_seen.len()
        );
    }
}

/// Rows of nearby points, as a slice's or a tile's samples: at the coarse
/// octaves all 8 lanes of a vector share their lattice cell (the kernels
/// look that cell's hashes up once), at the fine ones they straddle cell
/// borders, and `offsets` puts some rows across the 256-cell wrap and at
/// negative cells.
fn coherent_rows<R: Real>(rng: &mut SplitMix64, n: usize) -> [Vec<R>; 3] {
    let offsets = [0.0, 255.99, -0.01, -256.0 * 3.0 + 0.4, 1e6 + 0.5];
    let origin = offsets[(rng.next_u64() % offsets.len() as u64) as usize];
    let step = [1e-4, 2.5 / 1024.0, 0.05, 0.4][(rng.next_u64() % 4) as usize];
    let (y, z) = (rng.range(-3.0, 3.0), rng.range(-3.0, 3.0));
    let xs = (0..n)
        .map(|i| R::from_f64(origin + step * i as f64))
        .collect();
    // Every other row varies y too, more slowly.
    let dy = if rng.next_u64() % 2 == 0 {
        0.0
    } else {
        step / 8.0
    };
    let ys = (0..n).map(|i| R::from_f64(y + dy * i as f64)).collect();
    [xs, ys, vec![R::from_f64(z); n]]
}

fn coherent_batches_equal_scalar<R: Real>(seed: u64) {
    let mut rng = SplitMix64(seed);
    let band_limited = FractalParams::default();
    let cubic = FractalParams {
        basis: NoiseBasis::GradientCubicFade,
        ..FractalParams::default()
    };
    on_every_path(|path| {
        for row in 0..24 {
            let n = [64, 200, 17][row % 3];
            let [xs, ys, zs] = coherent_rows::<R>(&mut rng, n);
            let ws = vec![R::from_f64([0.0, 2.5 / 1024.0, 0.01][row % 3]); n];
            let mut out = vec![R::ZERO; n];
            let what = |name: &str| format!("{name}, coherent row {row} on {}", path.name());
            for basis in NoiseBasis::ALL {
                basis_noise3_batch(basis, &xs, &ys, &zs, &mut out);
                let scalar = |i: usize| basis_noise3(basis, xs[i], ys[i], zs[i]);
                assert_bits_equal(&out, scalar, &what(&format!("{basis:?}")));
            }
            let p = |i: usize| [xs[i], ys[i], zs[i]];
            for params in [&band_limited, &cubic] {
                turbulence3_bandlimited_batch(&xs, &ys, &zs, &ws, params, &mut out);
                let scalar = |i| turbulence3_bandlimited(p(i), ws[i], params);
                assert_bits_equal(&out, scalar, &what("turbulence3_bandlimited"));
                fbm3_batch(&xs, &ys, &zs, params, &mut out);
                assert_bits_equal(&out, |i| fbm3(p(i), params), &what("fbm3"));
            }
        }
    });
}

#[test]
fn batches_of_nearby_points_equal_the_scalar_forms_on_every_path_f32() {
    coherent_batches_equal_scalar::<f32>(41);
}

#[test]
fn batches_of_nearby_points_equal_the_scalar_forms_on_every_path_f64() {
    coherent_batches_equal_scalar::<f64>(42);
}
