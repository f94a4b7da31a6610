//! Hand-vectorised AVX2 kernels for improved noise: 3D (f32 × 8, f64 × 4)
//! and 4D (f32 × 8, f64 × 4).
//!
//! The compiler's auto-vectoriser does not vectorise the scalar body (gathers
//! from the permutation and the gradient selects defeat its cost model), so
//! these kernels spell out the reference's operations lane-wise with
//! intrinsics: the same IEEE operations in the same order as
//! `gradient::improved_noise3` / `improved_noise4`, no fused multiply-add,
//! negation as a sign-bit flip (what scalar `-u` does), and the lattice index
//! computed exactly as `lattice::lattice_cell` (NaN → index 0: `cvttps`
//! gives 0x8000_0000, whose low byte is 0, and the scalar saturating cast
//! gives 0). So every lane is bit-for-bit the scalar result
//! (tests/noise_batch.rs checks it on every dispatch path).
//!
//! **Paired permutation look-ups.** The reference's hash always needs
//! `P[i]` together with `P[i + 1]` (`P[X]`/`P[X+1]`, `P[A]`/`P[A+1]`, …,
//! `P[AA]`/`P[AA+1]`), so [`PERM_PAIRS`] stores both in one 32-bit entry
//! (`P[i] | P[i+1] << 16`) and one gather serves two look-ups: 7 gathers
//! per 8 lanes in 3D instead of 14, 15 in 4D instead of 30. Profiling
//! (callgrind; see benches/README.md) showed the gathers dominate.

use super::lattice::{PERM, perm};
use core::arch::x86_64::*;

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

/// The 8 corner hashes of the reference (`P[AA]`, `P[BA]`, `P[AB]`, `P[BB]`,
/// then the same `+ 1`), per lane, by scalar table look-ups (14 a lane). Used
/// by the f64 kernel, where it measured faster than 4-lane `vpgatherdd`;
/// the f32 kernel gathers 8 lanes at a time, which measured faster there.
#[inline(always)]
fn corner_hashes<const N: usize>(
    cell_x: &[i32; N],
    cell_y: &[i32; N],
    cell_z: &[i32; N],
) -> [[i32; N]; 8] {
    let mut hashes = [[0i32; N]; 8];
    for lane in 0..N {
        let (x, y, z) = (
            cell_x[lane] as u32,
            cell_y[lane] as u32,
            cell_z[lane] as u32,
        );
        let a = perm(x) + y;
        let aa = perm(a) + z;
        let ab = perm(a + 1) + z;
        let b = perm(x + 1) + y;
        let ba = perm(b) + z;
        let bb = perm(b + 1) + z;
        hashes[0][lane] = perm(aa) as i32;
        hashes[1][lane] = perm(ba) as i32;
        hashes[2][lane] = perm(ab) as i32;
        hashes[3][lane] = perm(bb) as i32;
        hashes[4][lane] = perm(aa + 1) as i32;
        hashes[5][lane] = perm(ba + 1) as i32;
        hashes[6][lane] = perm(ab + 1) as i32;
        hashes[7][lane] = perm(bb + 1) as i32;
    }
    hashes
}

/// Lattice index (`floor(x) mod 256`, as i32 lanes) and cell offset.
#[inline(always)]
unsafe fn lattice_cell_f32(x: __m256) -> (__m256i, __m256) {
    unsafe {
        let floor_x = _mm256_floor_ps(x);
        let n_wraps = _mm256_floor_ps(_mm256_mul_ps(floor_x, _mm256_set1_ps(1.0 / 256.0)));
        let wrapped = _mm256_sub_ps(floor_x, _mm256_mul_ps(n_wraps, _mm256_set1_ps(256.0)));
        let index = _mm256_and_si256(_mm256_cvttps_epi32(wrapped), _mm256_set1_epi32(255));
        (index, _mm256_sub_ps(x, floor_x))
    }
}

/// `(P[i], P[i + 1])` for 8 lanes from one gather of [`PERM_PAIRS`].
#[inline(always)]
unsafe fn perm_pairs8(index: __m256i) -> (__m256i, __m256i) {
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
unsafe fn fade_f32(t: __m256) -> __m256 {
    unsafe {
        // t*t*t*(t*(t*6 - 15) + 10), in the reference's order.
        let t3 = _mm256_mul_ps(_mm256_mul_ps(t, t), t);
        let inner = _mm256_sub_ps(_mm256_mul_ps(t, _mm256_set1_ps(6.0)), _mm256_set1_ps(15.0));
        let poly = _mm256_add_ps(_mm256_mul_ps(t, inner), _mm256_set1_ps(10.0));
        _mm256_mul_ps(t3, poly)
    }
}

#[inline(always)]
unsafe fn lerp_f32(t: __m256, a: __m256, b: __m256) -> __m256 {
    unsafe { _mm256_add_ps(a, _mm256_mul_ps(t, _mm256_sub_ps(b, a))) }
}

/// The reference's `grad(hash, x, y, z)` on 8 lanes.
#[inline(always)]
unsafe fn grad_f32(hash: __m256i, x: __m256, y: __m256, z: __m256) -> __m256 {
    unsafe {
        let h = _mm256_and_si256(hash, _mm256_set1_epi32(15));
        let h_lt_8 = _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_set1_epi32(8), h));
        let h_lt_4 = _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_set1_epi32(4), h));
        let h_12_14 = _mm256_castsi256_ps(_mm256_or_si256(
            _mm256_cmpeq_epi32(h, _mm256_set1_epi32(12)),
            _mm256_cmpeq_epi32(h, _mm256_set1_epi32(14)),
        ));
        // blendv(a, b, m) takes b where m is set.
        let u = _mm256_blendv_ps(y, x, h_lt_8);
        let v = _mm256_blendv_ps(_mm256_blendv_ps(z, x, h_12_14), y, h_lt_4);
        let sign_u = _mm256_slli_epi32::<31>(_mm256_and_si256(h, _mm256_set1_epi32(1)));
        let sign_v = _mm256_slli_epi32::<30>(_mm256_and_si256(h, _mm256_set1_epi32(2)));
        let signed_u = _mm256_xor_ps(u, _mm256_castsi256_ps(sign_u));
        let signed_v = _mm256_xor_ps(v, _mm256_castsi256_ps(sign_v));
        _mm256_add_ps(signed_u, signed_v)
    }
}

#[inline(always)]
unsafe fn improved_noise3_f32x8(x: __m256, y: __m256, z: __m256) -> __m256 {
    unsafe {
        let (cell_x, x) = lattice_cell_f32(x);
        let (cell_y, y) = lattice_cell_f32(y);
        let (cell_z, z) = lattice_cell_f32(z);
        let (u, v, w) = (fade_f32(x), fade_f32(y), fade_f32(z));
        let one = _mm256_set1_ps(1.0);
        let (x1, y1, z1) = (
            _mm256_sub_ps(x, one),
            _mm256_sub_ps(y, one),
            _mm256_sub_ps(z, one),
        );
        // The reference's chain A = P[X] + Y, AA = P[A] + Z, ..., with each
        // (P[i], P[i+1]) pair from one gather.
        let (p_x, p_x1) = perm_pairs8(cell_x);
        let (a, b) = (
            _mm256_add_epi32(p_x, cell_y),
            _mm256_add_epi32(p_x1, cell_y),
        );
        let (p_a, p_a1) = perm_pairs8(a);
        let (p_b, p_b1) = perm_pairs8(b);
        let (aa, ab) = (
            _mm256_add_epi32(p_a, cell_z),
            _mm256_add_epi32(p_a1, cell_z),
        );
        let (ba, bb) = (
            _mm256_add_epi32(p_b, cell_z),
            _mm256_add_epi32(p_b1, cell_z),
        );
        let (h_aa, h_aa1) = perm_pairs8(aa);
        let (h_ba, h_ba1) = perm_pairs8(ba);
        let (h_ab, h_ab1) = perm_pairs8(ab);
        let (h_bb, h_bb1) = perm_pairs8(bb);
        let g000 = grad_f32(h_aa, x, y, z);
        let g100 = grad_f32(h_ba, x1, y, z);
        let g010 = grad_f32(h_ab, x, y1, z);
        let g110 = grad_f32(h_bb, x1, y1, z);
        let g001 = grad_f32(h_aa1, x, y, z1);
        let g101 = grad_f32(h_ba1, x1, y, z1);
        let g011 = grad_f32(h_ab1, x, y1, z1);
        let g111 = grad_f32(h_bb1, x1, y1, z1);
        lerp_f32(
            w,
            lerp_f32(v, lerp_f32(u, g000, g100), lerp_f32(u, g010, g110)),
            lerp_f32(v, lerp_f32(u, g001, g101), lerp_f32(u, g011, g111)),
        )
    }
}

/// Processes the longest multiple-of-8 prefix; returns its length. (Two
/// vectors per iteration measured no faster: the 16 ymm registers spill.)
///
/// # Safety
/// The CPU must support AVX2; slices must have equal lengths.
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn improved_noise3_f32_avx2(
    xs: &[f32],
    ys: &[f32],
    zs: &[f32],
    out: &mut [f32],
) -> usize {
    let n = out.len() / 8 * 8;
    let mut i = 0;
    while i < n {
        // SAFETY: i + 8 ≤ n ≤ every slice's length.
        unsafe {
            let x = _mm256_loadu_ps(xs.as_ptr().add(i));
            let y = _mm256_loadu_ps(ys.as_ptr().add(i));
            let z = _mm256_loadu_ps(zs.as_ptr().add(i));
            _mm256_storeu_ps(out.as_mut_ptr().add(i), improved_noise3_f32x8(x, y, z));
        }
        i += 8;
    }
    n
}

/// [`improved_noise3_f32_avx2`] compiled with AVX-512VL as well: the same
/// intrinsics, but LLVM gets 32 vector registers, so two vectors (16
/// lanes) per iteration fit without spills and one vector's gathers
/// overlap the other's arithmetic. Bit-identical to the AVX2 kernel (same
/// IEEE operations; no FMA contraction).
///
/// # Safety
/// The CPU must support AVX2, AVX-512F and AVX-512VL; slices must have
/// equal lengths.
#[target_feature(enable = "avx2,avx512f,avx512vl")]
pub(crate) unsafe fn improved_noise3_f32_avx512vl(
    xs: &[f32],
    ys: &[f32],
    zs: &[f32],
    out: &mut [f32],
) -> usize {
    let n16 = out.len() / 16 * 16;
    let mut i = 0;
    while i < n16 {
        // SAFETY: i + 16 ≤ n16 ≤ every slice's length.
        unsafe {
            let x0 = _mm256_loadu_ps(xs.as_ptr().add(i));
            let y0 = _mm256_loadu_ps(ys.as_ptr().add(i));
            let z0 = _mm256_loadu_ps(zs.as_ptr().add(i));
            let x1 = _mm256_loadu_ps(xs.as_ptr().add(i + 8));
            let y1 = _mm256_loadu_ps(ys.as_ptr().add(i + 8));
            let z1 = _mm256_loadu_ps(zs.as_ptr().add(i + 8));
            let r0 = improved_noise3_f32x8(x0, y0, z0);
            let r1 = improved_noise3_f32x8(x1, y1, z1);
            _mm256_storeu_ps(out.as_mut_ptr().add(i), r0);
            _mm256_storeu_ps(out.as_mut_ptr().add(i + 8), r1);
        }
        i += 16;
    }
    // SAFETY: the caller's guarantees cover the sub-slices.
    i + unsafe { improved_noise3_f32_avx2(&xs[i..], &ys[i..], &zs[i..], &mut out[i..]) }
}

// ---- 4D, f32 × 8 ----

/// The 4D gradient `GRAD4[hash & 31]` (real.rs `grad4_table_f64`) dotted
/// with (x, y, z, w) on 8 lanes. The components are built from the hash
/// bits instead of looked up: bits 3-4 (`q`) pick the zero axis (q = 0 → w,
/// 1 → z, 2 → y, 3 → x), bits 0-2 the signs of the other three axes in axis
/// order. Each component is exactly the table's ±1.0 or +0.0, and the dot
/// product is the scalar `((gx·x + gy·y) + gz·z) + gw·w`, so the result is
/// bit-identical (zeros' signs included).
#[inline(always)]
unsafe fn grad4_f32(hash: __m256i, x: __m256, y: __m256, z: __m256, w: __m256) -> __m256 {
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

/// One t-slice of 4D noise: the 8 corner gradients (hashes in the order
/// aaa, baa, aba, bba, aab, bab, abb, bbb) interpolated along x, then y,
/// then z, as the scalar `slice` closure of `gradient_noise4_with_fade`.
/// `offsets` = [x, x − 1, y, y − 1, z, z − 1].
#[inline(always)]
unsafe fn noise4_t_slice_f32(
    hashes: &[__m256i; 8],
    fades: &[__m256; 3],
    offsets: &[__m256; 6],
    t_off: __m256,
) -> __m256 {
    unsafe {
        let [x, x1, y, y1, z, z1] = *offsets;
        let [fade_x, fade_y, fade_z] = *fades;
        lerp_f32(
            fade_z,
            lerp_f32(
                fade_y,
                lerp_f32(
                    fade_x,
                    grad4_f32(hashes[0], x, y, z, t_off),
                    grad4_f32(hashes[1], x1, y, z, t_off),
                ),
                lerp_f32(
                    fade_x,
                    grad4_f32(hashes[2], x, y1, z, t_off),
                    grad4_f32(hashes[3], x1, y1, z, t_off),
                ),
            ),
            lerp_f32(
                fade_y,
                lerp_f32(
                    fade_x,
                    grad4_f32(hashes[4], x, y, z1, t_off),
                    grad4_f32(hashes[5], x1, y, z1, t_off),
                ),
                lerp_f32(
                    fade_x,
                    grad4_f32(hashes[6], x, y1, z1, t_off),
                    grad4_f32(hashes[7], x1, y1, z1, t_off),
                ),
            ),
        )
    }
}

/// `gradient::improved_noise4` on 8 lanes: the chained hash one level
/// deeper than 3D, 15 paired gathers for the 30 look-ups.
#[inline(always)]
unsafe fn improved_noise4_f32x8(x: __m256, y: __m256, z: __m256, t: __m256) -> __m256 {
    unsafe {
        let (cell_x, x) = lattice_cell_f32(x);
        let (cell_y, y) = lattice_cell_f32(y);
        let (cell_z, z) = lattice_cell_f32(z);
        let (cell_t, t) = lattice_cell_f32(t);
        let (fade_x, fade_y, fade_z, fade_t) = (fade_f32(x), fade_f32(y), fade_f32(z), fade_f32(t));
        let one = _mm256_set1_ps(1.0);
        let (x1, y1, z1, t1) = (
            _mm256_sub_ps(x, one),
            _mm256_sub_ps(y, one),
            _mm256_sub_ps(z, one),
            _mm256_sub_ps(t, one),
        );
        let (p_x, p_x1) = perm_pairs8(cell_x);
        let (a, b) = (
            _mm256_add_epi32(p_x, cell_y),
            _mm256_add_epi32(p_x1, cell_y),
        );
        let (p_a, p_a1) = perm_pairs8(a);
        let (p_b, p_b1) = perm_pairs8(b);
        let (aa, ab) = (
            _mm256_add_epi32(p_a, cell_z),
            _mm256_add_epi32(p_a1, cell_z),
        );
        let (ba, bb) = (
            _mm256_add_epi32(p_b, cell_z),
            _mm256_add_epi32(p_b1, cell_z),
        );
        let (p_aa, p_aa1) = perm_pairs8(aa);
        let (p_ab, p_ab1) = perm_pairs8(ab);
        let (p_ba, p_ba1) = perm_pairs8(ba);
        let (p_bb, p_bb1) = perm_pairs8(bb);
        let (aaa, aab) = (
            _mm256_add_epi32(p_aa, cell_t),
            _mm256_add_epi32(p_aa1, cell_t),
        );
        let (aba, abb) = (
            _mm256_add_epi32(p_ab, cell_t),
            _mm256_add_epi32(p_ab1, cell_t),
        );
        let (baa, bab) = (
            _mm256_add_epi32(p_ba, cell_t),
            _mm256_add_epi32(p_ba1, cell_t),
        );
        let (bba, bbb) = (
            _mm256_add_epi32(p_bb, cell_t),
            _mm256_add_epi32(p_bb1, cell_t),
        );
        // Corner hashes P[corner + dt] for dt = 0 (.0) and 1 (.1).
        let h_aaa = perm_pairs8(aaa);
        let h_baa = perm_pairs8(baa);
        let h_aba = perm_pairs8(aba);
        let h_bba = perm_pairs8(bba);
        let h_aab = perm_pairs8(aab);
        let h_bab = perm_pairs8(bab);
        let h_abb = perm_pairs8(abb);
        let h_bbb = perm_pairs8(bbb);
        let corners_t0 = [
            h_aaa.0, h_baa.0, h_aba.0, h_bba.0, h_aab.0, h_bab.0, h_abb.0, h_bbb.0,
        ];
        let corners_t1 = [
            h_aaa.1, h_baa.1, h_aba.1, h_bba.1, h_aab.1, h_bab.1, h_abb.1, h_bbb.1,
        ];
        let offsets = [x, x1, y, y1, z, z1];
        let fades = [fade_x, fade_y, fade_z];
        let slice0 = noise4_t_slice_f32(&corners_t0, &fades, &offsets, t);
        let slice1 = noise4_t_slice_f32(&corners_t1, &fades, &offsets, t1);
        lerp_f32(fade_t, slice0, slice1)
    }
}

/// 4D improved noise over the longest multiple-of-8 prefix; returns its
/// length.
///
/// # Safety
/// The CPU must support AVX2; slices must have equal lengths.
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn improved_noise4_f32_avx2(
    xs: &[f32],
    ys: &[f32],
    zs: &[f32],
    ts: &[f32],
    out: &mut [f32],
) -> usize {
    let n = out.len() / 8 * 8;
    let mut i = 0;
    while i < n {
        // SAFETY: i + 8 ≤ n ≤ every slice's length.
        unsafe {
            let x = _mm256_loadu_ps(xs.as_ptr().add(i));
            let y = _mm256_loadu_ps(ys.as_ptr().add(i));
            let z = _mm256_loadu_ps(zs.as_ptr().add(i));
            let t = _mm256_loadu_ps(ts.as_ptr().add(i));
            _mm256_storeu_ps(out.as_mut_ptr().add(i), improved_noise4_f32x8(x, y, z, t));
        }
        i += 8;
    }
    n
}

// ---- f64 × 4: indices in 4 × i32 (__m128i), values in __m256d ----

#[inline(always)]
unsafe fn lattice_cell_f64(x: __m256d) -> (__m128i, __m256d) {
    unsafe {
        let floor_x = _mm256_floor_pd(x);
        let n_wraps = _mm256_floor_pd(_mm256_mul_pd(floor_x, _mm256_set1_pd(1.0 / 256.0)));
        let wrapped = _mm256_sub_pd(floor_x, _mm256_mul_pd(n_wraps, _mm256_set1_pd(256.0)));
        let index = _mm_and_si128(_mm256_cvttpd_epi32(wrapped), _mm_set1_epi32(255));
        (index, _mm256_sub_pd(x, floor_x))
    }
}

#[inline(always)]
unsafe fn fade_f64(t: __m256d) -> __m256d {
    unsafe {
        let t3 = _mm256_mul_pd(_mm256_mul_pd(t, t), t);
        let inner = _mm256_sub_pd(_mm256_mul_pd(t, _mm256_set1_pd(6.0)), _mm256_set1_pd(15.0));
        let poly = _mm256_add_pd(_mm256_mul_pd(t, inner), _mm256_set1_pd(10.0));
        _mm256_mul_pd(t3, poly)
    }
}

#[inline(always)]
unsafe fn lerp_f64(t: __m256d, a: __m256d, b: __m256d) -> __m256d {
    unsafe { _mm256_add_pd(a, _mm256_mul_pd(t, _mm256_sub_pd(b, a))) }
}

/// A 32-bit lane mask widened to 64-bit lanes (sign extension keeps −1).
#[inline(always)]
unsafe fn widen_mask(mask: __m128i) -> __m256d {
    unsafe { _mm256_castsi256_pd(_mm256_cvtepi32_epi64(mask)) }
}

#[inline(always)]
unsafe fn grad_f64(hash: __m128i, x: __m256d, y: __m256d, z: __m256d) -> __m256d {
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

#[inline(always)]
unsafe fn improved_noise3_f64x4(x: __m256d, y: __m256d, z: __m256d) -> __m256d {
    unsafe {
        let (cell_x, x) = lattice_cell_f64(x);
        let (cell_y, y) = lattice_cell_f64(y);
        let (cell_z, z) = lattice_cell_f64(z);
        let (u, v, w) = (fade_f64(x), fade_f64(y), fade_f64(z));
        let one = _mm256_set1_pd(1.0);
        let (x1, y1, z1) = (
            _mm256_sub_pd(x, one),
            _mm256_sub_pd(y, one),
            _mm256_sub_pd(z, one),
        );
        let mut cells = [[0i32; 4]; 3];
        _mm_storeu_si128(cells[0].as_mut_ptr() as *mut __m128i, cell_x);
        _mm_storeu_si128(cells[1].as_mut_ptr() as *mut __m128i, cell_y);
        _mm_storeu_si128(cells[2].as_mut_ptr() as *mut __m128i, cell_z);
        let hashes = corner_hashes(&cells[0], &cells[1], &cells[2]);
        let hash = |c: usize| _mm_loadu_si128(hashes[c].as_ptr() as *const __m128i);
        let g000 = grad_f64(hash(0), x, y, z);
        let g100 = grad_f64(hash(1), x1, y, z);
        let g010 = grad_f64(hash(2), x, y1, z);
        let g110 = grad_f64(hash(3), x1, y1, z);
        let g001 = grad_f64(hash(4), x, y, z1);
        let g101 = grad_f64(hash(5), x1, y, z1);
        let g011 = grad_f64(hash(6), x, y1, z1);
        let g111 = grad_f64(hash(7), x1, y1, z1);
        lerp_f64(
            w,
            lerp_f64(v, lerp_f64(u, g000, g100), lerp_f64(u, g010, g110)),
            lerp_f64(v, lerp_f64(u, g001, g101), lerp_f64(u, g011, g111)),
        )
    }
}

/// Processes the longest multiple-of-4 prefix; returns its length.
///
/// # Safety
/// The CPU must support AVX2; slices must have equal lengths.
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn improved_noise3_f64_avx2(
    xs: &[f64],
    ys: &[f64],
    zs: &[f64],
    out: &mut [f64],
) -> usize {
    let n = out.len() / 4 * 4;
    let mut i = 0;
    while i < n {
        // SAFETY: i + 4 ≤ n ≤ every slice's length.
        unsafe {
            let x = _mm256_loadu_pd(xs.as_ptr().add(i));
            let y = _mm256_loadu_pd(ys.as_ptr().add(i));
            let z = _mm256_loadu_pd(zs.as_ptr().add(i));
            _mm256_storeu_pd(out.as_mut_ptr().add(i), improved_noise3_f64x4(x, y, z));
        }
        i += 4;
    }
    n
}

// ---- 4D, f64 × 4: indices in 4 × i32 (__m128i), values in __m256d ----

/// `(P[i], P[i + 1])` for 4 lanes from one gather of [`PERM_PAIRS`].
#[inline(always)]
unsafe fn perm_pairs4(index: __m128i) -> (__m128i, __m128i) {
    unsafe {
        let masked = _mm_and_si128(index, _mm_set1_epi32(511));
        let pairs = _mm_i32gather_epi32::<4>(PERM_PAIRS.as_ptr() as *const i32, masked);
        (
            _mm_and_si128(pairs, _mm_set1_epi32(0xFFFF)),
            _mm_srli_epi32::<16>(pairs),
        )
    }
}

/// [`grad4_f32`] in f64 lanes: the same component construction on the hash
/// widened to 64 bits (1.0 = 0x3FF0…, sign bit 63).
#[inline(always)]
unsafe fn grad4_f64(hash: __m128i, x: __m256d, y: __m256d, z: __m256d, w: __m256d) -> __m256d {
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

/// One t-slice of 4D noise: the 8 corner gradients (hashes in the order
/// aaa, baa, aba, bba, aab, bab, abb, bbb) interpolated along x, then y,
/// then z, as the scalar `slice` closure of `gradient_noise4_with_fade`.
/// `offsets` = [x, x − 1, y, y − 1, z, z − 1].
#[inline(always)]
unsafe fn noise4_t_slice_f64(
    hashes: &[__m128i; 8],
    fades: &[__m256d; 3],
    offsets: &[__m256d; 6],
    t_off: __m256d,
) -> __m256d {
    unsafe {
        let [x, x1, y, y1, z, z1] = *offsets;
        let [fade_x, fade_y, fade_z] = *fades;
        lerp_f64(
            fade_z,
            lerp_f64(
                fade_y,
                lerp_f64(
                    fade_x,
                    grad4_f64(hashes[0], x, y, z, t_off),
                    grad4_f64(hashes[1], x1, y, z, t_off),
                ),
                lerp_f64(
                    fade_x,
                    grad4_f64(hashes[2], x, y1, z, t_off),
                    grad4_f64(hashes[3], x1, y1, z, t_off),
                ),
            ),
            lerp_f64(
                fade_y,
                lerp_f64(
                    fade_x,
                    grad4_f64(hashes[4], x, y, z1, t_off),
                    grad4_f64(hashes[5], x1, y, z1, t_off),
                ),
                lerp_f64(
                    fade_x,
                    grad4_f64(hashes[6], x, y1, z1, t_off),
                    grad4_f64(hashes[7], x1, y1, z1, t_off),
                ),
            ),
        )
    }
}

/// `gradient::improved_noise4` on 4 f64 lanes (see [`improved_noise4_f32x8`]).
#[inline(always)]
unsafe fn improved_noise4_f64x4(x: __m256d, y: __m256d, z: __m256d, t: __m256d) -> __m256d {
    unsafe {
        let (cell_x, x) = lattice_cell_f64(x);
        let (cell_y, y) = lattice_cell_f64(y);
        let (cell_z, z) = lattice_cell_f64(z);
        let (cell_t, t) = lattice_cell_f64(t);
        let (fade_x, fade_y, fade_z, fade_t) = (fade_f64(x), fade_f64(y), fade_f64(z), fade_f64(t));
        let one = _mm256_set1_pd(1.0);
        let (x1, y1, z1, t1) = (
            _mm256_sub_pd(x, one),
            _mm256_sub_pd(y, one),
            _mm256_sub_pd(z, one),
            _mm256_sub_pd(t, one),
        );
        let (p_x, p_x1) = perm_pairs4(cell_x);
        let (a, b) = (_mm_add_epi32(p_x, cell_y), _mm_add_epi32(p_x1, cell_y));
        let (p_a, p_a1) = perm_pairs4(a);
        let (p_b, p_b1) = perm_pairs4(b);
        let (aa, ab) = (_mm_add_epi32(p_a, cell_z), _mm_add_epi32(p_a1, cell_z));
        let (ba, bb) = (_mm_add_epi32(p_b, cell_z), _mm_add_epi32(p_b1, cell_z));
        let (p_aa, p_aa1) = perm_pairs4(aa);
        let (p_ab, p_ab1) = perm_pairs4(ab);
        let (p_ba, p_ba1) = perm_pairs4(ba);
        let (p_bb, p_bb1) = perm_pairs4(bb);
        let (aaa, aab) = (_mm_add_epi32(p_aa, cell_t), _mm_add_epi32(p_aa1, cell_t));
        let (aba, abb) = (_mm_add_epi32(p_ab, cell_t), _mm_add_epi32(p_ab1, cell_t));
        let (baa, bab) = (_mm_add_epi32(p_ba, cell_t), _mm_add_epi32(p_ba1, cell_t));
        let (bba, bbb) = (_mm_add_epi32(p_bb, cell_t), _mm_add_epi32(p_bb1, cell_t));
        let h_aaa = perm_pairs4(aaa);
        let h_baa = perm_pairs4(baa);
        let h_aba = perm_pairs4(aba);
        let h_bba = perm_pairs4(bba);
        let h_aab = perm_pairs4(aab);
        let h_bab = perm_pairs4(bab);
        let h_abb = perm_pairs4(abb);
        let h_bbb = perm_pairs4(bbb);
        let corners_t0 = [
            h_aaa.0, h_baa.0, h_aba.0, h_bba.0, h_aab.0, h_bab.0, h_abb.0, h_bbb.0,
        ];
        let corners_t1 = [
            h_aaa.1, h_baa.1, h_aba.1, h_bba.1, h_aab.1, h_bab.1, h_abb.1, h_bbb.1,
        ];
        let offsets = [x, x1, y, y1, z, z1];
        let fades = [fade_x, fade_y, fade_z];
        let slice0 = noise4_t_slice_f64(&corners_t0, &fades, &offsets, t);
        let slice1 = noise4_t_slice_f64(&corners_t1, &fades, &offsets, t1);
        lerp_f64(fade_t, slice0, slice1)
    }
}

/// 4D improved noise over the longest multiple-of-4 prefix; returns its
/// length.
///
/// # Safety
/// The CPU must support AVX2; slices must have equal lengths.
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn improved_noise4_f64_avx2(
    xs: &[f64],
    ys: &[f64],
    zs: &[f64],
    ts: &[f64],
    out: &mut [f64],
) -> usize {
    let n = out.len() / 4 * 4;
    let mut i = 0;
    while i < n {
        // SAFETY: i + 4 ≤ n ≤ every slice's length.
        unsafe {
            let x = _mm256_loadu_pd(xs.as_ptr().add(i));
            let y = _mm256_loadu_pd(ys.as_ptr().add(i));
            let z = _mm256_loadu_pd(zs.as_ptr().add(i));
            let t = _mm256_loadu_pd(ts.as_ptr().add(i));
            _mm256_storeu_pd(out.as_mut_ptr().add(i), improved_noise4_f64x4(x, y, z, t));
        }
        i += 4;
    }
    n
}
