//! `spline.rs`'s Catmull-Rom and linear splines over one knot array for
//! 8 f32 or 4 f64 lanes in AVX2 registers: what a constant-knot `spline`
//! call of the language costs once its knots are constants.
//!
//! Operation for operation the scalar functions (no FMA): `t` clamped to
//! [0, 1] with NaN → +0 (`spline::segment`'s `clamp_unit`, as two ordered
//! compares and a blend), the segment index `min(floor(t · n), n − 1)` and
//! the local parameter `t · n − index`, the segment's knots read by index
//! (from one register by a lane permutation for up to 8 f32 knots, else
//! gathered), and the same polynomial (`simd_x86::ValueCubic::catmull_rom`, the
//! vector form of `interpolant::catmull_rom`). So every lane is bit for bit
//! the scalar result (tests/noise_batch.rs checks it on every dispatch path).

use super::simd_x86::{F32x8, F64x4, Lanes, ValueCubic};
use super::spline::SplineKind;
use core::arch::x86_64::*;

/// The two operations a spline needs beyond [`Lanes`].
trait SplineLanes: Lanes {
    /// `spline::segment(t, n_segments)` per lane: the segment index and the
    /// local parameter, for `n_segments ≥ 1`.
    unsafe fn unit_segment(t: Self::V, n_segments: i32) -> (Self::I, Self::V);
    /// `table[index]` per lane.
    ///
    /// # Safety
    /// Every lane's index must be in bounds of `table`.
    unsafe fn gather(table: *const Self::Scalar, index: Self::I) -> Self::V;
}

impl SplineLanes for F32x8 {
    #[inline(always)]
    unsafe fn unit_segment(t: __m256, n_segments: i32) -> (__m256i, __m256) {
        unsafe {
            let one = _mm256_set1_ps(1.0);
            // Ordered compares: false for NaN, so NaN → +0 as in the scalar.
            let positive = _mm256_cmp_ps::<_CMP_GT_OQ>(t, _mm256_setzero_ps());
            let above_one = _mm256_cmp_ps::<_CMP_GT_OQ>(t, one);
            let clamped = _mm256_blendv_ps(_mm256_and_ps(t, positive), one, above_one);
            let scaled = _mm256_mul_ps(clamped, _mm256_set1_ps(n_segments as f32));
            // scaled ∈ [0, n]: the truncation of its floor is exact.
            let index = _mm256_min_epi32(
                _mm256_cvttps_epi32(_mm256_floor_ps(scaled)),
                _mm256_set1_epi32(n_segments - 1),
            );
            (index, _mm256_sub_ps(scaled, _mm256_cvtepi32_ps(index)))
        }
    }
    #[inline(always)]
    unsafe fn gather(table: *const f32, index: __m256i) -> __m256 {
        unsafe { _mm256_i32gather_ps::<4>(table, index) }
    }
}

impl SplineLanes for F64x4 {
    #[inline(always)]
    unsafe fn unit_segment(t: __m256d, n_segments: i32) -> (__m128i, __m256d) {
        unsafe {
            let one = _mm256_set1_pd(1.0);
            let positive = _mm256_cmp_pd::<_CMP_GT_OQ>(t, _mm256_setzero_pd());
            let above_one = _mm256_cmp_pd::<_CMP_GT_OQ>(t, one);
            let clamped = _mm256_blendv_pd(_mm256_and_pd(t, positive), one, above_one);
            let scaled = _mm256_mul_pd(clamped, _mm256_set1_pd(n_segments as f64));
            let index = _mm_min_epi32(
                _mm256_cvttpd_epi32(_mm256_floor_pd(scaled)),
                _mm_set1_epi32(n_segments - 1),
            );
            (index, _mm256_sub_pd(scaled, _mm256_cvtepi32_pd(index)))
        }
    }
    #[inline(always)]
    unsafe fn gather(table: *const f64, index: __m128i) -> __m256d {
        unsafe { _mm256_i32gather_pd::<8>(table, index) }
    }
}

/// How a kernel reads knot `index + offset` per lane.
trait Knots<L: Lanes> {
    /// # Safety
    /// `index + offset` must be a knot in every lane.
    unsafe fn read(&self, offset: i32, index: L::I) -> L::V;
}

/// By gathers from the knot array (any length).
struct GatheredKnots<L: Lanes>(*const L::Scalar);

impl<L: SplineLanes> Knots<L> for GatheredKnots<L> {
    #[inline(always)]
    unsafe fn read(&self, offset: i32, index: L::I) -> L::V {
        unsafe { L::gather(self.0.add(offset as usize), index) }
    }
}

/// Up to 8 f32 knots held in one register, read by a lane permutation
/// (`vpermps`): the same values as a gather, at a fraction of its cost.
struct RegisterKnots(__m256);

impl Knots<F32x8> for RegisterKnots {
    #[inline(always)]
    unsafe fn read(&self, offset: i32, index: __m256i) -> __m256 {
        unsafe {
            let index = _mm256_add_epi32(index, _mm256_set1_epi32(offset));
            _mm256_permutevar8x32_ps(self.0, index)
        }
    }
}

/// The spline over the longest multiple-of-`WIDTH` prefix of `ts`; returns
/// its length. `n_knots ≥ kind.min_knots()` and fits an i32.
///
/// # Safety
/// The CPU must support AVX2; `knots` must read `n_knots` knots.
#[inline(always)]
unsafe fn spline_prefix<L: SplineLanes, K: Knots<L>>(
    kind: SplineKind,
    ts: &[L::Scalar],
    knots: &K,
    n_knots: usize,
    out: &mut [L::Scalar],
) -> usize {
    // Catmull-Rom's end knots are tangent controls: n − 3 segments.
    let n_segments = match kind {
        SplineKind::CatmullRom => n_knots - 3,
        SplineKind::Linear => n_knots - 1,
    } as i32;
    let n = out.len().min(ts.len()) / L::WIDTH * L::WIDTH;
    let mut i = 0;
    while i < n {
        // SAFETY: i + WIDTH ≤ n ≤ both lengths; every index is at most
        // n_segments − 1, so index + 3 (Catmull-Rom) or index + 1 (linear)
        // is a knot.
        unsafe {
            let (index, local) = L::unit_segment(L::load(ts.as_ptr().add(i)), n_segments);
            let value = match kind {
                SplineKind::CatmullRom => {
                    let p = [
                        knots.read(0, index),
                        knots.read(1, index),
                        knots.read(2, index),
                        knots.read(3, index),
                    ];
                    ValueCubic::catmull_rom::<L>(local, p)
                }
                SplineKind::Linear => {
                    let (a, b) = (knots.read(0, index), knots.read(1, index));
                    L::add(a, L::mul(local, L::sub(b, a)))
                }
            };
            L::store(out.as_mut_ptr().add(i), value);
        }
        i += L::WIDTH;
    }
    n
}

/// Whether the kernels take `knots` (else the scalar function does).
fn vector_kernel_fits(kind: SplineKind, n_knots: usize) -> bool {
    n_knots >= kind.min_knots() && n_knots <= i32::MAX as usize
}

/// [`spline_prefix`] in f32 × 8; 0 when the knots do not fit
/// ([`SplineKind::min_knots`]).
///
/// # Safety
/// The CPU must support AVX2.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn spline_f32(
    kind: SplineKind,
    ts: &[f32],
    knots: &[f32],
    out: &mut [f32],
) -> usize {
    if !vector_kernel_fits(kind, knots.len()) {
        return 0;
    }
    // SAFETY: AVX2 is enabled; the readers cover `knots.len()` knots.
    unsafe {
        if knots.len() <= 8 {
            let mut table = [0.0f32; 8];
            table[..knots.len()].copy_from_slice(knots);
            let table = RegisterKnots(_mm256_loadu_ps(table.as_ptr()));
            spline_prefix::<F32x8, _>(kind, ts, &table, knots.len(), out)
        } else {
            let table = GatheredKnots::<F32x8>(knots.as_ptr());
            spline_prefix::<F32x8, _>(kind, ts, &table, knots.len(), out)
        }
    }
}

/// [`spline_prefix`] in f64 × 4 (gathered knots).
///
/// # Safety
/// The CPU must support AVX2.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn spline_f64(
    kind: SplineKind,
    ts: &[f64],
    knots: &[f64],
    out: &mut [f64],
) -> usize {
    if !vector_kernel_fits(kind, knots.len()) {
        return 0;
    }
    // SAFETY: AVX2 is enabled; the reader covers `knots.len()` knots.
    unsafe {
        let table = GatheredKnots::<F64x4>(knots.as_ptr());
        spline_prefix::<F64x4, _>(kind, ts, &table, knots.len(), out)
    }
}
