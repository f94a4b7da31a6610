//! The study behind `noise::fractal`'s band-limiting rule (see
//! [`band_limit_rule_study`]): it prints tables and asserts nothing, so it
//! is a program, not a test. About four minutes:
//!
//! ```sh
//! cargo bench --bench band_limit_study
//! ```

#[path = "../tests/common/mod.rs"]
mod common;

use common::band_limit::{
    Axes, Bands, Fractal, HEIGHT, REFERENCE_SPP, StudyCompiler, WIDTH, render, replace_exact,
    rms_error, unchanged,
};
use texl::noise::BandLimitRule;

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
/// distant error.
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

fn main() {
    band_limit_rule_study();
}
