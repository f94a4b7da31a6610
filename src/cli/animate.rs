//! `texl animate FILE.texl|--scene S.toml --frames N [--fps F] [--start T]
//! [--size WxH] [--spp N] [--set k=v]... -o flame.gif`: frames at
//! time = start + i / fps, written as an animated GIF or, when `-o`
//! contains a frame number (`%04d`, `%d`), a numbered PNG sequence. The frame loop and the writers
//! are `texl::render::studies::animate`; this file parses, picks the scene and
//! reports.
//!
//! On a render farm each task renders some frames (`--frames A..B`,
//! `--frame K`, `--frames auto/N`: frame K of N from the task index) into
//! one PNG sequence, and `--assemble DIR -o flame.gif` joins them,
//! naming any frame missing.
//!
//! The scene for a `.texl` file: a texture with an `opacity` output (a
//! flame, a cloud layer) is drawn self-luminous on a rectangle facing the
//! camera, sized from its `half_width` and `height` parameters when it has
//! them ([`billboard_scene`]); any other texture goes on the default scene
//! of `texl render` (a sphere on a ground plane, lit).

use clap::Args;
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use texl::render::scene::default_scene::{DefaultObject, default_scene};
use texl::render::studies::animate::{
    AnimationSettings, AnimationTarget, BILLBOARD_BACKGROUND, BillboardRectangle, billboard_scene,
    render_frames,
};
use texl::render::studies::quality::load_scene_with_quality;
use texl::render::texturing::texl::VmTexture;
use texl::render::{ParameterValue, RenderOptions, SurfaceTexture};

#[derive(Args, Debug)]
pub struct AnimateArgs {
    /// A .texl script, shown on a scene suited to it.
    #[arg(conflicts_with = "scene")]
    pub texture_file: Option<PathBuf>,
    /// A scene file (TOML) instead; its textures see the frame's time.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// The texture to show when the file declares several.
    #[arg(long, conflicts_with = "scene")]
    pub texture: Option<String>,
    /// Number of frames (0 to N-1); or A..B, the frames numbered A to B,
    /// both included, of a longer animation; or auto/N, the one frame of N
    /// a render farm's task index picks (TEXL_TASK_INDEX,
    /// SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX, the first set). Parts
    /// of an animation are written as a PNG sequence, each frame under its
    /// own number; --assemble joins them.
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "N|A..B|auto/N",
        value_parser = parse_frames,
        required_unless_present_any = ["frame", "assemble"],
        conflicts_with = "frame"
    )]
    pub frames: Option<FramesArg>,
    /// Only frame K (as --frames K..K).
    #[arg(long, value_name = "K")]
    pub frame: Option<u32>,
    /// Instead of rendering, join the numbered PNG frames in DIR (written
    /// by tasks that each rendered some frames) into the GIF -o, at
    /// --fps; with --frames, exactly those frames, otherwise every frame
    /// from the lowest number found to the highest. A missing frame fails
    /// (exit 1) and is named.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["texture_file", "scene", "frame"])]
    pub assemble: Option<PathBuf>,
    /// Frames per second: frame i is at time start + i / fps.
    #[arg(long, default_value_t = 12.0, allow_negative_numbers = true)]
    pub fps: f32,
    /// The time of the first frame.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub start: f32,
    /// Image size as WIDTHxHEIGHT, overriding the scene's.
    #[arg(long, value_parser = super::args::parse_size)]
    pub size: Option<(u32, u32)>,
    /// Samples per pixel, overriding the scene's.
    #[arg(long)]
    pub spp: Option<u32>,
    /// Worker threads (default: one per core; at most 1024).
    #[arg(long)]
    pub threads: Option<usize>,
    /// When a texture hits a runtime error, still write the frames, with
    /// those samples black, and say so. Without it the animation fails
    /// (exit 1) and leaves an existing GIF untouched.
    #[arg(long)]
    pub keep_going: bool,
    /// A texture parameter, name=value (a number, true/false, x,y,z, or a
    /// mode's choice by name).
    #[arg(
        long = "set",
        value_name = "NAME=VALUE",
        allow_hyphen_values = true,
        conflicts_with = "scene"
    )]
    pub set: Vec<String>,
    /// The background behind a billboard texture, as r,g,b (linear).
    #[arg(long, conflicts_with = "scene")]
    pub background: Option<String>,
    /// flame.gif, or a PNG sequence with one frame number, %d or %0Nd, such
    /// as frames/flame_%04d.png. Checked before rendering, like render's -o.
    #[arg(short = 'o', long, default_value = "animation.gif")]
    pub output: String,
    /// After the summary, print what each material's program costs and
    /// what the scene built (as `texl render --stats`).
    #[arg(long)]
    pub stats: bool,
    #[command(flatten)]
    pub quality: super::quality_args::QualityArgs,
    #[command(flatten)]
    pub adaptive: super::adaptive_args::AdaptiveArgs,
}

/// What `--frames` asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FramesArg {
    /// Frames 0 to N-1 (N as given: below 1 is refused later, with the
    /// settings' own message).
    Count(i64),
    /// Frames A to B, both included.
    Range(u32, u32),
    /// Frame K of N, K from the task index.
    Auto(u32),
}

fn parse_frames(text: &str) -> Result<FramesArg, String> {
    if let Some((first, last)) = text.split_once("..") {
        let number = |part: &str| {
            part.trim()
                .parse::<u32>()
                .map_err(|_| format!("`{text}`: `{part}` is not a frame number"))
        };
        let (first, last) = (number(first)?, number(last)?);
        if first > last {
            return Err(format!(
                "`{text}`: the range A..B runs from A up to B, both included"
            ));
        }
        return Ok(FramesArg::Range(first, last));
    }
    if text.contains('/') {
        let part = super::farm::parse_task_part(text)?;
        if part.index.is_some() {
            return Err(format!(
                "`{text}`: use auto/N for a task's frame, or --frame K"
            ));
        }
        return Ok(FramesArg::Auto(part.count));
    }
    text.trim()
        .parse::<i64>()
        .map(FramesArg::Count)
        .map_err(|_| format!("`{text}` is not a frame count, A..B or auto/N"))
}

/// The frames to render: their numbers, how many the settings validate,
/// and the variable a task index came from.
fn frame_selection(
    args: &AnimateArgs,
) -> Result<(std::ops::Range<u32>, u32, Option<&'static str>), String> {
    let range = |first: u32, last: u32| first..last.saturating_add(1);
    Ok(match (args.frames, args.frame) {
        (_, Some(frame)) => (range(frame, frame), 1, None),
        (Some(FramesArg::Count(count)), None) => {
            // Out of u32's range is below 1 or over the maximum either way.
            let count = u32::try_from(count).unwrap_or(if count < 0 { 0 } else { u32::MAX });
            (0..count, count, None)
        }
        (Some(FramesArg::Range(first, last)), None) => {
            let frames = range(first, last);
            let count = frames.len() as u32;
            (frames, count, None)
        }
        (Some(FramesArg::Auto(count)), None) => {
            let part = super::farm::TaskPart { index: None, count };
            let (index, source) = super::farm::task_index_from_environment("--frames", part)?;
            (range(index, index), 1, source)
        }
        (None, None) => return Err("give --frames N, --frames A..B or --frame K".into()),
    })
}

/// `--assemble DIR`: the frames in DIR joined into the GIF `-o`.
fn assemble(args: &AnimateArgs, directory: &std::path::Path) -> ExitCode {
    use texl::render::studies::assemble::assemble_gif;
    let output = std::path::Path::new(&args.output);
    if !matches!(
        AnimationTarget::from_path(&args.output),
        Ok(AnimationTarget::Gif(_))
    ) {
        eprintln!(
            "error: {}: --assemble writes an animated .gif",
            output.display()
        );
        return ExitCode::from(2);
    }
    let expected = match args.frames {
        None => None,
        Some(FramesArg::Count(count)) if count >= 1 => Some(0..count.min(u32::MAX as i64) as u32),
        Some(FramesArg::Range(first, last)) => Some(first..last.saturating_add(1)),
        Some(other) => {
            eprintln!("error: --assemble takes --frames N or A..B, not {other:?}");
            return ExitCode::from(2);
        }
    };
    if !(args.fps.is_finite() && args.fps > 0.0) {
        eprintln!("error: --fps must be a positive number, got {}", args.fps);
        return ExitCode::from(2);
    }
    if let Err(error) = texl::files::check_output_path(output) {
        eprintln!("error: {error}");
        return ExitCode::from(2);
    }
    let start = std::time::Instant::now();
    match assemble_gif(directory, expected, args.fps, output) {
        Ok(assembled) => {
            eprintln!(
                "{}: frames {}..{} of {} ({}x{}) at {} fps; {:.2} s",
                output.display(),
                assembled.frames.start,
                assembled.frames.end - 1,
                directory.display(),
                assembled.width,
                assembled.height,
                args.fps,
                start.elapsed().as_secs_f64()
            );
            ExitCode::SUCCESS
        }
        Err(error) => {
            eprintln!("error: {error}");
            ExitCode::from(1)
        }
    }
}

fn parse_colour(text: &str) -> Result<glam::Vec3, String> {
    let parts: Vec<f32> = text
        .split(',')
        .map(|p| p.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("--background expects r,g,b, got `{text}`"))?;
    match parts.as_slice() {
        [r, g, b] => Ok(glam::Vec3::new(*r, *g, *b)),
        _ => Err(format!("--background expects r,g,b, got `{text}`")),
    }
}

/// The billboard rectangle from the texture's `half_width` and `height`
/// parameters (their defaults, or the `--set` values).
fn billboard_rectangle(
    file: &std::path::Path,
    texture: Option<&str>,
    parameters: &BTreeMap<String, ParameterValue>,
) -> BillboardRectangle {
    let mut rectangle = BillboardRectangle::default();
    let Ok(source) = texl::files::read_text_bounded(file, texl::files::InputKind::Script) else {
        return rectangle;
    };
    let name = file.to_string_lossy();
    let Ok(compiled) =
        texl::vm::compile_source(&name, &source, &texl::check::FileSystemLoader, texture)
    else {
        return rectangle;
    };
    let value_of = |parameter: &str| -> Option<f32> {
        if let Some(value) = parameters.get(parameter).and_then(ParameterValue::number) {
            return Some(value as f32);
        }
        let info = compiled
            .texture
            .params()
            .iter()
            .find(|p| p.name == parameter)?;
        match info.default.as_slice() {
            [texl::ir::Constant::Float(value)] => Some(*value as f32),
            _ => None,
        }
    };
    if let Some(half_width) = value_of("half_width").filter(|v| v.is_finite() && *v > 0.0) {
        rectangle.half_width = half_width;
    }
    if let Some(height) = value_of("height").filter(|v| v.is_finite() && *v > 0.0) {
        rectangle.height = height;
    }
    rectangle
}

pub fn run(args: AnimateArgs) -> ExitCode {
    if let Some(directory) = &args.assemble {
        return assemble(&args, directory);
    }
    let (frame_numbers, count, index_source) = match frame_selection(&args) {
        Ok(selection) => selection,
        Err(message) => {
            eprintln!("error: {message}");
            return ExitCode::from(2);
        }
    };
    let adaptive = match args.adaptive.resolve() {
        Ok(adaptive) => adaptive,
        Err(error) => {
            eprintln!("error: {error}");
            return ExitCode::from(2);
        }
    };
    let settings = AnimationSettings {
        frames: count,
        fps: args.fps,
        start: args.start,
        adaptive,
    };
    let target = match settings
        .validate()
        .and_then(|()| AnimationTarget::from_path(&args.output))
    {
        Ok(target) => target,
        Err(error) => {
            eprintln!("error: {error}");
            return ExitCode::from(2);
        }
    };
    let part_of_animation = !matches!(args.frames, Some(FramesArg::Count(_)));
    if part_of_animation && matches!(target, AnimationTarget::Gif(_)) {
        eprintln!(
            "error: {}: frames {}..{} are part of an animation: write them as a PNG sequence such as frames/flame_%04d.png, then join them with `texl animate --assemble frames -o {}`",
            args.output,
            frame_numbers.start,
            frame_numbers.end - 1,
            args.output
        );
        return ExitCode::from(2);
    }
    let (quality, preset_spp) = args.quality.resolve();
    let (mut scene, scene_description) = match (&args.scene, &args.texture_file) {
        (Some(scene_path), _) => {
            match load_scene_with_quality(scene_path, &quality.texture_factory(), &quality) {
                Ok(scene) => (scene, scene_path.display().to_string()),
                Err(error) => {
                    eprintln!("error: {error}");
                    return ExitCode::from(1);
                }
            }
        }
        (None, Some(texture_path)) => {
            let parameters = match super::args::parse_parameters(&args.set) {
                Ok(parameters) => parameters,
                Err(message) => {
                    eprintln!("error: {message}");
                    return ExitCode::from(2);
                }
            };
            let background = match args.background.as_deref().map(parse_colour) {
                None => BILLBOARD_BACKGROUND,
                Some(Ok(colour)) => colour,
                Some(Err(message)) => {
                    eprintln!("error: {message}");
                    return ExitCode::from(2);
                }
            };
            let texture = match VmTexture::compile_file_with_quality(
                texture_path,
                args.texture.as_deref(),
                parameters.iter().map(|(k, v)| (k.as_str(), v)),
                &quality.texture,
            ) {
                Ok(texture) => Arc::new(texture),
                Err(message) => {
                    eprint!("error: {message}");
                    if !message.ends_with('\n') {
                        eprintln!();
                    }
                    return ExitCode::from(1);
                }
            };
            let has_opacity = texture.outputs().iter().any(|o| o.name == "opacity");
            if has_opacity {
                let rectangle =
                    billboard_rectangle(texture_path, args.texture.as_deref(), &parameters);
                (
                    billboard_scene(texture, rectangle, background),
                    format!(
                        "self-luminous rectangle x in [-{b}, {b}], y in [0, {h}] with textured opacity",
                        b = rectangle.half_width,
                        h = rectangle.height
                    ),
                )
            } else {
                (
                    default_scene(texture, DefaultObject::Sphere),
                    "the default scene (sphere on a ground plane)".to_string(),
                )
            }
        }
        (None, None) => {
            eprintln!("error: give a FILE.texl or --scene SCENE.toml");
            return ExitCode::from(2);
        }
    };
    // The bump override reaches the billboard and default scenes too.
    quality.apply_to_scene(&mut scene);
    // Every input is read by now: refuse outputs that are one of them, or
    // that cannot be written, before rendering.
    if let Err(error) = target.check_frames_writable(frame_numbers.clone()) {
        eprintln!("error: {error}");
        return ExitCode::from(2);
    }
    let mut options = RenderOptions {
        width: args.size.map(|(width, _)| width),
        height: args.size.map(|(_, height)| height),
        samples_per_pixel: args.spp.or(preset_spp),
        threads: args.threads,
        keep_going: args.keep_going,
        ..RenderOptions::default()
    };
    let (_, height, _) = match texl::render::integrate::options::resolve_settings(&scene, &options)
    {
        Ok(resolved) => resolved,
        Err(error) => {
            eprintln!("error: {error}");
            return ExitCode::from(1);
        }
    };
    let progress_bar = if std::io::stderr().is_terminal() {
        // An adaptive frame's rounds have no row count known in advance:
        // its bar counts frames.
        let rows_per_frame = if settings.adaptive.is_some() {
            1
        } else {
            u64::from(height)
        };
        let bar = indicatif::ProgressBar::new(rows_per_frame * u64::from(settings.frames));
        bar.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} frame {msg}, {elapsed} (eta {eta})")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar.set_message(format!("1/{}", settings.frames));
        if settings.adaptive.is_none() {
            let for_callback = bar.clone();
            options.progress = Some(Arc::new(move |rows| for_callback.inc(u64::from(rows))));
        }
        Some(bar)
    } else {
        None
    };
    let frames = settings.frames;
    let first = frame_numbers.start;
    let result = render_frames(
        &scene,
        &options,
        &settings,
        &target,
        frame_numbers.clone(),
        |index| {
            if let Some(bar) = &progress_bar {
                if adaptive.is_some() {
                    bar.inc(1);
                }
                bar.set_message(format!("{}/{frames}", (index - first + 2).min(frames)));
            }
        },
    );
    if let Some(bar) = progress_bar {
        bar.finish_and_clear();
    }
    let stats = match result {
        Ok(stats) => stats,
        Err(error) => {
            eprintln!("error: {error}");
            return ExitCode::from(1);
        }
    };
    eprint!(
        "{}",
        super::render::non_finite_warnings(
            scene.runtime_error().as_ref(),
            stats.nan_samples,
            stats.infinite_samples
        )
    );
    let numbers = if part_of_animation {
        format!(
            " (numbers {}..{}{})",
            frame_numbers.start,
            frame_numbers.end - 1,
            index_source.map_or(String::new(), |name| format!(", from {name}"))
        )
    } else {
        String::new()
    };
    let samples = match (stats.estimated_psnr_min, stats.mean_spp) {
        (Some(psnr), Some(mean_spp)) => format!(
            "estimated {psnr:.2} dB or better in every frame, mean {mean_spp:.1} spp (at most {})",
            stats.samples_per_pixel
        ),
        _ => format!("{} spp", stats.samples_per_pixel),
    };
    eprintln!(
        "{}: {} frames{numbers} {}x{}, {samples}, time {}..{} at {} fps, on {scene_description}; {:.2} s ({:.2} s rendering)",
        args.output,
        stats.frames,
        stats.width,
        stats.height,
        settings.frame_time(frame_numbers.start),
        settings.frame_time(frame_numbers.end - 1),
        settings.fps,
        stats.elapsed.as_secs_f64(),
        stats.render_time.as_secs_f64(),
    );
    if args.stats {
        let render_stats = texl::render::RenderStats {
            nan_samples: stats.nan_samples,
            infinite_samples: stats.infinite_samples,
            ..Default::default()
        };
        let scene_stats = texl::render::studies::stats::SceneStats::collect(&scene, &render_stats);
        eprint!("{}", super::render::format_scene_stats(&scene_stats));
        eprintln!(
            "stats: non-finite samples: {} NaN, {} infinite (replaced by black)",
            stats.nan_samples, stats.infinite_samples
        );
    }
    ExitCode::SUCCESS
}
