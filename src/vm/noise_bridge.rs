//! The one place the IR/VM/evaluator call noise and spline functions.
//!
//! **Temporary**: the noise library (`texl::noise`, issue 2) is being written
//! in parallel on another branch. Until it is merged, this file holds a
//! minimal transcription of Perlin's 2002 improved noise (so the VM, its
//! tests and its benchmark run real gradient noise), with the other noise
//! kinds built from it. When `texl::noise` lands, every function here
//! becomes a one-line call to it, and nothing else in `ir/`, `vm/` or
//! `eval/` changes.

use crate::ir::semantics_real::Real;

/// Perlin's permutation (Improved Noise reference implementation, 2002).
const PERMUTATION: [u8; 256] = [
    151, 160, 137, 91, 90, 15, 131, 13, 201, 95, 96, 53, 194, 233, 7, 225, 140, 36, 103, 30, 69,
    142, 8, 99, 37, 240, 21, 10, 23, 190, 6, 148, 247, 120, 234, 75, 0, 26, 197, 62, 94, 252, 219,
    203, 117, 35, 11, 32, 57, 177, 33, 88, 237, 149, 56, 87, 174, 20, 125, 136, 171, 168, 68, 175,
    74, 165, 71, 134, 139, 48, 27, 166, 77, 146, 158, 231, 83, 111, 229, 122, 60, 211, 133, 230,
    220, 105, 92, 41, 55, 46, 245, 40, 244, 102, 143, 54, 65, 25, 63, 161, 1, 216, 80, 73, 209, 76,
    132, 187, 208, 89, 18, 169, 200, 196, 135, 130, 116, 188, 159, 86, 164, 100, 109, 198, 173,
    186, 3, 64, 52, 217, 226, 250, 124, 123, 5, 202, 38, 147, 118, 126, 255, 82, 85, 212, 207, 206,
    59, 227, 47, 16, 58, 17, 182, 189, 28, 42, 223, 183, 170, 213, 119, 248, 152, 2, 44, 154, 163,
    70, 221, 153, 101, 155, 167, 43, 172, 9, 129, 22, 39, 253, 19, 98, 108, 110, 79, 113, 224, 232,
    178, 185, 112, 104, 218, 246, 97, 228, 251, 34, 242, 193, 238, 210, 144, 12, 191, 179, 162,
    241, 81, 51, 145, 235, 249, 14, 239, 107, 49, 192, 214, 31, 181, 199, 106, 157, 184, 84, 204,
    176, 115, 121, 50, 45, 127, 4, 150, 254, 138, 236, 205, 93, 222, 114, 67, 29, 24, 72, 243, 141,
    128, 195, 78, 66, 215, 61, 156, 180,
];

#[inline(always)]
fn perm(index: usize) -> usize {
    PERMUTATION[index & 255] as usize
}

/// The lattice cell of `x` modulo 256 (a true floor, wrapping for every
/// finite input) and the fractional position inside it.
#[inline(always)]
fn cell<R: Real>(x: R) -> (usize, R) {
    let floor = x.floor();
    let wrapped = floor.to_f64().rem_euclid(256.0);
    let cell = if wrapped.is_finite() {
        wrapped as usize
    } else {
        0
    };
    (cell & 255, x - floor)
}

#[inline(always)]
fn fade<R: Real>(t: R) -> R {
    // Perlin 2002: 6t^5 - 15t^4 + 10t^3.
    t * t * t * (t * (t * R::from_f64(6.0) - R::from_f64(15.0)) + R::from_f64(10.0))
}

#[inline(always)]
fn lerp<R: Real>(t: R, a: R, b: R) -> R {
    a + t * (b - a)
}

#[inline(always)]
fn grad<R: Real>(hash: usize, x: R, y: R, z: R) -> R {
    let h = hash & 15;
    let u = if h < 8 { x } else { y };
    let v = if h < 4 {
        y
    } else if h == 12 || h == 14 {
        x
    } else {
        z
    };
    (if h & 1 == 0 { u } else { -u }) + (if h & 2 == 0 { v } else { -v })
}

/// Perlin's improved noise (2002), transcribed from the Java reference.
pub fn noise3<R: Real>(x: R, y: R, z: R) -> R {
    let (xi, x) = cell(x);
    let (yi, y) = cell(y);
    let (zi, z) = cell(z);
    let one = R::ONE;
    let (u, v, w) = (fade(x), fade(y), fade(z));
    let a = perm(xi) + yi;
    let aa = perm(a) + zi;
    let ab = perm(a + 1) + zi;
    let b = perm(xi + 1) + yi;
    let ba = perm(b) + zi;
    let bb = perm(b + 1) + zi;
    lerp(
        w,
        lerp(
            v,
            lerp(u, grad(perm(aa), x, y, z), grad(perm(ba), x - one, y, z)),
            lerp(
                u,
                grad(perm(ab), x, y - one, z),
                grad(perm(bb), x - one, y - one, z),
            ),
        ),
        lerp(
            v,
            lerp(
                u,
                grad(perm(aa + 1), x, y, z - one),
                grad(perm(ba + 1), x - one, y, z - one),
            ),
            lerp(
                u,
                grad(perm(ab + 1), x, y - one, z - one),
                grad(perm(bb + 1), x - one, y - one, z - one),
            ),
        ),
    )
}

/// Temporary 4D noise: the 3D noise of two time slices, blended by the
/// quintic fade of the fractional time (continuous in t).
pub fn noise4<R: Real>(x: R, y: R, z: R, t: R) -> R {
    let floor_t = t.floor();
    let offset = R::from_f64(31.416);
    let a = noise3(x + floor_t * offset, y, z);
    let b = noise3(x + (floor_t + R::ONE) * offset, y, z);
    lerp(fade(t - floor_t), a, b)
}

/// Temporary: until the noise library lands, value noise is gradient noise.
pub fn value_noise3_linear<R: Real>(x: R, y: R, z: R) -> R {
    noise3(x, y, z)
}

/// Temporary: until the noise library lands, value noise is gradient noise.
pub fn value_noise3_cubic<R: Real>(x: R, y: R, z: R) -> R {
    noise3(x, y, z)
}

fn fractal<R: Real>(octaves: f64, mut sample: impl FnMut(R) -> R) -> R {
    // Watt §8.7.2: sum over octaves of |noise(2^i p)| / 2^i; the last,
    // partial octave (when `octaves` is fractional) is faded in linearly.
    let mut sum = R::ZERO;
    let mut frequency = R::ONE;
    let mut amplitude = R::ONE;
    let whole = octaves.floor() as u32;
    for _ in 0..whole {
        sum = sum + amplitude * sample(frequency);
        frequency = frequency * R::from_f64(2.0);
        amplitude = amplitude * R::from_f64(0.5);
    }
    let partial = octaves - octaves.floor();
    if partial > 0.0 {
        sum = sum + R::from_f64(partial) * amplitude * sample(frequency);
    }
    sum
}

/// Octaves kept for a footprint: the smallest k with `1 / 2^(k+1) <
/// footprint`, as a fractional count so the last octave fades in.
fn band_octaves<R: Real>(footprint: R, max_octaves: u32) -> f64 {
    let footprint = footprint.to_f64();
    if footprint.is_nan() || footprint <= 0.0 {
        return max_octaves as f64;
    }
    let octaves = (-footprint.log2()).clamp(0.0, max_octaves as f64);
    if octaves.is_finite() { octaves } else { 0.0 }
}

pub fn turbulence3<R: Real>(x: R, y: R, z: R, octaves: u32) -> R {
    fractal(octaves as f64, |f| noise3(x * f, y * f, z * f).abs())
}

pub fn fbm3<R: Real>(x: R, y: R, z: R, octaves: u32) -> R {
    fractal(octaves as f64, |f| noise3(x * f, y * f, z * f))
}

pub fn turbulence4<R: Real>(x: R, y: R, z: R, t: R, octaves: u32) -> R {
    fractal(octaves as f64, |f| noise4(x * f, y * f, z * f, t * f).abs())
}

pub fn fbm4<R: Real>(x: R, y: R, z: R, t: R, octaves: u32) -> R {
    fractal(octaves as f64, |f| noise4(x * f, y * f, z * f, t * f))
}

pub fn turbulence3_band<R: Real>(x: R, y: R, z: R, fp: R, max_octaves: u32) -> R {
    fractal(band_octaves(fp, max_octaves), |f| {
        noise3(x * f, y * f, z * f).abs()
    })
}

pub fn fbm3_band<R: Real>(x: R, y: R, z: R, fp: R, max_octaves: u32) -> R {
    fractal(band_octaves(fp, max_octaves), |f| {
        noise3(x * f, y * f, z * f)
    })
}

pub fn turbulence4_band<R: Real>(x: R, y: R, z: R, t: R, fp: R, max_octaves: u32) -> R {
    fractal(band_octaves(fp, max_octaves), |f| {
        noise4(x * f, y * f, z * f, t * f).abs()
    })
}

pub fn fbm4_band<R: Real>(x: R, y: R, z: R, t: R, fp: R, max_octaves: u32) -> R {
    fractal(band_octaves(fp, max_octaves), |f| {
        noise4(x * f, y * f, z * f, t * f)
    })
}

/// Catmull-Rom spline with OSL's conventions: `t` clamped to [0, 1], the
/// first and last knots are tangent controls. Fewer than 4 knots fall back
/// to the linear spline.
pub fn spline_catmull_rom<R: Real>(t: R, knots: &[R]) -> R {
    if knots.len() < 4 {
        return spline_linear(t, knots);
    }
    let t = clamp01(t);
    let n_spans = knots.len() - 3;
    let x = t * R::from_f64(n_spans as f64);
    let span_f = x.floor();
    let span = if span_f.to_f64() >= 0.0 {
        (span_f.to_f64() as usize).min(n_spans - 1)
    } else {
        0
    };
    let x = x - R::from_f64(span as f64);
    let (k0, k1, k2, k3) = (
        knots[span],
        knots[span + 1],
        knots[span + 2],
        knots[span + 3],
    );
    let half = R::from_f64(0.5);
    let c0 = -half * k0 + R::from_f64(1.5) * k1 - R::from_f64(1.5) * k2 + half * k3;
    let c1 = k0 - R::from_f64(2.5) * k1 + R::from_f64(2.0) * k2 - half * k3;
    let c2 = -half * k0 + half * k2;
    ((c0 * x + c1) * x + c2) * x + k1
}

/// Piecewise-linear interpolation through all knots, `t` clamped to [0, 1].
pub fn spline_linear<R: Real>(t: R, knots: &[R]) -> R {
    match knots.len() {
        0 => R::ZERO,
        1 => knots[0],
        n => {
            let x = clamp01(t) * R::from_f64((n - 1) as f64);
            let segment = (x.floor().to_f64().max(0.0) as usize).min(n - 2);
            let frac = x - R::from_f64(segment as f64);
            lerp(frac, knots[segment], knots[segment + 1])
        }
    }
}

fn clamp01<R: Real>(t: R) -> R {
    if t > R::ONE {
        R::ONE
    } else if t >= R::ZERO {
        t
    } else {
        // Below zero, and NaN: the first span.
        R::ZERO
    }
}

pub fn noise3_batch<R: Real>(xs: &[R], ys: &[R], zs: &[R], out: &mut [R]) {
    for (((o, &x), &y), &z) in out.iter_mut().zip(xs).zip(ys).zip(zs) {
        *o = noise3(x, y, z);
    }
}

pub fn turbulence3_batch<R: Real>(xs: &[R], ys: &[R], zs: &[R], octaves: u32, out: &mut [R]) {
    for (((o, &x), &y), &z) in out.iter_mut().zip(xs).zip(ys).zip(zs) {
        *o = turbulence3(x, y, z, octaves);
    }
}

pub fn turbulence3_band_batch<R: Real>(
    xs: &[R],
    ys: &[R],
    zs: &[R],
    footprints: &[R],
    max_octaves: u32,
    out: &mut [R],
) {
    for ((((o, &x), &y), &z), &fp) in out.iter_mut().zip(xs).zip(ys).zip(zs).zip(footprints) {
        *o = turbulence3_band(x, y, z, fp, max_octaves);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permutation_is_a_permutation() {
        let mut seen = [false; 256];
        for &p in PERMUTATION.iter() {
            assert!(!seen[p as usize]);
            seen[p as usize] = true;
        }
    }

    #[test]
    fn noise_vanishes_on_lattice_points() {
        // Gradient noise is zero at every integer lattice point.
        for &(x, y, z) in &[(0.0, 0.0, 0.0), (3.0, -7.0, 12.0), (255.0, 256.0, -1.0)] {
            assert_eq!(noise3::<f64>(x, y, z), 0.0);
        }
    }

    #[test]
    fn spline_hits_interior_knots() {
        let knots = [0.0, 1.0, 2.0, 4.0, 8.0];
        assert_eq!(spline_catmull_rom(0.0, &knots), 1.0);
        assert_eq!(spline_catmull_rom(1.0, &knots), 4.0);
        assert_eq!(spline_catmull_rom(0.5, &knots), 2.0);
        assert_eq!(spline_catmull_rom(f64::NAN, &knots), 1.0);
    }
}
