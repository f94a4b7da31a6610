//! Hand-vectorised AVX2 kernels for 3D improved noise (f32 × 8, f64 × 4).
//!
//! The compiler's auto-vectoriser does not vectorise the scalar body (gathers
//! from the permutation and the gradient selects defeat its cost model), so
//! these kernels spell out the reference's operations lane-wise with
//! intrinsics: the same IEEE operations in the same order as
//! `gradient::improved_noise3`, no fused multiply-add, negation as a sign-bit
//! flip (what scalar `-u` does), and the lattice index computed exactly as
//! `lattice::lattice_cell` (NaN → index 0: `cvttps` gives 0x8000_0000, whose
//! low byte is 0, and the scalar saturating cast gives 0). So every lane is
//! bit-for-bit the scalar result (tests/noise_batch.rs checks it).

use super::lattice::{PERM, perm};
use core::arch::x86_64::*;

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

#[inline(always)]
unsafe fn perm8(index: __m256i) -> __m256i {
    unsafe {
        let masked = _mm256_and_si256(index, _mm256_set1_epi32(511));
        _mm256_i32gather_epi32::<4>(PERM.as_ptr() as *const i32, masked)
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
        let one_i = _mm256_set1_epi32(1);
        let (x1, y1, z1) = (
            _mm256_sub_ps(x, one),
            _mm256_sub_ps(y, one),
            _mm256_sub_ps(z, one),
        );
        let a = _mm256_add_epi32(perm8(cell_x), cell_y);
        let aa = _mm256_add_epi32(perm8(a), cell_z);
        let ab = _mm256_add_epi32(perm8(_mm256_add_epi32(a, one_i)), cell_z);
        let b = _mm256_add_epi32(perm8(_mm256_add_epi32(cell_x, one_i)), cell_y);
        let ba = _mm256_add_epi32(perm8(b), cell_z);
        let bb = _mm256_add_epi32(perm8(_mm256_add_epi32(b, one_i)), cell_z);
        let g000 = grad_f32(perm8(aa), x, y, z);
        let g100 = grad_f32(perm8(ba), x1, y, z);
        let g010 = grad_f32(perm8(ab), x, y1, z);
        let g110 = grad_f32(perm8(bb), x1, y1, z);
        let g001 = grad_f32(perm8(_mm256_add_epi32(aa, one_i)), x, y, z1);
        let g101 = grad_f32(perm8(_mm256_add_epi32(ba, one_i)), x1, y, z1);
        let g011 = grad_f32(perm8(_mm256_add_epi32(ab, one_i)), x, y1, z1);
        let g111 = grad_f32(perm8(_mm256_add_epi32(bb, one_i)), x1, y1, z1);
        lerp_f32(
            w,
            lerp_f32(v, lerp_f32(u, g000, g100), lerp_f32(u, g010, g110)),
            lerp_f32(v, lerp_f32(u, g001, g101), lerp_f32(u, g011, g111)),
        )
    }
}

/// Processes the longest multiple-of-8 prefix; returns its length.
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
