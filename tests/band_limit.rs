//! Filtering the texture lowers the error at low sample counts, measured on
//! two examples against a many-sample reference (the true pixel average):
//!
//! * band-limited turbulence (Watt §8.7.2, issue #6 item 7):
//!   `examples/horizon.toml` (`turbulence(p)`, octaves from the footprint)
//!   and `examples/horizon_unfiltered.toml` (`turbulence(p, 8)`), marble on
//!   a plane receding to the horizon, at 1 spp, against the unfiltered
//!   marble at [`REFERENCE_SPP`];
//! * mip-mapping (Watt §8.8, Fig. 8.3): `examples/checkerboard_mip.toml`
//!   (trilinear, level from Williams' D) and `checkerboard_point.toml`, at
//!   1 spp, against the point-sampled board at [`REFERENCE_SPP`].
//!
//! The error is the RMS difference of the 8-bit sRGB images (as displayed),
//! in units of the full range. Run with `--nocapture` to see the numbers:
//! `cargo test --profile ci --test band_limit -- --nocapture`.

use std::path::{Path, PathBuf};
use texl::render::{
    Image, RenderOptions, parse_scene, render_scene, texl_texture::VmTextureCompiler,
};

const WIDTH: u32 = 96;
const HEIGHT: u32 = 64;
/// Samples per pixel of the reference: its own noise is about 1/16 of a
/// 1-spp image's, small beside the differences measured.
const REFERENCE_SPP: u32 = 256;

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

/// Renders an example scene, its text first passed through `edit` (to
/// swap one texture of a file for another).
fn render(name: &str, spp: u32, edit: &dyn Fn(String) -> String) -> Image {
    let path = example(name);
    let text = edit(std::fs::read_to_string(&path).unwrap());
    let scene =
        parse_scene(&text, &path, &VmTextureCompiler).unwrap_or_else(|error| panic!("{error}"));
    let output = render_scene(
        &scene,
        &RenderOptions {
            width: Some(WIDTH),
            height: Some(HEIGHT),
            samples_per_pixel: Some(spp),
            ..RenderOptions::default()
        },
    )
    .unwrap();
    assert_eq!(output.stats.nan_samples + output.stats.infinite_samples, 0);
    output.image
}

/// RMS difference of rows `rows` of two images as displayed (8-bit sRGB),
/// in [0, 1].
fn rms_error(a: &[u8], b: &[u8], rows: std::ops::Range<u32>) -> f64 {
    let row_bytes = WIDTH as usize * 3;
    let range = rows.start as usize * row_bytes..rows.end as usize * row_bytes;
    let squared: f64 = a[range.clone()]
        .iter()
        .zip(&b[range.clone()])
        .map(|(&x, &y)| ((x as f64 - y as f64) / 255.0).powi(2))
        .sum();
    (squared / range.len().max(1) as f64).sqrt()
}

/// The first row that is not all sky (the same bytes as the top row).
fn horizon_row(image: &[u8]) -> u32 {
    let row_bytes = WIDTH as usize * 3;
    (1..HEIGHT)
        .find(|&row| {
            let start = row as usize * row_bytes;
            image[start..start + row_bytes] != image[..row_bytes]
        })
        .unwrap_or(0)
}

/// 1-spp errors against the reference: the whole image, the distant
/// third of the ground (from the horizon down), and the rest of it.
#[derive(Debug)]
struct Errors {
    whole: f64,
    distant: f64,
    near: f64,
}

/// Renders `filtered` and `unfiltered` at 1 spp and `unfiltered` at the
/// reference rate; returns the errors of (filtered, unfiltered).
fn errors_at_one_spp(
    label: &str,
    filtered: &str,
    unfiltered: &str,
    edit: &dyn Fn(String) -> String,
) -> (Errors, Errors) {
    let reference = render(unfiltered, REFERENCE_SPP, edit).to_srgb8();
    let horizon = horizon_row(&reference);
    let distant_end = horizon + (HEIGHT - horizon) / 3;
    let measure = |name: &str| {
        let image = render(name, 1, edit).to_srgb8();
        Errors {
            whole: rms_error(&image, &reference, 0..HEIGHT),
            distant: rms_error(&image, &reference, horizon..distant_end),
            near: rms_error(&image, &reference, distant_end..HEIGHT),
        }
    };
    let (filtered_errors, unfiltered_errors) = (measure(filtered), measure(unfiltered));
    println!(
        "{label}, {WIDTH}x{HEIGHT}, RMSE at 1 spp vs {REFERENCE_SPP}-spp {unfiltered} \
         (ground from row {horizon}, distant third to row {distant_end}):"
    );
    for (name, errors) in [
        (filtered, &filtered_errors),
        (unfiltered, &unfiltered_errors),
    ] {
        println!(
            "  {name:28} whole {:.4}  distant {:.4}  near {:.4}",
            errors.whole, errors.distant, errors.near
        );
    }
    (filtered_errors, unfiltered_errors)
}

#[test]
fn band_limited_turbulence_lowers_the_error_at_one_spp() {
    let unchanged = |text: String| text;
    let (band_limited, unfiltered) = errors_at_one_spp(
        "turbulence marble",
        "horizon.toml",
        "horizon_unfiltered.toml",
        &unchanged,
    );
    // Measured (96x64): whole 0.0377 vs 0.0431, distant 0.0459 vs 0.0852,
    // near 0.0531 vs 0.0405 — band-limiting wins towards the horizon and
    // over the image, but over-smooths the middle distance, where it
    // drops octaves a pixel only half averages (benches/README.md). The
    // bars leave room for libm differences.
    assert!(
        band_limited.distant < 0.7 * unfiltered.distant,
        "{band_limited:?} vs {unfiltered:?}"
    );
    assert!(
        band_limited.whole < 0.95 * unfiltered.whole,
        "{band_limited:?} vs {unfiltered:?}"
    );

    // The hard case, for the record: Perlin's sin(x + turbulence) marble,
    // where the mean of the dropped octaves is not the mean of the sine.
    let sine = |text: String| text.replace("name = \"marble_", "name = \"sine_marble_");
    let (sine_band_limited, sine_unfiltered) = errors_at_one_spp(
        "sine marble",
        "horizon.toml",
        "horizon_unfiltered.toml",
        &sine,
    );
    // Measured: whole 0.0417 vs 0.0408, distant 0.0940 vs 0.0935 — no
    // gain, and no great loss, which is all this asserts.
    assert!(
        sine_band_limited.whole < 1.2 * sine_unfiltered.whole,
        "{sine_band_limited:?} vs {sine_unfiltered:?}"
    );
}

#[test]
fn mip_mapping_lowers_the_error_at_one_spp() {
    let unchanged = |text: String| text;
    let (mip, point) = errors_at_one_spp(
        "receding checkerboard",
        "checkerboard_mip.toml",
        "checkerboard_point.toml",
        &unchanged,
    );
    // Measured (96x64): whole 0.0633 vs 0.1379, distant 0.0414 vs 0.2353.
    assert!(mip.whole < 0.7 * point.whole, "{mip:?} vs {point:?}");
    assert!(mip.distant < point.distant, "{mip:?} vs {point:?}");
    // What supersampling the point-sampled board buys instead (its time is
    // `benches/mip.rs`): the error falls as 1/sqrt(spp) only.
    let reference = render("checkerboard_point.toml", REFERENCE_SPP, &unchanged).to_srgb8();
    for spp in [4, 16] {
        let image = render("checkerboard_point.toml", spp, &unchanged).to_srgb8();
        println!(
            "  checkerboard_point.toml at {spp:2} spp whole {:.4}",
            rms_error(&image, &reference, 0..HEIGHT)
        );
    }
}
