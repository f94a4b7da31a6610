//! `texl tradeoff`: what each quality knob buys and costs, measured.
//!
//! A scene is rendered once at a high-quality **reference** (256 spp by
//! default, f64 texture evaluation, every octave, AD bump, trilinear
//! mip-mapping, the ray tracer), then once per setting of each **knob**,
//! changing one knob at a time from a **baseline** (16 spp and the default
//! [`RenderQuality`]). Every render is timed in the same run, and its error
//! against the reference measured ([`super::metrics`]: RMSE and PSNR in
//! linear colour, SSIM on the displayed luma).
//!
//! The knobs are one table, [`KNOBS`]: each names the scene feature it
//! needs (a knob that cannot change the picture, such as mip-mapping in a
//! scene without image textures, is skipped and the report says why) and
//! its settings, each a function applying it to a [`RenderSetup`]. One loop
//! renders them all.
//!
//! [`report`] turns a [`TradeoffRun`] into the report directory: the
//! Markdown tables, the time-vs-error plot ([`figures`]), every setting's
//! image and a labelled contact sheet.

mod figures;
pub mod report;

pub use super::quality::{Precision, QualityPreset, RenderQuality, TextureQuality};
pub use report::{WriteReportError, write_report};

use super::bump::BumpMethod;
use super::default_scene::DefaultObject;
use super::film::Image;
use super::metrics::{ImageError, MetricsError, compare_images};
use super::quality::{default_scene_with_quality, load_scene_with_quality};
use super::scene::Scene;
use super::scene_file::{SceneError, TextureCompiler, TextureRequest};
use super::shading::SurfaceTexture;
use super::trace::{RenderError, RenderMode, RenderOptions, render_scene};
use crate::lanes::Intrinsic;
use crate::noise::NoiseBasis;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// What is rendered: a scene file, or a `.texl` texture on the built-in scene.
#[derive(Clone, Debug, PartialEq)]
pub enum SceneSource {
    SceneFile(PathBuf),
    Texture {
        path: PathBuf,
        object: DefaultObject,
    },
}

impl SceneSource {
    /// The file's stem: names the default report directory.
    pub fn stem(&self) -> String {
        let path = match self {
            SceneSource::SceneFile(path) => path,
            SceneSource::Texture { path, .. } => path,
        };
        path.file_stem()
            .map(|stem| stem.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scene".to_string())
    }
}

/// Everything a render of the study varies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSetup {
    pub samples_per_pixel: u32,
    pub mode: RenderMode,
    pub quality: RenderQuality,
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
                    band_limit: false,
                    octave_cap: None,
                    precision: Precision::F64,
                },
                bump_method: Some(BumpMethod::AutomaticDifferentiation),
                mip_mapping: true,
            },
        }
    }

    /// The point every knob is varied from: the default quality, traced.
    pub fn baseline(samples_per_pixel: u32) -> Self {
        Self {
            samples_per_pixel,
            mode: RenderMode::Trace,
            quality: RenderQuality::default(),
        }
    }
}

/// The scene feature a knob needs to make a difference.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneNeed {
    /// Every scene (samples per pixel, integrator).
    Nothing,
    /// A `.texl` texture (evaluated by the VM).
    VmTexture,
    /// A `.texl` texture calling a noise-family builtin.
    Noise,
    /// A `.texl` texture calling band-limited `turbulence` / `fbm`.
    BandLimitedNoise,
    /// A `.texl` texture calling `turbulence` / `fbm` (octaves to cap).
    FractalNoise,
    /// A material with a bump binding.
    Bump,
    /// A material reading an image texture.
    ImageTexture,
}

/// What the loaded scene contains, for deciding which knobs apply.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SceneFeatures {
    /// `.texl` textures compiled for the scene.
    pub vm_textures: usize,
    /// Noise-family calls in their IR (after optimisation).
    pub noise_calls: usize,
    pub band_limited_calls: usize,
    /// turbulence / fBm calls, band-limited or not.
    pub fractal_calls: usize,
    /// Materials bound to an object whose bump binding is active.
    pub bumped_materials: usize,
    /// Materials bound to an object with an `image` texture.
    pub image_materials: usize,
}

impl SceneNeed {
    /// `None` when the scene has what the knob needs, else why not.
    pub fn unmet(self, features: &SceneFeatures) -> Option<&'static str> {
        let (has, reason) = match self {
            SceneNeed::Nothing => (true, ""),
            SceneNeed::VmTexture => (
                features.vm_textures > 0,
                "no .texl texture in the scene (native textures always run in f32)",
            ),
            SceneNeed::Noise => (
                features.noise_calls > 0,
                "no .texl texture in the scene calls a noise function",
            ),
            SceneNeed::BandLimitedNoise => (
                features.band_limited_calls > 0,
                "no band-limited turbulence or fBm in the scene's .texl textures",
            ),
            SceneNeed::FractalNoise => (
                features.fractal_calls > 0,
                "no turbulence or fBm in the scene's .texl textures",
            ),
            SceneNeed::Bump => (features.bumped_materials > 0, "no material has a bump"),
            SceneNeed::ImageTexture => (
                features.image_materials > 0,
                "no material reads an image texture",
            ),
        };
        (!has).then_some(reason)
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
        note: "`--quality draft|good|best` as defined in `render::quality::QualityPreset::settings`, each changing several knobs (and spp) at once.",
    },
];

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

/// How a study is run.
#[derive(Clone, Debug)]
pub struct TradeoffOptions {
    pub source: SceneSource,
    /// Samples per pixel of the reference (default 256; 64 with `quick`).
    pub reference_spp: u32,
    /// Samples per pixel of the baseline (default 16; 4 with `quick`).
    pub baseline_spp: u32,
    /// Image size; `None` keeps the scene's.
    pub size: Option<(u32, u32)>,
    /// Knob names to vary, in the order given; `None` is every knob.
    pub knobs: Option<Vec<String>>,
    /// Fewer settings per knob (those with `in_quick`).
    pub quick: bool,
    pub threads: Option<usize>,
    /// Renders per setting (the reference excepted); the time reported is
    /// the fastest (the least disturbed by other work on the machine). The
    /// images are identical.
    pub repeats: u32,
}

impl TradeoffOptions {
    /// The defaults for `source`: 256-spp reference, 16-spp baseline, or
    /// with `quick` 64 and 4 spp at 64 pixels wide.
    pub fn new(source: SceneSource, quick: bool) -> Self {
        Self {
            source,
            reference_spp: if quick { 64 } else { 256 },
            baseline_spp: if quick { 4 } else { 16 },
            size: None,
            knobs: None,
            quick,
            threads: None,
            repeats: 1,
        }
    }
}

/// One render of the study: what it was, how long it took, how far off.
#[derive(Clone, Debug)]
pub struct MeasuredRender {
    pub knob: &'static str,
    pub label: &'static str,
    pub setup: RenderSetup,
    /// Whether this setting is the baseline (rendered once, shared by the
    /// knobs whose setting equals it).
    pub is_baseline: bool,
    pub time: Duration,
    pub error: ImageError,
    pub image: Arc<Image>,
    /// NaN or infinite samples the film replaced by black.
    pub bad_samples: u64,
    /// AD requests that fell back to finite differences.
    pub ad_fallback_batches: u64,
}

/// The measured settings of one knob, or why it was skipped.
#[derive(Clone, Debug)]
pub struct KnobResult {
    pub knob: &'static Knob,
    pub outcome: KnobOutcome,
}

#[derive(Clone, Debug)]
pub enum KnobOutcome {
    Measured(Vec<MeasuredRender>),
    Skipped(&'static str),
}

impl std::fmt::Debug for Knob {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Knob").field("name", &self.name).finish()
    }
}

/// Everything a study measured.
#[derive(Clone, Debug)]
pub struct TradeoffRun {
    pub scene_name: String,
    pub width: u32,
    pub height: u32,
    pub reference_setup: RenderSetup,
    pub reference_time: Duration,
    pub reference_image: Arc<Image>,
    pub baseline_setup: RenderSetup,
    pub baseline_time: Duration,
    pub features: SceneFeatures,
    pub knobs: Vec<KnobResult>,
    /// Worker threads used (rayon's count when not given).
    pub threads: usize,
    pub repeats: u32,
    /// Distinct renders made (the reference and baseline included).
    pub render_count: usize,
}

/// Why a study could not run.
#[derive(Debug)]
pub enum TradeoffError {
    /// A `--knobs` name that is not in [`KNOBS`].
    UnknownKnob(String),
    Scene(SceneError),
    Texture(String),
    Render(RenderError),
    Metrics(MetricsError),
    MissingFile(PathBuf),
}

impl std::fmt::Display for TradeoffError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TradeoffError::UnknownKnob(name) => {
                write!(f, "unknown knob `{name}`; the knobs are: {}", knob_names())
            }
            TradeoffError::Scene(error) => write!(f, "{error}"),
            TradeoffError::Texture(message) => write!(f, "{message}"),
            TradeoffError::Render(error) => write!(f, "{error}"),
            TradeoffError::Metrics(error) => write!(f, "{error}"),
            TradeoffError::MissingFile(path) => write!(f, "{}: no such file", path.display()),
        }
    }
}

impl std::error::Error for TradeoffError {}

/// Reported before each render starts.
#[derive(Clone, Debug)]
pub struct ProgressEvent {
    /// 0-based index of the render about to start.
    pub render_index: usize,
    pub render_count: usize,
    /// `reference`, `baseline`, or `knob=setting`.
    pub label: String,
    /// Estimated work finished and in all, in units of one sample per
    /// pixel per render (f64 textures counted twice), so an ETA is not
    /// thrown off by the expensive reference coming first.
    pub work_done: u64,
    pub work_total: u64,
}

/// A render's estimated cost in [`ProgressEvent`] work units.
fn estimated_work(setup: &RenderSetup) -> u64 {
    let precision_factor = match setup.quality.texture.precision {
        Precision::F32 => 1,
        Precision::F64 => 2,
    };
    u64::from(setup.samples_per_pixel) * precision_factor
}

/// A texture compiler that records which `.texl` textures a scene loads,
/// so their IR can be inspected for the features the knobs need.
struct RecordingCompiler<'a> {
    inner: &'a dyn TextureCompiler,
    requests: Mutex<Vec<(PathBuf, Option<String>)>>,
}

impl TextureCompiler for RecordingCompiler<'_> {
    fn compile(&self, request: &TextureRequest) -> Result<Arc<dyn SurfaceTexture>, String> {
        if let Ok(mut requests) = self.requests.lock() {
            requests.push((
                request.source_path.to_path_buf(),
                request.texture_name.map(str::to_string),
            ));
        }
        self.inner.compile(request)
    }

    fn image_mip_mapping(&self) -> bool {
        self.inner.image_mip_mapping()
    }
}

/// Loads the scene for `setup` (through [`super::quality`]: the `.texl`
/// compiler for its texture quality, the mip-mapping and bump overrides),
/// and what it contains.
pub fn load_scene_for_setup(
    source: &SceneSource,
    setup: &RenderSetup,
) -> Result<(Scene, SceneFeatures), TradeoffError> {
    let compiler = setup.quality.texture_compiler();
    let recorder = RecordingCompiler {
        inner: &compiler,
        requests: Mutex::new(Vec::new()),
    };
    let (scene, image_material_names) = match source {
        SceneSource::SceneFile(path) => {
            if !path.is_file() {
                return Err(TradeoffError::MissingFile(path.clone()));
            }
            let scene = load_scene_with_quality(path, &recorder, &setup.quality)
                .map_err(TradeoffError::Scene)?;
            (scene, image_materials_in_scene_file(path))
        }
        SceneSource::Texture { path, object } => {
            if !path.is_file() {
                return Err(TradeoffError::MissingFile(path.clone()));
            }
            let scene =
                default_scene_with_quality(path, None, &BTreeMap::new(), *object, &setup.quality)
                    .map_err(TradeoffError::Texture)?;
            if let Ok(mut requests) = recorder.requests.lock() {
                requests.push((path.clone(), None));
            }
            (scene, Vec::new())
        }
    };
    let requests = recorder
        .requests
        .into_inner()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    let features = scene_features(&scene, &requests, &image_material_names);
    Ok((scene, features))
}

/// Names of the materials whose texture is an `image`, read from the scene
/// file's TOML (the loaded scene holds them as opaque `SurfaceTexture`s).
fn image_materials_in_scene_file(path: &Path) -> Vec<String> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Vec::new();
    };
    let Ok(table) = text.parse::<toml::Table>() else {
        return Vec::new();
    };
    let Some(materials) = table.get("materials").and_then(toml::Value::as_table) else {
        return Vec::new();
    };
    materials
        .iter()
        .filter(|(_, material)| {
            material
                .get("texture")
                .and_then(|texture| texture.get("image"))
                .is_some()
        })
        .map(|(name, _)| name.clone())
        .collect()
}

fn scene_features(
    scene: &Scene,
    texl_requests: &[(PathBuf, Option<String>)],
    image_material_names: &[String],
) -> SceneFeatures {
    let mut features = SceneFeatures::default();
    for (path, texture_name) in texl_requests {
        features.vm_textures += 1;
        let Ok(source) = std::fs::read_to_string(path) else {
            continue;
        };
        let file_name = path.to_string_lossy();
        let Ok(compiled) = crate::vm::compile_source(
            &file_name,
            &source,
            &crate::syntax::source::FileSystemLoader,
            texture_name.as_deref(),
        ) else {
            continue;
        };
        let ir = compiled.texture.ir();
        features.noise_calls += ir.count_calls(Intrinsic::is_noise);
        features.band_limited_calls += ir.count_calls(|intrinsic| {
            matches!(
                intrinsic,
                Intrinsic::Turbulence3Band { .. }
                    | Intrinsic::Fbm3Band { .. }
                    | Intrinsic::Turbulence4Band { .. }
                    | Intrinsic::Fbm4Band { .. }
            )
        });
        features.fractal_calls += ir.count_calls(|intrinsic| {
            matches!(
                intrinsic,
                Intrinsic::Turbulence3 { .. }
                    | Intrinsic::Fbm3 { .. }
                    | Intrinsic::Turbulence4 { .. }
                    | Intrinsic::Fbm4 { .. }
                    | Intrinsic::Turbulence3Band { .. }
                    | Intrinsic::Fbm3Band { .. }
                    | Intrinsic::Turbulence4Band { .. }
                    | Intrinsic::Fbm4Band { .. }
            )
        });
    }
    let mut used_materials: Vec<usize> = scene
        .objects
        .iter()
        .map(|object| object.material_index)
        .collect();
    used_materials.sort_unstable();
    used_materials.dedup();
    for &material_index in &used_materials {
        let Some(material) = scene.materials.get(material_index) else {
            continue;
        };
        if material.texture.is_some()
            && material.bindings.bump.is_some()
            && material.bump.scale != 0.0
        {
            features.bumped_materials += 1;
        }
        if material.texture.is_some() && image_material_names.contains(&material.name) {
            features.image_materials += 1;
        }
    }
    features
}

/// The knobs to vary: all, or those named, in the order named.
fn selected_knobs(names: Option<&[String]>) -> Result<Vec<&'static Knob>, TradeoffError> {
    match names {
        None => Ok(KNOBS.iter().collect()),
        Some(names) => names
            .iter()
            .map(|name| {
                knob_by_name(name.trim()).ok_or_else(|| TradeoffError::UnknownKnob(name.clone()))
            })
            .collect(),
    }
}

/// A knob's settings with the setup each gives, or why it is skipped.
type KnobPlan = Result<Vec<(&'static KnobSetting, RenderSetup)>, &'static str>;

/// One finished render.
struct Rendered {
    image: Arc<Image>,
    time: Duration,
    bad_samples: u64,
    ad_fallback_batches: u64,
}

/// Renders `setup` `repeats` times (the same image each time: the renderer
/// is deterministic) and keeps the fastest.
fn render_setup(
    options: &TradeoffOptions,
    setup: &RenderSetup,
    repeats: u32,
) -> Result<(Rendered, SceneFeatures), TradeoffError> {
    let (scene, features) = load_scene_for_setup(&options.source, setup)?;
    let render_options = RenderOptions {
        width: options.size.map(|(width, _)| width),
        height: options.size.map(|(_, height)| height),
        samples_per_pixel: Some(setup.samples_per_pixel),
        mode: setup.mode,
        threads: options.threads,
        ..RenderOptions::default()
    };
    let mut fastest: Option<Rendered> = None;
    for _ in 0..repeats.max(1) {
        let output = render_scene(&scene, &render_options).map_err(TradeoffError::Render)?;
        let stats = &output.stats;
        let rendered = Rendered {
            time: stats.elapsed,
            bad_samples: stats.nan_samples + stats.infinite_samples,
            ad_fallback_batches: stats.bump.ad_fallback_batches,
            image: Arc::new(output.image),
        };
        if fastest
            .as_ref()
            .is_none_or(|best| rendered.time < best.time)
        {
            fastest = Some(rendered);
        }
    }
    Ok((fastest.expect("at least one repeat"), features))
}

/// Runs the study: the reference, the baseline, then each knob's settings.
/// `progress` is told before every render.
pub fn run_tradeoff(
    options: &TradeoffOptions,
    progress: &dyn Fn(&ProgressEvent),
) -> Result<TradeoffRun, TradeoffError> {
    let knobs = selected_knobs(options.knobs.as_deref())?;
    let reference_setup = RenderSetup::reference(options.reference_spp);
    let baseline_setup = RenderSetup::baseline(options.baseline_spp);

    // Which knobs apply is known from one load of the scene.
    let (probe_scene, features) = load_scene_for_setup(&options.source, &baseline_setup)?;
    let (width, height, _) = super::trace::resolve_settings(
        &probe_scene,
        &RenderOptions {
            width: options.size.map(|(width, _)| width),
            height: options.size.map(|(_, height)| height),
            ..RenderOptions::default()
        },
    )
    .map_err(TradeoffError::Render)?;
    drop(probe_scene);

    // The plan: every distinct setup to render, each knob's settings.
    let mut plans: Vec<(&'static Knob, KnobPlan)> = Vec::new();
    for knob in knobs {
        let plan = match knob.needs.unmet(&features) {
            Some(reason) => Err(reason),
            None => Ok(knob
                .settings
                .iter()
                .filter(|setting| setting.in_quick || !options.quick)
                .map(|setting| {
                    let mut setup = baseline_setup;
                    (setting.apply)(&mut setup);
                    (setting, setup)
                })
                .collect()),
        };
        plans.push((knob, plan));
    }
    let knob_setups: Vec<RenderSetup> = plans
        .iter()
        .filter_map(|(_, plan)| plan.as_ref().ok())
        .flatten()
        .map(|(_, setup)| *setup)
        .filter(|setup| *setup != baseline_setup)
        .collect();
    let render_count = 2 + knob_setups.len();
    let work_total = estimated_work(&reference_setup)
        + estimated_work(&baseline_setup)
        + knob_setups.iter().map(estimated_work).sum::<u64>();
    let mut render_index = 0;
    let mut work_done = 0;
    let mut announce = |label: String, setup: &RenderSetup| {
        progress(&ProgressEvent {
            render_index,
            render_count,
            label,
            work_done,
            work_total,
        });
        render_index += 1;
        work_done += estimated_work(setup);
    };

    announce("reference".to_string(), &reference_setup);
    // The reference is rendered once: its time is only context, and it is
    // the most expensive render of the study.
    let (reference, _) = render_setup(options, &reference_setup, 1)?;
    announce("baseline".to_string(), &baseline_setup);
    let (baseline, _) = render_setup(options, &baseline_setup, options.repeats)?;
    let baseline_error =
        compare_images(&reference.image, &baseline.image).map_err(TradeoffError::Metrics)?;

    let mut knob_results = Vec::new();
    for (knob, plan) in plans {
        let outcome = match plan {
            Err(reason) => KnobOutcome::Skipped(reason),
            Ok(settings) => {
                let mut measured = Vec::new();
                for (setting, setup) in settings {
                    let is_baseline = setup == baseline_setup;
                    let (rendered, error) = if is_baseline {
                        let shared = Rendered {
                            image: Arc::clone(&baseline.image),
                            time: baseline.time,
                            bad_samples: baseline.bad_samples,
                            ad_fallback_batches: baseline.ad_fallback_batches,
                        };
                        (shared, baseline_error)
                    } else {
                        announce(format!("{}={}", knob.name, setting.label), &setup);
                        let (rendered, _) = render_setup(options, &setup, options.repeats)?;
                        let error = compare_images(&reference.image, &rendered.image)
                            .map_err(TradeoffError::Metrics)?;
                        (rendered, error)
                    };
                    measured.push(MeasuredRender {
                        knob: knob.name,
                        label: setting.label,
                        setup,
                        is_baseline,
                        time: rendered.time,
                        error,
                        image: rendered.image,
                        bad_samples: rendered.bad_samples,
                        ad_fallback_batches: rendered.ad_fallback_batches,
                    });
                }
                KnobOutcome::Measured(measured)
            }
        };
        knob_results.push(KnobResult { knob, outcome });
    }

    Ok(TradeoffRun {
        scene_name: options.source.stem(),
        width,
        height,
        reference_setup,
        reference_time: reference.time,
        reference_image: reference.image,
        baseline_setup,
        baseline_time: baseline.time,
        features,
        knobs: knob_results,
        threads: options.threads.unwrap_or_else(rayon::current_num_threads),
        repeats: options.repeats.max(1),
        render_count,
    })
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

    #[test]
    fn unknown_knob_names_list_the_known_ones() {
        let error = selected_knobs(Some(&["spp".to_string(), "sharpness".to_string()]))
            .unwrap_err()
            .to_string();
        assert!(error.contains("`sharpness`"), "{error}");
        assert!(error.contains("spp, band-limit"), "{error}");
    }

    #[test]
    fn needs_are_met_only_by_the_matching_feature() {
        let none = SceneFeatures::default();
        assert_eq!(SceneNeed::Nothing.unmet(&none), None);
        assert!(SceneNeed::Bump.unmet(&none).is_some());
        let bumped = SceneFeatures {
            bumped_materials: 1,
            ..SceneFeatures::default()
        };
        assert_eq!(SceneNeed::Bump.unmet(&bumped), None);
        assert!(SceneNeed::ImageTexture.unmet(&bumped).is_some());
    }
}
