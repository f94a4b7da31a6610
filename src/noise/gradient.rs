//! Gradient noise: Perlin's 2002 improved noise in 3D (bit-for-bit the Java
//! reference), its 4D extension, and the cheaper cubic-fade variant.

use super::interpolant::{Interpolant, lerp};
use super::lattice::{
    LatticeCoordinate, LatticeHash, lattice_corner_hashes3, lattice_corner_hashes4,
};
use super::real::Real;

/// The fade curve that weights the corners of a gradient-noise cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum FadeCurve {
    /// Perlin's 2002 quintic `6t^5 - 15t^4 + 10t^3` (C2 across cells).
    Quintic,
    /// The 1985 cubic `3t^2 - 2t^3`: cheaper, but its second derivative
    /// jumps at cell borders.
    Cubic,
}

impl FadeCurve {
    /// The weight at offset `t` as an [`Interpolant`] of input `axis`: the
    /// curve's value and its slope (`30 t^2 (t - 1)^2`, `6 t (1 - t)`).
    #[inline(always)]
    fn weight<R: Real, T: Interpolant<R>>(self, t: R, axis: usize) -> T {
        match self {
            FadeCurve::Quintic => {
                // The reference's exact operation order
                // `t*t*t*(t*(t*6 - 15) + 10)` (bit-exactness depends on it).
                let value = t
                    * t
                    * t
                    * (t * (t * R::from_f64(6.0) - R::from_f64(15.0)) + R::from_f64(10.0));
                let t_minus_one = t - R::ONE;
                let slope = R::from_f64(30.0) * t * t * t_minus_one * t_minus_one;
                T::with_partial(value, axis, slope)
            }
            FadeCurve::Cubic => {
                let value = t * t * (R::from_f64(3.0) - R::from_f64(2.0) * t);
                let slope = R::from_f64(6.0) * t * (R::ONE - t);
                T::with_partial(value, axis, slope)
            }
        }
    }
}

/// The reference's `grad(hash, x, y, z)`: the dot product of the offset with
/// one of 12 cube-edge gradients (16 entries, 4 repeated), selected by the
/// low 4 bits of the hash. Written as selects, not branches or a table, so
/// it is exactly the reference's `(±u) + (±v)` and vectorises to blends. The
/// term is linear in the offset: its gradient is the selected direction.
#[inline(always)]
fn grad3<R: Real, T: Interpolant<R>>(hash: u32, x: R, y: R, z: R) -> T {
    let h = hash & 15;
    let u = if h < 8 { x } else { y };
    let v = if h < 4 {
        y
    } else if h == 12 || h == 14 {
        x
    } else {
        z
    };
    let signed_u = if h & 1 == 0 { u } else { -u };
    let signed_v = if h & 2 == 0 { v } else { -v };
    // The same selects on axis numbers give the gradient, ±1 along u's axis
    // and v's (never the same one). They are kept apart from the value's
    // selects so the plain path stays the reference's blends; for a plain
    // number they are dead code.
    let u_axis = if h < 8 { 0 } else { 1 };
    let v_axis = if h < 4 {
        1
    } else if h == 12 || h == 14 {
        0
    } else {
        2
    };
    let mut direction = [R::ZERO; 3];
    direction[u_axis] = if h & 1 == 0 { R::ONE } else { -R::ONE };
    direction[v_axis] = if h & 2 == 0 { R::ONE } else { -R::ONE };
    T::with_gradient(signed_u + signed_v, direction)
}

/// The 4D gradient set: the 32 edge midpoints of the 4D hypercube, i.e. all
/// vectors with one zero component and ±1 in the other three (the same set
/// as the `grad4` table of Gustavson's 4D simplex noise). The 3D reference's
/// gradients are the analogous 3D cube-edge set, so this is its natural
/// extension; there is no published 4D reference to be exact to. Bits 3-4
/// of the hash pick the zero axis (w, z, y, x for 0..3), bits 0-2 the signs
/// of the other three (table `Real::GRAD4`). The dot product is summed in
/// axis order; its gradient is the table row.
#[inline(always)]
fn grad4<R: Real, T: Interpolant<R>>(hash: u32, x: R, y: R, z: R, w: R) -> T {
    // A table look-up, not a select chain: the hash is random, so branches
    // on it mispredict half the time. Multiplying by ±1 and 0 is exact.
    let g = &R::GRAD4[(hash & 31) as usize];
    T::with_gradient(g[0] * x + g[1] * y + g[2] * z + g[3] * w, *g)
}

/// Improved noise in 3D with a given fade curve; the body is the reference's.
#[inline(always)]
pub(crate) fn gradient_noise3<R: Real, T: Interpolant<R>, C: LatticeCoordinate<Real = R>>(
    x: C,
    y: C,
    z: C,
    fade: FadeCurve,
) -> T {
    let (cell_x, x) = x.corners();
    let (cell_y, y) = y.corners();
    let (cell_z, z) = z.corners();
    let u = fade.weight::<R, T>(x, 0);
    let v = fade.weight::<R, T>(y, 1);
    let w = fade.weight::<R, T>(z, 2);
    let one = R::ONE;
    // Hash the 8 cube corners exactly as the reference: A = P[X] + Y, ...
    // (on Perlin's lattice; the long lattice runs the same chain).
    let [aa, ba, ab, bb] = lattice_corner_hashes3::<C::Hash>(cell_x, cell_y);
    let [z0, z1] = cell_z;
    lerp(
        w,
        lerp(
            v,
            lerp(
                u,
                grad3(C::Hash::step(aa, z0), x, y, z),
                grad3(C::Hash::step(ba, z0), x - one, y, z),
            ),
            lerp(
                u,
                grad3(C::Hash::step(ab, z0), x, y - one, z),
                grad3(C::Hash::step(bb, z0), x - one, y - one, z),
            ),
        ),
        lerp(
            v,
            lerp(
                u,
                grad3(C::Hash::step(aa, z1), x, y, z - one),
                grad3(C::Hash::step(ba, z1), x - one, y, z - one),
            ),
            lerp(
                u,
                grad3(C::Hash::step(ab, z1), x, y - one, z - one),
                grad3(C::Hash::step(bb, z1), x - one, y - one, z - one),
            ),
        ),
    )
}

/// Perlin's improved noise (2002), bit-for-bit the Java reference for every
/// input where the reference's `(int)` cast does not saturate, and with a
/// true `floor mod 256` lattice wrap beyond that. `noise(3.14, 42, 7) =
/// 0.13691995878400012` in f64. Range: |n| ≤ 1.0359 (the maximum found is
/// 1.035804; see [`NoiseBasis`](super::NoiseBasis)): it slightly exceeds 1.
/// NaN or ±∞ in any coordinate gives NaN.
#[inline(always)]
pub fn improved_noise3<R: Real>(x: R, y: R, z: R) -> R {
    gradient_noise3(x, y, z, FadeCurve::Quintic)
}

/// 2D improved noise: simply `improved_noise3(x, y, 0)` (the z = 0 slice, the
/// same convention as pbrt and the reference). Note the slice passes through
/// lattice planes, so it is 0 on the integer grid.
#[inline(always)]
pub fn improved_noise2<R: Real>(x: R, y: R) -> R {
    improved_noise3(x, y, R::ZERO)
}

/// Gradient noise with the cubic fade `3t^2 - 2t^3` instead of the quintic:
/// the same lattice and gradients, cheaper, C1 rather than C2 across cells.
#[inline(always)]
pub fn gradient_noise3_cubic_fade<R: Real>(x: R, y: R, z: R) -> R {
    gradient_noise3(x, y, z, FadeCurve::Cubic)
}

/// Improved noise in 4D with a given fade curve.
#[inline(always)]
pub(crate) fn gradient_noise4<R: Real, T: Interpolant<R>, C: LatticeCoordinate<Real = R>>(
    x: C,
    y: C,
    z: C,
    t: C,
    fade: FadeCurve,
) -> T {
    let (cell_x, x) = x.corners();
    let (cell_y, y) = y.corners();
    let (cell_z, z) = z.corners();
    let (cell_t, t) = t.corners();
    let fade_x = fade.weight::<R, T>(x, 0);
    let fade_y = fade.weight::<R, T>(y, 1);
    let fade_z = fade.weight::<R, T>(z, 2);
    let fade_t = fade.weight::<R, T>(t, 3);
    let one = R::ONE;
    let (x1, y1, z1, t1) = (x - one, y - one, z - one, t - one);
    // Hash the 16 corners by the reference's chained scheme, one level
    // deeper: corner (i,j,k,l) = P[P[P[P[X+i] + Y+j] + Z+k] + T+l].
    let [aaa, baa, aba, bba, aab, bab, abb, bbb] =
        lattice_corner_hashes4::<C::Hash>(cell_x, cell_y, cell_z);
    // Interpolate along x, then y, then z, then t (the reference's order).
    let slice = |t_off: R, dt: u32| {
        lerp(
            fade_z,
            lerp(
                fade_y,
                lerp(
                    fade_x,
                    grad4(C::Hash::step(aaa, dt), x, y, z, t_off),
                    grad4(C::Hash::step(baa, dt), x1, y, z, t_off),
                ),
                lerp(
                    fade_x,
                    grad4(C::Hash::step(aba, dt), x, y1, z, t_off),
                    grad4(C::Hash::step(bba, dt), x1, y1, z, t_off),
                ),
            ),
            lerp(
                fade_y,
                lerp(
                    fade_x,
                    grad4(C::Hash::step(aab, dt), x, y, z1, t_off),
                    grad4(C::Hash::step(bab, dt), x1, y, z1, t_off),
                ),
                lerp(
                    fade_x,
                    grad4(C::Hash::step(abb, dt), x, y1, z1, t_off),
                    grad4(C::Hash::step(bbb, dt), x1, y1, z1, t_off),
                ),
            ),
        )
    };
    lerp(fade_t, slice(t, cell_t[0]), slice(t1, cell_t[1]))
}

/// 4D improved noise for animation: the reference's quintic fade, lattice and
/// chained permutation hash extended by one axis, with the 32 hypercube-edge
/// gradients (see [`grad4`]). At `t` an integer it is *not* the 3D noise (a
/// different hash); it is continuous in `t` and has the same statistics.
#[inline(always)]
pub fn improved_noise4<R: Real>(x: R, y: R, z: R, t: R) -> R {
    gradient_noise4(x, y, z, t, FadeCurve::Quintic)
}

/// 4D gradient noise with the cubic fade.
#[inline(always)]
pub fn gradient_noise4_cubic_fade<R: Real>(x: R, y: R, z: R, t: R) -> R {
    gradient_noise4(x, y, z, t, FadeCurve::Cubic)
}
