//! PSNR of images as the user sees them: 8-bit sRGB, peak 255. (The
//! library's `render::studies::metrics::psnr_from_rmse` is the linear-colour one.)

use texl::render::Image;

/// PSNR (dB) of two equally long lists of 8-bit values: ∞ when they are
/// equal.
pub fn psnr_srgb8_bytes(a: &[u8], b: &[u8]) -> f64 {
    assert_eq!(a.len(), b.len());
    let mean_squared_error = a
        .iter()
        .zip(b)
        .map(|(&x, &y)| (x as f64 - y as f64).powi(2))
        .sum::<f64>()
        / a.len() as f64;
    if mean_squared_error == 0.0 {
        f64::INFINITY
    } else {
        10.0 * (255.0f64 * 255.0 / mean_squared_error).log10()
    }
}

/// PSNR (dB) of two images after encoding both to 8-bit sRGB.
pub fn psnr_srgb8(a: &Image, b: &Image) -> f64 {
    psnr_srgb8_bytes(&a.to_srgb8(), &b.to_srgb8())
}
