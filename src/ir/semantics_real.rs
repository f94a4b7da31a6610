//! The floating-point lane type the VM, the evaluator and constant folding
//! are generic over: `f32` (the VM's default, fast) and `f64` (accurate, and
//! the precision constant folding always uses).
//!
//! Besides arithmetic, the trait carries the noise entry points, scalar and
//! batch, so an instruction like `Turbulence3` runs once per batch through
//! the noise library's batch form rather than once per lane.

use std::fmt::{Debug, Display};
use std::ops::{Add, Div, Mul, Neg, Sub};

use crate::vm::noise_bridge;

pub trait Real:
    Copy
    + Send
    + Sync
    + 'static
    + PartialOrd
    + PartialEq
    + Debug
    + Display
    + Default
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    const ZERO: Self;
    const ONE: Self;
    /// `"f32"` or `"f64"`, for messages and CSV headers.
    const NAME: &'static str;

    fn from_f64(value: f64) -> Self;
    fn to_f64(self) -> f64;
    fn from_i32(value: i32) -> Self;
    /// Truncate toward zero, saturating, NaN → 0 (Rust `as`).
    fn to_i32(self) -> i32;

    fn sin(self) -> Self;
    fn cos(self) -> Self;
    fn tan(self) -> Self;
    fn asin(self) -> Self;
    fn acos(self) -> Self;
    fn atan(self) -> Self;
    fn atan2(self, x: Self) -> Self;
    fn sqrt(self) -> Self;
    fn exp(self) -> Self;
    fn ln(self) -> Self;
    fn powf(self, y: Self) -> Self;
    fn abs(self) -> Self;
    fn floor(self) -> Self;
    fn ceil(self) -> Self;
    fn is_nan(self) -> bool;

    fn noise3(x: Self, y: Self, z: Self) -> Self;
    fn noise4(x: Self, y: Self, z: Self, t: Self) -> Self;
    fn value_noise3_linear(x: Self, y: Self, z: Self) -> Self;
    fn value_noise3_cubic(x: Self, y: Self, z: Self) -> Self;
    fn value_noise4_linear(x: Self, y: Self, z: Self, t: Self) -> Self;
    fn turbulence3(x: Self, y: Self, z: Self, octaves: u32) -> Self;
    fn fbm3(x: Self, y: Self, z: Self, octaves: u32) -> Self;
    fn turbulence4(x: Self, y: Self, z: Self, t: Self, octaves: u32) -> Self;
    fn fbm4(x: Self, y: Self, z: Self, t: Self, octaves: u32) -> Self;
    fn turbulence3_band(x: Self, y: Self, z: Self, footprint: Self, max_octaves: u32) -> Self;
    fn fbm3_band(x: Self, y: Self, z: Self, footprint: Self, max_octaves: u32) -> Self;
    fn turbulence4_band(x: Self, y: Self, z: Self, t: Self, fp: Self, max_octaves: u32) -> Self;
    fn fbm4_band(x: Self, y: Self, z: Self, t: Self, fp: Self, max_octaves: u32) -> Self;
    fn spline_catmull_rom(t: Self, knots: &[Self]) -> Self;
    fn spline_linear(t: Self, knots: &[Self]) -> Self;
    /// The value of `kernel`'s intrinsic at `args` and its partials with
    /// respect to the first `kernel.differentiable_arguments()` arguments
    /// (the rest of the array is 0), from one lattice pass.
    fn value_and_partials(
        kernel: crate::ir::intrinsic::GradientKernel,
        args: &[Self],
    ) -> (Self, [Self; 4]);

    /// Batch 3D noise: `out[i] = noise3(xs[i], ys[i], zs[i])`, bit-exact
    /// with the scalar form.
    fn noise3_batch(xs: &[Self], ys: &[Self], zs: &[Self], out: &mut [Self]);
    /// Batch unfiltered turbulence.
    fn turbulence3_batch(xs: &[Self], ys: &[Self], zs: &[Self], octaves: u32, out: &mut [Self]);
    /// Batch band-limited turbulence with one footprint per lane.
    fn turbulence3_band_batch(
        xs: &[Self],
        ys: &[Self],
        zs: &[Self],
        footprints: &[Self],
        max_octaves: u32,
        out: &mut [Self],
    );

    /// A basis-noise intrinsic (`Intrinsic::is_basis_noise`: the noise
    /// quality knob, `ir::quality`) on scalar arguments.
    fn basis_intrinsic(intrinsic: crate::ir::Intrinsic, args: &[Self]) -> Self;
    /// Its batch form, one slice per argument; bit-exact with the scalar
    /// form lane by lane.
    fn basis_intrinsic_batch(intrinsic: crate::ir::Intrinsic, args: &[&[Self]], out: &mut [Self]);
}

macro_rules! impl_real {
    ($t:ty) => {
        impl Real for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const NAME: &'static str = stringify!($t);

            #[inline(always)]
            fn from_f64(value: f64) -> Self {
                value as $t
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn from_i32(value: i32) -> Self {
                value as $t
            }
            #[inline(always)]
            fn to_i32(self) -> i32 {
                self as i32
            }
            #[inline(always)]
            fn sin(self) -> Self {
                <$t>::sin(self)
            }
            #[inline(always)]
            fn cos(self) -> Self {
                <$t>::cos(self)
            }
            #[inline(always)]
            fn tan(self) -> Self {
                <$t>::tan(self)
            }
            #[inline(always)]
            fn asin(self) -> Self {
                <$t>::asin(self)
            }
            #[inline(always)]
            fn acos(self) -> Self {
                <$t>::acos(self)
            }
            #[inline(always)]
            fn atan(self) -> Self {
                <$t>::atan(self)
            }
            #[inline(always)]
            fn atan2(self, x: Self) -> Self {
                <$t>::atan2(self, x)
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                <$t>::sqrt(self)
            }
            #[inline(always)]
            fn exp(self) -> Self {
                <$t>::exp(self)
            }
            #[inline(always)]
            fn ln(self) -> Self {
                <$t>::ln(self)
            }
            #[inline(always)]
            fn powf(self, y: Self) -> Self {
                <$t>::powf(self, y)
            }
            #[inline(always)]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline(always)]
            fn floor(self) -> Self {
                <$t>::floor(self)
            }
            #[inline(always)]
            fn ceil(self) -> Self {
                <$t>::ceil(self)
            }
            #[inline(always)]
            fn is_nan(self) -> bool {
                <$t>::is_nan(self)
            }

            fn noise3(x: Self, y: Self, z: Self) -> Self {
                noise_bridge::noise3(x, y, z)
            }
            fn noise4(x: Self, y: Self, z: Self, t: Self) -> Self {
                noise_bridge::noise4(x, y, z, t)
            }
            fn value_noise3_linear(x: Self, y: Self, z: Self) -> Self {
                noise_bridge::value_noise3_linear(x, y, z)
            }
            fn value_noise3_cubic(x: Self, y: Self, z: Self) -> Self {
                noise_bridge::value_noise3_cubic(x, y, z)
            }
            fn value_noise4_linear(x: Self, y: Self, z: Self, t: Self) -> Self {
                noise_bridge::value_noise4_linear(x, y, z, t)
            }
            fn turbulence3(x: Self, y: Self, z: Self, octaves: u32) -> Self {
                noise_bridge::turbulence3(x, y, z, octaves)
            }
            fn fbm3(x: Self, y: Self, z: Self, octaves: u32) -> Self {
                noise_bridge::fbm3(x, y, z, octaves)
            }
            fn turbulence4(x: Self, y: Self, z: Self, t: Self, octaves: u32) -> Self {
                noise_bridge::turbulence4(x, y, z, t, octaves)
            }
            fn fbm4(x: Self, y: Self, z: Self, t: Self, octaves: u32) -> Self {
                noise_bridge::fbm4(x, y, z, t, octaves)
            }
            fn turbulence3_band(x: Self, y: Self, z: Self, fp: Self, max_octaves: u32) -> Self {
                noise_bridge::turbulence3_band(x, y, z, fp, max_octaves)
            }
            fn fbm3_band(x: Self, y: Self, z: Self, fp: Self, max_octaves: u32) -> Self {
                noise_bridge::fbm3_band(x, y, z, fp, max_octaves)
            }
            fn turbulence4_band(
                x: Self,
                y: Self,
                z: Self,
                t: Self,
                fp: Self,
                max_octaves: u32,
            ) -> Self {
                noise_bridge::turbulence4_band(x, y, z, t, fp, max_octaves)
            }
            fn fbm4_band(x: Self, y: Self, z: Self, t: Self, fp: Self, max_octaves: u32) -> Self {
                noise_bridge::fbm4_band(x, y, z, t, fp, max_octaves)
            }
            #[inline]
            fn spline_catmull_rom(t: Self, knots: &[Self]) -> Self {
                noise_bridge::spline_catmull_rom(t, knots)
            }
            #[inline]
            fn spline_linear(t: Self, knots: &[Self]) -> Self {
                noise_bridge::spline_linear(t, knots)
            }
            fn value_and_partials(
                kernel: crate::ir::intrinsic::GradientKernel,
                args: &[Self],
            ) -> (Self, [Self; 4]) {
                noise_bridge::value_and_partials(kernel, args)
            }
            fn noise3_batch(xs: &[Self], ys: &[Self], zs: &[Self], out: &mut [Self]) {
                noise_bridge::noise3_batch(xs, ys, zs, out)
            }
            fn turbulence3_batch(
                xs: &[Self],
                ys: &[Self],
                zs: &[Self],
                octaves: u32,
                out: &mut [Self],
            ) {
                noise_bridge::turbulence3_batch(xs, ys, zs, octaves, out)
            }
            fn turbulence3_band_batch(
                xs: &[Self],
                ys: &[Self],
                zs: &[Self],
                footprints: &[Self],
                max_octaves: u32,
                out: &mut [Self],
            ) {
                noise_bridge::turbulence3_band_batch(xs, ys, zs, footprints, max_octaves, out)
            }
            fn basis_intrinsic(intrinsic: crate::ir::Intrinsic, args: &[Self]) -> Self {
                noise_bridge::basis_intrinsic(intrinsic, args)
            }
            fn basis_intrinsic_batch(
                intrinsic: crate::ir::Intrinsic,
                args: &[&[Self]],
                out: &mut [Self],
            ) {
                noise_bridge::basis_intrinsic_batch(intrinsic, args, out)
            }
        }
    };
}

impl_real!(f32);
impl_real!(f64);
