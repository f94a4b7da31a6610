//! The one place the IR, the VM and the evaluator call the noise library
//! (`texl::noise`): every noise, fractal and spline intrinsic maps here to
//! its scalar or batch form, with the fractal parameters the language fixes
//! (lacunarity 2, gain ½, Perlin's improved gradient noise as the basis).

use crate::noise::{self, FractalParams, NoiseBasis, Real};

/// The fractal parameters of the language's `turbulence` / `fbm`: Watt's
/// `Σ |noise(2^i p)| / 2^i` over the improved-noise basis.
pub fn fractal_params(octaves: u32) -> FractalParams {
    FractalParams {
        max_octaves: octaves,
        lacunarity: 2.0,
        gain: 0.5,
        basis: NoiseBasis::GradientQuintic,
    }
}

pub fn noise3<R: Real>(x: R, y: R, z: R) -> R {
    noise::improved_noise3(x, y, z)
}

pub fn noise4<R: Real>(x: R, y: R, z: R, t: R) -> R {
    noise::improved_noise4(x, y, z, t)
}

pub fn value_noise3_linear<R: Real>(x: R, y: R, z: R) -> R {
    noise::value_noise3_linear(x, y, z)
}

pub fn value_noise3_cubic<R: Real>(x: R, y: R, z: R) -> R {
    noise::value_noise3_cubic(x, y, z)
}

pub fn value_noise4_linear<R: Real>(x: R, y: R, z: R, t: R) -> R {
    noise::value_noise4_linear(x, y, z, t)
}

pub fn turbulence3<R: Real>(x: R, y: R, z: R, octaves: u32) -> R {
    noise::turbulence3([x, y, z], &fractal_params(octaves))
}

pub fn fbm3<R: Real>(x: R, y: R, z: R, octaves: u32) -> R {
    noise::fbm3([x, y, z], &fractal_params(octaves))
}

pub fn turbulence4<R: Real>(x: R, y: R, z: R, t: R, octaves: u32) -> R {
    noise::turbulence4([x, y, z], t, &fractal_params(octaves))
}

pub fn fbm4<R: Real>(x: R, y: R, z: R, t: R, octaves: u32) -> R {
    noise::fbm4([x, y, z], t, &fractal_params(octaves))
}

pub fn turbulence3_band<R: Real>(x: R, y: R, z: R, fp: R, max_octaves: u32) -> R {
    noise::turbulence3_bandlimited([x, y, z], fp, &fractal_params(max_octaves))
}

pub fn fbm3_band<R: Real>(x: R, y: R, z: R, fp: R, max_octaves: u32) -> R {
    noise::fbm3_bandlimited([x, y, z], fp, &fractal_params(max_octaves))
}

pub fn turbulence4_band<R: Real>(x: R, y: R, z: R, t: R, fp: R, max_octaves: u32) -> R {
    noise::turbulence4_bandlimited([x, y, z], t, fp, &fractal_params(max_octaves))
}

pub fn fbm4_band<R: Real>(x: R, y: R, z: R, t: R, fp: R, max_octaves: u32) -> R {
    noise::fbm4_bandlimited([x, y, z], t, fp, &fractal_params(max_octaves))
}

#[inline]
pub fn spline_catmull_rom<R: Real>(t: R, knots: &[R]) -> R {
    noise::spline_catmull_rom(t, knots)
}

#[inline]
pub fn spline_linear<R: Real>(t: R, knots: &[R]) -> R {
    noise::spline_linear(t, knots)
}

pub fn noise3_batch<R: Real>(xs: &[R], ys: &[R], zs: &[R], out: &mut [R]) {
    noise::improved_noise3_batch(xs, ys, zs, out)
}

pub fn turbulence3_batch<R: Real>(xs: &[R], ys: &[R], zs: &[R], octaves: u32, out: &mut [R]) {
    noise::turbulence3_batch(xs, ys, zs, &fractal_params(octaves), out)
}

pub fn turbulence3_band_batch<R: Real>(
    xs: &[R],
    ys: &[R],
    zs: &[R],
    footprints: &[R],
    max_octaves: u32,
    out: &mut [R],
) {
    noise::turbulence3_bandlimited_batch(xs, ys, zs, footprints, &fractal_params(max_octaves), out)
}

/// The value and partials of a gradient kernel (see
/// [`GradientKernel`](crate::ir::intrinsic::GradientKernel)) at `args`,
/// through `noise::analytic_gradient` with the language's fractal
/// parameters. Splines give `∂/∂t` only (their knots enter linearly and are
/// differentiated in the IR).
pub fn value_and_partials<R: Real>(
    kernel: crate::ir::intrinsic::GradientKernel,
    args: &[R],
) -> (R, [R; 4]) {
    use crate::ir::intrinsic::GradientKernel as G;
    let widen3 = |(value, g): (R, [R; 3])| (value, [g[0], g[1], g[2], R::ZERO]);
    let p = |args: &[R]| [args[0], args[1], args[2]];
    match kernel {
        G::Noise3 => widen3(noise::improved_noise3_with_gradient(
            args[0], args[1], args[2],
        )),
        G::Noise4 => noise::improved_noise4_with_gradient(args[0], args[1], args[2], args[3]),
        G::ValueNoise3Linear => widen3(noise::value_noise3_linear_with_gradient(
            args[0], args[1], args[2],
        )),
        G::ValueNoise3Cubic => widen3(noise::value_noise3_cubic_with_gradient(
            args[0], args[1], args[2],
        )),
        G::ValueNoise4Linear => {
            noise::value_noise4_linear_with_gradient(args[0], args[1], args[2], args[3])
        }
        G::Turbulence3 { octaves } => widen3(noise::turbulence3_with_gradient(
            p(args),
            &fractal_params(octaves),
        )),
        G::Fbm3 { octaves } => widen3(noise::fbm3_with_gradient(p(args), &fractal_params(octaves))),
        G::Turbulence4 { octaves } => {
            noise::turbulence4_with_gradient(p(args), args[3], &fractal_params(octaves))
        }
        G::Fbm4 { octaves } => {
            noise::fbm4_with_gradient(p(args), args[3], &fractal_params(octaves))
        }
        G::Turbulence3Band { max_octaves } => widen3(noise::turbulence3_bandlimited_with_gradient(
            p(args),
            args[3],
            &fractal_params(max_octaves),
        )),
        G::Fbm3Band { max_octaves } => widen3(noise::fbm3_bandlimited_with_gradient(
            p(args),
            args[3],
            &fractal_params(max_octaves),
        )),
        G::Turbulence4Band { max_octaves } => noise::turbulence4_bandlimited_with_gradient(
            p(args),
            args[3],
            args[4],
            &fractal_params(max_octaves),
        ),
        G::Fbm4Band { max_octaves } => noise::fbm4_bandlimited_with_gradient(
            p(args),
            args[3],
            args[4],
            &fractal_params(max_octaves),
        ),
        G::Spline { .. } => (
            noise::spline_catmull_rom(args[0], &args[1..]),
            [
                noise::spline_catmull_rom_dt(args[0], &args[1..]),
                R::ZERO,
                R::ZERO,
                R::ZERO,
            ],
        ),
        G::SplineLinear { .. } => (
            noise::spline_linear(args[0], &args[1..]),
            [
                noise::spline_linear_dt(args[0], &args[1..]),
                R::ZERO,
                R::ZERO,
                R::ZERO,
            ],
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn batch_forms_equal_scalar_forms() {
        let xs: Vec<f32> = (0..37).map(|i| i as f32 * 0.37 - 3.0).collect();
        let ys: Vec<f32> = xs.iter().map(|x| x * 1.3 + 0.2).collect();
        let zs: Vec<f32> = xs.iter().map(|x| 2.0 - x).collect();
        let fps: Vec<f32> = xs.iter().map(|x| x.abs() * 0.01).collect();
        let mut out = vec![0.0; xs.len()];
        turbulence3_band_batch(&xs, &ys, &zs, &fps, 8, &mut out);
        for i in 0..xs.len() {
            assert_eq!(
                out[i].to_bits(),
                turbulence3_band(xs[i], ys[i], zs[i], fps[i], 8).to_bits()
            );
        }
        noise3_batch(&xs, &ys, &zs, &mut out);
        for i in 0..xs.len() {
            assert_eq!(out[i].to_bits(), noise3(xs[i], ys[i], zs[i]).to_bits());
        }
    }
}
