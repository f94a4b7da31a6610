//! Turbulence and fBm (Watt §8.7.2), plain and band-limited by the sample's
//! footprint, in 3D and 4D, scalar and batch.
//!
//! With lacunarity L and gain g (2 and ½ by default):
//!
//! - `turbulence(p) = Σ_{i<n} g^i |noise(L^i p)|`
//! - `fbm(p)        = Σ_{i<n} g^i  noise(L^i p)`
//!
//! computed in octave order with `freq *= L`, `amp *= g`, so with the
//! defaults every scale factor is an exact power of two and the sums are
//! exactly Watt's `Σ |noise(2^i p)| / 2^i`.
//!
//! **Band-limiting.** For a footprint `w` (the spacing of neighbouring
//! samples in the same space as `p`), octave `i` has lattice frequency
//! `L^i`. The continuous octave count is
//! `n = log_L(K / w) = (log2 K − log2 w) / log2 L`, clamped to
//! [0, max_octaves], with the cutoff `K` of [`BandLimitRule`]. Octaves
//! `i < ⌊n⌋` are summed in full; octave `⌊n⌋` is faded in with
//! `s = smoothstep(0, F, n − ⌊n⌋)` (the fade width `F`, in octaves), so the
//! result is continuous in `w` and never pops; every later octave is
//! replaced by its mean: `mean|noise|` for turbulence
//! ([`NoiseBasis::mean_abs`]), 0 for fBm. The faded octave is
//! `g^k (mean + s (|N| − mean))` (unlike pbrt, it does not also receive a
//! full mean term).
//!
//! The rule ([`BandLimitRule::DEFAULT`]): `K = 1`, `F = 1`. For L = 2 an
//! octave is summed in full while its lattice frequency is at most the
//! Nyquist frequency of the sample spacing, `2^i ≤ 1/(2w)`, fades out over
//! the next octave, and is gone once a lattice cell is a sample wide
//! (`2^i ≥ 1/w`). Along a line, improved noise has 99.6 % of its energy
//! below one cycle per lattice cell but 23 % above half a cycle
//! (`tests/noise_spectral.rs`), so an octave at the Nyquist limit is still
//! partly resolved, and the pixel filter (not the sample spacing) decides
//! how much of it a pixel keeps. The constants were chosen by measurement,
//! the study `benches/band_limit_study.rs` (figures in
//! `benches/README.md`): against a many-sample reference on a receding
//! plane and a facing one, for turbulence and fBm, at 1 and 4 spp. Watt's
//! §8.7.2 rule as first implemented here, dropping octave k once
//! `1/2^(k+1) < w` with a fade over `smoothstep(0.3, 0.7)` (`K ≈ 0.41`,
//! `F = 0.4`), dropped about one octave early: it removed detail a pixel
//! only partly averages, and made the middle distance's 1-spp error a
//! third higher than the unfiltered sum's. Renderers pass the mean length
//! of the two pixel-axis differentials as `w`
//! (`render::shading::footprint_of_differentials`): with the major axis
//! (pbrt's choice) the best `K` depends on how thin the footprint is, and
//! the minor axis gives up most of the gain far away.
//!
//! Coordinates so large that they are integers are first reduced mod 256
//! (exactly; no octave changes for L = 2; mod 2^32 on the long lattice),
//! so `L^i p` never overflows and a finite point never gives NaN (needs
//! `L^(max_octaves−1) · 2^53` finite).
//!
//! **Lattice.** [`FractalParams::lattice`] picks the integer lattice every
//! octave is hashed on: Perlin's (period 256, the default) or the long
//! one (period 2^32 per axis, `lattice.rs`); the sums are otherwise the
//! same code.
//!
//! Footprint rules: `w = 0` → all `max_octaves` octaves (bit-identical to the
//! plain sum); negative `w` is used as `|w|`; `w = ∞` or NaN → every octave
//! dropped (turbulence = `mean · Σ g^i`, fBm = 0). Lacunarity must exceed 1
//! for band-limiting to mean anything; with L ≤ 1 (or NaN) no octave is
//! finer than octave 0, so all octaves are kept when `w ≤ K` and dropped
//! otherwise.

use super::basis::{NoiseBasis, basis_kernel3, basis_kernel4};
use super::interpolant::Interpolant;
use super::lattice::{LONG_PERIOD, LatticeCoordinate, Long, NoiseLattice};
use super::real::Real;

/// Reduces a coordinate that is so large it is an integer (|c| ≥ 2^53 in
/// f64, 2^24 in f32) to `c mod 256`, exactly (see `lattice_cell`), so that
/// `L^i c` cannot overflow to ∞ (which would make a finite input give NaN).
/// With L = 2 this changes no octave's value: `2^i c ≡ 2^i (c mod 256)
/// (mod 256)` for integer c. Smaller coordinates pass through untouched, so
/// the sums stay exactly Watt's. Non-finite coordinates stay non-finite.
#[inline(always)]
pub(crate) fn reduce_integer_coordinate<R: Real>(c: R) -> R {
    if c.abs() >= R::INTEGER_THRESHOLD {
        c - (c * R::from_f64(1.0 / 256.0)).floor() * R::from_f64(256.0)
    } else {
        c
    }
}

/// [`reduce_integer_coordinate`] for the long lattice: a coordinate so
/// large it is a multiple of 2^32's spacing (|c| ≥ 2^32, and an integer:
/// the larger of that and `INTEGER_THRESHOLD`) becomes `c mod 2^32`,
/// computed exactly in f64; the result is a multiple of `c`'s spacing
/// below 2^32, so it is exact in `R` too. With L = 2 no octave changes
/// (`2^i c ≡ 2^i (c mod 2^32) (mod 2^32)`).
#[inline(always)]
pub(crate) fn reduce_long_coordinate<R: Real>(c: R) -> R {
    let threshold = if R::INTEGER_THRESHOLD.to_f64() > LONG_PERIOD {
        R::INTEGER_THRESHOLD
    } else {
        R::from_f64(LONG_PERIOD)
    };
    if c.abs() >= threshold {
        let f = c.to_f64();
        R::from_f64(f - (f * (1.0 / LONG_PERIOD)).floor() * LONG_PERIOD)
    } else {
        c
    }
}

/// Parameters of a fractal sum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FractalParams {
    /// Octaves summed when the footprint is 0 (and the cap otherwise).
    pub max_octaves: u32,
    /// Frequency ratio between octaves (L).
    pub lacunarity: f64,
    /// Amplitude ratio between octaves (g).
    pub gain: f64,
    /// The lattice noise summed.
    pub basis: NoiseBasis,
    /// The integer lattice it is hashed on (Perlin's by default).
    pub lattice: NoiseLattice,
}

impl Default for FractalParams {
    fn default() -> Self {
        FractalParams {
            max_octaves: 8,
            lacunarity: 2.0,
            gain: 0.5,
            basis: NoiseBasis::GradientQuintic,
            lattice: NoiseLattice::Perlin,
        }
    }
}

/// `smoothstep(a, b, x)`: `v = clamp((x − a)/(b − a), 0, 1)`, `v²(3 − 2v)`.
#[inline(always)]
fn smoothstep<R: Real>(edge0: R, edge1: R, x: R) -> R {
    let mut v = (x - edge0) / (edge1 - edge0);
    if v < R::ZERO {
        v = R::ZERO;
    }
    if v > R::ONE {
        v = R::ONE;
    }
    v * v * (R::from_f64(3.0) - R::from_f64(2.0) * v)
}

/// The constants of the band-limiting rule (see the module documentation).
/// Every band-limited sum uses [`BandLimitRule::DEFAULT`]; the `_with_rule`
/// forms exist so that `tests/band_limit.rs` can measure others.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BandLimitRule {
    /// `K`: octave `i` is dropped once `L^i · w ≥ K`, its lattice frequency
    /// times the footprint (lattice cycles per sample).
    pub cutoff: f64,
    /// `F` in (0, 1]: the octave below the cutoff fades out over the last
    /// `F` octaves before it (`L^i · w` from `K / L^F` to `K`).
    pub fade_octaves: f64,
}

impl BandLimitRule {
    /// Full up to the Nyquist frequency of the sample spacing, faded out
    /// over the next octave (for L = 2).
    pub const DEFAULT: BandLimitRule = BandLimitRule {
        cutoff: 1.0,
        fade_octaves: 1.0,
    };
}

/// The continuous band-limited octave count `n ∈ [0, max_octaves]` for a
/// footprint under [`BandLimitRule::DEFAULT`] (see the module documentation
/// for the formula and the rules for 0, negative, NaN and infinite
/// footprints).
pub fn bandlimited_octave_count<R: Real>(footprint: R, params: &FractalParams) -> R {
    bandlimited_octave_count_with_rule(footprint, params, &BandLimitRule::DEFAULT)
}

/// [`bandlimited_octave_count`] under another rule.
pub fn bandlimited_octave_count_with_rule<R: Real>(
    footprint: R,
    params: &FractalParams,
    rule: &BandLimitRule,
) -> R {
    BandLimiter::new(params, rule).octave_count(footprint)
}

/// The footprint-independent constants of [`bandlimited_octave_count`] (two
/// f64 logarithms among them), computed once per batch call instead of
/// once per lane; the scalar forms go through it too, so every form does
/// the same operations.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BandLimiter<R> {
    max_octaves: u32,
    max: R,
    log2_lacunarity: R,
    log2_cutoff: R,
    cutoff: R,
    fade_octaves: R,
}

impl<R: Real> BandLimiter<R> {
    #[inline(always)]
    pub(crate) fn new(params: &FractalParams, rule: &BandLimitRule) -> Self {
        BandLimiter {
            max_octaves: params.max_octaves,
            max: R::from_u32(params.max_octaves),
            log2_lacunarity: R::from_f64(params.lacunarity.log2()),
            log2_cutoff: R::from_f64(rule.cutoff.log2()),
            cutoff: R::from_f64(rule.cutoff),
            fade_octaves: R::from_f64(rule.fade_octaves),
        }
    }

    /// The continuous octave count `n ∈ [0, max_octaves]` of `footprint`.
    #[inline(always)]
    pub(crate) fn octave_count(&self, footprint: R) -> R {
        let max = self.max;
        let width = footprint.abs();
        if width.is_nan() {
            return R::ZERO;
        }
        let n = if self.log2_lacunarity > R::ZERO {
            // n = log_L(K / w); w = 0 gives +∞, w = ∞ gives −∞.
            (self.log2_cutoff - width.log2()) / self.log2_lacunarity
        } else if width <= self.cutoff {
            max
        } else {
            R::ZERO
        };
        if n.is_nan() || n < R::ZERO {
            R::ZERO
        } else if n > max {
            max
        } else {
            n
        }
    }

    /// The octave plan of `footprint`.
    #[inline(always)]
    pub(crate) fn plan(&self, footprint: R) -> OctavePlan<R> {
        let n = self.octave_count(footprint);
        let n_floor = n.floor();
        // n ∈ [0, max_octaves], so the cast is exact.
        let n_full = n_floor.to_i32_saturating() as u32;
        let fade_weight = if n_full >= self.max_octaves {
            R::ZERO
        } else {
            smoothstep(R::ZERO, self.fade_octaves, n - n_floor)
        };
        OctavePlan {
            n_full,
            fade_weight,
        }
    }
}

/// Per-sample octave plan of a band-limited sum: the number of full octaves
/// and the fade weight of the next one.
#[derive(Clone, Copy, Debug)]
pub(crate) struct OctavePlan<R> {
    pub n_full: u32,
    pub fade_weight: R,
}

/// The plan under [`BandLimitRule::DEFAULT`]: what the scalar, batch and
/// analytic-gradient sums all use.
#[inline(always)]
pub(crate) fn octave_plan<R: Real>(footprint: R, params: &FractalParams) -> OctavePlan<R> {
    octave_plan_with_rule(footprint, params, &BandLimitRule::DEFAULT)
}

#[inline(always)]
fn octave_plan_with_rule<R: Real>(
    footprint: R,
    params: &FractalParams,
    rule: &BandLimitRule,
) -> OctavePlan<R> {
    BandLimiter::new(params, rule).plan(footprint)
}

/// The plan that keeps every octave (footprint 0).
#[inline(always)]
pub(crate) fn full_plan<R: Real>(params: &FractalParams) -> OctavePlan<R> {
    OctavePlan {
        n_full: params.max_octaves,
        fade_weight: R::ZERO,
    }
}

/// Whether octave `octave` needs a noise evaluation under `plan`.
#[inline(always)]
pub(crate) fn octave_needed<R: Real>(octave: u32, plan: &OctavePlan<R>) -> bool {
    octave < plan.n_full || (octave == plan.n_full && plan.fade_weight > R::ZERO)
}

/// The contribution of octave `octave` (amplitude `amp`, noise value
/// `value`, ignored when not needed) to the sum. `absolute` selects
/// turbulence (|noise|, dropped octaves → `mean_abs`) over fBm (signed,
/// dropped → 0). Scalar and batch code both add exactly this term for every
/// octave, in order, which is what makes them bit-identical. Over a dual
/// number the footprint (in `plan`) is held constant, so the fade weight of
/// the partial octave multiplies its gradient and a dropped octave (a
/// constant mean) contributes none.
#[inline(always)]
pub(crate) fn octave_term<R: Real, T: Interpolant<R>>(
    octave: u32,
    plan: &OctavePlan<R>,
    amp: R,
    value: T,
    absolute: bool,
    mean_abs: R,
) -> T {
    let (value, mean) = if absolute {
        (value.abs(), mean_abs)
    } else {
        (value, R::ZERO)
    };
    let amp = T::constant(amp);
    if octave < plan.n_full {
        amp * value
    } else if octave == plan.n_full && plan.fade_weight > R::ZERO {
        let mean = T::constant(mean);
        amp * (mean + T::constant(plan.fade_weight) * (value - mean))
    } else {
        amp * T::constant(mean)
    }
}

/// What a fractal sum adds up over `D` coordinates: the basis noise at an
/// octave's point, as a plain number or as a dual number with its
/// gradient (`analytic_gradient.rs`).
pub(crate) trait OctaveNoise<R: Real, const D: usize>: Interpolant<R> {
    /// The noise of `basis` at the octave's point `q = freq · p`, and its
    /// partials with respect to `p` (by the chain rule, `freq` times those
    /// with respect to `q`).
    /// `q` may be a split coordinate (exact cell, small offset).
    fn octave_noise<C: LatticeCoordinate<Real = R>>(basis: NoiseBasis, q: [C; D], freq: R) -> Self;
}

impl<R: Real> OctaveNoise<R, 3> for R {
    #[inline(always)]
    fn octave_noise<C: LatticeCoordinate<Real = R>>(basis: NoiseBasis, q: [C; 3], _freq: R) -> R {
        basis_kernel3(basis, q[0], q[1], q[2])
    }
}

impl<R: Real> OctaveNoise<R, 4> for R {
    #[inline(always)]
    fn octave_noise<C: LatticeCoordinate<Real = R>>(basis: NoiseBasis, q: [C; 4], _freq: R) -> R {
        basis_kernel4(basis, q[0], q[1], q[2], q[3])
    }
}

/// The lattice a fractal sum's octaves are evaluated on: Perlin's plain
/// lattice ([`PlainLattice`], period 256), or a periodic one
/// (`periodic.rs`), whose octave `i` repeats every `period · L^i` cells.
pub(crate) trait OctaveLattice<R: Real, const D: usize>: Copy {
    /// What the noise kernels see for one axis of an octave's point.
    type Coordinate: LatticeCoordinate<Real = R>;
    /// `p` with coordinates so large they are integers reduced by a whole
    /// number of periods (exactly, so the derivative is unchanged).
    fn reduce(self, p: [R; D]) -> [R; D];
    /// Octave `octave`'s point `q = L^octave · p` as lattice coordinates.
    fn octave_point(self, q: [R; D], octave: u32) -> [Self::Coordinate; D];
}

/// Perlin's lattice: every octave wraps modulo 256.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PlainLattice;

impl<R: Real, const D: usize> OctaveLattice<R, D> for PlainLattice {
    type Coordinate = R;
    #[inline(always)]
    fn reduce(self, p: [R; D]) -> [R; D] {
        p.map(reduce_integer_coordinate)
    }
    #[inline(always)]
    fn octave_point(self, q: [R; D], _octave: u32) -> [R; D] {
        q
    }
}

/// The long lattice ([`NoiseLattice::Long`]): every octave wraps modulo
/// 2^32.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LongLattice;

impl<R: Real, const D: usize> OctaveLattice<R, D> for LongLattice {
    type Coordinate = Long<R>;
    #[inline(always)]
    fn reduce(self, p: [R; D]) -> [R; D] {
        p.map(reduce_long_coordinate)
    }
    #[inline(always)]
    fn octave_point(self, q: [R; D], _octave: u32) -> [Long<R>; D] {
        q.map(Long)
    }
}

/// The octave loop of every fractal sum, 3D or 4D (`D`), of the value or of
/// the value and its gradient (`T`), on the lattice `params` names.
#[inline(always)]
fn fractal_sum<R: Real, T: OctaveNoise<R, D>, const D: usize>(
    p: [R; D],
    plan: OctavePlan<R>,
    params: &FractalParams,
    absolute: bool,
    mean_abs: R,
) -> T {
    match params.lattice {
        NoiseLattice::Perlin => fractal_sum_on(PlainLattice, p, plan, params, absolute, mean_abs),
        NoiseLattice::Long => fractal_sum_on(LongLattice, p, plan, params, absolute, mean_abs),
    }
}

/// [`fractal_sum`] on any [`OctaveLattice`].
#[inline(always)]
pub(crate) fn fractal_sum_on<
    R: Real,
    T: OctaveNoise<R, D>,
    L: OctaveLattice<R, D>,
    const D: usize,
>(
    lattice: L,
    p: [R; D],
    plan: OctavePlan<R>,
    params: &FractalParams,
    absolute: bool,
    mean_abs: R,
) -> T {
    let lacunarity = R::from_f64(params.lacunarity);
    let gain = R::from_f64(params.gain);
    // Subtracts a multiple of the period, so the derivative is unchanged
    // (slope 1).
    let p = lattice.reduce(p);
    let mut sum = T::constant(R::ZERO);
    let mut freq = R::ONE;
    let mut amp = R::ONE;
    for octave in 0..params.max_octaves {
        let value = if octave_needed(octave, &plan) {
            T::octave_noise(
                params.basis,
                lattice.octave_point(p.map(|c| c * freq), octave),
                freq,
            )
        } else {
            T::constant(R::ZERO)
        };
        sum = sum + octave_term(octave, &plan, amp, value, absolute, mean_abs);
        freq *= lacunarity;
        amp *= gain;
    }
    sum
}

/// The 3D fractal sum (turbulence when `absolute`, else fBm) under `plan`.
#[inline(always)]
pub(crate) fn fractal3<R: Real, T: OctaveNoise<R, 3>>(
    p: [R; 3],
    plan: OctavePlan<R>,
    params: &FractalParams,
    absolute: bool,
) -> T {
    let mean_abs = R::from_f64(params.basis.mean_abs());
    fractal_sum(p, plan, params, absolute, mean_abs)
}

/// The 4D fractal sum: time is scaled by `L^i` like the other axes.
#[inline(always)]
pub(crate) fn fractal4<R: Real, T: OctaveNoise<R, 4>>(
    p: [R; 3],
    t: R,
    plan: OctavePlan<R>,
    params: &FractalParams,
    absolute: bool,
) -> T {
    let mean_abs = R::from_f64(params.basis.mean_abs4());
    fractal_sum([p[0], p[1], p[2], t], plan, params, absolute, mean_abs)
}

/// `Σ_{i<max_octaves} g^i |noise(L^i p)|` (≥ 0 for finite p).
pub fn turbulence3<R: Real>(p: [R; 3], params: &FractalParams) -> R {
    fractal3(p, full_plan(params), params, true)
}

/// `Σ_{i<max_octaves} g^i noise(L^i p)`.
pub fn fbm3<R: Real>(p: [R; 3], params: &FractalParams) -> R {
    fractal3(p, full_plan(params), params, false)
}

/// 4D turbulence: every axis, time included, scaled by `L^i`.
pub fn turbulence4<R: Real>(p: [R; 3], t: R, params: &FractalParams) -> R {
    fractal4(p, t, full_plan(params), params, true)
}

/// 4D fBm.
pub fn fbm4<R: Real>(p: [R; 3], t: R, params: &FractalParams) -> R {
    fractal4(p, t, full_plan(params), params, false)
}

/// Band-limited turbulence for a sample of size `footprint` (same space as
/// `p`); equals [`turbulence3`] bit for bit when `footprint == 0`.
pub fn turbulence3_bandlimited<R: Real>(p: [R; 3], footprint: R, params: &FractalParams) -> R {
    fractal3(p, octave_plan(footprint, params), params, true)
}

/// Band-limited fBm; equals [`fbm3`] when `footprint == 0`.
pub fn fbm3_bandlimited<R: Real>(p: [R; 3], footprint: R, params: &FractalParams) -> R {
    fractal3(p, octave_plan(footprint, params), params, false)
}

/// [`turbulence3_bandlimited`] under another rule (for measuring rules).
pub fn turbulence3_bandlimited_with_rule<R: Real>(
    p: [R; 3],
    footprint: R,
    params: &FractalParams,
    rule: &BandLimitRule,
) -> R {
    fractal3(
        p,
        octave_plan_with_rule(footprint, params, rule),
        params,
        true,
    )
}

/// [`fbm3_bandlimited`] under another rule (for measuring rules).
pub fn fbm3_bandlimited_with_rule<R: Real>(
    p: [R; 3],
    footprint: R,
    params: &FractalParams,
    rule: &BandLimitRule,
) -> R {
    fractal3(
        p,
        octave_plan_with_rule(footprint, params, rule),
        params,
        false,
    )
}

/// Band-limited 4D turbulence (the footprint applies to time too).
pub fn turbulence4_bandlimited<R: Real>(
    p: [R; 3],
    t: R,
    footprint: R,
    params: &FractalParams,
) -> R {
    fractal4(p, t, octave_plan(footprint, params), params, true)
}

/// Band-limited 4D fBm.
pub fn fbm4_bandlimited<R: Real>(p: [R; 3], t: R, footprint: R, params: &FractalParams) -> R {
    fractal4(p, t, octave_plan(footprint, params), params, false)
}
