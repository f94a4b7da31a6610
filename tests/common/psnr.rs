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

/// PSNR (dB) of `image` as its 8-bit sRGB bytes against `reference`'s exact
/// displayed values (×255, not rounded): the error a viewer of the PNG sees
/// against the converged image, rounding included, with no rounding of the
/// reference's own added.
pub fn psnr_srgb8_against_exact(image: &Image, reference: &Image) -> f64 {
    assert_eq!(image.pixels.len(), reference.pixels.len());
    let bytes = image.to_srgb8();
    let exact = reference
        .pixels
        .iter()
        .flat_map(|p| [p.x, p.y, p.z])
        .map(|linear| texl::render::film::linear_to_srgb(linear) as f64 * 255.0);
    let mean_squared_error = bytes
        .iter()
        .zip(exact)
        .map(|(&byte, exact)| (byte as f64 - exact).powi(2))
        .sum::<f64>()
        / bytes.len() as f64;
    10.0 * (255.0f64 * 255.0 / mean_squared_error.max(1e-12)).log10()
}
