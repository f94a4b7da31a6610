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
//! same lane kernel ([`search`]), the batch over 8 lanes at once and the
//! scalar over one; on x86-64 CPUs with AVX2 the f32 batch distances take
//! `cellular_x86`'s kernel, the same operations in AVX2 registers.
//!
//! **Periodic forms** ([`periodic_cellular`]) wrap each neighbour cell
//! modulo an integer period per axis before hashing it; the search reads
//! its cells from a per-axis neighbour table, so both forms share it.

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
    /// The metric's number in the SIMD kernel's terms (`CellMetric::ALL`'s
    /// order).
    const KIND: u8;
    fn key<R: Real, const D: usize>(d: &[R; D]) -> R;
    fn distance<R: Real>(key: R) -> R;
    /// `∂ distance / ∂ p` for the offset `d = p − q` and its distance.
    fn gradient<R: Real, const D: usize>(d: &[R; D], distance: R) -> [R; D];
}

struct Euclidean;
struct Manhattan;
struct Chebyshev;

impl Metric for Euclidean {
    const KIND: u8 = 0;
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
    const KIND: u8 = 1;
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
    const KIND: u8 = 2;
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

/// The integer period a float `period` argument names on one axis:
/// `floor(period)` when it is at least 1 (saturating at 2^31 − 1), else 0,
/// meaning "not periodic on this axis" (as Houdini's `pnoise` reads a zero
/// period). NaN is 0.
#[inline(always)]
pub(super) fn axis_period<R: Real>(period: R) -> u32 {
    let f = period.floor();
    if f >= R::ONE {
        f.to_i32_saturating() as u32
    } else {
        0
    }
}

/// The cell `cell + offset` on one axis, wrapped into `[0, period)` when
/// `period` is non-zero. Wrapping makes the hash (so the feature point and
/// the id) of cell `c` and cell `c + period` the same, while distances
/// still come from the unwrapped offset: the search is periodic exactly.
#[inline(always)]
fn neighbour_cell(cell: u32, offset: i32, period: u32) -> u32 {
    if period == 0 {
        cell.wrapping_add(offset as u32)
    } else {
        (i64::from(cell as i32) + i64::from(offset)).rem_euclid(i64::from(period)) as u32
    }
}

/// The cells a search visits, per axis and lane: `[axis][offset + 1][lane]`
/// (so the 3^D neighbours are the products of three indices per axis).
type NeighbourCells<const D: usize, const N: usize> = [[[u32; N]; 3]; D];

/// The neighbour table of `cell` under `period` (0 per axis and lane: not
/// periodic).
#[inline(always)]
fn neighbour_cells<const D: usize, const N: usize>(
    cell: &[[u32; N]; D],
    period: &[[u32; N]; D],
) -> NeighbourCells<D, N> {
    let mut table = [[[0u32; N]; 3]; D];
    for a in 0..D {
        for (o, row) in table[a].iter_mut().enumerate() {
            for l in 0..N {
                row[l] = neighbour_cell(cell[a][l], o as i32 - 1, period[a][l]);
            }
        }
    }
    table
}

/// A point's cells and fractions per axis, lane by lane.
#[inline(always)]
fn cells_and_fractions<R: Real, const D: usize, const N: usize>(
    p: &[[R; N]; D],
) -> ([[u32; N]; D], [[R; N]; D]) {
    let mut cell = [[0u32; N]; D];
    let mut frac = [[R::ZERO; N]; D];
    for a in 0..D {
        for l in 0..N {
            (cell[a][l], frac[a][l]) = cell_of(p[a][l]);
        }
    }
    (cell, frac)
}

/// The result of one search on `N` lanes: the F1 and F2 keys and which
/// neighbour (an index for [`neighbour_offset`]) holds each point.
struct Search<R, const N: usize> {
    key1: [R; N],
    key2: [R; N],
    nearest: [u32; N],
    second: [u32; N],
}

/// The feature point of the (already offset and wrapped) cell `neighbour`,
/// relative to that cell's corner (so in [0, 1) per axis), and the cell's
/// hash.
#[inline(always)]
fn feature_in_cell<R: Real, const D: usize>(neighbour: [u32; D], jitter: R) -> ([R; D], u32) {
    let h = hash_cell(neighbour);
    let half = R::from_f64(0.5);
    let mut q = [R::ZERO; D];
    for a in 0..D {
        let r: R = unit(h, OFFSET_SALT[a]);
        q[a] = half + jitter * (r - half);
    }
    (q, h)
}

/// The neighbour `offset`'s cell of lane `l` in `table`.
#[inline(always)]
fn table_cell<const D: usize, const N: usize>(
    table: &NeighbourCells<D, N>,
    offset: [i32; D],
    l: usize,
) -> [u32; D] {
    core::array::from_fn(|a| table[a][(offset[a] + 1) as usize][l])
}

/// The portable lane kernel: the 3^D-cell search on `N` lanes at once,
/// written as selects so the lane loop vectorises. Scalar calls use
/// `N = 1`. (`cellular_x86` is the same search for F1/F2 keys, 8 f32
/// lanes in AVX2 registers.)
#[inline(always)]
fn search<R: Real, M: Metric, const D: usize, const N: usize>(
    table: &NeighbourCells<D, N>,
    frac: &[[R; N]; D],
    jitter: &[R; N],
) -> Search<R, N> {
    let infinity = R::from_f64(f64::INFINITY);
    let mut key1 = [infinity; N];
    let mut key2 = [infinity; N];
    let mut nearest = [0u32; N];
    let mut second = [0u32; N];
    for n in 0..neighbour_count(D) {
        let offset = neighbour_offset::<D>(n);
        for l in 0..N {
            let (q, _) = feature_in_cell(table_cell(table, offset, l), jitter[l]);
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

fn cells_with<R: Real, M: Metric, const D: usize>(
    p: [R; D],
    period: [u32; D],
    jitter: R,
) -> Cells<R, D> {
    let (cells, fracs) = cells_and_fractions(&p.map(|x| [x]));
    let table = neighbour_cells(&cells, &period.map(|x| [x]));
    let jitter = clamp_jitter(jitter);
    let s = search::<R, M, D, 1>(&table, &fracs, &[jitter]);
    let guard = nan_guard(&p);
    let frac: [R; D] = core::array::from_fn(|a| fracs[a][0]);
    let (o1, o2) = (
        neighbour_offset::<D>(s.nearest[0] as usize),
        neighbour_offset::<D>(s.second[0] as usize),
    );
    let (q1, h1) = feature_in_cell(table_cell(&table, o1, 0), jitter);
    let (q2, _) = feature_in_cell(table_cell(&table, o2, 0), jitter);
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

fn cells_dispatched<R: Real, const D: usize>(
    p: [R; D],
    period: [u32; D],
    jitter: R,
    metric: CellMetric,
) -> Cells<R, D> {
    match metric {
        CellMetric::Euclidean => cells_with::<R, Euclidean, D>(p, period, jitter),
        CellMetric::Manhattan => cells_with::<R, Manhattan, D>(p, period, jitter),
        CellMetric::Chebyshev => cells_with::<R, Chebyshev, D>(p, period, jitter),
    }
}

/// Cellular noise at `p` (2, 3 or 4 coordinates): F1, F2, the nearest
/// cell's id and point, and the distances' partials.
pub fn cellular<R: Real, const D: usize>(p: [R; D], jitter: R, metric: CellMetric) -> Cells<R, D> {
    cells_dispatched(p, [0; D], jitter, metric)
}

/// Periodic cellular noise: [`cellular`] with the cells wrapped modulo an
/// integer period per axis (`floor(period)`; an axis whose period is
/// below 1, or NaN, is not periodic). Every output but `point` is then
/// periodic bit for bit: at `p` and `p + period` (where that sum is exact)
/// the cells' fractions are equal and the wrapped cells hash alike; the
/// nearest point moves with `p`. Within `[0, period)` on every axis the
/// field equals no particular part of the non-periodic one.
pub fn periodic_cellular<R: Real, const D: usize>(
    p: [R; D],
    period: [R; D],
    jitter: R,
    metric: CellMetric,
) -> Cells<R, D> {
    cells_dispatched(p, period.map(axis_period), jitter, metric)
}

/// Lanes per chunk of [`cellular3_batch`] (one AVX2 f32 vector).
const BATCH_LANES: usize = 8;

/// One chunk's search inputs: the neighbour table, the fractions and the
/// clamped jitter of 8 lanes.
struct Chunk<R> {
    table: NeighbourCells<3, BATCH_LANES>,
    frac: [[R; BATCH_LANES]; 3],
    jitter: [R; BATCH_LANES],
}

/// The F1 and F2 keys of a chunk: the AVX2 kernel for f32 when `simd`
/// (the caller checked the CPU), else the portable lane kernel. The two
/// agree bit for bit (same operations, no FMA; see `cellular_x86`).
#[inline(always)]
fn chunk_keys<R: Real, M: Metric>(
    chunk: &Chunk<R>,
    simd: bool,
) -> ([R; BATCH_LANES], [R; BATCH_LANES]) {
    #[cfg(target_arch = "x86_64")]
    if simd && core::any::TypeId::of::<R>() == core::any::TypeId::of::<f32>() {
        // SAFETY: R is f32 (equal TypeIds), so the arrays have f32's
        // layout; `simd` is only set on the AVX2 dispatch paths.
        unsafe {
            let frac = &*(&chunk.frac as *const [[R; BATCH_LANES]; 3] as *const [[f32; 8]; 3]);
            let jitter = &*(&chunk.jitter as *const [R; BATCH_LANES] as *const [f32; 8]);
            let hash = super::cellular_x86::HashConstants {
                seed: HASH_SEED,
                salts: [OFFSET_SALT[0], OFFSET_SALT[1], OFFSET_SALT[2]],
            };
            let (k1, k2) = super::cellular_x86::keys8(M::KIND, hash, &chunk.table, frac, jitter);
            return (
                *(&k1 as *const [f32; 8] as *const [R; BATCH_LANES]),
                *(&k2 as *const [f32; 8] as *const [R; BATCH_LANES]),
            );
        }
    }
    let _ = simd;
    let s = search::<R, M, 3, BATCH_LANES>(&chunk.table, &chunk.frac, &chunk.jitter);
    (s.key1, s.key2)
}

/// The 3D point columns and, for the periodic forms, the period columns.
#[derive(Clone, Copy)]
struct Columns<'a, R> {
    p: [&'a [R]; 3],
    period: Option<[&'a [R]; 3]>,
    jitter: &'a [R],
}

fn distances_batch<R: Real, M: Metric>(
    columns: Columns<'_, R>,
    feature: CellFeature,
    simd: bool,
    out: &mut [R],
) {
    let whole = out.len() / BATCH_LANES * BATCH_LANES;
    for start in (0..whole).step_by(BATCH_LANES) {
        let lane = |column: &[R], l: usize| column[start + l];
        let p: [[R; BATCH_LANES]; 3] =
            core::array::from_fn(|a| core::array::from_fn(|l| lane(columns.p[a], l)));
        let period: [[u32; BATCH_LANES]; 3] = match columns.period {
            Some(period) => {
                core::array::from_fn(|a| core::array::from_fn(|l| axis_period(lane(period[a], l))))
            }
            None => [[0; BATCH_LANES]; 3],
        };
        let (cells, frac) = cells_and_fractions(&p);
        let chunk = Chunk {
            table: neighbour_cells(&cells, &period),
            frac,
            jitter: core::array::from_fn(|l| clamp_jitter(lane(columns.jitter, l))),
        };
        let (key1, key2) = chunk_keys::<R, M>(&chunk, simd);
        for l in 0..BATCH_LANES {
            let guard = nan_guard(&[p[0][l], p[1][l], p[2][l]]);
            let f1 = M::distance(key1[l]) + guard;
            let f2 = M::distance(key2[l]) + guard;
            out[start + l] = match feature {
                CellFeature::F1 => f1,
                CellFeature::F2 => f2,
                _ => f2 - f1,
            };
        }
    }
    for (l, o) in out.iter_mut().enumerate().skip(whole) {
        *o = lane_cells::<R, M>(columns, l).feature(feature);
    }
}

/// Lane `l`'s cells, by the scalar path.
#[inline(always)]
fn lane_cells<R: Real, M: Metric>(columns: Columns<'_, R>, l: usize) -> Cells<R, 3> {
    let period = match columns.period {
        Some(period) => period.map(|c| axis_period(c[l])),
        None => [0; 3],
    };
    cells_with::<R, M, 3>(columns.p.map(|c| c[l]), period, columns.jitter[l])
}

/// [`distances_batch`] compiled for AVX2 (the prologue's floors and the
/// epilogue's square roots vectorise; the search is `cellular_x86`'s; no
/// FMA, so the results are the portable ones bit for bit).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn distances_batch_avx2<R: Real, M: Metric>(
    columns: Columns<'_, R>,
    feature: CellFeature,
    out: &mut [R],
) {
    distances_batch::<R, M>(columns, feature, true, out)
}

fn distances_batch_dispatched<R: Real, M: Metric>(
    columns: Columns<'_, R>,
    feature: CellFeature,
    out: &mut [R],
) {
    #[cfg(target_arch = "x86_64")]
    if matches!(
        current_dispatch_path(),
        BatchDispatchPath::Avx2 | BatchDispatchPath::Avx512Vl
    ) {
        // SAFETY: the dispatch path is AVX2 only when the CPU has it.
        return unsafe { distances_batch_avx2::<R, M>(columns, feature, out) };
    }
    distances_batch::<R, M>(columns, feature, false, out)
}

fn cellular3_columns<R: Real>(
    columns: Columns<'_, R>,
    metric: CellMetric,
    feature: CellFeature,
    out: &mut [R],
) {
    let n = out.len();
    let periods = columns.period.iter().flatten();
    assert!(
        columns.p.iter().chain(periods).all(|c| c.len() == n) && columns.jitter.len() == n,
        "every input slice must have the output's length"
    );
    if !feature.is_distance() {
        for (l, o) in out.iter_mut().enumerate() {
            *o = match metric {
                CellMetric::Euclidean => lane_cells::<R, Euclidean>(columns, l),
                CellMetric::Manhattan => lane_cells::<R, Manhattan>(columns, l),
                CellMetric::Chebyshev => lane_cells::<R, Chebyshev>(columns, l),
            }
            .feature(feature);
        }
        return;
    }
    match metric {
        CellMetric::Euclidean => distances_batch_dispatched::<R, Euclidean>(columns, feature, out),
        CellMetric::Manhattan => distances_batch_dispatched::<R, Manhattan>(columns, feature, out),
        CellMetric::Chebyshev => distances_batch_dispatched::<R, Chebyshev>(columns, feature, out),
    }
}

/// Batch 3D cellular noise over structure-of-arrays slices: lane `l` is
/// `cellular([xs[l], ys[l], zs[l]], jitter[l], metric).feature(feature)`,
/// bit for bit. F1, F2 and F2 − F1 run 8 lanes at a time (f32 through the
/// AVX2 kernel when the CPU has it).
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
    let columns = Columns {
        p: [xs, ys, zs],
        period: None,
        jitter,
    };
    cellular3_columns(columns, metric, feature, out)
}

/// Batch [`periodic_cellular`] in 3D: lane `l` is
/// `periodic_cellular(p_l, period_l, jitter[l], metric).feature(feature)`
/// bit for bit, `period` one column per axis.
///
/// # Panics
/// If the slices differ in length.
pub fn periodic_cellular3_batch<R: Real>(
    p: [&[R]; 3],
    period: [&[R]; 3],
    jitter: &[R],
    metric: CellMetric,
    feature: CellFeature,
    out: &mut [R],
) {
    let columns = Columns {
        p,
        period: Some(period),
        jitter,
    };
    cellular3_columns(columns, metric, feature, out)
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
