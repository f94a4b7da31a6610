//! Filtering the texture lowers the error at low sample counts, measured on
//! two examples against a many-sample reference (the true pixel average):
//!
//! * band-limited turbulence (Watt §8.7.2, issue #6 item 7):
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
//! `band_limit_rule_study` (ignored; `-- --ignored --nocapture`) measures
//! other band-limiting rules the same way, to choose the one
//! `noise::fractal` uses: see its documentation.

use glam::{Vec3, Vec3A};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use texl::noise::{
    BandLimitRule, FractalParams, fbm3, fbm3_bandlimited_with_rule, spline_catmull_rom,
    turbulence3, turbulence3_bandlimited_with_rule,
};
use texl::render::{
    OutputDesc, OutputKind, ParameterValue, RenderOptions, ShadingBatch, SurfaceTexture,
    TextureFactory, TextureOutputs, TextureRequest, parse_scene, render_scene,
    texturing::texl::VmTextureFactory,
};

const WIDTH: u32 = 96;
const HEIGHT: u32 = 64;
/// Samples per pixel of the reference: its own noise is about 1/16 of a
/// 1-spp image's, small beside the differences measured.
const REFERENCE_SPP: u32 = 256;
/// The low-spp renders of the band-limiting tests are repeated with these
/// seeds and their errors averaged: one image's band error varies by a few
/// per cent from seed to seed, as much as the differences asserted.
const SEEDS: [u64; 4] = [1, 2, 3, 4];

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

/// `text` with `from` replaced by `to`; `from` must occur.
fn replace_exact(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "{from:?} not in the scene");
    text.replace(from, to)
}

/// Renders an example scene as 8-bit sRGB: its text first passed through
/// `edit`, then given `seed` (the scene's own when `None`), its textures
/// compiled by `compiler`.
fn render(
    name: &str,
    spp: u32,
    seed: Option<u64>,
    compiler: &dyn TextureFactory,
    edit: &dyn Fn(String) -> String,
) -> Vec<u8> {
    let path = example(name);
    let mut text = edit(std::fs::read_to_string(&path).unwrap());
    if let Some(seed) = seed {
        text = replace_exact(&text, "[render]\n", &format!("[render]\nseed = {seed}\n"));
    }
    let scene = parse_scene(&text, &path, compiler).unwrap_or_else(|error| panic!("{error}"));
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
    output.image.to_srgb8()
}

fn unchanged(text: String) -> String {
    text
}

/// RMS difference of rows `rows` of two images as displayed (8-bit sRGB),
/// in [0, 1].
fn rms_error(a: &[u8], b: &[u8], rows: Range<u32>) -> f64 {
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

/// The rows an error is measured over: the whole image, and the ground
/// (from the horizon down) in thirds by row, the distant one first. On the
/// receding plane the distant third is where a pixel covers many octaves,
/// the middle one where it covers about the last one or two.
#[derive(Clone, Debug)]
struct Bands {
    whole: Range<u32>,
    distant: Range<u32>,
    middle: Range<u32>,
    near: Range<u32>,
}

impl Bands {
    fn of(reference: &[u8]) -> Bands {
        let horizon = horizon_row(reference);
        let third = (HEIGHT - horizon) / 3;
        Bands {
            whole: 0..HEIGHT,
            distant: horizon..horizon + third,
            middle: horizon + third..horizon + 2 * third,
            near: horizon + 2 * third..HEIGHT,
        }
    }
}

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
    // one at 0.0365 vs 0.0290 (band_limit_rule_study). Band-limiting must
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

// The band-limiting rule study.

/// How the study turns a sample's two differentials (to the neighbouring
/// samples in x and y) into the one footprint a band-limited sum takes.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Axes {
    /// The longer (pbrt's choice).
    Major,
    /// The mean of the two (what the renderer passes).
    Mean,
    Geometric,
    /// The shorter.
    Minor,
}

impl Axes {
    const ALL: [Axes; 4] = [Axes::Major, Axes::Mean, Axes::Geometric, Axes::Minor];

    fn footprint(self, dpdx: Vec3, dpdy: Vec3) -> f32 {
        // Lengths as the renderer takes them (Vec3A), so that `Mean` is
        // bit for bit `render::shading::footprint_of_differentials`.
        let (x, y) = (Vec3A::from(dpdx).length(), Vec3A::from(dpdy).length());
        match self {
            Axes::Major => x.max(y),
            Axes::Mean => 0.5 * (x + y),
            Axes::Geometric => (x * y).sqrt(),
            Axes::Minor => x.min(y),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Fractal {
    Turbulence,
    Fbm,
}

/// The marble of `examples/horizon.texl` computed natively, so that the
/// band-limiting rule and the footprint's axes can be varied:
/// `horizon_marble_colour(veins * turbulence(P * scale) - 1)` (or
/// `veins * fbm(...)`), band-limited by `filter`, or unfiltered (8 octaves)
/// when it is `None`. With the turbulence, [`Axes::Mean`] and
/// [`BandLimitRule::DEFAULT`] it renders the same bytes as the VM's
/// `marble_band_limited`, and unfiltered the same as `marble_unfiltered`
/// (`study_marble_is_the_shipped_marble`), so the study measures the
/// shipped code.
struct StudyMarble {
    outputs: Vec<OutputDesc>,
    fractal: Fractal,
    filter: Option<(Axes, BandLimitRule)>,
    scale: f32,
}

/// `horizon_marble_colour`'s knots (examples/horizon.texl).
const MARBLE_KNOTS: [[f32; 3]; 6] = [
    [0.93, 0.91, 0.87],
    [0.93, 0.91, 0.87],
    [0.80, 0.74, 0.68],
    [0.50, 0.42, 0.38],
    [0.14, 0.10, 0.09],
    [0.14, 0.10, 0.09],
];
const VEINS: f32 = 2.6;

fn marble_colour(t: f32) -> Vec3 {
    let t = (0.5 + 0.5 * t).clamp(0.0, 1.0);
    let channel = |c: usize| spline_catmull_rom(t, &MARBLE_KNOTS.map(|knot| knot[c]));
    Vec3::new(channel(0), channel(1), channel(2))
}

impl SurfaceTexture for StudyMarble {
    fn outputs(&self) -> &[OutputDesc] {
        &self.outputs
    }

    fn evaluate(&self, batch: &ShadingBatch, out: &mut TextureOutputs) {
        let params = FractalParams::default();
        for (lane, colour) in out.color_mut(0).iter_mut().enumerate() {
            let p = (batch.p_object[lane] * self.scale).to_array();
            let sum = match (self.fractal, self.filter) {
                (Fractal::Turbulence, None) => turbulence3(p, &params),
                (Fractal::Fbm, None) => fbm3(p, &params),
                (fractal, Some((axes, rule))) => {
                    let footprint = axes
                        .footprint(batch.dpdx_object[lane], batch.dpdy_object[lane])
                        * self.scale;
                    match fractal {
                        Fractal::Turbulence => {
                            turbulence3_bandlimited_with_rule(p, footprint, &params, &rule)
                        }
                        Fractal::Fbm => fbm3_bandlimited_with_rule(p, footprint, &params, &rule),
                    }
                }
            };
            *colour = marble_colour(match self.fractal {
                Fractal::Turbulence => VEINS * sum - 1.0,
                Fractal::Fbm => VEINS * sum,
            });
        }
    }
}

/// Compiles every texture of a scene as a [`StudyMarble`] (reading only
/// its `scale` parameter).
struct StudyCompiler {
    fractal: Fractal,
    filter: Option<(Axes, BandLimitRule)>,
}

impl TextureFactory for StudyCompiler {
    fn compile(&self, request: &TextureRequest) -> Result<Arc<dyn SurfaceTexture>, String> {
        let scale = match request.parameters.get("scale") {
            None => 2.0,
            Some(ParameterValue::Float(scale)) => *scale,
            Some(other) => return Err(format!("scale = {other:?}")),
        };
        Ok(Arc::new(StudyMarble {
            outputs: vec![OutputDesc::new("color", OutputKind::Color)],
            fractal: self.fractal,
            filter: self.filter,
            scale,
        }))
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

/// The same plane seen from straight above at `scale`: a footprint with
/// equal axes, the same over the image, so that the scale alone sets where
/// the footprint falls between two octaves.
fn facing_plane(scale: f32) -> impl Fn(String) -> String {
    move |text| {
        let text = replace_exact(
            &text,
            "look_from = [0, 0.6, 0]\nlook_at = [0, 0.35, -10]",
            "look_from = [0, 4, 0]\nlook_at = [0, 0, 0]\nup = [0, 0, -1]",
        );
        replace_exact(
            &text,
            "texture = { file = \"horizon.texl\", name = \"marble_band_limited\" }",
            &format!(
                "texture = {{ file = \"horizon.texl\", name = \"marble_band_limited\", \
                 parameters = {{ scale = {scale} }} }}"
            ),
        )
    }
}

/// Mean and standard error of the mean.
fn mean_and_error(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let variance = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (variance / n).sqrt())
}

/// The study behind `noise::fractal`'s band-limiting rule. For turbulence
/// and fBm marbles, at 1 and 4 spp, it renders
///
/// * the receding plane of `examples/horizon.toml`, whose footprints are
///   thin (up to ~20:1) towards the horizon, per distance band, and
/// * the plane seen from straight above (equal axes) at 12 texture scales a
///   quarter octave apart, so that every position of the footprint
///   between two octaves is visited,
///
/// with the unfiltered sum and with each rule: the footprint's axes
/// ([`Axes`]) × the cutoff `K` × the fade width `F` (see
/// [`BandLimitRule`]), plus the previous rule (major axis, `1/2^(k+1) < w`
/// with the fade `smoothstep(0.3, 0.7)`, i.e. `K = 2^−1.3`, `F = 0.4`).
/// Each error is the mean over 6 seeds (± its standard error); "worst" is
/// the largest ratio to the unfiltered error over the ground bands, or over
/// the scales. The rule to ship has "worst" ≤ 1 everywhere and the lowest
/// distant error. Run:
///
/// ```sh
/// cargo test --profile ci --test band_limit band_limit_rule_study -- --ignored --nocapture
/// ```
#[test]
#[ignore = "a study: about four minutes; run with --ignored --nocapture"]
fn band_limit_rule_study() {
    let seeds: Vec<u64> = (1..=6).collect();
    let previous = BandLimitRule {
        cutoff: 0.5 * 2f64.powf(-0.3),
        fade_octaves: 0.4,
    };
    let cutoffs = [-1.0, -0.5, -0.25, 0.0, 0.25, 0.5].map(|octaves: f64| 2f64.powf(octaves));
    let fades = [0.4, 1.0];
    let scales: Vec<f32> = (0..12).map(|j| 2f32.powf(1.0 + j as f32 / 4.0)).collect();
    for fractal in [Fractal::Turbulence, Fractal::Fbm] {
        let compiler = |filter| StudyCompiler { fractal, filter };
        for spp in [1, 4] {
            // The receding plane, by distance band.
            let reference = render(
                "horizon.toml",
                REFERENCE_SPP,
                None,
                &compiler(None),
                &unchanged,
            );
            let bands = Bands::of(&reference);
            let receding = |filter| -> [(f64, f64); 4] {
                let images: Vec<Vec<u8>> = seeds
                    .iter()
                    .map(|&seed| {
                        render(
                            "horizon.toml",
                            spp,
                            Some(seed),
                            &compiler(filter),
                            &unchanged,
                        )
                    })
                    .collect();
                [&bands.distant, &bands.middle, &bands.near, &bands.whole].map(|rows| {
                    let errors: Vec<f64> = images
                        .iter()
                        .map(|image| rms_error(image, &reference, rows.clone()))
                        .collect();
                    mean_and_error(&errors)
                })
            };
            println!(
                "\n{fractal:?} marble, receding plane, {spp} spp, {WIDTH}x{HEIGHT}, \
                 RMSE vs {REFERENCE_SPP} spp unfiltered, mean ± s.e. of {} seeds:",
                seeds.len()
            );
            println!(
                "  {:34} {:>15} {:>15} {:>15} {:>15} {:>6}",
                "rule", "distant", "middle", "near", "whole", "worst"
            );
            let unfiltered = receding(None);
            let row = |label: &str, errors: [(f64, f64); 4]| {
                let worst = (0..3)
                    .map(|band| errors[band].0 / unfiltered[band].0)
                    .fold(0.0, f64::max);
                let cells: Vec<String> = errors
                    .iter()
                    .map(|(mean, error)| format!("{mean:.4} ± {error:.4}"))
                    .collect();
                println!(
                    "  {label:34} {:>15} {:>15} {:>15} {:>15} {worst:6.3}",
                    cells[0], cells[1], cells[2], cells[3]
                );
            };
            row("unfiltered", unfiltered);
            row(
                "previous (major, K 0.41, F 0.4)",
                receding(Some((Axes::Major, previous))),
            );
            for axes in Axes::ALL {
                for fade_octaves in fades {
                    for cutoff in cutoffs {
                        let rule = BandLimitRule {
                            cutoff,
                            fade_octaves,
                        };
                        row(
                            &format!("{axes:?}, K {cutoff:.2}, F {fade_octaves}"),
                            receding(Some((axes, rule))),
                        );
                    }
                }
            }

            // The facing plane, by scale (every axis choice is the same).
            let references: Vec<Vec<u8>> = scales
                .iter()
                .map(|&scale| {
                    render(
                        "horizon.toml",
                        REFERENCE_SPP,
                        None,
                        &compiler(None),
                        &facing_plane(scale),
                    )
                })
                .collect();
            let facing = |filter| -> Vec<f64> {
                scales
                    .iter()
                    .zip(&references)
                    .map(|(&scale, reference)| {
                        let errors: Vec<f64> = seeds
                            .iter()
                            .map(|&seed| {
                                let image = render(
                                    "horizon.toml",
                                    spp,
                                    Some(seed),
                                    &compiler(filter),
                                    &facing_plane(scale),
                                );
                                rms_error(&image, reference, 0..HEIGHT)
                            })
                            .collect();
                        mean_and_error(&errors).0
                    })
                    .collect()
            };
            println!(
                "\n{fractal:?} marble, facing plane, {spp} spp, RMSE per texture scale {:.2}..{:.2} \
                 (a quarter octave apart):",
                scales[0],
                scales[scales.len() - 1]
            );
            let unfiltered = facing(None);
            let row = |label: &str, errors: &[f64]| {
                let worst = errors
                    .iter()
                    .zip(&unfiltered)
                    .map(|(e, u)| e / u)
                    .fold(0.0, f64::max);
                let mean = errors.iter().sum::<f64>() / errors.len() as f64;
                let cells: Vec<String> = errors.iter().map(|e| format!("{e:.3}")).collect();
                println!(
                    "  {label:34} mean {mean:.4} worst {worst:.3} | {}",
                    cells.join(" ")
                );
            };
            row("unfiltered", &unfiltered);
            row(
                "previous (major, K 0.41, F 0.4)",
                &facing(Some((Axes::Major, previous))),
            );
            for fade_octaves in fades {
                for cutoff in cutoffs {
                    let rule = BandLimitRule {
                        cutoff,
                        fade_octaves,
                    };
                    row(
                        &format!("K {cutoff:.2}, F {fade_octaves}"),
                        &facing(Some((Axes::Mean, rule))),
                    );
                }
            }
        }
    }
}
