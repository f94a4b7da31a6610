//! The ONE table of builtin functions, shared by the checker, the VM and the
//! reference evaluator.
//!
//! Every overload has its own [`BuiltinId`] variant, so the checker resolves a
//! call to exactly one id and the VM and the evaluator implement each id with
//! an exhaustive `match id { ... }` in their own files (adding a builtin then
//! fails to compile until every consumer implements it). The signature data
//! (name, parameters, result, doc, domain, range) lives in [`BUILTINS`],
//! indexed by `BuiltinId as usize`; `lang/SPEC.md` is tested against it so
//! the reference cannot drift.

pub mod scalar;

use crate::types::Type;

/// The type a builtin parameter accepts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamType {
    /// One value of this type.
    Value(Type),
    /// A constant array literal of floats with at least this many elements.
    FloatArray { min_len: u32 },
    /// A constant array literal of colours with at least this many elements.
    ColorArray { min_len: u32 },
}

/// One parameter of a builtin: its name (for docs and diagnostics) and type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BuiltinParam {
    pub name: &'static str,
    pub ty: ParamType,
}

/// How a builtin uses the sample's footprint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Footprint {
    /// Pure function of its arguments.
    Ignored,
    /// Band-limited: the octave count is chosen from the footprint *of the
    /// first (point) argument*, which the VM propagates from the `footprint`
    /// global through the arithmetic that computed the point (see SPEC.md,
    /// "Band-limiting").
    BandLimitedByPoint,
}

/// The signature and documentation of one builtin overload.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BuiltinInfo {
    pub id: BuiltinId,
    /// The name the script calls (several ids share a name: overloads).
    pub name: &'static str,
    pub params: &'static [BuiltinParam],
    pub result: Type,
    /// When true, a `float` (or `int`) argument is broadcast to a vector
    /// parameter implicitly (`clamp(v, 0.0, 1.0)` with `v: vec3`). Otherwise
    /// only int→float applies to arguments.
    pub componentwise: bool,
    pub footprint: Footprint,
    pub doc: &'static str,
    /// The inputs for which the result is defined, and what happens outside.
    pub domain: &'static str,
    /// The set of results over the domain.
    pub range: &'static str,
}

impl BuiltinInfo {
    /// `name(p: type, ...) -> type`, as SPEC.md and diagnostics print it.
    pub fn signature(&self) -> String {
        let params: Vec<String> = self
            .params
            .iter()
            .map(|p| format!("{}: {}", p.name, param_type_name(p.ty)))
            .collect();
        format!("{}({}) -> {}", self.name, params.join(", "), self.result)
    }
}

/// How a parameter type is written in signatures.
pub fn param_type_name(ty: ParamType) -> String {
    match ty {
        ParamType::Value(t) => t.to_string(),
        ParamType::FloatArray { min_len } => format!("[float; >= {min_len}]"),
        ParamType::ColorArray { min_len } => format!("[color; >= {min_len}]"),
    }
}

/// One variant per builtin overload. The discriminant indexes [`BUILTINS`].
/// Suffixes name the overload: `F` float, `V2` vec2, `V3` vec3, `C` color,
/// `3`/`4` the noise dimension (4 = space + time), `Octaves` an explicit
/// octave count (exact, unfiltered sum).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum BuiltinId {
    // Trigonometric and exponential functions of one float.
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Atan2,
    Sqrt,
    Exp,
    Log,
    Pow,
    // Component-wise functions over float, vec2, vec3 and color.
    AbsF,
    AbsV2,
    AbsV3,
    AbsC,
    FloorF,
    FloorV2,
    FloorV3,
    FloorC,
    CeilF,
    CeilV2,
    CeilV3,
    CeilC,
    FractF,
    FractV2,
    FractV3,
    FractC,
    SignF,
    SignV2,
    SignV3,
    SignC,
    ModF,
    ModV2,
    ModV3,
    ModC,
    MinF,
    MinV2,
    MinV3,
    MinC,
    MaxF,
    MaxV2,
    MaxV3,
    MaxC,
    ClampF,
    ClampV2,
    ClampV3,
    ClampC,
    MixF,
    MixV2,
    MixV3,
    MixC,
    Step,
    Smoothstep,
    // Integer helpers.
    AbsI,
    MinI,
    MaxI,
    IntFromFloat,
    // Geometry.
    DotV2,
    DotV3,
    Cross,
    LengthV2,
    LengthV3,
    NormalizeV2,
    NormalizeV3,
    DistanceV2,
    DistanceV3,
    Reflect,
    // Constructors and conversions.
    Vec2,
    Vec3,
    Rgb,
    Vec3FromColor,
    ColorFromVec3,
    Luminance,
    // Gradient noise (Perlin 2002 improved noise) and value noise.
    Noise2,
    Noise3,
    Noise4,
    ValueNoise2,
    ValueNoise3,
    ValueNoise4,
    // Fractal sums (Watt §8.7.2).
    Turbulence3,
    Turbulence4,
    Turbulence3Octaves,
    Turbulence4Octaves,
    Fbm3,
    Fbm4,
    Fbm3Octaves,
    Fbm4Octaves,
    // Splines over constant knot arrays.
    SplineFloat,
    SplineColor,
    LinearSplineFloat,
    LinearSplineColor,
}

const fn value(name: &'static str, ty: Type) -> BuiltinParam {
    BuiltinParam {
        name,
        ty: ParamType::Value(ty),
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

/// A builtin of the plain (non-componentwise, footprint-free) kind.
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
        doc,
        domain,
        range,
    }
}

/// A component-wise builtin: scalars broadcast to its vector parameters.
const fn compwise(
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
        componentwise: true,
        footprint: Footprint::Ignored,
        doc,
        domain,
        range,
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
        id,
        name,
        params,
        result: F,
        componentwise: false,
        footprint: Footprint::BandLimitedByPoint,
        doc,
        domain: "every finite point and time; a NaN or infinite input gives NaN",
        range,
    }
}

const ANY_FINITE: &str = "all finite x; NaN in, NaN out";
const COMPONENTWISE_ANY: &str = "all finite components; applied to each component";

use BuiltinId::*;

/// The builtin table, indexed by `BuiltinId as usize`.
pub static BUILTINS: &[BuiltinInfo] = &[
    plain(
        Sin,
        "sin",
        P_X,
        F,
        "Sine of x radians.",
        ANY_FINITE,
        "[-1, 1]",
    ),
    plain(
        Cos,
        "cos",
        P_X,
        F,
        "Cosine of x radians.",
        ANY_FINITE,
        "[-1, 1]",
    ),
    plain(
        Tan,
        "tan",
        P_X,
        F,
        "Tangent of x radians.",
        ANY_FINITE,
        "all floats",
    ),
    plain(
        Asin,
        "asin",
        P_X,
        F,
        "Arc sine, in radians.",
        "x in [-1, 1]; outside: NaN (IEEE 754)",
        "[-pi/2, pi/2]",
    ),
    plain(
        Acos,
        "acos",
        P_X,
        F,
        "Arc cosine, in radians.",
        "x in [-1, 1]; outside: NaN (IEEE 754)",
        "[0, pi]",
    ),
    plain(
        Atan,
        "atan",
        P_X,
        F,
        "Arc tangent, in radians.",
        ANY_FINITE,
        "(-pi/2, pi/2)",
    ),
    plain(
        Atan2,
        "atan2",
        P_Y_X,
        F,
        "Angle of the point (x, y) from the +x axis, in radians (y first, as in C).",
        "all (y, x); atan2(0, 0) = 0",
        "[-pi, pi]",
    ),
    plain(
        Sqrt,
        "sqrt",
        P_X,
        F,
        "Square root.",
        "x >= 0; x < 0 gives NaN (IEEE 754)",
        "[0, inf)",
    ),
    plain(
        Exp,
        "exp",
        P_X,
        F,
        "e raised to x.",
        "all x; overflows to +inf above about 709 (f64) or 88 (f32)",
        "[0, inf]",
    ),
    plain(
        Log,
        "log",
        P_X,
        F,
        "Natural logarithm.",
        "x > 0; log(0) = -inf, x < 0 gives NaN (IEEE 754)",
        "all floats",
    ),
    plain(
        Pow,
        "pow",
        P_X_Y,
        F,
        "x raised to y.",
        "x > 0, or x = 0 with y > 0, or integral y; otherwise NaN (IEEE 754 pow)",
        "all floats",
    ),
    compwise(
        AbsF,
        "abs",
        P_X,
        F,
        "Absolute value.",
        ANY_FINITE,
        "[0, inf)",
    ),
    compwise(
        AbsV2,
        "abs",
        params!["x": V2],
        V2,
        "Component-wise absolute value.",
        COMPONENTWISE_ANY,
        "components >= 0",
    ),
    compwise(
        AbsV3,
        "abs",
        params!["x": V3],
        V3,
        "Component-wise absolute value.",
        COMPONENTWISE_ANY,
        "components >= 0",
    ),
    compwise(
        AbsC,
        "abs",
        params!["x": C],
        C,
        "Component-wise absolute value.",
        COMPONENTWISE_ANY,
        "components >= 0",
    ),
    compwise(
        FloorF,
        "floor",
        P_X,
        F,
        "Largest integer value <= x.",
        ANY_FINITE,
        "integral floats",
    ),
    compwise(
        FloorV2,
        "floor",
        params!["x": V2],
        V2,
        "Component-wise floor.",
        COMPONENTWISE_ANY,
        "integral components",
    ),
    compwise(
        FloorV3,
        "floor",
        params!["x": V3],
        V3,
        "Component-wise floor.",
        COMPONENTWISE_ANY,
        "integral components",
    ),
    compwise(
        FloorC,
        "floor",
        params!["x": C],
        C,
        "Component-wise floor.",
        COMPONENTWISE_ANY,
        "integral components",
    ),
    compwise(
        CeilF,
        "ceil",
        P_X,
        F,
        "Smallest integer value >= x.",
        ANY_FINITE,
        "integral floats",
    ),
    compwise(
        CeilV2,
        "ceil",
        params!["x": V2],
        V2,
        "Component-wise ceiling.",
        COMPONENTWISE_ANY,
        "integral components",
    ),
    compwise(
        CeilV3,
        "ceil",
        params!["x": V3],
        V3,
        "Component-wise ceiling.",
        COMPONENTWISE_ANY,
        "integral components",
    ),
    compwise(
        CeilC,
        "ceil",
        params!["x": C],
        C,
        "Component-wise ceiling.",
        COMPONENTWISE_ANY,
        "integral components",
    ),
    compwise(
        FractF,
        "fract",
        P_X,
        F,
        "x - floor(x).",
        ANY_FINITE,
        "[0, 1)",
    ),
    compwise(
        FractV2,
        "fract",
        params!["x": V2],
        V2,
        "Component-wise x - floor(x).",
        COMPONENTWISE_ANY,
        "components in [0, 1)",
    ),
    compwise(
        FractV3,
        "fract",
        params!["x": V3],
        V3,
        "Component-wise x - floor(x).",
        COMPONENTWISE_ANY,
        "components in [0, 1)",
    ),
    compwise(
        FractC,
        "fract",
        params!["x": C],
        C,
        "Component-wise x - floor(x).",
        COMPONENTWISE_ANY,
        "components in [0, 1)",
    ),
    compwise(
        SignF,
        "sign",
        P_X,
        F,
        "-1 for x < 0, 0 for x = 0, 1 for x > 0.",
        "all x; sign(NaN) = 0",
        "{-1, 0, 1}",
    ),
    compwise(
        SignV2,
        "sign",
        params!["x": V2],
        V2,
        "Component-wise sign.",
        COMPONENTWISE_ANY,
        "components in {-1, 0, 1}",
    ),
    compwise(
        SignV3,
        "sign",
        params!["x": V3],
        V3,
        "Component-wise sign.",
        COMPONENTWISE_ANY,
        "components in {-1, 0, 1}",
    ),
    compwise(
        SignC,
        "sign",
        params!["x": C],
        C,
        "Component-wise sign.",
        COMPONENTWISE_ANY,
        "components in {-1, 0, 1}",
    ),
    compwise(
        ModF,
        "mod",
        P_X_Y,
        F,
        "Floored modulo x - y * floor(x / y) (GLSL mod; the sign follows y).",
        "y != 0; y = 0 gives NaN",
        "[0, y) for y > 0, (y, 0] for y < 0",
    ),
    compwise(
        ModV2,
        "mod",
        params!["x": V2, "y": V2],
        V2,
        "Component-wise floored modulo.",
        "components of y != 0; 0 gives NaN",
        "as mod(float, float) per component",
    ),
    compwise(
        ModV3,
        "mod",
        params!["x": V3, "y": V3],
        V3,
        "Component-wise floored modulo.",
        "components of y != 0; 0 gives NaN",
        "as mod(float, float) per component",
    ),
    compwise(
        ModC,
        "mod",
        params!["x": C, "y": C],
        C,
        "Component-wise floored modulo.",
        "components of y != 0; 0 gives NaN",
        "as mod(float, float) per component",
    ),
    compwise(
        MinF,
        "min",
        P_X_Y,
        F,
        "The smaller of x and y.",
        "all; if one is NaN the other is returned",
        "{x, y}",
    ),
    compwise(
        MinV2,
        "min",
        params!["x": V2, "y": V2],
        V2,
        "Component-wise minimum.",
        COMPONENTWISE_ANY,
        "per component {x, y}",
    ),
    compwise(
        MinV3,
        "min",
        params!["x": V3, "y": V3],
        V3,
        "Component-wise minimum.",
        COMPONENTWISE_ANY,
        "per component {x, y}",
    ),
    compwise(
        MinC,
        "min",
        params!["x": C, "y": C],
        C,
        "Component-wise minimum.",
        COMPONENTWISE_ANY,
        "per component {x, y}",
    ),
    compwise(
        MaxF,
        "max",
        P_X_Y,
        F,
        "The larger of x and y.",
        "all; if one is NaN the other is returned",
        "{x, y}",
    ),
    compwise(
        MaxV2,
        "max",
        params!["x": V2, "y": V2],
        V2,
        "Component-wise maximum.",
        COMPONENTWISE_ANY,
        "per component {x, y}",
    ),
    compwise(
        MaxV3,
        "max",
        params!["x": V3, "y": V3],
        V3,
        "Component-wise maximum.",
        COMPONENTWISE_ANY,
        "per component {x, y}",
    ),
    compwise(
        MaxC,
        "max",
        params!["x": C, "y": C],
        C,
        "Component-wise maximum.",
        COMPONENTWISE_ANY,
        "per component {x, y}",
    ),
    compwise(
        ClampF,
        "clamp",
        params!["x": F, "lo": F, "hi": F],
        F,
        "min(max(x, lo), hi).",
        "lo <= hi; otherwise the result is hi",
        "[lo, hi]",
    ),
    compwise(
        ClampV2,
        "clamp",
        params!["x": V2, "lo": V2, "hi": V2],
        V2,
        "Component-wise clamp.",
        "lo <= hi per component",
        "per component [lo, hi]",
    ),
    compwise(
        ClampV3,
        "clamp",
        params!["x": V3, "lo": V3, "hi": V3],
        V3,
        "Component-wise clamp.",
        "lo <= hi per component",
        "per component [lo, hi]",
    ),
    compwise(
        ClampC,
        "clamp",
        params!["x": C, "lo": C, "hi": C],
        C,
        "Component-wise clamp.",
        "lo <= hi per component",
        "per component [lo, hi]",
    ),
    compwise(
        MixF,
        "mix",
        params!["a": F, "b": F, "t": F],
        F,
        "Linear interpolation a * (1 - t) + b * t.",
        "all; t outside [0, 1] extrapolates",
        "all floats",
    ),
    compwise(
        MixV2,
        "mix",
        params!["a": V2, "b": V2, "t": F],
        V2,
        "Linear interpolation a * (1 - t) + b * t.",
        "all; t outside [0, 1] extrapolates",
        "all vec2",
    ),
    compwise(
        MixV3,
        "mix",
        params!["a": V3, "b": V3, "t": F],
        V3,
        "Linear interpolation a * (1 - t) + b * t.",
        "all; t outside [0, 1] extrapolates",
        "all vec3",
    ),
    compwise(
        MixC,
        "mix",
        params!["a": C, "b": C, "t": F],
        C,
        "Linear interpolation a * (1 - t) + b * t.",
        "all; t outside [0, 1] extrapolates",
        "all colors",
    ),
    plain(
        Step,
        "step",
        params!["edge": F, "x": F],
        F,
        "0 for x < edge, else 1.",
        "all",
        "{0, 1}",
    ),
    plain(
        Smoothstep,
        "smoothstep",
        params!["e0": F, "e1": F, "x": F],
        F,
        "Hermite 3t^2 - 2t^3 of t = clamp((x - e0) / (e1 - e0), 0, 1).",
        "e0 != e1; e0 = e1 gives step(e0, x)",
        "[0, 1]",
    ),
    plain(
        AbsI,
        "abs",
        params!["x": I],
        I,
        "Absolute value of an integer.",
        "all; abs of the most negative int wraps to itself",
        "[0, max int]",
    ),
    plain(
        MinI,
        "min",
        params!["x": I, "y": I],
        I,
        "The smaller integer.",
        "all",
        "{x, y}",
    ),
    plain(
        MaxI,
        "max",
        params!["x": I, "y": I],
        I,
        "The larger integer.",
        "all",
        "{x, y}",
    ),
    plain(
        IntFromFloat,
        "int",
        P_X,
        I,
        "x truncated toward zero.",
        "all; saturates at the int range, NaN gives 0",
        "all ints",
    ),
    plain(
        DotV2,
        "dot",
        params!["a": V2, "b": V2],
        F,
        "Dot product.",
        "all",
        "all floats",
    ),
    plain(
        DotV3,
        "dot",
        params!["a": V3, "b": V3],
        F,
        "Dot product.",
        "all",
        "all floats",
    ),
    plain(
        Cross,
        "cross",
        params!["a": V3, "b": V3],
        V3,
        "Cross product a x b (right-handed).",
        "all",
        "all vec3",
    ),
    plain(
        LengthV2,
        "length",
        params!["v": V2],
        F,
        "Euclidean length.",
        "all",
        "[0, inf)",
    ),
    plain(
        LengthV3,
        "length",
        params!["v": V3],
        F,
        "Euclidean length.",
        "all",
        "[0, inf)",
    ),
    plain(
        NormalizeV2,
        "normalize",
        params!["v": V2],
        V2,
        "v / length(v).",
        "length(v) > 0; the zero vector gives the zero vector",
        "unit vectors and 0",
    ),
    plain(
        NormalizeV3,
        "normalize",
        params!["v": V3],
        V3,
        "v / length(v).",
        "length(v) > 0; the zero vector gives the zero vector",
        "unit vectors and 0",
    ),
    plain(
        DistanceV2,
        "distance",
        params!["a": V2, "b": V2],
        F,
        "length(a - b).",
        "all",
        "[0, inf)",
    ),
    plain(
        DistanceV3,
        "distance",
        params!["a": V3, "b": V3],
        F,
        "length(a - b).",
        "all",
        "[0, inf)",
    ),
    plain(
        Reflect,
        "reflect",
        params!["i": V3, "n": V3],
        V3,
        "i - 2 dot(n, i) n: the mirror direction of i about the unit normal n (Watt §7.1).",
        "n of unit length for a true reflection",
        "all vec3",
    ),
    plain(
        Vec2,
        "vec2",
        params!["x": F, "y": F],
        V2,
        "The vector (x, y).",
        "all",
        "all vec2",
    ),
    plain(
        Vec3,
        "vec3",
        params!["x": F, "y": F, "z": F],
        V3,
        "The vector (x, y, z).",
        "all",
        "all vec3",
    ),
    plain(
        Rgb,
        "rgb",
        params!["r": F, "g": F, "b": F],
        C,
        "The linear RGB colour (r, g, b).",
        "all; components outside [0, 1] are kept",
        "all colors",
    ),
    plain(
        Vec3FromColor,
        "vec3",
        params!["c": C],
        V3,
        "The colour's (r, g, b) as a vector (x, y, z).",
        "all",
        "all vec3",
    ),
    plain(
        ColorFromVec3,
        "rgb",
        params!["v": V3],
        C,
        "The vector's (x, y, z) as a colour (r, g, b).",
        "all",
        "all colors",
    ),
    plain(
        Luminance,
        "luminance",
        params!["c": C],
        F,
        "Rec. 709 luminance 0.2126 r + 0.7152 g + 0.0722 b.",
        "all",
        "[0, 1] for colours in [0, 1]",
    ),
    plain(
        Noise2,
        "noise",
        params!["p": V2],
        F,
        "Perlin's 2002 improved gradient noise at (p.x, p.y, 0).",
        "every finite point; the lattice wraps modulo 256; a NaN or infinite input gives NaN",
        "[-1, 1], 0 at lattice points",
    ),
    plain(
        Noise3,
        "noise",
        params!["p": V3],
        F,
        "Perlin's 2002 improved gradient noise (Watt §8.7.1), bit-for-bit the reference in f64.",
        "every finite point; the lattice wraps modulo 256; a NaN or infinite input gives NaN",
        "[-1, 1], 0 at lattice points",
    ),
    plain(
        Noise4,
        "noise",
        params!["p": V3, "t": F],
        F,
        "4D extension of improved noise over (p, t), for animation.",
        "every finite point and time; a NaN or infinite input gives NaN",
        "[-1, 1], 0 at lattice points",
    ),
    plain(
        ValueNoise2,
        "vnoise",
        params!["p": V2],
        F,
        "Value lattice noise with cubic interpolation at (p.x, p.y, 0) (Watt §8.7.1).",
        "every finite point; a NaN or infinite input gives NaN",
        "[-1, 1]",
    ),
    plain(
        ValueNoise3,
        "vnoise",
        params!["p": V3],
        F,
        "Value lattice noise with cubic interpolation (Watt §8.7.1).",
        "every finite point; a NaN or infinite input gives NaN",
        "[-1, 1]",
    ),
    plain(
        ValueNoise4,
        "vnoise",
        params!["p": V3, "t": F],
        F,
        "Value lattice noise over (p, t) with cubic interpolation.",
        "every finite point and time; a NaN or infinite input gives NaN",
        "[-1, 1]",
    ),
    band_limited(
        Turbulence3,
        "turbulence",
        params!["p": V3],
        "Band-limited turbulence sum |noise(2^i p)| / 2^i (Watt §8.7.2), octaves chosen from the footprint of p; dropped octaves are replaced by their mean.",
        "[0, 2)",
    ),
    band_limited(
        Turbulence4,
        "turbulence",
        params!["p": V3, "t": F],
        "Band-limited 4D turbulence sum |noise(2^i p, 2^i t)| / 2^i, octaves from the footprint of p.",
        "[0, 2)",
    ),
    plain(
        Turbulence3Octaves,
        "turbulence",
        params!["p": V3, "n_octaves": I],
        F,
        "Exact unfiltered turbulence sum over i in 0..n_octaves.",
        "n_octaves clamped to [0, 32]; non-finite p gives 0",
        "[0, 2)",
    ),
    plain(
        Turbulence4Octaves,
        "turbulence",
        params!["p": V3, "t": F, "n_octaves": I],
        F,
        "Exact unfiltered 4D turbulence sum over i in 0..n_octaves.",
        "n_octaves clamped to [0, 32]; a NaN or infinite input gives NaN",
        "[0, 2)",
    ),
    band_limited(
        Fbm3,
        "fbm",
        params!["p": V3],
        "Band-limited fractional Brownian motion: the signed sum noise(2^i p) / 2^i, octaves from the footprint of p.",
        "(-2, 2)",
    ),
    band_limited(
        Fbm4,
        "fbm",
        params!["p": V3, "t": F],
        "Band-limited 4D fBm: the signed sum noise(2^i p, 2^i t) / 2^i.",
        "(-2, 2)",
    ),
    plain(
        Fbm3Octaves,
        "fbm",
        params!["p": V3, "n_octaves": I],
        F,
        "Exact unfiltered fBm over i in 0..n_octaves.",
        "n_octaves clamped to [0, 32]; non-finite p gives 0",
        "(-2, 2)",
    ),
    plain(
        Fbm4Octaves,
        "fbm",
        params!["p": V3, "t": F, "n_octaves": I],
        F,
        "Exact unfiltered 4D fBm over i in 0..n_octaves.",
        "n_octaves clamped to [0, 32]; a NaN or infinite input gives NaN",
        "(-2, 2)",
    ),
    plain(
        SplineFloat,
        "spline",
        &[
            value("x", F),
            BuiltinParam {
                name: "knots",
                ty: ParamType::FloatArray { min_len: 4 },
            },
        ],
        F,
        "Catmull-Rom spline through the knots, x in [0, 1] spanning the second to the next-to-last knot; the first and last knots are tangent controls (RenderMan spline).",
        "all x; clamped to [0, 1], NaN gives the first interior knot",
        "the hull of the knots, overshooting slightly",
    ),
    plain(
        SplineColor,
        "spline",
        &[
            value("x", F),
            BuiltinParam {
                name: "knots",
                ty: ParamType::ColorArray { min_len: 4 },
            },
        ],
        C,
        "Catmull-Rom colour spline (Watt §8.7.3 marble and flame colour maps).",
        "all x; clamped to [0, 1], NaN gives the first interior knot",
        "the hull of the knots, overshooting slightly",
    ),
    plain(
        LinearSplineFloat,
        "linear_spline",
        &[
            value("x", F),
            BuiltinParam {
                name: "knots",
                ty: ParamType::FloatArray { min_len: 2 },
            },
        ],
        F,
        "Piecewise-linear interpolation of evenly spaced knots over x in [0, 1].",
        "all x; clamped to [0, 1], NaN gives the first knot",
        "[min knot, max knot]",
    ),
    plain(
        LinearSplineColor,
        "linear_spline",
        &[
            value("x", F),
            BuiltinParam {
                name: "knots",
                ty: ParamType::ColorArray { min_len: 2 },
            },
        ],
        C,
        "Piecewise-linear colour ramp of evenly spaced knots over x in [0, 1].",
        "all x; clamped to [0, 1], NaN gives the first knot",
        "per component [min knot, max knot]",
    ),
];

impl BuiltinId {
    /// Every builtin id, in table order.
    pub fn all() -> impl Iterator<Item = BuiltinId> {
        BUILTINS.iter().map(|info| info.id)
    }

    /// The signature and documentation of this overload.
    pub fn info(self) -> &'static BuiltinInfo {
        &BUILTINS[self as usize]
    }

    pub fn name(self) -> &'static str {
        self.info().name
    }
}

/// All overloads of a name, in table order (empty when the name is unknown).
pub fn overloads(name: &str) -> impl Iterator<Item = &'static BuiltinInfo> + '_ {
    BUILTINS.iter().filter(move |info| info.name == name)
}

/// The distinct builtin names, in table order.
pub fn names() -> Vec<&'static str> {
    let mut seen: Vec<&'static str> = Vec::new();
    for info in BUILTINS {
        if !seen.contains(&info.name) {
            seen.push(info.name);
        }
    }
    seen
}

/// The builtin table as Markdown rows, for `lang/SPEC.md` §7 (a test keeps
/// the two identical).
pub fn markdown_table() -> String {
    let mut out =
        String::from("| signature | ✓ | description | domain | range |\n|---|---|---|---|---|\n");
    for info in BUILTINS {
        let band_limited = match info.footprint {
            Footprint::BandLimitedByPoint => " Band-limited by the footprint of `p`.",
            Footprint::Ignored => "",
        };
        let row = format!(
            "| `{}` | {} | {}{} | {} | {} |\n",
            info.signature(),
            if info.componentwise { "✓" } else { "" },
            info.doc,
            band_limited,
            info.domain,
            info.range
        );
        out.push_str(&row.replace("||", "\\|\\|"));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_indexed_by_id() {
        for (index, info) in BUILTINS.iter().enumerate() {
            assert_eq!(info.id as usize, index, "{:?} is out of place", info.id);
        }
        assert_eq!(BUILTINS.len(), LinearSplineColor as usize + 1);
    }

    #[test]
    fn overloads_of_one_name_differ_in_parameter_types() {
        for (i, a) in BUILTINS.iter().enumerate() {
            for b in &BUILTINS[i + 1..] {
                if a.name == b.name {
                    let a_types: Vec<ParamType> = a.params.iter().map(|p| p.ty).collect();
                    let b_types: Vec<ParamType> = b.params.iter().map(|p| p.ty).collect();
                    assert_ne!(a_types, b_types, "{:?} and {:?} clash", a.id, b.id);
                }
            }
        }
    }
}
