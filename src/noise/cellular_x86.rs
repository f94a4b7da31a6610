//! The 3D cellular search (`cellular.rs`) for 8 f32 lanes in AVX2
//! registers: the F1 and F2 keys of the 27 neighbour cells.
//!
//! The same definition as the portable lane kernel, operation for
//! operation (no FMA; the same order of additions in each key), so the two
//! agree bit for bit. Two things differ, neither visible in the result:
//!
//! - **The cell hash is hoisted per axis.** A cell's hash is
//!   `mix(mix(mix(seed ^ x) ^ y) ^ z)`, so the 3 x-prefixes and 9
//!   xy-prefixes are shared by the 27 cells (3 + 9 + 27 mixes instead of
//!   81); each cell then takes the three mixes of its point's offsets.
//! - **The visiting order** is x outermost (the prefixes' order), not x
//!   fastest. F1 and F2 are the smallest and second smallest key of the 27
//!   (duplicates counted), whatever the order; only *which* neighbour
//!   holds them depends on it, and the ids and points that need that take
//!   the portable path.
//!
//! The kernel reads the neighbour table (`[axis][offset + 1][lane]`, already
//! wrapped for the periodic forms), so periodic and plain searches share it.

#[cfg(target_arch = "x86_64")]
use core::arch::x86_64::*;

// This file imports nothing from `cellular.rs` (which calls it): the hash
// constants and the metric come in as arguments.

/// The hash's constants: the seed and the three offset salts.
#[derive(Clone, Copy)]
pub(super) struct HashConstants {
    pub seed: u32,
    pub salts: [u32; 3],
}

/// The metrics, numbered as `CellMetric::ALL` is.
pub(super) const EUCLIDEAN: u8 = 0;
pub(super) const MANHATTAN: u8 = 1;
pub(super) const CHEBYSHEV: u8 = 2;

/// `lowbias32` on 8 lanes (the scalar `cellular::mix`).
#[inline(always)]
unsafe fn mix8(x: __m256i) -> __m256i {
    // SAFETY (all intrinsics below): the caller is compiled with AVX2.
    unsafe {
        let x = _mm256_xor_si256(x, _mm256_srli_epi32(x, 16));
        let x = _mm256_mullo_epi32(x, _mm256_set1_epi32(0x7feb_352d_u32 as i32));
        let x = _mm256_xor_si256(x, _mm256_srli_epi32(x, 15));
        let x = _mm256_mullo_epi32(x, _mm256_set1_epi32(0x846c_a68b_u32 as i32));
        _mm256_xor_si256(x, _mm256_srli_epi32(x, 16))
    }
}

/// The metric's key of the offset `d` (see `cellular::Metric::key`).
#[inline(always)]
unsafe fn key8<const METRIC: u8>(d: [__m256; 3]) -> __m256 {
    unsafe {
        let abs = |x: __m256| _mm256_andnot_ps(_mm256_set1_ps(-0.0), x);
        match METRIC {
            EUCLIDEAN => {
                let k = _mm256_mul_ps(d[0], d[0]);
                let k = _mm256_add_ps(k, _mm256_mul_ps(d[1], d[1]));
                _mm256_add_ps(k, _mm256_mul_ps(d[2], d[2]))
            }
            MANHATTAN => _mm256_add_ps(_mm256_add_ps(abs(d[0]), abs(d[1])), abs(d[2])),
            // `if a > k { a } else { k }` is MAXPS(a, k) exactly (its
            // "first operand if greater, else the second").
            _ => _mm256_max_ps(abs(d[2]), _mm256_max_ps(abs(d[1]), abs(d[0]))),
        }
    }
}

// i, j, k index the neighbour table and the offsets alike.
#[allow(clippy::needless_range_loop)]
#[target_feature(enable = "avx2")]
unsafe fn keys8_metric<const METRIC: u8>(
    hash: HashConstants,
    table: &[[[u32; 8]; 3]; 3],
    frac: &[[f32; 8]; 3],
    jitter: &[f32; 8],
) -> ([f32; 8], [f32; 8]) {
    // SAFETY: AVX2 is enabled for this function; loads and stores are
    // unaligned ones of whole 8-lane arrays.
    unsafe {
        let load_u = |row: &[u32; 8]| _mm256_loadu_si256(row.as_ptr().cast());
        let frac = frac.map(|f| _mm256_loadu_ps(f.as_ptr()));
        let jitter = _mm256_loadu_ps(jitter.as_ptr());
        let half = _mm256_set1_ps(0.5);
        let scale = _mm256_set1_ps(1.0 / 16_777_216.0);
        let salt = hash.salts.map(|s| _mm256_set1_epi32(s as i32));
        let offsets = [-1.0f32, 0.0, 1.0].map(|o| _mm256_set1_ps(o));
        let mut key1 = _mm256_set1_ps(f32::INFINITY);
        let mut key2 = key1;
        let seed = _mm256_set1_epi32(hash.seed as i32);
        for i in 0..3 {
            let hx = mix8(_mm256_xor_si256(seed, load_u(&table[0][i])));
            for j in 0..3 {
                let hxy = mix8(_mm256_xor_si256(hx, load_u(&table[1][j])));
                for k in 0..3 {
                    let h = mix8(_mm256_xor_si256(hxy, load_u(&table[2][k])));
                    let axis = |a: usize, o: usize| {
                        let bits = _mm256_srli_epi32(mix8(_mm256_xor_si256(h, salt[a])), 8);
                        let r = _mm256_mul_ps(_mm256_cvtepi32_ps(bits), scale);
                        let q = _mm256_add_ps(half, _mm256_mul_ps(jitter, _mm256_sub_ps(r, half)));
                        _mm256_sub_ps(frac[a], _mm256_add_ps(offsets[o], q))
                    };
                    let key = key8::<METRIC>([axis(0, i), axis(1, j), axis(2, k)]);
                    let closer = _mm256_cmp_ps(key, key1, _CMP_LT_OQ);
                    let nearer = _mm256_cmp_ps(key, key2, _CMP_LT_OQ);
                    key2 = _mm256_blendv_ps(_mm256_blendv_ps(key2, key, nearer), key1, closer);
                    key1 = _mm256_blendv_ps(key1, key, closer);
                }
            }
        }
        let mut out1 = [0.0f32; 8];
        let mut out2 = [0.0f32; 8];
        _mm256_storeu_ps(out1.as_mut_ptr(), key1);
        _mm256_storeu_ps(out2.as_mut_ptr(), key2);
        (out1, out2)
    }
}

/// The F1 and F2 keys (squared for Euclidean) of 8 lanes under `metric`
/// (one of the constants above): `table` the neighbour cells `[axis][offset
/// + 1][lane]`, `frac` the point's fractions, `jitter` already clamped.
///
/// # Safety
/// The CPU must support AVX2.
#[inline]
pub(super) unsafe fn keys8(
    metric: u8,
    hash: HashConstants,
    table: &[[[u32; 8]; 3]; 3],
    frac: &[[f32; 8]; 3],
    jitter: &[f32; 8],
) -> ([f32; 8], [f32; 8]) {
    // SAFETY: the caller guarantees AVX2.
    unsafe {
        match metric {
            EUCLIDEAN => keys8_metric::<EUCLIDEAN>(hash, table, frac, jitter),
            MANHATTAN => keys8_metric::<MANHATTAN>(hash, table, frac, jitter),
            _ => keys8_metric::<CHEBYSHEV>(hash, table, frac, jitter),
        }
    }
}
