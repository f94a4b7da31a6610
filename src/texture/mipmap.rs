//! Image textures with mip-maps (Watt §8.8, after Williams 1983).
//!
//! An image is decoded once into linear RGBA `f32` texels (8- and 16-bit
//! images are taken to be sRGB-encoded and decoded with the exact sRGB
//! curve, float images — EXR, HDR — are already linear; alpha is always
//! linear and not premultiplied), and a pyramid of successively halved
//! images is built from it by box filtering. The pyramid is immutable and
//! shared through `Arc`.
//!
//! # Conventions
//!
//! * uv (0, 0) is the top-left corner of the image, u to the right, v down;
//!   texel (i, j) has its centre at `((i + ½)/width, (j + ½)/height)`.
//! * **Non-power-of-two sizes**: each level is `max(1, ⌊w/2⌋) × max(1, ⌊h/2⌋)`
//!   of the one below, and each of its texels is the *area-weighted* box
//!   average of the part of the finer level it covers (for an odd width the
//!   footprint is 2 + 1/⌊w/2⌋ texels wide and the edge texels are shared
//!   fractionally). For power-of-two sizes this is the ordinary 2 × 2 box;
//!   in every case each level's mean equals the image mean (up to rounding).
//! * **Level selection** (Williams' D in the per-component form
//!   pbrt uses): `D = log2(max(|∂u/∂x|·w, |∂v/∂x|·h, |∂u/∂y|·w, |∂v/∂y|·h))`
//!   for the level-0 size w × h, clamped to `[0, n_levels − 1]`; D ≤ 0 is
//!   magnification and uses bilinear filtering of level 0. (Watt's text
//!   takes the Euclidean lengths of the two derivative vectors instead; the
//!   two agree for derivatives along u or v and differ by at most √2.)
//! * **Non-finite input**: a NaN or infinite uv returns the image mean (the
//!   one texel of the coarsest level); a NaN derivative counts as zero, an
//!   infinite one selects the coarsest level. Nothing panics for any input.

use glam::{Vec2, Vec4};
use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

/// Errors from loading or building textures.
#[derive(Debug)]
pub enum TextureError {
    /// The image could not be opened or decoded.
    Image {
        path: PathBuf,
        source: image::ImageError,
    },
    /// A width or height of zero, or a texel count that does not match.
    BadDimensions {
        width: u32,
        height: u32,
        n_texels: usize,
    },
    /// The six faces of a cube map are not all square and of one size.
    CubeFacesMismatch,
    /// Writing an output image failed.
    Write {
        path: PathBuf,
        source: image::ImageError,
    },
    /// The image file could not be read (missing, a directory or device,
    /// too large).
    Read(crate::files::ReadError),
    /// The header declares more pixels than [`MAX_TEXTURE_PIXELS`] or a
    /// side over [`MAX_TEXTURE_SIDE`]; refused before decoding.
    TooManyPixels {
        path: PathBuf,
        width: u32,
        height: u32,
    },
    /// A float image (EXR, HDR) holds NaN or infinite texels.
    NonFiniteTexels {
        path: PathBuf,
        count: usize,
        first: (u32, u32),
    },
}

/// The largest image texture or environment map, in pixels (8192², or
/// 16384 × 4096, ...). Images are held as an RGBA `f32` pyramid of
/// 4/3 · 16 bytes per pixel, so this caps one image at about 1.33 GiB; the
/// decoder's own allocations are capped at 16 bytes per pixel of it
/// ([`MAX_DECODE_BYTES`]).
pub const MAX_TEXTURE_PIXELS: u64 = 1 << 26;

/// The longest side of an image texture or environment map.
pub const MAX_TEXTURE_SIDE: u32 = 32768;

/// The `image` decoder's allocation cap: one RGBA `f32` copy of the
/// largest allowed image.
pub const MAX_DECODE_BYTES: u64 = MAX_TEXTURE_PIXELS * 16;

impl fmt::Display for TextureError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TextureError::Image { path, source } => {
                write!(f, "cannot load image {}: {source}", path.display())
            }
            TextureError::BadDimensions {
                width,
                height,
                n_texels,
            } => write!(
                f,
                "bad texture dimensions {width}×{height} for {n_texels} texels"
            ),
            TextureError::CubeFacesMismatch => {
                write!(f, "cube map faces must be square and all the same size")
            }
            TextureError::Write { path, source } => {
                write!(f, "cannot write image {}: {source}", path.display())
            }
            TextureError::Read(error) => write!(f, "cannot load image {error}"),
            TextureError::TooManyPixels {
                path,
                width,
                height,
            } => write!(
                f,
                "cannot load image {}: {width}×{height} is too large (the limit is {MAX_TEXTURE_PIXELS} pixels, e.g. 8192×8192, and {MAX_TEXTURE_SIDE} per side)",
                path.display()
            ),
            TextureError::NonFiniteTexels { path, count, first } => write!(
                f,
                "cannot load image {}: {count} texel{} NaN or infinite (the first at x = {}, y = {})",
                path.display(),
                if *count == 1 { " is" } else { "s are" },
                first.0,
                first.1
            ),
        }
    }
}

impl std::error::Error for TextureError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            TextureError::Image { source, .. } | TextureError::Write { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// How the stored image values are encoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ColourSpace {
    /// sRGB-encoded colour (decoded to linear before filtering).
    Srgb,
    /// Already linear.
    Linear,
    /// sRGB for 8- and 16-bit integer images, linear for float images.
    Auto,
}

/// What a lookup outside [0, 1] does, per axis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum WrapMode {
    /// Tile the image.
    #[default]
    Repeat,
    /// Extend the edge texels.
    Clamp,
    /// Tile with every other copy mirrored, so edges meet their mirror image.
    Mirror,
}

/// The reconstruction filter.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum FilterMode {
    /// The nearest texel of level 0, ignoring the footprint (Watt Fig. 8.3's
    /// aliased case).
    Point,
    /// Bilinear interpolation of level 0, ignoring the footprint.
    Bilinear,
    /// Williams' mip-mapping: bilinear in the two levels around D, blended
    /// linearly in D (bilinear magnification when D ≤ 0).
    #[default]
    Trilinear,
}

/// How a texture is sampled: a wrap mode per axis and a filter.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct SamplerSettings {
    pub wrap_u: WrapMode,
    pub wrap_v: WrapMode,
    pub filter: FilterMode,
}

/// One level of the pyramid: linear RGBA texels in row-major order.
#[derive(Clone, Debug, PartialEq)]
pub struct MipLevel {
    pub width: u32,
    pub height: u32,
    pub texels: Vec<Vec4>,
}

impl MipLevel {
    fn texel(&self, x: u32, y: u32) -> Vec4 {
        self.texels[y as usize * self.width as usize + x as usize]
    }

    /// The mean of all texels.
    pub fn mean(&self) -> Vec4 {
        // Sum in f64 so that a large image's mean is not dominated by
        // rounding error.
        let mut sum = [0.0f64; 4];
        for texel in &self.texels {
            for (channel, value) in sum.iter_mut().zip(texel.to_array()) {
                *channel += value as f64;
            }
        }
        let n = self.texels.len().max(1) as f64;
        Vec4::new(
            (sum[0] / n) as f32,
            (sum[1] / n) as f32,
            (sum[2] / n) as f32,
            (sum[3] / n) as f32,
        )
    }
}

/// Decodes the image at `path` within the texture limits (see
/// [`MipMap::load`]).
fn decode_image(path: &Path) -> Result<image::DynamicImage, TextureError> {
    let bytes = crate::files::read_bounded(path, crate::files::InputKind::Image)
        .map_err(TextureError::Read)?;
    let image_error = |source| TextureError::Image {
        path: path.to_path_buf(),
        source,
    };
    let (width, height) = limited_reader(&bytes, path)
        .and_then(|header| header.into_dimensions())
        .map_err(image_error)?;
    if width > MAX_TEXTURE_SIDE
        || height > MAX_TEXTURE_SIDE
        || u64::from(width) * u64::from(height) > MAX_TEXTURE_PIXELS
    {
        return Err(TextureError::TooManyPixels {
            path: path.to_path_buf(),
            width,
            height,
        });
    }
    limited_reader(&bytes, path)
        .and_then(|reader| reader.decode())
        .map_err(image_error)
}

/// A decoder over `bytes` under the texture limits; the format from the
/// content, else from the extension (as `image::open` does).
fn limited_reader<'a>(
    bytes: &'a [u8],
    path: &Path,
) -> image::ImageResult<image::ImageReader<std::io::Cursor<&'a [u8]>>> {
    let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes)).with_guessed_format()?;
    if reader.format().is_none() {
        if let Ok(format) = image::ImageFormat::from_path(path) {
            reader.set_format(format);
        }
    }
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_TEXTURE_SIDE);
    limits.max_image_height = Some(MAX_TEXTURE_SIDE);
    limits.max_alloc = Some(MAX_DECODE_BYTES);
    reader.limits(limits);
    Ok(reader)
}

/// How many texels of a float image are NaN or infinite, and where the
/// first is (8- and 16-bit images cannot hold either).
fn non_finite_texels(image: &image::DynamicImage) -> Option<(usize, (u32, u32))> {
    let buffer = match image {
        image::DynamicImage::ImageRgb32F(_) | image::DynamicImage::ImageRgba32F(_) => {
            image.to_rgba32f()
        }
        _ => return None,
    };
    let mut count = 0;
    let mut first = None;
    for (x, y, pixel) in buffer.enumerate_pixels() {
        if !pixel.0.iter().all(|c| c.is_finite()) {
            count += 1;
            first.get_or_insert((x, y));
        }
    }
    first.map(|first| (count, first))
}

/// A mip pyramid: level 0 is the full image, each further level halves it,
/// down to 1 × 1.
#[derive(Clone, Debug, PartialEq)]
pub struct MipMap {
    levels: Vec<MipLevel>,
}

/// The sRGB electro-optical transfer function (IEC 61966-2-1): encoded
/// value in [0, 1] to linear.
pub fn srgb_to_linear(encoded: f32) -> f32 {
    if encoded <= 0.04045 {
        encoded / 12.92
    } else {
        ((encoded + 0.055) / 1.055).powf(2.4)
    }
}

/// The inverse of [`srgb_to_linear`], for writing linear values to 8-bit
/// images. Input is clamped to [0, 1]; NaN becomes 0.
pub fn linear_to_srgb(linear: f32) -> f32 {
    let linear = if linear.is_nan() {
        0.0
    } else {
        linear.clamp(0.0, 1.0)
    };
    if linear <= 0.003_130_8 {
        12.92 * linear
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    }
}

/// The 256 decoded values of 8-bit sRGB, computed once.
fn srgb8_table() -> &'static [f32; 256] {
    static TABLE: OnceLock<[f32; 256]> = OnceLock::new();
    TABLE.get_or_init(|| std::array::from_fn(|i| srgb_to_linear(i as f32 / 255.0)))
}

/// Map an integer texel coordinate into [0, size) by the wrap mode.
fn wrap_index(index: i64, size: u32, mode: WrapMode) -> u32 {
    let size = size as i64;
    let wrapped = match mode {
        WrapMode::Repeat => index.rem_euclid(size),
        WrapMode::Clamp => index.clamp(0, size - 1),
        WrapMode::Mirror => {
            let period = index.rem_euclid(2 * size);
            if period >= size {
                2 * size - 1 - period
            } else {
                period
            }
        }
    };
    wrapped as u32
}

/// Area-weighted box resampling of one axis from `source_size` to
/// `target_size ≤ source_size` samples: output sample i averages the source
/// interval [i·r, (i+1)·r), r = source/target, weighting each source sample
/// by its overlap. Returns, for each output, (first source index, weights).
fn box_weights(source_size: u32, target_size: u32) -> Vec<(usize, Vec<f64>)> {
    let ratio = source_size as f64 / target_size as f64;
    (0..target_size)
        .map(|i| {
            let start = i as f64 * ratio;
            let end = (i + 1) as f64 * ratio;
            let first = start.floor() as usize;
            let last = ((end.ceil() as usize).min(source_size as usize)).max(first + 1);
            let weights = (first..last)
                .map(|j| {
                    let overlap = (end.min(j as f64 + 1.0) - start.max(j as f64)).max(0.0);
                    overlap / ratio
                })
                .collect();
            (first, weights)
        })
        .collect()
}

/// The next coarser level by separable area-weighted box filtering.
fn downsample(level: &MipLevel) -> MipLevel {
    let target_width = (level.width / 2).max(1);
    let target_height = (level.height / 2).max(1);
    let columns = box_weights(level.width, target_width);
    let rows = box_weights(level.height, target_height);
    // Horizontal pass: height × target_width.
    let mut horizontal = Vec::with_capacity(level.height as usize * target_width as usize);
    for y in 0..level.height {
        for (first, weights) in &columns {
            let mut sum = Vec4::ZERO;
            for (k, weight) in weights.iter().enumerate() {
                sum += level.texel((first + k) as u32, y) * (*weight as f32);
            }
            horizontal.push(sum);
        }
    }
    // Vertical pass: target_height × target_width.
    let mut texels = Vec::with_capacity(target_height as usize * target_width as usize);
    for (first, weights) in &rows {
        for x in 0..target_width as usize {
            let mut sum = Vec4::ZERO;
            for (k, weight) in weights.iter().enumerate() {
                sum += horizontal[(first + k) * target_width as usize + x] * (*weight as f32);
            }
            texels.push(sum);
        }
    }
    MipLevel {
        width: target_width,
        height: target_height,
        texels,
    }
}

impl MipMap {
    /// Build the pyramid from linear RGBA texels (row-major, top row first).
    pub fn from_linear_rgba(
        width: u32,
        height: u32,
        texels: Vec<Vec4>,
    ) -> Result<MipMap, TextureError> {
        if width == 0 || height == 0 || texels.len() != width as usize * height as usize {
            return Err(TextureError::BadDimensions {
                width,
                height,
                n_texels: texels.len(),
            });
        }
        let mut levels = vec![MipLevel {
            width,
            height,
            texels,
        }];
        while let Some(last) = levels.last().filter(|l| l.width > 1 || l.height > 1) {
            let next = downsample(last);
            levels.push(next);
        }
        Ok(MipMap { levels })
    }

    /// Build the pyramid from a decoded image.
    pub fn from_image(
        image: &image::DynamicImage,
        colour_space: ColourSpace,
    ) -> Result<MipMap, TextureError> {
        use image::DynamicImage;
        let is_float = matches!(
            image,
            DynamicImage::ImageRgb32F(_) | DynamicImage::ImageRgba32F(_)
        );
        let srgb = match colour_space {
            ColourSpace::Srgb => true,
            ColourSpace::Linear => false,
            ColourSpace::Auto => !is_float,
        };
        let (width, height) = (image.width(), image.height());
        let texels: Vec<Vec4> = if is_float {
            image
                .to_rgba32f()
                .pixels()
                .map(|p| {
                    let decode = |c: f32| if srgb { srgb_to_linear(c) } else { c };
                    Vec4::new(decode(p[0]), decode(p[1]), decode(p[2]), p[3])
                })
                .collect()
        } else if matches!(
            image,
            DynamicImage::ImageLuma8(_)
                | DynamicImage::ImageLumaA8(_)
                | DynamicImage::ImageRgb8(_)
                | DynamicImage::ImageRgba8(_)
        ) {
            let table = srgb8_table();
            image
                .to_rgba8()
                .pixels()
                .map(|p| {
                    let decode = |c: u8| {
                        if srgb {
                            table[c as usize]
                        } else {
                            c as f32 / 255.0
                        }
                    };
                    Vec4::new(
                        decode(p[0]),
                        decode(p[1]),
                        decode(p[2]),
                        p[3] as f32 / 255.0,
                    )
                })
                .collect()
        } else {
            image
                .to_rgba16()
                .pixels()
                .map(|p| {
                    let decode = |c: u16| {
                        let value = c as f32 / 65535.0;
                        if srgb { srgb_to_linear(value) } else { value }
                    };
                    Vec4::new(
                        decode(p[0]),
                        decode(p[1]),
                        decode(p[2]),
                        p[3] as f32 / 65535.0,
                    )
                })
                .collect()
        };
        MipMap::from_linear_rgba(width, height, texels)
    }

    /// Load a PNG, JPEG, EXR (or any format the `image` features enable) and
    /// build its pyramid.
    ///
    /// The file goes through the bounded reader; the header's size is
    /// checked against [`MAX_TEXTURE_PIXELS`] before anything is decoded, the
    /// decoder runs under the `image` crate's `Limits`, and any decoding
    /// error (truncated data, a bad checksum) or non-finite texel is an
    /// error here, never a texture that fails later.
    pub fn load(path: &Path, colour_space: ColourSpace) -> Result<MipMap, TextureError> {
        let image = decode_image(path)?;
        if let Some((count, first)) = non_finite_texels(&image) {
            return Err(TextureError::NonFiniteTexels {
                path: path.to_path_buf(),
                count,
                first,
            });
        }
        MipMap::from_image(&image, colour_space)
    }

    pub fn n_levels(&self) -> usize {
        self.levels.len()
    }

    /// Level `index` (0 = full resolution), clamped to the coarsest.
    pub fn level(&self, index: usize) -> &MipLevel {
        &self.levels[index.min(self.levels.len() - 1)]
    }

    pub fn width(&self) -> u32 {
        self.levels[0].width
    }

    pub fn height(&self) -> u32 {
        self.levels[0].height
    }

    /// The image mean: the single texel of the coarsest level.
    pub fn mean(&self) -> Vec4 {
        self.levels[self.levels.len() - 1].texels[0]
    }

    /// The nearest texel of a level.
    pub fn sample_point(
        &self,
        level_index: usize,
        uv: Vec2,
        wrap_u: WrapMode,
        wrap_v: WrapMode,
    ) -> Vec4 {
        if !uv.is_finite() {
            return self.mean();
        }
        let level = self.level(level_index);
        let x = (uv.x as f64 * level.width as f64).floor() as i64;
        let y = (uv.y as f64 * level.height as f64).floor() as i64;
        level.texel(
            wrap_index(x, level.width, wrap_u),
            wrap_index(y, level.height, wrap_v),
        )
    }

    /// Bilinear interpolation between the four texel centres around uv.
    pub fn sample_bilinear(
        &self,
        level_index: usize,
        uv: Vec2,
        wrap_u: WrapMode,
        wrap_v: WrapMode,
    ) -> Vec4 {
        if !uv.is_finite() {
            return self.mean();
        }
        let level = self.level(level_index);
        // Continuous texel coordinates with texel centres at integers; f64
        // keeps the fraction meaningful for large tiled uv.
        let x = uv.x as f64 * level.width as f64 - 0.5;
        let y = uv.y as f64 * level.height as f64 - 0.5;
        let x0 = x.floor();
        let y0 = y.floor();
        let fx = (x - x0) as f32;
        let fy = (y - y0) as f32;
        let (x0, y0) = (x0 as i64, y0 as i64);
        let xa = wrap_index(x0, level.width, wrap_u);
        let xb = wrap_index(x0.saturating_add(1), level.width, wrap_u);
        let ya = wrap_index(y0, level.height, wrap_v);
        let yb = wrap_index(y0.saturating_add(1), level.height, wrap_v);
        let top = level.texel(xa, ya).lerp(level.texel(xb, ya), fx);
        let bottom = level.texel(xa, yb).lerp(level.texel(xb, yb), fx);
        top.lerp(bottom, fy)
    }

    /// Williams' D as a continuous level, clamped to `[0, n_levels − 1]`
    /// (see the module documentation).
    pub fn williams_level(&self, duv_dx: Vec2, duv_dy: Vec2) -> f32 {
        let (w, h) = (self.width() as f32, self.height() as f32);
        let finite_or_zero = |d: f32| if d.is_nan() { 0.0 } else { d.abs() };
        let texel_extent = (finite_or_zero(duv_dx.x) * w)
            .max(finite_or_zero(duv_dx.y) * h)
            .max(finite_or_zero(duv_dy.x) * w)
            .max(finite_or_zero(duv_dy.y) * h);
        let coarsest = (self.n_levels() - 1) as f32;
        if texel_extent <= 1.0 {
            return 0.0;
        }
        let level = texel_extent.log2();
        if level.is_finite() {
            level.min(coarsest)
        } else {
            coarsest
        }
    }

    /// Filtered lookup at uv with screen-space derivatives, by the
    /// sampler's filter and wrap modes.
    pub fn sample(&self, uv: Vec2, duv_dx: Vec2, duv_dy: Vec2, settings: &SamplerSettings) -> Vec4 {
        let (wu, wv) = (settings.wrap_u, settings.wrap_v);
        match settings.filter {
            FilterMode::Point => self.sample_point(0, uv, wu, wv),
            FilterMode::Bilinear => self.sample_bilinear(0, uv, wu, wv),
            FilterMode::Trilinear => {
                let level = self.williams_level(duv_dx, duv_dy);
                let finer = level.floor();
                let blend = level - finer;
                let finer = finer as usize;
                let fine_value = self.sample_bilinear(finer, uv, wu, wv);
                if blend == 0.0 || finer + 1 >= self.n_levels() {
                    fine_value
                } else {
                    // Linear interpolation from the two nearest levels (§8.8).
                    fine_value.lerp(self.sample_bilinear(finer + 1, uv, wu, wv), blend)
                }
            }
        }
    }
}

/// A shared mip pyramid together with how to sample it.
#[derive(Clone, Debug)]
pub struct ImageTexture {
    pub mipmap: Arc<MipMap>,
    pub settings: SamplerSettings,
}

impl ImageTexture {
    pub fn new(mipmap: Arc<MipMap>, settings: SamplerSettings) -> ImageTexture {
        ImageTexture { mipmap, settings }
    }

    /// Filtered linear RGBA at uv.
    pub fn evaluate(&self, uv: Vec2, duv_dx: Vec2, duv_dy: Vec2) -> Vec4 {
        self.mipmap.sample(uv, duv_dx, duv_dy, &self.settings)
    }
}

/// Loads each image file once and hands out the shared pyramid, so that a
/// scene naming the same file in several materials decodes and filters it
/// only once, and only when some material asks for it.
#[derive(Debug, Default)]
pub struct MipMapCache {
    loaded: Mutex<HashMap<(PathBuf, ColourSpace), Arc<MipMap>>>,
}

impl MipMapCache {
    pub fn new() -> MipMapCache {
        MipMapCache::default()
    }

    /// The pyramid for `path`, loading it on first use.
    pub fn get_or_load(
        &self,
        path: &Path,
        colour_space: ColourSpace,
    ) -> Result<Arc<MipMap>, TextureError> {
        let key = (path.to_path_buf(), colour_space);
        if let Some(found) = self
            .loaded
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
            .get(&key)
        {
            return Ok(Arc::clone(found));
        }
        // Decode outside the lock; if two threads race, both decode and the
        // first insertion wins, which is harmless.
        let mipmap = Arc::new(MipMap::load(path, colour_space)?);
        let mut loaded = self
            .loaded
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        Ok(Arc::clone(loaded.entry(key).or_insert(mipmap)))
    }

    /// How many distinct images are loaded.
    pub fn len(&self) -> usize {
        self.loaded
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
            .len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_weights_sum_to_one_and_cover_each_source_sample_equally() {
        for (source, target) in [(8, 4), (7, 3), (5, 2), (3, 1), (1, 1), (9, 4)] {
            let weights = box_weights(source, target);
            let mut coverage = vec![0.0f64; source as usize];
            for (first, w) in &weights {
                assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
                for (k, value) in w.iter().enumerate() {
                    coverage[first + k] += value;
                }
            }
            // Every source sample contributes target/source in total, which
            // is why the mean is preserved.
            for c in coverage {
                assert!((c - target as f64 / source as f64).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn wrap_index_modes() {
        assert_eq!(wrap_index(-1, 4, WrapMode::Repeat), 3);
        assert_eq!(wrap_index(4, 4, WrapMode::Repeat), 0);
        assert_eq!(wrap_index(-1, 4, WrapMode::Clamp), 0);
        assert_eq!(wrap_index(9, 4, WrapMode::Clamp), 3);
        assert_eq!(wrap_index(-1, 4, WrapMode::Mirror), 0);
        assert_eq!(wrap_index(4, 4, WrapMode::Mirror), 3);
        assert_eq!(wrap_index(8, 4, WrapMode::Mirror), 0);
        assert_eq!(wrap_index(i64::MIN, 4, WrapMode::Mirror), 0);
        assert_eq!(
            wrap_index(i64::MAX, 3, WrapMode::Repeat),
            (i64::MAX % 3) as u32
        );
    }
}
