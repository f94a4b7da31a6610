//! Filtering the texture lowers the error at low sample counts, measured on
//! two examples against a many-sample reference (the true pixel average):
//!
//! * band-limited turbulence (Watt §8.7.2):
//!   `examples/horizon.toml` (`turbulence(p)`, octaves from the footprint)
//!   and `examples/horizon_unfiltered.toml` (`turbulence(p, 8)`), marble on
//!   a plane receding to the horizon, at 1 and 4 spp, against the
//!   unfiltered marble at [`REFERENCE_SPP`];
//! * mip-mapping (Watt §8.8, Fig. 8.3): `examples/checkerboard_mip.toml`
//!   (trilinear, level from Williams' D) and `checkerboard_point.toml`, at
//!   1 spp, against the point-sampled board at [`REFERENCE_SPP`].
//!
//! The error is the RMS difference of the 8-bit sRGB images (as displayed),
//! in units of the full range, over the whole image and over the ground in
//! three bands of rows by distance (distant, middle, near). Run with
//! `--nocapture` to see the numbers:
//! `cargo test --profile ci --test band_limit -- --nocapture`.
//!
//! The study `benches/band_limit_study.rs` (`cargo bench --bench
//! band_limit_study`) measures other band-limiting rules the same way, to
//! choose the one `noise::fractal` uses: see its documentation.

mod common;

use common::band_limit::{
    Axes, Bands, Fractal, HEIGHT, REFERENCE_SPP, StudyCompiler, WIDTH, render, rms_error, unchanged,
};
use std::ops::Range;
use texl::noise::BandLimitRule;
use texl::render::texturing::texl::VmTextureFactory;

/// The low-spp renders of the band-limiting tests are repeated with these
/// seeds and their errors averaged: one image's band error varies by a few
/// per cent from seed to seed, as much as the differences asserted.
const SEEDS: [u64; 4] = [1, 2, 3, 4];

/// Errors against a reference, each the mean over the seeds rendered.
#[derive(Clone, Copy, Debug)]
struct Errors {
    whole: f64,
    distant: f64,
    middle: f64,
    near: f64,
}

impl Errors {
    fn of(images: &[Vec<u8>], reference: &[u8], bands: &Bands) -> Errors {
        let mean = |rows: &Range<u32>| {
            images
                .iter()
                .map(|image| rms_error(image, reference, rows.clone()))
                .sum::<f64>()
                / images.len() as f64
        };
        Errors {
            whole: mean(&bands.whole),
            distant: mean(&bands.distant),
            middle: mean(&bands.middle),
            near: mean(&bands.near),
        }
    }

    fn print(&self, name: &str) {
        println!(
            "  {name:28} whole {:.4}  distant {:.4}  middle {:.4}  near {:.4}",
            self.whole, self.distant, self.middle, self.near
        );
    }
}

/// Renders `filtered` and `unfiltered` at `spp` (with every seed in
/// `seeds`) and `unfiltered` at the reference rate; returns the errors of
/// (filtered, unfiltered).
fn errors_against_reference(
    label: &str,
    (filtered, unfiltered): (&str, &str),
    spp: u32,
    seeds: &[Option<u64>],
    edit: &dyn Fn(String) -> String,
) -> (Errors, Errors) {
    let reference = render(
        unfiltered,
        REFERENCE_SPP,
        None,
        &VmTextureFactory::default(),
        edit,
    );
    let bands = Bands::of(&reference);
    let measure = |name: &str| {
        let images: Vec<Vec<u8>> = seeds
            .iter()
            .map(|&seed| render(name, spp, seed, &VmTextureFactory::default(), edit))
            .collect();
        Errors::of(&images, &reference, &bands)
    };
    let (filtered_errors, unfiltered_errors) = (measure(filtered), measure(unfiltered));
    println!(
        "{label}, {WIDTH}x{HEIGHT}, RMSE at {spp} spp (mean of {} seeds) vs \
         {REFERENCE_SPP}-spp {unfiltered} (ground rows {}..{}, by thirds):",
        seeds.len(),
        bands.distant.start,
        HEIGHT
    );
    filtered_errors.print(filtered);
    unfiltered_errors.print(unfiltered);
    (filtered_errors, unfiltered_errors)
}

const MARBLES: (&str, &str) = ("horizon.toml", "horizon_unfiltered.toml");

fn seeds() -> Vec<Option<u64>> {
    SEEDS.iter().copied().map(Some).collect()
}

#[test]
fn band_limited_turbulence_lowers_the_error_at_one_spp() {
    let (band_limited, unfiltered) =
        errors_against_reference("turbulence marble", MARBLES, 1, &seeds(), &unchanged);
    // Measured (96x64, 4 seeds): whole 0.0314 vs 0.0420, distant 0.0458
    // vs 0.0800, middle 0.0513 vs 0.0530, near 0.0290 vs 0.0295. The
    // previous rule (octave k dropped once 1/2^(k+1) < w, w the longer
    // pixel axis) had the middle third at 0.0686 vs 0.0524 and the near
    // one at 0.0365 vs 0.0290 (benches/band_limit_study.rs). Band-limiting must
    // win far away and over the image and lose nowhere; the bars are a
    // little above the measured ratios (0.57, 0.97, 0.98, 0.75), for libm
    // differences.
    assert!(
        band_limited.distant < 0.65 * unfiltered.distant,
        "{band_limited:?} vs {unfiltered:?}"
    );
    assert!(
        band_limited.middle < 1.0 * unfiltered.middle,
        "{band_limited:?} vs {unfiltered:?}"
    );
    assert!(
        band_limited.near < 1.0 * unfiltered.near,
        "{band_limited:?} vs {unfiltered:?}"
    );
    assert!(
        band_limited.whole < 0.8 * unfiltered.whole,
        "{band_limited:?} vs {unfiltered:?}"
    );

    // The hard case: Perlin's sin(x + turbulence) marble, where the mean
    // of the dropped octaves is not the mean of the sine.
    let sine = |text: String| text.replace("name = \"marble_", "name = \"sine_marble_");
    let (sine_band_limited, sine_unfiltered) =
        errors_against_reference("sine marble", MARBLES, 1, &seeds(), &sine);
    // Measured: whole 0.0410 vs 0.0414, distant 0.0947 vs 0.0953, middle
    // 0.0254 vs 0.0271, near 0.0120 vs 0.0123 — no gain far away, where
    // the sine's bias is as large as the sparkle removed, but no loss
    // either (the previous rule lost 17 % in the near two thirds).
    for (band, plain) in [
        (sine_band_limited.whole, sine_unfiltered.whole),
        (sine_band_limited.distant, sine_unfiltered.distant),
        (sine_band_limited.middle, sine_unfiltered.middle),
        (sine_band_limited.near, sine_unfiltered.near),
    ] {
        assert!(
            band < 1.03 * plain,
            "{sine_band_limited:?} vs {sine_unfiltered:?}"
        );
    }
}

#[test]
fn band_limited_turbulence_costs_nothing_at_four_spp() {
    // The footprint shrinks with 1/sqrt(spp) (the sample spacing), so at
    // 4 spp one more octave is kept. There is less to win (each pixel
    // already averages 4 samples), but band-limiting must not lose.
    let (band_limited, unfiltered) =
        errors_against_reference("turbulence marble", MARBLES, 4, &seeds(), &unchanged);
    // Measured (4 seeds): whole 0.0149 vs 0.0162, distant 0.0300 vs
    // 0.0337, middle 0.0174 vs 0.0172, near 0.0087 vs 0.0086 (the
    // previous rule: middle 0.0364 vs 0.0170). Middle and near are equal
    // within the seeds' noise (about 2 %), which the 5 % bar allows.
    assert!(
        band_limited.distant < 0.95 * unfiltered.distant,
        "{band_limited:?} vs {unfiltered:?}"
    );
    for (band, plain) in [
        (band_limited.middle, unfiltered.middle),
        (band_limited.near, unfiltered.near),
        (band_limited.whole, unfiltered.whole),
    ] {
        assert!(band < 1.05 * plain, "{band_limited:?} vs {unfiltered:?}");
    }
}

#[test]
fn mip_mapping_lowers_the_error_at_one_spp() {
    let (mip, point) = errors_against_reference(
        "receding checkerboard",
        ("checkerboard_mip.toml", "checkerboard_point.toml"),
        1,
        &[None],
        &unchanged,
    );
    // Measured (96x64): whole 0.0633 vs 0.1379, distant 0.0414 vs 0.2353.
    assert!(mip.whole < 0.7 * point.whole, "{mip:?} vs {point:?}");
    assert!(mip.distant < point.distant, "{mip:?} vs {point:?}");
    // What supersampling the point-sampled board buys instead (its time is
    // `benches/mip.rs`): the error falls as 1/sqrt(spp) only.
    let point_at = |spp| {
        render(
            "checkerboard_point.toml",
            spp,
            None,
            &VmTextureFactory::default(),
            &unchanged,
        )
    };
    let reference = point_at(REFERENCE_SPP);
    for spp in [4, 16] {
        println!(
            "  checkerboard_point.toml at {spp:2} spp whole {:.4}",
            rms_error(&point_at(spp), &reference, 0..HEIGHT)
        );
    }
}

#[test]
fn study_marble_is_the_shipped_marble() {
    let study = |filter| StudyCompiler {
        fractal: Fractal::Turbulence,
        filter,
    };
    let shipped = Some((Axes::Mean, BandLimitRule::DEFAULT));
    for ((vm_scene, filter), seed) in [("horizon.toml", shipped), ("horizon_unfiltered.toml", None)]
        .into_iter()
        .zip([Some(1), Some(2)])
    {
        let vm = render(vm_scene, 1, seed, &VmTextureFactory::default(), &unchanged);
        let native = render(vm_scene, 1, seed, &study(filter), &unchanged);
        assert!(
            vm == native,
            "{vm_scene}: the study's marble is not the VM's"
        );
    }
}
