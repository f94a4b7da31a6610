//! What each pattern overload (cellular noise and its periodic form,
//! `cellnoise`, `hash`, the
//! controlled fractals) computes, read by the lowering and the evaluators
//! alike so they cannot disagree: the feature, the dimension of the point
//! and how many lanes the result has.

use super::info::BuiltinId;
use crate::lanes::Intrinsic;
use crate::noise::{CellFeature, CellMetric};

/// What a `cell_*` overload returns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CellOutput {
    /// One float: F1, F2, F2 − F1 or the cell id.
    Scalar(CellFeature),
    /// The nearest feature point, one lane per spatial coordinate.
    Point,
}

/// A `cell_*` or `pcell_*` overload.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CellForm {
    pub output: CellOutput,
    /// The point's dimension (2, 3, or 4 for `(p: vec3, t)`).
    pub dims: u8,
    /// `pcell_*`: the point's lanes are followed by as many periods.
    pub periodic: bool,
}

/// The form of a `cell_*` or `pcell_*` overload; `None` for every other
/// builtin.
pub fn cellular_form(id: BuiltinId) -> Option<CellForm> {
    use BuiltinId::*;
    use CellOutput::{Point, Scalar};
    let (output, dims, periodic) = match id {
        CellF1V2 => (Scalar(CellFeature::F1), 2, false),
        CellF1V3 => (Scalar(CellFeature::F1), 3, false),
        CellF1V4 => (Scalar(CellFeature::F1), 4, false),
        CellF2V2 => (Scalar(CellFeature::F2), 2, false),
        CellF2V3 => (Scalar(CellFeature::F2), 3, false),
        CellF2V4 => (Scalar(CellFeature::F2), 4, false),
        CellEdgeV2 => (Scalar(CellFeature::Edge), 2, false),
        CellEdgeV3 => (Scalar(CellFeature::Edge), 3, false),
        CellEdgeV4 => (Scalar(CellFeature::Edge), 4, false),
        CellIdV2 => (Scalar(CellFeature::Id), 2, false),
        CellIdV3 => (Scalar(CellFeature::Id), 3, false),
        CellIdV4 => (Scalar(CellFeature::Id), 4, false),
        CellPointV2 => (Point, 2, false),
        CellPointV3 => (Point, 3, false),
        CellPointV4 => (Point, 4, false),
        PCellF1V2 => (Scalar(CellFeature::F1), 2, true),
        PCellF1V3 => (Scalar(CellFeature::F1), 3, true),
        PCellF1V4 => (Scalar(CellFeature::F1), 4, true),
        PCellF2V2 => (Scalar(CellFeature::F2), 2, true),
        PCellF2V3 => (Scalar(CellFeature::F2), 3, true),
        PCellF2V4 => (Scalar(CellFeature::F2), 4, true),
        PCellEdgeV2 => (Scalar(CellFeature::Edge), 2, true),
        PCellEdgeV3 => (Scalar(CellFeature::Edge), 3, true),
        PCellEdgeV4 => (Scalar(CellFeature::Edge), 4, true),
        PCellIdV2 => (Scalar(CellFeature::Id), 2, true),
        PCellIdV3 => (Scalar(CellFeature::Id), 3, true),
        PCellIdV4 => (Scalar(CellFeature::Id), 4, true),
        PCellPointV2 => (Point, 2, true),
        PCellPointV3 => (Point, 3, true),
        PCellPointV4 => (Point, 4, true),
        _ => return None,
    };
    Some(CellForm {
        output,
        dims,
        periodic,
    })
}

/// The intrinsics of a `cell_*` call, one per result lane: a scalar
/// feature is one call, a point one call per spatial axis (x, y for 2D;
/// x, y, z for 3D and 4D).
pub fn cellular_intrinsics(form: CellForm, metric: CellMetric) -> Vec<Intrinsic> {
    let CellForm {
        output,
        dims,
        periodic,
    } = form;
    let features = match output {
        CellOutput::Scalar(feature) => vec![feature],
        CellOutput::Point => (0..dims.min(3)).map(CellFeature::Point).collect(),
    };
    features
        .into_iter()
        .map(|feature| Intrinsic::Cellular {
            dims,
            metric,
            feature,
            periodic,
        })
        .collect()
}

/// `cellnoise` and `hash` overloads: the intrinsic (its dimension is the
/// argument lanes: float 1, vec2 2, vec3 3, (vec3, t) 4).
pub fn cell_hash_intrinsic(id: BuiltinId) -> Option<Intrinsic> {
    use BuiltinId::*;
    Some(match id {
        CellNoiseF => Intrinsic::CellNoise { dims: 1 },
        CellNoiseV2 => Intrinsic::CellNoise { dims: 2 },
        CellNoiseV3 => Intrinsic::CellNoise { dims: 3 },
        CellNoiseV4 => Intrinsic::CellNoise { dims: 4 },
        HashF => Intrinsic::PointHash { dims: 1 },
        HashV2 => Intrinsic::PointHash { dims: 2 },
        HashV3 => Intrinsic::PointHash { dims: 3 },
        HashV4 => Intrinsic::PointHash { dims: 4 },
        _ => return None,
    })
}

/// The fractal kind of a controlled-fractal overload (arguments p,
/// octaves, lacunarity, gain[, offset]); `None` for every other builtin.
pub fn controlled_fractal_kind(id: BuiltinId) -> Option<crate::noise::FractalKind> {
    use crate::noise::FractalKind;
    Some(match id {
        BuiltinId::Fbm3Controlled => FractalKind::Fbm,
        BuiltinId::Turbulence3Controlled => FractalKind::Turbulence,
        BuiltinId::Ridged3 => FractalKind::Ridged,
        BuiltinId::Hybrid3 => FractalKind::Hybrid,
        _ => return None,
    })
}

/// The metric a constant `metric` argument names; the evaluator clamps
/// an out-of-range one (the lowering refuses it first).
pub fn metric_clamped(index: i64) -> CellMetric {
    CellMetric::from_index(index.clamp(0, 2)).unwrap_or(CellMetric::Euclidean)
}
