//! Small image generators and writers for examples and tests: the
//! checkerboard of Watt Figure 8.3 (a receding checkerboard, point-sampled
//! vs mip-mapped) and a side-by-side comparison strip.

use glam::Vec4;
use image::{Rgb, RgbImage};
use std::path::Path;

use super::mipmap::{MipMap, TextureError};

/// A `width × height` checkerboard with `n_checks_u × n_checks_v` squares,
/// the top-left square `colour_even`. Check (i, j) covers texels with
/// `⌊x·n_u/w⌋ = i`, `⌊y·n_v/h⌋ = j`, so sizes need not divide evenly.
pub fn checkerboard_image(
    width: u32,
    height: u32,
    n_checks_u: u32,
    n_checks_v: u32,
    colour_even: [u8; 3],
    colour_odd: [u8; 3],
) -> RgbImage {
    let n_u = n_checks_u.max(1) as u64;
    let n_v = n_checks_v.max(1) as u64;
    RgbImage::from_fn(width, height, |x, y| {
        let check_u = x as u64 * n_u / width.max(1) as u64;
        let check_v = y as u64 * n_v / height.max(1) as u64;
        if (check_u + check_v) % 2 == 0 {
            Rgb(colour_even)
        } else {
            Rgb(colour_odd)
        }
    })
}

/// A checkerboard texture ready to sample (sRGB-decoded, pyramid built).
pub fn checkerboard_mipmap(
    size: u32,
    n_checks: u32,
    colour_even: [u8; 3],
    colour_odd: [u8; 3],
) -> Result<MipMap, TextureError> {
    let image = checkerboard_image(size, size, n_checks, n_checks, colour_even, colour_odd);
    MipMap::from_image(
        &image::DynamicImage::ImageRgb8(image),
        super::mipmap::ColourSpace::Srgb,
    )
}

/// Encode a linear RGBA value as an 8-bit sRGB pixel (alpha dropped).
pub fn linear_to_srgb8(colour: Vec4) -> Rgb<u8> {
    let encode = |c: f32| (super::mipmap::linear_to_srgb(c) * 255.0 + 0.5) as u8;
    Rgb([encode(colour.x), encode(colour.y), encode(colour.z)])
}

/// Place images left to right, `gap` pixels apart, on a `background`
/// canvas as tall as the tallest image (shorter ones are top-aligned).
/// No images gives a 1 × 1 background pixel.
pub fn side_by_side(images: &[RgbImage], gap: u32, background: [u8; 3]) -> RgbImage {
    if images.is_empty() {
        return RgbImage::from_pixel(1, 1, Rgb(background));
    }
    let width = images.iter().map(|i| i.width()).sum::<u32>() + gap * (images.len() as u32 - 1);
    let height = images.iter().map(|i| i.height()).max().unwrap_or(1);
    let mut canvas = RgbImage::from_pixel(width.max(1), height.max(1), Rgb(background));
    let mut left = 0u32;
    for image in images {
        for (x, y, pixel) in image.enumerate_pixels() {
            canvas.put_pixel(left + x, y, *pixel);
        }
        left += image.width() + gap;
    }
    canvas
}

/// [`side_by_side`], written to `path` (format from the extension).
pub fn write_side_by_side(
    path: &Path,
    images: &[RgbImage],
    gap: u32,
    background: [u8; 3],
) -> Result<(), TextureError> {
    side_by_side(images, gap, background)
        .save(path)
        .map_err(|source| TextureError::Write {
            path: path.to_path_buf(),
            source,
        })
}
