//! Analytic gradients of the noise family, for automatic-differentiation
//! bump mapping (`ir::autodiff`): each function returns the noise value
//! **and** its partial derivatives from one pass over the lattice.
//!
//! Named for what it returns — the exact ("analytic") gradient, as against
//! the finite differences it replaces in bump mapping — and kept apart from
//! `gradient.rs`, which is gradient *noise*.
//!
//! # How
//!
//! The kernels (`gradient.rs`, `value.rs`, `fractal.rs`) are written once
//! over the trait `Interpolant` (`interpolant.rs`); this file instantiates
//! them with forward-mode dual numbers [`Dual`]: a value plus `N` partials, with
//! `(a + b)' = a' + b'`, `(a b)' = a' b + a b'`. `Dual`'s operators compute
//! the value part with exactly the plain operation, so the value is
//! **bit-identical** to the plain noise (tests check it), and the partials
//! are those of the exact piecewise polynomial, not an approximation:
//!
//! - improved noise: the corner terms `grad(h, x−i, y−j, z−k)` are linear
//!   (their gradient is the selected ±1 lattice direction), the fade
//!   `f(t) = 6t⁵ − 15t⁴ + 10t³` has `f'(t) = 30 t² (t − 1)²`, the cubic
//!   fade `3t² − 2t³` has `6 t (1 − t)`; the lerps chain them (Perlin
//!   2002, the same derivation as Quílez's "analytic noise derivatives").
//! - value noise: the corner values are constants; only the interpolation
//!   weights (linear `t`, or Catmull-Rom) carry derivatives.
//! - fractals: `d/dp g^i |n(L^i p)| = g^i L^i sign(n) ∇n(L^i p)`
//!   (`sign(0) = 0`: the kink of `|n|` gets derivative 0); band-limited
//!   sums treat the footprint as locally constant, so the fade weight of
//!   the partial octave multiplies its gradient and dropped octaves (a
//!   constant mean) contribute nothing.
//!
//! At lattice points each formula is the one-sided derivative of the cell
//! the point belongs to (`floor`), which for these C1 noises equals the
//! two-sided one (the fade's slope is 0 there); value noise linear is only
//! C0 across cells and gets the derivative of the cell above.

use super::basis::{NoiseBasis, basis_kernel3, basis_kernel4};
use super::fractal::{
    FractalParams, OctaveNoise, OctavePlan, fractal3, fractal4, full_plan, octave_plan,
};
use super::gradient::{FadeCurve, gradient_noise3, gradient_noise4};
use super::interpolant::{Interpolant, catmull_rom};
use super::lattice::{LatticeCoordinate, Long, NoiseLattice};
use super::real::Real;
use super::spline::segment;
use super::value::{quadrilinear_value_noise, tricubic_value_noise, trilinear_value_noise};
use core::ops::{Add, Mul, Sub};

/// A forward-mode dual number: `value` and its partials with respect to
/// `N` inputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<R, const N: usize> {
    pub value: R,
    pub partials: [R; N],
}

impl<R: Real, const N: usize> Add for Dual<R, N> {
    type Output = Self;
    #[inline(always)]
    fn add(self, other: Self) -> Self {
        let mut partials = self.partials;
        for (p, q) in partials.iter_mut().zip(other.partials) {
            *p += q;
        }
        Dual {
            value: self.value + other.value,
            partials,
        }
    }
}

impl<R: Real, const N: usize> Sub for Dual<R, N> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, other: Self) -> Self {
        let mut partials = self.partials;
        for (p, q) in partials.iter_mut().zip(other.partials) {
            *p = *p - q;
        }
        Dual {
            value: self.value - other.value,
            partials,
        }
    }
}

impl<R: Real, const N: usize> Mul for Dual<R, N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, other: Self) -> Self {
        let mut partials = [R::ZERO; N];
        for (k, p) in partials.iter_mut().enumerate() {
            *p = self.partials[k] * other.value + self.value * other.partials[k];
        }
        Dual {
            value: self.value * other.value,
            partials,
        }
    }
}

impl<R: Real, const N: usize> Interpolant<R> for Dual<R, N> {
    #[inline(always)]
    fn constant(value: R) -> Self {
        Dual {
            value,
            partials: [R::ZERO; N],
        }
    }

    #[inline(always)]
    fn with_partial(value: R, axis: usize, partial: R) -> Self {
        let mut partials = [R::ZERO; N];
        partials[axis] = partial;
        Dual { value, partials }
    }

    #[inline(always)]
    fn with_gradient<const K: usize>(value: R, gradient: [R; K]) -> Self {
        let mut partials = [R::ZERO; N];
        partials[..K].copy_from_slice(&gradient);
        Dual { value, partials }
    }

    #[inline(always)]
    fn abs(self) -> Self {
        let sign = if self.value > R::ZERO {
            R::ONE
        } else if self.value < R::ZERO {
            -R::ONE
        } else {
            R::ZERO
        };
        Dual {
            value: self.value.abs(),
            partials: self.partials.map(|p| p * sign),
        }
    }
}

/// Perlin's improved noise and its gradient `(∂/∂x, ∂/∂y, ∂/∂z)`; the value
/// is bit-identical to [`improved_noise3`](super::improved_noise3).
#[inline(always)]
pub fn improved_noise3_with_gradient<R: Real>(x: R, y: R, z: R) -> (R, [R; 3]) {
    let d: Dual<R, 3> = gradient_noise3(x, y, z, FadeCurve::Quintic);
    (d.value, d.partials)
}

/// 4D improved noise and its gradient `(∂/∂x, ∂/∂y, ∂/∂z, ∂/∂t)`.
#[inline(always)]
pub fn improved_noise4_with_gradient<R: Real>(x: R, y: R, z: R, t: R) -> (R, [R; 4]) {
    let d: Dual<R, 4> = gradient_noise4(x, y, z, t, FadeCurve::Quintic);
    (d.value, d.partials)
}

/// Cubic-fade gradient noise and its gradient.
#[inline(always)]
pub fn gradient_noise3_cubic_fade_with_gradient<R: Real>(x: R, y: R, z: R) -> (R, [R; 3]) {
    let d: Dual<R, 3> = gradient_noise3(x, y, z, FadeCurve::Cubic);
    (d.value, d.partials)
}

/// 4D cubic-fade gradient noise and its gradient.
#[inline(always)]
pub fn gradient_noise4_cubic_fade_with_gradient<R: Real>(x: R, y: R, z: R, t: R) -> (R, [R; 4]) {
    let d: Dual<R, 4> = gradient_noise4(x, y, z, t, FadeCurve::Cubic);
    (d.value, d.partials)
}

/// Trilinear value noise and its gradient (value bit-identical to
/// [`value_noise3_linear`](super::value_noise3_linear)).
#[inline(always)]
pub fn value_noise3_linear_with_gradient<R: Real>(x: R, y: R, z: R) -> (R, [R; 3]) {
    let d: Dual<R, 3> = trilinear_value_noise(x, y, z);
    (d.value, d.partials)
}

/// Quadrilinear 4D value noise and its gradient.
#[inline(always)]
pub fn value_noise4_linear_with_gradient<R: Real>(x: R, y: R, z: R, t: R) -> (R, [R; 4]) {
    let d: Dual<R, 4> = quadrilinear_value_noise(x, y, z, t);
    (d.value, d.partials)
}

/// Tricubic Catmull-Rom value noise and its gradient.
#[inline(always)]
pub fn value_noise3_cubic_with_gradient<R: Real>(x: R, y: R, z: R) -> (R, [R; 3]) {
    let d: Dual<R, 3> = tricubic_value_noise(x, y, z);
    (d.value, d.partials)
}

/// 3D noise of `basis` and its gradient.
#[inline(always)]
pub fn basis_noise3_with_gradient<R: Real>(basis: NoiseBasis, x: R, y: R, z: R) -> (R, [R; 3]) {
    match basis {
        NoiseBasis::ValueLinear => value_noise3_linear_with_gradient(x, y, z),
        NoiseBasis::ValueCubic => value_noise3_cubic_with_gradient(x, y, z),
        NoiseBasis::GradientCubicFade => gradient_noise3_cubic_fade_with_gradient(x, y, z),
        NoiseBasis::GradientQuintic => improved_noise3_with_gradient(x, y, z),
    }
}

/// 4D noise of `basis` and its gradient (`ValueCubic` is quadrilinear in
/// 4D, as in [`basis_noise4`](super::basis_noise4)).
#[inline(always)]
pub fn basis_noise4_with_gradient<R: Real>(
    basis: NoiseBasis,
    x: R,
    y: R,
    z: R,
    t: R,
) -> (R, [R; 4]) {
    match basis {
        NoiseBasis::ValueLinear | NoiseBasis::ValueCubic => {
            value_noise4_linear_with_gradient(x, y, z, t)
        }
        NoiseBasis::GradientCubicFade => gradient_noise4_cubic_fade_with_gradient(x, y, z, t),
        NoiseBasis::GradientQuintic => improved_noise4_with_gradient(x, y, z, t),
    }
}

/// [`basis_noise3_with_gradient`] on `lattice`.
#[inline(always)]
pub fn basis_noise3_on_with_gradient<R: Real>(
    lattice: NoiseLattice,
    basis: NoiseBasis,
    x: R,
    y: R,
    z: R,
) -> (R, [R; 3]) {
    match lattice {
        NoiseLattice::Perlin => basis_noise3_with_gradient(basis, x, y, z),
        NoiseLattice::Long => {
            let d: Dual<R, 3> = basis_kernel3(basis, Long(x), Long(y), Long(z));
            (d.value, d.partials)
        }
    }
}

/// [`basis_noise4_with_gradient`] on `lattice`.
#[inline(always)]
pub fn basis_noise4_on_with_gradient<R: Real>(
    lattice: NoiseLattice,
    basis: NoiseBasis,
    x: R,
    y: R,
    z: R,
    t: R,
) -> (R, [R; 4]) {
    match lattice {
        NoiseLattice::Perlin => basis_noise4_with_gradient(basis, x, y, z, t),
        NoiseLattice::Long => {
            let d: Dual<R, 4> = basis_kernel4(basis, Long(x), Long(y), Long(z), Long(t));
            (d.value, d.partials)
        }
    }
}

/// An octave's basis noise and its gradient at `q = freq · p`, as a dual
/// in `p`: the chain rule multiplies the gradient by `freq`.
impl<R: Real> OctaveNoise<R, 3> for Dual<R, 3> {
    #[inline(always)]
    fn octave_noise<C: LatticeCoordinate<Real = R>>(basis: NoiseBasis, q: [C; 3], freq: R) -> Self {
        let d: Dual<R, 3> = basis_kernel3(basis, q[0], q[1], q[2]);
        Dual {
            value: d.value,
            partials: d.partials.map(|g| g * freq),
        }
    }
}

impl<R: Real> OctaveNoise<R, 4> for Dual<R, 4> {
    #[inline(always)]
    fn octave_noise<C: LatticeCoordinate<Real = R>>(basis: NoiseBasis, q: [C; 4], freq: R) -> Self {
        let d: Dual<R, 4> = basis_kernel4(basis, q[0], q[1], q[2], q[3]);
        Dual {
            value: d.value,
            partials: d.partials.map(|g| g * freq),
        }
    }
}

/// The 3D fractal sum and its gradient: the value is bit-identical to the
/// plain sum's, the gradient is `Σ term_i'`.
#[inline(always)]
fn fractal3_with_gradient<R: Real>(
    p: [R; 3],
    plan: OctavePlan<R>,
    params: &FractalParams,
    absolute: bool,
) -> (R, [R; 3]) {
    let d: Dual<R, 3> = fractal3(p, plan, params, absolute);
    (d.value, d.partials)
}

/// The 4D fractal sum and its gradient.
#[inline(always)]
fn fractal4_with_gradient<R: Real>(
    p: [R; 3],
    t: R,
    plan: OctavePlan<R>,
    params: &FractalParams,
    absolute: bool,
) -> (R, [R; 4]) {
    let d: Dual<R, 4> = fractal4(p, t, plan, params, absolute);
    (d.value, d.partials)
}

/// [`turbulence3`](super::turbulence3) and its gradient.
pub fn turbulence3_with_gradient<R: Real>(p: [R; 3], params: &FractalParams) -> (R, [R; 3]) {
    fractal3_with_gradient(p, full_plan(params), params, true)
}

/// [`fbm3`](super::fbm3) and its gradient.
pub fn fbm3_with_gradient<R: Real>(p: [R; 3], params: &FractalParams) -> (R, [R; 3]) {
    fractal3_with_gradient(p, full_plan(params), params, false)
}

/// [`turbulence4`](super::turbulence4) and its gradient (x, y, z, t).
pub fn turbulence4_with_gradient<R: Real>(p: [R; 3], t: R, params: &FractalParams) -> (R, [R; 4]) {
    fractal4_with_gradient(p, t, full_plan(params), params, true)
}

/// [`fbm4`](super::fbm4) and its gradient.
pub fn fbm4_with_gradient<R: Real>(p: [R; 3], t: R, params: &FractalParams) -> (R, [R; 4]) {
    fractal4_with_gradient(p, t, full_plan(params), params, false)
}

/// Band-limited turbulence and its gradient, the footprint held constant.
pub fn turbulence3_bandlimited_with_gradient<R: Real>(
    p: [R; 3],
    footprint: R,
    params: &FractalParams,
) -> (R, [R; 3]) {
    fractal3_with_gradient(p, octave_plan(footprint, params), params, true)
}

/// Band-limited fBm and its gradient, the footprint held constant.
pub fn fbm3_bandlimited_with_gradient<R: Real>(
    p: [R; 3],
    footprint: R,
    params: &FractalParams,
) -> (R, [R; 3]) {
    fractal3_with_gradient(p, octave_plan(footprint, params), params, false)
}

/// Band-limited 4D turbulence and its gradient.
pub fn turbulence4_bandlimited_with_gradient<R: Real>(
    p: [R; 3],
    t: R,
    footprint: R,
    params: &FractalParams,
) -> (R, [R; 4]) {
    fractal4_with_gradient(p, t, octave_plan(footprint, params), params, true)
}

/// Band-limited 4D fBm and its gradient.
pub fn fbm4_bandlimited_with_gradient<R: Real>(
    p: [R; 3],
    t: R,
    footprint: R,
    params: &FractalParams,
) -> (R, [R; 4]) {
    fractal4_with_gradient(p, t, octave_plan(footprint, params), params, false)
}

/// Batch [`improved_noise3_with_gradient`]: one pass over the lattice per
/// lane fills the value and the three partials (structure of arrays).
pub fn improved_noise3_with_gradient_batch<R: Real>(
    xs: &[R],
    ys: &[R],
    zs: &[R],
    values: &mut [R],
    gradients: [&mut [R]; 3],
) {
    let [gx, gy, gz] = gradients;
    let n = xs.len();
    assert!(
        ys.len() == n && zs.len() == n && values.len() == n,
        "noise gradient batch: slice lengths differ"
    );
    assert!(
        gx.len() == n && gy.len() == n && gz.len() == n,
        "noise gradient batch: slice lengths differ"
    );
    for lane in 0..n {
        let (value, g) = improved_noise3_with_gradient(xs[lane], ys[lane], zs[lane]);
        values[lane] = value;
        gx[lane] = g[0];
        gy[lane] = g[1];
        gz[lane] = g[2];
    }
}

/// Batch [`fbm3_with_gradient`] / [`turbulence3_with_gradient`] (chosen by
/// `absolute`), structure of arrays.
pub fn fractal3_with_gradient_batch<R: Real>(
    xs: &[R],
    ys: &[R],
    zs: &[R],
    params: &FractalParams,
    absolute: bool,
    values: &mut [R],
    gradients: [&mut [R]; 3],
) {
    let [gx, gy, gz] = gradients;
    let n = xs.len();
    assert!(
        ys.len() == n && zs.len() == n && values.len() == n,
        "fractal gradient batch: slice lengths differ"
    );
    assert!(
        gx.len() == n && gy.len() == n && gz.len() == n,
        "fractal gradient batch: slice lengths differ"
    );
    for lane in 0..n {
        let p = [xs[lane], ys[lane], zs[lane]];
        let (value, g) = fractal3_with_gradient(p, full_plan(params), params, absolute);
        values[lane] = value;
        gx[lane] = g[0];
        gy[lane] = g[1];
        gz[lane] = g[2];
    }
}

/// The derivative of [`spline_catmull_rom`](super::spline_catmull_rom)
/// with respect to `t` (the knots fixed): the local Catmull-Rom segment's
/// slope times the segment count; 0 where `t` is clamped (outside [0, 1],
/// NaN) and on fewer than 4 knots the linear spline's slope. At a segment
/// border the segment that `t` falls in (the upper one) is used; the curve
/// is C1 there, so both sides agree.
pub fn spline_catmull_rom_dt<R: Real>(t: R, knots: &[R]) -> R {
    let n = knots.len();
    if n < 4 {
        return spline_linear_dt(t, knots);
    }
    if !(t >= R::ZERO && t <= R::ONE) {
        return R::ZERO;
    }
    let n_segments = n - 3;
    let (i, local) = segment(t, n_segments);
    let d = catmull_rom(
        Dual::<R, 1>::variable(local, 0),
        Dual::constant(knots[i]),
        Dual::constant(knots[i + 1]),
        Dual::constant(knots[i + 2]),
        Dual::constant(knots[i + 3]),
    );
    d.partials[0] * R::from_u32(n_segments as u32)
}

/// The derivative of [`spline_linear`](super::spline_linear) with respect
/// to `t`: the slope of the segment `t` falls in (the upper one at a knot),
/// 0 where `t` is clamped.
pub fn spline_linear_dt<R: Real>(t: R, knots: &[R]) -> R {
    let n = knots.len();
    if n < 2 || !(t >= R::ZERO && t <= R::ONE) {
        return R::ZERO;
    }
    let (i, _) = segment(t, n - 1);
    (knots[i + 1] - knots[i]) * R::from_u32((n - 1) as u32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::noise::{
        fbm3, fbm3_bandlimited, fbm4, improved_noise3, improved_noise4, spline_catmull_rom,
        spline_linear, turbulence3, turbulence4_bandlimited, value_noise3_cubic,
        value_noise3_linear, value_noise4_linear,
    };

    /// Deterministic pseudo-random points (a 64-bit LCG), in [-range, range).
    fn points(count: usize, range: f64, seed: u64) -> Vec<[f64; 4]> {
        let mut state = seed;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 * range - range
        };
        (0..count)
            .map(|_| [next(), next(), next(), next()])
            .collect()
    }

    /// Central differences of `f` at `p` with step `h`, in f64.
    fn central<const N: usize>(f: &dyn Fn([f64; N]) -> f64, p: [f64; N], h: f64) -> [f64; N] {
        std::array::from_fn(|axis| {
            let (mut plus, mut minus) = (p, p);
            plus[axis] += h;
            minus[axis] -= h;
            (f(plus) - f(minus)) / (2.0 * h)
        })
    }

    /// Whether any coordinate is within `margin` of an integer (a lattice
    /// plane, where value noise linear has a kink).
    fn near_lattice(p: &[f64], margin: f64) -> bool {
        p.iter().any(|c| (c - c.round()).abs() < margin)
    }

    /// Checks the analytic gradient against central differences: the error
    /// of a central difference is O(h² f''') ≈ 1e-10 · |f'''|, so 1e-6
    /// relative to the gradient scale is a tight but safe bound.
    fn check<const N: usize>(
        name: &str,
        f: &dyn Fn([f64; N]) -> f64,
        analytic: &dyn Fn([f64; N]) -> (f64, [f64; N]),
        pts: &[[f64; N]],
        tolerance: f64,
        skip_lattice: bool,
    ) {
        for p in pts {
            if skip_lattice && near_lattice(p, 1e-4) {
                continue;
            }
            let (value, gradient) = analytic(*p);
            assert_eq!(value.to_bits(), f(*p).to_bits(), "{name} value at {p:?}");
            let numeric = central(f, *p, 1e-5);
            for axis in 0..N {
                let error = (gradient[axis] - numeric[axis]).abs();
                assert!(
                    error <= tolerance * (1.0 + numeric[axis].abs()),
                    "{name} ∂{axis} at {p:?}: analytic {} numeric {}",
                    gradient[axis],
                    numeric[axis]
                );
            }
        }
    }

    fn points3(count: usize, range: f64, seed: u64) -> Vec<[f64; 3]> {
        points(count, range, seed)
            .into_iter()
            .map(|p| [p[0], p[1], p[2]])
            .collect()
    }

    /// Random points plus exact lattice points and points on lattice planes.
    fn points3_with_lattice() -> Vec<[f64; 3]> {
        let mut pts = points3(400, 20.0, 7);
        for i in -3..4 {
            pts.push([i as f64, 2.0, -1.0]);
            pts.push([i as f64 + 0.5, 3.0, 0.25]);
            pts.push([0.3, i as f64, 7.0 + 0.125 * i as f64]);
        }
        pts
    }

    #[test]
    fn improved_noise3_gradient_matches_central_differences_including_lattice_points() {
        check(
            "noise3",
            &|p| improved_noise3(p[0], p[1], p[2]),
            &|p| improved_noise3_with_gradient(p[0], p[1], p[2]),
            &points3_with_lattice(),
            1e-6,
            false,
        );
    }

    #[test]
    fn improved_noise4_gradient_matches_central_differences() {
        let mut pts = points(300, 20.0, 11);
        pts.push([1.0, 2.0, 3.0, 4.0]);
        pts.push([0.5, -2.0, 3.25, -7.0]);
        check(
            "noise4",
            &|p| improved_noise4(p[0], p[1], p[2], p[3]),
            &|p| improved_noise4_with_gradient(p[0], p[1], p[2], p[3]),
            &pts,
            1e-6,
            false,
        );
    }

    /// The cubic fade and Catmull-Rom are only C1: on a lattice plane the
    /// second derivative jumps, so a central difference there is O(h) = 1e-5
    /// off, not O(h²); those points get a 1e-4 bound, the others 1e-6.
    fn split_lattice(pts: Vec<[f64; 3]>) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
        pts.into_iter().partition(|p| !near_lattice(p, 1e-4))
    }

    #[test]
    fn cubic_fade_gradients_match_central_differences() {
        let (inside, on_planes) = split_lattice(points3_with_lattice());
        for (pts, tolerance) in [(inside, 1e-6), (on_planes, 1e-4)] {
            check(
                "cubic fade 3D",
                &|p| crate::noise::gradient_noise3_cubic_fade(p[0], p[1], p[2]),
                &|p| gradient_noise3_cubic_fade_with_gradient(p[0], p[1], p[2]),
                &pts,
                tolerance,
                false,
            );
        }
        check(
            "cubic fade 4D",
            &|p| crate::noise::gradient_noise4_cubic_fade(p[0], p[1], p[2], p[3]),
            &|p| gradient_noise4_cubic_fade_with_gradient(p[0], p[1], p[2], p[3]),
            &points(200, 20.0, 3),
            1e-6,
            false,
        );
    }

    #[test]
    fn value_noise_gradients_match_central_differences_off_the_lattice_planes() {
        // Linear value noise has a kink on every lattice plane: skip those.
        check(
            "value linear",
            &|p| value_noise3_linear(p[0], p[1], p[2]),
            &|p| value_noise3_linear_with_gradient(p[0], p[1], p[2]),
            &points3(300, 20.0, 5),
            1e-6,
            true,
        );
        check(
            "value 4D linear",
            &|p| value_noise4_linear(p[0], p[1], p[2], p[3]),
            &|p| value_noise4_linear_with_gradient(p[0], p[1], p[2], p[3]),
            &points(200, 20.0, 9),
            1e-6,
            true,
        );
        // Catmull-Rom is C1: lattice points included, with the C1 bound.
        let (inside, on_planes) = split_lattice(points3_with_lattice());
        for (pts, tolerance) in [(inside, 1e-6), (on_planes, 1e-4)] {
            check(
                "value cubic",
                &|p| value_noise3_cubic(p[0], p[1], p[2]),
                &|p| value_noise3_cubic_with_gradient(p[0], p[1], p[2]),
                &pts,
                tolerance,
                false,
            );
        }
    }

    #[test]
    fn fractal_gradients_match_central_differences() {
        let params = FractalParams {
            max_octaves: 6,
            ..FractalParams::default()
        };
        // fBm is smooth: every octave is a C2 noise.
        check(
            "fbm3",
            &|p| fbm3(p, &params),
            &|p| fbm3_with_gradient(p, &params),
            &points3(200, 10.0, 13),
            1e-5,
            false,
        );
        // Turbulence has kinks where an octave crosses zero: compare with a
        // small step and skip points where some octave is near zero.
        let turbulence_pts: Vec<[f64; 3]> = points3(300, 10.0, 17)
            .into_iter()
            .filter(|p| {
                (0..6).all(|i| {
                    let f = f64::from(1u32 << i);
                    improved_noise3(p[0] * f, p[1] * f, p[2] * f).abs() > 1e-3
                })
            })
            .collect();
        assert!(turbulence_pts.len() > 50);
        check(
            "turbulence3",
            &|p| turbulence3(p, &params),
            &|p| turbulence3_with_gradient(p, &params),
            &turbulence_pts,
            1e-5,
            false,
        );
        check(
            "fbm4",
            &|p| fbm4([p[0], p[1], p[2]], p[3], &params),
            &|p| fbm4_with_gradient([p[0], p[1], p[2]], p[3], &params),
            &points(100, 10.0, 19),
            1e-5,
            false,
        );
    }

    #[test]
    fn band_limited_gradients_hold_the_footprint_constant() {
        let params = FractalParams::default();
        for footprint in [0.0, 0.01, 0.037, 0.2] {
            check(
                "fbm3 band",
                &|p| fbm3_bandlimited(p, footprint, &params),
                &|p| fbm3_bandlimited_with_gradient(p, footprint, &params),
                &points3(100, 10.0, 23),
                1e-5,
                false,
            );
        }
        // 4D turbulence: value bits only (kinks make differences noisy),
        // and the gradient of an all-dropped sum (huge footprint) is zero.
        let (value, gradient) =
            turbulence4_bandlimited_with_gradient([0.3f64, 0.2, 0.1], 0.5, 1e9, &params);
        assert_eq!(
            value.to_bits(),
            turbulence4_bandlimited([0.3f64, 0.2, 0.1], 0.5, 1e9, &params).to_bits()
        );
        assert_eq!(gradient, [0.0; 4]);
    }

    #[test]
    fn spline_t_derivatives_match_central_differences() {
        let knots = [0.0, 0.3, -0.2, 1.5, 0.7, 0.9, 2.0];
        for n in [2usize, 3, 4, 5, 7] {
            let k = &knots[..n];
            for step in 1..40 {
                let t = step as f64 / 40.0 + 0.003;
                if t >= 1.0 {
                    continue;
                }
                let numeric = central(&|p: [f64; 1]| spline_catmull_rom(p[0], k), [t], 1e-6)[0];
                let analytic = spline_catmull_rom_dt(t, k);
                assert!(
                    (numeric - analytic).abs() < 1e-6 * (1.0 + numeric.abs()),
                    "catmull-rom n={n} t={t}: {analytic} vs {numeric}"
                );
                let numeric = central(&|p: [f64; 1]| spline_linear(p[0], k), [t], 1e-6)[0];
                let analytic = spline_linear_dt(t, k);
                assert!(
                    (numeric - analytic).abs() < 1e-6 * (1.0 + numeric.abs()),
                    "linear n={n} t={t}: {analytic} vs {numeric}"
                );
            }
        }
        // Clamped outside [0, 1]: zero slope.
        assert_eq!(spline_catmull_rom_dt(1.5, &knots), 0.0);
        assert_eq!(spline_linear_dt(-0.5, &knots), 0.0);
        assert_eq!(spline_linear_dt(f64::NAN, &knots), 0.0);
    }

    #[test]
    fn batch_forms_equal_scalar_forms_and_f32_values_are_the_plain_noise() {
        let pts = points3(37, 5.0, 29);
        let xs: Vec<f32> = pts.iter().map(|p| p[0] as f32).collect();
        let ys: Vec<f32> = pts.iter().map(|p| p[1] as f32).collect();
        let zs: Vec<f32> = pts.iter().map(|p| p[2] as f32).collect();
        let n = xs.len();
        let (mut v, mut gx, mut gy, mut gz) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        improved_noise3_with_gradient_batch(&xs, &ys, &zs, &mut v, [&mut gx, &mut gy, &mut gz]);
        for l in 0..n {
            assert_eq!(
                v[l].to_bits(),
                improved_noise3(xs[l], ys[l], zs[l]).to_bits()
            );
            let (_, g) = improved_noise3_with_gradient(xs[l], ys[l], zs[l]);
            assert_eq!([gx[l], gy[l], gz[l]], g);
        }
        let params = FractalParams::default();
        fractal3_with_gradient_batch(
            &xs,
            &ys,
            &zs,
            &params,
            false,
            &mut v,
            [&mut gx, &mut gy, &mut gz],
        );
        for l in 0..n {
            assert_eq!(
                v[l].to_bits(),
                fbm3([xs[l], ys[l], zs[l]], &params).to_bits()
            );
        }
    }
}
