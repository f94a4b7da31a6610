//! What a lattice kernel interpolates: a plain number (the noise value), or
//! a dual number that also carries partial derivatives (the analytic
//! gradient, `analytic_gradient.rs`). Each kernel — gradient noise, value
//! noise, Catmull-Rom, the fractal sum — is written once over
//! [`Interpolant`], so the value and its derivative cannot drift apart.
//!
//! Only the interpolated quantities are generic: lattice arithmetic (floor,
//! wrap, hashing) and the cell offsets stay on [`Real`]. For a plain number
//! every method is the identity or the `Real` operation itself, and every
//! function here is `#[inline(always)]`, so a kernel instantiated with
//! `T = R` compiles to exactly the float operations of the code as written
//! (the derivative arguments, such as a fade's slope, are dead code for `R`
//! and are removed by the optimiser).

use super::real::Real;
use core::ops::{Add, Mul, Sub};

/// A value that lattice kernels interpolate, generic over the precision `R`.
///
/// `+`, `−` and `×` must compute the value part with exactly `R`'s
/// operation (bit-exactness of the value against the plain noise depends
/// on it).
pub(crate) trait Interpolant<R: Real>:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self>
{
    /// A quantity that does not depend on the inputs (a lattice value, a
    /// formula's coefficient, an octave's amplitude).
    fn constant(value: R) -> Self;

    /// `value`, a function of input `axis` alone whose derivative there is
    /// `partial` (a fade weight and its slope).
    fn with_partial(value: R, axis: usize, partial: R) -> Self;

    /// `value`, whose partials along the first `K` inputs are `gradient`
    /// (and 0 along any others): a gradient-noise corner term, linear in
    /// the offset.
    fn with_gradient<const K: usize>(value: R, gradient: [R; K]) -> Self;

    /// `|self|`; the derivative is `sign(value) · partials`, 0 at the kink.
    fn abs(self) -> Self;

    /// Input `axis` itself (a cell offset used as an interpolation weight).
    #[inline(always)]
    fn variable(value: R, axis: usize) -> Self {
        Self::with_partial(value, axis, R::ONE)
    }
}

/// The plain number: the noise value alone.
impl<R: Real> Interpolant<R> for R {
    #[inline(always)]
    fn constant(value: R) -> Self {
        value
    }

    #[inline(always)]
    fn with_partial(value: R, _axis: usize, _partial: R) -> Self {
        value
    }

    #[inline(always)]
    fn with_gradient<const K: usize>(value: R, _gradient: [R; K]) -> Self {
        value
    }

    #[inline(always)]
    fn abs(self) -> Self {
        Real::abs(self)
    }
}

/// The reference's `lerp(t, a, b) = a + t (b − a)`.
#[inline(always)]
pub(crate) fn lerp<R: Real, T: Interpolant<R>>(t: T, a: T, b: T) -> T {
    a + t * (b - a)
}

/// Catmull-Rom interpolation between `p1` (t = 0) and `p2` (t = 1), with
/// `p0`, `p3` the outer neighbours (tangent (p2 − p0)/2 at p1):
/// `p1 + t/2 (p2 − p0 + t (2p0 − 5p1 + 4p2 − p3 + t (3(p1 − p2) + p3 − p0)))`.
#[inline(always)]
pub(crate) fn catmull_rom<R: Real, T: Interpolant<R>>(t: T, p0: T, p1: T, p2: T, p3: T) -> T {
    let coefficient = |c: f64| T::constant(R::from_f64(c));
    let half = coefficient(0.5);
    let two = coefficient(2.0);
    let three = coefficient(3.0);
    let four = coefficient(4.0);
    let five = coefficient(5.0);
    p1 + half
        * t
        * (p2 - p0
            + t * (two * p0 - five * p1 + four * p2 - p3 + t * (three * (p1 - p2) + p3 - p0)))
}
