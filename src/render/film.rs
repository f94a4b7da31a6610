//! The film: sample positions, the reconstruction filter, the per-pixel
//! random sequence, and writing the finished image.
//!
//! Determinism: every random number a camera sample uses is a hash of
//! (seed, pixel, sample index, purpose), never a shared generator, so an
//! image does not depend on which thread rendered which tile.

use crate::files::{OutputError, OutputFile, check_output_path};
use glam::Vec3;
use std::path::{Path, PathBuf};

/// The reconstruction filter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Filter {
    /// Each pixel averages its own samples.
    Box,
    /// Weight (1 − |dx|)(1 − |dy|) over a radius of one pixel around the
    /// pixel centre, so samples also reach the eight neighbours.
    Tent,
}

impl Filter {
    /// Filter weight of a sample at offset (dx, dy) pixels from a pixel
    /// centre: separable, `axis_weight(dx) * axis_weight(dy)`.
    pub fn weight(self, dx: f32, dy: f32) -> f32 {
        self.axis_weight(dx) * self.axis_weight(dy)
    }

    /// The one-dimensional factor of [`Filter::weight`] at offset `d` pixels.
    #[inline]
    pub fn axis_weight(self, d: f32) -> f32 {
        match self {
            Filter::Box => {
                if d.abs() <= 0.5 {
                    1.0
                } else {
                    0.0
                }
            }
            Filter::Tent => (1.0 - d.abs()).max(0.0),
        }
    }

    /// Where a sample lies relative to its pixel's centre, per axis, when
    /// the filter is importance-sampled: `u` uniform in [0, 1) mapped
    /// through the inverse CDF of `axis_weight` (monotone, so a stratified
    /// `u` stays stratified). Box: [−½, ½); tent: [−1, 1).
    pub fn sample_offset(self, u: f32) -> f32 {
        match self {
            Filter::Box => u - 0.5,
            Filter::Tent => {
                if u < 0.5 {
                    (2.0 * u).sqrt() - 1.0
                } else {
                    1.0 - (2.0 - 2.0 * u).sqrt()
                }
            }
        }
    }

    /// How many pixels around its own a sample can reach.
    pub fn pixel_radius(self) -> i32 {
        match self {
            Filter::Box => 0,
            Filter::Tent => 1,
        }
    }
}

/// A 64-bit mix (the finaliser of SplitMix64, Steele et al. 2014): a good
/// enough hash for sample decorrelation, and free of state.
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A small counter-based generator: the stream is fixed by its key.
#[derive(Clone, Copy, Debug)]
pub struct SampleRng {
    key: u64,
    counter: u64,
}

impl SampleRng {
    pub fn new(seed: u64, pixel_x: u32, pixel_y: u32, sample_index: u32, purpose: u32) -> Self {
        Self::with_sample_hash(
            seed,
            pixel_x,
            pixel_y,
            SampleRng::sample_hash(sample_index, purpose),
        )
    }

    /// The part of the key that depends on the sample index and purpose
    /// only: a caller keying many pixels' streams computes it once per
    /// index ([`SampleRng::with_sample_hash`]).
    #[inline]
    pub fn sample_hash(sample_index: u32, purpose: u32) -> u64 {
        mix64((sample_index as u64) | ((purpose as u64) << 32))
    }

    /// [`SampleRng::new`] with its sample hash given: the same stream.
    #[inline]
    pub fn with_sample_hash(seed: u64, pixel_x: u32, pixel_y: u32, sample_hash: u64) -> Self {
        let pixel_key = (pixel_x as u64) | ((pixel_y as u64) << 32);
        let key = mix64(seed ^ mix64(pixel_key ^ sample_hash));
        Self { key, counter: 0 }
    }

    /// A stream for code that will not draw from it (keying costs three
    /// hashes): fixed, not decorrelated from anything.
    pub const fn unkeyed() -> Self {
        Self { key: 0, counter: 0 }
    }

    /// Uniform in [0, 1), 24 random bits so the value is exact in f32.
    pub fn next_f32(&mut self) -> f32 {
        self.counter += 1;
        (mix64(self.key ^ self.counter.wrapping_mul(0xd1b5_4a32_d192_ed03)) >> 40) as f32
            * (1.0 / (1u64 << 24) as f32)
    }
}

/// Sample `index` of `spp` inside a pixel, as an offset in [0, 1)².
/// A square count uses an n×n jittered grid (stratified, Watt §10.6);
/// any other count uses n-rooks jitter (one sample per row and per
/// column, the columns shuffled by the pixel's own permutation).
pub fn stratified_offset(rng_seed: (u64, u32, u32), index: u32, spp: u32) -> (f32, f32) {
    PixelStrata::new(spp).offset(rng_seed, index)
}

/// The strata of `spp` samples per pixel, decided once per render
/// instead of per sample (the square test is a libm `sqrt` and `round`
/// in f64): [`PixelStrata::offset`] is [`stratified_offset`].
#[derive(Clone, Copy, Debug)]
pub struct PixelStrata {
    spp: u32,
    /// The side of the n×n grid, or `None` for n-rooks.
    side: Option<u32>,
}

impl PixelStrata {
    pub fn new(spp: u32) -> Self {
        let side = (spp as f64).sqrt().round() as u32;
        Self {
            spp,
            side: (side * side == spp).then_some(side),
        }
    }

    /// Sample `index` of the pixel `rng_seed` = (seed, x, y).
    #[inline]
    pub fn offset(&self, rng_seed: (u64, u32, u32), index: u32) -> (f32, f32) {
        self.offset_hashed(rng_seed, index, PixelStrata::sample_hash(index))
    }

    /// The hash of sample `index` that every pixel's offset of that index
    /// shares ([`PixelStrata::offset_hashed`]).
    #[inline]
    pub fn sample_hash(index: u32) -> u64 {
        SampleRng::sample_hash(index, 0)
    }

    /// [`PixelStrata::offset`] with the index's [`PixelStrata::sample_hash`]
    /// given, so a band computes it once per index, not once per sample.
    #[inline]
    pub fn offset_hashed(
        &self,
        rng_seed: (u64, u32, u32),
        index: u32,
        sample_hash: u64,
    ) -> (f32, f32) {
        let jitter = pixel_jitter(rng_seed, sample_hash);
        match self.side {
            Some(side) => grid_offset(side, index % side, index / side, jitter),
            None => {
                let column = permuted_index(index, self.spp, rooks_key(rng_seed));
                rooks_offset(self.spp, column, index, jitter)
            }
        }
    }

    /// Every offset of the pixel `rng_seed`, in index order, through
    /// `emit`: [`PixelStrata::offset_hashed`] of each index, with
    /// `sample_hashes[index]` its sample hash (one per sample of the
    /// pixel), and the pixel's own work (the grid cell's division, the
    /// n-rooks key) done once per pixel.
    #[inline]
    pub fn pixel_offsets(
        &self,
        rng_seed: (u64, u32, u32),
        sample_hashes: &[u64],
        mut emit: impl FnMut(f32, f32),
    ) {
        debug_assert_eq!(sample_hashes.len(), self.spp as usize);
        match self.side {
            Some(side) => {
                let (mut cell_x, mut cell_y) = (0, 0);
                for &hash in sample_hashes {
                    let (x, y) = grid_offset(side, cell_x, cell_y, pixel_jitter(rng_seed, hash));
                    emit(x, y);
                    cell_x += 1;
                    if cell_x == side {
                        cell_x = 0;
                        cell_y += 1;
                    }
                }
            }
            None => {
                let key = rooks_key(rng_seed);
                for (&hash, index) in sample_hashes.iter().zip(0..) {
                    let column = permuted_index(index, self.spp, key);
                    let (x, y) =
                        rooks_offset(self.spp, column, index, pixel_jitter(rng_seed, hash));
                    emit(x, y);
                }
            }
        }
    }
}

/// A sample's two jitter numbers: the first two of its stream.
#[inline(always)]
fn pixel_jitter(rng_seed: (u64, u32, u32), sample_hash: u64) -> (f32, f32) {
    let (seed, pixel_x, pixel_y) = rng_seed;
    let mut rng = SampleRng::with_sample_hash(seed, pixel_x, pixel_y, sample_hash);
    let jitter_x = rng.next_f32();
    (jitter_x, rng.next_f32())
}

/// The jittered point of cell (x, y) of an n×n grid.
#[inline(always)]
fn grid_offset(side: u32, cell_x: u32, cell_y: u32, jitter: (f32, f32)) -> (f32, f32) {
    (
        (cell_x as f32 + jitter.0) / side as f32,
        (cell_y as f32 + jitter.1) / side as f32,
    )
}

/// The key of a pixel's n-rooks permutation: a keyed permutation of
/// 0..spp (invert nothing, just rank by hash).
#[inline(always)]
fn rooks_key((seed, pixel_x, pixel_y): (u64, u32, u32)) -> u64 {
    mix64(seed ^ ((pixel_x as u64) << 20) ^ pixel_y as u64)
}

/// The jittered point of n-rooks sample `row` in column `column`.
#[inline(always)]
fn rooks_offset(spp: u32, column: u32, row: u32, jitter: (f32, f32)) -> (f32, f32) {
    (
        (column as f32 + jitter.0) / spp as f32,
        (row as f32 + jitter.1) / spp as f32,
    )
}

/// A bijection of 0..n keyed by `key` (cycle-walking over a power-of-two
/// xorshift-multiply permutation, Kensler 2013 style).
fn permuted_index(index: u32, n: u32, key: u64) -> u32 {
    let mask = n.next_power_of_two() - 1;
    let key = key as u32;
    let mut i = index;
    loop {
        i ^= key & mask;
        i = i.wrapping_mul(0x9e37_79b1 | 1) & mask;
        i ^= (i >> 3) & mask;
        i = i.wrapping_add(key >> 16) & mask;
        if i < n {
            return i;
        }
    }
}

/// Largest accepted image side, and pixel count (8192² ≈ 67 M pixels,
/// about 800 MB of f32 film): beyond this a typo, not a render.
pub const MAX_IMAGE_SIDE: u32 = 32_768;
pub const MAX_IMAGE_PIXELS: u64 = 8192 * 8192;
pub const MAX_SAMPLES_PER_PIXEL: u32 = 65_536;

/// An image size or sample count the film refuses.
#[derive(Clone, Debug, PartialEq)]
pub enum ImageSettingsError {
    ZeroSize { width: u32, height: u32 },
    TooLarge { width: u32, height: u32 },
    ZeroSamples,
    TooManySamples(u32),
}

impl std::fmt::Display for ImageSettingsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ImageSettingsError::ZeroSize { width, height } => {
                write!(
                    f,
                    "image size {width}x{height} has no pixels; both sides must be at least 1"
                )
            }
            ImageSettingsError::TooLarge { width, height } => write!(
                f,
                "image size {width}x{height} is too large (at most {MAX_IMAGE_SIDE} per side and {MAX_IMAGE_PIXELS} pixels)"
            ),
            ImageSettingsError::ZeroSamples => write!(f, "samples per pixel must be at least 1"),
            ImageSettingsError::TooManySamples(spp) => {
                write!(
                    f,
                    "{spp} samples per pixel is too many (at most {MAX_SAMPLES_PER_PIXEL})"
                )
            }
        }
    }
}

impl std::error::Error for ImageSettingsError {}

/// Checks an image size and sample count against the film's limits (the
/// scene loader checks the scene's own, a render the final ones).
pub fn validate_image_settings(
    width: u32,
    height: u32,
    spp: u32,
) -> Result<(), ImageSettingsError> {
    if width == 0 || height == 0 {
        return Err(ImageSettingsError::ZeroSize { width, height });
    }
    if width > MAX_IMAGE_SIDE
        || height > MAX_IMAGE_SIDE
        || width as u64 * height as u64 > MAX_IMAGE_PIXELS
    {
        return Err(ImageSettingsError::TooLarge { width, height });
    }
    if spp == 0 {
        return Err(ImageSettingsError::ZeroSamples);
    }
    if spp > MAX_SAMPLES_PER_PIXEL {
        return Err(ImageSettingsError::TooManySamples(spp));
    }
    Ok(())
}

/// A finished image in linear RGB, row-major from the top-left.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<Vec3>,
}

impl Image {
    pub fn pixel(&self, x: u32, y: u32) -> Vec3 {
        self.pixels[(y * self.width + x) as usize]
    }

    pub fn mean(&self) -> Vec3 {
        self.pixels.iter().copied().sum::<Vec3>() / self.pixels.len().max(1) as f32
    }

    /// 8-bit sRGB bytes (IEC 61966-2-1 transfer function), RGB interleaved.
    pub fn to_srgb8(&self) -> Vec<u8> {
        self.pixels
            .iter()
            .flat_map(|p| [p.x, p.y, p.z])
            .map(|linear| (linear_to_srgb(linear) * 255.0 + 0.5).clamp(0.0, 255.0) as u8)
            .collect()
    }
}

pub fn linear_to_srgb(linear: f32) -> f32 {
    let linear = linear.clamp(0.0, 1.0);
    if linear <= 0.003_130_8 {
        12.92 * linear
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    }
}

pub fn srgb_to_linear(encoded: f32) -> f32 {
    if encoded <= 0.040_45 {
        encoded / 12.92
    } else {
        ((encoded + 0.055) / 1.055).powf(2.4)
    }
}

/// Why an image could not be written.
#[derive(Debug)]
pub enum ImageWriteError {
    UnknownExtension(PathBuf),
    /// The output path is unusable, or writing or renaming it failed.
    Output(OutputError),
    Encode(PathBuf, image::ImageError),
}

impl std::fmt::Display for ImageWriteError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ImageWriteError::UnknownExtension(path) => write!(
                f,
                "{}: unknown image extension (use .png for 8-bit sRGB, .exr or .hdr for linear float)",
                path.display()
            ),
            ImageWriteError::Output(error) => write!(f, "{error}"),
            ImageWriteError::Encode(path, error) => write!(f, "{}: {error}", path.display()),
        }
    }
}

impl std::error::Error for ImageWriteError {}

/// The output format an extension selects.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputFormat {
    Png,
    Exr,
    Hdr,
}

impl OutputFormat {
    pub fn from_path(path: &Path) -> Option<Self> {
        let extension = path.extension()?.to_str()?.to_ascii_lowercase();
        match extension.as_str() {
            "png" => Some(OutputFormat::Png),
            "exr" => Some(OutputFormat::Exr),
            "hdr" => Some(OutputFormat::Hdr),
            _ => None,
        }
    }
}

/// Writes `image` to `path`: PNG as 8-bit sRGB, EXR / HDR as linear f32.
/// The bytes go to a temporary beside `path` (`files::OutputFile`: a random
/// name, never through a planted link), renamed over `path` only once
/// complete, so a failed write never clobbers a good image.
pub fn write_image(image: &Image, path: &Path) -> Result<(), ImageWriteError> {
    let format = OutputFormat::from_path(path)
        .ok_or_else(|| ImageWriteError::UnknownExtension(path.into()))?;
    let mut output = OutputFile::create(path).map_err(ImageWriteError::Output)?;
    let encode_error = |error| ImageWriteError::Encode(path.into(), error);
    let mut writer = std::io::BufWriter::new(output.file());
    match format {
        OutputFormat::Png => {
            let buffer = image::RgbImage::from_raw(image.width, image.height, image.to_srgb8())
                .expect("buffer size matches the image");
            buffer
                .write_to(&mut writer, image::ImageFormat::Png)
                .map_err(encode_error)?;
        }
        OutputFormat::Exr | OutputFormat::Hdr => {
            let floats: Vec<f32> = image.pixels.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
            let buffer = image::Rgb32FImage::from_raw(image.width, image.height, floats)
                .expect("buffer size matches the image");
            let image_format = if format == OutputFormat::Exr {
                image::ImageFormat::OpenExr
            } else {
                image::ImageFormat::Hdr
            };
            buffer
                .write_to(&mut writer, image_format)
                .map_err(encode_error)?;
        }
    }
    use std::io::Write;
    let flushed = writer.flush();
    drop(writer);
    flushed.map_err(|error| ImageWriteError::Output(output.error(error)))?;
    output.commit().map_err(ImageWriteError::Output)
}

/// Checks, before rendering, that `path` can receive an image: a known
/// extension, and a path `files::check_output_path` accepts (its directory
/// exists and is writable; it is not a directory, link or input).
pub fn check_image_output(path: &Path) -> Result<(), ImageWriteError> {
    OutputFormat::from_path(path).ok_or_else(|| ImageWriteError::UnknownExtension(path.into()))?;
    check_output_path(path).map_err(ImageWriteError::Output)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trips() {
        for i in 0..=100 {
            let linear = i as f32 / 100.0;
            assert!((srgb_to_linear(linear_to_srgb(linear)) - linear).abs() < 1e-5);
        }
    }

    #[test]
    fn permutation_is_a_bijection() {
        for n in [2u32, 3, 5, 12, 17] {
            for key in [0u64, 1, 0xdead_beef, u64::MAX] {
                let mut seen = vec![false; n as usize];
                for i in 0..n {
                    let j = permuted_index(i, n, key) as usize;
                    assert!(!seen[j], "n {n} key {key}: {j} twice");
                    seen[j] = true;
                }
            }
        }
    }

    #[test]
    fn stratified_offsets_fill_their_strata() {
        for spp in [4u32, 5, 16] {
            let offsets: Vec<_> = (0..spp)
                .map(|i| stratified_offset((7, 3, 9), i, spp))
                .collect();
            for &(x, y) in &offsets {
                assert!((0.0..1.0).contains(&x) && (0.0..1.0).contains(&y));
            }
            // Every column stratum of width 1/spp (n-rooks) or 1/side (grid) is used.
            let side = if spp == 5 {
                5
            } else {
                (spp as f32).sqrt() as u32
            };
            let mut columns = vec![0; side as usize];
            for &(x, _) in &offsets {
                columns[(x * side as f32) as usize] += 1;
            }
            assert!(
                columns.iter().all(|&count| count == spp / side),
                "{spp}: {columns:?}"
            );
        }
    }

    /// The stream keyed in two parts (the sample hash shared by a band's
    /// pixels) is the nested-hash key of the one-call form, written out.
    #[test]
    fn split_keying_gives_the_nested_hash_stream() {
        for (seed, x, y, index, purpose) in [
            (0u64, 0, 0, 0, 0),
            (7, 3, 9, 15, 0),
            (u64::MAX, 511, 2, 3, 1),
        ] {
            let pixel_key = x as u64 | (y as u64) << 32;
            let sample_key = index as u64 | (purpose as u64) << 32;
            let key = mix64(seed ^ mix64(pixel_key ^ mix64(sample_key)));
            let expected: Vec<u32> = (1..=3u64)
                .map(|counter| {
                    (mix64(key ^ counter.wrapping_mul(0xd1b5_4a32_d192_ed03)) >> 40) as u32
                })
                .collect();
            let mut rng =
                SampleRng::with_sample_hash(seed, x, y, SampleRng::sample_hash(index, purpose));
            let drawn: Vec<u32> = (0..3)
                .map(|_| (rng.next_f32() * (1u64 << 24) as f32) as u32)
                .collect();
            assert_eq!(drawn, expected);
        }
        for spp in [4u32, 5, 9] {
            let strata = PixelStrata::new(spp);
            let hashes: Vec<u64> = (0..spp).map(PixelStrata::sample_hash).collect();
            let mut all = Vec::new();
            strata.pixel_offsets((7, 3, 9), &hashes, |x, y| all.push((x, y)));
            assert_eq!(all.len(), spp as usize);
            for index in 0..spp {
                let expected = stratified_offset((7, 3, 9), index, spp);
                assert_eq!(
                    strata.offset_hashed((7, 3, 9), index, hashes[index as usize]),
                    expected
                );
                assert_eq!(all[index as usize], expected, "spp {spp} sample {index}");
            }
        }
    }

    #[test]
    fn rng_is_uniform_enough() {
        let mut rng = SampleRng::new(1, 2, 3, 4, 5);
        let mean: f32 = (0..10_000).map(|_| rng.next_f32()).sum::<f32>() / 10_000.0;
        assert!((mean - 0.5).abs() < 0.01);
    }
}
