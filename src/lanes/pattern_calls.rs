//! The language's binding of the noise library's pattern vocabulary: the
//! cellular family (`noise::cellular`, `cell_noise`, `point_hash`) and the
//! controlled fractals (`noise::controlled_fractal3`). Scalar and batch
//! forms of `Intrinsic::Cellular`, `CellNoise`, `PointHash` and
//! `ControlledFractal`, and the value and partials of the differentiable
//! ones for automatic differentiation.

use super::intrinsic::Intrinsic;
use crate::noise::{self, CellFeature, CellMetric, FractalControls, FractalKind, Real};

/// `cellular` at the point of `args`' first `D` lanes (then, when
/// `periodic`, `D` periods), with the jitter in the lane after them.
fn cells<R: Real, const D: usize>(
    args: &[R],
    periodic: bool,
    metric: CellMetric,
) -> noise::Cells<R, D> {
    let p = core::array::from_fn(|a| args[a]);
    if periodic {
        let period = core::array::from_fn(|a| args[D + a]);
        noise::periodic_cellular(p, period, args[2 * D], metric)
    } else {
        noise::cellular(p, args[D], metric)
    }
}

/// `feature`'s value and partials (widened to four) at `args` (the
/// point's `dims` coordinates, the periods when `periodic`, then the
/// jitter). The partials are with respect to the point only.
pub fn cellular_value_and_partials<R: Real>(
    dims: u8,
    metric: CellMetric,
    feature: CellFeature,
    periodic: bool,
    args: &[R],
) -> (R, [R; 4]) {
    fn widen<R: Real, const D: usize>(c: noise::Cells<R, D>, f: CellFeature) -> (R, [R; 4]) {
        let g = c.feature_gradient(f);
        let mut out = [R::ZERO; 4];
        out[..D].copy_from_slice(&g);
        (c.feature(f), out)
    }
    match dims {
        2 => widen(cells::<R, 2>(args, periodic, metric), feature),
        3 => widen(cells::<R, 3>(args, periodic, metric), feature),
        _ => widen(cells::<R, 4>(args, periodic, metric), feature),
    }
}

/// The controls and footprint of a `ControlledFractal`'s arguments
/// (x, y, z, octaves, lacunarity, gain, offset, footprint).
fn controls<R: Real>(args: &[R]) -> (FractalControls<R>, R) {
    let controls = FractalControls {
        octaves: args[3],
        lacunarity: args[4],
        gain: args[5],
        offset: args[6],
    };
    (controls, args[7])
}

/// A controlled fractal's value and partials (widened to four).
pub fn controlled_fractal_value_and_partials<R: Real>(
    kind: FractalKind,
    args: &[R],
) -> (R, [R; 4]) {
    let (c, footprint) = controls(args);
    let (value, g) =
        noise::controlled_fractal3_with_gradient(kind, [args[0], args[1], args[2]], &c, footprint);
    (value, [g[0], g[1], g[2], R::ZERO])
}

/// A pattern intrinsic (`Intrinsic::is_pattern`) on scalar arguments; any
/// other intrinsic gives NaN (the IR never routes one here).
pub fn pattern_intrinsic<R: Real>(intrinsic: Intrinsic, args: &[R]) -> R {
    match intrinsic {
        Intrinsic::Cellular {
            dims,
            metric,
            feature,
            periodic,
        } => cellular_value_and_partials(dims, metric, feature, periodic, args).0,
        Intrinsic::CellNoise { dims } => match dims {
            1 => noise::cell_noise([args[0]]),
            2 => noise::cell_noise([args[0], args[1]]),
            3 => noise::cell_noise([args[0], args[1], args[2]]),
            _ => noise::cell_noise([args[0], args[1], args[2], args[3]]),
        },
        Intrinsic::PointHash { dims } => match dims {
            1 => noise::point_hash([args[0]]),
            2 => noise::point_hash([args[0], args[1]]),
            3 => noise::point_hash([args[0], args[1], args[2]]),
            _ => noise::point_hash([args[0], args[1], args[2], args[3]]),
        },
        Intrinsic::ControlledFractal { kind } => {
            let (c, footprint) = controls(args);
            noise::controlled_fractal3(kind, [args[0], args[1], args[2]], &c, footprint)
        }
        _ => R::from_f64(f64::NAN),
    }
}

/// Batch [`pattern_intrinsic`]: `args` holds one slice per argument, each
/// as long as `out`; bit for bit the scalar form. 3D distances run the
/// noise library's vectorised batch kernel.
pub fn pattern_intrinsic_batch<R: Real>(intrinsic: Intrinsic, args: &[&[R]], out: &mut [R]) {
    if let Intrinsic::Cellular {
        dims: 3,
        metric,
        feature,
        periodic,
    } = intrinsic
    {
        return if periodic {
            let (p, period) = ([args[0], args[1], args[2]], [args[3], args[4], args[5]]);
            noise::periodic_cellular3_batch(p, period, args[6], metric, feature, out)
        } else {
            noise::cellular3_batch(args[0], args[1], args[2], args[3], metric, feature, out)
        };
    }
    if let Intrinsic::ControlledFractal { kind } = intrinsic {
        let a = args;
        return noise::controlled_fractal3_batch(
            kind, a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], out,
        );
    }
    // The widest pattern call: a periodic 4D cellular (4 + 4 + jitter).
    let mut lane = [R::ZERO; 9];
    for (l, o) in out.iter_mut().enumerate() {
        for (slot, column) in args.iter().enumerate() {
            lane[slot] = column[l];
        }
        *o = pattern_intrinsic(intrinsic, &lane[..args.len()]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every cellular intrinsic shape: batch == scalar bit for bit (f32 and
    /// f64), over a length that is not a multiple of the batch width.
    #[test]
    fn batch_forms_equal_scalar_forms() {
        fn check<R: Real>(to_bits: impl Fn(R) -> u64) {
            let n = 45;
            let lane = |scale: f64, offset: f64| -> Vec<R> {
                (0..n)
                    .map(|i| R::from_f64(i as f64 * scale + offset))
                    .collect()
            };
            // Columns 3.. double as octaves, lacunarity, gain, offset and
            // footprint of the controlled fractals.
            let columns = [
                lane(0.37, -3.0),
                lane(-0.29, 1.7),
                lane(0.11, 0.3),
                lane(0.17, 0.5),
                lane(0.021, 1.9),
                lane(0.005, 0.4),
                lane(0.01, 0.8),
                lane(0.0005, 0.0),
                lane(0.013, 0.6),
            ];
            let mut intrinsics = Vec::new();
            for dims in 2..=4u8 {
                for metric in CellMetric::ALL {
                    for feature in [
                        CellFeature::F1,
                        CellFeature::F2,
                        CellFeature::Edge,
                        CellFeature::Id,
                        CellFeature::Point(1),
                    ] {
                        for periodic in [false, true] {
                            intrinsics.push(Intrinsic::Cellular {
                                dims,
                                metric,
                                feature,
                                periodic,
                            });
                        }
                    }
                }
            }
            for dims in 1..=4u8 {
                intrinsics.push(Intrinsic::CellNoise { dims });
                intrinsics.push(Intrinsic::PointHash { dims });
            }
            for kind in [
                FractalKind::Fbm,
                FractalKind::Turbulence,
                FractalKind::Ridged,
                FractalKind::Hybrid,
            ] {
                intrinsics.push(Intrinsic::ControlledFractal { kind });
            }
            for intrinsic in intrinsics {
                let arity = intrinsic.arity();
                let slices: Vec<&[R]> = columns[..arity].iter().map(Vec::as_slice).collect();
                let mut out = vec![R::ZERO; n];
                pattern_intrinsic_batch(intrinsic, &slices, &mut out);
                for i in 0..n {
                    let args: Vec<R> = columns[..arity].iter().map(|c| c[i]).collect();
                    let scalar = pattern_intrinsic(intrinsic, &args);
                    assert_eq!(to_bits(out[i]), to_bits(scalar), "{intrinsic:?} lane {i}");
                }
            }
        }
        check::<f32>(|x| u64::from(x.to_bits()));
        check::<f64>(f64::to_bits);
    }
}
