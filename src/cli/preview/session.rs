//! The preview's render session, one thread off the request threads: on a
//! save it checks and compiles the script (publishing the diagnostics of
//! `texl check` and keeping the last good image when it fails), on a
//! control change it specialises the compiled textures on the new values
//! (no recompiling), and renders in passes — a fast coarse one, then the
//! chosen quality — pushing each to the pages. A newer request cancels the
//! render in flight (`RenderOptions::cancel`).

use super::state::{Controls, Frame, ProbeTarget, RenderRequest, Shared, View};
use crate::cli::quality_args::{QualityArgs, QualityPresetArg};
use crate::cli::watcher::{SourceWatcher, scene_files};
use base64::Engine;
use clap::ValueEnum;
use serde_json::json;
use std::collections::{BTreeMap, HashMap};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Receiver;
use std::sync::{Arc, Mutex};
use std::time::Instant;
use texl::render::film::Image;
use texl::render::scene::default_scene::{DefaultObject, default_scene};
use texl::render::shading::SurfaceTexture;
use texl::render::studies::quality::{RenderQuality, load_scene_with_quality};
use texl::render::studies::slice::{SliceOutput, SliceSettings, render_slice};
use texl::render::texturing::texl::{TextureQuality, VmTexture};
use texl::render::{
    ParameterValue, RenderError, RenderOptions, Scene, TextureFactory, TextureRequest, render_scene,
};
use texl::syntax::SourceFile;

/// One pass of a lit render: the image scaled by `scale` per side, at
/// `samples_per_pixel` (`None`: the quality preset's).
struct Pass {
    scale: f32,
    samples_per_pixel: Option<u32>,
}

/// The passes after every change: a sixteenth of the pixels at one sample
/// each (the first frame's latency goal is 150 ms p95 on two cores; a
/// quarter of the pixels took 150 ms p50 to render alone on marble,
/// `benches/preview_latency.rs`), a quarter, then the chosen quality.
const PASSES: [Pass; 3] = [
    Pass {
        scale: 0.25,
        samples_per_pixel: Some(1),
    },
    Pass {
        scale: 0.5,
        samples_per_pixel: Some(1),
    },
    Pass {
        scale: 1.0,
        samples_per_pixel: None,
    },
];

/// What the session is started with (the command line's choices).
pub struct SessionSettings {
    pub quality: QualityArgs,
}

/// A scene's `.texl` texture: its file and texture name.
type SceneTextureKey = (PathBuf, Option<String>);

/// The script's textures as last compiled, before any parameter values.
struct Build {
    /// In declaration order.
    textures: Vec<(String, Arc<VmTexture>)>,
    /// The checked program's files, to show a slice's runtime error.
    files: Vec<SourceFile>,
    quality: TextureQuality,
    /// Scene mode: other `.texl` files the scene names, compiled once.
    scene_textures: Mutex<HashMap<SceneTextureKey, Arc<VmTexture>>>,
}

impl Build {
    /// The texture `name` (the last one when `None` or unknown).
    fn texture(&self, name: Option<&str>) -> Option<&Arc<VmTexture>> {
        name.and_then(|name| {
            self.textures
                .iter()
                .find(|(texture, _)| texture == name)
                .map(|(_, texture)| texture)
        })
        .or_else(|| self.textures.last().map(|(_, texture)| texture))
    }
}

/// Runs until the request queue closes.
pub fn run_session(
    shared: Arc<Shared>,
    requests: Receiver<RenderRequest>,
    watcher: Arc<SourceWatcher>,
    settings: SessionSettings,
) {
    let mut build: Option<Build> = None;
    // The diagnostics of the files as they are now, when they fail.
    let mut broken: Option<String> = None;
    let mut generation: u64 = 0;
    while let Ok(first) = requests.recv() {
        let (cancel, queued) = shared.requests.arm(&requests);
        let files_changed = std::iter::once(first)
            .chain(queued)
            .any(|request| request == RenderRequest::FilesChanged);
        let controls = shared
            .controls
            .lock()
            .map(|controls| controls.clone())
            .unwrap_or_else(|poisoned| poisoned.into_inner().clone());
        let (quality, preset_spp) = resolve_quality(&settings.quality, &controls.quality);
        let quality_changed = build
            .as_ref()
            .is_some_and(|build| build.quality != quality.texture);
        if files_changed || quality_changed || build.is_none() {
            generation += 1;
            match compile(&shared, &watcher, &quality) {
                Ok(new_build) => {
                    build = Some(new_build);
                    broken = None;
                }
                Err(text) => {
                    publish_diagnostics(&shared, generation, "compile", &text);
                    broken = Some(text);
                    continue;
                }
            }
        }
        if let Some(text) = &broken {
            // A control moved while the script is broken: the last good
            // image and the diagnostics stay.
            publish_diagnostics(&shared, generation, "compile", text);
            continue;
        }
        if let Some(build) = &build {
            render_passes(
                &shared, build, &controls, &quality, preset_spp, &cancel, generation,
            );
        }
    }
}

/// The page's preset over the command line's quality flags.
fn resolve_quality(args: &QualityArgs, preset: &str) -> (RenderQuality, Option<u32>) {
    let mut args = args.clone();
    if let Ok(preset) = QualityPresetArg::from_str(preset, true) {
        args.quality = Some(preset);
    }
    args.resolve()
}

/// Check the script (watching what it imports), compile each of its
/// textures and publish their parameters. `Err` is the text to show.
fn compile(
    shared: &Shared,
    watcher: &SourceWatcher,
    quality: &RenderQuality,
) -> Result<Build, String> {
    let script = &shared.script;
    let name = script.to_string_lossy().into_owned();
    let mut watched = vec![script.clone()];
    if let Some(scene) = &shared.scene {
        watched.extend(scene_files(scene));
    }
    let source = texl::files::read_text_bounded(script, texl::files::InputKind::Script);
    let checked = match &source {
        Ok(source) => texl::check::check_source(&name, source, &texl::check::FileSystemLoader),
        Err(error) => {
            let _ = watcher.watch(watched.iter().map(PathBuf::as_path));
            return Err(format!("error: cannot read {error}\n"));
        }
    };
    let files = match &checked {
        Ok(program) => &program.files,
        Err(diagnostics) => &diagnostics.files,
    };
    watched.extend(
        files
            .iter()
            .filter(|file| file.name != texl::syntax::source::PRELUDE_NAME)
            .map(|file| PathBuf::from(&file.name)),
    );
    if let Err(message) = watcher.watch(watched.iter().map(PathBuf::as_path)) {
        eprintln!("warning: {message}");
    }
    let program = checked.map_err(|diagnostics| diagnostics.render(false))?;
    let mut textures = Vec::new();
    for &id in &program.textures {
        let texture_name = program.function(id).name.clone();
        let texture = VmTexture::compile_file_with_quality(
            script,
            Some(&texture_name),
            std::iter::empty(),
            &quality.texture,
        )?;
        textures.push((texture_name, Arc::new(texture)));
    }
    if textures.is_empty() {
        return Err(format!("error: {name} declares no texture\n"));
    }
    // The same document as `texl params --json`.
    let interface = texl::check::interface::script_interface(&name, &program);
    let document = serde_json::to_string(&interface).map_err(|error| error.to_string())?;
    if let Ok(mut params) = shared.params_json.lock() {
        *params = Some(document.clone());
    }
    if let Ok(mut names) = shared.texture_names.lock() {
        *names = textures.iter().map(|(name, _)| name.clone()).collect();
    }
    shared.events.publish("params", &document);
    Ok(Build {
        textures,
        files: program.files,
        quality: quality.texture,
        scene_textures: Mutex::new(HashMap::new()),
    })
}

fn publish_diagnostics(shared: &Shared, generation: u64, kind: &str, text: &str) {
    let data = json!({ "generation": generation, "kind": kind, "text": text });
    shared.events.publish("diagnostics", &data.to_string());
}

/// The controls' parameter values that `texture` takes (others, left over
/// from an older version of the script, are dropped).
fn parameter_values(texture: &VmTexture, controls: &Controls) -> Vec<(String, ParameterValue)> {
    let Some(compiled) = texture.compiled() else {
        return Vec::new();
    };
    controls
        .parameters
        .iter()
        .filter(|(name, _)| compiled.params().iter().any(|p| &p.name == *name))
        .filter_map(|(name, value)| Some((name.clone(), json_parameter(value)?)))
        .collect()
}

/// A control's JSON value as a parameter value (`None` for anything else).
pub fn json_parameter(value: &serde_json::Value) -> Option<ParameterValue> {
    match value {
        serde_json::Value::Bool(flag) => Some(ParameterValue::Bool(*flag)),
        // A mode's choice, by name (the page's `<select>`).
        serde_json::Value::String(choice) => Some(ParameterValue::Text(choice.clone())),
        serde_json::Value::Number(number) => {
            let value = number.as_f64()?;
            value.is_finite().then_some(ParameterValue::Float(value))
        }
        serde_json::Value::Array(components) if (2..=4).contains(&components.len()) => {
            let values: Option<Vec<f64>> = components
                .iter()
                .map(|c| c.as_f64().filter(|v| v.is_finite()))
                .collect();
            values.map(ParameterValue::Vector)
        }
        _ => None,
    }
}

/// The scene-file mode's texture factory: the previewed script's textures
/// come from the build with the controls' values over the scene's; other
/// `.texl` files are compiled once per build.
struct PreviewFactory<'a> {
    build: &'a Build,
    script: PathBuf,
    controls: &'a Controls,
    quality: &'a RenderQuality,
}

impl TextureFactory for PreviewFactory<'_> {
    fn compile(&self, request: &TextureRequest) -> Result<Arc<dyn SurfaceTexture>, String> {
        let path = std::path::absolute(request.source_path).unwrap_or_default();
        let mut values: BTreeMap<String, ParameterValue> = request.parameters.clone();
        let base = if path == self.script {
            let base = self
                .build
                .texture(request.texture_name)
                .ok_or("the script has no texture")?;
            values.extend(parameter_values(base, self.controls));
            Arc::clone(base)
        } else {
            let key = (path, request.texture_name.map(str::to_string));
            let mut cache = self
                .build
                .scene_textures
                .lock()
                .map_err(|_| "texture cache failed")?;
            match cache.get(&key) {
                Some(texture) => Arc::clone(texture),
                None => {
                    let texture = Arc::new(VmTexture::compile_file_with_quality(
                        request.source_path,
                        request.texture_name,
                        std::iter::empty(),
                        &self.quality.texture,
                    )?);
                    cache.insert(key, Arc::clone(&texture));
                    texture
                }
            }
        };
        Ok(Arc::new(base.with_parameters(
            values.iter().map(|(name, value)| (name.as_str(), value)),
        )?))
    }

    fn image_mip_mapping(&self) -> bool {
        self.quality.mip_mapping
    }
}

/// The scene the controls ask for.
fn scene_for(
    shared: &Shared,
    build: &Build,
    controls: &Controls,
    quality: &RenderQuality,
) -> Result<Scene, (&'static str, String)> {
    if let Some(scene_path) = &shared.scene {
        let factory = PreviewFactory {
            build,
            script: std::path::absolute(&shared.script).unwrap_or_default(),
            controls,
            quality,
        };
        return load_scene_with_quality(scene_path, &factory, quality)
            .map_err(|error| ("scene", format!("error: {error}\n")));
    }
    let base = build
        .texture(controls.texture.as_deref())
        .ok_or(("compile", "the script has no texture\n".to_string()))?;
    let values = parameter_values(base, controls);
    let texture = base
        .with_parameters(values.iter().map(|(name, value)| (name.as_str(), value)))
        .map_err(|text| ("parameters", format!("error: {text}\n")))?;
    let object = DefaultObject::from_name(&controls.object).unwrap_or_default();
    let mut scene = default_scene(Arc::new(texture), object);
    quality.apply_to_scene(&mut scene);
    Ok(scene)
}

#[allow(clippy::too_many_arguments)]
fn render_passes(
    shared: &Shared,
    build: &Build,
    controls: &Controls,
    quality: &RenderQuality,
    preset_spp: Option<u32>,
    cancel: &Arc<AtomicBool>,
    generation: u64,
) {
    let (width, height) = shared.size;
    if controls.view == View::Slice {
        render_slice_frame(shared, build, controls, generation);
        return;
    }
    let scene = match scene_for(shared, build, controls, quality) {
        Ok(scene) => Arc::new(scene),
        Err((kind, text)) => {
            publish_diagnostics(shared, generation, kind, &text);
            return;
        }
    };
    for (index, pass) in PASSES.iter().enumerate() {
        if cancel.load(Ordering::Relaxed) {
            return;
        }
        let refined = index + 1 == PASSES.len();
        let pass_width = ((width as f32 * pass.scale).round() as u32).max(1);
        let pass_height = ((height as f32 * pass.scale).round() as u32).max(1);
        let options = RenderOptions {
            width: Some(pass_width),
            height: Some(pass_height),
            samples_per_pixel: pass.samples_per_pixel.or(preset_spp),
            time: Some(controls.time),
            cancel: Some(Arc::clone(cancel)),
            // The page shows a runtime error's line over the frame it
            // spoiled, so the frame is wanted even then.
            keep_going: true,
            ..RenderOptions::default()
        };
        let start = Instant::now();
        let output = match render_scene(&scene, &options) {
            Ok(output) => output,
            Err(RenderError::Cancelled) => return,
            Err(error) => {
                publish_diagnostics(shared, generation, "render", &format!("error: {error}\n"));
                return;
            }
        };
        let stats = &output.stats;
        let problems = crate::cli::render::non_finite_warnings(
            scene.runtime_error().as_ref(),
            stats.nan_samples,
            stats.infinite_samples,
        );
        // Set before the frame is pushed, so a page that saw the refined
        // frame can probe it.
        if refined && let Ok(mut target) = shared.probe_target.lock() {
            *target = Some(ProbeTarget {
                scene: Arc::clone(&scene),
                options: RenderOptions {
                    cancel: None,
                    ..options.clone()
                },
            });
        }
        publish_frame(
            shared,
            FrameEvent {
                image: output.image,
                controls,
                generation,
                pass: index,
                refined,
                samples_per_pixel: stats.samples_per_pixel,
                millis: start.elapsed().as_secs_f64() * 1e3,
                problems: &problems,
            },
        );
    }
}

fn render_slice_frame(shared: &Shared, build: &Build, controls: &Controls, generation: u64) {
    let (width, height) = shared.size;
    if let Ok(mut target) = shared.probe_target.lock() {
        *target = None;
    }
    let Some(base) = build.texture(controls.texture.as_deref()) else {
        return;
    };
    let values = parameter_values(base, controls);
    let texture = match base.with_parameters(values.iter().map(|(n, v)| (n.as_str(), v))) {
        Ok(texture) => texture,
        Err(text) => {
            publish_diagnostics(
                shared,
                generation,
                "parameters",
                &format!("error: {text}\n"),
            );
            return;
        }
    };
    let program = texture.program();
    let output = match SliceOutput::choose(program, None) {
        Ok((_, output)) => output,
        Err(text) => {
            publish_diagnostics(shared, generation, "render", &format!("error: {text}\n"));
            return;
        }
    };
    let settings = SliceSettings {
        width,
        height,
        time: f64::from(controls.time),
        ..SliceSettings::default()
    };
    let start = Instant::now();
    match render_slice(program, output, &settings, None) {
        Ok(slice) => publish_frame(
            shared,
            FrameEvent {
                image: slice.image,
                controls,
                generation,
                pass: 0,
                refined: true,
                samples_per_pixel: 1,
                millis: start.elapsed().as_secs_f64() * 1e3,
                problems: &crate::cli::render::non_finite_warnings(
                    None,
                    slice.nan_samples,
                    slice.infinite_samples,
                ),
            },
        ),
        Err(texl::render::studies::slice::SliceError::Runtime(error)) => {
            publish_diagnostics(shared, generation, "runtime", &error.render(&build.files));
        }
        Err(error) => {
            publish_diagnostics(shared, generation, "render", &format!("error: {error}\n"));
        }
    }
}

struct FrameEvent<'a> {
    image: Image,
    controls: &'a Controls,
    generation: u64,
    pass: usize,
    refined: bool,
    samples_per_pixel: u32,
    millis: f64,
    problems: &'a str,
}

/// Encodes the frame as PNG, pushes it to the pages and keeps it for saving.
fn publish_frame(shared: &Shared, frame: FrameEvent) {
    let png = match encode_png(&frame.image) {
        Ok(png) => png,
        Err(text) => {
            publish_diagnostics(shared, frame.generation, "render", &text);
            return;
        }
    };
    let data = json!({
        "generation": frame.generation,
        "pass": frame.pass,
        "refined": frame.refined,
        "width": frame.image.width,
        "height": frame.image.height,
        "full_width": shared.size.0,
        "full_height": shared.size.1,
        "spp": frame.samples_per_pixel,
        "millis": (frame.millis * 10.0).round() / 10.0,
        "problems": frame.problems,
        "png": base64::engine::general_purpose::STANDARD.encode(png),
    });
    if let Ok(mut last) = shared.last_frame.lock() {
        *last = Some(Frame {
            image: frame.image,
            controls: frame.controls.clone(),
            samples_per_pixel: frame.samples_per_pixel,
            refined: frame.refined,
        });
    }
    shared.events.publish("frame", &data.to_string());
}

/// 8-bit sRGB PNG, fast compression (it only travels over loopback).
fn encode_png(image: &Image) -> Result<Vec<u8>, String> {
    use image::ImageEncoder;
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    let mut bytes = Vec::new();
    PngEncoder::new_with_quality(&mut bytes, CompressionType::Fast, FilterType::Sub)
        .write_image(
            &image.to_srgb8(),
            image.width,
            image.height,
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|error| format!("error: cannot encode the frame: {error}\n"))?;
    Ok(bytes)
}
