//! The mean of |noise| over random points of one period, measured by the
//! test of the constants (`noise_properties.rs`) and by the study that
//! printed them (`benches/noise_statistics_study.rs`).

use super::rng::SplitMix64;
use texl::noise::{NoiseBasis, basis_noise3, basis_noise4};

/// Mean |noise| of `basis` in 3D at `n_samples` points uniform in
/// [0, 256)³, drawn from `seed`.
pub fn mean_abs3(basis: NoiseBasis, n_samples: usize, seed: u64) -> f64 {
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

/// Mean |noise| of `basis` in 4D at `n_samples` points uniform in
/// [0, 256)⁴, drawn from `seed`.
pub fn mean_abs4(basis: NoiseBasis, n_samples: usize, seed: u64) -> f64 {
    let mut rng = SplitMix64(seed);
    let mut sum = 0.0;
    for _ in 0..n_samples {
        let p: [f64; 4] = std::array::from_fn(|_| rng.range(0.0, 256.0));
        sum += basis_noise4(basis, p[0], p[1], p[2], p[3]).abs();
    }
    sum / n_samples as f64
}
