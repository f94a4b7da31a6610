//! The floating-point types the noise library is generic over.
//!
//! A deliberately small trait (no num-traits): only what the noise, fractal
//! and spline code needs, so the monomorphised code is exactly the scalar
//! IEEE operations written in the functions (no fused multiply-add is ever
//! introduced, which keeps every dispatch path bit-identical).

use core::fmt::{Debug, Display};
use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub};

/// `f32` or `f64`.
pub trait Real:
    Copy
    + Default
    + PartialOrd
    + Debug
    + Display
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + MulAssign
{
    const ZERO: Self;
    const ONE: Self;
    /// Name used in benchmarks and diagnostics (`"f32"` / `"f64"`).
    const NAME: &'static str;

    /// Rounds `value` to the nearest `Self` (exact for `f64`).
    fn from_f64(value: f64) -> Self;
    /// Widens to `f64` (exact for both types).
    fn to_f64(self) -> f64;
    /// Converts a small non-negative integer exactly.
    fn from_u32(value: u32) -> Self;
    fn floor(self) -> Self;
    fn abs(self) -> Self;
    /// IEEE square root (correctly rounded, so every path agrees).
    fn sqrt(self) -> Self;
    fn log2(self) -> Self;
    fn is_nan(self) -> bool;
    fn is_finite(self) -> bool;
    /// `self as i32` with Rust's saturating semantics (NaN gives 0).
    fn to_i32_saturating(self) -> i32;
    /// The magnitude from which every value is an integer (2^24 for f32,
    /// 2^53 for f64).
    const INTEGER_THRESHOLD: Self;
    /// The 32 4D gradients (see `gradient::grad4`) in this precision, so the
    /// dot product is branch-free table arithmetic.
    const GRAD4: [[Self; 4]; 32];
}

/// The 4D gradient set: all vectors with one zero component and ±1 in the
/// other three. Index bits 3-4 pick the zero axis (w, z, y, x for 0..3),
/// bits 0-2 the signs of the other three in axis order.
const fn grad4_table_f64() -> [[f64; 4]; 32] {
    let mut table = [[0.0; 4]; 32];
    let mut h = 0;
    while h < 32 {
        let zero_axis = 3 - (h >> 3); // 0 → w (index 3), …, 3 → x (index 0)
        let mut sign_bit = 0;
        let mut axis = 0;
        while axis < 4 {
            if axis != zero_axis {
                table[h][axis] = if (h >> sign_bit) & 1 == 0 { 1.0 } else { -1.0 };
                sign_bit += 1;
            }
            axis += 1;
        }
        h += 1;
    }
    table
}

const GRAD4_F64: [[f64; 4]; 32] = grad4_table_f64();

const GRAD4_F32: [[f32; 4]; 32] = {
    let mut table = [[0.0f32; 4]; 32];
    let mut h = 0;
    while h < 32 {
        let mut axis = 0;
        while axis < 4 {
            table[h][axis] = GRAD4_F64[h][axis] as f32;
            axis += 1;
        }
        h += 1;
    }
    table
};

impl Real for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const NAME: &'static str = "f32";
    const INTEGER_THRESHOLD: Self = 16_777_216.0;
    const GRAD4: [[Self; 4]; 32] = GRAD4_F32;

    #[inline(always)]
    fn from_f64(value: f64) -> Self {
        value as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
    #[inline(always)]
    fn from_u32(value: u32) -> Self {
        value as f32
    }
    #[inline(always)]
    fn floor(self) -> Self {
        f32::floor(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f32::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
    #[inline(always)]
    fn log2(self) -> Self {
        f32::log2(self)
    }
    #[inline(always)]
    fn is_nan(self) -> bool {
        f32::is_nan(self)
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f32::is_finite(self)
    }
    #[inline(always)]
    fn to_i32_saturating(self) -> i32 {
        self as i32
    }
}

impl Real for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const NAME: &'static str = "f64";
    const INTEGER_THRESHOLD: Self = 9_007_199_254_740_992.0;
    const GRAD4: [[Self; 4]; 32] = GRAD4_F64;

    #[inline(always)]
    fn from_f64(value: f64) -> Self {
        value
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn from_u32(value: u32) -> Self {
        value as f64
    }
    #[inline(always)]
    fn floor(self) -> Self {
        f64::floor(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn log2(self) -> Self {
        f64::log2(self)
    }
    #[inline(always)]
    fn is_nan(self) -> bool {
        f64::is_nan(self)
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline(always)]
    fn to_i32_saturating(self) -> i32 {
        self as i32
    }
}

/// `lanes` as a slice of `T` when the lane type `R` is `T`, `None`
/// otherwise: how the generic batch forms reach their f32 and f64 SIMD
/// kernels.
#[inline(always)]
pub(crate) fn lanes_as<R: 'static, T: 'static>(lanes: &[R]) -> Option<&[T]> {
    if core::any::TypeId::of::<R>() == core::any::TypeId::of::<T>() {
        // SAFETY: R and T are the same type (equal TypeIds), so the cast is
        // the identity.
        Some(unsafe { &*(lanes as *const [R] as *const [T]) })
    } else {
        None
    }
}

/// [`lanes_as`] for the output lanes.
#[inline(always)]
pub(crate) fn lanes_as_mut<R: 'static, T: 'static>(lanes: &mut [R]) -> Option<&mut [T]> {
    if core::any::TypeId::of::<R>() == core::any::TypeId::of::<T>() {
        // SAFETY: as in `lanes_as`.
        Some(unsafe { &mut *(lanes as *mut [R] as *mut [T]) })
    } else {
        None
    }
}
