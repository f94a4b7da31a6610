//! The builtin table: one row per overload, in [`BuiltinId`] order (a
//! test in `mod.rs` keeps the two parallel). Each row is the signature
//! columns (id, name, parameters, result, lane intrinsic) on its first line
//! and the documentation (description, domain, range) after it; SPEC.md §7
//! is generated from these rows.

use super::info::{BuiltinId, BuiltinInfo, BuiltinParam, Footprint, ParamType};
use crate::lanes::Intrinsic as L;
use crate::types::Type;

const fn value(name: &'static str, ty: Type) -> BuiltinParam {
    BuiltinParam {
        name,
        ty: ParamType::Value(ty),
    }
}

/// A spline's constant array of at least `min_len` float knots.
const fn float_knots(min_len: u32) -> BuiltinParam {
    BuiltinParam {
        name: "knots",
        ty: ParamType::FloatArray { min_len },
    }
}

/// A spline's constant array of at least `min_len` colour knots.
const fn color_knots(min_len: u32) -> BuiltinParam {
    BuiltinParam {
        name: "knots",
        ty: ParamType::ColorArray { min_len },
    }
}

const F: Type = Type::Float;
const I: Type = Type::Int;
const V2: Type = Type::Vec2;
const V3: Type = Type::Vec3;
const C: Type = Type::Color;

const P_X: &[BuiltinParam] = &[value("x", F)];
const P_Y_X: &[BuiltinParam] = &[value("y", F), value("x", F)];
const P_X_Y: &[BuiltinParam] = &[value("x", F), value("y", F)];

macro_rules! params {
    ($($name:literal : $ty:expr),* $(,)?) => {
        &[$(value($name, $ty)),*]
    };
}

/// A builtin of the plain kind: no broadcasting, no footprint, and a
/// lowering rule of its own.
const fn plain(
    id: BuiltinId,
    name: &'static str,
    params: &'static [BuiltinParam],
    result: Type,
    doc: &'static str,
    domain: &'static str,
    range: &'static str,
) -> BuiltinInfo {
    BuiltinInfo {
        id,
        name,
        params,
        result,
        componentwise: false,
        footprint: Footprint::Ignored,
        lane_intrinsic: None,
        doc,
        domain,
        range,
    }
}

/// A builtin that is `intrinsic` on each lane of its float arguments.
#[allow(clippy::too_many_arguments)]
const fn lane_wise(
    id: BuiltinId,
    name: &'static str,
    params: &'static [BuiltinParam],
    result: Type,
    intrinsic: L,
    doc: &'static str,
    domain: &'static str,
    range: &'static str,
) -> BuiltinInfo {
    BuiltinInfo {
        lane_intrinsic: Some(intrinsic),
        ..plain(id, name, params, result, doc, domain, range)
    }
}

/// A component-wise builtin: `intrinsic` on each component, with scalars
/// broadcast to its vector parameters.
#[allow(clippy::too_many_arguments)]
const fn compwise(
    id: BuiltinId,
    name: &'static str,
    params: &'static [BuiltinParam],
    result: Type,
    intrinsic: L,
    doc: &'static str,
    domain: &'static str,
    range: &'static str,
) -> BuiltinInfo {
    BuiltinInfo {
        componentwise: true,
        ..lane_wise(id, name, params, result, intrinsic, doc, domain, range)
    }
}

/// A band-limited fractal sum (footprint of the point argument).
const fn band_limited(
    id: BuiltinId,
    name: &'static str,
    params: &'static [BuiltinParam],
    doc: &'static str,
    range: &'static str,
) -> BuiltinInfo {
    BuiltinInfo {
        footprint: Footprint::BandLimitedByPoint,
        ..plain(
            id,
            name,
            params,
            F,
            doc,
            "every finite point and time; a NaN or infinite input gives NaN",
            range,
        )
    }
}

/// `filterwidth`: the footprint of its argument.
const fn filter_width(
    id: BuiltinId,
    params: &'static [BuiltinParam],
    doc: &'static str,
) -> BuiltinInfo {
    BuiltinInfo {
        footprint: Footprint::FootprintOfArgument,
        ..plain(id, "filterwidth", params, F, doc, "all", "[0, inf)")
    }
}

const DX_DOC: &str = "The change of x to the neighbouring sample along the screen's x axis, first order: the derivative of x by P dotted with dPdx, plus by uv with uv's differential (SPEC.md, Per-axis derivatives); per component for a vector. 0 in `texl eval` unless --dx is given.";
const DY_DOC: &str = "The change of x to the neighbouring sample along the screen's y axis (as Dx, with dPdy; --dy in `texl eval`).";
const DERIV_DOMAIN: &str =
    "all; the jumps of floor, step and cell ids are not differentiated; Dx of a Dx is 0";
const ANY_FINITE: &str = "all finite x; NaN in, NaN out";
const COMPONENTWISE_ANY: &str = "all finite components; applied to each component";

const CELL2: &[BuiltinParam] = params!["p": V2, "jitter": F, "metric": I];
const CELL3: &[BuiltinParam] = params!["p": V3, "jitter": F, "metric": I];
const CELL4: &[BuiltinParam] = params!["p": V3, "t": F, "jitter": F, "metric": I];
const CELL_F1_DOC: &str = "Cellular (Worley) noise F1: the distance from p to the nearest feature point, one per unit cell at cell + 0.5 + jitter (r - 0.5), r random per cell; metric 0 Euclidean, 1 Manhattan, 2 Chebyshev.";
const CELL_F2_DOC: &str =
    "Cellular noise F2: the distance from p to the second-nearest feature point (as cell_f1).";
const CELL_EDGE_DOC: &str =
    "F2 - F1: 0 on the borders between cells, for cracks, mortar and cell outlines (as cell_f1).";
const CELL_ID_DOC: &str = "A random value per cell, of the cell whose feature point is nearest p: the same for every p in one Voronoi cell (per-cell colour).";
const CELL_POINT_DOC: &str = "The nearest feature point itself (as cell_f1).";
const CELL_DOMAIN: &str = "every finite point; jitter clamped to [0, 1] (0: a regular grid); metric a constant 0, 1 or 2; not band-limited; a NaN or infinite point gives NaN";
const CELL_DISTANCE_RANGE: &str = "[0, 2 sqrt(n)) Euclidean, [0, 2n) Manhattan, [0, 2) Chebyshev, n the point's coordinates; F1 <= F2";
const CELL_EDGE_RANGE: &str = "[0, 2 sqrt(n)) as F2";
const CELL_POINT_RANGE: &str = "within 1.5 cells of p per axis";
const PCELL2: &[BuiltinParam] = params!["p": V2, "period": V2, "jitter": F, "metric": I];
const PCELL3: &[BuiltinParam] = params!["p": V3, "period": V3, "jitter": F, "metric": I];
const PCELL4: &[BuiltinParam] =
    params!["p": V3, "t": F, "period": V3, "tperiod": F, "jitter": F, "metric": I];
const PCELL_F1_DOC: &str = "Periodic cellular F1: cell_f1 with the cells wrapped modulo floor(period) on each axis, so the pattern repeats every period (a seamless tile); an axis whose period is below 1 is not periodic.";
const PCELL_F2_DOC: &str = "Periodic cellular F2: cell_f2 with the cells wrapped as pcell_f1.";
const PCELL_EDGE_DOC: &str = "Periodic F2 - F1: cell_edge with the cells wrapped as pcell_f1.";
const PCELL_ID_DOC: &str = "Periodic cell id: cell_id with the cells wrapped as pcell_f1 (cells a period apart share their id).";
const PCELL_POINT_DOC: &str = "The nearest feature point of the periodic cells (as pcell_f1); it moves with p, so it is the one output that does not repeat.";
const PCELL_DOMAIN: &str = "as cell_f1; periodic bit for bit (equal at p and p + period wherever that sum is exact); a NaN period or one below 1 leaves its axis non-periodic";
const CELL_NOISE_DOC: &str =
    "A random value constant on each integer cell floor(p) (OSL cellnoise).";
const CELL_NOISE_DOMAIN: &str =
    "every finite point; not band-limited; a NaN or infinite input gives NaN";
const HASH_DOC: &str = "White noise: an unrelated random value for every distinct point (its coordinates rounded to f32, so f32 and f64 agree).";
const HASH_DOMAIN: &str = "every finite point; a NaN or infinite input gives NaN";

const PNOISE_DOC: &str = "Periodic improved noise (RenderMan and OSL pnoise): noise(p) on a lattice that repeats every floor(period) cells per axis, so pnoise(p + k period, period) = pnoise(p, period) for integer k; equal to noise(p) for p in [0, period - 1) per axis.";
const PERIODIC_DOMAIN: &str = "every finite point; each period component floor(period) in [1, 65536], any other (0, negative, NaN, larger) leaves that axis on Perlin's lattice (period 256); a NaN or infinite point gives NaN";
const PERIODIC_OCTAVES_DOMAIN: &str =
    "as pnoise; n_octaves clamped to [0, 32]; octave i has period period * 2^i";

/// A periodic band-limited fractal sum (footprint of the point argument).
const fn periodic_band_limited(
    id: BuiltinId,
    name: &'static str,
    params: &'static [BuiltinParam],
    doc: &'static str,
    range: &'static str,
) -> BuiltinInfo {
    BuiltinInfo {
        domain: PERIODIC_DOMAIN,
        ..band_limited(id, name, params, doc, range)
    }
}

const CONTROLLED: &[BuiltinParam] = params!["p": V3, "octaves": F, "lacunarity": F, "gain": F];
const CONTROLLED_OFFSET: &[BuiltinParam] =
    params!["p": V3, "octaves": F, "lacunarity": F, "gain": F, "offset": F];

/// A fractal sum with per-sample controls, band-limited by the footprint
/// of its point.
const fn controlled(
    id: BuiltinId,
    name: &'static str,
    params: &'static [BuiltinParam],
    doc: &'static str,
    range: &'static str,
) -> BuiltinInfo {
    BuiltinInfo {
        footprint: Footprint::BandLimitedByPoint,
        ..plain(
            id,
            name,
            params,
            F,
            doc,
            "every finite point; octaves clamped to [0, 16] (NaN: 0); lacunarity and gain as given (lacunarity > 1 for band-limiting); a NaN or infinite point gives NaN",
            range,
        )
    }
}

use BuiltinId::*;

/// The builtin table, indexed by `BuiltinId as usize`.
#[rustfmt::skip]
pub static BUILTINS: &[BuiltinInfo] = &[
    lane_wise(Sin, "sin", P_X, F, L::Sin,
        "Sine of x radians.", ANY_FINITE, "[-1, 1]"),
    lane_wise(Cos, "cos", P_X, F, L::Cos,
        "Cosine of x radians.", ANY_FINITE, "[-1, 1]"),
    lane_wise(Tan, "tan", P_X, F, L::Tan,
        "Tangent of x radians.", ANY_FINITE, "all floats"),
    lane_wise(Asin, "asin", P_X, F, L::Asin,
        "Arc sine, in radians.", "x in [-1, 1]; outside: NaN (IEEE 754)", "[-pi/2, pi/2]"),
    lane_wise(Acos, "acos", P_X, F, L::Acos,
        "Arc cosine, in radians.", "x in [-1, 1]; outside: NaN (IEEE 754)", "[0, pi]"),
    lane_wise(Atan, "atan", P_X, F, L::Atan,
        "Arc tangent, in radians.", ANY_FINITE, "(-pi/2, pi/2)"),
    lane_wise(Atan2, "atan2", P_Y_X, F, L::Atan2,
        "Angle of the point (x, y) from the +x axis, in radians (y first, as in C).",
        "all (y, x); atan2(0, 0) = 0",
        "[-pi, pi]"),
    lane_wise(Sqrt, "sqrt", P_X, F, L::Sqrt,
        "Square root.", "x >= 0; x < 0 gives NaN (IEEE 754)", "[0, inf)"),
    lane_wise(Exp, "exp", P_X, F, L::Exp,
        "e raised to x.", "all x; overflows to +inf above about 709 (f64) or 88 (f32)", "[0, inf]"),
    lane_wise(Log, "log", P_X, F, L::Log,
        "Natural logarithm.", "x > 0; log(0) = -inf, x < 0 gives NaN (IEEE 754)", "all floats"),
    lane_wise(Pow, "pow", P_X_Y, F, L::Pow,
        "x raised to y.",
        "x > 0, or x = 0 with y > 0, or integral y; otherwise NaN (IEEE 754 pow)",
        "all floats"),
    compwise(AbsF, "abs", P_X, F, L::Abs,
        "Absolute value.", ANY_FINITE, "[0, inf)"),
    compwise(AbsV2, "abs", params!["x": V2], V2, L::Abs,
        "Component-wise absolute value.", COMPONENTWISE_ANY, "components >= 0"),
    compwise(AbsV3, "abs", params!["x": V3], V3, L::Abs,
        "Component-wise absolute value.", COMPONENTWISE_ANY, "components >= 0"),
    compwise(AbsC, "abs", params!["x": C], C, L::Abs,
        "Component-wise absolute value.", COMPONENTWISE_ANY, "components >= 0"),
    compwise(FloorF, "floor", P_X, F, L::Floor,
        "Largest integer value <= x.", ANY_FINITE, "integral floats"),
    compwise(FloorV2, "floor", params!["x": V2], V2, L::Floor,
        "Component-wise floor.", COMPONENTWISE_ANY, "integral components"),
    compwise(FloorV3, "floor", params!["x": V3], V3, L::Floor,
        "Component-wise floor.", COMPONENTWISE_ANY, "integral components"),
    compwise(FloorC, "floor", params!["x": C], C, L::Floor,
        "Component-wise floor.", COMPONENTWISE_ANY, "integral components"),
    compwise(CeilF, "ceil", P_X, F, L::Ceil,
        "Smallest integer value >= x.", ANY_FINITE, "integral floats"),
    compwise(CeilV2, "ceil", params!["x": V2], V2, L::Ceil,
        "Component-wise ceiling.", COMPONENTWISE_ANY, "integral components"),
    compwise(CeilV3, "ceil", params!["x": V3], V3, L::Ceil,
        "Component-wise ceiling.", COMPONENTWISE_ANY, "integral components"),
    compwise(CeilC, "ceil", params!["x": C], C, L::Ceil,
        "Component-wise ceiling.", COMPONENTWISE_ANY, "integral components"),
    compwise(FractF, "fract", P_X, F, L::Fract,
        "x - floor(x).", ANY_FINITE, "[0, 1)"),
    compwise(FractV2, "fract", params!["x": V2], V2, L::Fract,
        "Component-wise x - floor(x).", COMPONENTWISE_ANY, "components in [0, 1)"),
    compwise(FractV3, "fract", params!["x": V3], V3, L::Fract,
        "Component-wise x - floor(x).", COMPONENTWISE_ANY, "components in [0, 1)"),
    compwise(FractC, "fract", params!["x": C], C, L::Fract,
        "Component-wise x - floor(x).", COMPONENTWISE_ANY, "components in [0, 1)"),
    compwise(SignF, "sign", P_X, F, L::Sign,
        "-1 for x < 0, 0 for x = 0, 1 for x > 0.", "all x; sign(NaN) = 0", "{-1, 0, 1}"),
    compwise(SignV2, "sign", params!["x": V2], V2, L::Sign,
        "Component-wise sign.", COMPONENTWISE_ANY, "components in {-1, 0, 1}"),
    compwise(SignV3, "sign", params!["x": V3], V3, L::Sign,
        "Component-wise sign.", COMPONENTWISE_ANY, "components in {-1, 0, 1}"),
    compwise(SignC, "sign", params!["x": C], C, L::Sign,
        "Component-wise sign.", COMPONENTWISE_ANY, "components in {-1, 0, 1}"),
    compwise(ModF, "mod", P_X_Y, F, L::Mod,
        "Floored modulo x - y * floor(x / y) (GLSL mod; the sign follows y).",
        "y != 0; y = 0 gives NaN",
        "[0, y) for y > 0, (y, 0] for y < 0"),
    compwise(ModV2, "mod", params!["x": V2, "y": V2], V2, L::Mod,
        "Component-wise floored modulo.",
        "components of y != 0; 0 gives NaN",
        "as mod(float, float) per component"),
    compwise(ModV3, "mod", params!["x": V3, "y": V3], V3, L::Mod,
        "Component-wise floored modulo.",
        "components of y != 0; 0 gives NaN",
        "as mod(float, float) per component"),
    compwise(ModC, "mod", params!["x": C, "y": C], C, L::Mod,
        "Component-wise floored modulo.",
        "components of y != 0; 0 gives NaN",
        "as mod(float, float) per component"),
    compwise(MinF, "min", P_X_Y, F, L::Min,
        "The smaller of x and y.", "all; if one is NaN the other is returned", "{x, y}"),
    compwise(MinV2, "min", params!["x": V2, "y": V2], V2, L::Min,
        "Component-wise minimum.", COMPONENTWISE_ANY, "per component {x, y}"),
    compwise(MinV3, "min", params!["x": V3, "y": V3], V3, L::Min,
        "Component-wise minimum.", COMPONENTWISE_ANY, "per component {x, y}"),
    compwise(MinC, "min", params!["x": C, "y": C], C, L::Min,
        "Component-wise minimum.", COMPONENTWISE_ANY, "per component {x, y}"),
    compwise(MaxF, "max", P_X_Y, F, L::Max,
        "The larger of x and y.", "all; if one is NaN the other is returned", "{x, y}"),
    compwise(MaxV2, "max", params!["x": V2, "y": V2], V2, L::Max,
        "Component-wise maximum.", COMPONENTWISE_ANY, "per component {x, y}"),
    compwise(MaxV3, "max", params!["x": V3, "y": V3], V3, L::Max,
        "Component-wise maximum.", COMPONENTWISE_ANY, "per component {x, y}"),
    compwise(MaxC, "max", params!["x": C, "y": C], C, L::Max,
        "Component-wise maximum.", COMPONENTWISE_ANY, "per component {x, y}"),
    compwise(ClampF, "clamp", params!["x": F, "lo": F, "hi": F], F, L::Clamp,
        "min(max(x, lo), hi).", "lo <= hi; otherwise the result is hi", "[lo, hi]"),
    compwise(ClampV2, "clamp", params!["x": V2, "lo": V2, "hi": V2], V2, L::Clamp,
        "Component-wise clamp.", "lo <= hi per component", "per component [lo, hi]"),
    compwise(ClampV3, "clamp", params!["x": V3, "lo": V3, "hi": V3], V3, L::Clamp,
        "Component-wise clamp.", "lo <= hi per component", "per component [lo, hi]"),
    compwise(ClampC, "clamp", params!["x": C, "lo": C, "hi": C], C, L::Clamp,
        "Component-wise clamp.", "lo <= hi per component", "per component [lo, hi]"),
    compwise(MixF, "mix", params!["a": F, "b": F, "t": F], F, L::Mix,
        "Linear interpolation a * (1 - t) + b * t.",
        "all; t outside [0, 1] extrapolates",
        "all floats"),
    compwise(MixV2, "mix", params!["a": V2, "b": V2, "t": F], V2, L::Mix,
        "Linear interpolation a * (1 - t) + b * t.",
        "all; t outside [0, 1] extrapolates",
        "all vec2"),
    compwise(MixV3, "mix", params!["a": V3, "b": V3, "t": F], V3, L::Mix,
        "Linear interpolation a * (1 - t) + b * t.",
        "all; t outside [0, 1] extrapolates",
        "all vec3"),
    compwise(MixC, "mix", params!["a": C, "b": C, "t": F], C, L::Mix,
        "Linear interpolation a * (1 - t) + b * t.",
        "all; t outside [0, 1] extrapolates",
        "all colors"),
    lane_wise(Step, "step", params!["edge": F, "x": F], F, L::Step,
        "0 for x < edge, else 1.", "all", "{0, 1}"),
    lane_wise(Smoothstep, "smoothstep", params!["e0": F, "e1": F, "x": F], F, L::Smoothstep,
        "Hermite 3t^2 - 2t^3 of t = clamp((x - e0) / (e1 - e0), 0, 1).",
        "e0 != e1; e0 = e1 gives step(e0, x)",
        "[0, 1]"),
    plain(AbsI, "abs", params!["x": I], I,
        "Absolute value of an integer.",
        "all; abs of the most negative int wraps to itself",
        "[0, max int]"),
    plain(MinI, "min", params!["x": I, "y": I], I,
        "The smaller integer.", "all", "{x, y}"),
    plain(MaxI, "max", params!["x": I, "y": I], I,
        "The larger integer.", "all", "{x, y}"),
    plain(IntFromFloat, "int", P_X, I,
        "x truncated toward zero.", "all; saturates at the int range, NaN gives 0", "all ints"),
    plain(DotV2, "dot", params!["a": V2, "b": V2], F,
        "Dot product.", "all", "all floats"),
    plain(DotV3, "dot", params!["a": V3, "b": V3], F,
        "Dot product.", "all", "all floats"),
    plain(Cross, "cross", params!["a": V3, "b": V3], V3,
        "Cross product a x b (right-handed).", "all", "all vec3"),
    plain(LengthV2, "length", params!["v": V2], F,
        "Euclidean length.", "all", "[0, inf)"),
    plain(LengthV3, "length", params!["v": V3], F,
        "Euclidean length.", "all", "[0, inf)"),
    plain(NormalizeV2, "normalize", params!["v": V2], V2,
        "v / length(v).",
        "length(v) > 0; the zero vector gives the zero vector",
        "unit vectors and 0"),
    plain(NormalizeV3, "normalize", params!["v": V3], V3,
        "v / length(v).",
        "length(v) > 0; the zero vector gives the zero vector",
        "unit vectors and 0"),
    plain(DistanceV2, "distance", params!["a": V2, "b": V2], F,
        "length(a - b).", "all", "[0, inf)"),
    plain(DistanceV3, "distance", params!["a": V3, "b": V3], F,
        "length(a - b).", "all", "[0, inf)"),
    plain(Reflect, "reflect", params!["i": V3, "n": V3], V3,
        "i - 2 dot(n, i) n: the mirror direction of i about the unit normal n (Watt §7.1).",
        "n of unit length for a true reflection",
        "all vec3"),
    plain(Vec2, "vec2", params!["x": F, "y": F], V2,
        "The vector (x, y).", "all", "all vec2"),
    plain(Vec3, "vec3", params!["x": F, "y": F, "z": F], V3,
        "The vector (x, y, z).", "all", "all vec3"),
    plain(Rgb, "rgb", params!["r": F, "g": F, "b": F], C,
        "The linear RGB colour (r, g, b).",
        "all; components outside [0, 1] are kept",
        "all colors"),
    plain(Vec3FromColor, "vec3", params!["c": C], V3,
        "The colour's (r, g, b) as a vector (x, y, z).", "all", "all vec3"),
    plain(ColorFromVec3, "rgb", params!["v": V3], C,
        "The vector's (x, y, z) as a colour (r, g, b).", "all", "all colors"),
    plain(Luminance, "luminance", params!["c": C], F,
        "Rec. 709 luminance 0.2126 r + 0.7152 g + 0.0722 b.",
        "all",
        "[0, 1] for colours in [0, 1]"),
    plain(Noise2, "noise", params!["p": V2], F,
        "Perlin's 2002 improved gradient noise at (p.x, p.y, 0).",
        "every finite point; the lattice wraps modulo 256; a NaN or infinite input gives NaN",
        "[-1, 1], 0 at lattice points"),
    plain(Noise3, "noise", params!["p": V3], F,
        "Perlin's 2002 improved gradient noise (Watt §8.7.1), bit-for-bit the reference in f64.",
        "every finite point; the lattice wraps modulo 256; a NaN or infinite input gives NaN",
        "[-1, 1], 0 at lattice points"),
    plain(Noise4, "noise", params!["p": V3, "t": F], F,
        "4D extension of improved noise over (p, t), for animation.",
        "every finite point and time; a NaN or infinite input gives NaN",
        "[-1, 1], 0 at lattice points"),
    plain(ValueNoise2, "vnoise", params!["p": V2], F,
        "Value lattice noise with cubic interpolation at (p.x, p.y, 0) (Watt §8.7.1).",
        "every finite point; a NaN or infinite input gives NaN",
        "[-1, 1]"),
    plain(ValueNoise3, "vnoise", params!["p": V3], F,
        "Value lattice noise with cubic interpolation (Watt §8.7.1).",
        "every finite point; a NaN or infinite input gives NaN",
        "[-1, 1]"),
    plain(ValueNoise4, "vnoise", params!["p": V3, "t": F], F,
        "Value lattice noise over (p, t) with cubic interpolation.",
        "every finite point and time; a NaN or infinite input gives NaN",
        "[-1, 1]"),
    band_limited(Turbulence3, "turbulence", params!["p": V3],
        "Band-limited turbulence sum |noise(2^i p)| / 2^i (Watt §8.7.2), octaves chosen from the footprint of p; dropped octaves are replaced by their mean.",
        "[0, 2)"),
    band_limited(Turbulence4, "turbulence", params!["p": V3, "t": F],
        "Band-limited 4D turbulence sum |noise(2^i p, 2^i t)| / 2^i, octaves from the footprint of p.",
        "[0, 2)"),
    plain(Turbulence3Octaves, "turbulence", params!["p": V3, "n_octaves": I], F,
        "Exact unfiltered turbulence sum over i in 0..n_octaves.",
        "n_octaves clamped to [0, 32]; non-finite p gives 0",
        "[0, 2)"),
    plain(Turbulence4Octaves, "turbulence", params!["p": V3, "t": F, "n_octaves": I], F,
        "Exact unfiltered 4D turbulence sum over i in 0..n_octaves.",
        "n_octaves clamped to [0, 32]; a NaN or infinite input gives NaN",
        "[0, 2)"),
    band_limited(Fbm3, "fbm", params!["p": V3],
        "Band-limited fractional Brownian motion: the signed sum noise(2^i p) / 2^i, octaves from the footprint of p.",
        "(-2, 2)"),
    band_limited(Fbm4, "fbm", params!["p": V3, "t": F],
        "Band-limited 4D fBm: the signed sum noise(2^i p, 2^i t) / 2^i.", "(-2, 2)"),
    plain(Fbm3Octaves, "fbm", params!["p": V3, "n_octaves": I], F,
        "Exact unfiltered fBm over i in 0..n_octaves.",
        "n_octaves clamped to [0, 32]; non-finite p gives 0",
        "(-2, 2)"),
    plain(Fbm4Octaves, "fbm", params!["p": V3, "t": F, "n_octaves": I], F,
        "Exact unfiltered 4D fBm over i in 0..n_octaves.",
        "n_octaves clamped to [0, 32]; a NaN or infinite input gives NaN",
        "(-2, 2)"),
    plain(SplineFloat, "spline", &[value("x", F), float_knots(4)], F,
        "Catmull-Rom spline through the knots, x in [0, 1] spanning the second to the next-to-last knot; the first and last knots are tangent controls (RenderMan spline).",
        "all x; clamped to [0, 1], NaN gives the first interior knot",
        "the hull of the knots, overshooting slightly"),
    plain(SplineColor, "spline", &[value("x", F), color_knots(4)], C,
        "Catmull-Rom colour spline (Watt §8.7.3 marble and flame colour maps).",
        "all x; clamped to [0, 1], NaN gives the first interior knot",
        "the hull of the knots, overshooting slightly"),
    plain(LinearSplineFloat, "linear_spline", &[value("x", F), float_knots(2)], F,
        "Piecewise-linear interpolation of evenly spaced knots over x in [0, 1].",
        "all x; clamped to [0, 1], NaN gives the first knot",
        "[min knot, max knot]"),
    plain(LinearSplineColor, "linear_spline", &[value("x", F), color_knots(2)], C,
        "Piecewise-linear colour ramp of evenly spaced knots over x in [0, 1].",
        "all x; clamped to [0, 1], NaN gives the first knot",
        "per component [min knot, max knot]"),
    lane_wise(Log2, "log2", P_X, F, L::Log2,
        "Base-2 logarithm.", "x > 0; log2(0) = -inf, x < 0 gives NaN (IEEE 754)", "all floats"),
    compwise(FmodF, "fmod", P_X_Y, F, L::Fmod,
        "Truncated remainder x - y * trunc(x / y), exactly (C fmod, OSL fmod; the sign follows x). For the floored GLSL form see mod.",
        "y != 0; y = 0 gives NaN",
        "(-abs(y), abs(y)), the sign of x"),
    compwise(FmodV2, "fmod", params!["x": V2, "y": V2], V2, L::Fmod,
        "Component-wise truncated remainder.",
        "components of y != 0; 0 gives NaN",
        "as fmod(float, float) per component"),
    compwise(FmodV3, "fmod", params!["x": V3, "y": V3], V3, L::Fmod,
        "Component-wise truncated remainder.",
        "components of y != 0; 0 gives NaN",
        "as fmod(float, float) per component"),
    compwise(FmodC, "fmod", params!["x": C, "y": C], C, L::Fmod,
        "Component-wise truncated remainder.",
        "components of y != 0; 0 gives NaN",
        "as fmod(float, float) per component"),
    plain(Vec3FromFloat, "vec3", params!["x": F], V3,
        "The vector (x, x, x).", "all", "all vec3"),
    plain(RgbFromFloat, "rgb", params!["x": F], C,
        "The grey (x, x, x).", "all; components outside [0, 1] are kept", "all colors"),
    plain(ClampI, "clamp", params!["x": I, "lo": I, "hi": I], I,
        "min(max(x, lo), hi) of integers.", "lo <= hi; otherwise the result is hi", "[lo, hi]"),
    plain(Noise1, "noise", params!["x": F], F,
        "1-D improved noise: noise(vec3(x, 0.5, 0.5)), pbrt's Noise(x) (off the lattice planes, so it is not 0 at integers).",
        "every finite x; a NaN or infinite input gives NaN",
        "[-1, 1]"),
    plain(UnsignedNoise1, "unoise", params!["x": F], F,
        "Unsigned 1-D noise 0.5 + 0.5 * noise(x): the convention of OSL's and RenderMan's noise.",
        "every finite x; a NaN or infinite input gives NaN",
        "[0, 1]"),
    plain(UnsignedNoise2, "unoise", params!["p": V2], F,
        "Unsigned noise 0.5 + 0.5 * noise(p) at (p.x, p.y, 0).",
        "every finite point; a NaN or infinite input gives NaN",
        "[0, 1], 0.5 at lattice points"),
    plain(UnsignedNoise3, "unoise", params!["p": V3], F,
        "Unsigned noise 0.5 + 0.5 * noise(p): OSL's and RenderMan's noise(p) convention on Perlin's 2002 noise.",
        "every finite point; a NaN or infinite input gives NaN",
        "[0, 1], 0.5 at lattice points"),
    plain(UnsignedNoise4, "unoise", params!["p": V3, "t": F], F,
        "Unsigned 4D noise 0.5 + 0.5 * noise(p, t).",
        "every finite point and time; a NaN or infinite input gives NaN",
        "[0, 1], 0.5 at lattice points"),
    filter_width(FilterWidthF, params!["x": F],
        "The footprint of x: how much x varies over the sample, by the footprint rule band-limited noise uses (SPEC.md, Antialiasing); 0 for a point sample or a value that does not depend on P. aastep, pulse, stripes and checker filter over it."),
    filter_width(FilterWidthV3, params!["p": V3],
        "The footprint of a point, the largest of its components' footprints: exactly the width turbulence(p) and fbm(p) band-limit by."),
    plain(DxF, "Dx", params!["x": F], F, DX_DOC, DERIV_DOMAIN, "all"),
    plain(DxV2, "Dx", params!["x": V2], V2, DX_DOC, DERIV_DOMAIN, "all"),
    plain(DxV3, "Dx", params!["x": V3], V3, DX_DOC, DERIV_DOMAIN, "all"),
    plain(DxC, "Dx", params!["x": C], C, DX_DOC, DERIV_DOMAIN, "all"),
    plain(DyF, "Dy", params!["x": F], F, DY_DOC, DERIV_DOMAIN, "all"),
    plain(DyV2, "Dy", params!["x": V2], V2, DY_DOC, DERIV_DOMAIN, "all"),
    plain(DyV3, "Dy", params!["x": V3], V3, DY_DOC, DERIV_DOMAIN, "all"),
    plain(DyC, "Dy", params!["x": C], C, DY_DOC, DERIV_DOMAIN, "all"),
    plain(CellF1V2, "cell_f1", CELL2, F, CELL_F1_DOC, CELL_DOMAIN, CELL_DISTANCE_RANGE),
    plain(CellF1V3, "cell_f1", CELL3, F, CELL_F1_DOC, CELL_DOMAIN, CELL_DISTANCE_RANGE),
    plain(CellF1V4, "cell_f1", CELL4, F, CELL_F1_DOC, CELL_DOMAIN, CELL_DISTANCE_RANGE),
    plain(CellF2V2, "cell_f2", CELL2, F, CELL_F2_DOC, CELL_DOMAIN, CELL_DISTANCE_RANGE),
    plain(CellF2V3, "cell_f2", CELL3, F, CELL_F2_DOC, CELL_DOMAIN, CELL_DISTANCE_RANGE),
    plain(CellF2V4, "cell_f2", CELL4, F, CELL_F2_DOC, CELL_DOMAIN, CELL_DISTANCE_RANGE),
    plain(CellEdgeV2, "cell_edge", CELL2, F, CELL_EDGE_DOC, CELL_DOMAIN, CELL_EDGE_RANGE),
    plain(CellEdgeV3, "cell_edge", CELL3, F, CELL_EDGE_DOC, CELL_DOMAIN, CELL_EDGE_RANGE),
    plain(CellEdgeV4, "cell_edge", CELL4, F, CELL_EDGE_DOC, CELL_DOMAIN, CELL_EDGE_RANGE),
    plain(CellIdV2, "cell_id", CELL2, F, CELL_ID_DOC, CELL_DOMAIN, "[0, 1)"),
    plain(CellIdV3, "cell_id", CELL3, F, CELL_ID_DOC, CELL_DOMAIN, "[0, 1)"),
    plain(CellIdV4, "cell_id", CELL4, F, CELL_ID_DOC, CELL_DOMAIN, "[0, 1)"),
    plain(CellPointV2, "cell_point", CELL2, V2, CELL_POINT_DOC, CELL_DOMAIN, CELL_POINT_RANGE),
    plain(CellPointV3, "cell_point", CELL3, V3, CELL_POINT_DOC, CELL_DOMAIN, CELL_POINT_RANGE),
    plain(CellPointV4, "cell_point", CELL4, V3,
        "The spatial part (x, y, z) of the nearest feature point in (p, t).",
        CELL_DOMAIN, CELL_POINT_RANGE),
    plain(PCellF1V2, "pcell_f1", PCELL2, F, PCELL_F1_DOC, PCELL_DOMAIN, CELL_DISTANCE_RANGE),
    plain(PCellF1V3, "pcell_f1", PCELL3, F, PCELL_F1_DOC, PCELL_DOMAIN, CELL_DISTANCE_RANGE),
    plain(PCellF1V4, "pcell_f1", PCELL4, F, PCELL_F1_DOC, PCELL_DOMAIN, CELL_DISTANCE_RANGE),
    plain(PCellF2V2, "pcell_f2", PCELL2, F, PCELL_F2_DOC, PCELL_DOMAIN, CELL_DISTANCE_RANGE),
    plain(PCellF2V3, "pcell_f2", PCELL3, F, PCELL_F2_DOC, PCELL_DOMAIN, CELL_DISTANCE_RANGE),
    plain(PCellF2V4, "pcell_f2", PCELL4, F, PCELL_F2_DOC, PCELL_DOMAIN, CELL_DISTANCE_RANGE),
    plain(PCellEdgeV2, "pcell_edge", PCELL2, F, PCELL_EDGE_DOC, PCELL_DOMAIN, CELL_EDGE_RANGE),
    plain(PCellEdgeV3, "pcell_edge", PCELL3, F, PCELL_EDGE_DOC, PCELL_DOMAIN, CELL_EDGE_RANGE),
    plain(PCellEdgeV4, "pcell_edge", PCELL4, F, PCELL_EDGE_DOC, PCELL_DOMAIN, CELL_EDGE_RANGE),
    plain(PCellIdV2, "pcell_id", PCELL2, F, PCELL_ID_DOC, PCELL_DOMAIN, "[0, 1)"),
    plain(PCellIdV3, "pcell_id", PCELL3, F, PCELL_ID_DOC, PCELL_DOMAIN, "[0, 1)"),
    plain(PCellIdV4, "pcell_id", PCELL4, F, PCELL_ID_DOC, PCELL_DOMAIN, "[0, 1)"),
    plain(PCellPointV2, "pcell_point", PCELL2, V2, PCELL_POINT_DOC, PCELL_DOMAIN, CELL_POINT_RANGE),
    plain(PCellPointV3, "pcell_point", PCELL3, V3, PCELL_POINT_DOC, PCELL_DOMAIN, CELL_POINT_RANGE),
    plain(PCellPointV4, "pcell_point", PCELL4, V3, PCELL_POINT_DOC, PCELL_DOMAIN, CELL_POINT_RANGE),
    plain(CellNoiseF, "cellnoise", params!["x": F], F, CELL_NOISE_DOC, CELL_NOISE_DOMAIN, "[0, 1)"),
    plain(CellNoiseV2, "cellnoise", params!["p": V2], F, CELL_NOISE_DOC, CELL_NOISE_DOMAIN, "[0, 1)"),
    plain(CellNoiseV3, "cellnoise", params!["p": V3], F, CELL_NOISE_DOC, CELL_NOISE_DOMAIN, "[0, 1)"),
    plain(CellNoiseV4, "cellnoise", params!["p": V3, "t": F], F, CELL_NOISE_DOC, CELL_NOISE_DOMAIN, "[0, 1)"),
    plain(HashF, "hash", params!["x": F], F, HASH_DOC, HASH_DOMAIN, "[0, 1)"),
    plain(HashV2, "hash", params!["p": V2], F, HASH_DOC, HASH_DOMAIN, "[0, 1)"),
    plain(HashV3, "hash", params!["p": V3], F, HASH_DOC, HASH_DOMAIN, "[0, 1)"),
    plain(HashV4, "hash", params!["p": V3, "t": F], F, HASH_DOC, HASH_DOMAIN, "[0, 1)"),
    controlled(Fbm3Controlled, "fbm", CONTROLLED,
        "fBm with controls: the signed sum gain^i noise(lacunarity^i p) over a fractional octave count (the last octave faded by its fraction); band-limited by the footprint of p.",
        "(-1/(1 - gain), 1/(1 - gain)) for gain in [0, 1)"),
    controlled(Turbulence3Controlled, "turbulence", CONTROLLED,
        "Turbulence with controls: the sum gain^i |noise(lacunarity^i p)| over a fractional octave count; band-limited by the footprint of p, dropped octaves replaced by their mean.",
        "[0, 1/(1 - gain)) for gain in [0, 1)"),
    controlled(Ridged3, "ridged", CONTROLLED_OFFSET,
        "Musgrave's ridged multifractal: s_i = w_i (offset - |noise(lacunarity^i p)|)^2 with w_0 = 1, w_i = clamp(2 s_(i-1), 0, 1), summed as gain^i s_i; fractional octaves and band-limiting as fbm. Mountains and veins: offset 1.",
        "[0, m/(1 - gain)), m = max(offset^2, (offset - 1)^2), for gain in [0, 1)"),
    controlled(Hybrid3, "hybrid", CONTROLLED_OFFSET,
        "Musgrave's hybrid multifractal: s_i = gain^i (noise(lacunarity^i p) + offset), summed with weights w_0 = 1, w_(i+1) = min(w_i, 1) s_i (smooth valleys, rough peaks); fractional octaves and band-limiting as fbm. Offset about 0.7.",
        "bounded for offset in [0, 1] and gain in [0, 1); 0.7 and 0.5 give about [0, 3)"),
    plain(PeriodicNoise2, "pnoise", params!["p": V2, "period": V2], F,
        PNOISE_DOC, PERIODIC_DOMAIN, "[-1, 1], 0 at lattice points"),
    plain(PeriodicNoise3, "pnoise", params!["p": V3, "period": V3], F,
        PNOISE_DOC, PERIODIC_DOMAIN, "[-1, 1], 0 at lattice points"),
    plain(PeriodicNoise4, "pnoise", params!["p": V3, "t": F, "period": V3, "tperiod": F], F,
        "Periodic 4D noise over (p, t) (OSL pnoise(p, t, pperiod, tperiod)); tperiod 0 animates a tile without repeating in time.",
        PERIODIC_DOMAIN, "[-1, 1], 0 at lattice points"),
    periodic_band_limited(PeriodicTurbulence3, "pturbulence", params!["p": V3, "period": V3],
        "Periodic band-limited turbulence: turbulence(p) with octave i on a lattice of period period * 2^i, so the sum repeats every period (RenderMan pturbulence).",
        "[0, 2)"),
    periodic_band_limited(PeriodicTurbulence4, "pturbulence", params!["p": V3, "t": F, "period": V3, "tperiod": F],
        "Periodic band-limited 4D turbulence over (p, t).", "[0, 2)"),
    plain(PeriodicTurbulence3Octaves, "pturbulence", params!["p": V3, "period": V3, "n_octaves": I], F,
        "Periodic unfiltered turbulence over i in 0..n_octaves.",
        PERIODIC_OCTAVES_DOMAIN, "[0, 2)"),
    plain(PeriodicTurbulence4Octaves, "pturbulence", params!["p": V3, "t": F, "period": V3, "tperiod": F, "n_octaves": I], F,
        "Periodic unfiltered 4D turbulence over i in 0..n_octaves.",
        PERIODIC_OCTAVES_DOMAIN, "[0, 2)"),
    periodic_band_limited(PeriodicFbm3, "pfbm", params!["p": V3, "period": V3],
        "Periodic band-limited fBm: fbm(p) with octave i on a lattice of period period * 2^i.",
        "(-2, 2)"),
    periodic_band_limited(PeriodicFbm4, "pfbm", params!["p": V3, "t": F, "period": V3, "tperiod": F],
        "Periodic band-limited 4D fBm over (p, t).", "(-2, 2)"),
    plain(PeriodicFbm3Octaves, "pfbm", params!["p": V3, "period": V3, "n_octaves": I], F,
        "Periodic unfiltered fBm over i in 0..n_octaves.",
        PERIODIC_OCTAVES_DOMAIN, "(-2, 2)"),
    plain(PeriodicFbm4Octaves, "pfbm", params!["p": V3, "t": F, "period": V3, "tperiod": F, "n_octaves": I], F,
        "Periodic unfiltered 4D fBm over i in 0..n_octaves.",
        PERIODIC_OCTAVES_DOMAIN, "(-2, 2)"),
];
