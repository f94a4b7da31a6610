//! What the builtin table says about one overload: its id, parameters,
//! result, how it uses the footprint, its lane intrinsic and its
//! documentation.

use crate::lanes::Intrinsic;
use crate::types::Type;

/// Explicit octave counts (`turbulence(p, n_octaves)` and its siblings) are
/// clamped to `[0, MAX_EXPLICIT_OCTAVES]`, by the lowering and the scalar
/// evaluator alike (SPEC.md §7 states the bound). Octave i adds at most
/// about 2^-i, below an f32 sum's precision from octave 24 on, so the cap
/// loses nothing visible and bounds what one call can cost.
pub const MAX_EXPLICIT_OCTAVES: i32 = 32;

/// The octave cap of the band-limited `turbulence(p)` and `fbm(p)`: what a
/// point sample (footprint 0) sums, read by the lowering and the evaluator.
pub const BAND_LIMITED_MAX_OCTAVES: u32 = 8;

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
    /// The result *is* the footprint of the argument, by the same rule.
    FootprintOfArgument,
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
    /// When set, the builtin is this intrinsic applied lane by lane (a
    /// vector argument per component, a scalar one broadcast to every
    /// lane). The lowering and the scalar evaluator both read this column,
    /// so the two cannot map an overload to different intrinsics.
    pub lane_intrinsic: Option<Intrinsic>,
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

/// One variant per builtin overload. The discriminant indexes the table
/// (`BUILTINS`, in `table.rs`).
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
    // Small builtins a port from C, GLSL or OSL expects.
    Log2,
    FmodF,
    FmodV2,
    FmodV3,
    FmodC,
    Vec3FromFloat,
    RgbFromFloat,
    ClampI,
    // Noise conventions of other shading languages: 1-D and unsigned noise.
    Noise1,
    UnsignedNoise1,
    UnsignedNoise2,
    UnsignedNoise3,
    UnsignedNoise4,
    // Antialiasing: the footprint of any value (OSL's filterwidth).
    FilterWidthF,
    FilterWidthV3,
    // Per-axis screen derivatives (OSL's and RSL's Dx, Dy).
    DxF,
    DxV2,
    DxV3,
    DxC,
    DyF,
    DyV2,
    DyV3,
    DyC,
    // Cellular noise (Worley 1996) over vec2, vec3 and (vec3, t): F1, F2,
    // F2 - F1, the nearest cell's id and its feature point; then OSL's
    // cellnoise and hash over float, vec2, vec3 and (vec3, t).
    CellF1V2,
    CellF1V3,
    CellF1V4,
    CellF2V2,
    CellF2V3,
    CellF2V4,
    CellEdgeV2,
    CellEdgeV3,
    CellEdgeV4,
    CellIdV2,
    CellIdV3,
    CellIdV4,
    CellPointV2,
    CellPointV3,
    CellPointV4,
    // The periodic forms (cells wrapped modulo an integer period per axis),
    // as RenderMan's and OSL's pnoise: (p, period, jitter, metric).
    PCellF1V2,
    PCellF1V3,
    PCellF1V4,
    PCellF2V2,
    PCellF2V3,
    PCellF2V4,
    PCellEdgeV2,
    PCellEdgeV3,
    PCellEdgeV4,
    PCellIdV2,
    PCellIdV3,
    PCellIdV4,
    PCellPointV2,
    PCellPointV3,
    PCellPointV4,
    CellNoiseF,
    CellNoiseV2,
    CellNoiseV3,
    CellNoiseV4,
    HashF,
    HashV2,
    HashV3,
    HashV4,
    // Fractal sums with per-sample octaves, lacunarity and gain
    // (band-limited by the footprint of p).
    Fbm3Controlled,
    Turbulence3Controlled,
    Ridged3,
    Hybrid3,
    PeriodicNoise2,
    PeriodicNoise3,
    PeriodicNoise4,
    PeriodicTurbulence3,
    PeriodicTurbulence4,
    PeriodicTurbulence3Octaves,
    PeriodicTurbulence4Octaves,
    PeriodicFbm3,
    PeriodicFbm4,
    PeriodicFbm3Octaves,
    PeriodicFbm4Octaves,
}
