//! The language's binding of the noise library (`texl::noise`): every
//! noise and fractal intrinsic's scalar and batch form, with the fractal
//! parameters the language fixes (lacunarity 2, gain ½, Perlin's improved
//! gradient noise as the basis), and the value-and-partials kernels of
//! automatic differentiation.
//!
//! The scalar entry points carry no `#[inline]` on purpose: the noise
//! kernels are `#[inline(always)]` and `eval_intrinsic` (in `semantics.rs`)
//! is inlined into every lane loop, so this layer is where each kernel
//! becomes one function per precision instead of a copy at every call
//! site. Splines need no binding; callers use `noise::spline_*` directly.

use super::intrinsic::{GradientKernel, Intrinsic};
use crate::noise::{self, FractalParams, NoiseBasis, NoiseLattice, Real};

/// The fractal parameters of the language's `turbulence` / `fbm`: Watt's
/// `Σ |noise(2^i p)| / 2^i` over the improved-noise basis (the noise
/// library's defaults), summing `octaves` octaves.
pub fn fractal_params(octaves: u32) -> FractalParams {
    FractalParams {
        max_octaves: octaves,
        ..FractalParams::default()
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

/// The value and partials of a gradient kernel (see [`GradientKernel`]) at
/// `args`,
/// through `noise::analytic_gradient` with the language's fractal
/// parameters. Splines give `∂/∂t` only (their knots enter linearly and are
/// differentiated in the IR).
pub fn value_and_partials<R: Real>(kernel: GradientKernel, args: &[R]) -> (R, [R; 4]) {
    use GradientKernel as G;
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
        G::BasisNoise3 { basis, lattice } => widen3(noise::basis_noise3_on_with_gradient(
            lattice, basis, args[0], args[1], args[2],
        )),
        G::BasisNoise4 { basis, lattice } => {
            noise::basis_noise4_on_with_gradient(lattice, basis, args[0], args[1], args[2], args[3])
        }
        G::BasisFractal {
            basis,
            lattice,
            turbulence,
            four_d,
            band_limited,
            octaves,
        } => {
            let params = fractal_params_with_basis(octaves, basis, lattice);
            match (four_d, band_limited, turbulence) {
                (false, false, true) => widen3(noise::turbulence3_with_gradient(p(args), &params)),
                (false, false, false) => widen3(noise::fbm3_with_gradient(p(args), &params)),
                (false, true, true) => widen3(noise::turbulence3_bandlimited_with_gradient(
                    p(args),
                    args[3],
                    &params,
                )),
                (false, true, false) => widen3(noise::fbm3_bandlimited_with_gradient(
                    p(args),
                    args[3],
                    &params,
                )),
                (true, false, true) => noise::turbulence4_with_gradient(p(args), args[3], &params),
                (true, false, false) => noise::fbm4_with_gradient(p(args), args[3], &params),
                (true, true, true) => {
                    noise::turbulence4_bandlimited_with_gradient(p(args), args[3], args[4], &params)
                }
                (true, true, false) => {
                    noise::fbm4_bandlimited_with_gradient(p(args), args[3], args[4], &params)
                }
            }
        }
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
        G::Cellular {
            dims,
            metric,
            feature,
            periodic,
        } => {
            super::pattern_calls::cellular_value_and_partials(dims, metric, feature, periodic, args)
        }
        G::ControlledFractal { kind } => {
            super::pattern_calls::controlled_fractal_value_and_partials(kind, args)
        }
        G::PeriodicNoise { dims: 3 } => widen3(noise::periodic_noise3_with_gradient(
            p(args),
            [args[3], args[4], args[5]],
        )),
        G::PeriodicNoise { .. } => noise::periodic_noise4_with_gradient(
            p(args),
            args[3],
            [args[4], args[5], args[6], args[7]],
        ),
        G::PeriodicFractal {
            dims,
            turbulence,
            band_limited,
            octaves,
        } => {
            let params = fractal_params(octaves);
            let footprint = periodic_footprint(dims, band_limited, args);
            if dims == 3 {
                widen3(noise::periodic_fractal3_with_gradient(
                    p(args),
                    [args[3], args[4], args[5]],
                    footprint,
                    &params,
                    turbulence,
                ))
            } else {
                noise::periodic_fractal4_with_gradient(
                    p(args),
                    args[3],
                    [args[4], args[5], args[6], args[7]],
                    footprint,
                    &params,
                    turbulence,
                )
            }
        }
    }
}

/// The footprint lane of a periodic fractal's arguments (after the
/// coordinates and periods), or 0 (every octave) for an unfiltered sum.
fn periodic_footprint<R: Real>(dims: u8, band_limited: bool, args: &[R]) -> R {
    if band_limited {
        args[2 * usize::from(dims)]
    } else {
        R::ZERO
    }
}

/// [`fractal_params`] over another lattice basis or lattice: the same
/// lacunarity and gain, so only the interpolation or the hashing changes
/// (the noise quality knobs).
pub fn fractal_params_with_basis(
    octaves: u32,
    basis: NoiseBasis,
    lattice: NoiseLattice,
) -> FractalParams {
    FractalParams {
        basis,
        lattice,
        ..fractal_params(octaves)
    }
}

/// A basis-noise intrinsic (`Intrinsic::is_basis_noise`) on scalar
/// arguments: the noise library's `basis_noise3/4` and its fractal sums
/// with `FractalParams::basis` set. Other intrinsics are not noise of a
/// chosen basis; they give NaN here (the IR never routes them here).
pub fn basis_intrinsic<R: Real>(intrinsic: Intrinsic, args: &[R]) -> R {
    match intrinsic {
        Intrinsic::BasisNoise3 { basis, lattice } => {
            noise::basis_noise3_on(lattice, basis, args[0], args[1], args[2])
        }
        Intrinsic::BasisNoise4 { basis, lattice } => {
            noise::basis_noise4_on(lattice, basis, args[0], args[1], args[2], args[3])
        }
        Intrinsic::BasisFractal {
            basis,
            lattice,
            turbulence,
            four_d,
            band_limited,
            octaves,
        } => {
            let params = fractal_params_with_basis(octaves, basis, lattice);
            let p = [args[0], args[1], args[2]];
            match (four_d, band_limited, turbulence) {
                (false, false, true) => noise::turbulence3(p, &params),
                (false, false, false) => noise::fbm3(p, &params),
                (false, true, true) => noise::turbulence3_bandlimited(p, args[3], &params),
                (false, true, false) => noise::fbm3_bandlimited(p, args[3], &params),
                (true, false, true) => noise::turbulence4(p, args[3], &params),
                (true, false, false) => noise::fbm4(p, args[3], &params),
                (true, true, true) => noise::turbulence4_bandlimited(p, args[3], args[4], &params),
                (true, true, false) => noise::fbm4_bandlimited(p, args[3], args[4], &params),
            }
        }
        Intrinsic::PeriodicNoise { dims: 3 } => {
            noise::periodic_noise3([args[0], args[1], args[2]], [args[3], args[4], args[5]])
        }
        Intrinsic::PeriodicNoise { .. } => noise::periodic_noise4(
            [args[0], args[1], args[2]],
            args[3],
            [args[4], args[5], args[6], args[7]],
        ),
        Intrinsic::PeriodicFractal {
            dims,
            turbulence,
            band_limited,
            octaves,
        } => {
            let params = fractal_params(octaves);
            let footprint = periodic_footprint(dims, band_limited, args);
            let p = [args[0], args[1], args[2]];
            if dims == 3 {
                let period = [args[3], args[4], args[5]];
                noise::periodic_fractal3(p, period, footprint, &params, turbulence)
            } else {
                let period = [args[4], args[5], args[6], args[7]];
                noise::periodic_fractal4(p, args[3], period, footprint, &params, turbulence)
            }
        }
        _ => R::from_f64(f64::NAN),
    }
}

/// Batch [`basis_intrinsic`]: `args` holds one slice per argument (in the
/// scalar order), each as long as `out`. Bit-exact with the scalar form
/// (the noise library's batch invariant).
pub fn basis_intrinsic_batch<R: Real>(intrinsic: Intrinsic, args: &[&[R]], out: &mut [R]) {
    match intrinsic {
        Intrinsic::BasisNoise3 { basis, lattice } => {
            noise::basis_noise3_on_batch(lattice, basis, args[0], args[1], args[2], out)
        }
        Intrinsic::BasisNoise4 { basis, lattice } => {
            noise::basis_noise4_on_batch(lattice, basis, args[0], args[1], args[2], args[3], out)
        }
        Intrinsic::BasisFractal {
            basis,
            lattice,
            turbulence,
            four_d,
            band_limited,
            octaves,
        } => {
            let params = fractal_params_with_basis(octaves, basis, lattice);
            let (xs, ys, zs) = (args[0], args[1], args[2]);
            match (four_d, band_limited, turbulence) {
                (false, false, true) => noise::turbulence3_batch(xs, ys, zs, &params, out),
                (false, false, false) => noise::fbm3_batch(xs, ys, zs, &params, out),
                (false, true, true) => {
                    noise::turbulence3_bandlimited_batch(xs, ys, zs, args[3], &params, out)
                }
                (false, true, false) => {
                    noise::fbm3_bandlimited_batch(xs, ys, zs, args[3], &params, out)
                }
                (true, false, true) => noise::turbulence4_batch(xs, ys, zs, args[3], &params, out),
                (true, false, false) => noise::fbm4_batch(xs, ys, zs, args[3], &params, out),
                (true, true, true) => {
                    noise::turbulence4_bandlimited_batch(xs, ys, zs, args[3], args[4], &params, out)
                }
                (true, true, false) => {
                    noise::fbm4_bandlimited_batch(xs, ys, zs, args[3], args[4], &params, out)
                }
            }
        }
        Intrinsic::PeriodicNoise { dims: 3 } => noise::periodic_noise3_batch(
            [args[0], args[1], args[2]],
            [args[3], args[4], args[5]],
            out,
        ),
        Intrinsic::PeriodicNoise { .. } => noise::periodic_noise4_batch(
            [args[0], args[1], args[2], args[3]],
            [args[4], args[5], args[6], args[7]],
            out,
        ),
        Intrinsic::PeriodicFractal {
            dims,
            turbulence,
            band_limited,
            octaves,
        } => {
            let params = fractal_params(octaves);
            let footprints = band_limited.then(|| args[2 * usize::from(dims)]);
            if dims == 3 {
                noise::periodic_fractal3_batch(
                    [args[0], args[1], args[2]],
                    [args[3], args[4], args[5]],
                    footprints,
                    &params,
                    turbulence,
                    out,
                )
            } else {
                noise::periodic_fractal4_batch(
                    [args[0], args[1], args[2], args[3]],
                    [args[4], args[5], args[6], args[7]],
                    footprints,
                    &params,
                    turbulence,
                    out,
                )
            }
        }
        _ => out.fill(R::from_f64(f64::NAN)),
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
        noise::improved_noise3_batch(&xs, &ys, &zs, &mut out);
        for i in 0..xs.len() {
            assert_eq!(out[i].to_bits(), noise3(xs[i], ys[i], zs[i]).to_bits());
        }
    }

    /// Every basis intrinsic shape on both lattices: batch == scalar bit
    /// for bit (f32 and f64), over a length that is not a multiple of any
    /// SIMD width.
    #[test]
    fn basis_batch_forms_equal_scalar_forms() {
        fn check<R: Real>(to_bits: impl Fn(R) -> u64) {
            let n = 45;
            let lane = |scale: f64, offset: f64| -> Vec<R> {
                (0..n)
                    .map(|i| R::from_f64(i as f64 * scale + offset))
                    .collect()
            };
            let columns = [
                lane(0.37, -3.0),
                lane(-0.29, 1.7),
                lane(0.11, 0.3),
                lane(0.05, 2.0),
                lane(0.002, 0.0),
            ];
            let mut intrinsics = Vec::new();
            for (basis, lattice) in NoiseBasis::ALL
                .into_iter()
                .flat_map(|b| NoiseLattice::ALL.map(|l| (b, l)))
            {
                intrinsics.push(Intrinsic::BasisNoise3 { basis, lattice });
                intrinsics.push(Intrinsic::BasisNoise4 { basis, lattice });
                for shape in 0..8u32 {
                    intrinsics.push(Intrinsic::BasisFractal {
                        basis,
                        lattice,
                        turbulence: shape & 1 != 0,
                        four_d: shape & 2 != 0,
                        band_limited: shape & 4 != 0,
                        octaves: 5,
                    });
                }
            }
            for intrinsic in intrinsics {
                let arity = intrinsic.arity();
                let slices: Vec<&[R]> = columns[..arity].iter().map(Vec::as_slice).collect();
                let mut out = vec![R::ZERO; n];
                basis_intrinsic_batch(intrinsic, &slices, &mut out);
                for i in 0..n {
                    let args: Vec<R> = columns[..arity].iter().map(|c| c[i]).collect();
                    let scalar = basis_intrinsic(intrinsic, &args);
                    assert_eq!(to_bits(out[i]), to_bits(scalar), "{intrinsic:?} lane {i}");
                }
            }
        }
        check::<f32>(|x| u64::from(x.to_bits()));
        check::<f64>(f64::to_bits);
    }
}

/// What a noise intrinsic computes, as the split (far-origin) forms of the
/// noise library take it: the basis, 3 or 4 coordinates, and for fractal
/// sums their kind and parameters. A footprint argument, when there is
/// one, follows the coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SplitForm {
    pub basis: NoiseBasis,
    /// The lattice of plain noise (a fractal's is in its parameters).
    pub lattice: NoiseLattice,
    /// 3 or 4 coordinates.
    pub dimensions: usize,
    /// `Some((turbulence, band_limited, params))` for a fractal sum.
    pub fractal: Option<(bool, bool, FractalParams)>,
}

impl SplitForm {
    /// The form of a noise value intrinsic (`None` for splines, partials
    /// and non-noise intrinsics).
    pub fn of(intrinsic: Intrinsic) -> Option<SplitForm> {
        use GradientKernel as G;
        let quintic = NoiseBasis::GradientQuintic;
        let perlin = NoiseLattice::Perlin;
        let plain = |basis, lattice, dimensions| SplitForm {
            basis,
            lattice,
            dimensions,
            fractal: None,
        };
        let fractal = |dimensions, turbulence, band, params| SplitForm {
            basis: NoiseBasis::GradientQuintic,
            lattice: perlin,
            dimensions,
            fractal: Some((turbulence, band, params)),
        };
        Some(match GradientKernel::of(intrinsic)? {
            G::Noise3 => plain(quintic, perlin, 3),
            G::Noise4 => plain(quintic, perlin, 4),
            G::ValueNoise3Linear => plain(NoiseBasis::ValueLinear, perlin, 3),
            G::ValueNoise3Cubic => plain(NoiseBasis::ValueCubic, perlin, 3),
            G::ValueNoise4Linear => plain(NoiseBasis::ValueLinear, perlin, 4),
            G::BasisNoise3 { basis, lattice } => plain(basis, lattice, 3),
            G::BasisNoise4 { basis, lattice } => plain(basis, lattice, 4),
            G::Turbulence3 { octaves } => fractal(3, true, false, fractal_params(octaves)),
            G::Fbm3 { octaves } => fractal(3, false, false, fractal_params(octaves)),
            G::Turbulence4 { octaves } => fractal(4, true, false, fractal_params(octaves)),
            G::Fbm4 { octaves } => fractal(4, false, false, fractal_params(octaves)),
            G::Turbulence3Band { max_octaves } => {
                fractal(3, true, true, fractal_params(max_octaves))
            }
            G::Fbm3Band { max_octaves } => fractal(3, false, true, fractal_params(max_octaves)),
            G::Turbulence4Band { max_octaves } => {
                fractal(4, true, true, fractal_params(max_octaves))
            }
            G::Fbm4Band { max_octaves } => fractal(4, false, true, fractal_params(max_octaves)),
            G::BasisFractal {
                basis,
                lattice,
                turbulence,
                four_d,
                band_limited,
                octaves,
            } => SplitForm {
                basis,
                lattice,
                dimensions: if four_d { 4 } else { 3 },
                fractal: Some((
                    turbulence,
                    band_limited,
                    fractal_params_with_basis(octaves, basis, lattice),
                )),
            },
            G::Spline { .. } | G::SplineLinear { .. } => return None,
            // No split forms yet: a texture using them far from the origin
            // is promoted to f64 (exact, at f64 speed).
            G::Cellular { .. } | G::ControlledFractal { .. } => return None,
            G::PeriodicNoise { .. } | G::PeriodicFractal { .. } => return None,
        })
    }
}

/// A noise intrinsic over a batch at `origin + args` (the split form: the
/// lattice cell from the exact origin, the fraction from the lanes; see
/// `noise::split`). `args` are the intrinsic's arguments (coordinates,
/// then the footprint of a band-limited sum); `origin[3]` is the time
/// axis's, unused in 3D. An intrinsic without a [`SplitForm`] gives NaN
/// (the compiler never routes one here).
pub fn split_intrinsic_batch<R: Real>(
    intrinsic: Intrinsic,
    origin: &[noise::ExactCoordinate; 4],
    args: &[&[R]],
    out: &mut [R],
) {
    let Some(form) = SplitForm::of(intrinsic) else {
        out.fill(R::from_f64(f64::NAN));
        return;
    };
    let origin3 = [origin[0], origin[1], origin[2]];
    let footprints = |band: bool| band.then(|| args[form.dimensions]);
    match (form.dimensions, form.fractal) {
        (3, None) => {
            let lanes = noise::SplitLanes {
                offsets: [args[0], args[1], args[2]],
                footprints: None,
            };
            noise::basis_noise3_split_on_batch(form.lattice, form.basis, &origin3, &lanes, out)
        }
        (_, None) => {
            let lanes = noise::SplitLanes {
                offsets: [args[0], args[1], args[2], args[3]],
                footprints: None,
            };
            noise::basis_noise4_split_on_batch(form.lattice, form.basis, origin, &lanes, out)
        }
        (3, Some((turbulence, band, params))) => {
            let lanes = noise::SplitLanes {
                offsets: [args[0], args[1], args[2]],
                footprints: footprints(band),
            };
            noise::fractal3_split_batch(&origin3, &lanes, turbulence, &params, out)
        }
        (_, Some((turbulence, band, params))) => {
            let lanes = noise::SplitLanes {
                offsets: [args[0], args[1], args[2], args[3]],
                footprints: footprints(band),
            };
            noise::fractal4_split_batch(origin, &lanes, turbulence, &params, out)
        }
    }
}
