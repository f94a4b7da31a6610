//! The numeric heart of texl: lattice noise, turbulence / fBm and splines.
//!
//! **Invariant:** this module knows nothing of the language; it depends on
//! nothing else in the crate.
//!
//! Everything is generic over [`Real`] (`f32`, `f64`) and offered in a
//! scalar form and a batch form over structure-of-arrays slices (`*_batch`),
//! which the VM calls per instruction. Batch results equal the scalar ones
//! bit for bit on every dispatch path (AVX2, SSE4.1, portable).
//!
//! - Lattice: Perlin's permutation ([`PERLIN_PERMUTATION`]), index
//!   `floor(x) mod 256` with a true floor for every finite input; or the
//!   long lattice ([`NoiseLattice::Long`]: the cell mod 2^32 hashed, period
//!   2^32 per axis) for every basis and fractal (`_on` forms,
//!   [`FractalParams::lattice`]).
//! - Gradient noise: [`improved_noise3`] (Perlin 2002, exact), [`improved_noise4`]
//!   (32 hypercube-edge gradients), cubic-fade variants.
//! - Value noise: [`value_noise3_linear`], [`value_noise3_cubic`] (Watt §8.7.1),
//!   [`value_noise4_linear`].
//! - Fractals: [`turbulence3`], [`fbm3`], 4D forms, band-limited forms
//!   (Watt §8.7.2, pbrt's octave clamp); see [`fractal`] for the formulas.
//! - Analytic gradients of all of the above ([`analytic_gradient`]): value
//!   and partials from one lattice pass, for automatic-differentiation bump.
//!   Each kernel is written once, generic over what it interpolates (a
//!   plain number or a dual number, `interpolant.rs`), so the value and its
//!   derivative cannot drift apart.
//! - Split evaluation ([`split`]): every basis and fractal at a point
//!   given as an exact f64 origin ([`ExactCoordinate`]) plus an offset in
//!   the lane precision, the lattice cell from the origin and the fraction
//!   from the offset, so f32 keeps its accuracy at any distance (scalar,
//!   gradient and batch forms).
//! - Controlled fractals ([`controlled_fractal3`]): fBm, turbulence,
//!   ridged and hybrid multifractals with per-sample lacunarity, gain and
//!   a fractional octave count, band-limited.
//! - Periodic forms ([`periodic_noise3`], [`periodic_fractal3`], 4D forms;
//!   `periodic.rs`): RenderMan's and OSL's `pnoise`/`pturbulence`/`pfbm`,
//!   an integer period per axis, every octave periodic; analytic partials
//!   and batch forms.
//! - Cellular noise ([`cellular`], Worley 1996): F1, F2, cell ids and
//!   feature points under three metrics, 2D to 4D, with partials; a batch
//!   form for 3D; OSL's [`cell_noise`] and [`point_hash`].
//! - Splines: [`spline_catmull_rom`], [`spline_linear`] and colour forms;
//!   batch forms over one knot array ([`spline_catmull_rom_batch`],
//!   [`spline_linear_batch`]).
//!
//! Non-finite inputs: a NaN or ±∞ coordinate gives NaN from every noise and
//! fractal function (IEEE propagation; `x − floor(x)` is NaN); a finite
//! input never gives NaN. Footprint rules are in [`fractal`].

pub mod analytic_gradient;
mod basis;
#[macro_use]
mod batch;
mod cellular;
#[cfg(target_arch = "x86_64")]
mod cellular_x86;
pub mod fractal;
mod gradient;
mod interpolant;
mod lattice;
mod multifractal;
mod periodic;
mod real;
#[cfg(target_arch = "x86_64")]
mod simd_x86;
mod spline;
#[cfg(target_arch = "x86_64")]
mod spline_x86;
pub mod split;
mod value;

pub use analytic_gradient::{
    basis_noise3_on_with_gradient, basis_noise3_with_gradient, basis_noise4_on_with_gradient,
    basis_noise4_with_gradient, fbm3_bandlimited_with_gradient, fbm3_with_gradient,
    fbm4_bandlimited_with_gradient, fbm4_with_gradient, fractal3_with_gradient_batch,
    gradient_noise3_cubic_fade_with_gradient, gradient_noise4_cubic_fade_with_gradient,
    improved_noise3_with_gradient, improved_noise3_with_gradient_batch,
    improved_noise4_with_gradient, spline_catmull_rom_dt, spline_linear_dt,
    turbulence3_bandlimited_with_gradient, turbulence3_with_gradient,
    turbulence4_bandlimited_with_gradient, turbulence4_with_gradient,
    value_noise3_cubic_with_gradient, value_noise3_linear_with_gradient,
    value_noise4_linear_with_gradient,
};
pub use basis::{NoiseBasis, basis_noise3, basis_noise3_on, basis_noise4, basis_noise4_on};
/// Test hook: force a batch dispatch path (tests/noise_batch.rs).
#[doc(hidden)]
pub use batch::{BatchDispatchPath, force_batch_dispatch_path};
pub use batch::{
    CHUNK_LANES, basis_noise3_batch, basis_noise3_on_batch, basis_noise4_batch,
    basis_noise4_on_batch, batch_dispatch_path, fbm3_bandlimited_batch, fbm3_batch,
    fbm4_bandlimited_batch, fbm4_batch, improved_noise3_batch, improved_noise4_batch,
    spline_catmull_rom_batch, spline_linear_batch, turbulence3_bandlimited_batch,
    turbulence3_batch, turbulence4_bandlimited_batch, turbulence4_batch,
};
pub use cellular::{
    CellFeature, CellMetric, Cells, cell_noise, cellular, cellular3_batch, periodic_cellular,
    periodic_cellular3_batch, point_hash,
};
pub use fractal::{
    BandLimitRule, FractalParams, bandlimited_octave_count, bandlimited_octave_count_with_rule,
    fbm3, fbm3_bandlimited, fbm3_bandlimited_with_rule, fbm4, fbm4_bandlimited, turbulence3,
    turbulence3_bandlimited, turbulence3_bandlimited_with_rule, turbulence4,
    turbulence4_bandlimited,
};
pub use gradient::{
    gradient_noise3_cubic_fade, gradient_noise4_cubic_fade, improved_noise2, improved_noise3,
    improved_noise4,
};
pub use lattice::{NoiseLattice, PERLIN_PERMUTATION};
pub use multifractal::{
    FractalControls, FractalKind, MAX_CONTROLLED_OCTAVES, controlled_fractal3,
    controlled_fractal3_batch, controlled_fractal3_with_gradient,
};
pub use periodic::{
    MAX_PERIOD, lattice_period, periodic_fractal3, periodic_fractal3_batch,
    periodic_fractal3_with_gradient, periodic_fractal4, periodic_fractal4_batch,
    periodic_fractal4_with_gradient, periodic_noise3, periodic_noise3_batch,
    periodic_noise3_with_gradient, periodic_noise4, periodic_noise4_batch,
    periodic_noise4_with_gradient,
};
pub use real::Real;
pub use spline::{
    spline_catmull_rom, spline_catmull_rom_rgb, spline_catmull_rom_rgb_batch, spline_linear,
    spline_linear_rgb,
};
pub use split::{
    ExactCoordinate, SplitFractal, SplitLanes, basis_noise3_split, basis_noise3_split_batch,
    basis_noise3_split_on, basis_noise3_split_on_batch, basis_noise3_split_on_with_gradient,
    basis_noise3_split_with_gradient, basis_noise4_split, basis_noise4_split_batch,
    basis_noise4_split_on, basis_noise4_split_on_batch, basis_noise4_split_on_with_gradient,
    basis_noise4_split_with_gradient, fractal3_split, fractal3_split_batch,
    fractal3_split_with_gradient, fractal4_split, fractal4_split_batch,
    fractal4_split_with_gradient,
};
pub use value::{value_noise3_cubic, value_noise3_linear, value_noise4_linear};
