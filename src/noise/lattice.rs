//! Lattice hashing per Perlin: the published 256-entry permutation, doubled
//! to 512 entries so `P[P[x] + y]` never needs a second wrap, and the true
//! `floor(x) mod 256` lattice index for every finite input.

use super::real::Real;

/// The largest period a periodic lattice axis takes (`periodic.rs`;
/// larger ones mean "not periodic"). With `L = 2` every octave's period
/// stays below 2^23, where the wrap is exact in f32 (an octave period
/// reaching a multiple of 256 becomes the plain lattice).
pub const MAX_PERIOD: u32 = 1 << 16;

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
    let (p_x0, p_x1) = (perm(x[0]), perm(x[1]));
    [
        perm(p_x0 + y[0]),
        perm(p_x1 + y[0]),
        perm(p_x0 + y[1]),
        perm(p_x1 + y[1]),
    ]
}

/// The hashes of a 4D cell's corners along x, y and z, one level short of
/// t: `h = P[P[P[X_i] + Y_j] + Z_k]` for (i, j, k) = 000, 100, 010, 110,
/// 001, 101, 011, 111 (x fastest), so corner (i, j, k, l) hashes to
/// `P[h + T_l]` — the reference's chained scheme one level deeper.
#[inline(always)]
pub(crate) fn corner_hashes4(x: [u32; 2], y: [u32; 2], z: [u32; 2]) -> [u32; 8] {
    let [aa, ba, ab, bb] = corner_hashes3(x, y);
    [
        perm(aa + z[0]),
        perm(ba + z[0]),
        perm(ab + z[0]),
        perm(bb + z[0]),
        perm(aa + z[1]),
        perm(ba + z[1]),
        perm(ab + z[1]),
        perm(bb + z[1]),
    ]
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

/// A coordinate the lattice kernels can split into a cell index (mod 256)
/// and the offset inside the cell: a plain number (by [`lattice_cell`]), or
/// a split coordinate whose cell comes from an exact origin and whose
/// fraction from a small offset (`split.rs`). The kernels are generic over
/// it, so both forms run the same interpolation code.
pub(crate) trait LatticeCoordinate: Copy {
    /// The precision of the offset inside the cell.
    type Real: Real;
    /// `(cell index mod 256, offset in [0, 1))`.
    fn cell(self) -> (u32, Self::Real);
    /// The lattice indices (mod 256, or 256 itself) of the cell's two
    /// corners along this axis, and the offset: `[c, c + 1]` for the plain
    /// lattice (the doubled table makes index 256 read `P[0]`, so this is
    /// the reference's `X + 1`). A periodic coordinate (`periodic.rs`)
    /// wraps the upper corner to 0 in the last cell of its period.
    #[inline(always)]
    fn corners(self) -> ([u32; 2], Self::Real) {
        let (cell, offset) = self.cell();
        ([cell, cell + 1], offset)
    }
}

impl<R: Real> LatticeCoordinate for R {
    type Real = R;
    #[inline(always)]
    fn cell(self) -> (u32, R) {
        lattice_cell(self)
    }
}
