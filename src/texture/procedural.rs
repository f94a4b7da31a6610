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

/// [`side_by_side`], written to `path` (format from the extension) through
/// `files::OutputFile`, so a failed write leaves any old file whole.
pub fn write_side_by_side(
    path: &Path,
    images: &[RgbImage],
    gap: u32,
    background: [u8; 3],
) -> Result<(), TextureError> {
    let write_error = |source| TextureError::Write {
        path: path.to_path_buf(),
        source,
    };
    let io_error = |error: std::io::Error| write_error(image::ImageError::IoError(error));
    let format = image::ImageFormat::from_path(path).map_err(write_error)?;
    let mut output = crate::files::OutputFile::create(path)
        .map_err(|error| io_error(std::io::Error::other(error.to_string())))?;
    let mut writer = std::io::BufWriter::new(output.file());
    side_by_side(images, gap, background)
        .write_to(&mut writer, format)
        .map_err(write_error)?;
    std::io::Write::flush(&mut writer).map_err(io_error)?;
    drop(writer);
    output
        .commit()
        .map_err(|error| io_error(std::io::Error::other(error.to_string())))
}

/// A pinhole camera looking down at the ground plane y = 0 as it recedes to
/// the horizon (Watt Figure 8.3), giving for each pixel the texture
/// coordinate of the plane point seen through it and the uv change to the
/// next pixel in x and y (Williams' pre-image, §8.8). For the point- vs
/// mip-mapped comparison and its measurements.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecedingPlaneView {
    pub width: u32,
    pub height: u32,
    /// Vertical field of view, radians.
    pub field_of_view: f32,
    /// How far the camera looks down from the horizontal, radians.
    pub pitch: f32,
    pub camera_height: f32,
    /// World units of the plane covered by the texture's unit square.
    pub world_per_texture: f32,
}

impl Default for RecedingPlaneView {
    fn default() -> Self {
        RecedingPlaneView {
            width: 256,
            height: 160,
            field_of_view: 50f32.to_radians(),
            pitch: 12f32.to_radians(),
            camera_height: 1.0,
            world_per_texture: 2.0,
        }
    }
}

impl RecedingPlaneView {
    /// The uv where the ray through image point (x, y) (pixel units, y
    /// down, pixel centres at +0.5) meets the plane, or `None` above the
    /// horizon.
    pub fn uv_at(&self, x: f32, y: f32) -> Option<glam::Vec2> {
        let tan_half = (0.5 * self.field_of_view).tan();
        let aspect = self.width as f32 / self.height.max(1) as f32;
        let screen_x = (2.0 * x / self.width as f32 - 1.0) * tan_half * aspect;
        let screen_y = (1.0 - 2.0 * y / self.height as f32) * tan_half;
        let (sin_pitch, cos_pitch) = self.pitch.sin_cos();
        // Camera basis: right = +x, forward tilted down by the pitch.
        let forward = glam::Vec3::new(0.0, -sin_pitch, cos_pitch);
        let up = glam::Vec3::new(0.0, cos_pitch, sin_pitch);
        let direction = glam::Vec3::X * screen_x + up * screen_y + forward;
        if direction.y >= -1e-6 {
            return None;
        }
        let t = self.camera_height / -direction.y;
        let hit = glam::Vec3::new(0.0, self.camera_height, 0.0) + t * direction;
        let uv = glam::Vec2::new(hit.x, hit.z) / self.world_per_texture;
        uv.is_finite().then_some(uv)
    }

    /// The uv at a pixel's centre and its one-pixel differences in x and y
    /// (zero where the neighbour is above the horizon).
    pub fn uv_and_derivatives(
        &self,
        pixel_x: u32,
        pixel_y: u32,
    ) -> Option<(glam::Vec2, glam::Vec2, glam::Vec2)> {
        let (x, y) = (pixel_x as f32 + 0.5, pixel_y as f32 + 0.5);
        let uv = self.uv_at(x, y)?;
        let difference = |other: Option<glam::Vec2>| other.map_or(glam::Vec2::ZERO, |o| o - uv);
        Some((
            uv,
            difference(self.uv_at(x + 1.0, y)),
            difference(self.uv_at(x, y + 1.0)),
        ))
    }
}

/// Render `view` of a textured ground plane with one lookup per pixel by
/// `settings` (sky pixels get `sky`), encoded to 8-bit sRGB: one panel of
/// Watt Figure 8.3. `side_by_side` of a `FilterMode::Point` and a
/// `FilterMode::Trilinear` panel is the whole figure.
pub fn render_receding_plane(
    mipmap: &MipMap,
    view: &RecedingPlaneView,
    settings: &super::mipmap::SamplerSettings,
    sky: [u8; 3],
) -> RgbImage {
    RgbImage::from_fn(view.width, view.height, |x, y| {
        match view.uv_and_derivatives(x, y) {
            Some((uv, duv_dx, duv_dy)) => {
                linear_to_srgb8(mipmap.sample(uv, duv_dx, duv_dy, settings))
            }
            None => Rgb(sky),
        }
    })
}
