//! Splines over knot arrays with RenderMan / OSL `spline` semantics.
//!
//! `spline_catmull_rom(t, knots)`: `t` is clamped to [0, 1]; the first and
//! last knots are tangent controls only, so the curve runs from `knots[1]`
//! (t = 0) to `knots[n-2]` (t = 1) through the `n − 3` segments between the
//! interior knots, each a uniform Catmull-Rom segment. The segment index is
//! `min(floor(t · n_segments), n_segments − 1)` — always in range, also at
//! t = 1 (pbrt-v3's marble clamped it to 1 instead; see the tests).
//!
//! Fewer than 4 knots (not enough for one Catmull-Rom segment): 0 knots give
//! 0, 1 knot gives that knot, 2 or 3 knots fall back to [`spline_linear`]
//! through all of them. NaN `t` is treated as 0 (clamped to the first point),
//! so a finite knot array always gives a finite result.
//!
//! `spline_linear(t, knots)`: piecewise linear through *all* knots at evenly
//! spaced parameters (a linear interpolant needs no tangent knots). Parity
//! with OSL's `"linear"` basis, whose end-knot handling may differ, has not
//! been checked; the language layer should document whichever it exposes.

use super::interpolant::catmull_rom;
use super::real::Real;

/// `t` clamped to [0, 1], NaN → 0.
#[inline(always)]
fn clamp_unit<R: Real>(t: R) -> R {
    if t > R::ONE {
        R::ONE
    } else if t > R::ZERO {
        t
    } else {
        // t ≤ 0, −0 or NaN.
        R::ZERO
    }
}

/// Segment index and local parameter for `n_segments ≥ 1` uniform segments
/// (shared with the slopes `spline_*_dt`).
#[inline(always)]
pub(crate) fn segment<R: Real>(t: R, n_segments: usize) -> (usize, R) {
    let scaled = clamp_unit(t) * R::from_u32(n_segments as u32);
    let index = (scaled.floor().to_i32_saturating().max(0) as usize).min(n_segments - 1);
    (index, scaled - R::from_u32(index as u32))
}

/// Piecewise-linear interpolation through all knots, `t` clamped to [0, 1].
pub fn spline_linear<R: Real>(t: R, knots: &[R]) -> R {
    match knots.len() {
        0 => R::ZERO,
        1 => knots[0],
        n => {
            let (i, local) = segment(t, n - 1);
            knots[i] + local * (knots[i + 1] - knots[i])
        }
    }
}

/// Catmull-Rom spline with OSL semantics (see the module documentation).
pub fn spline_catmull_rom<R: Real>(t: R, knots: &[R]) -> R {
    let n = knots.len();
    if n < 4 {
        return spline_linear(t, knots);
    }
    let (i, local) = segment(t, n - 3);
    catmull_rom(local, knots[i], knots[i + 1], knots[i + 2], knots[i + 3])
}

/// Piecewise-linear colour spline (per channel).
pub fn spline_linear_rgb<R: Real>(t: R, knots: &[[R; 3]]) -> [R; 3] {
    match knots.len() {
        0 => [R::ZERO; 3],
        1 => knots[0],
        n => {
            let (i, local) = segment(t, n - 1);
            let (a, b) = (knots[i], knots[i + 1]);
            [0, 1, 2].map(|c| a[c] + local * (b[c] - a[c]))
        }
    }
}

/// Catmull-Rom colour spline (per channel), OSL semantics.
pub fn spline_catmull_rom_rgb<R: Real>(t: R, knots: &[[R; 3]]) -> [R; 3] {
    let n = knots.len();
    if n < 4 {
        return spline_linear_rgb(t, knots);
    }
    let (i, local) = segment(t, n - 3);
    let k = &knots[i..i + 4];
    [0, 1, 2].map(|c| catmull_rom(local, k[0][c], k[1][c], k[2][c], k[3][c]))
}

/// Which spline a batch call evaluates (`batch::spline_*_batch`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum SplineKind {
    /// [`spline_catmull_rom`].
    CatmullRom,
    /// [`spline_linear`].
    Linear,
}

impl SplineKind {
    /// The scalar function.
    #[inline(always)]
    pub(crate) fn eval<R: Real>(self, t: R, knots: &[R]) -> R {
        match self {
            SplineKind::CatmullRom => spline_catmull_rom(t, knots),
            SplineKind::Linear => spline_linear(t, knots),
        }
    }

    /// The fewest knots with uniform segments of this kind (fewer are the
    /// scalar function's special cases).
    pub(crate) fn min_knots(self) -> usize {
        match self {
            SplineKind::CatmullRom => 4,
            SplineKind::Linear => 2,
        }
    }
}

/// Batch [`spline_catmull_rom_rgb`], structure-of-arrays output.
pub fn spline_catmull_rom_rgb_batch<R: Real>(ts: &[R], knots: &[[R; 3]], out: [&mut [R]; 3]) {
    let [rs, gs, bs] = out;
    assert!(
        ts.len() == rs.len() && ts.len() == gs.len() && ts.len() == bs.len(),
        "spline batch: ts and out lengths differ"
    );
    for (lane, &t) in ts.iter().enumerate() {
        let [r, g, b] = spline_catmull_rom_rgb(t, knots);
        rs[lane] = r;
        gs[lane] = g;
        bs[lane] = b;
    }
}
