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
//! **Band-limiting.** For a footprint `w` (the sample's size in the same
//! space as `p`), octave `i` has frequency `L^i`, and it is representable
//! while `L^i ≤ 1/(2w)` (Nyquist). The continuous octave count is
//! `n = log_L(1/(2w)) = (−1 − log2 w) / log2 L`, clamped to
//! [0, max_octaves] — for L = 2, the first dropped octave is the smallest k
//! with `1/2^(k+1) < w` (Watt §8.7.2). Octaves `i < ⌊n⌋` are summed in full;
//! octave `⌊n⌋` is faded in with `s = smoothstep(0.3, 0.7, n − ⌊n⌋)` (pbrt's
//! octave clamp), so the result is continuous in `w` and never pops; every
//! later octave is replaced by its mean: `mean|noise|` for turbulence
//! ([`NoiseBasis::mean_abs`]), 0 for fBm. Unlike pbrt, the faded octave does
//! not also receive a full mean term: it is `g^k (mean + s (|N| − mean))`.
//!
//! Coordinates so large that they are integers are first reduced mod 256
//! (exactly; no octave changes for L = 2), so `L^i p` never overflows and a
//! finite point never gives NaN (needs `L^(max_octaves−1) · 2^53` finite).
//!
//! Footprint rules: `w = 0` → all `max_octaves` octaves (bit-identical to the
//! plain sum); negative `w` is used as `|w|`; `w = ∞` or NaN → every octave
//! dropped (turbulence = `mean · Σ g^i`, fBm = 0). Lacunarity must exceed 1
//! for band-limiting to mean anything; with L ≤ 1 (or NaN) no octave is
//! finer than octave 0, so all octaves are kept when `w ≤ ½` and dropped
//! otherwise.

use super::basis::{NoiseBasis, basis_noise3, basis_noise4};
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
}

impl Default for FractalParams {
    fn default() -> Self {
        FractalParams {
            max_octaves: 8,
            lacunarity: 2.0,
            gain: 0.5,
            basis: NoiseBasis::GradientQuintic,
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

/// The continuous band-limited octave count `n ∈ [0, max_octaves]` for a
/// footprint (see the module documentation for the formula and the rules
/// for 0, negative, NaN and infinite footprints).
pub fn bandlimited_octave_count<R: Real>(footprint: R, params: &FractalParams) -> R {
    let max = R::from_u32(params.max_octaves);
    let width = footprint.abs();
    if width.is_nan() {
        return R::ZERO;
    }
    let log2_lacunarity = R::from_f64(params.lacunarity.log2());
    let n = if log2_lacunarity > R::ZERO {
        // n = log_L(1 / (2w)); w = 0 gives +∞, w = ∞ gives −∞.
        (-R::ONE - width.log2()) / log2_lacunarity
    } else if width <= R::from_f64(0.5) {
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

/// Per-sample octave plan of a band-limited sum: the number of full octaves
/// and the fade weight of the next one.
#[derive(Clone, Copy, Debug)]
pub(crate) struct OctavePlan<R> {
    pub n_full: u32,
    pub fade_weight: R,
}

#[inline(always)]
pub(crate) fn octave_plan<R: Real>(footprint: R, params: &FractalParams) -> OctavePlan<R> {
    let n = bandlimited_octave_count(footprint, params);
    let n_floor = n.floor();
    // n ∈ [0, max_octaves], so the cast is exact.
    let n_full = n_floor.to_i32_saturating() as u32;
    let fade_weight = if n_full >= params.max_octaves {
        R::ZERO
    } else {
        smoothstep(R::from_f64(0.3), R::from_f64(0.7), n - n_floor)
    };
    OctavePlan {
        n_full,
        fade_weight,
    }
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
/// octave, in order, which is what makes them bit-identical.
#[inline(always)]
pub(crate) fn octave_term<R: Real>(
    octave: u32,
    plan: &OctavePlan<R>,
    amp: R,
    value: R,
    absolute: bool,
    mean_abs: R,
) -> R {
    let (value, mean) = if absolute {
        (value.abs(), mean_abs)
    } else {
        (value, R::ZERO)
    };
    if octave < plan.n_full {
        amp * value
    } else if octave == plan.n_full && plan.fade_weight > R::ZERO {
        amp * (mean + plan.fade_weight * (value - mean))
    } else {
        amp * mean
    }
}

#[inline(always)]
fn fractal3<R: Real>(p: [R; 3], plan: OctavePlan<R>, params: &FractalParams, absolute: bool) -> R {
    let lacunarity = R::from_f64(params.lacunarity);
    let gain = R::from_f64(params.gain);
    let mean_abs = R::from_f64(params.basis.mean_abs());
    let p = p.map(reduce_integer_coordinate);
    let mut sum = R::ZERO;
    let mut freq = R::ONE;
    let mut amp = R::ONE;
    for octave in 0..params.max_octaves {
        let value = if octave_needed(octave, &plan) {
            basis_noise3(params.basis, p[0] * freq, p[1] * freq, p[2] * freq)
        } else {
            R::ZERO
        };
        sum += octave_term(octave, &plan, amp, value, absolute, mean_abs);
        freq *= lacunarity;
        amp *= gain;
    }
    sum
}

#[inline(always)]
fn fractal4<R: Real>(
    p: [R; 3],
    t: R,
    plan: OctavePlan<R>,
    params: &FractalParams,
    absolute: bool,
) -> R {
    let lacunarity = R::from_f64(params.lacunarity);
    let gain = R::from_f64(params.gain);
    let mean_abs = R::from_f64(params.basis.mean_abs4());
    let p = p.map(reduce_integer_coordinate);
    let t = reduce_integer_coordinate(t);
    let mut sum = R::ZERO;
    let mut freq = R::ONE;
    let mut amp = R::ONE;
    for octave in 0..params.max_octaves {
        let value = if octave_needed(octave, &plan) {
            basis_noise4(
                params.basis,
                p[0] * freq,
                p[1] * freq,
                p[2] * freq,
                t * freq,
            )
        } else {
            R::ZERO
        };
        sum += octave_term(octave, &plan, amp, value, absolute, mean_abs);
        freq *= lacunarity;
        amp *= gain;
    }
    sum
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
