//! One study: load the scene once to see which knobs apply, render the
//! reference and the baseline, then each applicable knob's settings, timing
//! every render and measuring its error against the reference.

use super::features::{FeatureRecorder, SceneFeatures, image_materials_in_scene_file};
use super::knobs::{KNOBS, Knob, KnobSetting, RenderSetup, knob_by_name, knob_names};
use crate::render::film::Image;
use crate::render::integrate::adaptive::{
    AdaptiveError, AdaptiveOptions, ErrorTarget, render_progressive,
};
use crate::render::integrate::options::{RenderError, RenderOptions, resolve_settings};
use crate::render::integrate::render_scene;
use crate::render::scene::default_scene::DefaultObject;
use crate::render::scene::description::Scene;
use crate::render::scene::file::error::SceneError;
use crate::render::studies::metrics::{ImageError, MetricsError, compare_images};
use crate::render::studies::quality::{default_scene_with_factory, load_scene_with_quality};
use crate::render::texturing::factory::ParameterValue;
use crate::render::texturing::texl::Precision;
use std::collections::BTreeMap;
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

/// What is rendered: a scene file, or a `.texl` texture on the built-in scene.
#[derive(Clone, Debug, PartialEq)]
pub enum SceneSource {
    SceneFile(PathBuf),
    Texture {
        path: PathBuf,
        object: DefaultObject,
        /// Which texture of a file that defines several (`None`: its only one).
        texture_name: Option<String>,
        /// The texture's parameters (`--set`), bound before every render.
        parameters: BTreeMap<String, ParameterValue>,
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
    /// Samples per pixel, mean over the pixels, of a render to a target
    /// (`None`: a fixed count, `setup.samples_per_pixel`).
    pub mean_spp: Option<f64>,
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
    Adaptive(AdaptiveError),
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
            TradeoffError::Adaptive(error) => write!(f, "{error}"),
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

/// What a render to a target is counted as in [`ProgressEvent`] work: its
/// sample count is known only once it has finished (12–60 mean spp on
/// the examples at 35–50 dB targets).
const ESTIMATED_TARGET_SPP: u32 = 32;

/// A render's estimated cost in [`ProgressEvent`] work units.
fn estimated_work(setup: &RenderSetup) -> u64 {
    let precision_factor = match setup.quality.texture.precision {
        Precision::F32 => 1,
        Precision::F64 => 2,
    };
    let samples = match setup.target_psnr {
        None => setup.samples_per_pixel,
        Some(_) => ESTIMATED_TARGET_SPP,
    };
    u64::from(samples) * precision_factor
}

/// Loads the scene for `setup` (through `studies::quality`: the `.texl`
/// factory for its texture quality, the mip-mapping and bump overrides),
/// and what it contains, as compiled under `setup`'s quality (the study
/// decides which knobs apply from the baseline's, the language's defaults).
pub fn load_scene_for_setup(
    source: &SceneSource,
    setup: &RenderSetup,
) -> Result<(Scene, SceneFeatures), TradeoffError> {
    let recorder = FeatureRecorder::new(setup.quality.texture_factory());
    let (scene, image_material_names) = match source {
        SceneSource::SceneFile(path) => {
            if !path.is_file() {
                return Err(TradeoffError::MissingFile(path.clone()));
            }
            let scene = load_scene_with_quality(path, &recorder, &setup.quality)
                .map_err(TradeoffError::Scene)?;
            (scene, image_materials_in_scene_file(path))
        }
        SceneSource::Texture {
            path,
            object,
            texture_name,
            parameters,
        } => {
            if !path.is_file() {
                return Err(TradeoffError::MissingFile(path.clone()));
            }
            let scene = default_scene_with_factory(
                &recorder,
                path,
                texture_name.as_deref(),
                parameters,
                *object,
                &setup.quality,
            )
            .map_err(TradeoffError::Texture)?;
            (scene, Vec::new())
        }
    };
    let features = recorder.scene_features(&scene, &image_material_names);
    Ok((scene, features))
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
    mean_spp: Option<f64>,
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
        let (image, stats, mean_spp) = match setup.target_psnr {
            None => {
                let output =
                    render_scene(&scene, &render_options).map_err(TradeoffError::Render)?;
                (output.image, output.stats, None)
            }
            Some(psnr_db) => {
                let adaptive = AdaptiveOptions {
                    target: Some(ErrorTarget::Psnr(psnr_db)),
                    max_spp: setup.samples_per_pixel,
                    ..AdaptiveOptions::default()
                };
                let output = render_progressive(&scene, &render_options, &adaptive, &mut |_| {
                    ControlFlow::Continue(())
                })
                .map_err(TradeoffError::Adaptive)?;
                (output.image, output.stats, Some(output.estimate.mean_spp))
            }
        };
        let rendered = Rendered {
            time: stats.elapsed,
            bad_samples: stats.nan_samples + stats.infinite_samples,
            ad_fallback_batches: stats.bump.ad_fallback_batches,
            image: Arc::new(image),
            mean_spp,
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
    let (width, height, _) = resolve_settings(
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
                            mean_spp: None,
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
                        mean_spp: rendered.mean_spp,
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
    fn unknown_knob_names_list_the_known_ones() {
        let error = selected_knobs(Some(&["spp".to_string(), "sharpness".to_string()]))
            .unwrap_err()
            .to_string();
        assert!(error.contains("`sharpness`"), "{error}");
        assert!(error.contains("spp, adaptive, band-limit"), "{error}");
    }
}
