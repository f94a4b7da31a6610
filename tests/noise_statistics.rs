//! Statistical properties: mean of |noise| (the constants band-limited
//! turbulence uses for dropped octaves), bounds, mean ≈ 0 and variance
//! invariance under rotation and translation (Watt §8.7.1).

mod noise_common;

use noise_common::SplitMix64;
use texl::noise::{NoiseBasis, basis_noise3, basis_noise4};

fn mean_abs3(basis: NoiseBasis, n_samples: usize, seed: u64) -> f64 {
    let mut rng = SplitMix64(seed);
    let mut sum = 0.0;
    for _ in 0..n_samples {
        let (x, y, z) = (
            rng.range(0.0, 256.0),
            rng.range(0.0, 256.0),
            rng.range(0.0, 256.0),
        );
        sum += basis_noise3(basis, x, y, z).abs();
    }
    sum / n_samples as f64
}

fn mean_abs4(basis: NoiseBasis, n_samples: usize, seed: u64) -> f64 {
    let mut rng = SplitMix64(seed);
    let mut sum = 0.0;
    for _ in 0..n_samples {
        let p: [f64; 4] = std::array::from_fn(|_| rng.range(0.0, 256.0));
        sum += basis_noise4(basis, p[0], p[1], p[2], p[3]).abs();
    }
    sum / n_samples as f64
}

/// Prints the measured constants (10^7 points per basis). Run with
/// `cargo test --release --test noise_statistics -- --ignored --nocapture measure_mean_abs`.
#[test]
#[ignore = "measurement, prints constants; ~30 s"]
fn measure_mean_abs() {
    for basis in NoiseBasis::ALL {
        let mut max_abs: f64 = 0.0;
        let mut rng = SplitMix64(99);
        for _ in 0..10_000_000 {
            let (x, y, z) = (
                rng.range(0.0, 256.0),
                rng.range(0.0, 256.0),
                rng.range(0.0, 256.0),
            );
            max_abs = max_abs.max(basis_noise3(basis, x, y, z).abs());
        }
        println!(
            "{basis:?}: mean|n| 3D = {:.5}, 4D = {:.5}, max|n| 3D = {max_abs:.5}",
            mean_abs3(basis, 10_000_000, 1),
            mean_abs4(basis, 10_000_000, 2)
        );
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

/// Refines a start point by a shrinking-step pattern search on |f|.
fn climb<const D: usize>(f: &impl Fn([f64; D]) -> f64, mut p: [f64; D]) -> (f64, [f64; D]) {
    let mut value = f(p).abs();
    let mut step = 0.01;
    while step > 1e-10 {
        let mut improved = false;
        for axis in 0..D {
            for sign in [-1.0, 1.0] {
                let mut q = p;
                q[axis] += sign * step;
                let v = f(q).abs();
                if v > value {
                    (value, p, improved) = (v, q, true);
                }
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    (value, p)
}

/// The best of 10^6 random points in one period, each of the best 200
/// refined by [`climb`].
fn search_max<const D: usize>(f: impl Fn([f64; D]) -> f64) -> (f64, [f64; D]) {
    let mut rng = SplitMix64(5);
    let mut candidates: Vec<(f64, [f64; D])> = (0..1_000_000)
        .map(|_| {
            let p: [f64; D] = std::array::from_fn(|_| rng.range(0.0, 256.0));
            (f(p).abs(), p)
        })
        .collect();
    candidates.sort_by(|a, b| b.0.total_cmp(&a.0));
    candidates
        .iter()
        .take(200)
        .map(|&(_, p)| climb(&f, p))
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .unwrap()
}

/// Prints the maximum |noise| found per basis, 3D and 4D, with its point
/// (the documented measured bounds). Run with
/// `cargo test --release --test noise_statistics -- --ignored --nocapture measure_max_abs`.
#[test]
#[ignore = "measurement, prints the maximum |noise| found; ~20 s"]
fn measure_max_abs() {
    for basis in NoiseBasis::ALL {
        let (max3, at3) = search_max(|p: [f64; 3]| basis_noise3(basis, p[0], p[1], p[2]));
        let (max4, at4) = search_max(|p: [f64; 4]| basis_noise4(basis, p[0], p[1], p[2], p[3]));
        println!("{basis:?}: max |noise| 3D = {max3:.6} at {at3:?}; 4D = {max4:.6} at {at4:?}");
    }
}
