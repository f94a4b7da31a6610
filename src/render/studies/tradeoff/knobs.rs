//! The knobs of the study, one table ([`KNOBS`]): each names the scene
//! feature it needs and its settings, each a function applying it to a
//! [`RenderSetup`], the reference and baseline included.

use super::features::SceneNeed;
use crate::noise::{NoiseBasis, NoiseLattice};
use crate::render::integrate::adaptive::AdaptiveOptions;
use crate::render::integrate::options::RenderMode;
use crate::render::studies::quality::{QualityPreset, RenderQuality};
use crate::render::texturing::bump::BumpMethod;
use crate::render::texturing::texl::{Precision, TextureQuality};

/// Everything a render of the study varies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSetup {
    /// The sample count; with a `target_psnr`, the most any pixel gets.
    pub samples_per_pixel: u32,
    pub mode: RenderMode,
    pub quality: RenderQuality,
    /// Render to this estimated PSNR (dB, of the displayed 8-bit image:
    /// `texl render --target-psnr`) instead of a fixed sample count.
    pub target_psnr: Option<f64>,
}

impl RenderSetup {
    /// The reference: 256 spp (or `samples_per_pixel`), f64, every octave
    /// (band-limiting off, no cap), Perlin's 2002 noise, AD bump, mip-mapped,
    /// traced.
    pub fn reference(samples_per_pixel: u32) -> Self {
        Self {
            samples_per_pixel,
            mode: RenderMode::Trace,
            quality: RenderQuality {
                texture: TextureQuality {
                    noise_basis: NoiseBasis::GradientQuintic,
                    noise_lattice: NoiseLattice::Perlin,
                    band_limit: false,
                    octave_cap: None,
                    precision: Precision::F64,
                },
                bump_method: Some(BumpMethod::AutomaticDifferentiation),
                mip_mapping: true,
            },
            target_psnr: None,
        }
    }

    /// The point every knob is varied from: the default quality, traced.
    pub fn baseline(samples_per_pixel: u32) -> Self {
        Self {
            samples_per_pixel,
            mode: RenderMode::Trace,
            quality: RenderQuality::default(),
            target_psnr: None,
        }
    }
}

/// One setting of a knob: its label and how it changes a setup.
pub struct KnobSetting {
    pub label: &'static str,
    pub apply: fn(&mut RenderSetup),
    /// Rendered by `--quick` too (quick runs keep the ends and the baseline).
    pub in_quick: bool,
}

/// A speed/accuracy knob: one entry of [`KNOBS`].
pub struct Knob {
    /// The `--knobs` name.
    pub name: &'static str,
    /// The report's heading.
    pub title: &'static str,
    pub needs: SceneNeed,
    pub settings: &'static [KnobSetting],
    /// What the numbers mean, printed under the knob's table.
    pub note: &'static str,
}

const fn setting(label: &'static str, apply: fn(&mut RenderSetup), in_quick: bool) -> KnobSetting {
    KnobSetting {
        label,
        apply,
        in_quick,
    }
}

/// Every knob, in report order.
pub const KNOBS: &[Knob] = &[
    Knob {
        name: "spp",
        title: "Samples per pixel",
        needs: SceneNeed::Nothing,
        settings: &[
            setting("1", |s| s.samples_per_pixel = 1, true),
            setting("4", |s| s.samples_per_pixel = 4, true),
            setting("16", |s| s.samples_per_pixel = 16, true),
            setting("64", |s| s.samples_per_pixel = 64, false),
        ],
        note: "Stratified samples per pixel; the noise of the estimate falls as 1/sqrt(spp), so each 4× costs 4× the time for about 6 dB.",
    },
    Knob {
        name: "adaptive",
        title: "Rendering to a target PSNR (`texl render --target-psnr`)",
        needs: SceneNeed::Nothing,
        settings: &[
            setting("35dB", |s| render_to_target(s, 35.0), true),
            setting("40dB", |s| render_to_target(s, 40.0), false),
            setting("45dB", |s| render_to_target(s, 45.0), true),
            setting("50dB", |s| render_to_target(s, 50.0), false),
        ],
        note: "Adaptive sampling as `texl render --target-psnr DB` runs it (the renderer's default `--min-spp` and `--max-spp`; rounds of samples until the estimated error meets the target), with the baseline's other settings. The target is the PSNR of the displayed 8-bit sRGB image against the converged one, as the renderer estimates it; the PSNR column is the study's (linear colour against the reference), so the two differ. Mean spp is over the pixels.",
    },
    Knob {
        name: "band-limit",
        title: "Band-limited turbulence and fBm (Watt §8.7.2)",
        needs: SceneNeed::BandLimitedNoise,
        settings: &[
            setting("on", |s| s.quality.texture.band_limit = true, true),
            setting("off", |s| s.quality.texture.band_limit = false, true),
        ],
        note: "Off sums every octave unfiltered, as the reference does; on drops octaves finer than the sample's footprint (Watt §8.7.2), trading a little blur for less aliasing at low spp.",
    },
    Knob {
        name: "octaves",
        title: "Octave cap of turbulence and fBm",
        needs: SceneNeed::FractalNoise,
        settings: &[
            setting("2", |s| s.quality.texture.octave_cap = Some(2), true),
            setting("4", |s| s.quality.texture.octave_cap = Some(4), true),
            setting("6", |s| s.quality.texture.octave_cap = Some(6), false),
            setting("none", |s| s.quality.texture.octave_cap = None, true),
        ],
        note: "At most N octaves in every turbulence / fBm call; each dropped octave removes half the remaining amplitude.",
    },
    Knob {
        name: "noise",
        title: "Noise interpolation (Watt §8.7.1; Perlin 2002)",
        needs: SceneNeed::Noise,
        settings: &[
            setting(
                "value-linear",
                |s| s.quality.texture.noise_basis = NoiseBasis::ValueLinear,
                true,
            ),
            setting(
                "value-cubic",
                |s| s.quality.texture.noise_basis = NoiseBasis::ValueCubic,
                false,
            ),
            setting(
                "gradient-cubic",
                |s| s.quality.texture.noise_basis = NoiseBasis::GradientCubicFade,
                false,
            ),
            setting(
                "gradient-quintic",
                |s| s.quality.texture.noise_basis = NoiseBasis::GradientQuintic,
                true,
            ),
        ],
        note: "Value noise is a different pattern from gradient noise, not an approximation of it: its error measures a change of look, not of accuracy. Gradient noise with the 1985 cubic fade differs from Perlin's 2002 quintic fade by its second-derivative seams.",
    },
    Knob {
        name: "bump",
        title: "Bump derivatives (Watt §8.4)",
        needs: SceneNeed::Bump,
        settings: &[
            setting(
                "fd",
                |s| s.quality.bump_method = Some(BumpMethod::FiniteDifference),
                true,
            ),
            setting(
                "ad",
                |s| s.quality.bump_method = Some(BumpMethod::AutomaticDifferentiation),
                true,
            ),
        ],
        note: "AD asks the texture for its gradient; a texture without one falls back to finite differences, counted below the table.",
    },
    Knob {
        name: "mip",
        title: "Mip-mapping of image textures (Watt §8.8)",
        needs: SceneNeed::ImageTexture,
        settings: &[
            setting("on", |s| s.quality.mip_mapping = true, true),
            setting("off", |s| s.quality.mip_mapping = false, true),
        ],
        note: "Off samples level 0 bilinearly instead of the trilinear pyramid lookup (Williams' D).",
    },
    Knob {
        name: "precision",
        title: "Texture evaluation precision",
        needs: SceneNeed::VmTexture,
        settings: &[
            setting(
                "f32",
                |s| s.quality.texture.precision = Precision::F32,
                true,
            ),
            setting(
                "f64",
                |s| s.quality.texture.precision = Precision::F64,
                true,
            ),
        ],
        note: "The VM's lane type for .texl textures; near the origin f32 and f64 agree to the display's precision, far from it f32 loses the lattice fraction.",
    },
    Knob {
        name: "mode",
        title: "Integrator (trace vs raster)",
        needs: SceneNeed::Nothing,
        settings: &[
            setting("trace", |s| s.mode = RenderMode::Trace, true),
            setting("raster", |s| s.mode = RenderMode::Raster, true),
        ],
        note: "The rasterizer has no reflection, refraction or see-through opacity, and shadows from shadow Z-buffers: its error includes what it does not draw.",
    },
    Knob {
        name: "preset",
        title: "Quality presets (`--quality`, several knobs at once)",
        needs: SceneNeed::Nothing,
        settings: &[
            setting("draft", |s| apply_preset(s, QualityPreset::Draft), true),
            setting("good", |s| apply_preset(s, QualityPreset::Good), true),
            setting("best", |s| apply_preset(s, QualityPreset::Best), true),
        ],
        note: "`--quality draft|good|best` as defined in `render::studies::quality::QualityPreset::settings`, each changing several knobs (and spp) at once.",
    },
];

/// Adaptive sampling to `psnr_db`, with the renderer's default sample
/// range (`texl render --target-psnr` without `--min-spp`/`--max-spp`).
fn render_to_target(setup: &mut RenderSetup, psnr_db: f64) {
    setup.target_psnr = Some(psnr_db);
    setup.samples_per_pixel = AdaptiveOptions::default().max_spp;
}

/// A `--quality` preset replaces the quality and the sample count; the
/// integrator stays the baseline's.
fn apply_preset(setup: &mut RenderSetup, preset: QualityPreset) {
    let settings = preset.settings();
    setup.quality = settings.quality;
    setup.samples_per_pixel = settings.samples_per_pixel;
}

/// The knob called `name`.
pub fn knob_by_name(name: &str) -> Option<&'static Knob> {
    KNOBS.iter().find(|knob| knob.name == name)
}

/// The names `--knobs` accepts, comma-separated, for error messages.
pub fn knob_names() -> String {
    KNOBS
        .iter()
        .map(|knob| knob.name)
        .collect::<Vec<_>>()
        .join(", ")
}

impl std::fmt::Debug for Knob {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Knob").field("name", &self.name).finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn knob_names_are_unique_and_every_knob_has_two_quick_settings() {
        for (index, knob) in KNOBS.iter().enumerate() {
            assert!(
                KNOBS[index + 1..]
                    .iter()
                    .all(|other| other.name != knob.name),
                "duplicate knob {}",
                knob.name
            );
            let quick = knob.settings.iter().filter(|s| s.in_quick).count();
            assert!(quick >= 2, "knob {} has {quick} quick settings", knob.name);
        }
    }

    #[test]
    fn every_setting_changes_the_setup_it_names_and_nothing_else() {
        // Applying a setting twice is the same as once, and two settings of
        // one knob give different setups (else a row would repeat another).
        let baseline = RenderSetup::baseline(16);
        for knob in KNOBS {
            let setups: Vec<RenderSetup> = knob
                .settings
                .iter()
                .map(|setting| {
                    let mut setup = baseline;
                    (setting.apply)(&mut setup);
                    let once = setup;
                    (setting.apply)(&mut setup);
                    assert_eq!(once, setup, "{}={}", knob.name, setting.label);
                    setup
                })
                .collect();
            for (index, setup) in setups.iter().enumerate() {
                assert!(
                    setups[index + 1..].iter().all(|other| other != setup),
                    "knob {} has two settings with the same setup",
                    knob.name
                );
            }
        }
    }
}
