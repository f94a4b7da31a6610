//! Measuring texture filtering against a many-sample reference (the true
//! pixel average): an example scene rendered small as 8-bit sRGB, RMS
//! errors over bands of rows by distance, and the band-limiting study's
//! native marble. Shared by `tests/band_limit.rs` and the study that chose
//! `noise::fractal`'s rule (`benches/band_limit_study.rs`).

use glam::{Vec3, Vec3A};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use texl::noise::{
    BandLimitRule, FractalParams, fbm3, fbm3_bandlimited_with_rule, spline_catmull_rom,
    turbulence3, turbulence3_bandlimited_with_rule,
};
use texl::render::{
    OutputDesc, OutputKind, RenderOptions, ShadingBatch, SurfaceTexture, TextureFactory,
    TextureOutputs, TextureRequest, parse_scene, render_scene,
};

pub const WIDTH: u32 = 96;
pub const HEIGHT: u32 = 64;
/// Samples per pixel of the reference: its own noise is about 1/16 of a
/// 1-spp image's, small beside the differences measured.
pub const REFERENCE_SPP: u32 = 256;

pub fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

/// `text` with `from` replaced by `to`; `from` must occur.
pub fn replace_exact(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "{from:?} not in the scene");
    text.replace(from, to)
}

/// Renders an example scene as 8-bit sRGB: its text first passed through
/// `edit`, then given `seed` (the scene's own when `None`), its textures
/// compiled by `compiler`.
pub fn render(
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

pub fn unchanged(text: String) -> String {
    text
}

/// RMS difference of rows `rows` of two images as displayed (8-bit sRGB),
/// in [0, 1].
pub fn rms_error(a: &[u8], b: &[u8], rows: Range<u32>) -> f64 {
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
pub fn horizon_row(image: &[u8]) -> u32 {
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
pub struct Bands {
    pub whole: Range<u32>,
    pub distant: Range<u32>,
    pub middle: Range<u32>,
    pub near: Range<u32>,
}

impl Bands {
    pub fn of(reference: &[u8]) -> Bands {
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

/// How the study turns a sample's two differentials (to the neighbouring
/// samples in x and y) into the one footprint a band-limited sum takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Axes {
    /// The longer (pbrt's choice).
    Major,
    /// The mean of the two (what the renderer passes).
    Mean,
    Geometric,
    /// The shorter.
    Minor,
}

impl Axes {
    pub const ALL: [Axes; 4] = [Axes::Major, Axes::Mean, Axes::Geometric, Axes::Minor];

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
pub enum Fractal {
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
pub struct StudyMarble {
    outputs: Vec<OutputDesc>,
    fractal: Fractal,
    filter: Option<(Axes, BandLimitRule)>,
    scale: f32,
}

/// `horizon_marble_colour`'s knots (examples/horizon.texl).
pub const MARBLE_KNOTS: [[f32; 3]; 6] = [
    [0.93, 0.91, 0.87],
    [0.93, 0.91, 0.87],
    [0.80, 0.74, 0.68],
    [0.50, 0.42, 0.38],
    [0.14, 0.10, 0.09],
    [0.14, 0.10, 0.09],
];
pub const VEINS: f32 = 2.6;

pub fn marble_colour(t: f32) -> Vec3 {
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
pub struct StudyCompiler {
    pub fractal: Fractal,
    pub filter: Option<(Axes, BandLimitRule)>,
}

impl TextureFactory for StudyCompiler {
    fn compile(&self, request: &TextureRequest) -> Result<Arc<dyn SurfaceTexture>, String> {
        let scale = match request.parameters.get("scale") {
            None => 2.0,
            Some(other) => match other.number() {
                Some(scale) => scale as f32,
                None => return Err(format!("scale = {other}")),
            },
        };
        Ok(Arc::new(StudyMarble {
            outputs: vec![OutputDesc::new("color", OutputKind::Color)],
            fractal: self.fractal,
            filter: self.filter,
            scale,
        }))
    }
}
