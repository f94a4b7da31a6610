//! Periodic noise and fractals, named as in RenderMan and OSL: `pnoise`,
//! `pturbulence`, `pfbm` — Perlin's improved noise on a lattice that
//! repeats every `period` cells along each axis, so a texture tiles.
//!
//! **The lattice.** Along an axis of period `P` the cell `c = floor(x)` is
//! reduced to `c mod P` and the cell's upper corner is `(c + 1) mod P`:
//! the last cell of a period interpolates towards the first one's
//! gradients. The hash is then the reference's chain over those indices
//! (mod 256), so inside `[0, P − 1)` cells along every axis `pnoise(p, P)`
//! is `noise(p)` bit for bit, and `pnoise(p + k P, P) = pnoise(p, P)` bit
//! for bit for every integer vector `k` for which `p + k P` is computed
//! exactly (its fraction `x − floor(x)` is then the same number).
//!
//! **Periods.** Each axis's period is `floor(period)`, an integer in
//! `[1, MAX_PERIOD]`. A component outside that range (0, negative, NaN,
//! ±∞, or above `MAX_PERIOD`) makes the axis *not periodic*: it keeps
//! Perlin's own lattice, which repeats every 256 cells, so `pnoise(p, 0)`
//! is `noise(p)` bit for bit. (OSL and RenderMan clamp the period to at
//! least 1 instead; 0 meaning "no period along this axis" lets a 2D tile
//! animate along its third axis.)
//!
//! **Fractals.** Octave `i` evaluates noise at `L^i p` on a lattice of
//! period `P · L^i`, so each octave — and the sum — repeats every `P`. The
//! lacunarity `L` must therefore be an integer: a non-integer lacunarity is
//! rounded to the nearest integer ≥ 1, for the frequencies and the periods
//! alike (the language always uses 2). An octave period that is a
//! multiple of 256 is Perlin's lattice itself (the hash sees indices mod
//! 256), and is used as such. Band-limiting, gain and the octave terms are
//! the plain fractal's (`fractal.rs`), so with footprint 0 all octaves are
//! summed, and the footprint rule is the same.
//!
//! **Exactness of the wrap.** `c mod P` is computed in the lane precision
//! as `c − P floor(c / P)` with one correction, exact while
//! `|c| + P ≤ 2^24` (f32; 2^53 in f64): the quotient is at most one too
//! large, the product and the difference are integers below that bound.
//! Larger cells (integers anyway) take f64's exact `fmod`. Non-finite
//! coordinates give NaN, as everywhere.

use super::analytic_gradient::Dual;
use super::basis::NoiseBasis;
use super::batch::{BatchDispatchPath, CHUNK_LANES, current_dispatch_path};
use super::fractal::{
    BandLimitRule, BandLimiter, FractalParams, OctaveLattice, OctavePlan, fractal_sum_on,
    full_plan, octave_plan, octave_term,
};
use super::gradient::{FadeCurve, gradient_noise3, gradient_noise4};
use super::interpolant::Interpolant;
use super::lattice::{
    AxisPeriods, LatticeCoordinate, NoiseLattice, PLAIN_PERIOD, PerlinHash, lattice_cell,
};
use super::real::Real;
#[cfg(target_arch = "x86_64")]
use super::real::{lanes_as, lanes_as_mut};

pub use super::lattice::{MAX_PERIOD, lattice_period};

/// Octave `octave`'s period for a base lattice period `base` (from
/// [`lattice_period`]) and integer lacunarity `lacunarity`: `base · L^i`,
/// or 256 once that is a multiple of 256 (the same hashes) or too large to
/// wrap exactly.
#[inline(always)]
fn octave_period<R: Real>(base: R, lacunarity: f64, octave: u32) -> R {
    let base = base.to_f64();
    let mut period = base;
    for _ in 0..octave {
        period *= lacunarity;
        if plain_octave_period(period) {
            return R::from_f64(PLAIN_PERIOD);
        }
    }
    R::from_f64(period)
}

/// A coordinate on a lattice of period `period` (an integer from
/// [`lattice_period`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PeriodicCoordinate<R> {
    pub x: R,
    pub period: R,
}

impl<R: Real> PeriodicCoordinate<R> {
    /// `(floor(x) mod period, x − floor(x))`, the remainder exact (see the
    /// module documentation); NaN for non-finite `x`.
    #[inline(always)]
    fn wrapped_cell(self) -> (R, R) {
        let floor_x = self.x.floor();
        let period = self.period;
        let remainder = if floor_x.abs() < R::INTEGER_THRESHOLD * R::from_f64(0.5) {
            let mut r = floor_x - (floor_x / period).floor() * period;
            if r < R::ZERO {
                r += period;
            }
            if r >= period {
                r += -period; // exactly r − period (no SubAssign on Real)
            }
            r
        } else {
            // An integer beyond 2^23 (f32) / 2^52 (f64): f64's `%` is exact.
            let r = floor_x.to_f64() % period.to_f64();
            R::from_f64(if r < 0.0 { r + period.to_f64() } else { r })
        };
        (remainder, self.x - floor_x)
    }
}

impl<R: Real> LatticeCoordinate for PeriodicCoordinate<R> {
    type Real = R;
    type Hash = PerlinHash;
    #[inline(always)]
    fn cell(self) -> (u32, R) {
        let ([cell, _], offset) = self.corners();
        (cell, offset)
    }
    #[inline(always)]
    fn corners(self) -> ([u32; 2], R) {
        if self.period == R::from_f64(PLAIN_PERIOD) {
            // Perlin's lattice: exactly the plain coordinate's cell.
            let (cell, offset) = lattice_cell(self.x);
            return ([cell, cell + 1], offset);
        }
        let (remainder, offset) = self.wrapped_cell();
        // remainder ∈ [0, period) or NaN (the saturating cast gives 0).
        let cell = remainder.to_i32_saturating() as u32;
        // (NaN: corners [0, 1], as the vector kernel's; the value is NaN.)
        let upper = if R::from_u32(cell + 1) == self.period && !remainder.is_nan() {
            0
        } else {
            cell + 1
        };
        ([cell & 255, upper & 255], offset)
    }
}

/// The periodic lattice of a fractal sum: base periods per axis and the
/// (integer) lacunarity.
#[derive(Clone, Copy, Debug)]
struct PeriodicLattice<R, const D: usize> {
    periods: [R; D],
    lacunarity: f64,
}

impl<R: Real, const D: usize> OctaveLattice<R, D> for PeriodicLattice<R, D> {
    type Coordinate = PeriodicCoordinate<R>;
    #[inline(always)]
    fn reduce(self, p: [R; D]) -> [R; D] {
        core::array::from_fn(|axis| reduced_coordinate(p[axis], self.periods[axis]))
    }
    #[inline(always)]
    fn octave_point(self, q: [R; D], octave: u32) -> [PeriodicCoordinate<R>; D] {
        core::array::from_fn(|axis| PeriodicCoordinate {
            x: q[axis],
            period: octave_period(self.periods[axis], self.lacunarity, octave),
        })
    }
}

/// A coordinate so large it is an integer reduced modulo its (lattice)
/// period, exactly, so `L^i p` cannot overflow; with an integer L,
/// `L^i (c mod P) ≡ L^i c (mod L^i P)`, so no octave changes.
#[inline(always)]
fn reduced_coordinate<R: Real>(c: R, period: R) -> R {
    if c.abs() >= R::INTEGER_THRESHOLD {
        PeriodicCoordinate { x: c, period }.wrapped_cell().0
    } else {
        c
    }
}

/// The coordinates of a point and its periods, as the kernels take them.
#[inline(always)]
fn periodic_point<R: Real, const D: usize>(
    p: [R; D],
    period: [R; D],
) -> [PeriodicCoordinate<R>; D] {
    core::array::from_fn(|axis| PeriodicCoordinate {
        x: p[axis],
        period: lattice_period(period[axis]),
    })
}

/// `pnoise(p, period)`: improved noise on a lattice of period
/// `floor(period)` per axis (see the module documentation). Range and
/// statistics are `noise`'s.
#[inline(always)]
pub fn periodic_noise3<R: Real>(p: [R; 3], period: [R; 3]) -> R {
    periodic_noise3_interpolant(p, period)
}

#[inline(always)]
fn periodic_noise3_interpolant<R: Real, T: Interpolant<R>>(p: [R; 3], period: [R; 3]) -> T {
    let [x, y, z] = periodic_point(p, period);
    gradient_noise3(x, y, z, FadeCurve::Quintic)
}

/// `pnoise(p, t, period)`: 4D improved noise, periodic along all four axes
/// (a period component outside `[1, MAX_PERIOD]`, e.g. 0 for time, leaves
/// that axis on Perlin's lattice).
#[inline(always)]
pub fn periodic_noise4<R: Real>(p: [R; 3], t: R, period: [R; 4]) -> R {
    periodic_noise4_interpolant(p, t, period)
}

#[inline(always)]
fn periodic_noise4_interpolant<R: Real, T: Interpolant<R>>(p: [R; 3], t: R, period: [R; 4]) -> T {
    let [x, y, z, t] = periodic_point([p[0], p[1], p[2], t], period);
    gradient_noise4(x, y, z, t, FadeCurve::Quintic)
}

/// [`periodic_noise3`] and its partials.
pub fn periodic_noise3_with_gradient<R: Real>(p: [R; 3], period: [R; 3]) -> (R, [R; 3]) {
    let d: Dual<R, 3> = periodic_noise3_interpolant(p, period);
    (d.value, d.partials)
}

/// [`periodic_noise4`] and its partials.
pub fn periodic_noise4_with_gradient<R: Real>(p: [R; 3], t: R, period: [R; 4]) -> (R, [R; 4]) {
    let d: Dual<R, 4> = periodic_noise4_interpolant(p, t, period);
    (d.value, d.partials)
}

/// The fractal parameters a periodic sum runs with: the lacunarity rounded
/// to an integer ≥ 1, Perlin's improved noise as the basis and his
/// lattice (the only basis and lattice this wrap is defined on).
#[inline(always)]
fn periodic_params(params: &FractalParams) -> FractalParams {
    let lacunarity = params.lacunarity.round();
    FractalParams {
        lacunarity: if lacunarity >= 1.0 { lacunarity } else { 1.0 },
        basis: NoiseBasis::GradientQuintic,
        lattice: NoiseLattice::Perlin,
        ..*params
    }
}

#[inline(always)]
fn periodic_fractal<R: Real, T, const D: usize>(
    p: [R; D],
    period: [R; D],
    footprint: R,
    params: &FractalParams,
    turbulence: bool,
) -> T
where
    T: super::fractal::OctaveNoise<R, D>,
{
    let params = periodic_params(params);
    let lattice = PeriodicLattice {
        periods: period.map(lattice_period),
        lacunarity: params.lacunarity,
    };
    let plan: OctavePlan<R> = octave_plan(footprint, &params);
    let mean_abs = R::from_f64(periodic_mean_abs::<D>());
    fractal_sum_on(lattice, p, plan, &params, turbulence, mean_abs)
}

/// `|noise|`'s mean in `D` dimensions (what turbulence's faded octave
/// tends to).
#[inline(always)]
fn periodic_mean_abs<const D: usize>() -> f64 {
    if D == 4 {
        NoiseBasis::GradientQuintic.mean_abs4()
    } else {
        NoiseBasis::GradientQuintic.mean_abs()
    }
}

/// `pturbulence` (`turbulence`) or `pfbm` (otherwise) in 3D: the fractal sum
/// of `fractal.rs` with octave `i` on a lattice of period `period · L^i`,
/// band-limited by `footprint` (0 keeps every octave, bit-identical to the
/// unfiltered sum).
#[inline(always)]
pub fn periodic_fractal3<R: Real>(
    p: [R; 3],
    period: [R; 3],
    footprint: R,
    params: &FractalParams,
    turbulence: bool,
) -> R {
    periodic_fractal(p, period, footprint, params, turbulence)
}

/// [`periodic_fractal3`] over (p, t), periodic along all four axes.
#[inline(always)]
pub fn periodic_fractal4<R: Real>(
    p: [R; 3],
    t: R,
    period: [R; 4],
    footprint: R,
    params: &FractalParams,
    turbulence: bool,
) -> R {
    periodic_fractal([p[0], p[1], p[2], t], period, footprint, params, turbulence)
}

/// [`periodic_fractal3`] and its partials (the footprint held constant).
pub fn periodic_fractal3_with_gradient<R: Real>(
    p: [R; 3],
    period: [R; 3],
    footprint: R,
    params: &FractalParams,
    turbulence: bool,
) -> (R, [R; 3]) {
    let d: Dual<R, 3> = periodic_fractal(p, period, footprint, params, turbulence);
    (d.value, d.partials)
}

/// [`periodic_fractal4`] and its partials.
pub fn periodic_fractal4_with_gradient<R: Real>(
    p: [R; 3],
    t: R,
    period: [R; 4],
    footprint: R,
    params: &FractalParams,
    turbulence: bool,
) -> (R, [R; 4]) {
    let q = [p[0], p[1], p[2], t];
    let d: Dual<R, 4> = periodic_fractal(q, period, footprint, params, turbulence);
    (d.value, d.partials)
}

/// Runs the AVX2 kernel of `simd_x86.rs` (f32 only) over the longest
/// prefix it handles and returns that prefix's length (0 on other paths
/// and in f64, which take the lane loop). `NORMALISE`: the periods are a
/// script's (`lattice_period` applies); otherwise they are lattice
/// periods already (a fractal octave's). `scalar` is the scalar noise at a
/// lane, for vectors the kernel leaves (cells beyond 2^23, NaN).
#[inline(always)]
fn periodic_noise3_simd_prefix<R: Real, const NORMALISE: bool>(
    points: [&[R]; 3],
    periods: [AxisPeriods<'_, R>; 3],
    out: &mut [R],
    scalar: impl Fn(usize) -> R,
) -> usize {
    #[cfg(target_arch = "x86_64")]
    {
        let avx2 = matches!(
            current_dispatch_path(),
            BatchDispatchPath::Avx2 | BatchDispatchPath::Avx512Vl
        );
        if avx2 && let Some(out) = lanes_as_mut::<R, f32>(out) {
            let cast = |s| lanes_as::<R, f32>(s).expect("R is f32");
            let period = |axis| match axis {
                // Exact: R is f32.
                AxisPeriods::Uniform(period) => AxisPeriods::Uniform(R::to_f64(period) as f32),
                AxisPeriods::Lanes(lanes) => AxisPeriods::Lanes(cast(lanes)),
            };
            // (Arrays spelled out: `map`'s closures were calls in the AVX2
            // build, a fifth of the cost of a 64-lane call.)
            let points = [cast(points[0]), cast(points[1]), cast(points[2])];
            let periods = [period(periods[0]), period(periods[1]), period(periods[2])];
            let scalar = |lane: usize| scalar(lane).to_f64() as f32;
            // SAFETY: the path is AVX2 only when the CPU has it.
            return unsafe {
                super::simd_x86::periodic_noise3_f32::<NORMALISE>(points, periods, out, &scalar)
            };
        }
    }
    let _ = (points, periods, out, scalar);
    0
}

/// Periodic improved noise over lanes whose periods are lattice periods
/// already (an octave's, see [`octave_period`]): the AVX2 kernel over the
/// longest prefix it takes, the scalar kernel over the rest.
#[inline(always)]
fn octave_noise3_lanes<R: Real>(
    points: [&[R]; 3],
    periods: [AxisPeriods<'_, R>; 3],
    out: &mut [R],
) {
    let at = |lane: usize| -> R {
        let [x, y, z] = core::array::from_fn(|axis| PeriodicCoordinate {
            x: points[axis][lane],
            period: periods[axis].at(lane),
        });
        gradient_noise3(x, y, z, FadeCurve::Quintic)
    };
    let done = periodic_noise3_simd_prefix::<R, false>(points, periods, out, at);
    for (lane, o) in out.iter_mut().enumerate().skip(done) {
        *o = at(lane);
    }
}

/// [`octave_noise3_lanes`] in 4D (the lane loop: there is no 4D periodic
/// vector kernel).
#[inline(always)]
fn octave_noise4_lanes<R: Real>(
    points: [&[R]; 4],
    periods: [AxisPeriods<'_, R>; 4],
    out: &mut [R],
) {
    for (lane, o) in out.iter_mut().enumerate() {
        let [x, y, z, t] = core::array::from_fn(|axis| PeriodicCoordinate {
            x: points[axis][lane],
            period: periods[axis].at(lane),
        });
        *o = gradient_noise4(x, y, z, t, FadeCurve::Quintic);
    }
}

/// Whether an octave period (an integer, see [`octave_period`]) is
/// Perlin's lattice for good: a multiple of 256 (the same hashes) or too
/// large to wrap exactly.
#[inline(always)]
fn plain_octave_period(period: f64) -> bool {
    // Below 2^23 the period is an exact integer: its low byte decides.
    period > f64::from(1u32 << 23) || (period as u32) % 256 == 0
}

/// The periodic fractal sum over a batch, octave by octave in chunks of
/// [`CHUNK_LANES`] (as `batch::fractal_chunk` sums the plain ones): each
/// lane's plan, base periods and reduced point are made once (an axis's
/// period the same in every lane once per chunk); per octave the chunk's
/// points are scaled, the octave periods follow [`octave_period`]
/// incrementally, the noise runs over the chunk (the vector kernel in 3D),
/// and each lane adds its term. Per lane these are the scalar
/// [`periodic_fractal`]'s operations in its order, so the result is the
/// same bit for bit. (Loops over the axes, not `array::from_fn` or `map`:
/// their closures were calls in the AVX2 build, `floor` a libm call.)
#[inline(always)]
fn periodic_fractal_lanes<R: Real, const D: usize>(
    noise_lanes: impl Fn([&[R]; D], [AxisPeriods<'_, R>; D], &mut [R]),
    points: [&[R]; D],
    periods: [&[R]; D],
    footprints: Option<&[R]>,
    params: &FractalParams,
    turbulence: bool,
    out: &mut [R],
) {
    let n = out.len();
    check_lanes(&points, n);
    check_lanes(&periods, n);
    if let Some(footprints) = footprints {
        check_lanes(&[footprints], n);
    }
    let params = periodic_params(params);
    let limiter = BandLimiter::new(&params, &BandLimitRule::DEFAULT);
    let mean_abs = R::from_f64(periodic_mean_abs::<D>());
    let lacunarity = R::from_f64(params.lacunarity);
    let gain = R::from_f64(params.gain);
    let full = full_plan::<R>(&params);
    let mut plans = [full; CHUNK_LANES];
    let mut reduced = [[R::ZERO; CHUNK_LANES]; D];
    let mut scaled = [[R::ZERO; CHUNK_LANES]; D];
    // Per axis: whether its period is the same in every lane of the chunk,
    // and per lane (lane 0 alone if so) the octave period so far and
    // whether it has become Perlin's lattice (256) for good.
    let mut uniform = [false; D];
    let mut octave_periods = [[0.0f64; CHUNK_LANES]; D];
    let mut plain = [[false; CHUNK_LANES]; D];
    let mut period_lanes = [[R::ZERO; CHUNK_LANES]; D];
    let mut values = [R::ZERO; CHUNK_LANES];
    for (chunk, sums) in out.chunks_mut(CHUNK_LANES).enumerate() {
        let start = chunk * CHUNK_LANES;
        let len = sums.len();
        let mut octaves_needed = params.max_octaves;
        // The fewest full octaves of any lane: below it one plan serves all.
        let mut fewest_full = params.max_octaves;
        if let Some(footprints) = footprints {
            octaves_needed = 0;
            // A plan is a function of the footprint: a lane whose footprint
            // equals the previous lane's takes its plan without the logarithm.
            let mut previous: Option<(R, OctavePlan<R>)> = None;
            for (lane, plan) in plans[..len].iter_mut().enumerate() {
                let footprint = footprints[start + lane];
                *plan = match previous {
                    Some((seen, plan)) if seen == footprint => plan,
                    _ => limiter.plan(footprint),
                };
                previous = Some((footprint, *plan));
                octaves_needed =
                    octaves_needed.max(plan.n_full + u32::from(plan.fade_weight > R::ZERO));
                fewest_full = fewest_full.min(plan.n_full);
            }
        }
        let tracked = |uniform: bool| if uniform { len.min(1) } else { len };
        for axis in 0..D {
            let lanes = &periods[axis][start..start + len];
            let axis_periods = AxisPeriods::of(lanes);
            uniform[axis] = matches!(axis_periods, AxisPeriods::Uniform(_));
            for lane in 0..tracked(uniform[axis]) {
                octave_periods[axis][lane] = lattice_period(lanes[lane]).to_f64();
                plain[axis][lane] = false;
            }
            let from = &points[axis][start..start + len];
            for lane in 0..len {
                let base = octave_periods[axis][if uniform[axis] { 0 } else { lane }];
                reduced[axis][lane] = reduced_coordinate(from[lane], R::from_f64(base));
            }
        }
        let values = &mut values[..len];
        sums.fill(R::ZERO);
        let mut freq = R::ONE;
        let mut amp = R::ONE;
        for octave in 0..params.max_octaves {
            if octave > 0 {
                for axis in 0..D {
                    for lane in 0..tracked(uniform[axis]) {
                        if !plain[axis][lane] {
                            let period = octave_periods[axis][lane] * params.lacunarity;
                            octave_periods[axis][lane] = period;
                            plain[axis][lane] = plain_octave_period(period);
                        }
                    }
                }
            }
            if octave < octaves_needed {
                let mut q: [&[R]; D] = [&[]; D];
                let mut per = [AxisPeriods::Uniform(R::ZERO); D];
                for axis in 0..D {
                    let (from, to) = (&reduced[axis][..len], &mut scaled[axis][..len]);
                    for lane in 0..len {
                        to[lane] = from[lane] * freq;
                    }
                    let period = |lane: usize| {
                        R::from_f64(if plain[axis][lane] {
                            PLAIN_PERIOD
                        } else {
                            octave_periods[axis][lane]
                        })
                    };
                    if uniform[axis] {
                        per[axis] = AxisPeriods::Uniform(period(0));
                    } else {
                        for (lane, slot) in period_lanes[axis][..len].iter_mut().enumerate() {
                            *slot = period(lane);
                        }
                    }
                }
                for axis in 0..D {
                    q[axis] = &scaled[axis][..len];
                    if !uniform[axis] {
                        per[axis] = AxisPeriods::Lanes(&period_lanes[axis][..len]);
                    }
                }
                noise_lanes(q, per, values);
            }
            if octave < fewest_full {
                // Every lane sums this octave in full: the term's case is
                // decided once and the loop vectorises.
                for (sum, &value) in sums.iter_mut().zip(values.iter()) {
                    *sum += octave_term(octave, &full, amp, value, turbulence, mean_abs);
                }
            } else {
                for ((sum, &value), plan) in sums.iter_mut().zip(values.iter()).zip(&plans) {
                    *sum += octave_term(octave, plan, amp, value, turbulence, mean_abs);
                }
            }
            freq *= lacunarity;
            amp *= gain;
        }
    }
}

/// Panics unless every slice has `n` lanes.
fn check_lanes<R>(slices: &[&[R]], n: usize) {
    for slice in slices {
        assert_eq!(
            slice.len(),
            n,
            "periodic noise batch: every input slice must have the output's length"
        );
    }
}

dispatched! {
    /// Batch [`periodic_noise3`]: `points` and `periods` are the x, y, z
    /// lanes; bit for bit the scalar function per lane.
    pub fn periodic_noise3_batch<R: Real>(points: [&[R]; 3], periods: [&[R]; 3], out: &mut [R]) {
        let n = out.len();
        check_lanes(&[points[0], points[1], points[2], periods[0], periods[1], periods[2]], n);
        let scalar = |lane: usize| {
            periodic_noise3(points.map(|a| a[lane]), periods.map(|a| a[lane]))
        };
        let axes = [
            AxisPeriods::of(periods[0]),
            AxisPeriods::of(periods[1]),
            AxisPeriods::of(periods[2]),
        ];
        let done = periodic_noise3_simd_prefix::<R, true>(points, axes, out, scalar);
        for (lane, o) in out.iter_mut().enumerate().skip(done) {
            *o = scalar(lane);
        }
    }
}

dispatched! {
    /// Batch [`periodic_noise4`]: x, y, z, t lanes and their periods.
    pub fn periodic_noise4_batch<R: Real>(points: [&[R]; 4], periods: [&[R]; 4], out: &mut [R]) {
        let n = out.len();
        check_lanes(&points, n);
        check_lanes(&periods, n);
        for (lane, o) in out.iter_mut().enumerate() {
            let [x, y, z, t] = points.map(|axis| axis[lane]);
            *o = periodic_noise4([x, y, z], t, periods.map(|axis| axis[lane]));
        }
    }
}

dispatched! {
    /// Batch [`periodic_fractal3`]; `footprints` None means 0 in every
    /// lane (all octaves).
    pub fn periodic_fractal3_batch<R: Real>(
        points: [&[R]; 3], periods: [&[R]; 3], footprints: Option<&[R]>,
        params: &FractalParams, turbulence: bool, out: &mut [R]
    ) {
        let noise = octave_noise3_lanes::<R>;
        periodic_fractal_lanes(noise, points, periods, footprints, params, turbulence, out)
    }
}

dispatched! {
    /// Batch [`periodic_fractal4`].
    pub fn periodic_fractal4_batch<R: Real>(
        points: [&[R]; 4], periods: [&[R]; 4], footprints: Option<&[R]>,
        params: &FractalParams, turbulence: bool, out: &mut [R]
    ) {
        let noise = octave_noise4_lanes::<R>;
        periodic_fractal_lanes(noise, points, periods, footprints, params, turbulence, out)
    }
}
