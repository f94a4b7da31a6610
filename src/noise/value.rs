//! Value lattice noise (Watt §8.7.1): a pseudo-random value at each lattice
//! point, interpolated linearly (cheap, with visible axis-aligned creases)
//! or by tricubic Catmull-Rom over the 4×4×4 neighbourhood (smooth, about
//! eight times the lattice look-ups: "far more expensive", as Watt says).

use super::interpolant::{Interpolant, catmull_rom, lerp};
use super::lattice::{LatticeCoordinate, LatticeHash};
use super::real::Real;

/// The spacing of the lattice values, `2/255` (shared with the SIMD kernels
/// of `simd_x86.rs`, which must round it the same way).
pub(crate) const LATTICE_VALUE_STEP: f64 = 2.0 / 255.0;

/// The lattice value at hashed corner `hash` (its byte, 0..=255): 256 evenly spaced
/// values in [-1, 1], `hash * 2/255 - 1`. Because the permutation is a
/// bijection, the values over one period have mean exactly 0.
#[inline(always)]
fn lattice_value<R: Real, H: LatticeHash>(hash: u32) -> R {
    R::from_u32(H::value_byte(hash)) * R::from_f64(LATTICE_VALUE_STEP) - R::ONE
}

/// The value at lattice point (i, j, k) (each already reduced mod the
/// period): on Perlin's lattice `P[P[P[i] + j] + k]`, the same chained hash
/// the gradient noise uses.
#[inline(always)]
fn corner_value3<R: Real, H: LatticeHash>(i: u32, j: u32, k: u32) -> R {
    lattice_value::<R, H>(H::step(H::step(H::start(i), j), k))
}

#[inline(always)]
fn corner_value4<R: Real, H: LatticeHash>(i: u32, j: u32, k: u32, l: u32) -> R {
    lattice_value::<R, H>(H::step(H::step(H::step(H::start(i), j), k), l))
}

/// Value noise with trilinear interpolation of the 8 corner values. Range
/// [-1, 1]; exactly the lattice value at lattice points.
#[inline(always)]
pub fn value_noise3_linear<R: Real>(x: R, y: R, z: R) -> R {
    trilinear_value_noise(x, y, z)
}

/// [`value_noise3_linear`] over any [`Interpolant`]: the corner values are
/// constants, the cell offsets the interpolation weights.
#[inline(always)]
pub(crate) fn trilinear_value_noise<R: Real, T: Interpolant<R>, C: LatticeCoordinate<Real = R>>(
    x: C,
    y: C,
    z: C,
) -> T {
    // `corners` gives [c, c + 1] (or the periodic wrap); on Perlin's
    // lattice `corner_value3` reads `perm`, which depends only on its
    // index mod 256.
    let ([i, i1], fx) = x.corners();
    let ([j, j1], fy) = y.corners();
    let ([k, k1], fz) = z.corners();
    let (fx, fy, fz) = (T::variable(fx, 0), T::variable(fy, 1), T::variable(fz, 2));
    let c = |i: u32, j: u32, k: u32| T::constant(corner_value3::<R, C::Hash>(i, j, k));
    let c000 = c(i, j, k);
    let c100 = c(i1, j, k);
    let c010 = c(i, j1, k);
    let c110 = c(i1, j1, k);
    let c001 = c(i, j, k1);
    let c101 = c(i1, j, k1);
    let c011 = c(i, j1, k1);
    let c111 = c(i1, j1, k1);
    lerp(
        fz,
        lerp(fy, lerp(fx, c000, c100), lerp(fx, c010, c110)),
        lerp(fy, lerp(fx, c001, c101), lerp(fx, c011, c111)),
    )
}

/// Value noise with quadrilinear interpolation of the 16 corners.
#[inline(always)]
pub fn value_noise4_linear<R: Real>(x: R, y: R, z: R, t: R) -> R {
    quadrilinear_value_noise(x, y, z, t)
}

/// [`value_noise4_linear`] over any [`Interpolant`].
#[inline(always)]
pub(crate) fn quadrilinear_value_noise<
    R: Real,
    T: Interpolant<R>,
    C: LatticeCoordinate<Real = R>,
>(
    x: C,
    y: C,
    z: C,
    t: C,
) -> T {
    let ([i, i1], fx) = x.corners();
    let ([j, j1], fy) = y.corners();
    let ([k, k1], fz) = z.corners();
    let ([l, l1], ft) = t.corners();
    let (fx, fy, fz, ft) = (
        T::variable(fx, 0),
        T::variable(fy, 1),
        T::variable(fz, 2),
        T::variable(ft, 3),
    );
    let c = |i: u32, j: u32, k: u32, l: u32| T::constant(corner_value4::<R, C::Hash>(i, j, k, l));
    let slice = |l: u32| {
        lerp(
            fz,
            lerp(
                fy,
                lerp(fx, c(i, j, k, l), c(i1, j, k, l)),
                lerp(fx, c(i, j1, k, l), c(i1, j1, k, l)),
            ),
            lerp(
                fy,
                lerp(fx, c(i, j, k1, l), c(i1, j, k1, l)),
                lerp(fx, c(i, j1, k1, l), c(i1, j1, k1, l)),
            ),
        )
    };
    lerp(ft, slice(l), slice(l1))
}

/// Value noise with tricubic Catmull-Rom interpolation over the 4×4×4
/// lattice neighbourhood. C1 and interpolating (equal to the lattice value
/// at lattice points). Catmull-Rom overshoots: the 1D weights sum to 1 but
/// their absolute values sum to at most 1.25, so |n| ≤ 1.25³ ≈ 1.953
/// (proved); the measured maximum is much smaller (see tests).
#[inline(always)]
pub fn value_noise3_cubic<R: Real>(x: R, y: R, z: R) -> R {
    tricubic_value_noise(x, y, z)
}

/// [`value_noise3_cubic`] over any [`Interpolant`].
#[inline(always)]
pub(crate) fn tricubic_value_noise<R: Real, T: Interpolant<R>, C: LatticeCoordinate<Real = R>>(
    x: C,
    y: C,
    z: C,
) -> T {
    let (i, fx) = x.cell();
    let (j, fy) = y.cell();
    let (k, fz) = z.cell();
    let (fx, fy, fz) = (T::variable(fx, 0), T::variable(fy, 1), T::variable(fz, 2));
    // Neighbour indices -1, 0, +1, +2, wrapped mod the period.
    let offsets = <C::Hash as LatticeHash>::neighbours;
    let (ii, jj, kk) = (offsets(i), offsets(j), offsets(k));
    let mut along_z = [T::constant(R::ZERO); 4];
    for (dz, slot) in along_z.iter_mut().enumerate() {
        let mut along_y = [T::constant(R::ZERO); 4];
        for (dy, row) in along_y.iter_mut().enumerate() {
            let v = |dx: usize| T::constant(corner_value3::<R, C::Hash>(ii[dx], jj[dy], kk[dz]));
            *row = catmull_rom(fx, v(0), v(1), v(2), v(3));
        }
        *slot = catmull_rom(fy, along_y[0], along_y[1], along_y[2], along_y[3]);
    }
    catmull_rom(fz, along_z[0], along_z[1], along_z[2], along_z[3])
}
