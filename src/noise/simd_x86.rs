//! Hand-vectorised AVX2 kernels for every noise basis, 3D and 4D, in f32 × 8
//! and f64 × 4 lanes.
//!
//! The compiler's auto-vectoriser does not vectorise the scalar bodies
//! (gathers from the permutation and the gradient selects defeat its cost
//! model), so these kernels spell out the scalar operations lane-wise with
//! intrinsics: the same IEEE operations in the same order as
//! `gradient::improved_noise3` / `gradient_noise3_cubic_fade` /
//! `value::value_noise3_linear` / `value_noise3_cubic` and their 4D forms,
//! no fused multiply-add, negation as a sign-bit flip (what scalar `-u`
//! does), and the lattice index computed exactly as `lattice::lattice_cell`
//! (NaN → index 0: `cvttps` gives 0x8000_0000, whose low byte is 0, and the
//! scalar saturating cast gives 0). So every lane is bit-for-bit the scalar
//! result (tests/noise_batch.rs checks it on every dispatch path).
//!
//! **One body per kernel.** Each kernel is written once, generic over
//! - [`Lanes`]: the vector type — [`F32x8`] or [`F64x4`] (each method is one
//!   or a few intrinsics);
//! - for the trilinear lattice kernels ([`Lattice`]), the [`Fade`] applied to
//!   the cell offsets (quintic, cubic, or none for value noise) and the
//!   [`Corner`] value (the reference's gradient dot product, or the hashed
//!   lattice value). Gradient-quintic, gradient-cubic and value-linear noise
//!   are the same interpolation of the same corner hashes — value noise's
//!   `P[P[P[i] + j] + k]` over wrapped indices equals the gradient chain's
//!   hash, because `perm(n)` depends only on `n mod 256`.
//!
//! Tricubic value noise ([`ValueCubic`]) has its own body: 64 corners.
//!
//! **Paired and quadruple permutation look-ups.** The reference's hash
//! always needs `P[i]` together with `P[i + 1]` (`P[X]`/`P[X+1]`, …,
//! `P[AA]`/`P[AA+1]`), so [`PERM_PAIRS`] stores both in one 32-bit entry
//! (`P[i] | P[i+1] << 16`) and one gather serves two look-ups: 7 gathers
//! per 8 lanes in 3D instead of 14, 15 in 4D instead of 30. Tricubic value
//! noise needs `P[i − 1] … P[i + 2]`, so [`PERM_QUADS`] packs four bytes:
//! 21 gathers per 8 lanes for its 84 look-ups. Profiling (callgrind; see
//! benches/README.md) showed the gathers dominate.

use super::basis::NoiseBasis;
use super::lattice::{self, PERM, perm};
use super::lattice::{AxisPeriods, lattice_period};
use super::value::LATTICE_VALUE_STEP;
use core::arch::x86_64::*;
use core::marker::PhantomData;
use core::mem::MaybeUninit;

/// `PERM_PAIRS[i] = P[i] | P[i + 1] << 16` over the doubled table (the
/// `i + 1` wraps at 512, which no index the noise forms reaches: every
/// index is `P[..] + cell ≤ 255 + 255 = 510`).
static PERM_PAIRS: [u32; 512] = {
    let mut table = [0u32; 512];
    let mut i = 0;
    while i < 512 {
        table[i] = PERM[i] | (PERM[(i + 1) & 511] << 16);
        i += 1;
    }
    table
};

/// `PERM_QUADS[i]` = the bytes `P[i], P[i+1], P[i+2], P[i+3]` (low byte
/// first), indices mod 256. An entry depends only on `i mod 256`, so the
/// gather's `& 511` mask gives the right entry for any index, wrapped or not.
static PERM_QUADS: [u32; 512] = {
    let mut table = [0u32; 512];
    let mut i = 0;
    while i < 512 {
        let mut byte = 0;
        while byte < 4 {
            table[i] |= PERM[(i + byte) & 511] << (8 * byte);
            byte += 1;
        }
        i += 1;
    }
    table
};

/// One AVX2 vector of noise lanes and the i32 lattice indices that go with
/// it. The kernels are written once over this trait; its two impls are
/// [`F32x8`] and [`F64x4`].
///
/// # Safety
/// Every method uses AVX2 intrinsics: call them only where the CPU has
/// AVX2 (the `#[target_feature]` entry points below, into which all of
/// this is inlined).
pub(super) trait Lanes {
    /// The element type (`f32` or `f64`).
    type Scalar: Copy;
    /// The value vector.
    type V: Copy;
    /// The index vector: one i32 per value lane.
    type I: Copy;
    const WIDTH: usize;

    /// # Safety
    /// `src` must be valid for reading `WIDTH` elements.
    unsafe fn load(src: *const Self::Scalar) -> Self::V;
    /// # Safety
    /// `dst` must be valid for writing `WIDTH` elements.
    unsafe fn store(dst: *mut Self::Scalar, value: Self::V);
    /// `value` rounded to the element type (as `Real::from_f64`), in every lane.
    unsafe fn splat(value: f64) -> Self::V;
    unsafe fn add(a: Self::V, b: Self::V) -> Self::V;
    unsafe fn sub(a: Self::V, b: Self::V) -> Self::V;
    unsafe fn mul(a: Self::V, b: Self::V) -> Self::V;
    /// `lattice::lattice_cell`: index `floor(x) mod 256` and offset `x − floor(x)`.
    unsafe fn lattice_cell(x: Self::V) -> (Self::I, Self::V);
    unsafe fn splat_index(value: i32) -> Self::I;
    unsafe fn add_index(a: Self::I, b: Self::I) -> Self::I;
    /// Small non-negative integers to values, exactly (`Real::from_u32`).
    unsafe fn index_to_value(index: Self::I) -> Self::V;
    /// `(P[i], P[i + 1])` from one gather of [`PERM_PAIRS`].
    unsafe fn perm_pairs(index: Self::I) -> (Self::I, Self::I);
    /// `[P[i], P[i + 1], P[i + 2], P[i + 3]]` from one gather of [`PERM_QUADS`].
    unsafe fn perm_quads(index: Self::I) -> [Self::I; 4];
    /// The reference's `grad(hash, x, y, z)`.
    unsafe fn grad3(hash: Self::I, x: Self::V, y: Self::V, z: Self::V) -> Self::V;
    /// `gradient::grad4`.
    unsafe fn grad4(hash: Self::I, x: Self::V, y: Self::V, z: Self::V, w: Self::V) -> Self::V;
    /// The 8 corner hashes of a 3D cell, as [`gathered_corner_hashes3`].
    unsafe fn corner_hashes3(cell_x: Self::I, cell_y: Self::I, cell_z: Self::I) -> [Self::I; 8];
}

/// f32 × 8: values in `__m256`, indices in `__m256i`.
pub(super) struct F32x8;

/// f64 × 4: values in `__m256d`, indices in 4 × i32 (`__m128i`).
pub(super) struct F64x4;

impl Lanes for F32x8 {
    type Scalar = f32;
    type V = __m256;
    type I = __m256i;
    const WIDTH: usize = 8;

    #[inline(always)]
    unsafe fn load(src: *const f32) -> __m256 {
        unsafe { _mm256_loadu_ps(src) }
    }
    #[inline(always)]
    unsafe fn store(dst: *mut f32, value: __m256) {
        unsafe { _mm256_storeu_ps(dst, value) }
    }
    #[inline(always)]
    unsafe fn splat(value: f64) -> __m256 {
        unsafe { _mm256_set1_ps(value as f32) }
    }
    #[inline(always)]
    unsafe fn add(a: __m256, b: __m256) -> __m256 {
        unsafe { _mm256_add_ps(a, b) }
    }
    #[inline(always)]
    unsafe fn sub(a: __m256, b: __m256) -> __m256 {
        unsafe { _mm256_sub_ps(a, b) }
    }
    #[inline(always)]
    unsafe fn mul(a: __m256, b: __m256) -> __m256 {
        unsafe { _mm256_mul_ps(a, b) }
    }
    #[inline(always)]
    unsafe fn lattice_cell(x: __m256) -> (__m256i, __m256) {
        unsafe {
            let floor_x = _mm256_floor_ps(x);
            let n_wraps = _mm256_floor_ps(_mm256_mul_ps(floor_x, _mm256_set1_ps(1.0 / 256.0)));
            let wrapped = _mm256_sub_ps(floor_x, _mm256_mul_ps(n_wraps, _mm256_set1_ps(256.0)));
            let index = _mm256_and_si256(_mm256_cvttps_epi32(wrapped), _mm256_set1_epi32(255));
            (index, _mm256_sub_ps(x, floor_x))
        }
    }
    #[inline(always)]
    unsafe fn splat_index(value: i32) -> __m256i {
        unsafe { _mm256_set1_epi32(value) }
    }
    #[inline(always)]
    unsafe fn add_index(a: __m256i, b: __m256i) -> __m256i {
        unsafe { _mm256_add_epi32(a, b) }
    }
    #[inline(always)]
    unsafe fn index_to_value(index: __m256i) -> __m256 {
        unsafe { _mm256_cvtepi32_ps(index) }
    }
    #[inline(always)]
    unsafe fn perm_pairs(index: __m256i) -> (__m256i, __m256i) {
        unsafe {
            let masked = _mm256_and_si256(index, _mm256_set1_epi32(511));
            let pairs = _mm256_i32gather_epi32::<4>(PERM_PAIRS.as_ptr() as *const i32, masked);
            (
                _mm256_and_si256(pairs, _mm256_set1_epi32(0xFFFF)),
                _mm256_srli_epi32::<16>(pairs),
            )
        }
    }
    #[inline(always)]
    unsafe fn perm_quads(index: __m256i) -> [__m256i; 4] {
        unsafe {
            let masked = _mm256_and_si256(index, _mm256_set1_epi32(511));
            let quads = _mm256_i32gather_epi32::<4>(PERM_QUADS.as_ptr() as *const i32, masked);
            let byte = _mm256_set1_epi32(0xFF);
            [
                _mm256_and_si256(quads, byte),
                _mm256_and_si256(_mm256_srli_epi32::<8>(quads), byte),
                _mm256_and_si256(_mm256_srli_epi32::<16>(quads), byte),
                _mm256_srli_epi32::<24>(quads),
            ]
        }
    }
    /// The reference's selects on `h = hash & 15`, read from the hash bits
    /// (14 operations, not 16): `h < 8` is bit 3 clear, which `blendv`
    /// reads as the sign of `hash << 28`; `h < 4` is `hash & 12 == 0`;
    /// `h ∈ {12, 14}` is `hash & 13 == 12`; the signs are bits 0 and 1
    /// shifted to bit 31.
    #[inline(always)]
    unsafe fn grad3(hash: __m256i, x: __m256, y: __m256, z: __m256) -> __m256 {
        unsafe {
            let cast = |mask: __m256i| _mm256_castsi256_ps(mask);
            let h_ge_8 = cast(_mm256_slli_epi32::<28>(hash));
            let h_lt_4 = cast(_mm256_cmpeq_epi32(
                _mm256_and_si256(hash, _mm256_set1_epi32(12)),
                _mm256_setzero_si256(),
            ));
            let h_12_14 = cast(_mm256_cmpeq_epi32(
                _mm256_and_si256(hash, _mm256_set1_epi32(13)),
                _mm256_set1_epi32(12),
            ));
            // blendv(a, b, m) takes b where m's sign bit is set.
            let u = _mm256_blendv_ps(x, y, h_ge_8);
            let v = _mm256_blendv_ps(_mm256_blendv_ps(z, x, h_12_14), y, h_lt_4);
            let sign_u = _mm256_slli_epi32::<31>(hash);
            let sign_v =
                _mm256_and_si256(_mm256_slli_epi32::<30>(hash), _mm256_set1_epi32(i32::MIN));
            let signed_u = _mm256_xor_ps(u, _mm256_castsi256_ps(sign_u));
            let signed_v = _mm256_xor_ps(v, _mm256_castsi256_ps(sign_v));
            _mm256_add_ps(signed_u, signed_v)
        }
    }
    /// The 4D gradient `GRAD4[hash & 31]` (real.rs `grad4_table_f64`)
    /// dotted with (x, y, z, w). The components are built from the hash
    /// bits instead of looked up: bits 3-4 (`q`) pick the zero axis (q = 0
    /// → w, 1 → z, 2 → y, 3 → x), bits 0-2 the signs of the other three
    /// axes in axis order. Each component is exactly the table's ±1.0 or
    /// +0.0, and the dot product is the scalar `((gx·x + gy·y) + gz·z) +
    /// gw·w`, so the result is bit-identical (zeros' signs included).
    #[inline(always)]
    unsafe fn grad4(hash: __m256i, x: __m256, y: __m256, z: __m256, w: __m256) -> __m256 {
        unsafe {
            let h = _mm256_and_si256(hash, _mm256_set1_epi32(31));
            let q = _mm256_and_si256(h, _mm256_set1_epi32(24));
            let q0 = _mm256_cmpeq_epi32(q, _mm256_setzero_si256());
            let q1 = _mm256_cmpeq_epi32(q, _mm256_set1_epi32(8));
            let q2 = _mm256_cmpeq_epi32(q, _mm256_set1_epi32(16));
            let q3 = _mm256_cmpeq_epi32(q, _mm256_set1_epi32(24));
            let sign = _mm256_set1_epi32(i32::MIN);
            let one = _mm256_set1_epi32(0x3F80_0000); // 1.0f32
            // ±1.0 with the sign taken from hash bit 0, 1 or 2.
            let one_s0 = _mm256_or_si256(one, _mm256_slli_epi32::<31>(h));
            let one_s1 = _mm256_or_si256(one, _mm256_and_si256(_mm256_slli_epi32::<30>(h), sign));
            let one_s2 = _mm256_or_si256(one, _mm256_and_si256(_mm256_slli_epi32::<29>(h), sign));
            let gx = _mm256_andnot_si256(q3, one_s0);
            let gy = _mm256_blendv_epi8(_mm256_andnot_si256(q2, one_s1), one_s0, q3);
            let gz = _mm256_andnot_si256(q1, _mm256_blendv_epi8(one_s1, one_s2, q0));
            let gw = _mm256_andnot_si256(q0, one_s2);
            let dot_xy = _mm256_add_ps(
                _mm256_mul_ps(_mm256_castsi256_ps(gx), x),
                _mm256_mul_ps(_mm256_castsi256_ps(gy), y),
            );
            let dot_xyz = _mm256_add_ps(dot_xy, _mm256_mul_ps(_mm256_castsi256_ps(gz), z));
            _mm256_add_ps(dot_xyz, _mm256_mul_ps(_mm256_castsi256_ps(gw), w))
        }
    }
    /// Gathered, 8 lanes at a time (measured faster than scalar look-ups
    /// for f32), unless the 8 lanes share one cell: then the chain is
    /// looked up once and broadcast. Neighbouring samples share their cell
    /// at the coarse octaves (a slice's 8 pixels span 1/50 of a cell at
    /// the first and a third at the fifth). The gathers were half of the
    /// kernel's time on this Zen 3 (≈ 5 ns each); the check costs 9
    /// operations.
    #[inline(always)]
    unsafe fn corner_hashes3(cell_x: __m256i, cell_y: __m256i, cell_z: __m256i) -> [__m256i; 8] {
        unsafe {
            let first = |cell: __m256i| _mm256_broadcastd_epi32(_mm256_castsi256_si128(cell));
            let same = |cell: __m256i| _mm256_cmpeq_epi32(cell, first(cell));
            let shared =
                _mm256_and_si256(same(cell_x), _mm256_and_si256(same(cell_y), same(cell_z)));
            if _mm256_movemask_epi8(shared) == -1 {
                let lane0 = |cell: __m256i| _mm256_cvtsi256_si32(cell) as u32;
                let pairs = shared_corner_pairs3(lane0(cell_x), lane0(cell_y), lane0(cell_z));
                let low = _mm256_set1_epi32(0xFFFF);
                // Not `array::map`: it is not inlined into the AVX2 build.
                let broadcast = |corner: usize| _mm256_set1_epi32(pairs[corner] as i32);
                let (aa, ba, ab, bb) = (broadcast(0), broadcast(1), broadcast(2), broadcast(3));
                [
                    _mm256_and_si256(aa, low),
                    _mm256_and_si256(ba, low),
                    _mm256_and_si256(ab, low),
                    _mm256_and_si256(bb, low),
                    _mm256_srli_epi32::<16>(aa),
                    _mm256_srli_epi32::<16>(ba),
                    _mm256_srli_epi32::<16>(ab),
                    _mm256_srli_epi32::<16>(bb),
                ]
            } else {
                gathered_corner_hashes3::<Self>(cell_x, cell_y, cell_z)
            }
        }
    }
}

impl Lanes for F64x4 {
    type Scalar = f64;
    type V = __m256d;
    type I = __m128i;
    const WIDTH: usize = 4;

    #[inline(always)]
    unsafe fn load(src: *const f64) -> __m256d {
        unsafe { _mm256_loadu_pd(src) }
    }
    #[inline(always)]
    unsafe fn store(dst: *mut f64, value: __m256d) {
        unsafe { _mm256_storeu_pd(dst, value) }
    }
    #[inline(always)]
    unsafe fn splat(value: f64) -> __m256d {
        unsafe { _mm256_set1_pd(value) }
    }
    #[inline(always)]
    unsafe fn add(a: __m256d, b: __m256d) -> __m256d {
        unsafe { _mm256_add_pd(a, b) }
    }
    #[inline(always)]
    unsafe fn sub(a: __m256d, b: __m256d) -> __m256d {
        unsafe { _mm256_sub_pd(a, b) }
    }
    #[inline(always)]
    unsafe fn mul(a: __m256d, b: __m256d) -> __m256d {
        unsafe { _mm256_mul_pd(a, b) }
    }
    #[inline(always)]
    unsafe fn lattice_cell(x: __m256d) -> (__m128i, __m256d) {
        unsafe {
            let floor_x = _mm256_floor_pd(x);
            let n_wraps = _mm256_floor_pd(_mm256_mul_pd(floor_x, _mm256_set1_pd(1.0 / 256.0)));
            let wrapped = _mm256_sub_pd(floor_x, _mm256_mul_pd(n_wraps, _mm256_set1_pd(256.0)));
            let index = _mm_and_si128(_mm256_cvttpd_epi32(wrapped), _mm_set1_epi32(255));
            (index, _mm256_sub_pd(x, floor_x))
        }
    }
    #[inline(always)]
    unsafe fn splat_index(value: i32) -> __m128i {
        unsafe { _mm_set1_epi32(value) }
    }
    #[inline(always)]
    unsafe fn add_index(a: __m128i, b: __m128i) -> __m128i {
        unsafe { _mm_add_epi32(a, b) }
    }
    #[inline(always)]
    unsafe fn index_to_value(index: __m128i) -> __m256d {
        unsafe { _mm256_cvtepi32_pd(index) }
    }
    #[inline(always)]
    unsafe fn perm_pairs(index: __m128i) -> (__m128i, __m128i) {
        unsafe {
            let masked = _mm_and_si128(index, _mm_set1_epi32(511));
            let pairs = _mm_i32gather_epi32::<4>(PERM_PAIRS.as_ptr() as *const i32, masked);
            (
                _mm_and_si128(pairs, _mm_set1_epi32(0xFFFF)),
                _mm_srli_epi32::<16>(pairs),
            )
        }
    }
    #[inline(always)]
    unsafe fn perm_quads(index: __m128i) -> [__m128i; 4] {
        unsafe {
            let masked = _mm_and_si128(index, _mm_set1_epi32(511));
            let quads = _mm_i32gather_epi32::<4>(PERM_QUADS.as_ptr() as *const i32, masked);
            let byte = _mm_set1_epi32(0xFF);
            [
                _mm_and_si128(quads, byte),
                _mm_and_si128(_mm_srli_epi32::<8>(quads), byte),
                _mm_and_si128(_mm_srli_epi32::<16>(quads), byte),
                _mm_srli_epi32::<24>(quads),
            ]
        }
    }
    #[inline(always)]
    unsafe fn grad3(hash: __m128i, x: __m256d, y: __m256d, z: __m256d) -> __m256d {
        unsafe {
            let h = _mm_and_si128(hash, _mm_set1_epi32(15));
            let h_lt_8 = widen_mask(_mm_cmplt_epi32(h, _mm_set1_epi32(8)));
            let h_lt_4 = widen_mask(_mm_cmplt_epi32(h, _mm_set1_epi32(4)));
            let h_12_14 = widen_mask(_mm_or_si128(
                _mm_cmpeq_epi32(h, _mm_set1_epi32(12)),
                _mm_cmpeq_epi32(h, _mm_set1_epi32(14)),
            ));
            let u = _mm256_blendv_pd(y, x, h_lt_8);
            let v = _mm256_blendv_pd(_mm256_blendv_pd(z, x, h_12_14), y, h_lt_4);
            let h64 = _mm256_cvtepi32_epi64(h);
            let sign_u = _mm256_slli_epi64::<63>(_mm256_and_si256(h64, _mm256_set1_epi64x(1)));
            let sign_v = _mm256_slli_epi64::<62>(_mm256_and_si256(h64, _mm256_set1_epi64x(2)));
            let signed_u = _mm256_xor_pd(u, _mm256_castsi256_pd(sign_u));
            let signed_v = _mm256_xor_pd(v, _mm256_castsi256_pd(sign_v));
            _mm256_add_pd(signed_u, signed_v)
        }
    }
    /// [`F32x8::grad4`]'s component construction on the hash widened to
    /// 64 bits (1.0 = 0x3FF0…, sign bit 63).
    #[inline(always)]
    unsafe fn grad4(hash: __m128i, x: __m256d, y: __m256d, z: __m256d, w: __m256d) -> __m256d {
        unsafe {
            let h = _mm256_cvtepi32_epi64(_mm_and_si128(hash, _mm_set1_epi32(31)));
            let q = _mm256_and_si256(h, _mm256_set1_epi64x(24));
            let q0 = _mm256_cmpeq_epi64(q, _mm256_setzero_si256());
            let q1 = _mm256_cmpeq_epi64(q, _mm256_set1_epi64x(8));
            let q2 = _mm256_cmpeq_epi64(q, _mm256_set1_epi64x(16));
            let q3 = _mm256_cmpeq_epi64(q, _mm256_set1_epi64x(24));
            let sign = _mm256_set1_epi64x(i64::MIN);
            let one = _mm256_set1_epi64x(0x3FF0_0000_0000_0000); // 1.0f64
            let one_s0 = _mm256_or_si256(one, _mm256_slli_epi64::<63>(h));
            let one_s1 = _mm256_or_si256(one, _mm256_and_si256(_mm256_slli_epi64::<62>(h), sign));
            let one_s2 = _mm256_or_si256(one, _mm256_and_si256(_mm256_slli_epi64::<61>(h), sign));
            let gx = _mm256_andnot_si256(q3, one_s0);
            let gy = _mm256_blendv_epi8(_mm256_andnot_si256(q2, one_s1), one_s0, q3);
            let gz = _mm256_andnot_si256(q1, _mm256_blendv_epi8(one_s1, one_s2, q0));
            let gw = _mm256_andnot_si256(q0, one_s2);
            let dot_xy = _mm256_add_pd(
                _mm256_mul_pd(_mm256_castsi256_pd(gx), x),
                _mm256_mul_pd(_mm256_castsi256_pd(gy), y),
            );
            let dot_xyz = _mm256_add_pd(dot_xy, _mm256_mul_pd(_mm256_castsi256_pd(gz), z));
            _mm256_add_pd(dot_xyz, _mm256_mul_pd(_mm256_castsi256_pd(gw), w))
        }
    }
    /// By scalar table look-ups (14 a lane): for the 4-lane gradient
    /// kernels this measured 15–22 % faster than the 7 paired gathers
    /// (release build; the scalar loads overlap the vector arithmetic),
    /// though value-linear alone would gain ≈ 12 % from the gathers
    /// (benches/README.md). The 4D kernels gather.
    #[inline(always)]
    unsafe fn corner_hashes3(cell_x: __m128i, cell_y: __m128i, cell_z: __m128i) -> [__m128i; 8] {
        unsafe {
            let mut cells = [[0u32; 4]; 3];
            _mm_storeu_si128(cells[0].as_mut_ptr() as *mut __m128i, cell_x);
            _mm_storeu_si128(cells[1].as_mut_ptr() as *mut __m128i, cell_y);
            _mm_storeu_si128(cells[2].as_mut_ptr() as *mut __m128i, cell_z);
            let mut hashes = [[0u32; 4]; 8];
            for lane in 0..4 {
                let (x, y, z) = (cells[0][lane], cells[1][lane], cells[2][lane]);
                let [aa, ba, ab, bb] = lattice::corner_hashes3([x, x + 1], [y, y + 1]);
                let z1 = z + 1;
                let corners = [
                    aa + z,
                    ba + z,
                    ab + z,
                    bb + z,
                    aa + z1,
                    ba + z1,
                    ab + z1,
                    bb + z1,
                ];
                for (corner, hash) in corners.into_iter().zip(&mut hashes) {
                    hash[lane] = perm(corner);
                }
            }
            hashes.map(|hash| _mm_loadu_si128(hash.as_ptr() as *const __m128i))
        }
    }
}

/// A 32-bit lane mask widened to 64-bit lanes (sign extension keeps −1).
#[inline(always)]
unsafe fn widen_mask(mask: __m128i) -> __m256d {
    unsafe { _mm256_castsi256_pd(_mm256_cvtepi32_epi64(mask)) }
}

/// The 8 corner hashes of a 3D cell in the order `P[AA]`, `P[BA]`, `P[AB]`,
/// `P[BB]`, then the same `+ 1` (corners 000, 100, 010, 110, 001, 101,
/// 011, 111), by the reference's chain `A = P[X] + Y`, `AA = P[A] + Z`, …
/// (`lattice::corner_hashes3` across the lanes, which cannot call the
/// scalar one), each `(P[i], P[i+1])` pair from one gather.
#[inline(always)]
unsafe fn gathered_corner_hashes3<L: Lanes>(cell_x: L::I, cell_y: L::I, cell_z: L::I) -> [L::I; 8] {
    unsafe {
        let (p_x, p_x1) = L::perm_pairs(cell_x);
        let (a, b) = (L::add_index(p_x, cell_y), L::add_index(p_x1, cell_y));
        let (p_a, p_a1) = L::perm_pairs(a);
        let (p_b, p_b1) = L::perm_pairs(b);
        let (aa, ab) = (L::add_index(p_a, cell_z), L::add_index(p_a1, cell_z));
        let (ba, bb) = (L::add_index(p_b, cell_z), L::add_index(p_b1, cell_z));
        let (h_aa, h_aa1) = L::perm_pairs(aa);
        let (h_ba, h_ba1) = L::perm_pairs(ba);
        let (h_ab, h_ab1) = L::perm_pairs(ab);
        let (h_bb, h_bb1) = L::perm_pairs(bb);
        [h_aa, h_ba, h_ab, h_bb, h_aa1, h_ba1, h_ab1, h_bb1]
    }
}

/// [`gathered_corner_hashes3`] for one cell (indices in 0..256): the
/// [`PERM_PAIRS`] entries of `AA`, `BA`, `AB`, `BB`, each `P[h] | P[h + 1] << 16`
/// (the corners 000, 100, 010, 110 in the low halves, 001 … 111 in the high).
#[inline(always)]
fn shared_corner_pairs3(x: u32, y: u32, z: u32) -> [u32; 4] {
    let pair = |index: u32| PERM_PAIRS[(index & 511) as usize];
    let p_x = pair(x);
    let (p_a, p_b) = (pair((p_x & 0xFFFF) + y), pair((p_x >> 16) + y));
    let (aa, ab) = ((p_a & 0xFFFF) + z, (p_a >> 16) + z);
    let (ba, bb) = ((p_b & 0xFFFF) + z, (p_b >> 16) + z);
    [pair(aa), pair(ba), pair(ab), pair(bb)]
}

/// The 16 corner hashes of a 4D cell: `lattice::corner_hashes4`'s chain
/// (the 3D chain one level deeper: `P[h + T]`, `P[h + T + 1]` for each 3D
/// corner hash h), with paired gathers (15 for the 30 look-ups). The first
/// array is the t = 0 corners, the second t = 1, each in the corner order
/// of [`gathered_corner_hashes3`] (000, 100, 010, 110, 001, 101, 011, 111 in x y z).
#[inline(always)]
unsafe fn corner_hashes4<L: Lanes>(
    cell_x: L::I,
    cell_y: L::I,
    cell_z: L::I,
    cell_t: L::I,
) -> [[L::I; 8]; 2] {
    unsafe {
        let hashes3 = gathered_corner_hashes3::<L>(cell_x, cell_y, cell_z);
        let mut hashes = [[L::splat_index(0); 8]; 2];
        for (corner, &hash3) in hashes3.iter().enumerate() {
            let (h_t0, h_t1) = L::perm_pairs(L::add_index(hash3, cell_t));
            hashes[0][corner] = h_t0;
            hashes[1][corner] = h_t1;
        }
        hashes
    }
}

/// The reference's `lerp(t, a, b) = a + t (b - a)`.
#[inline(always)]
unsafe fn lerp<L: Lanes>(t: L::V, a: L::V, b: L::V) -> L::V {
    unsafe { L::add(a, L::mul(t, L::sub(b, a))) }
}

/// The curve a trilinear kernel applies to the cell offsets before
/// interpolating.
trait Fade {
    unsafe fn fade<L: Lanes>(t: L::V) -> L::V;
}

/// `gradient::FadeCurve::Quintic`: `t*t*t*(t*(t*6 - 15) + 10)`, the reference's order.
struct QuinticFade;

/// `gradient::FadeCurve::Cubic`: `t*t*(3 - 2*t)`.
struct CubicFade;

/// No fade: value noise interpolates linearly in the offset itself.
struct NoFade;

impl Fade for QuinticFade {
    #[inline(always)]
    unsafe fn fade<L: Lanes>(t: L::V) -> L::V {
        unsafe {
            let t3 = L::mul(L::mul(t, t), t);
            let inner = L::sub(L::mul(t, L::splat(6.0)), L::splat(15.0));
            L::mul(t3, L::add(L::mul(t, inner), L::splat(10.0)))
        }
    }
}

impl Fade for CubicFade {
    #[inline(always)]
    unsafe fn fade<L: Lanes>(t: L::V) -> L::V {
        unsafe {
            L::mul(
                L::mul(t, t),
                L::sub(L::splat(3.0), L::mul(L::splat(2.0), t)),
            )
        }
    }
}

impl Fade for NoFade {
    #[inline(always)]
    unsafe fn fade<L: Lanes>(t: L::V) -> L::V {
        t
    }
}

/// What a lattice corner contributes, from its hash and the point's offset
/// from it.
trait Corner {
    unsafe fn corner3<L: Lanes>(hash: L::I, x: L::V, y: L::V, z: L::V) -> L::V;
    unsafe fn corner4<L: Lanes>(hash: L::I, x: L::V, y: L::V, z: L::V, t: L::V) -> L::V;
}

/// Gradient noise: the corner gradient dotted with the offset.
struct Gradient;

/// Value noise: `value::lattice_value(hash)`, `hash · 2/255 − 1`; the
/// offset is unused.
struct Value;

impl Corner for Gradient {
    #[inline(always)]
    unsafe fn corner3<L: Lanes>(hash: L::I, x: L::V, y: L::V, z: L::V) -> L::V {
        unsafe { L::grad3(hash, x, y, z) }
    }
    #[inline(always)]
    unsafe fn corner4<L: Lanes>(hash: L::I, x: L::V, y: L::V, z: L::V, t: L::V) -> L::V {
        unsafe { L::grad4(hash, x, y, z, t) }
    }
}

impl Value {
    #[inline(always)]
    unsafe fn lattice_value<L: Lanes>(hash: L::I) -> L::V {
        unsafe {
            L::sub(
                L::mul(L::index_to_value(hash), L::splat(LATTICE_VALUE_STEP)),
                L::splat(1.0),
            )
        }
    }
}

impl Corner for Value {
    #[inline(always)]
    unsafe fn corner3<L: Lanes>(hash: L::I, _: L::V, _: L::V, _: L::V) -> L::V {
        unsafe { Value::lattice_value::<L>(hash) }
    }
    #[inline(always)]
    unsafe fn corner4<L: Lanes>(hash: L::I, _: L::V, _: L::V, _: L::V, _: L::V) -> L::V {
        unsafe { Value::lattice_value::<L>(hash) }
    }
}

/// The most vectors [`Noise3::block3`] takes at once: 64 f32 lanes, a
/// fractal chunk (`batch::CHUNK_LANES`).
const BLOCK_VECTORS: usize = 8;

/// A noise of 3D points, one vector at a time.
trait Noise3 {
    unsafe fn noise3<L: Lanes>(x: L::V, y: L::V, z: L::V) -> L::V;

    /// `out(v, noise3(point(v)))` for the vectors `v < vectors` (at most
    /// [`BLOCK_VECTORS`]), in any order of evaluation the kernel likes.
    #[inline(always)]
    unsafe fn block3<L: Lanes>(
        vectors: usize,
        point: impl Fn(usize) -> [L::V; 3],
        mut out: impl FnMut(usize, L::V),
    ) {
        for v in 0..vectors {
            let [x, y, z] = point(v);
            out(v, unsafe { Self::noise3::<L>(x, y, z) });
        }
    }
}

/// A noise of 4D points, one vector at a time.
trait Noise4 {
    unsafe fn noise4<L: Lanes>(x: L::V, y: L::V, z: L::V, t: L::V) -> L::V;
}

/// Multilinear interpolation of per-corner values over the lattice cell,
/// with the offsets faded by `F` and the corners valued by `C`.
struct Lattice<F, C>(PhantomData<(F, C)>);

/// Perlin's 2002 improved noise (`gradient::improved_noise3/4`).
type ImprovedNoise = Lattice<QuinticFade, Gradient>;
/// `gradient::gradient_noise3/4_cubic_fade`.
type GradientCubicFade = Lattice<CubicFade, Gradient>;
/// `value::value_noise3/4_linear`.
type ValueLinear = Lattice<NoFade, Value>;

impl<F: Fade, C: Corner> Noise3 for Lattice<F, C> {
    /// `gradient::gradient_noise3` (and `value_noise3_linear`): interpolate
    /// along x, then y, then z.
    #[inline(always)]
    unsafe fn noise3<L: Lanes>(x: L::V, y: L::V, z: L::V) -> L::V {
        unsafe {
            let (cell_x, x) = L::lattice_cell(x);
            let (cell_y, y) = L::lattice_cell(y);
            let (cell_z, z) = L::lattice_cell(z);
            let h = L::corner_hashes3(cell_x, cell_y, cell_z);
            Self::interpolate3::<L>(&h, x, y, z)
        }
    }

    /// In two passes: every vector's cell and corner hashes first, then
    /// every interpolation. One vector's hash chain is three dependent
    /// gathers, and with the interpolation in the same iteration (≈ 270
    /// instructions, more than the reorder buffer holds) the core waited
    /// on them; a pass of hash chains alone (≈ 60 instructions each)
    /// overlaps several vectors' gathers.
    #[inline(always)]
    unsafe fn block3<L: Lanes>(
        vectors: usize,
        point: impl Fn(usize) -> [L::V; 3],
        mut out: impl FnMut(usize, L::V),
    ) {
        debug_assert!(vectors <= BLOCK_VECTORS);
        let mut hashes = [const { MaybeUninit::<[L::I; 8]>::uninit() }; BLOCK_VECTORS];
        let mut offsets = [const { MaybeUninit::<[L::V; 3]>::uninit() }; BLOCK_VECTORS];
        for v in 0..vectors.min(BLOCK_VECTORS) {
            let [x, y, z] = point(v);
            // SAFETY: the caller has AVX2 (as for every method here).
            unsafe {
                let (cell_x, x) = L::lattice_cell(x);
                let (cell_y, y) = L::lattice_cell(y);
                let (cell_z, z) = L::lattice_cell(z);
                hashes[v].write(L::corner_hashes3(cell_x, cell_y, cell_z));
                offsets[v].write([x, y, z]);
            }
        }
        for v in 0..vectors.min(BLOCK_VECTORS) {
            // SAFETY: the first pass wrote slots 0..vectors; AVX2 as above.
            unsafe {
                let [x, y, z] = offsets[v].assume_init();
                out(
                    v,
                    Self::interpolate3::<L>(hashes[v].assume_init_ref(), x, y, z),
                );
            }
        }
    }
}

impl<F: Fade, C: Corner> Lattice<F, C> {
    /// The trilinear interpolation of the 8 corners of hashes `h` (000,
    /// 100, 010, 110, 001, 101, 011, 111) at cell offsets (x, y, z).
    #[inline(always)]
    unsafe fn interpolate3<L: Lanes>(h: &[L::I; 8], x: L::V, y: L::V, z: L::V) -> L::V {
        unsafe {
            let (u, v, w) = (F::fade::<L>(x), F::fade::<L>(y), F::fade::<L>(z));
            let one = L::splat(1.0);
            let (x1, y1, z1) = (L::sub(x, one), L::sub(y, one), L::sub(z, one));
            let c000 = C::corner3::<L>(h[0], x, y, z);
            let c100 = C::corner3::<L>(h[1], x1, y, z);
            let c010 = C::corner3::<L>(h[2], x, y1, z);
            let c110 = C::corner3::<L>(h[3], x1, y1, z);
            let c001 = C::corner3::<L>(h[4], x, y, z1);
            let c101 = C::corner3::<L>(h[5], x1, y, z1);
            let c011 = C::corner3::<L>(h[6], x, y1, z1);
            let c111 = C::corner3::<L>(h[7], x1, y1, z1);
            lerp::<L>(
                w,
                lerp::<L>(v, lerp::<L>(u, c000, c100), lerp::<L>(u, c010, c110)),
                lerp::<L>(v, lerp::<L>(u, c001, c101), lerp::<L>(u, c011, c111)),
            )
        }
    }
}

impl<F: Fade, C: Corner> Lattice<F, C> {
    /// One t-slice of 4D noise: the 8 corners (hashes in the order of
    /// [`gathered_corner_hashes3`]: 000, 100, 010, 110, 001, 101, 011, 111 in x y z)
    /// interpolated along x, then y,
    /// then z, as the scalar `slice` closure of `gradient::gradient_noise4`
    /// and `value_noise4_linear`. `offsets` = [x, x − 1, y, y − 1, z, z − 1].
    #[inline(always)]
    unsafe fn t_slice<L: Lanes>(
        hashes: &[L::I; 8],
        fades: &[L::V; 3],
        offsets: &[L::V; 6],
        t_off: L::V,
    ) -> L::V {
        unsafe {
            let [x, x1, y, y1, z, z1] = *offsets;
            let [fade_x, fade_y, fade_z] = *fades;
            let c = |corner: usize, x, y, z| C::corner4::<L>(hashes[corner], x, y, z, t_off);
            lerp::<L>(
                fade_z,
                lerp::<L>(
                    fade_y,
                    lerp::<L>(fade_x, c(0, x, y, z), c(1, x1, y, z)),
                    lerp::<L>(fade_x, c(2, x, y1, z), c(3, x1, y1, z)),
                ),
                lerp::<L>(
                    fade_y,
                    lerp::<L>(fade_x, c(4, x, y, z1), c(5, x1, y, z1)),
                    lerp::<L>(fade_x, c(6, x, y1, z1), c(7, x1, y1, z1)),
                ),
            )
        }
    }
}

impl<F: Fade, C: Corner> Noise4 for Lattice<F, C> {
    /// `gradient::gradient_noise4` (and `value_noise4_linear`): the chained
    /// hash one level deeper than 3D, interpolated along x, y, z, then t.
    #[inline(always)]
    unsafe fn noise4<L: Lanes>(x: L::V, y: L::V, z: L::V, t: L::V) -> L::V {
        unsafe {
            let (cell_x, x) = L::lattice_cell(x);
            let (cell_y, y) = L::lattice_cell(y);
            let (cell_z, z) = L::lattice_cell(z);
            let (cell_t, t) = L::lattice_cell(t);
            let fades = [F::fade::<L>(x), F::fade::<L>(y), F::fade::<L>(z)];
            let fade_t = F::fade::<L>(t);
            let one = L::splat(1.0);
            let (x1, y1, z1, t1) = (
                L::sub(x, one),
                L::sub(y, one),
                L::sub(z, one),
                L::sub(t, one),
            );
            let [corners_t0, corners_t1] = corner_hashes4::<L>(cell_x, cell_y, cell_z, cell_t);
            let offsets = [x, x1, y, y1, z, z1];
            let slice0 = Self::t_slice::<L>(&corners_t0, &fades, &offsets, t);
            let slice1 = Self::t_slice::<L>(&corners_t1, &fades, &offsets, t1);
            lerp::<L>(fade_t, slice0, slice1)
        }
    }
}

/// `value::value_noise3_cubic`: tricubic Catmull-Rom over the 4 × 4 × 4
/// lattice points around the cell.
pub(super) struct ValueCubic;

impl ValueCubic {
    /// `interpolant::catmull_rom`, operation for operation:
    /// `p1 + ½t (p2 − p0 + t (2p0 − 5p1 + 4p2 − p3 + t (3(p1 − p2) + p3 − p0)))`.
    #[inline(always)]
    pub(super) unsafe fn catmull_rom<L: Lanes>(t: L::V, p: [L::V; 4]) -> L::V {
        unsafe {
            let [p0, p1, p2, p3] = p;
            let c = |value: f64| L::splat(value);
            let cubic = L::sub(L::add(L::mul(c(3.0), L::sub(p1, p2)), p3), p0);
            let quadratic = L::add(
                L::sub(
                    L::add(
                        L::sub(L::mul(c(2.0), p0), L::mul(c(5.0), p1)),
                        L::mul(c(4.0), p2),
                    ),
                    p3,
                ),
                L::mul(t, cubic),
            );
            let linear = L::add(L::sub(p2, p0), L::mul(t, quadratic));
            L::add(p1, L::mul(L::mul(c(0.5), t), linear))
        }
    }
}

impl Noise3 for ValueCubic {
    /// The hash chain `P[P[P[i] + j] + k]` over i − 1 … i + 2 (and the same
    /// in j, k): one quad gather gives the four x neighbours, four more the
    /// 16 (x, y) pairs, sixteen more the 64 corners, four z neighbours each.
    /// `c + 255 ≡ c − 1 (mod 256)`, and the quad gathers wrap mod 256, so no
    /// index needs masking here. Interpolated along x, then y, then z, as
    /// the scalar loops.
    #[inline(always)]
    unsafe fn noise3<L: Lanes>(x: L::V, y: L::V, z: L::V) -> L::V {
        unsafe {
            let (cell_x, fx) = L::lattice_cell(x);
            let (cell_y, fy) = L::lattice_cell(y);
            let (cell_z, fz) = L::lattice_cell(z);
            let minus_one = L::splat_index(255);
            let first_y = L::add_index(cell_y, minus_one);
            let first_z = L::add_index(cell_z, minus_one);
            // p_x[dx] = P[i − 1 + dx]; p_xy[dx][dy] = P[p_x[dx] + j − 1 + dy].
            let p_x = L::perm_quads(L::add_index(cell_x, minus_one));
            let mut p_xy = [[L::splat_index(0); 4]; 4];
            for (row, &p) in p_xy.iter_mut().zip(&p_x) {
                *row = L::perm_quads(L::add_index(p, first_y));
            }
            // along_x[dz][dy]: Catmull-Rom along x at (j − 1 + dy, k − 1 + dz).
            let mut along_x = [[L::splat(0.0); 4]; 4];
            for dy in 0..4 {
                let mut corners = [[L::splat_index(0); 4]; 4]; // [dx][dz]
                for (hashes, p) in corners.iter_mut().zip(&p_xy) {
                    *hashes = L::perm_quads(L::add_index(p[dy], first_z));
                }
                for (dz, row) in along_x.iter_mut().enumerate() {
                    let value = |dx: usize| Value::lattice_value::<L>(corners[dx][dz]);
                    row[dy] = Self::catmull_rom::<L>(fx, [value(0), value(1), value(2), value(3)]);
                }
            }
            let mut along_y = [L::splat(0.0); 4];
            for (slot, row) in along_y.iter_mut().zip(&along_x) {
                *slot = Self::catmull_rom::<L>(fy, *row);
            }
            Self::catmull_rom::<L>(fz, along_y)
        }
    }
}

/// `out[i] = K::noise3(xs[i], ys[i], zs[i])` over the longest multiple of
/// the vector width, at the points `(x, y, z) · freq` when `SCALED` (each
/// product rounded as the scalar `x * freq`), a block of vectors at a
/// time; returns that prefix's length.
///
/// # Safety
/// The CPU must support AVX2 (callers are `#[target_feature]` functions).
#[inline(always)]
unsafe fn scaled_map3<L: Lanes, K: Noise3, const SCALED: bool>(
    xs: &[L::Scalar],
    ys: &[L::Scalar],
    zs: &[L::Scalar],
    freq: f64,
    out: &mut [L::Scalar],
) -> usize {
    let n = out.len().min(xs.len()).min(ys.len()).min(zs.len()) / L::WIDTH * L::WIDTH;
    // SAFETY: AVX2, as the caller guarantees.
    let freq = unsafe { L::splat(freq) };
    let mut i = 0;
    while i < n {
        let vectors = ((n - i) / L::WIDTH).min(BLOCK_VECTORS);
        // SAFETY: every vector read or written is below i + vectors ·
        // WIDTH ≤ n ≤ every slice's length.
        unsafe {
            let load = |s: &[L::Scalar], v: usize| {
                let value = L::load(s.as_ptr().add(i + v * L::WIDTH));
                if SCALED { L::mul(value, freq) } else { value }
            };
            K::block3::<L>(
                vectors,
                |v| [load(xs, v), load(ys, v), load(zs, v)],
                |v, value| L::store(out.as_mut_ptr().add(i + v * L::WIDTH), value),
            );
        }
        i += vectors * L::WIDTH;
    }
    n
}

/// [`scaled_map3`] for 4D noise, unscaled.
///
/// # Safety
/// As [`scaled_map3`].
#[inline(always)]
unsafe fn map4<L: Lanes, K: Noise4>(
    xs: &[L::Scalar],
    ys: &[L::Scalar],
    zs: &[L::Scalar],
    ts: &[L::Scalar],
    out: &mut [L::Scalar],
) -> usize {
    let shortest = out
        .len()
        .min(xs.len())
        .min(ys.len())
        .min(zs.len())
        .min(ts.len());
    let n = shortest / L::WIDTH * L::WIDTH;
    let mut i = 0;
    while i < n {
        // SAFETY: i + WIDTH ≤ n ≤ every slice's length.
        unsafe {
            let x = L::load(xs.as_ptr().add(i));
            let y = L::load(ys.as_ptr().add(i));
            let z = L::load(zs.as_ptr().add(i));
            let t = L::load(ts.as_ptr().add(i));
            L::store(out.as_mut_ptr().add(i), K::noise4::<L>(x, y, z, t));
        }
        i += L::WIDTH;
    }
    n
}

/// [`scaled_map3`], scaled by `freq` when given.
#[target_feature(enable = "avx2")]
unsafe fn map3_avx2<L: Lanes, K: Noise3>(
    xs: &[L::Scalar],
    ys: &[L::Scalar],
    zs: &[L::Scalar],
    freq: Option<f64>,
    out: &mut [L::Scalar],
) -> usize {
    // SAFETY: AVX2 is enabled here.
    unsafe {
        match freq {
            Some(freq) => scaled_map3::<L, K, true>(xs, ys, zs, freq, out),
            None => scaled_map3::<L, K, false>(xs, ys, zs, 1.0, out),
        }
    }
}

#[target_feature(enable = "avx2")]
unsafe fn map4_avx2<L: Lanes, K: Noise4>(
    xs: &[L::Scalar],
    ys: &[L::Scalar],
    zs: &[L::Scalar],
    ts: &[L::Scalar],
    out: &mut [L::Scalar],
) -> usize {
    // SAFETY: AVX2 is enabled here.
    unsafe { map4::<L, K>(xs, ys, zs, ts, out) }
}

/// The f32 3D kernels compiled with AVX-512VL as well: the same AVX2
/// intrinsics, but LLVM gets 32 vector registers, so two vectors (16 lanes)
/// per iteration fit without spills and one vector's gathers overlap the
/// other's arithmetic (under plain AVX2 the 16 ymm registers spill and two
/// vectors measured no faster). Bit-identical to the AVX2 build (same IEEE
/// operations; no FMA contraction).
#[target_feature(enable = "avx2,avx512f,avx512vl")]
unsafe fn map3_f32_avx512vl<K: Noise3>(
    xs: &[f32],
    ys: &[f32],
    zs: &[f32],
    freq: Option<f64>,
    out: &mut [f32],
) -> usize {
    let n16 = out.len().min(xs.len()).min(ys.len()).min(zs.len()) / 16 * 16;
    let mut i = 0;
    while i < n16 {
        // SAFETY: i + 16 ≤ n16 ≤ every slice's length; AVX2 is enabled.
        unsafe {
            let load = |s: &[f32], at: usize| {
                let value = F32x8::load(s.as_ptr().add(at));
                freq.map_or(value, |freq| F32x8::mul(value, F32x8::splat(freq)))
            };
            let r0 = K::noise3::<F32x8>(load(xs, i), load(ys, i), load(zs, i));
            let r1 = K::noise3::<F32x8>(load(xs, i + 8), load(ys, i + 8), load(zs, i + 8));
            F32x8::store(out.as_mut_ptr().add(i), r0);
            F32x8::store(out.as_mut_ptr().add(i + 8), r1);
        }
        i += 16;
    }
    // SAFETY: AVX2 is enabled; the sub-slices are in bounds.
    i + unsafe {
        match freq {
            Some(freq) => {
                scaled_map3::<F32x8, K, true>(&xs[i..], &ys[i..], &zs[i..], freq, &mut out[i..])
            }
            None => {
                scaled_map3::<F32x8, K, false>(&xs[i..], &ys[i..], &zs[i..], 1.0, &mut out[i..])
            }
        }
    }
}

/// The vector instructions a 3D f32 kernel may use.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum F32Registers {
    /// 16 ymm registers: one 8-lane vector per iteration.
    Avx2,
    /// 32 registers (AVX-512VL): two 8-lane vectors per iteration.
    Avx512Vl,
}

/// 3D noise of `basis` over the longest multiple-of-8 prefix; returns its
/// length. Bit-identical to `basis::basis_noise3`, at the points
/// `(x, y, z) · freq` when `freq` is given (each product rounded to f32, as
/// a fractal octave's `x * freq`).
///
/// # Safety
/// The CPU must support AVX2, and AVX-512F/VL as well for
/// [`F32Registers::Avx512Vl`].
pub(crate) unsafe fn basis_noise3_f32(
    basis: NoiseBasis,
    registers: F32Registers,
    [xs, ys, zs]: [&[f32]; 3],
    freq: Option<f64>,
    out: &mut [f32],
) -> usize {
    // SAFETY: the caller guarantees the features each call needs.
    unsafe {
        match (registers, basis) {
            (F32Registers::Avx2, NoiseBasis::GradientQuintic) => {
                map3_avx2::<F32x8, ImprovedNoise>(xs, ys, zs, freq, out)
            }
            (F32Registers::Avx2, NoiseBasis::GradientCubicFade) => {
                map3_avx2::<F32x8, GradientCubicFade>(xs, ys, zs, freq, out)
            }
            (F32Registers::Avx2, NoiseBasis::ValueLinear) => {
                map3_avx2::<F32x8, ValueLinear>(xs, ys, zs, freq, out)
            }
            (F32Registers::Avx2, NoiseBasis::ValueCubic) => {
                map3_avx2::<F32x8, ValueCubic>(xs, ys, zs, freq, out)
            }
            (F32Registers::Avx512Vl, NoiseBasis::GradientQuintic) => {
                map3_f32_avx512vl::<ImprovedNoise>(xs, ys, zs, freq, out)
            }
            (F32Registers::Avx512Vl, NoiseBasis::GradientCubicFade) => {
                map3_f32_avx512vl::<GradientCubicFade>(xs, ys, zs, freq, out)
            }
            (F32Registers::Avx512Vl, NoiseBasis::ValueLinear) => {
                map3_f32_avx512vl::<ValueLinear>(xs, ys, zs, freq, out)
            }
            // Tricubic value noise measured ≈ 10 % slower compiled for
            // AVX-512VL (with one or two vectors per iteration) than the
            // plain AVX2 build: it takes the AVX2 kernel.
            (F32Registers::Avx512Vl, NoiseBasis::ValueCubic) => {
                map3_avx2::<F32x8, ValueCubic>(xs, ys, zs, freq, out)
            }
        }
    }
}

/// [`basis_noise3_f32`] in f64 × 4 (AVX2 only); multiple-of-4 prefix.
///
/// # Safety
/// The CPU must support AVX2.
pub(crate) unsafe fn basis_noise3_f64(
    basis: NoiseBasis,
    [xs, ys, zs]: [&[f64]; 3],
    freq: Option<f64>,
    out: &mut [f64],
) -> usize {
    // SAFETY: the caller guarantees AVX2.
    unsafe {
        match basis {
            NoiseBasis::GradientQuintic => map3_avx2::<F64x4, ImprovedNoise>(xs, ys, zs, freq, out),
            NoiseBasis::GradientCubicFade => {
                map3_avx2::<F64x4, GradientCubicFade>(xs, ys, zs, freq, out)
            }
            NoiseBasis::ValueLinear => map3_avx2::<F64x4, ValueLinear>(xs, ys, zs, freq, out),
            NoiseBasis::ValueCubic => map3_avx2::<F64x4, ValueCubic>(xs, ys, zs, freq, out),
        }
    }
}

/// 4D noise of `basis` (bit-identical to `basis::basis_noise4`: value-cubic
/// is quadrilinear there too) over the longest prefix that is a multiple
/// of the vector width (8 for f32, 4 for f64); returns its length.
///
/// # Safety
/// The CPU must support AVX2.
pub(crate) unsafe fn basis_noise4_f32(
    basis: NoiseBasis,
    xs: &[f32],
    ys: &[f32],
    zs: &[f32],
    ts: &[f32],
    out: &mut [f32],
) -> usize {
    // SAFETY: the caller guarantees AVX2.
    unsafe { basis_noise4_avx2::<F32x8>(basis, xs, ys, zs, ts, out) }
}

/// [`basis_noise4_f32`] in f64 × 4.
///
/// # Safety
/// The CPU must support AVX2.
pub(crate) unsafe fn basis_noise4_f64(
    basis: NoiseBasis,
    xs: &[f64],
    ys: &[f64],
    zs: &[f64],
    ts: &[f64],
    out: &mut [f64],
) -> usize {
    // SAFETY: the caller guarantees AVX2.
    unsafe { basis_noise4_avx2::<F64x4>(basis, xs, ys, zs, ts, out) }
}

/// # Safety
/// The CPU must support AVX2.
#[inline(always)]
unsafe fn basis_noise4_avx2<L: Lanes>(
    basis: NoiseBasis,
    xs: &[L::Scalar],
    ys: &[L::Scalar],
    zs: &[L::Scalar],
    ts: &[L::Scalar],
    out: &mut [L::Scalar],
) -> usize {
    // SAFETY: the caller guarantees AVX2.
    unsafe {
        match basis {
            NoiseBasis::GradientQuintic => map4_avx2::<L, ImprovedNoise>(xs, ys, zs, ts, out),
            NoiseBasis::GradientCubicFade => map4_avx2::<L, GradientCubicFade>(xs, ys, zs, ts, out),
            NoiseBasis::ValueLinear | NoiseBasis::ValueCubic => {
                map4_avx2::<L, ValueLinear>(xs, ys, zs, ts, out)
            }
        }
    }
}

/// One axis of a periodic lattice over 8 f32 lanes (`periodic.rs`): the
/// index (mod 256) of the cell's lower corner, the offset, and whether the
/// upper corner wrapped to 0 (the last cell of a period); otherwise the
/// upper corner is the lower one + 1, which the pair gathers read.
struct PeriodicAxis {
    lower: __m256i,
    offset: __m256,
    wrapped: __m256i,
}

/// An axis's lattice period (an integer in [1, 2^23]) as the wrap uses
/// it: P, 1/P, P − 1 as an index, and whether P is a power of two.
#[derive(Clone, Copy)]
struct AxisPeriod {
    period: __m256,
    reciprocal: __m256,
    last: __m256i,
    power_of_two: bool,
}

impl AxisPeriod {
    /// The period of every lane, once per call. `NORMALISE`: a script's
    /// period (`periodic::lattice_period` applies).
    #[inline(always)]
    unsafe fn uniform<const NORMALISE: bool>(period: f32) -> Self {
        let period = if NORMALISE {
            lattice_period(period)
        } else {
            period
        };
        let whole = period as u32;
        unsafe {
            AxisPeriod {
                period: _mm256_set1_ps(period),
                reciprocal: _mm256_set1_ps(1.0 / period),
                last: _mm256_set1_epi32(whole as i32 - 1),
                power_of_two: whole.is_power_of_two(),
            }
        }
    }

    /// Eight lanes' periods (normalised as `lattice_period` when
    /// `NORMALISE`).
    #[inline(always)]
    unsafe fn lanes<const NORMALISE: bool>(period: __m256) -> Self {
        unsafe {
            let period = if NORMALISE {
                let whole = _mm256_floor_ps(period);
                let max = _mm256_set1_ps(lattice::MAX_PERIOD as f32);
                let in_range = _mm256_and_ps(
                    _mm256_cmp_ps::<_CMP_GE_OQ>(whole, _mm256_set1_ps(1.0)),
                    _mm256_cmp_ps::<_CMP_LE_OQ>(whole, max),
                );
                _mm256_blendv_ps(_mm256_set1_ps(256.0), whole, in_range)
            } else {
                period
            };
            AxisPeriod {
                period,
                reciprocal: _mm256_div_ps(_mm256_set1_ps(1.0), period),
                last: _mm256_sub_epi32(_mm256_cvttps_epi32(period), _mm256_set1_epi32(1)),
                power_of_two: false,
            }
        }
    }
}

/// `PeriodicCoordinate::corners` over 8 lanes, exactly, and a vector
/// whose sign bit is set in the lanes whose cell is below 2^23 in
/// magnitude (not NaN): the remainder is exact there; the scalar code
/// takes f64's `fmod` elsewhere, and the caller falls back to it for the
/// whole vector.
///
/// The remainder `c mod P` of the cell c: for a power of two, c's low
/// bits (two's complement); otherwise `c − P floor(c · (1/P))`. The
/// product is within 1/P of c/P (|c| < 2^23, 1/P and the product each
/// rounded to 2^-24 relative), so the quotient is at most one off either
/// way: `c − qP` is an exact integer in [−P, 2P), and two exact steps
/// bring it into [0, P), each a blend on the sign bit (never −0: a zero
/// difference is +0).
#[inline(always)]
unsafe fn periodic_axis_f32(x: __m256, period: &AxisPeriod) -> (PeriodicAxis, __m256) {
    unsafe {
        let floor_x = _mm256_floor_ps(x);
        let magnitude = _mm256_andnot_ps(_mm256_set1_ps(-0.0), floor_x);
        let inside = _mm256_sub_ps(magnitude, _mm256_set1_ps(8_388_608.0));
        let remainder = if period.power_of_two {
            _mm256_and_si256(_mm256_cvttps_epi32(floor_x), period.last)
        } else {
            let p = period.period;
            let quotient = _mm256_floor_ps(_mm256_mul_ps(floor_x, period.reciprocal));
            let r = _mm256_sub_ps(floor_x, _mm256_mul_ps(quotient, p));
            let r = _mm256_blendv_ps(r, _mm256_add_ps(r, p), r);
            let s = _mm256_sub_ps(r, p);
            _mm256_cvttps_epi32(_mm256_blendv_ps(s, r, s))
        };
        let axis = PeriodicAxis {
            lower: _mm256_and_si256(remainder, _mm256_set1_epi32(255)),
            offset: _mm256_sub_ps(x, floor_x),
            wrapped: _mm256_cmpeq_epi32(remainder, period.last),
        };
        (axis, inside)
    }
}

/// `P[i]` for 8 indices (the low half of a [`PERM_PAIRS`] gather).
#[inline(always)]
unsafe fn perm8(index: __m256i) -> __m256i {
    unsafe { F32x8::perm_pairs(index).0 }
}

/// The 8 corner hashes of [`gathered_corner_hashes3`] on a periodic
/// lattice: where no lane wrapped (most vectors) exactly that chain on the
/// reduced cells; otherwise one pair gather serves `P[i]` and `P[i + 1]`
/// as there, and where an axis wrapped its upper corner is index 0, whose
/// look-ups (`P[base + 0]`) are gathered only for the axes that wrapped.
#[inline(always)]
unsafe fn periodic_corner_hashes3(
    x: &PeriodicAxis,
    y: &PeriodicAxis,
    z: &PeriodicAxis,
) -> [__m256i; 8] {
    unsafe {
        let any = _mm256_or_si256(_mm256_or_si256(x.wrapped, y.wrapped), z.wrapped);
        if _mm256_testz_si256(any, any) != 0 {
            return gathered_corner_hashes3::<F32x8>(x.lower, y.lower, z.lower);
        }
        let wrapped = |axis: &PeriodicAxis| _mm256_testz_si256(axis.wrapped, axis.wrapped) == 0;
        let fix = |pair_upper: __m256i, base: __m256i, axis: &PeriodicAxis| {
            _mm256_blendv_epi8(pair_upper, perm8(base), axis.wrapped)
        };
        let (p_x0, mut p_x1) = F32x8::perm_pairs(x.lower);
        if wrapped(x) {
            p_x1 = _mm256_blendv_epi8(p_x1, _mm256_set1_epi32(PERM[0] as i32), x.wrapped);
        }
        let (a, b) = (
            _mm256_add_epi32(p_x0, y.lower),
            _mm256_add_epi32(p_x1, y.lower),
        );
        let (p_a, mut p_a1) = F32x8::perm_pairs(a);
        let (p_b, mut p_b1) = F32x8::perm_pairs(b);
        if wrapped(y) {
            p_a1 = fix(p_a1, p_x0, y);
            p_b1 = fix(p_b1, p_x1, y);
        }
        let bases = [p_a, p_b, p_a1, p_b1]; // (x, y) = 00, 10, 01, 11
        let mut lower = [_mm256_setzero_si256(); 4];
        let mut upper = [_mm256_setzero_si256(); 4];
        for corner in 0..4 {
            let (h0, h1) = F32x8::perm_pairs(_mm256_add_epi32(bases[corner], z.lower));
            lower[corner] = h0;
            upper[corner] = h1;
        }
        if wrapped(z) {
            for corner in 0..4 {
                upper[corner] = fix(upper[corner], bases[corner], z);
            }
        }
        [
            lower[0], lower[1], lower[2], lower[3], upper[0], upper[1], upper[2], upper[3],
        ]
    }
}

/// An axis's periods in [`periodic_noise3_f32`]: prepared once, or loaded
/// and prepared per vector.
#[derive(Clone, Copy)]
enum Prepared<'a> {
    Once(AxisPeriod),
    PerVector(&'a [f32]),
}

/// Periodic improved noise (`periodic::periodic_noise3`) over the longest
/// multiple-of-8 prefix, 8 f32 lanes at a time; a vector with a cell beyond
/// 2^23 or NaN runs `scalar` (the scalar function at a lane index) on its
/// lanes. Returns the prefix's length. With `NORMALISE` false the periods
/// are taken as lattice periods already (a fractal octave's, up to 2^23).
/// A period the same in every lane is prepared once per call (its
/// reciprocal, whether it is a power of two); lane periods once per vector.
/// Bit-identical to the scalar function: the same remainder, the same
/// hashes (`P` depends only on its index mod 256, so `(c + 1) mod 256` and
/// the plain lattice's `c + 1` read the same entries), the same
/// interpolation as [`ImprovedNoise`].
///
/// # Safety
/// The CPU must support AVX2.
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn periodic_noise3_f32<const NORMALISE: bool>(
    points: [&[f32]; 3],
    periods: [AxisPeriods<'_, f32>; 3],
    out: &mut [f32],
    scalar: &dyn Fn(usize) -> f32,
) -> usize {
    let n = out.len() / 8 * 8;
    for slice in points {
        assert!(
            slice.len() >= n,
            "periodic noise batch: a slice is too short"
        );
    }
    let prepare = |axis| match axis {
        AxisPeriods::Uniform(period) => {
            // SAFETY: AVX2 is enabled.
            Prepared::Once(unsafe { AxisPeriod::uniform::<NORMALISE>(period) })
        }
        AxisPeriods::Lanes(lanes) => {
            assert!(
                lanes.len() >= n,
                "periodic noise batch: a slice is too short"
            );
            Prepared::PerVector(lanes)
        }
    };
    let prepared = [
        prepare(periods[0]),
        prepare(periods[1]),
        prepare(periods[2]),
    ];
    // SAFETY: the loop reads 8 lanes at a multiple of 8 below n, within
    // every slice.
    let load = |s: &[f32], i: usize| unsafe { _mm256_loadu_ps(s.as_ptr().add(i)) };
    // SAFETY: AVX2 is enabled; n ≤ every slice's length.
    unsafe {
        if let [Prepared::Once(x), Prepared::Once(y), Prepared::Once(z)] = prepared {
            // The usual case (a script's constant period), with no choice
            // per vector.
            let uniform = [x, y, z];
            periodic_noise3_vectors(points, n, out, scalar, |axis, _| uniform[axis]);
        } else {
            let period = |axis: usize, i: usize| match prepared[axis] {
                Prepared::Once(period) => period,
                Prepared::PerVector(lanes) => AxisPeriod::lanes::<NORMALISE>(load(lanes, i)),
            };
            periodic_noise3_vectors(points, n, out, scalar, period);
        }
    }
    n
}

/// The vector loop of [`periodic_noise3_f32`] over the first `n` lanes (a
/// multiple of 8), with `period(axis, i)` the axis's period at lanes
/// `i..i + 8`.
///
/// # Safety
/// The CPU must support AVX2; every slice must have at least `n` lanes.
// (AVX2 enabled here too: a closure in a function without it was a call
// per axis, and every intrinsic in it a call.)
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn periodic_noise3_vectors(
    points: [&[f32]; 3],
    n: usize,
    out: &mut [f32],
    scalar: &dyn Fn(usize) -> f32,
    period: impl Fn(usize, usize) -> AxisPeriod,
) {
    let mut i = 0;
    while i < n {
        // SAFETY: i + 8 ≤ n ≤ every slice's length; AVX2 is enabled.
        unsafe {
            let axis = |a: usize| {
                periodic_axis_f32(_mm256_loadu_ps(points[a].as_ptr().add(i)), &period(a, i))
            };
            let ((x, in_x), (y, in_y), (z, in_z)) = (axis(0), axis(1), axis(2));
            let inside = _mm256_and_ps(_mm256_and_ps(in_x, in_y), in_z);
            if _mm256_movemask_ps(inside) == 0xFF {
                let h = periodic_corner_hashes3(&x, &y, &z);
                let value = ImprovedNoise::interpolate3::<F32x8>(&h, x.offset, y.offset, z.offset);
                _mm256_storeu_ps(out.as_mut_ptr().add(i), value);
            } else {
                for (lane, o) in out[i..i + 8].iter_mut().enumerate() {
                    *o = scalar(i + lane);
                }
            }
        }
        i += 8;
    }
}

/// `lattice::long_cell` over 8 f32 lanes: the cell `floor(x)` as a
/// wrapping i32 (for |floor(x)| < 2^31 that is exactly `floor(x) mod 2^32`
/// in two's complement) and the offset `x − floor(x)`. None when some lane
/// is beyond 2^31 in magnitude or infinite (the scalar code reduces in f64
/// there; the caller falls back to it for the whole vector). NaN gives
/// 0x8000_0000, the scalar cast's 2^31, and a NaN offset.
#[inline(always)]
unsafe fn long_cell_f32(x: __m256) -> Option<(__m256i, __m256)> {
    unsafe {
        let floor_x = _mm256_floor_ps(x);
        let magnitude = _mm256_andnot_ps(_mm256_set1_ps(-0.0), floor_x);
        let big = _mm256_cmp_ps::<_CMP_GE_OQ>(magnitude, _mm256_set1_ps(2_147_483_648.0));
        if _mm256_movemask_ps(big) != 0 {
            return None;
        }
        Some((_mm256_cvttps_epi32(floor_x), _mm256_sub_ps(x, floor_x)))
    }
}

/// `lattice::mix32` (lowbias32) on 8 lanes.
#[inline(always)]
unsafe fn mix32_x8(x: __m256i) -> __m256i {
    unsafe {
        let x = _mm256_xor_si256(x, _mm256_srli_epi32::<16>(x));
        let x = _mm256_mullo_epi32(x, _mm256_set1_epi32(0x7feb_352d));
        let x = _mm256_xor_si256(x, _mm256_srli_epi32::<15>(x));
        let x = _mm256_mullo_epi32(x, _mm256_set1_epi32(0x846c_a68b_u32 as i32));
        _mm256_xor_si256(x, _mm256_srli_epi32::<16>(x))
    }
}

/// The 8 corner hashes of a 3D cell on the long lattice (000, 100, 010,
/// 110, 001, 101, 011, 111), `LongHash`'s chain `start`, `step`, `step`.
#[inline(always)]
unsafe fn long_corner_hashes3(x: __m256i, y: __m256i, z: __m256i) -> [__m256i; 8] {
    unsafe {
        let one = _mm256_set1_epi32(1);
        let start = |c: __m256i| {
            mix32_x8(_mm256_add_epi32(
                c,
                _mm256_set1_epi32(0x9e37_79b9_u32 as i32),
            ))
        };
        let step = |h: __m256i, c: __m256i| mix32_x8(_mm256_add_epi32(h, c));
        let (x1, y1, z1) = (
            _mm256_add_epi32(x, one),
            _mm256_add_epi32(y, one),
            _mm256_add_epi32(z, one),
        );
        let (hx0, hx1) = (start(x), start(x1));
        let [aa, ba, ab, bb] = [step(hx0, y), step(hx1, y), step(hx0, y1), step(hx1, y1)];
        [
            step(aa, z),
            step(ba, z),
            step(ab, z),
            step(bb, z),
            step(aa, z1),
            step(ba, z1),
            step(ab, z1),
            step(bb, z1),
        ]
    }
}

/// 3D noise on the long lattice (`basis_kernel3` over `lattice::Long`),
/// 8 f32 lanes at a time over the longest multiple-of-8 prefix; a vector
/// with a lane beyond 2^31 runs `scalar` on its lanes. `BYTE`: the corners
/// are value noise's, valued by the hash's high byte (`LongHash::value_byte`).
#[inline(always)]
unsafe fn long_map3<F: Fade, C: Corner, const BYTE: bool>(
    xs: &[f32],
    ys: &[f32],
    zs: &[f32],
    out: &mut [f32],
    scalar: &dyn Fn(usize) -> f32,
) -> usize {
    let n = out.len().min(xs.len()).min(ys.len()).min(zs.len()) / 8 * 8;
    let mut i = 0;
    while i < n {
        // SAFETY: i + 8 ≤ n ≤ every slice's length; AVX2 is enabled.
        unsafe {
            let load = |s: &[f32]| _mm256_loadu_ps(s.as_ptr().add(i));
            let axes = (
                long_cell_f32(load(xs)),
                long_cell_f32(load(ys)),
                long_cell_f32(load(zs)),
            );
            if let (Some((cx, ox)), Some((cy, oy)), Some((cz, oz))) = axes {
                let mut h = long_corner_hashes3(cx, cy, cz);
                if BYTE {
                    h = h.map(|hash| _mm256_srli_epi32::<24>(hash));
                }
                let value = Lattice::<F, C>::interpolate3::<F32x8>(&h, ox, oy, oz);
                _mm256_storeu_ps(out.as_mut_ptr().add(i), value);
            } else {
                for (lane, o) in out[i..i + 8].iter_mut().enumerate() {
                    *o = scalar(i + lane);
                }
            }
        }
        i += 8;
    }
    n
}

/// 3D noise of `basis` on the long lattice over the longest multiple-of-8
/// prefix it handles (tricubic value noise: none, it takes the lane loop);
/// returns the prefix's length. Bit-identical to the scalar kernels: the
/// same cell, the same hash chain, Perlin's interpolation.
///
/// # Safety
/// The CPU must support AVX2.
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn long_noise3_f32(
    basis: NoiseBasis,
    xs: &[f32],
    ys: &[f32],
    zs: &[f32],
    out: &mut [f32],
    scalar: &dyn Fn(usize) -> f32,
) -> usize {
    // SAFETY: AVX2 is enabled here.
    unsafe {
        match basis {
            NoiseBasis::GradientQuintic => {
                long_map3::<QuinticFade, Gradient, false>(xs, ys, zs, out, scalar)
            }
            NoiseBasis::GradientCubicFade => {
                long_map3::<CubicFade, Gradient, false>(xs, ys, zs, out, scalar)
            }
            NoiseBasis::ValueLinear => long_map3::<NoFade, Value, true>(xs, ys, zs, out, scalar),
            NoiseBasis::ValueCubic => 0,
        }
    }
}
