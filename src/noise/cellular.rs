//! Cellular noise (Worley 1996): one feature point per integer cell, and
//! the distances from a point to the nearest (F1) and second-nearest (F2)
//! of them; plus the per-cell hashes behind it (`cellnoise`, `hash`).
//!
//! **The feature point** of cell `c` (integer coordinates) is
//! `c + 0.5 + jitter · (r − 0.5)` per axis, with `r` in [0, 1) from the
//! cell's hash; `jitter` is clamped to [0, 1] (NaN counts as 0), so 0 is
//! a regular grid of cell centres and 1 spreads the points over the whole
//! cell. **The search** visits the 3^n cells around the point's own cell
//! (x fastest, offsets −1, 0, 1), keeping the first strict minimum, as
//! Worley, Blender and FastNoise do: F1 is exact; F2 can exceed the true
//! second distance where a point two cells away is nearer (possible only
//! for jitter near 1, and rare).
//!
//! **Hashing** (integer only, so f32 and f64 agree): a cell's hash folds its
//! coordinates (`floor(x)` as a wrapping 32-bit integer, saturating past
//! ±2^31) through Wellons' `lowbias32` mixer; the point's offsets and the
//! cell id take 24 bits of further mixes, so they are exact in f32.
//! `tests/golden/cellular.py` implements the same definition independently.
//!
//! Distances are computed from `p − floor(p)` and the integer offsets, so
//! they keep full precision wherever the fraction does. A NaN or infinite
//! coordinate gives NaN in every output (through an `x · 0` guard, branch
//! free). The batch form equals the scalar form bit for bit: both run the
//! same lane kernel ([`search`]), the batch over 8 lanes at once (compiled
//! for AVX2 on x86-64 when the CPU has it) and the scalar over one.

use super::batch::{BatchDispatchPath, current_dispatch_path};
use super::real::Real;

/// The distance a cellular search measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CellMetric {
    /// `sqrt(Σ d²)`.
    Euclidean,
    /// `Σ |d|` (city block).
    Manhattan,
    /// `max |d|`.
    Chebyshev,
}

impl CellMetric {
    pub const ALL: [CellMetric; 3] = [
        CellMetric::Euclidean,
        CellMetric::Manhattan,
        CellMetric::Chebyshev,
    ];

    /// The metric the language numbers `index` (0, 1, 2 in [`Self::ALL`]'s order).
    pub fn from_index(index: i64) -> Option<CellMetric> {
        usize::try_from(index)
            .ok()
            .and_then(|i| Self::ALL.get(i).copied())
    }

    pub fn name(self) -> &'static str {
        match self {
            CellMetric::Euclidean => "euclidean",
            CellMetric::Manhattan => "manhattan",
            CellMetric::Chebyshev => "chebyshev",
        }
    }
}

/// What a cellular call returns.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CellFeature {
    /// Distance to the nearest feature point.
    F1,
    /// Distance to the second-nearest feature point.
    F2,
    /// `F2 − F1`: 0 on the cell borders (edges, cracks, mortar).
    Edge,
    /// The nearest point's cell id in [0, 1): a stable per-cell random value.
    Id,
    /// One coordinate (axis 0 = x, …) of the nearest feature point.
    Point(u8),
}

impl CellFeature {
    /// The name disassembly prints (`f1`, `edge`, `point.x`, …).
    pub fn name(self) -> &'static str {
        match self {
            CellFeature::F1 => "f1",
            CellFeature::F2 => "f2",
            CellFeature::Edge => "edge",
            CellFeature::Id => "id",
            CellFeature::Point(0) => "point.x",
            CellFeature::Point(1) => "point.y",
            CellFeature::Point(2) => "point.z",
            CellFeature::Point(_) => "point.w",
        }
    }

    /// Whether the feature is continuous with non-zero partials (the
    /// distances); ids and points are piecewise constant.
    pub fn is_distance(self) -> bool {
        matches!(self, CellFeature::F1 | CellFeature::F2 | CellFeature::Edge)
    }
}

/// Wellons' `lowbias32` integer mixer (bias 0.17, a full-avalanche 32-bit
/// permutation).
#[inline(always)]
fn mix(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// The start of every cell hash (the fractional bits of the golden ratio).
const HASH_SEED: u32 = 0x9e37_79b9;

/// Per-axis salts for the feature point's offsets (and the id's, last).
const OFFSET_SALT: [u32; 5] = [
    0x68e3_1da4,
    0xb529_7a4d,
    0x1b56_c4e9,
    0x7f4a_7c15,
    0x2c1b_3c6d,
];

/// The hash of the integer cell `cell` (coordinates as wrapping u32).
#[inline(always)]
fn hash_cell<const D: usize>(cell: [u32; D]) -> u32 {
    let mut h = HASH_SEED;
    for c in cell {
        h = mix(h ^ c);
    }
    h
}

/// 24 bits of `h` mixed with `salt`, as a float in [0, 1) (exact in f32).
#[inline(always)]
fn unit<R: Real>(h: u32, salt: u32) -> R {
    R::from_u32(mix(h ^ salt) >> 8) * R::from_f64(1.0 / 16_777_216.0)
}

/// `floor(x)` as a wrapping 32-bit cell index, and `x − floor(x)`.
#[inline(always)]
fn cell_of<R: Real>(x: R) -> (u32, R) {
    let f = x.floor();
    (f.to_i32_saturating() as u32, x - f)
}

/// `jitter` clamped to [0, 1], NaN as 0.
#[inline(always)]
fn clamp_jitter<R: Real>(jitter: R) -> R {
    if jitter >= R::ONE {
        R::ONE
    } else if jitter >= R::ZERO {
        jitter
    } else {
        R::ZERO
    }
}

/// 0 for a finite point, NaN otherwise: added to every output.
#[inline(always)]
fn nan_guard<R: Real, const D: usize>(p: &[R; D]) -> R {
    let mut g = R::ZERO;
    for &x in p {
        // x · 0 is 0 for finite x, NaN for NaN or ±∞ (no branch, vectorises).
        g += x * R::ZERO;
    }
    g
}

/// A metric's comparison key of an offset `d` (the squared length for
/// Euclidean, so no square root per candidate) and the distance of a key.
trait Metric {
    fn key<R: Real, const D: usize>(d: &[R; D]) -> R;
    fn distance<R: Real>(key: R) -> R;
    /// `∂ distance / ∂ p` for the offset `d = p − q` and its distance.
    fn gradient<R: Real, const D: usize>(d: &[R; D], distance: R) -> [R; D];
}

struct Euclidean;
struct Manhattan;
struct Chebyshev;

impl Metric for Euclidean {
    #[inline(always)]
    fn key<R: Real, const D: usize>(d: &[R; D]) -> R {
        let mut k = d[0] * d[0];
        for &x in &d[1..] {
            k += x * x;
        }
        k
    }
    #[inline(always)]
    fn distance<R: Real>(key: R) -> R {
        key.sqrt()
    }
    fn gradient<R: Real, const D: usize>(d: &[R; D], distance: R) -> [R; D] {
        if distance > R::ZERO {
            d.map(|x| x / distance)
        } else {
            [R::ZERO; D]
        }
    }
}

impl Metric for Manhattan {
    #[inline(always)]
    fn key<R: Real, const D: usize>(d: &[R; D]) -> R {
        let mut k = d[0].abs();
        for &x in &d[1..] {
            k += x.abs();
        }
        k
    }
    #[inline(always)]
    fn distance<R: Real>(key: R) -> R {
        key
    }
    fn gradient<R: Real, const D: usize>(d: &[R; D], _distance: R) -> [R; D] {
        d.map(sign)
    }
}

impl Metric for Chebyshev {
    #[inline(always)]
    fn key<R: Real, const D: usize>(d: &[R; D]) -> R {
        let mut k = d[0].abs();
        for &x in &d[1..] {
            let a = x.abs();
            k = if a > k { a } else { k };
        }
        k
    }
    #[inline(always)]
    fn distance<R: Real>(key: R) -> R {
        key
    }
    fn gradient<R: Real, const D: usize>(d: &[R; D], _distance: R) -> [R; D] {
        // The first axis of largest |d| is the one the distance follows.
        let mut axis = 0;
        for a in 1..D {
            if d[a].abs() > d[axis].abs() {
                axis = a;
            }
        }
        let mut g = [R::ZERO; D];
        g[axis] = sign(d[axis]);
        g
    }
}

#[inline(always)]
fn sign<R: Real>(x: R) -> R {
    if x > R::ZERO {
        R::ONE
    } else if x < R::ZERO {
        -R::ONE
    } else {
        R::ZERO
    }
}

/// The offset (−1, 0 or 1 per axis) of neighbour `n` of the 3^D searched.
#[inline(always)]
fn neighbour_offset<const D: usize>(n: usize) -> [i32; D] {
    let mut offset = [0; D];
    let mut rest = n;
    for o in &mut offset {
        *o = (rest % 3) as i32 - 1;
        rest /= 3;
    }
    offset
}

/// A neighbour offset (−1, 0, 1) as a float.
#[inline(always)]
fn offset_real<R: Real>(offset: i32) -> R {
    R::from_f64(f64::from(offset))
}

/// The searched cells' count, 3^D.
const fn neighbour_count(d: usize) -> usize {
    3usize.pow(d as u32)
}

/// The result of one search on `N` lanes: the F1 and F2 keys and which
/// neighbour (an index for [`neighbour_offset`]) holds each point.
struct Search<R, const D: usize, const N: usize> {
    cell: [[u32; N]; D],
    frac: [[R; N]; D],
    jitter: [R; N],
    key1: [R; N],
    key2: [R; N],
    nearest: [u32; N],
    second: [u32; N],
}

/// The feature point of the cell at `cell + offset`, relative to that
/// cell's corner (so in [0, 1) per axis), and the cell's hash.
#[inline(always)]
fn feature_in_cell<R: Real, const D: usize>(
    cell: [u32; D],
    offset: [i32; D],
    jitter: R,
) -> ([R; D], u32) {
    let mut neighbour = [0u32; D];
    for a in 0..D {
        neighbour[a] = cell[a].wrapping_add(offset[a] as u32);
    }
    let h = hash_cell(neighbour);
    let half = R::from_f64(0.5);
    let mut q = [R::ZERO; D];
    for a in 0..D {
        let r: R = unit(h, OFFSET_SALT[a]);
        q[a] = half + jitter * (r - half);
    }
    (q, h)
}

/// The lane kernel: the 3^D-cell search on `N` lanes at once, written as
/// selects so the lane loop vectorises. Scalar calls use `N = 1`.
#[inline(always)]
fn search<R: Real, M: Metric, const D: usize, const N: usize>(
    p: &[[R; N]; D],
    jitter: &[R; N],
) -> Search<R, D, N> {
    let mut cell = [[0u32; N]; D];
    let mut frac = [[R::ZERO; N]; D];
    for a in 0..D {
        for l in 0..N {
            (cell[a][l], frac[a][l]) = cell_of(p[a][l]);
        }
    }
    let jitter = jitter.map(clamp_jitter);
    let infinity = R::from_f64(f64::INFINITY);
    let mut key1 = [infinity; N];
    let mut key2 = [infinity; N];
    let mut nearest = [0u32; N];
    let mut second = [0u32; N];
    for n in 0..neighbour_count(D) {
        let offset = neighbour_offset::<D>(n);
        for l in 0..N {
            let lane_cell = core::array::from_fn(|a| cell[a][l]);
            let (q, _) = feature_in_cell(lane_cell, offset, jitter[l]);
            let d: [R; D] =
                core::array::from_fn(|a| frac[a][l] - (offset_real::<R>(offset[a]) + q[a]));
            let key = M::key(&d);
            let closer = key < key1[l];
            let nearer_than_second = key < key2[l];
            key2[l] = if closer {
                key1[l]
            } else if nearer_than_second {
                key
            } else {
                key2[l]
            };
            second[l] = if closer {
                nearest[l]
            } else if nearer_than_second {
                n as u32
            } else {
                second[l]
            };
            key1[l] = if closer { key } else { key1[l] };
            nearest[l] = if closer { n as u32 } else { nearest[l] };
        }
    }
    Search {
        cell,
        frac,
        jitter,
        key1,
        key2,
        nearest,
        second,
    }
}

/// Everything a cellular search finds at one point, with the partials of
/// the two distances.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cells<R, const D: usize> {
    pub f1: R,
    pub f2: R,
    /// The nearest point's cell id in [0, 1).
    pub id: R,
    /// The nearest feature point.
    pub point: [R; D],
    /// `∂F1/∂p` and `∂F2/∂p` (zero where the metric has no derivative).
    pub f1_gradient: [R; D],
    pub f2_gradient: [R; D],
}

impl<R: Real, const D: usize> Cells<R, D> {
    /// The value of `feature`.
    pub fn feature(&self, feature: CellFeature) -> R {
        match feature {
            CellFeature::F1 => self.f1,
            CellFeature::F2 => self.f2,
            CellFeature::Edge => self.f2 - self.f1,
            CellFeature::Id => self.id,
            CellFeature::Point(axis) => self.point[usize::from(axis)],
        }
    }

    /// The partials of `feature` (0 for ids and points).
    pub fn feature_gradient(&self, feature: CellFeature) -> [R; D] {
        match feature {
            CellFeature::F1 => self.f1_gradient,
            CellFeature::F2 => self.f2_gradient,
            CellFeature::Edge => {
                core::array::from_fn(|a| self.f2_gradient[a] - self.f1_gradient[a])
            }
            CellFeature::Id | CellFeature::Point(_) => [R::ZERO; D],
        }
    }
}

fn cells_with<R: Real, M: Metric, const D: usize>(p: [R; D], jitter: R) -> Cells<R, D> {
    let lanes = p.map(|x| [x]);
    let s = search::<R, M, D, 1>(&lanes, &[jitter]);
    let guard = nan_guard(&p);
    let cell = core::array::from_fn(|a| s.cell[a][0]);
    let frac: [R; D] = core::array::from_fn(|a| s.frac[a][0]);
    let (o1, o2) = (
        neighbour_offset::<D>(s.nearest[0] as usize),
        neighbour_offset::<D>(s.second[0] as usize),
    );
    let (q1, h1) = feature_in_cell(cell, o1, s.jitter[0]);
    let (q2, _) = feature_in_cell(cell, o2, s.jitter[0]);
    let f1 = M::distance(s.key1[0]) + guard;
    let f2 = M::distance(s.key2[0]) + guard;
    let d1: [R; D] = core::array::from_fn(|a| frac[a] - (offset_real::<R>(o1[a]) + q1[a]));
    let d2: [R; D] = core::array::from_fn(|a| frac[a] - (offset_real::<R>(o2[a]) + q2[a]));
    Cells {
        f1,
        f2,
        id: unit::<R>(h1, OFFSET_SALT[4]) + guard,
        // The point from its own cell's corner (an exact integer), so it
        // does not depend on which neighbouring cell p is in.
        point: core::array::from_fn(|a| {
            ((p[a] - frac[a]) + offset_real::<R>(o1[a])) + q1[a] + guard
        }),
        f1_gradient: M::gradient(&d1, f1),
        f2_gradient: M::gradient(&d2, f2),
    }
}

/// Cellular noise at `p` (2, 3 or 4 coordinates): F1, F2, the nearest
/// cell's id and point, and the distances' partials.
pub fn cellular<R: Real, const D: usize>(p: [R; D], jitter: R, metric: CellMetric) -> Cells<R, D> {
    match metric {
        CellMetric::Euclidean => cells_with::<R, Euclidean, D>(p, jitter),
        CellMetric::Manhattan => cells_with::<R, Manhattan, D>(p, jitter),
        CellMetric::Chebyshev => cells_with::<R, Chebyshev, D>(p, jitter),
    }
}

/// Lanes per chunk of [`cellular3_batch`] (one AVX2 f32 vector).
const BATCH_LANES: usize = 8;

/// F1, F2 or F2 − F1 of 8 lanes from their search (ids and points take
/// the scalar path: they need a second hash per lane).
#[inline(always)]
fn distances_chunk<R: Real, M: Metric>(
    xs: &[R],
    ys: &[R],
    zs: &[R],
    jitter: &[R],
    feature: CellFeature,
    out: &mut [R],
) {
    let p: [[R; BATCH_LANES]; 3] = [
        core::array::from_fn(|l| xs[l]),
        core::array::from_fn(|l| ys[l]),
        core::array::from_fn(|l| zs[l]),
    ];
    let j: [R; BATCH_LANES] = core::array::from_fn(|l| jitter[l]);
    let s = search::<R, M, 3, BATCH_LANES>(&p, &j);
    for l in 0..BATCH_LANES {
        let guard = nan_guard(&[p[0][l], p[1][l], p[2][l]]);
        let f1 = M::distance(s.key1[l]) + guard;
        let f2 = M::distance(s.key2[l]) + guard;
        out[l] = match feature {
            CellFeature::F1 => f1,
            CellFeature::F2 => f2,
            _ => f2 - f1,
        };
    }
}

fn distances_batch<R: Real, M: Metric>(
    xs: &[R],
    ys: &[R],
    zs: &[R],
    jitter: &[R],
    feature: CellFeature,
    out: &mut [R],
) {
    let whole = out.len() / BATCH_LANES * BATCH_LANES;
    for start in (0..whole).step_by(BATCH_LANES) {
        let end = start + BATCH_LANES;
        distances_chunk::<R, M>(
            &xs[start..end],
            &ys[start..end],
            &zs[start..end],
            &jitter[start..end],
            feature,
            &mut out[start..end],
        );
    }
    for l in whole..out.len() {
        out[l] = cells_with::<R, M, 3>([xs[l], ys[l], zs[l]], jitter[l]).feature(feature);
    }
}

/// [`distances_batch`] compiled for AVX2 (gathers become integer vector
/// arithmetic: the hash is multiplies, shifts and xors; no FMA, so the
/// results are the portable ones bit for bit).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn distances_batch_avx2<R: Real, M: Metric>(
    xs: &[R],
    ys: &[R],
    zs: &[R],
    jitter: &[R],
    feature: CellFeature,
    out: &mut [R],
) {
    distances_batch::<R, M>(xs, ys, zs, jitter, feature, out)
}

fn distances_batch_dispatched<R: Real, M: Metric>(
    xs: &[R],
    ys: &[R],
    zs: &[R],
    jitter: &[R],
    feature: CellFeature,
    out: &mut [R],
) {
    #[cfg(target_arch = "x86_64")]
    if matches!(
        current_dispatch_path(),
        BatchDispatchPath::Avx2 | BatchDispatchPath::Avx512Vl
    ) {
        // SAFETY: the dispatch path is AVX2 only when the CPU has it.
        return unsafe { distances_batch_avx2::<R, M>(xs, ys, zs, jitter, feature, out) };
    }
    distances_batch::<R, M>(xs, ys, zs, jitter, feature, out)
}

/// Batch 3D cellular noise over structure-of-arrays slices: lane `l` is
/// `cellular([xs[l], ys[l], zs[l]], jitter[l], metric).feature(feature)`,
/// bit for bit. F1, F2 and F2 − F1 run 8 lanes at a time.
///
/// # Panics
/// If the slices differ in length.
pub fn cellular3_batch<R: Real>(
    xs: &[R],
    ys: &[R],
    zs: &[R],
    jitter: &[R],
    metric: CellMetric,
    feature: CellFeature,
    out: &mut [R],
) {
    let n = out.len();
    assert!(xs.len() == n && ys.len() == n && zs.len() == n && jitter.len() == n);
    if !feature.is_distance() {
        for l in 0..n {
            out[l] = cellular([xs[l], ys[l], zs[l]], jitter[l], metric).feature(feature);
        }
        return;
    }
    match metric {
        CellMetric::Euclidean => {
            distances_batch_dispatched::<R, Euclidean>(xs, ys, zs, jitter, feature, out)
        }
        CellMetric::Manhattan => {
            distances_batch_dispatched::<R, Manhattan>(xs, ys, zs, jitter, feature, out)
        }
        CellMetric::Chebyshev => {
            distances_batch_dispatched::<R, Chebyshev>(xs, ys, zs, jitter, feature, out)
        }
    }
}

/// OSL's `cellnoise`: a value in [0, 1) constant on each integer cell
/// `floor(p)` (the cell's id, as the cellular functions report it).
pub fn cell_noise<R: Real, const D: usize>(p: [R; D]) -> R {
    let cell = p.map(|x| cell_of(x).0);
    unit::<R>(hash_cell(cell), OFFSET_SALT[4]) + nan_guard(&p)
}

/// A white-noise hash of the point itself in [0, 1): every distinct point
/// (after rounding each coordinate to f32, so both precisions agree; −0 is
/// +0) gets an unrelated value. NaN or infinite input gives NaN.
pub fn point_hash<R: Real, const D: usize>(p: [R; D]) -> R {
    let bits = p.map(|x| {
        let x = x.to_f64() as f32;
        if x == 0.0 { 0 } else { x.to_bits() }
    });
    unit::<R>(hash_cell(bits), OFFSET_SALT[3]) + nan_guard(&p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regular_grid_puts_points_at_cell_centres() {
        let c = cellular([0.5f64, 0.5, 0.5], 0.0, CellMetric::Euclidean);
        assert_eq!(c.f1, 0.0);
        assert_eq!(c.point, [0.5, 0.5, 0.5]);
        assert_eq!(c.f2, 1.0);
    }

    #[test]
    fn metric_indices_round_trip() {
        for (i, m) in CellMetric::ALL.iter().enumerate() {
            assert_eq!(CellMetric::from_index(i as i64), Some(*m));
        }
        assert_eq!(CellMetric::from_index(3), None);
        assert_eq!(CellMetric::from_index(-1), None);
    }
}
