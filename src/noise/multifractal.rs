//! Fractal sums with the controls users ask for: a lacunarity, a gain and a
//! fractional octave count given per sample, for fBm, turbulence and
//! Musgrave's ridged and hybrid multifractals (Texturing & Modeling, ch.
//! 16), all band-limited by the footprint as `fractal`'s sums are.
//!
//! With octave `i` at frequency `L^i` and amplitude `g^i` (Perlin's
//! improved noise `n_i = noise(L^i p)` as the basis):
//!
//! - fBm: `Σ g^i n_i`; turbulence: `Σ g^i |n_i|`;
//! - ridged: `s_i = w_i (offset − |n_i|)²` with `w_0 = 1`,
//!   `w_i = clamp(2 s_{i−1}, 0, 1)`, summed as `Σ g^i s_i` (each ridge
//!   sharpens the detail along the ridges below it);
//! - hybrid: `s_i = g^i (n_i + offset)`, `v = Σ w_i s_i` with `w_0 = 1`,
//!   `w_{i+1} = min(w_i, 1) · s_i` (smooth valleys, rough peaks).
//!
//! **Octave weights.** Each octave's term is scaled by the product of two
//! weights, so a count and a footprint both fade rather than pop:
//!
//! - the user's count `n` (clamped to [0, [`MAX_CONTROLLED_OCTAVES`]]; NaN
//!   is 0): octaves below `⌊n⌋` weigh 1, octave `⌊n⌋` weighs `n − ⌊n⌋`,
//!   later ones 0 (so animating `n` is continuous, Blender's "Detail");
//! - the footprint's count `m` ([`bandlimited_octave_count`] for the
//!   lacunarity): 1 below `⌊m⌋`, `smoothstep(0, 1, m − ⌊m⌋)` at `⌊m⌋`,
//!   0 after, where a turbulence octave is replaced by its mean
//!   (`mean |noise|`, as `turbulence(p)` does), others by 0.
//!
//! The ridged weights `w_i` follow the unfiltered signal, so filtering an
//! octave never changes the octaves after it. Lacunarity and gain are used
//! as given (a lacunarity ≤ 1 keeps every octave when the footprint is at
//! most 1, as in `fractal`); coordinates too large to have a fraction are
//! reduced mod 256 first, exactly, as in `fractal`.
//!
//! The batch form evaluates each octave's noise over a chunk of lanes with
//! the vectorised improved-noise batch, then combines per lane with the
//! same operations as the scalar form, so the two agree bit for bit.

// The chunk loops index several same-length lane arrays by the lane number,
// the form the compiler vectorises (as in `vm::exec`).
#![allow(clippy::needless_range_loop)]

use super::analytic_gradient::Dual;
use super::basis::NoiseBasis;
use super::batch::{BatchDispatchPath, current_dispatch_path, improved_noise3_batch};
use super::fractal::{
    FractalParams, OctaveNoise, bandlimited_octave_count, reduce_integer_coordinate,
};
use super::interpolant::Interpolant;
use super::real::Real;
use core::marker::PhantomData;

/// The octave cap of the controlled sums: the user's count is clamped to
/// it. Octave 16 at gain ½ adds 2^-16, below what an 8-bit image shows.
pub const MAX_CONTROLLED_OCTAVES: u32 = 16;

/// Which sum.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FractalKind {
    Fbm,
    Turbulence,
    Ridged,
    Hybrid,
}

impl FractalKind {
    pub fn name(self) -> &'static str {
        match self {
            FractalKind::Fbm => "fbm",
            FractalKind::Turbulence => "turbulence",
            FractalKind::Ridged => "ridged",
            FractalKind::Hybrid => "hybrid",
        }
    }
}

/// The per-sample controls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FractalControls<R> {
    /// The fractional octave count `n`.
    pub octaves: R,
    /// `L`, the frequency ratio of successive octaves.
    pub lacunarity: R,
    /// `g`, the amplitude ratio.
    pub gain: R,
    /// The ridged and hybrid offset (ignored by fBm and turbulence).
    pub offset: R,
}

/// The weights of a count: `(⌊c⌋, c − ⌊c⌋)`, `c` clamped to the cap.
#[inline(always)]
fn split_count<R: Real>(count: R) -> (u32, R) {
    let max = R::from_u32(MAX_CONTROLLED_OCTAVES);
    let c = if count >= max {
        max
    } else if count >= R::ZERO {
        count
    } else {
        R::ZERO
    };
    let whole = c.floor();
    (whole.to_i32_saturating() as u32, c - whole)
}

#[inline(always)]
fn count_weight<R: Real>(octave: u32, (whole, fraction): (u32, R)) -> R {
    if octave < whole {
        R::ONE
    } else if octave == whole {
        fraction
    } else {
        R::ZERO
    }
}

/// The per-lane plan: the user's and the footprint's counts, split.
#[derive(Clone, Copy, Debug)]
struct Plan<R> {
    user: (u32, R),
    band: (u32, R),
    /// Octaves with a term: those of non-zero user weight.
    terms: u32,
    /// Octaves that need a noise value: non-zero weight in both counts.
    needed: u32,
}

/// The octaves of non-zero weight under a split count.
#[inline(always)]
fn weighted_octaves<R: Real>((whole, fraction): (u32, R)) -> u32 {
    let n = if fraction > R::ZERO { whole + 1 } else { whole };
    n.min(MAX_CONTROLLED_OCTAVES)
}

#[inline(always)]
fn plan<R: Real>(controls: &FractalControls<R>, footprint: R) -> Plan<R> {
    let user = split_count(controls.octaves);
    let params = FractalParams {
        max_octaves: MAX_CONTROLLED_OCTAVES,
        lacunarity: controls.lacunarity.to_f64(),
        ..FractalParams::default()
    };
    // A point sample keeps every octave: `bandlimited_octave_count` gives
    // its maximum at a zero width under every finite lacunarity (∞ gives
    // ∞/∞ there), so skip its logarithms in that common case.
    let count = if footprint == R::ZERO && controls.lacunarity.to_f64().is_finite() {
        R::from_u32(params.max_octaves)
    } else {
        bandlimited_octave_count(footprint, &params)
    };
    let (band_whole, band_fraction) = split_count(count);
    let x = band_fraction;
    let smooth = x * x * (R::from_f64(3.0) - R::from_f64(2.0) * x);
    let band = (band_whole, smooth);
    let terms = weighted_octaves(user);
    let needed = terms.min(weighted_octaves(band));
    Plan {
        user,
        band,
        terms,
        needed,
    }
}

/// The value part of what the sums carry, for the comparisons of the
/// ridged weight's clamp and the hybrid's cap.
trait Valued<R: Real>: Interpolant<R> {
    fn value(self) -> R;
}

impl<R: Real> Valued<R> for R {
    #[inline(always)]
    fn value(self) -> R {
        self
    }
}

impl<R: Real> Valued<R> for Dual<R, 3> {
    #[inline(always)]
    fn value(self) -> R {
        self.value
    }
}

/// `min(max(x, 0), 1)` on the value, passing the partials where inside.
#[inline(always)]
fn clamp01<R: Real, T: Valued<R>>(x: T) -> T {
    if x.value() < R::ZERO {
        T::constant(R::ZERO)
    } else if x.value() > R::ONE {
        T::constant(R::ONE)
    } else {
        x
    }
}

/// The running state of one lane's sum.
#[derive(Clone, Copy)]
struct Accumulator<R, T> {
    sum: T,
    /// Ridged: the previous unfiltered signal; hybrid: the weight.
    carry: T,
    precision: PhantomData<R>,
}

impl<R: Real, T: Valued<R>> Accumulator<R, T> {
    fn new(kind: FractalKind) -> Self {
        let start = match kind {
            FractalKind::Ridged | FractalKind::Hybrid => R::ONE,
            _ => R::ZERO,
        };
        Accumulator {
            sum: T::constant(R::ZERO),
            carry: T::constant(start),
            precision: PhantomData,
        }
    }

    /// Adds octave `octave` of amplitude `amp` and noise `n`.
    #[inline(always)]
    fn add(&mut self, kind: FractalKind, octave: u32, amp: R, n: T, plan: &Plan<R>, offset: R) {
        let user = count_weight(octave, plan.user);
        let band = count_weight(octave, plan.band);
        let weight = T::constant(user * band);
        let amp = T::constant(amp);
        match kind {
            FractalKind::Fbm => self.sum = self.sum + amp * (weight * n),
            FractalKind::Turbulence => {
                // The footprint's dropped part is the octave's mean.
                let mean = T::constant(R::from_f64(NoiseBasis::GradientQuintic.mean_abs()));
                // Unfiltered octaves add |n| itself, as `turbulence(p)` does.
                let filtered = if band == R::ONE {
                    n.abs()
                } else {
                    mean + T::constant(band) * (n.abs() - mean)
                };
                self.sum = self.sum + amp * (T::constant(user) * filtered);
            }
            FractalKind::Ridged => {
                let ridge = T::constant(offset) - n.abs();
                let w = if octave == 0 {
                    T::constant(R::ONE)
                } else {
                    clamp01(T::constant(R::from_f64(2.0)) * self.carry)
                };
                let signal = w * (ridge * ridge);
                self.sum = self.sum + amp * (weight * signal);
                self.carry = signal;
            }
            FractalKind::Hybrid => {
                let signal = amp * (n + T::constant(offset));
                let w = if self.carry.value() > R::ONE {
                    T::constant(R::ONE)
                } else {
                    self.carry
                };
                self.sum = self.sum + weight * (w * signal);
                self.carry = w * signal;
            }
        }
    }
}

/// What a dropped octave still adds (turbulence's mean), so octaves past
/// `plan.needed` need no noise value.
#[inline(always)]
fn dropped_term<R: Real>(kind: FractalKind, octave: u32, amp: R, plan: &Plan<R>) -> R {
    if kind == FractalKind::Turbulence {
        amp * (count_weight(octave, plan.user)
            * R::from_f64(NoiseBasis::GradientQuintic.mean_abs()))
    } else {
        R::ZERO
    }
}

#[inline(always)]
fn controlled_sum<R: Real, T: Valued<R> + OctaveNoise<R, 3>>(
    kind: FractalKind,
    p: [R; 3],
    controls: &FractalControls<R>,
    footprint: R,
) -> T {
    let plan = plan(controls, footprint);
    let p = p.map(reduce_integer_coordinate);
    let mut acc = Accumulator::<R, T>::new(kind);
    let mut freq = R::ONE;
    let mut amp = R::ONE;
    for octave in 0..plan.terms {
        if octave < plan.needed {
            let n = T::octave_noise(NoiseBasis::GradientQuintic, p.map(|c| c * freq), freq);
            acc.add(kind, octave, amp, n, &plan, controls.offset);
        } else {
            acc.sum = acc.sum + T::constant(dropped_term(kind, octave, amp, &plan));
        }
        freq *= controls.lacunarity;
        amp *= controls.gain;
    }
    acc.sum
}

/// A controlled fractal sum at `p` for a sample of size `footprint` (0: a
/// point sample, every requested octave).
pub fn controlled_fractal3<R: Real>(
    kind: FractalKind,
    p: [R; 3],
    controls: &FractalControls<R>,
    footprint: R,
) -> R {
    controlled_sum::<R, R>(kind, p, controls, footprint)
}

/// [`controlled_fractal3`] and its partials with respect to `p` (the
/// footprint and controls held fixed).
pub fn controlled_fractal3_with_gradient<R: Real>(
    kind: FractalKind,
    p: [R; 3],
    controls: &FractalControls<R>,
    footprint: R,
) -> (R, [R; 3]) {
    let d = controlled_sum::<R, Dual<R, 3>>(kind, p, controls, footprint);
    (d.value, d.partials)
}

/// Lanes per chunk of [`controlled_fractal3_batch`].
const CHUNK: usize = 64;

/// One chunk's per-lane state, as arrays (so the combine loop vectorises).
struct ChunkState<R> {
    user_whole: [u32; CHUNK],
    user_fraction: [R; CHUNK],
    band_whole: [u32; CHUNK],
    band_fraction: [R; CHUNK],
    terms: [u32; CHUNK],
    needed: [u32; CHUNK],
    p: [[R; CHUNK]; 3],
    freq: [R; CHUNK],
    amp: [R; CHUNK],
    lacunarity: [R; CHUNK],
    gain: [R; CHUNK],
    offset: [R; CHUNK],
    sum: [R; CHUNK],
    carry: [R; CHUNK],
}

/// Octave `octave` of every lane of a chunk: the scalar loop body of
/// [`controlled_sum`] with its branches as selects (a lane past its terms
/// keeps its state; one past its needed octaves adds the dropped term),
/// so the loop has no data-dependent branch. `kind` is a constant at each
/// (inlined) call, so the match folds away.
#[inline(always)]
fn combine_octave<R: Real>(
    kind: FractalKind,
    octave: u32,
    noise: &[R; CHUNK],
    s: &mut ChunkState<R>,
) {
    for l in 0..CHUNK {
        let plan = Plan {
            user: (s.user_whole[l], s.user_fraction[l]),
            band: (s.band_whole[l], s.band_fraction[l]),
            terms: s.terms[l],
            needed: s.needed[l],
        };
        let active = octave < plan.terms;
        let needed = octave < plan.needed;
        let mut acc = Accumulator::<R, R> {
            sum: s.sum[l],
            carry: s.carry[l],
            precision: PhantomData,
        };
        let dropped = acc.sum + dropped_term(kind, octave, s.amp[l], &plan);
        acc.add(kind, octave, s.amp[l], noise[l], &plan, s.offset[l]);
        let sum = if needed { acc.sum } else { dropped };
        s.sum[l] = if active { sum } else { s.sum[l] };
        s.carry[l] = if active && needed {
            acc.carry
        } else {
            s.carry[l]
        };
        let (freq, amp) = (s.freq[l] * s.lacunarity[l], s.amp[l] * s.gain[l]);
        s.freq[l] = if active { freq } else { s.freq[l] };
        s.amp[l] = if active { amp } else { s.amp[l] };
    }
}

/// One chunk of [`controlled_fractal3_batch`] (`len` ≤ [`CHUNK`] lanes
/// from `start`); lanes past `len` are padded with no terms.
#[inline(always)]
fn controlled_chunk<R: Real>(
    kind: FractalKind,
    columns: [&[R]; 8],
    start: usize,
    len: usize,
    out: &mut [R],
) {
    let [xs, ys, zs, octaves, lacunarity, gain, offset, footprint] = columns;
    let zero = [R::ZERO; CHUNK];
    let mut s = ChunkState {
        user_whole: [0; CHUNK],
        user_fraction: zero,
        band_whole: [0; CHUNK],
        band_fraction: zero,
        terms: [0; CHUNK],
        needed: [0; CHUNK],
        p: [zero; 3],
        freq: [R::ONE; CHUNK],
        amp: [R::ONE; CHUNK],
        lacunarity: zero,
        gain: zero,
        offset: zero,
        sum: [Accumulator::<R, R>::new(kind).sum; CHUNK],
        carry: [Accumulator::<R, R>::new(kind).carry; CHUNK],
    };
    let mut octave_end = 0;
    for l in 0..len {
        let i = start + l;
        let c = FractalControls {
            octaves: octaves[i],
            lacunarity: lacunarity[i],
            gain: gain[i],
            offset: offset[i],
        };
        let plan = plan(&c, footprint[i]);
        octave_end = octave_end.max(plan.terms);
        (s.user_whole[l], s.user_fraction[l]) = plan.user;
        (s.band_whole[l], s.band_fraction[l]) = plan.band;
        (s.terms[l], s.needed[l]) = (plan.terms, plan.needed);
        (s.lacunarity[l], s.gain[l], s.offset[l]) = (c.lacunarity, c.gain, c.offset);
        let q = [xs[i], ys[i], zs[i]].map(reduce_integer_coordinate);
        for a in 0..3 {
            s.p[a][l] = q[a];
        }
    }
    let mut q = [zero; 3];
    let mut noise = zero;
    if uniform_controls(columns, start, len) {
        let first = FractalControls {
            octaves: octaves[start],
            lacunarity: lacunarity[start],
            gain: gain[start],
            offset: offset[start],
        };
        uniform_chunk(kind, &first, plan(&first, footprint[start]), len, &mut s);
        out[start..start + len].copy_from_slice(&s.sum[..len]);
        return;
    }
    for octave in 0..octave_end {
        for a in 0..3 {
            for l in 0..CHUNK {
                q[a][l] = s.p[a][l] * s.freq[l];
            }
        }
        improved_noise3_batch(&q[0][..len], &q[1][..len], &q[2][..len], &mut noise[..len]);
        combine_octave(kind, octave, &noise, &mut s);
    }
    out[start..start + len].copy_from_slice(&s.sum[..len]);
}

/// Whether every lane of the chunk has the first lane's controls and
/// footprint, bit for bit (a script's constant controls), so one plan and
/// one frequency and amplitude serve the chunk.
#[inline(always)]
fn uniform_controls<R: Real>(columns: [&[R]; 8], start: usize, len: usize) -> bool {
    columns[3..].iter().all(|column| {
        let lanes = &column[start..start + len];
        let first = lanes[0].to_f64().to_bits();
        lanes.iter().all(|x| x.to_f64().to_bits() == first)
    })
}

/// [`controlled_chunk`] when the controls are uniform: the plan's tests
/// are the same in every lane, so each octave is one noise batch and a
/// branch-free combine — the per-lane path's operations, in its order
/// (bit for bit the scalar sum).
#[inline(always)]
fn uniform_chunk<R: Real>(
    kind: FractalKind,
    controls: &FractalControls<R>,
    plan: Plan<R>,
    len: usize,
    s: &mut ChunkState<R>,
) {
    let mut q = [[R::ZERO; CHUNK]; 3];
    let mut noise = [R::ZERO; CHUNK];
    let (mut freq, mut amp) = (R::ONE, R::ONE);
    for octave in 0..plan.terms {
        if octave < plan.needed {
            for a in 0..3 {
                for l in 0..CHUNK {
                    q[a][l] = s.p[a][l] * freq;
                }
            }
            improved_noise3_batch(&q[0][..len], &q[1][..len], &q[2][..len], &mut noise[..len]);
            for l in 0..CHUNK {
                let mut acc = Accumulator::<R, R> {
                    sum: s.sum[l],
                    carry: s.carry[l],
                    precision: PhantomData,
                };
                acc.add(kind, octave, amp, noise[l], &plan, controls.offset);
                (s.sum[l], s.carry[l]) = (acc.sum, acc.carry);
            }
        } else {
            let dropped = dropped_term(kind, octave, amp, &plan);
            for l in 0..CHUNK {
                s.sum[l] += dropped;
            }
        }
        freq *= controls.lacunarity;
        amp *= controls.gain;
    }
}

dispatched! {
    /// [`controlled_fractal3_batch`] over its eight input columns (x, y,
    /// z, octaves, lacunarity, gain, offset, footprint), compiled for each
    /// dispatch path.
    pub fn controlled_columns<R: Real>(kind: FractalKind, columns: [&[R]; 8], out: &mut [R]) {
        let n = out.len();
        assert!(
            columns.iter().all(|s| s.len() == n),
            "every input slice must have the output's length"
        );
        for start in (0..n).step_by(CHUNK) {
            let len = CHUNK.min(n - start);
            // One instance per kind, so each chunk's combine is branch free.
            match kind {
                FractalKind::Fbm => controlled_chunk(FractalKind::Fbm, columns, start, len, out),
                FractalKind::Turbulence => {
                    controlled_chunk(FractalKind::Turbulence, columns, start, len, out)
                }
                FractalKind::Ridged => {
                    controlled_chunk(FractalKind::Ridged, columns, start, len, out)
                }
                FractalKind::Hybrid => {
                    controlled_chunk(FractalKind::Hybrid, columns, start, len, out)
                }
            }
        }
    }
}

/// Batch [`controlled_fractal3`]: one slice per argument, each as long as
/// `out`; bit for bit the scalar form.
///
/// # Panics
/// If the slices differ in length.
#[allow(clippy::too_many_arguments)]
pub fn controlled_fractal3_batch<R: Real>(
    kind: FractalKind,
    xs: &[R],
    ys: &[R],
    zs: &[R],
    octaves: &[R],
    lacunarity: &[R],
    gain: &[R],
    offset: &[R],
    footprint: &[R],
    out: &mut [R],
) {
    let columns = [xs, ys, zs, octaves, lacunarity, gain, offset, footprint];
    controlled_columns(kind, columns, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn controls(octaves: f64) -> FractalControls<f64> {
        FractalControls {
            octaves,
            lacunarity: 2.0,
            gain: 0.5,
            offset: 1.0,
        }
    }

    /// With integer octaves, L = 2, g = ½ and a point sample, the
    /// controlled fBm and turbulence are the plain sums bit for bit.
    #[test]
    fn integer_counts_are_the_plain_sums() {
        let params = FractalParams {
            max_octaves: 5,
            ..FractalParams::default()
        };
        for p in [[0.3, 1.7, -2.2], [10.25, -3.5, 0.125]] {
            assert_eq!(
                controlled_fractal3(FractalKind::Fbm, p, &controls(5.0), 0.0),
                super::super::fractal::fbm3(p, &params)
            );
            assert_eq!(
                controlled_fractal3(FractalKind::Turbulence, p, &controls(5.0), 0.0),
                super::super::fractal::turbulence3(p, &params)
            );
        }
    }
}
