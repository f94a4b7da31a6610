//! Noise at a point given in two parts: an exact origin (f64, shared by a
//! whole batch) and a small per-lane offset in the lane precision `R`.
//!
//! A point far from the origin loses its fraction in f32 (at 1e7 the f32
//! spacing is a whole unit), so noise evaluated at `f32(origin + offset)`
//! is noise of the rounding. Here the lattice cell comes from the exact
//! part and the fraction from the offset: for each axis,
//!
//! - `origin = floor(origin) + frac(origin)`, both exact in f64;
//! - the cell index is `(floor(origin) mod 256 + floor(local)) mod 256`,
//!   integer arithmetic (no float rounding);
//! - the fraction is that of `local = R(frac(origin)) + offset`, computed
//!   in `R` at the magnitude of the offset.
//!
//! So an f32 evaluation keeps near-origin accuracy at any distance an f64
//! origin represents: the only roundings are `R(frac(origin))` (≤ ½ ulp of
//! 1 in `R`, 6e-8 in f32) and the offset's own arithmetic. Fractal octaves
//! scale the origin in f64 ([`ExactCoordinate::scaled`] keeps the product's
//! rounding error, so a non-dyadic lacunarity loses nothing either) and the
//! offset in `R`, as the plain sums do.
//!
//! On the long lattice ([`NoiseLattice::Long`], `_on` forms and
//! [`FractalParams::lattice`]) the cell is `floor(origin) mod 2^32` plus
//! the local cell, wrapping, so the exact cell is what the hash sees at any
//! distance; on Perlin's lattice it is mod 256.
//!
//! With the reference lattice (period 256) the result equals the plain
//! noise of the exact point `origin + offset` up to those roundings; the
//! kernels are the plain ones (`basis_kernel3/4`, over
//! [`LatticeCoordinate`]), so the interpolation is the same code. Batch
//! forms loop over lanes (compiled per dispatch path by the same
//! `dispatched!` macro as the plain batches, so `floor` is `roundps`; the
//! hand-written AVX2 kernels are not used here) and equal the scalar forms bit for bit.

use super::analytic_gradient::Dual;
use super::basis::NoiseBasis;
use super::batch::{BatchDispatchPath, CHUNK_LANES, current_dispatch_path};
use super::fractal::{
    FractalParams, OctaveNoise, OctavePlan, full_plan, octave_needed, octave_plan, octave_term,
};
use super::lattice::{LatticeCoordinate, LatticeHash, LongHash, NoiseLattice, PerlinHash};
use super::real::Real;
use core::marker::PhantomData;

/// An exact coordinate as the unevaluated sum `hi + lo` of two f64 (`lo`
/// carries the rounding error of the products that made `hi`, so a scaled
/// origin stays exact to about 2^-106 relative).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ExactCoordinate {
    pub hi: f64,
    pub lo: f64,
}

impl ExactCoordinate {
    pub const ZERO: ExactCoordinate = ExactCoordinate { hi: 0.0, lo: 0.0 };

    /// `value` exactly.
    pub fn new(value: f64) -> Self {
        ExactCoordinate { hi: value, lo: 0.0 }
    }

    /// `self · factor`: the product's rounding error is recovered exactly
    /// with one fused multiply-add (Dekker's TwoProduct) and kept in `lo`;
    /// `lo · factor` is rounded once, an error below 2^-104 · |self · factor|.
    pub fn scaled(self, factor: f64) -> Self {
        let hi = self.hi * factor;
        let error = self.hi.mul_add(factor, -hi);
        ExactCoordinate {
            hi,
            lo: error + self.lo * factor,
        }
    }

    /// `self + other`, exactly by Knuth's TwoSum on the high parts.
    pub fn plus(self, other: ExactCoordinate) -> Self {
        let hi = self.hi + other.hi;
        let other_rounded = hi - self.hi;
        let error = (self.hi - (hi - other_rounded)) + (other.hi - other_rounded);
        ExactCoordinate {
            hi,
            lo: error + self.lo + other.lo,
        }
    }

    /// Whether the coordinate is exactly zero (then split and plain
    /// evaluation coincide).
    pub fn is_zero(self) -> bool {
        self.hi == 0.0 && self.lo == 0.0
    }

    /// The nearest f64.
    pub fn value(self) -> f64 {
        self.hi + self.lo
    }

    /// The lattice cell `floor(hi) mod the period` (256, or 2^32 on the
    /// long lattice) and the rest `frac(hi) + lo` rounded to `R` (in [0, 1]
    /// up to `lo`; a rest that rounds to 1 simply moves the point one cell
    /// on, consistently). NaN or ∞ give a NaN rest.
    #[inline(always)]
    fn lattice_axis<R: Real, H: LatticeHash>(self) -> OriginAxis<R, H> {
        let (cell, fraction) = H::cell(self.hi);
        OriginAxis {
            cell,
            fraction: R::from_f64(fraction + self.lo),
            lattice: PhantomData,
        }
    }
}

/// One axis of an origin, split for the lattice `H`.
#[derive(Clone, Copy, Debug)]
struct OriginAxis<R, H> {
    cell: u32,
    fraction: R,
    lattice: PhantomData<H>,
}

impl<R: Real, H: LatticeHash> OriginAxis<R, H> {
    /// The lane coordinate at `offset` from this origin.
    #[inline(always)]
    fn at(self, offset: R) -> SplitCoordinate<R, H> {
        SplitCoordinate {
            cell: self.cell,
            local: self.fraction + offset,
            lattice: PhantomData,
        }
    }
}

/// A lattice coordinate `cell + local` with an exact integer cell (mod the
/// period of `H`) and a small local part; what the kernels see in place of
/// a plain number.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SplitCoordinate<R, H> {
    cell: u32,
    local: R,
    lattice: PhantomData<H>,
}

impl<R: Real, H: LatticeHash> LatticeCoordinate for SplitCoordinate<R, H> {
    type Real = R;
    type Hash = H;
    #[inline(always)]
    fn cell(self) -> (u32, R) {
        let (cell, fraction) = H::cell(self.local);
        (H::add(self.cell, cell), fraction)
    }
}

/// Noise of `basis` at `origin + offset` on the lattice `H`, as any
/// interpolant (the value, or the value and its partials).
#[inline(always)]
fn split_noise<R: Real, T, H: LatticeHash, const D: usize>(
    basis: NoiseBasis,
    origin: [ExactCoordinate; D],
    offset: [R; D],
) -> T
where
    T: OctaveNoise<R, D>,
{
    let axes = origin.map(ExactCoordinate::lattice_axis::<R, H>);
    let q: [SplitCoordinate<R, H>; D] = core::array::from_fn(|k| axes[k].at(offset[k]));
    T::octave_noise(basis, q, R::ONE)
}

/// [`split_noise`] on the lattice a [`NoiseLattice`] names.
#[inline(always)]
fn split_noise_on<R: Real, T, const D: usize>(
    lattice: NoiseLattice,
    basis: NoiseBasis,
    origin: [ExactCoordinate; D],
    offset: [R; D],
) -> T
where
    T: OctaveNoise<R, D>,
{
    match lattice {
        NoiseLattice::Perlin => split_noise::<R, T, PerlinHash, D>(basis, origin, offset),
        NoiseLattice::Long => split_noise::<R, T, LongHash, D>(basis, origin, offset),
    }
}

/// Noise of `basis` at `origin + offset` (3D), on Perlin's lattice.
#[inline(always)]
pub fn basis_noise3_split<R: Real>(
    basis: NoiseBasis,
    origin: [ExactCoordinate; 3],
    offset: [R; 3],
) -> R {
    basis_noise3_split_on(NoiseLattice::Perlin, basis, origin, offset)
}

/// [`basis_noise3_split`] on `lattice`.
#[inline(always)]
pub fn basis_noise3_split_on<R: Real>(
    lattice: NoiseLattice,
    basis: NoiseBasis,
    origin: [ExactCoordinate; 3],
    offset: [R; 3],
) -> R {
    split_noise_on::<R, R, 3>(lattice, basis, origin, offset)
}

/// Noise of `basis` at `origin + offset` (4D), on Perlin's lattice.
#[inline(always)]
pub fn basis_noise4_split<R: Real>(
    basis: NoiseBasis,
    origin: [ExactCoordinate; 4],
    offset: [R; 4],
) -> R {
    basis_noise4_split_on(NoiseLattice::Perlin, basis, origin, offset)
}

/// [`basis_noise4_split`] on `lattice`.
#[inline(always)]
pub fn basis_noise4_split_on<R: Real>(
    lattice: NoiseLattice,
    basis: NoiseBasis,
    origin: [ExactCoordinate; 4],
    offset: [R; 4],
) -> R {
    split_noise_on::<R, R, 4>(lattice, basis, origin, offset)
}

/// [`basis_noise3_split`] and its partials with respect to the offset
/// (which are those with respect to the point: the origin is constant).
#[inline(always)]
pub fn basis_noise3_split_with_gradient<R: Real>(
    basis: NoiseBasis,
    origin: [ExactCoordinate; 3],
    offset: [R; 3],
) -> (R, [R; 3]) {
    basis_noise3_split_on_with_gradient(NoiseLattice::Perlin, basis, origin, offset)
}

/// [`basis_noise3_split_with_gradient`] on `lattice`.
#[inline(always)]
pub fn basis_noise3_split_on_with_gradient<R: Real>(
    lattice: NoiseLattice,
    basis: NoiseBasis,
    origin: [ExactCoordinate; 3],
    offset: [R; 3],
) -> (R, [R; 3]) {
    let d: Dual<R, 3> = split_noise_on(lattice, basis, origin, offset);
    (d.value, d.partials)
}

/// [`basis_noise4_split`] and its partials.
#[inline(always)]
pub fn basis_noise4_split_with_gradient<R: Real>(
    basis: NoiseBasis,
    origin: [ExactCoordinate; 4],
    offset: [R; 4],
) -> (R, [R; 4]) {
    basis_noise4_split_on_with_gradient(NoiseLattice::Perlin, basis, origin, offset)
}

/// [`basis_noise4_split_with_gradient`] on `lattice`.
#[inline(always)]
pub fn basis_noise4_split_on_with_gradient<R: Real>(
    lattice: NoiseLattice,
    basis: NoiseBasis,
    origin: [ExactCoordinate; 4],
    offset: [R; 4],
) -> (R, [R; 4]) {
    let d: Dual<R, 4> = split_noise_on(lattice, basis, origin, offset);
    (d.value, d.partials)
}

/// What kind of fractal sum: turbulence (|noise|) or fBm, plain or
/// band-limited by a footprint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SplitFractal<R> {
    /// Turbulence (Σ g^i |noise|) rather than fBm (Σ g^i noise).
    pub turbulence: bool,
    /// The footprint of a band-limited sum; None sums every octave.
    pub footprint: Option<R>,
}

/// The octave's origin: `origin · L^i` (exact, see
/// [`ExactCoordinate::scaled`]) split for the lattice.
#[inline(always)]
fn octave_axes<R: Real, H: LatticeHash, const D: usize>(
    origin: &[ExactCoordinate; D],
    freq: f64,
) -> [OriginAxis<R, H>; D] {
    origin.map(|o| o.scaled(freq).lattice_axis::<R, H>())
}

/// The octave loop of every split fractal sum: the plain sum's terms in the
/// plain sum's order (`fractal::fractal_sum`), with each octave's point
/// `L^i origin + L^i offset` split on the lattice `H`.
#[inline(always)]
fn split_fractal_sum_in<R: Real, T: OctaveNoise<R, D>, H: LatticeHash, const D: usize>(
    origin: &[ExactCoordinate; D],
    offset: [R; D],
    plan: OctavePlan<R>,
    params: &FractalParams,
    absolute: bool,
    mean_abs: R,
) -> T {
    let lacunarity = R::from_f64(params.lacunarity);
    let gain = R::from_f64(params.gain);
    let mut sum = T::constant(R::ZERO);
    let mut freq = R::ONE;
    let mut freq_exact = 1.0f64;
    let mut amp = R::ONE;
    for octave in 0..params.max_octaves {
        let value = if octave_needed(octave, &plan) {
            let axes = octave_axes::<R, H, D>(origin, freq_exact);
            let q: [SplitCoordinate<R, H>; D] =
                core::array::from_fn(|k| axes[k].at(offset[k] * freq));
            T::octave_noise(params.basis, q, freq)
        } else {
            T::constant(R::ZERO)
        };
        sum = sum + octave_term(octave, &plan, amp, value, absolute, mean_abs);
        freq *= lacunarity;
        freq_exact *= params.lacunarity;
        amp *= gain;
    }
    sum
}

/// [`split_fractal_sum_in`] on the lattice `params` names.
#[inline(always)]
fn split_fractal_sum<R: Real, T: OctaveNoise<R, D>, const D: usize>(
    origin: &[ExactCoordinate; D],
    offset: [R; D],
    plan: OctavePlan<R>,
    params: &FractalParams,
    absolute: bool,
    mean_abs: R,
) -> T {
    match params.lattice {
        NoiseLattice::Perlin => split_fractal_sum_in::<R, T, PerlinHash, D>(
            origin, offset, plan, params, absolute, mean_abs,
        ),
        NoiseLattice::Long => split_fractal_sum_in::<R, T, LongHash, D>(
            origin, offset, plan, params, absolute, mean_abs,
        ),
    }
}

#[inline(always)]
fn plan_of<R: Real>(kind: &SplitFractal<R>, params: &FractalParams) -> OctavePlan<R> {
    match kind.footprint {
        Some(footprint) => octave_plan(footprint, params),
        None => full_plan(params),
    }
}

/// `|noise|`'s mean of `basis` in `D` dimensions (what turbulence's faded
/// octave tends to).
#[inline(always)]
fn mean_abs<const D: usize>(basis: NoiseBasis) -> f64 {
    if D == 4 {
        basis.mean_abs4()
    } else {
        basis.mean_abs()
    }
}

/// Turbulence or fBm (`kind`) at `origin + offset` in `D` dimensions, as
/// any interpolant: what the four public forms below share.
#[inline(always)]
fn split_fractal<R: Real, T: OctaveNoise<R, D>, const D: usize>(
    origin: [ExactCoordinate; D],
    offset: [R; D],
    kind: SplitFractal<R>,
    params: &FractalParams,
) -> T {
    let mean_abs = R::from_f64(mean_abs::<D>(params.basis));
    let plan = plan_of(&kind, params);
    split_fractal_sum(&origin, offset, plan, params, kind.turbulence, mean_abs)
}

/// Turbulence or fBm (`kind`) at `origin + offset` in 3D.
pub fn fractal3_split<R: Real>(
    origin: [ExactCoordinate; 3],
    offset: [R; 3],
    kind: SplitFractal<R>,
    params: &FractalParams,
) -> R {
    split_fractal(origin, offset, kind, params)
}

/// Turbulence or fBm at `origin + offset` in 4D (time scaled like space).
pub fn fractal4_split<R: Real>(
    origin: [ExactCoordinate; 4],
    offset: [R; 4],
    kind: SplitFractal<R>,
    params: &FractalParams,
) -> R {
    split_fractal(origin, offset, kind, params)
}

/// [`fractal3_split`] and its partials (footprint held constant).
pub fn fractal3_split_with_gradient<R: Real>(
    origin: [ExactCoordinate; 3],
    offset: [R; 3],
    kind: SplitFractal<R>,
    params: &FractalParams,
) -> (R, [R; 3]) {
    let d: Dual<R, 3> = split_fractal(origin, offset, kind, params);
    (d.value, d.partials)
}

/// [`fractal4_split`] and its partials.
pub fn fractal4_split_with_gradient<R: Real>(
    origin: [ExactCoordinate; 4],
    offset: [R; 4],
    kind: SplitFractal<R>,
    params: &FractalParams,
) -> (R, [R; 4]) {
    let d: Dual<R, 4> = split_fractal(origin, offset, kind, params);
    (d.value, d.partials)
}

/// The lanes of a split batch call: the offsets per axis (3 or 4 slices)
/// and optional footprints.
#[derive(Clone, Copy, Debug)]
pub struct SplitLanes<'a, R, const D: usize> {
    pub offsets: [&'a [R]; D],
    pub footprints: Option<&'a [R]>,
}

impl<R, const D: usize> SplitLanes<'_, R, D> {
    fn check(&self, out: usize) {
        let footprints = self.footprints.map_or(out, <[R]>::len);
        assert!(
            self.offsets.iter().all(|s| s.len() == out) && footprints == out,
            "split noise batch: every input slice must have the output's length"
        );
    }
}

/// `out[i] = noise(origin + offset_i)` over a batch; the origin is split
/// once per call.
#[inline(always)]
fn noise_split_lanes<R, H: LatticeHash, const D: usize>(
    basis: NoiseBasis,
    origin: &[ExactCoordinate; D],
    lanes: &SplitLanes<'_, R, D>,
    out: &mut [R],
) where
    R: Real + OctaveNoise<R, D>,
{
    lanes.check(out.len());
    let axes = origin.map(ExactCoordinate::lattice_axis::<R, H>);
    for (lane, o) in out.iter_mut().enumerate() {
        let q: [SplitCoordinate<R, H>; D] =
            core::array::from_fn(|k| axes[k].at(lanes.offsets[k][lane]));
        *o = <R as OctaveNoise<R, D>>::octave_noise(basis, q, R::ONE);
    }
}

/// A split fractal sum over a batch, octave-major in chunks of
/// [`CHUNK_LANES`]: each lane's octave plan is made once, each octave's
/// origin is scaled and split once per chunk, then every lane adds its
/// term, in the scalar form's order (so the lanes equal [`fractal3_split`]
/// / [`fractal4_split`] bit for bit).
#[inline(always)]
fn fractal_split_lanes<R, H: LatticeHash, const D: usize>(
    origin: &[ExactCoordinate; D],
    lanes: &SplitLanes<'_, R, D>,
    turbulence: bool,
    params: &FractalParams,
    out: &mut [R],
) where
    R: Real + OctaveNoise<R, D>,
{
    lanes.check(out.len());
    let mean_abs = R::from_f64(mean_abs::<D>(params.basis));
    let lacunarity = R::from_f64(params.lacunarity);
    let gain = R::from_f64(params.gain);
    for (chunk, sums) in out.chunks_mut(CHUNK_LANES).enumerate() {
        let start = chunk * CHUNK_LANES;
        let mut plans = [full_plan::<R>(params); CHUNK_LANES];
        if let Some(footprints) = lanes.footprints {
            for (lane, plan) in plans[..sums.len()].iter_mut().enumerate() {
                *plan = octave_plan(footprints[start + lane], params);
            }
        }
        sums.fill(R::ZERO);
        let mut freq = R::ONE;
        let mut freq_exact = 1.0f64;
        let mut amp = R::ONE;
        for octave in 0..params.max_octaves {
            if plans[..sums.len()]
                .iter()
                .any(|plan| octave_needed(octave, plan))
            {
                let axes = octave_axes::<R, H, D>(origin, freq_exact);
                for (lane, sum) in sums.iter_mut().enumerate() {
                    let plan = &plans[lane];
                    let value = if octave_needed(octave, plan) {
                        let q: [SplitCoordinate<R, H>; D] = core::array::from_fn(|k| {
                            axes[k].at(lanes.offsets[k][start + lane] * freq)
                        });
                        <R as OctaveNoise<R, D>>::octave_noise(params.basis, q, freq)
                    } else {
                        R::ZERO
                    };
                    *sum += octave_term(octave, plan, amp, value, turbulence, mean_abs);
                }
            } else {
                for (lane, sum) in sums.iter_mut().enumerate() {
                    *sum += octave_term(octave, &plans[lane], amp, R::ZERO, turbulence, mean_abs);
                }
            }
            freq *= lacunarity;
            freq_exact *= params.lacunarity;
            amp *= gain;
        }
    }
}

/// [`noise_split_lanes`] on the lattice a [`NoiseLattice`] names.
#[inline(always)]
fn noise_split_lanes_on<R, const D: usize>(
    lattice: NoiseLattice,
    basis: NoiseBasis,
    origin: &[ExactCoordinate; D],
    lanes: &SplitLanes<'_, R, D>,
    out: &mut [R],
) where
    R: Real + OctaveNoise<R, D>,
{
    match lattice {
        NoiseLattice::Perlin => noise_split_lanes::<R, PerlinHash, D>(basis, origin, lanes, out),
        NoiseLattice::Long => noise_split_lanes::<R, LongHash, D>(basis, origin, lanes, out),
    }
}

/// [`fractal_split_lanes`] on the lattice `params` names.
#[inline(always)]
fn fractal_split_lanes_on<R, const D: usize>(
    origin: &[ExactCoordinate; D],
    lanes: &SplitLanes<'_, R, D>,
    turbulence: bool,
    params: &FractalParams,
    out: &mut [R],
) where
    R: Real + OctaveNoise<R, D>,
{
    match params.lattice {
        NoiseLattice::Perlin => {
            fractal_split_lanes::<R, PerlinHash, D>(origin, lanes, turbulence, params, out)
        }
        NoiseLattice::Long => {
            fractal_split_lanes::<R, LongHash, D>(origin, lanes, turbulence, params, out)
        }
    }
}

dispatched! {
    /// Batch [`basis_noise3_split`].
    pub fn basis_noise3_split_batch<R: Real>(
        basis: NoiseBasis, origin: &[ExactCoordinate; 3], lanes: &SplitLanes<'_, R, 3>,
        out: &mut [R]
    ) {
        noise_split_lanes_on(NoiseLattice::Perlin, basis, origin, lanes, out)
    }
}

dispatched! {
    /// Batch [`basis_noise3_split_on`].
    pub fn basis_noise3_split_on_batch<R: Real>(
        lattice: NoiseLattice, basis: NoiseBasis, origin: &[ExactCoordinate; 3],
        lanes: &SplitLanes<'_, R, 3>, out: &mut [R]
    ) {
        noise_split_lanes_on(lattice, basis, origin, lanes, out)
    }
}

dispatched! {
    /// Batch [`basis_noise4_split`].
    pub fn basis_noise4_split_batch<R: Real>(
        basis: NoiseBasis, origin: &[ExactCoordinate; 4], lanes: &SplitLanes<'_, R, 4>,
        out: &mut [R]
    ) {
        noise_split_lanes_on(NoiseLattice::Perlin, basis, origin, lanes, out)
    }
}

dispatched! {
    /// Batch [`basis_noise4_split_on`].
    pub fn basis_noise4_split_on_batch<R: Real>(
        lattice: NoiseLattice, basis: NoiseBasis, origin: &[ExactCoordinate; 4],
        lanes: &SplitLanes<'_, R, 4>, out: &mut [R]
    ) {
        noise_split_lanes_on(lattice, basis, origin, lanes, out)
    }
}

dispatched! {
    /// Batch [`fractal3_split`] (`lanes.footprints` band-limits it).
    pub fn fractal3_split_batch<R: Real>(
        origin: &[ExactCoordinate; 3], lanes: &SplitLanes<'_, R, 3>, turbulence: bool,
        params: &FractalParams, out: &mut [R]
    ) {
        fractal_split_lanes_on(origin, lanes, turbulence, params, out)
    }
}

dispatched! {
    /// Batch [`fractal4_split`].
    pub fn fractal4_split_batch<R: Real>(
        origin: &[ExactCoordinate; 4], lanes: &SplitLanes<'_, R, 4>, turbulence: bool,
        params: &FractalParams, out: &mut [R]
    ) {
        fractal_split_lanes_on(origin, lanes, turbulence, params, out)
    }
}
