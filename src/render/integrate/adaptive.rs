//! Rendering to a target error, and progressive rendering: one code path.
//! The ray tracer only (an adaptive pass skips pixels and keeps its splat
//! by source pixel, which the rasterizer's per-pixel z-buffer cannot;
//! `band` says how).
//!
//! Samples go in *rounds*. Each round gives every pixel still sampling the
//! same number of new samples in one pass of the ordinary integrator
//! (`pass::run_integrator`), sample k of a pixel to half-image k mod 2,
//! each half stratified on its own with its own seed, so the two
//! half-images A and B are independent estimates of the same pixel. The
//! image is A + B, and the variance of a pixel of it is estimated from the
//! two halves: for independent, identically distributed A and B,
//! Var((A + B) / 2) = E[(A − B)²] / 4 (`docs/ADAPTIVE.md` says why halves
//! and not a running variance: the sampler is stratified, and a per-sample
//! variance ignores the stratification, overestimating the error).
//!
//! The film: each pixel's samples are splatted through the filter as in a
//! fixed render, but kept by source pixel (`band::SOURCE_SLOTS` sums per
//! pixel: per half, the 3×3 it reaches), and a pixel's value sums its
//! sources' sums each divided by that source's sample count
//! (`update_half_images`), so a neighbour that sampled more weighs no more, and
//! every pixel converges to the fixed-spp render's filtered value
//! whatever its neighbours' counts. Area lights: each half of a pixel
//! walks the light's strata one per sample from a keyed start, continuing
//! from round to round (`shade::AdaptivePass::light_strata`), so a sample
//! casts as many shadow rays as in a fixed render at `max_spp`.
//!
//! Estimates, per pixel and channel, in two spaces:
//! - displayed 8-bit sRGB: (a − b)² / 4 with a, b the halves' displayed
//!   values ×255; the image's estimated MSE adds each pixel's own rounding
//!   to 8 bits, (byte − exact)², so the PSNR is that of the PNG against
//!   the converged image;
//! - linear colour: (A − B)² / 4.
//!
//! The display is not linear (sRGB, and the clamp to [0, 1]), so noise
//! also biases a displayed value, E[D(C)] ≠ D(E[C]), by the order of the
//! variance; that is not estimated (measured on the examples it is a few
//! per cent of the MSE; `docs/ADAPTIVE.md`).
//!
//! Fireflies: both spaces clamp each half's channel to [0, 1], the range
//! the display shows, before the difference, so one very bright sample
//! counts at most as a full-scale error (never an infinite or
//! image-dominating one); its pixel still keeps sampling.
//!
//! The stopping rule: the global target is an image MSE M (for a PSNR
//! target, 255²·10^(−PSNR/10) less the 1/12 the 8-bit rounding costs on
//! average; for an RMSE target, its square), the mean of the pixels' MSEs.
//! Each pixel's estimate e is the mean of its 5×5 neighbourhood's (its own
//! is one noisy draw). After each round the per-pixel bound b ≥ M is the
//! one at which the image would just meet the target if every pixel still
//! sampling ended at b: mean over pixels of min(e, b) = M ("water
//! filling": the error smooth pixels leave unused at `min_spp` is spent on
//! the noisy ones). A pixel still sampling stops once e ≤ b, so when all
//! have stopped the image's estimated MSE is at most M. A pixel stops only
//! when e ≤ b in two rounds running (one lucky estimate is not enough), so
//! no pixel stops before the second round; it also stops at `max_spp`.
//!
//! Round sizes: `min_spp` first, then about half the samples so far
//! (rounded to an even count), so the rounds grow geometrically and a
//! pixel gets at most ~1.5× the samples it needed.
//!
//! Every pass keeps the texture footprint of `max_spp` samples per pixel
//! (`differential_scale`), so all rounds estimate the same image, the one
//! a fixed-spp render at `max_spp` converges to; a pixel that stops early
//! is antialiased by its samples, and texture detail finer than that
//! footprint counts as noise that keeps it sampling.
//! The bytes do not depend on the thread count: each pass is an ordinary
//! deterministic render, and the rounds' decisions are made on the summed
//! film, in pixel order.

use super::band::{FilmSums, SOURCE_SLOTS};
use super::options::{RenderError, RenderMode, RenderOptions, RenderStats};
use super::pass::{run_integrator, thread_pool};
use super::shade::{AdaptivePass, RenderContext};
use crate::render::film::{Image, MAX_SAMPLES_PER_PIXEL, linear_to_srgb, mix64, srgb_to_linear};
use crate::render::scene::description::Scene;
use glam::{Vec3, Vec4};
use std::ops::ControlFlow;
use std::time::Instant;

/// Samples every pixel gets first, unless asked otherwise: two halves of a
/// 2×2 stratified grid each.
pub const DEFAULT_MIN_SPP: u32 = 8;
/// The most samples a pixel gets, unless asked otherwise.
pub const DEFAULT_MAX_SPP: u32 = 1024;

/// The error of the displayed 8-bit values that rounding alone costs, in
/// 8-bit units squared: a uniform error of ±½.
pub const ROUNDING_MSE: f64 = 1.0 / 12.0;

/// What "accurate enough" means.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ErrorTarget {
    /// PSNR in dB of the displayed 8-bit sRGB image (peak 255) against the
    /// converged image.
    Psnr(f64),
    /// Root-mean-square error in linear colour over pixels and channels,
    /// of values clamped to [0, 1] (the firefly rule).
    Rmse(f64),
}

/// How an adaptive or progressive render samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveOptions {
    /// `None`: no pixel stops early; every pixel reaches `max_spp` in
    /// rounds (progressive rendering).
    pub target: Option<ErrorTarget>,
    pub min_spp: u32,
    pub max_spp: u32,
}

impl Default for AdaptiveOptions {
    fn default() -> Self {
        AdaptiveOptions {
            target: None,
            min_spp: DEFAULT_MIN_SPP,
            max_spp: DEFAULT_MAX_SPP,
        }
    }
}

/// Adaptive settings a render refuses.
#[derive(Clone, Debug, PartialEq)]
pub enum AdaptiveSettingsError {
    /// A sample count that is zero, odd or over the film's limit.
    Samples {
        name: &'static str,
        value: u32,
    },
    MaxBelowMin {
        min_spp: u32,
        max_spp: u32,
    },
    /// A PSNR that is not finite and positive, or beyond what 8-bit
    /// rounding allows.
    Psnr(f64),
    /// An RMSE that is not finite and positive.
    Rmse(f64),
    /// The rasterizer's z-buffer takes every pixel's samples inside the
    /// pixel; an adaptive pass draws them from the filter and skips pixels.
    Raster,
}

impl std::fmt::Display for AdaptiveSettingsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            AdaptiveSettingsError::Samples { name, value } => write!(
                f,
                "{name} {value}: must be an even number from 2 to {MAX_SAMPLES_PER_PIXEL} (each round's samples are split between two half-images)"
            ),
            AdaptiveSettingsError::MaxBelowMin { min_spp, max_spp } => {
                write!(f, "--max-spp {max_spp} is below --min-spp {min_spp}")
            }
            AdaptiveSettingsError::Psnr(psnr) => write!(
                f,
                "--target-psnr {psnr}: must be a positive number of dB below {:.1} (the 8-bit rounding alone costs that much)",
                max_psnr()
            ),
            AdaptiveSettingsError::Rmse(rmse) => {
                write!(f, "--target-rmse {rmse}: must be a positive number")
            }
            AdaptiveSettingsError::Raster => write!(
                f,
                "rendering to a target error needs the ray tracer (--mode trace), not the rasterizer"
            ),
        }
    }
}

impl std::error::Error for AdaptiveSettingsError {}

/// Why an adaptive render failed.
#[derive(Clone, Debug, PartialEq)]
pub enum AdaptiveError {
    Settings(AdaptiveSettingsError),
    Render(RenderError),
}

impl std::fmt::Display for AdaptiveError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            AdaptiveError::Settings(error) => write!(f, "{error}"),
            AdaptiveError::Render(error) => write!(f, "{error}"),
        }
    }
}

impl std::error::Error for AdaptiveError {}

impl From<RenderError> for AdaptiveError {
    fn from(error: RenderError) -> Self {
        AdaptiveError::Render(error)
    }
}

/// The PSNR of an 8-bit image whose only error is rounding.
fn max_psnr() -> f64 {
    psnr_of_mse(ROUNDING_MSE)
}

/// PSNR in dB (peak 255) of a mean squared error in 8-bit units.
pub fn psnr_of_mse(mse: f64) -> f64 {
    10.0 * (255.0f64 * 255.0 / mse.max(1e-12)).log10()
}

impl AdaptiveOptions {
    pub fn validate(&self) -> Result<(), AdaptiveSettingsError> {
        for (name, value) in [("--min-spp", self.min_spp), ("--max-spp", self.max_spp)] {
            if value < 2 || value % 2 != 0 || value > MAX_SAMPLES_PER_PIXEL {
                return Err(AdaptiveSettingsError::Samples { name, value });
            }
        }
        if self.max_spp < self.min_spp {
            return Err(AdaptiveSettingsError::MaxBelowMin {
                min_spp: self.min_spp,
                max_spp: self.max_spp,
            });
        }
        match self.target {
            Some(ErrorTarget::Psnr(psnr)) if !(psnr.is_finite() && psnr > 0.0) => {
                Err(AdaptiveSettingsError::Psnr(psnr))
            }
            Some(ErrorTarget::Psnr(psnr)) if pixel_bound(ErrorTarget::Psnr(psnr)) <= 0.0 => {
                Err(AdaptiveSettingsError::Psnr(psnr))
            }
            Some(ErrorTarget::Rmse(rmse)) if !(rmse.is_finite() && rmse > 0.0) => {
                Err(AdaptiveSettingsError::Rmse(rmse))
            }
            _ => Ok(()),
        }
    }
}

/// The image MSE a target sets on the estimated noise: 8-bit units² for a
/// PSNR (less the average rounding), linear for an RMSE.
fn pixel_bound(target: ErrorTarget) -> f64 {
    match target {
        ErrorTarget::Psnr(psnr) => 255.0f64 * 255.0 * 10f64.powf(-psnr / 10.0) - ROUNDING_MSE,
        ErrorTarget::Rmse(rmse) => rmse * rmse,
    }
}

/// The samples the next round gives each pixel still sampling, after
/// `total` each: `min_spp` first, then about half of `total`, even, never
/// past `max_spp`.
pub fn round_samples(total: u32, min_spp: u32, max_spp: u32) -> u32 {
    let add = if total == 0 {
        min_spp
    } else {
        (total / 4).max(1) * 2
    };
    add.min(max_spp - total)
}

/// The seed of one round's pass: every pass its own sample positions and
/// random streams, decorrelated from the scene seed's fixed-spp render.
fn pass_seed(seed: u64, round: u32) -> u64 {
    mix64(seed ^ mix64(0xada9_71e5 ^ ((round as u64) << 1)))
}

/// The pixels a round changed: those with a pixel that sampled in their
/// 3×3 (the splat reaches no farther).
fn touched_pixels(sampled: &[bool], width: usize, height: usize) -> Vec<bool> {
    let mut touched = vec![false; sampled.len()];
    for y in 0..height {
        for x in 0..width {
            if sampled[y * width + x] {
                for ty in y.saturating_sub(1)..(y + 2).min(height) {
                    touched[ty * width + x.saturating_sub(1)..ty * width + (x + 2).min(width)]
                        .fill(true);
                }
            }
        }
    }
    touched
}

/// The two half-images' film sums at the `touched` pixels, from the
/// per-source sums: a pixel's sum is Σ over the 3×3 sources q around it of
/// q's sums for it divided by q's sample count, so each source counts as a
/// density of one sample per pixel whatever its count, and the pixel
/// converges to the filtered value of a fixed-spp render.
fn update_half_images(
    source_slots: &[Vec4],
    samples: &[u32],
    touched: &[bool],
    halves: &mut [FilmSums; 2],
) {
    let (width, height) = (halves[0].width as usize, halves[0].height as usize);
    for y in 0..height {
        for x in 0..width {
            let target = y * width + x;
            if !touched[target] {
                continue;
            }
            let mut sums = [Vec4::ZERO; 2];
            for sy in y.saturating_sub(1)..(y + 2).min(height) {
                for sx in x.saturating_sub(1)..(x + 2).min(width) {
                    let source = sy * width + sx;
                    if samples[source] == 0 {
                        continue;
                    }
                    let scale = 1.0 / samples[source] as f32;
                    // The source's slot for this target: offset (x − sx, y − sy).
                    let slot = (y + 1 - sy) * 3 + (x + 1 - sx);
                    let slots = &source_slots[source * SOURCE_SLOTS..][..SOURCE_SLOTS];
                    sums[0] += slots[slot] * scale;
                    sums[1] += slots[9 + slot] * scale;
                }
            }
            halves[0].weighted_sums[target] = sums[0];
            halves[1].weighted_sums[target] = sums[1];
        }
    }
}

/// Per-pixel error estimates of an image made of two half-images.
#[derive(Clone, Debug, PartialEq)]
pub struct ErrorMap {
    pub width: u32,
    pub height: u32,
    /// Per pixel and channel, the estimated MSE of the pixel's linear value
    /// (clamped to [0, 1]): its variance, (A − B)² / 4.
    pub linear_mse: Vec<Vec3>,
    /// Per pixel, the estimated noise MSE of its displayed 8-bit value,
    /// mean over channels, in 8-bit units² (rounding not included).
    pub display_mse: Vec<f32>,
    /// Per pixel, its rounding error squared, mean over channels.
    pub rounding_mse: Vec<f32>,
    /// Samples each pixel got (its own, not its neighbours' that the
    /// filter also reaches it with).
    pub samples: Vec<u32>,
}

/// What the whole image's estimate says.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorSummary {
    /// Estimated PSNR in dB of the 8-bit sRGB image against the converged
    /// one (noise and rounding).
    pub psnr: f64,
    /// Estimated linear RMSE (values clamped to [0, 1]).
    pub rmse: f64,
    /// Mean samples per pixel.
    pub mean_spp: f64,
}

impl ErrorMap {
    /// A map of no samples and no error.
    fn empty(width: u32, height: u32) -> ErrorMap {
        let pixels = (width * height) as usize;
        ErrorMap {
            width,
            height,
            linear_mse: vec![Vec3::ZERO; pixels],
            display_mse: vec![0.0; pixels],
            rounding_mse: vec![0.0; pixels],
            samples: vec![0; pixels],
        }
    }

    /// The image's estimate: the mean over pixels of the per-pixel ones.
    pub fn summary(&self) -> ErrorSummary {
        let pixels = self.display_mse.len().max(1) as f64;
        let display: f64 = self
            .display_mse
            .iter()
            .zip(&self.rounding_mse)
            .map(|(&noise, &rounding)| noise as f64 + rounding as f64)
            .sum::<f64>()
            / pixels;
        let linear: f64 = self
            .linear_mse
            .iter()
            .map(|v| (v.x as f64 + v.y as f64 + v.z as f64) / 3.0)
            .sum::<f64>()
            / pixels;
        let samples: f64 = self.samples.iter().map(|&s| s as f64).sum();
        ErrorSummary {
            psnr: psnr_of_mse(display),
            rmse: linear.sqrt(),
            mean_spp: samples / pixels,
        }
    }

    /// The estimate as an image for EXR: per channel, the estimated RMS
    /// error of the pixel's linear value.
    pub fn to_standard_error_image(&self) -> Image {
        Image {
            width: self.width,
            height: self.height,
            pixels: self
                .linear_mse
                .iter()
                .map(|v| Vec3::new(v.x.sqrt(), v.y.sqrt(), v.z.sqrt()))
                .collect(),
        }
    }

    /// The estimate as a false-colour picture for PNG: each pixel's
    /// estimated RMS error of its displayed value (noise and rounding, in
    /// 8-bit steps) on a log scale, black at ¼ step or less, through blue,
    /// green, yellow and red, to white at 64 steps or more.
    pub fn to_false_colour(&self) -> Image {
        const STOPS: [[f32; 3]; 6] = [
            [0.0, 0.0, 0.0],
            [0.1, 0.2, 0.9],
            [0.1, 0.8, 0.3],
            [1.0, 0.9, 0.1],
            [0.9, 0.1, 0.1],
            [1.0, 1.0, 1.0],
        ];
        let (low, high) = (0.25f32.log2(), 64f32.log2());
        let pixels = self
            .display_mse
            .iter()
            .zip(&self.rounding_mse)
            .map(|(&noise, &rounding)| {
                let rms = (noise + rounding).sqrt().max(1e-6);
                let t = ((rms.log2() - low) / (high - low)).clamp(0.0, 1.0);
                let scaled = t * (STOPS.len() - 1) as f32;
                let index = (scaled as usize).min(STOPS.len() - 2);
                let fraction = scaled - index as f32;
                let (from, to) = (Vec3::from(STOPS[index]), Vec3::from(STOPS[index + 1]));
                // The stops are display colours; the image holds linear ones.
                let display = from + (to - from) * fraction;
                Vec3::new(
                    srgb_to_linear(display.x),
                    srgb_to_linear(display.y),
                    srgb_to_linear(display.z),
                )
            })
            .collect();
        Image {
            width: self.width,
            height: self.height,
            pixels,
        }
    }

    /// How many pixels got each sample count, by count.
    pub fn spp_histogram(&self) -> Vec<(u32, u64)> {
        let mut counts = std::collections::BTreeMap::new();
        for &samples in &self.samples {
            *counts.entry(samples).or_insert(0u64) += 1;
        }
        counts.into_iter().collect()
    }
}

/// Where a progressive render stands after a round, for its callback.
pub struct RoundReport<'r> {
    /// Rounds done, from 1.
    pub round: u32,
    /// The image so far.
    pub image: &'r Image,
    pub errors: &'r ErrorMap,
    pub estimate: ErrorSummary,
    /// Fraction of pixels that will get the next round's samples.
    pub sampling_fraction: f64,
}

/// A finished adaptive or progressive render.
#[derive(Clone, Debug)]
pub struct ProgressiveOutput {
    pub image: Image,
    /// Work summed over every pass; `samples_per_pixel` is the most any
    /// pixel got.
    pub stats: RenderStats,
    pub errors: ErrorMap,
    pub estimate: ErrorSummary,
    pub rounds: u32,
    /// Pixels still above the target when `max_spp` stopped them (0
    /// without a target).
    pub unconverged_pixels: u64,
    /// Whether the callback stopped the render before the rule did.
    pub stopped_early: bool,
}

/// The per-pixel estimates of the image made of halves `a` and `b`, and
/// that image.
#[cfg(test)]
fn estimate_errors(a: &FilmSums, b: &FilmSums, samples: &[u32]) -> (Image, ErrorMap) {
    let pixels = samples.len();
    let mut image = Image {
        width: a.width,
        height: a.height,
        pixels: vec![Vec3::ZERO; pixels],
    };
    let mut errors = ErrorMap::empty(a.width, a.height);
    errors.samples = samples.to_vec();
    update_errors(a, b, &vec![true; pixels], &mut image, &mut errors);
    (image, errors)
}

/// The image made of halves `a` and `b`, and its per-pixel estimates, at
/// the `touched` pixels (the others keep theirs).
fn update_errors(
    a: &FilmSums,
    b: &FilmSums,
    touched: &[bool],
    image: &mut Image,
    errors: &mut ErrorMap,
) {
    let normalised = |sum: Vec4| -> Vec3 {
        if sum.w > 0.0 {
            (sum.truncate() / sum.w).clamp(Vec3::ZERO, Vec3::ONE)
        } else {
            Vec3::ZERO
        }
    };
    let display = |v: Vec3| -> Vec3 {
        Vec3::new(
            linear_to_srgb(v.x),
            linear_to_srgb(v.y),
            linear_to_srgb(v.z),
        ) * 255.0
    };
    for (index, (&sum_a, &sum_b)) in a.weighted_sums.iter().zip(&b.weighted_sums).enumerate() {
        if !touched[index] {
            continue;
        }
        let combined = sum_a + sum_b;
        image.pixels[index] = if combined.w > 0.0 {
            combined.truncate() / combined.w
        } else {
            Vec3::ZERO
        };
        let (half_a, half_b) = (normalised(sum_a), normalised(sum_b));
        let exact = display(image.pixels[index].clamp(Vec3::ZERO, Vec3::ONE));
        let difference = half_a - half_b;
        errors.linear_mse[index] = difference * difference / 4.0;
        let difference = display(half_a) - display(half_b);
        errors.display_mse[index] = difference.length_squared() / 12.0;
        // The byte `Image::to_srgb8` writes: the same f32 operations.
        let byte = (exact + 0.5)
            .clamp(Vec3::ZERO, Vec3::splat(255.0))
            .map(|v| v as u8 as f32);
        errors.rounding_mse[index] = (byte - exact).length_squared() / 3.0;
    }
}

/// Each pixel's estimate as the stopping rule reads it: the mean over its
/// 5×5 neighbourhood (clipped at the image's edges) of the target's space.
/// The stopping rule's neighbourhood: 5×5 pixels (25 noisy draws of
/// similar errors; 3×3 let too many pixels stop on a lucky estimate).
const RADIUS: usize = 2;

/// Each value's mean over its 5×5 neighbourhood (clipped at the image's
/// edges), on a `width`×`height` row-major grid: from a summed-area table
/// (in f64, so the differences lose nothing that matters), a few
/// operations per pixel whatever the radius.
fn neighbourhood_mean(values: &[f32], width: usize, height: usize) -> Vec<f64> {
    // table[(y + 1)(width + 1) + x + 1] = Σ of values[..=y][..=x].
    let stride = width + 1;
    let mut table = vec![0.0f64; stride * (height + 1)];
    for y in 0..height {
        let mut row = 0.0;
        for x in 0..width {
            row += values[y * width + x] as f64;
            table[(y + 1) * stride + x + 1] = table[y * stride + x + 1] + row;
        }
    }
    let mut means = Vec::with_capacity(values.len());
    for y in 0..height {
        let (y0, y1) = (y.saturating_sub(RADIUS), (y + RADIUS + 1).min(height));
        for x in 0..width {
            let (x0, x1) = (x.saturating_sub(RADIUS), (x + RADIUS + 1).min(width));
            let sum = table[y1 * stride + x1] - table[y0 * stride + x1] - table[y1 * stride + x0]
                + table[y0 * stride + x0];
            means.push(sum.max(0.0) / ((y1 - y0) * (x1 - x0)) as f64);
        }
    }
    means
}

/// The per-pixel bound b ≥ `image_mse` with mean(min(e, b)) = `image_mse`
/// over `estimates` (∞ when even mean(e) is within it).
fn water_level(estimates: &[f64], image_mse: f64) -> f64 {
    let mut sorted = estimates.to_vec();
    sorted.sort_by(f64::total_cmp);
    let budget = image_mse * sorted.len() as f64;
    // With the k smallest below b: Σ_{i<k} e_i + (n − k)·b = budget.
    let mut below = 0.0;
    for (k, &estimate) in sorted.iter().enumerate() {
        let level = (budget - below) / (sorted.len() - k) as f64;
        if level <= estimate {
            return level.max(image_mse);
        }
        below += estimate;
    }
    f64::INFINITY
}

fn neighbourhood_estimates(errors: &ErrorMap, target: ErrorTarget) -> Vec<f64> {
    let own: Vec<f32> = match target {
        ErrorTarget::Psnr(_) => errors.display_mse.clone(),
        ErrorTarget::Rmse(_) => errors
            .linear_mse
            .iter()
            .map(|v| (v.x + v.y + v.z) / 3.0)
            .collect(),
    };
    neighbourhood_mean(&own, errors.width as usize, errors.height as usize)
}

/// Renders `scene` in rounds until every pixel meets `adaptive.target`
/// (the stopping rule above) or has `max_spp` samples, calling `on_round`
/// after each round with the image so far; `ControlFlow::Break` from it
/// ends the render there (the output is that round's image). Without a
/// target every pixel reaches `max_spp`: progressive rendering.
/// `options.samples_per_pixel` is not used.
pub fn render_progressive(
    scene: &Scene,
    options: &RenderOptions,
    adaptive: &AdaptiveOptions,
    on_round: &mut dyn FnMut(&RoundReport) -> ControlFlow<()>,
) -> Result<ProgressiveOutput, AdaptiveError> {
    adaptive.validate().map_err(AdaptiveError::Settings)?;
    if options.mode == RenderMode::Raster {
        return Err(AdaptiveError::Settings(AdaptiveSettingsError::Raster));
    }
    let mut context = RenderContext::new(scene, options)?;
    context.differential_scale = 1.0 / (adaptive.max_spp as f32).sqrt();
    let start = Instant::now();
    let pool = thread_pool(options)?;
    let pixel_count = (context.width * context.height) as usize;
    // Per pixel, its samples' sums by half and target (`band::SOURCE_SLOTS`).
    let mut source_slots = vec![Vec4::ZERO; pixel_count * SOURCE_SLOTS];
    let (width, height) = (context.width as usize, context.height as usize);
    let empty = FilmSums {
        width: context.width,
        height: context.height,
        weighted_sums: vec![Vec4::ZERO; pixel_count],
    };
    let mut halves = [empty.clone(), empty];
    let mut image = Image {
        width: context.width,
        height: context.height,
        pixels: vec![Vec3::ZERO; pixel_count],
    };
    let mut errors = ErrorMap::empty(context.width, context.height);
    let mut samples = vec![0u32; pixel_count];
    let mut sampling = vec![true; pixel_count];
    // Whether a pixel's estimate was within the bound in the last round.
    let mut below_before = vec![false; pixel_count];
    let mut stats = RenderStats::default();
    let mut total = 0u32;
    let mut round = 0u32;
    loop {
        let add = round_samples(total, adaptive.min_spp, adaptive.max_spp);
        context.samples_per_pixel = add;
        context.seed = pass_seed(scene.settings.seed, round);
        context.adaptive = Some(AdaptivePass {
            active: sampling,
            half_samples_before: total / 2,
            light_spread: adaptive.max_spp / 2,
            strata_key: mix64(scene.settings.seed ^ 0x5742_a7a0),
        });
        let (pass, pass_stats) = run_integrator(&pool, &context, options)?;
        sampling = context.adaptive.take().expect("set above").active;
        let mut pass_slots = pass.source_slots().chunks(SOURCE_SLOTS);
        for (slots, _) in source_slots
            .chunks_mut(SOURCE_SLOTS)
            .zip(&sampling)
            .filter(|(_, active)| **active)
        {
            let new = pass_slots.next().expect("slots per sampling pixel");
            for (sum, add) in slots.iter_mut().zip(new) {
                *sum += *add;
            }
        }
        stats.accumulate(&pass_stats);
        stats.shadow_maps = pass_stats.shadow_maps;
        total += add;
        round += 1;
        for (count, &active) in samples.iter_mut().zip(&sampling) {
            if active {
                *count += add;
            }
        }
        let touched = touched_pixels(&sampling, width, height);
        update_half_images(&source_slots, &samples, &touched, &mut halves);
        update_errors(&halves[0], &halves[1], &touched, &mut image, &mut errors);
        errors.samples.copy_from_slice(&samples);
        let at_limit = total >= adaptive.max_spp;
        let mut unconverged_pixels = 0u64;
        if let Some(target) = adaptive.target {
            let estimates = neighbourhood_estimates(&errors, target);
            let bound = water_level(&estimates, pixel_bound(target));
            for ((active, &estimate), below) in
                sampling.iter_mut().zip(&estimates).zip(&mut below_before)
            {
                if !*active {
                    continue;
                }
                if estimate <= bound && *below {
                    *active = false;
                } else {
                    *below = estimate <= bound;
                    unconverged_pixels += u64::from(at_limit);
                }
            }
        }
        if at_limit {
            sampling.iter_mut().for_each(|active| *active = false);
        }
        let still_sampling = sampling.iter().filter(|&&active| active).count();
        let estimate = errors.summary();
        let flow = on_round(&RoundReport {
            round,
            image: &image,
            errors: &errors,
            estimate,
            sampling_fraction: still_sampling as f64 / pixel_count as f64,
        });
        let stopped_early = flow.is_break() && still_sampling > 0;
        if still_sampling == 0 || stopped_early {
            stats.width = context.width;
            stats.height = context.height;
            stats.samples_per_pixel = samples.iter().copied().max().unwrap_or(0);
            stats.elapsed = start.elapsed();
            if !options.keep_going
                && let Some(report) = scene.runtime_error()
            {
                return Err(RenderError::Runtime(report).into());
            }
            return Ok(ProgressiveOutput {
                image,
                stats,
                errors,
                estimate,
                rounds: round,
                unconverged_pixels,
                stopped_early,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounds_grow_by_about_half_and_end_on_max() {
        let mut total = 0;
        let mut sizes = Vec::new();
        while total < 100 {
            let add = round_samples(total, 8, 100);
            assert!(add >= 2 && add % 2 == 0, "{add}");
            sizes.push(add);
            total += add;
        }
        assert_eq!(total, 100);
        assert_eq!(&sizes[..4], &[8, 4, 6, 8]);
    }

    /// The level spends exactly the budget: pixels under it keep their
    /// error, those over it are brought down to it.
    #[test]
    fn water_level_spends_the_budget() {
        let estimates = [1.0, 1.0, 10.0, 30.0];
        let level = water_level(&estimates, 5.0);
        let spent: f64 = estimates.iter().map(|&e| e.min(level)).sum::<f64>() / 4.0;
        assert!((spent - 5.0).abs() < 1e-12 && level == 9.0, "{level}");
        assert_eq!(water_level(&estimates, 20.0), f64::INFINITY);
        // Never below the target itself.
        assert_eq!(water_level(&[8.0, 9.0], 5.0), 5.0);
    }

    #[test]
    fn settings_are_checked() {
        let ok = AdaptiveOptions {
            target: Some(ErrorTarget::Psnr(40.0)),
            ..AdaptiveOptions::default()
        };
        assert_eq!(ok.validate(), Ok(()));
        for bad in [
            AdaptiveOptions { min_spp: 7, ..ok },
            AdaptiveOptions { min_spp: 0, ..ok },
            AdaptiveOptions { max_spp: 4, ..ok },
            AdaptiveOptions {
                target: Some(ErrorTarget::Psnr(59.0)),
                ..ok
            },
            AdaptiveOptions {
                target: Some(ErrorTarget::Rmse(f64::NAN)),
                ..ok
            },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
    }

    /// Sources with different sample counts, each adding to its 3×3 the
    /// sums of its count of samples of a constant radiance with weights
    /// that differ by source and target: every pixel still sees the
    /// constant, and a source counts as one sample's density whatever its
    /// count (a plain sum would lean towards the source with more).
    #[test]
    fn half_images_weigh_each_source_by_its_count() {
        let (width, height) = (4u32, 3u32);
        let pixels = (width * height) as usize;
        let radiance = Vec3::new(0.25, 0.5, 0.75);
        let samples: Vec<u32> = (0..pixels as u32).map(|i| 2 + 6 * (i % 3)).collect();
        let mut slots = vec![Vec4::ZERO; pixels * SOURCE_SLOTS];
        for (source, &count) in samples.iter().enumerate() {
            for slot in 0..SOURCE_SLOTS {
                let weight = (1 + (source + slot) % 5) as f32 / 8.0;
                slots[source * SOURCE_SLOTS + slot] = radiance.extend(1.0) * weight * count as f32;
            }
        }
        let empty = FilmSums {
            width,
            height,
            weighted_sums: vec![Vec4::ZERO; pixels],
        };
        let mut halves = [empty.clone(), empty];
        update_half_images(&slots, &samples, &vec![true; pixels], &mut halves);
        let [a, b] = halves;
        for film in [&a, &b] {
            for pixel in film.to_image().pixels {
                assert!((pixel - radiance).abs().max_element() < 1e-6, "{pixel}");
            }
        }
        // Pixel (1, 0)'s weight is the sum of its six sources' weights for
        // it (slot (dy + 1)·3 + dx + 1 of the source at offset −(dx, dy)).
        let expected: f32 = [(0usize, 5usize), (1, 4), (2, 3), (4, 2), (5, 1), (6, 0)]
            .iter()
            .map(|&(source, slot)| (1 + (source + slot) % 5) as f32 / 8.0)
            .sum();
        assert!(
            (a.weighted_sums[1].w - expected).abs() < 1e-6,
            "{}",
            a.weighted_sums[1].w
        );
    }

    /// Halves that agree give zero error; halves a known distance apart
    /// give (a − b)²/4 per channel, clamped to the display range.
    #[test]
    fn half_difference_is_the_estimate() {
        let film = |values: &[Vec3]| FilmSums {
            width: values.len() as u32,
            height: 1,
            weighted_sums: values.iter().map(|v| v.extend(1.0) * 2.0).collect(),
        };
        let grey = Vec3::splat(0.5);
        let a = film(&[grey, Vec3::splat(0.2), grey, grey, Vec3::splat(50.0)]);
        let b = film(&[grey, Vec3::splat(0.4), grey, grey, Vec3::ZERO]);
        let (image, errors) = estimate_errors(&a, &b, &[4; 5]);
        assert_eq!(image.pixels[1], Vec3::splat(0.3));
        assert_eq!(errors.linear_mse[0], Vec3::ZERO);
        assert!((errors.linear_mse[1].x - 0.01).abs() < 1e-6);
        // The firefly counts as a full-scale difference, not 50.
        assert!((errors.linear_mse[4].x - 0.25).abs() < 1e-6);
        assert!((errors.display_mse[4] - 255.0 * 255.0 / 4.0).abs() < 1e-1);
    }
}
