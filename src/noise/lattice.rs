//! Lattice hashing: Perlin's published 256-entry permutation, doubled
//! to 512 entries so `P[P[x] + y]` never needs a second wrap, with the true
//! `floor(x) mod 256` lattice index for every finite input; and the long
//! lattice ([`NoiseLattice::Long`]), the integer cell mod 2^32 hashed.

use super::real::Real;

/// The largest period a periodic lattice axis takes (`periodic.rs`;
/// larger ones mean "not periodic"). With `L = 2` every octave's period
/// stays below 2^23, where the wrap is exact in f32 (an octave period
/// reaching a multiple of 256 becomes the plain lattice).
pub const MAX_PERIOD: u32 = 1 << 16;

/// The lattice period Perlin's permutation gives every axis.
pub(crate) const PLAIN_PERIOD: f64 = 256.0;

/// A script's period component as the lattice uses it: `floor(period)` in
/// `[1, MAX_PERIOD]`, or 256 (Perlin's lattice: not periodic) otherwise.
#[inline(always)]
pub fn lattice_period<R: Real>(period: R) -> R {
    let whole = period.floor();
    if whole >= R::ONE && whole <= R::from_u32(MAX_PERIOD) {
        whole
    } else {
        R::from_f64(PLAIN_PERIOD)
    }
}

/// One axis's periods over a batch (`periodic.rs`, and its AVX2 kernel in
/// `simd_x86.rs`): the same in every lane (so the
/// vector kernel prepares the wrap once per call), or per lane.
#[derive(Clone, Copy, Debug)]
pub(crate) enum AxisPeriods<'a, R> {
    Uniform(R),
    Lanes(&'a [R]),
}

impl<'a, R: Real> AxisPeriods<'a, R> {
    /// `lanes` as one period when every lane holds the same number (equal
    /// numbers have one `lattice_period`, +0 and −0 included).
    #[inline(always)]
    pub(crate) fn of(lanes: &'a [R]) -> Self {
        let Some(&first) = lanes.first() else {
            return AxisPeriods::Lanes(lanes);
        };
        // No early exit, so the comparison loop vectorises.
        let mut same = true;
        for &period in lanes {
            same &= period == first;
        }
        if same {
            AxisPeriods::Uniform(first)
        } else {
            AxisPeriods::Lanes(lanes)
        }
    }

    #[inline(always)]
    pub(crate) fn at(self, lane: usize) -> R {
        match self {
            AxisPeriods::Uniform(period) => period,
            AxisPeriods::Lanes(lanes) => lanes[lane],
        }
    }
}

/// Ken Perlin's published permutation (ImprovedNoise.java, 2002; the same
/// table as his 1985 noise and pbrt's `NoisePerm`).
pub const PERLIN_PERMUTATION: [u8; 256] = [
    151, 160, 137, 91, 90, 15, 131, 13, 201, 95, 96, 53, 194, 233, 7, 225, 140, 36, 103, 30, 69,
    142, 8, 99, 37, 240, 21, 10, 23, 190, 6, 148, 247, 120, 234, 75, 0, 26, 197, 62, 94, 252, 219,
    203, 117, 35, 11, 32, 57, 177, 33, 88, 237, 149, 56, 87, 174, 20, 125, 136, 171, 168, 68, 175,
    74, 165, 71, 134, 139, 48, 27, 166, 77, 146, 158, 231, 83, 111, 229, 122, 60, 211, 133, 230,
    220, 105, 92, 41, 55, 46, 245, 40, 244, 102, 143, 54, 65, 25, 63, 161, 1, 216, 80, 73, 209, 76,
    132, 187, 208, 89, 18, 169, 200, 196, 135, 130, 116, 188, 159, 86, 164, 100, 109, 198, 173,
    186, 3, 64, 52, 217, 226, 250, 124, 123, 5, 202, 38, 147, 118, 126, 255, 82, 85, 212, 207, 206,
    59, 227, 47, 16, 58, 17, 182, 189, 28, 42, 223, 183, 170, 213, 119, 248, 152, 2, 44, 154, 163,
    70, 221, 153, 101, 155, 167, 43, 172, 9, 129, 22, 39, 253, 19, 98, 108, 110, 79, 113, 224, 232,
    178, 185, 112, 104, 218, 246, 97, 228, 251, 34, 242, 193, 238, 210, 144, 12, 191, 179, 162,
    241, 81, 51, 145, 235, 249, 14, 239, 107, 49, 192, 214, 31, 181, 199, 106, 157, 184, 84, 204,
    176, 115, 121, 50, 45, 127, 4, 150, 254, 138, 236, 205, 93, 222, 114, 67, 29, 24, 72, 243, 141,
    128, 195, 78, 66, 215, 61, 156, 180,
];

/// The permutation doubled (`P[256 + i] = P[i]`), as 32-bit integers so a
/// vectorised loop can gather from it directly.
pub(crate) static PERM: [u32; 512] = {
    let mut table = [0u32; 512];
    let mut i = 0;
    while i < 512 {
        table[i] = PERLIN_PERMUTATION[i & 255] as u32;
        i += 1;
    }
    table
};

/// `P[i]` for any `i`; the mask keeps the index in range without a bounds
/// check (every index the noise functions form is already < 512, so the
/// mask never changes a value; it only lets the compiler drop the check and
/// vectorise the gather).
#[inline(always)]
pub(crate) fn perm(index: u32) -> u32 {
    PERM[(index & 511) as usize]
}

/// The hashes of a 3D cell's corners along x and y, one level short of
/// z, by the reference's chain `h = P[P[X_i] + Y_j]` for (i, j) = 00, 10,
/// 01, 11, where `X_0, X_1` are the lattice indices of the cell's two
/// corners along x (`[X, X + 1]` for the plain lattice; see
/// [`LatticeCoordinate::corners`]). Corner (i, j, k) hashes to
/// `P[h + Z_k]`: for the plain lattice that is the reference's
/// `AA = P[A] + Z`, `P[AA]`, `P[AA + 1]` (integer sums, the same indices).
/// The caller does that last look-up where it uses the hash: the eight
/// look-ups done up front measured 2 % more instructions in the
/// dual-number kernel (more values live at once).
#[inline(always)]
pub(crate) fn corner_hashes3(x: [u32; 2], y: [u32; 2]) -> [u32; 4] {
    lattice_corner_hashes3::<PerlinHash>(x, y)
}

/// Splits a coordinate into its lattice index `floor(x) mod 256` and the
/// offset `x - floor(x)` inside the cell, as the reference does.
///
/// The modulo is computed in floating point, `f - 256 floor(f / 256)` with
/// `f = floor(x)`: dividing by 256 is exact, the product is exact, and the
/// difference of two integers whose result lies in [0, 256) is exact
/// (Sterbenz for large `f`, exact integer arithmetic for small), so the index
/// is the true mathematical `floor(x) mod 256` for every finite `x`, with no
/// `as i32` that saturates past 2^31 (the reference's `(int)` cast does; see
/// tests/golden/README.md). NaN or infinite `x` gives index 0 and a NaN
/// offset, so the noise value is NaN (documented in `noise::mod`).
#[inline(always)]
pub(crate) fn lattice_cell<R: Real>(x: R) -> (u32, R) {
    let floor_x = x.floor();
    let inv_256 = R::from_f64(1.0 / 256.0);
    let n_wraps = (floor_x * inv_256).floor();
    let wrapped = floor_x - n_wraps * R::from_f64(256.0);
    // `wrapped` is in [0, 255] or NaN; the saturating cast maps NaN to 0.
    let index = (wrapped.to_i32_saturating() as u32) & 255;
    (index, x - floor_x)
}

/// Which integer lattice the noise kernels hash: the choice between
/// Perlin's reference and a lattice whose pattern does not repeat at
/// the scales a scene reaches.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum NoiseLattice {
    /// Perlin's permutation (the reference, bit-exact with his Java code):
    /// every axis repeats every 256 cells.
    #[default]
    Perlin,
    /// The integer cell hashed ([`LongHash`]): period 2^32 cells per axis.
    /// The gradients are Perlin's 12 cube edges (and 32 hypercube edges in
    /// 4D), chosen from the hash's low bits as his are from the
    /// permutation's, so the statistics are improved noise's.
    Long,
}

impl NoiseLattice {
    /// Every lattice, for tests, benches and CLI help.
    pub const ALL: [NoiseLattice; 2] = [NoiseLattice::Perlin, NoiseLattice::Long];

    /// The CLI, scene and report name (`perlin`, `long`).
    pub fn name(self) -> &'static str {
        match self {
            NoiseLattice::Perlin => "perlin",
            NoiseLattice::Long => "long",
        }
    }

    /// The lattice a [`Self::name`] names.
    pub fn from_name(name: &str) -> Option<NoiseLattice> {
        NoiseLattice::ALL
            .into_iter()
            .find(|&lattice| lattice.name() == name)
    }

    /// The number of cells after which every axis repeats.
    pub fn period(self) -> f64 {
        match self {
            NoiseLattice::Perlin => 256.0,
            NoiseLattice::Long => LONG_PERIOD,
        }
    }
}

/// The long lattice's period per axis, 2^32 cells.
pub(crate) const LONG_PERIOD: f64 = 4_294_967_296.0;

/// How a lattice turns integer cells into corner hashes, one axis at a
/// time by the reference's chain: a corner `(i, j, k)` hashes to
/// `step(step(start(i), j), k)` (4D: one more `step`). Perlin's lattice
/// is `start(i) = P[i]`, `step(h, j) = P[h + j]`, so the kernels written
/// over this trait run the reference's exact look-ups.
pub(crate) trait LatticeHash: Copy {
    /// `(floor(x) mod period, x − floor(x))` for a plain number.
    fn cell<R: Real>(x: R) -> (u32, R);
    /// `(a + b) mod period` for cells already reduced.
    fn add(a: u32, b: u32) -> u32;
    /// The index of the cell after `cell`, as the hash chain accepts it
    /// (Perlin's may be 256, which the doubled table reads as 0).
    fn upper(cell: u32) -> u32;
    /// The cells `c − 1, c, c + 1, c + 2` (tricubic interpolation).
    fn neighbours(cell: u32) -> [u32; 4];
    /// The first link of the chain, from the x cell.
    fn start(cell: u32) -> u32;
    /// The next link: hash so far `h`, the next axis's cell.
    fn step(h: u32, cell: u32) -> u32;
    /// A corner hash as a byte, for value noise's 256 lattice values.
    fn value_byte(h: u32) -> u32;
}

/// Perlin's permutation lattice (period 256).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PerlinHash;

impl LatticeHash for PerlinHash {
    #[inline(always)]
    fn cell<R: Real>(x: R) -> (u32, R) {
        lattice_cell(x)
    }
    #[inline(always)]
    fn add(a: u32, b: u32) -> u32 {
        (a + b) & 255
    }
    #[inline(always)]
    fn upper(cell: u32) -> u32 {
        cell + 1
    }
    #[inline(always)]
    fn neighbours(c: u32) -> [u32; 4] {
        [(c + 255) & 255, c, (c + 1) & 255, (c + 2) & 255]
    }
    #[inline(always)]
    fn start(cell: u32) -> u32 {
        perm(cell)
    }
    #[inline(always)]
    fn step(h: u32, cell: u32) -> u32 {
        perm(h + cell)
    }
    #[inline(always)]
    fn value_byte(h: u32) -> u32 {
        h
    }
}

/// The long lattice: cells are `floor(x) mod 2^32` (exact for every finite
/// `x`), hashed by the same chain with a 32-bit integer mixer in place of
/// the permutation (`start(i) = mix(i + φ)`, `step(h, j) = mix(h + j)`,
/// wrapping; φ = 0x9E3779B9 keeps cell 0 off the mixer's fixed point 0).
/// The mixer is Chris Wellons's `lowbias32` (two multiply-xorshift
/// rounds; a bijection of u32 with near-ideal avalanche), cheap and
/// vectorisable (`vpmulld`). The gradient of a corner is picked by the low
/// bits of its hash exactly as Perlin's `grad` picks it, value noise's
/// lattice value by the high byte.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LongHash;

/// `lowbias32`: a 32-bit bijective integer hash.
#[inline(always)]
fn mix32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// `(floor(x) mod 2^32, x − floor(x))`. The modulo is computed in f64 as
/// `f − 2^32 floor(f / 2^32)`, exact for every integer `f` (the division
/// and product by a power of two are exact, and the difference is an
/// integer in [0, 2^32) that both operands' spacing divides), then moved
/// to u32 through i32 (`w − 2^31` fits it exactly; the top bit restored).
/// NaN or infinite `x` gives cell 2^31 and a NaN offset, so the noise is NaN.
#[inline(always)]
pub(crate) fn long_cell<R: Real>(x: R) -> (u32, R) {
    let floor_x = x.floor();
    let f = floor_x.to_f64();
    let wrapped = f - (f * (1.0 / LONG_PERIOD)).floor() * LONG_PERIOD;
    let index = ((wrapped - 2_147_483_648.0) as i32 as u32) ^ 0x8000_0000;
    (index, x - floor_x)
}

impl LatticeHash for LongHash {
    #[inline(always)]
    fn cell<R: Real>(x: R) -> (u32, R) {
        long_cell(x)
    }
    #[inline(always)]
    fn add(a: u32, b: u32) -> u32 {
        a.wrapping_add(b)
    }
    #[inline(always)]
    fn upper(cell: u32) -> u32 {
        cell.wrapping_add(1)
    }
    #[inline(always)]
    fn neighbours(c: u32) -> [u32; 4] {
        [c.wrapping_sub(1), c, c.wrapping_add(1), c.wrapping_add(2)]
    }
    #[inline(always)]
    fn start(cell: u32) -> u32 {
        mix32(cell.wrapping_add(0x9e37_79b9))
    }
    #[inline(always)]
    fn step(h: u32, cell: u32) -> u32 {
        mix32(h.wrapping_add(cell))
    }
    #[inline(always)]
    fn value_byte(h: u32) -> u32 {
        h >> 24
    }
}

/// [`corner_hashes3`] on any lattice: `h = step(start(X_i), Y_j)`.
#[inline(always)]
pub(crate) fn lattice_corner_hashes3<H: LatticeHash>(x: [u32; 2], y: [u32; 2]) -> [u32; 4] {
    let (h_x0, h_x1) = (H::start(x[0]), H::start(x[1]));
    [
        H::step(h_x0, y[0]),
        H::step(h_x1, y[0]),
        H::step(h_x0, y[1]),
        H::step(h_x1, y[1]),
    ]
}

/// The hashes of a 4D cell's corners along x, y and z, one level short of
/// t: `h = step(step(start(X_i), Y_j), Z_k)` for (i, j, k) = 000, 100, 010,
/// 110, 001, 101, 011, 111 (x fastest), so corner (i, j, k, l) hashes to
/// `step(h, T_l)` — on Perlin's lattice `P[P[P[P[X_i] + Y_j] + Z_k] + T_l]`,
/// the reference's chained scheme one level deeper.
#[inline(always)]
pub(crate) fn lattice_corner_hashes4<H: LatticeHash>(
    x: [u32; 2],
    y: [u32; 2],
    z: [u32; 2],
) -> [u32; 8] {
    let [aa, ba, ab, bb] = lattice_corner_hashes3::<H>(x, y);
    [
        H::step(aa, z[0]),
        H::step(ba, z[0]),
        H::step(ab, z[0]),
        H::step(bb, z[0]),
        H::step(aa, z[1]),
        H::step(ba, z[1]),
        H::step(ab, z[1]),
        H::step(bb, z[1]),
    ]
}

/// A coordinate the lattice kernels can split into a cell index and the
/// offset inside the cell: a plain number (by [`lattice_cell`]), a plain
/// number on the long lattice ([`Long`]), or a split coordinate whose cell
/// comes from an exact origin and whose fraction from a small offset
/// (`split.rs`). The kernels are generic over it, so every form runs the
/// same interpolation code; [`Self::Hash`] says how its cells are hashed.
pub(crate) trait LatticeCoordinate: Copy {
    /// The precision of the offset inside the cell.
    type Real: Real;
    /// The lattice the cells index.
    type Hash: LatticeHash;
    /// `(cell index mod the period, offset in [0, 1))`.
    fn cell(self) -> (u32, Self::Real);
    /// The lattice indices of the cell's two corners along this axis, and
    /// the offset: `[c, upper(c)]` (for Perlin's lattice `upper(c) = c + 1`,
    /// which may be 256: the doubled table reads it as `P[0]`, so this is
    /// the reference's `X + 1`). A periodic coordinate (`periodic.rs`)
    /// wraps the upper corner to 0 in the last cell of its period.
    #[inline(always)]
    fn corners(self) -> ([u32; 2], Self::Real) {
        let (cell, offset) = self.cell();
        ([cell, Self::Hash::upper(cell)], offset)
    }
}

impl<R: Real> LatticeCoordinate for R {
    type Real = R;
    type Hash = PerlinHash;
    #[inline(always)]
    fn cell(self) -> (u32, R) {
        lattice_cell(self)
    }
}

/// A plain number on the long lattice.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Long<R>(pub R);

impl<R: Real> LatticeCoordinate for Long<R> {
    type Real = R;
    type Hash = LongHash;
    #[inline(always)]
    fn cell(self) -> (u32, R) {
        long_cell(self.0)
    }
}
