//! Studies of the noise bases' statistics, which print the constants and
//! bounds the library documents (`noise::basis`) and the tests check
//! (`tests/noise_properties.rs`). Not a benchmark: a program run by
//!
//! ```sh
//! cargo bench --bench noise_statistics_study              # both, about 50 s
//! cargo bench --bench noise_statistics_study -- mean_abs  # or max_abs
//! ```

#[path = "../tests/common/mod.rs"]
mod common;

use common::noise_statistics::{mean_abs3, mean_abs4};
use common::rng::SplitMix64;
use texl::noise::{NoiseBasis, basis_noise3, basis_noise4};

/// Prints the mean |noise| per basis in 3D and 4D (10^7 points each), and
/// the largest |noise| of the 3D points: the constants band-limited sums
/// put in for dropped octaves (`NoiseBasis::mean_abs`, `mean_abs4`).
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
/// (the documented measured bounds).
fn measure_max_abs() {
    for basis in NoiseBasis::ALL {
        let (max3, at3) = search_max(|p: [f64; 3]| basis_noise3(basis, p[0], p[1], p[2]));
        let (max4, at4) = search_max(|p: [f64; 4]| basis_noise4(basis, p[0], p[1], p[2], p[3]));
        println!("{basis:?}: max |noise| 3D = {max3:.6} at {at3:?}; 4D = {max4:.6} at {at4:?}");
    }
}

fn main() {
    // `cargo bench` passes `--bench`; any other argument names the studies to run.
    let chosen: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let studies: [(&str, fn()); 2] = [("mean_abs", measure_mean_abs), ("max_abs", measure_max_abs)];
    for (name, study) in studies {
        if chosen.is_empty() || chosen.iter().any(|c| c == name) {
            study();
        }
    }
}
