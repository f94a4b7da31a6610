//! Image error metrics: how far a render is from a reference.
//!
//! * **RMSE** and **PSNR** in *linear* colour, over the three channels of
//!   every pixel, unclamped (a highlight above 1 counts at its full value).
//!   PSNR takes a peak of 1.0, the linear value of display white:
//!   `PSNR = 10 log10(1 / MSE)` dB. Identical images have PSNR = +∞,
//!   printed as `inf` by [`format_psnr`].
//! * **SSIM** (Wang, Bovik, Sheikh and Simoncelli 2004, "Image quality
//!   assessment: from error visibility to structural similarity", eq. 13)
//!   on the *luma of the image as displayed*: linear RGB clamped to [0, 1],
//!   sRGB-encoded, then `Y' = 0.2126 R' + 0.7152 G' + 0.0722 B'`. SSIM was
//!   designed for gamma-encoded images, so it is measured where the eye
//!   sees the picture; it leans towards structure (edges, texture) rather
//!   than the mean squared difference RMSE measures.
//!
//! SSIM's local statistics use the paper's 11×11 circular-symmetric
//! Gaussian window, σ = 1.5 pixels, normalised to unit sum. At the image
//! border the window is cut to the image and renormalised (the window is a
//! product of two 1D Gaussians and the cut region is a rectangle, so the
//! blur stays separable), so every pixel has an SSIM value and images
//! smaller than the window still get one; the paper's MATLAB code instead
//! drops the 5-pixel border ('valid' filtering), which changes the mean
//! slightly at the edges and not at all in the interior.

use crate::render::film::{Image, linear_to_srgb};

/// Wang et al. 2004, §III-C: K1 = 0.01, K2 = 0.03, dynamic range L = 1
/// (luma in [0, 1]); C1 = (K1 L)², C2 = (K2 L)² keep the ratios stable
/// where the means or variances are near zero.
pub const SSIM_K1: f64 = 0.01;
pub const SSIM_K2: f64 = 0.03;
const SSIM_C1: f64 = (SSIM_K1 * 1.0) * (SSIM_K1 * 1.0);
const SSIM_C2: f64 = (SSIM_K2 * 1.0) * (SSIM_K2 * 1.0);

/// The Gaussian window: σ = 1.5 pixels, 11 taps (radius 5), as in the paper.
pub const SSIM_WINDOW_SIGMA: f64 = 1.5;
pub const SSIM_WINDOW_RADIUS: usize = 5;

/// The error of one image against a reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageError {
    /// Root mean square difference of linear RGB values.
    pub rmse: f64,
    /// `10 log10(1 / MSE)` in dB; `f64::INFINITY` for identical images.
    pub psnr_db: f64,
    /// Mean SSIM of the displayed luma, in [-1, 1]; 1 for identical images.
    pub ssim: f64,
}

/// Why two images cannot be compared.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum MetricsError {
    SizeMismatch {
        reference: (u32, u32),
        test: (u32, u32),
    },
    Empty,
}

impl std::fmt::Display for MetricsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MetricsError::SizeMismatch { reference, test } => write!(
                f,
                "cannot compare a {}x{} image with a {}x{} reference",
                test.0, test.1, reference.0, reference.1
            ),
            MetricsError::Empty => write!(f, "cannot compare images without pixels"),
        }
    }
}

impl std::error::Error for MetricsError {}

/// RMSE, PSNR and SSIM of `test` against `reference`.
pub fn compare_images(reference: &Image, test: &Image) -> Result<ImageError, MetricsError> {
    if (reference.width, reference.height) != (test.width, test.height) {
        return Err(MetricsError::SizeMismatch {
            reference: (reference.width, reference.height),
            test: (test.width, test.height),
        });
    }
    if reference.pixels.is_empty() {
        return Err(MetricsError::Empty);
    }
    let rmse = rmse_linear(reference, test);
    Ok(ImageError {
        rmse,
        psnr_db: psnr_from_rmse(rmse),
        ssim: ssim_plane(
            &display_luma(reference),
            &display_luma(test),
            reference.width as usize,
            reference.height as usize,
        ),
    })
}

/// Root mean square difference over all channels of all pixels, in linear
/// colour, accumulated in f64 so large images do not lose the small terms.
pub fn rmse_linear(reference: &Image, test: &Image) -> f64 {
    let squared_sum: f64 = reference
        .pixels
        .iter()
        .zip(&test.pixels)
        .map(|(a, b)| {
            let difference = *a - *b;
            let (dx, dy, dz) = (
                f64::from(difference.x),
                f64::from(difference.y),
                f64::from(difference.z),
            );
            dx * dx + dy * dy + dz * dz
        })
        .sum();
    let channel_count = 3 * reference.pixels.len().max(1);
    (squared_sum / channel_count as f64).sqrt()
}

/// PSNR for a peak of 1.0: `20 log10(1 / RMSE)` dB; +∞ when RMSE is 0.
pub fn psnr_from_rmse(rmse: f64) -> f64 {
    if rmse <= 0.0 {
        f64::INFINITY
    } else {
        -20.0 * rmse.log10()
    }
}

/// PSNR as a table cell: two decimals, `inf` for identical images.
pub fn format_psnr(psnr_db: f64) -> String {
    if psnr_db.is_infinite() && psnr_db > 0.0 {
        "inf".to_string()
    } else {
        format!("{psnr_db:.2}")
    }
}

/// The luma of `image` as displayed: clamp, sRGB-encode, Rec. 709 weights.
pub fn display_luma(image: &Image) -> Vec<f32> {
    image
        .pixels
        .iter()
        .map(|p| {
            let w = crate::texture::REC709_LUMA_F32;
            w.x * linear_to_srgb(p.x) + w.y * linear_to_srgb(p.y) + w.z * linear_to_srgb(p.z)
        })
        .collect()
}

/// The normalised 1D Gaussian taps, index 0 at offset −radius.
fn gaussian_taps() -> [f64; 2 * SSIM_WINDOW_RADIUS + 1] {
    let mut taps = [0.0; 2 * SSIM_WINDOW_RADIUS + 1];
    for (index, tap) in taps.iter_mut().enumerate() {
        let offset = index as f64 - SSIM_WINDOW_RADIUS as f64;
        *tap = (-offset * offset / (2.0 * SSIM_WINDOW_SIGMA * SSIM_WINDOW_SIGMA)).exp();
    }
    taps
}

/// The Gaussian-weighted local mean of `plane` at every pixel, the window
/// cut to the image and renormalised (see the module doc).
fn local_mean(plane: &[f64], width: usize, height: usize) -> Vec<f64> {
    let taps = gaussian_taps();
    let radius = SSIM_WINDOW_RADIUS as isize;
    // Separable: rows first, then columns, each divided by its in-image weight.
    let blur_1d = |source: &[f64], length: usize, stride: usize, lines: usize, line_stride| {
        let mut result = vec![0.0; source.len()];
        for line in 0..lines {
            for centre in 0..length as isize {
                let (mut weighted, mut weight_sum) = (0.0, 0.0);
                for offset in -radius..=radius {
                    let position = centre + offset;
                    if position < 0 || position >= length as isize {
                        continue;
                    }
                    let tap = taps[(offset + radius) as usize];
                    weighted += tap * source[line * line_stride + position as usize * stride];
                    weight_sum += tap;
                }
                result[line * line_stride + centre as usize * stride] = weighted / weight_sum;
            }
        }
        result
    };
    let along_rows = blur_1d(plane, width, 1, height, width);
    blur_1d(&along_rows, height, width, width, 1)
}

/// Mean SSIM of two luma planes (row-major, `width × height`), Wang et al.
/// 2004 eq. 13 at every pixel with the Gaussian window, then averaged
/// (their eq. 17, MSSIM). Returns 1 for two empty planes.
pub fn ssim_plane(reference: &[f32], test: &[f32], width: usize, height: usize) -> f64 {
    let pixel_count = width * height;
    assert_eq!(reference.len(), pixel_count, "reference plane size");
    assert_eq!(test.len(), pixel_count, "test plane size");
    if pixel_count == 0 {
        return 1.0;
    }
    let x: Vec<f64> = reference.iter().map(|&v| f64::from(v)).collect();
    let y: Vec<f64> = test.iter().map(|&v| f64::from(v)).collect();
    let product =
        |a: &[f64], b: &[f64]| -> Vec<f64> { a.iter().zip(b).map(|(p, q)| p * q).collect() };
    let mean_x = local_mean(&x, width, height);
    let mean_y = local_mean(&y, width, height);
    let mean_xx = local_mean(&product(&x, &x), width, height);
    let mean_yy = local_mean(&product(&y, &y), width, height);
    let mean_xy = local_mean(&product(&x, &y), width, height);
    let mut ssim_sum = 0.0;
    for index in 0..pixel_count {
        let (mu_x, mu_y) = (mean_x[index], mean_y[index]);
        // σ² = E[x²] − μ², clamped: rounding can make a flat window's variance
        // a tiny negative number.
        let variance_x = (mean_xx[index] - mu_x * mu_x).max(0.0);
        let variance_y = (mean_yy[index] - mu_y * mu_y).max(0.0);
        let covariance = mean_xy[index] - mu_x * mu_y;
        ssim_sum += ssim_from_statistics(mu_x, mu_y, variance_x, variance_y, covariance);
    }
    ssim_sum / pixel_count as f64
}

/// Wang et al. 2004 eq. 13: `((2 μx μy + C1)(2 σxy + C2)) /
/// ((μx² + μy² + C1)(σx² + σy² + C2))`.
pub fn ssim_from_statistics(
    mean_x: f64,
    mean_y: f64,
    variance_x: f64,
    variance_y: f64,
    covariance: f64,
) -> f64 {
    ((2.0 * mean_x * mean_y + SSIM_C1) * (2.0 * covariance + SSIM_C2))
        / ((mean_x * mean_x + mean_y * mean_y + SSIM_C1) * (variance_x + variance_y + SSIM_C2))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn image_from(width: u32, height: u32, pixel: impl Fn(u32, u32) -> Vec3) -> Image {
        let mut pixels = Vec::new();
        for y in 0..height {
            for x in 0..width {
                pixels.push(pixel(x, y));
            }
        }
        Image {
            width,
            height,
            pixels,
        }
    }

    /// A deterministic pseudo-random value in [0, 1) per pixel and seed.
    fn hash_unit(x: u32, y: u32, seed: u32) -> f32 {
        let mixed = crate::render::film::mix64(
            (u64::from(x) << 40) ^ (u64::from(y) << 20) ^ u64::from(seed),
        );
        (mixed >> 40) as f32 / (1u64 << 24) as f32
    }

    #[test]
    fn identical_images_have_zero_error_infinite_psnr_and_unit_ssim() {
        let image = image_from(23, 17, |x, y| Vec3::splat(hash_unit(x, y, 1)));
        let error = compare_images(&image, &image).unwrap();
        assert_eq!(error.rmse, 0.0);
        assert_eq!(error.psnr_db, f64::INFINITY);
        assert_eq!(format_psnr(error.psnr_db), "inf");
        assert!((error.ssim - 1.0).abs() < 1e-12, "ssim {}", error.ssim);
    }

    #[test]
    fn rmse_and_psnr_of_a_uniform_offset_are_exact() {
        // Every channel differs by 0.1: RMSE = 0.1, PSNR = 20 log10(10) = 20 dB.
        let reference = image_from(8, 8, |_, _| Vec3::splat(0.5));
        let test = image_from(8, 8, |_, _| Vec3::splat(0.6));
        let error = compare_images(&reference, &test).unwrap();
        assert!((error.rmse - 0.1).abs() < 1e-6, "rmse {}", error.rmse);
        assert!(
            (error.psnr_db - 20.0).abs() < 1e-4,
            "psnr {}",
            error.psnr_db
        );
        assert_eq!(format_psnr(error.psnr_db), "20.00");
    }

    #[test]
    fn rmse_counts_each_channel() {
        // One pixel of four differs by 1 in one channel of three: MSE = 1/12.
        let reference = image_from(2, 2, |_, _| Vec3::ZERO);
        let test = image_from(2, 2, |x, y| {
            if (x, y) == (1, 0) {
                Vec3::new(0.0, 1.0, 0.0)
            } else {
                Vec3::ZERO
            }
        });
        let rmse = rmse_linear(&reference, &test);
        assert!((rmse - (1.0f64 / 12.0).sqrt()).abs() < 1e-12, "rmse {rmse}");
    }

    #[test]
    fn ssim_of_two_flat_planes_is_the_luminance_term_alone() {
        // Hand computation: both planes flat, so σx = σy = σxy = 0 and the
        // contrast-structure term is C2 / C2 = 1; the luminance term is
        // (2·0.5·0.25 + 1e-4) / (0.25 + 0.0625 + 1e-4) = 0.25010 / 0.31260
        // = 0.8000639795265515 (Python, f64).
        let reference = vec![0.5f32; 6 * 4];
        let test = vec![0.25f32; 6 * 4];
        let ssim = ssim_plane(&reference, &test, 6, 4);
        assert!(
            (ssim - 0.800_063_979_526_551_5).abs() < 1e-12,
            "ssim {ssim}"
        );
    }

    #[test]
    fn ssim_of_a_swapped_two_pixel_pair_matches_the_hand_computation() {
        // x = [0, 1], y = [1, 0], 2×1 pixels. Each pixel's window is cut to
        // the two pixels with weights 1 and g = exp(−1 / (2·1.5²)) =
        // 0.8007374029168081, renormalised: w0 = 1/(1+g), w1 = g/(1+g).
        // At pixel 0: μx = w1, μy = w0, σx² = σy² = w0 w1, σxy = −w0 w1, and
        // eq. 13 gives −0.9722614709511843 (Python, f64); pixel 1 is the
        // mirror image, so the mean is the same.
        let ssim = ssim_plane(&[0.0, 1.0], &[1.0, 0.0], 2, 1);
        assert!(
            (ssim - -0.972_261_470_951_184_3).abs() < 1e-12,
            "ssim {ssim}"
        );
    }

    #[test]
    fn more_noise_means_lower_psnr_and_lower_ssim() {
        let reference = image_from(40, 32, |x, y| {
            // A smooth gradient with an edge, so SSIM has structure to see.
            let base = x as f32 / 40.0 * 0.6 + if y > 16 { 0.3 } else { 0.0 };
            Vec3::new(base, base * 0.8, base * 0.5)
        });
        let noisy = |amplitude: f32| {
            image_from(40, 32, |x, y| {
                reference.pixel(x, y) + Vec3::splat(amplitude * (hash_unit(x, y, 7) - 0.5))
            })
        };
        let errors: Vec<ImageError> = [0.02, 0.08, 0.3]
            .iter()
            .map(|&amplitude| compare_images(&reference, &noisy(amplitude)).unwrap())
            .collect();
        for pair in errors.windows(2) {
            assert!(pair[0].psnr_db > pair[1].psnr_db, "{errors:?}");
            assert!(pair[0].ssim > pair[1].ssim, "{errors:?}");
            assert!(pair[0].rmse < pair[1].rmse, "{errors:?}");
        }
        assert!(errors[0].ssim < 1.0 && errors[2].ssim > -1.0);
    }

    #[test]
    fn ssim_is_symmetric_and_bounded() {
        let a = image_from(15, 12, |x, y| Vec3::splat(hash_unit(x, y, 3)));
        let b = image_from(15, 12, |x, y| Vec3::splat(hash_unit(x, y, 4)));
        let ab = compare_images(&a, &b).unwrap().ssim;
        let ba = compare_images(&b, &a).unwrap().ssim;
        assert!((ab - ba).abs() < 1e-12);
        assert!((-1.0..1.0).contains(&ab), "ssim {ab}");
    }

    #[test]
    fn mismatched_sizes_are_an_error() {
        let a = image_from(4, 4, |_, _| Vec3::ZERO);
        let b = image_from(4, 5, |_, _| Vec3::ZERO);
        let error = compare_images(&a, &b).unwrap_err();
        assert!(error.to_string().contains("4x5"), "{error}");
    }
}
