//! `texl render`: a scene file, or a `.texl` texture on the default scene.

use clap::{Args, ValueEnum};
use std::io::IsTerminal;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::time::{Duration, Instant};
use texl::render::Scene;
use texl::render::film::OutputFormat;
use texl::render::integrate::adaptive::{
    AdaptiveError, AdaptiveOptions, ErrorMap, ErrorTarget, ProgressiveOutput, render_progressive,
};
use texl::render::integrate::options::{RenderError, validate_threads};
use texl::render::scene::default_scene::{DefaultObject, default_scene};
use texl::render::shading::{RuntimeErrorReport, TextureStats};
use texl::render::studies::quality::{RenderQuality, load_scene_with_quality};
use texl::render::studies::stats::SceneStats;
use texl::render::texturing::bump::BumpMethod;
use texl::render::{
    RenderMode, RenderOptions, TextureFactory, TextureRequest, render_scene, write_image,
};

#[derive(Args, Debug, Clone)]
pub struct RenderArgs {
    /// A .texl script whose texture is shown on the built-in scene.
    #[arg(conflicts_with = "scene")]
    pub texture_file: Option<PathBuf>,
    /// A scene file (TOML) instead of the built-in scene.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Output image: .png (8-bit sRGB) or .exr / .hdr (linear float).
    /// Checked before rendering: its directory must exist, and it must not
    /// be an input, a directory or a symbolic link; replaced atomically.
    #[arg(short = 'o', long, default_value = "out.png")]
    pub output: PathBuf,
    /// The object of the built-in scene.
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(DefaultObject::NAMES), conflicts_with = "scene")]
    pub object: Option<String>,
    /// Image size as WIDTHxHEIGHT, overriding the scene's.
    #[arg(long, value_parser = super::args::parse_size)]
    pub size: Option<(u32, u32)>,
    /// Samples per pixel, overriding the scene's.
    #[arg(long)]
    pub spp: Option<u32>,
    /// Integrator: `trace` (Whitted ray tracer: shadow rays, mirror
    /// reflection, refraction) or `raster` (z-buffer rasterizer with shadow
    /// Z-buffers; no reflection, refraction or see-through opacity).
    #[arg(long, value_enum, default_value_t = ModeArg::Trace)]
    pub mode: ModeArg,
    /// Worker threads (default: one per core; at most 1024).
    #[arg(long)]
    pub threads: Option<usize>,
    /// The texture to show when the file declares several (required then).
    #[arg(long, conflicts_with = "scene")]
    pub texture: Option<String>,
    /// A texture parameter, name=value (a number, true/false, x,y,z, or a
    /// mode's choice by name).
    /// Only with a FILE.texl: a scene sets its textures' parameters in
    /// their material tables.
    #[arg(
        long = "set",
        value_name = "NAME=VALUE",
        allow_hyphen_values = true,
        conflicts_with = "scene"
    )]
    pub set: Vec<String>,
    /// When a texture hits a runtime error (a loop over its trip limit),
    /// still write the image, with those samples black, and say so. Without
    /// it the render fails (exit 1) and leaves the output file untouched.
    #[arg(long)]
    pub keep_going: bool,
    /// After the summary, print what each material's program costs (before
    /// and after specialisation, the globals it reads) and what the render
    /// built or skipped (image pyramids, BVHs, shadow maps, bump work).
    #[arg(long)]
    pub stats: bool,
    /// Instead of rendering, print what the camera samples of pixel X,Y
    /// (from the top left) see: the object hit, P in world, object and
    /// texture space, the footprint, every texture output and the octaves
    /// each band-limited turbulence/fBm call kept. No image is written.
    #[arg(long, value_name = "X,Y", value_parser = super::probe::parse_pixel)]
    pub probe: Option<(u32, u32)>,
    /// Render only shard K of N (from 0) for a render farm, and write its
    /// exact film accumulators and a manifest to -o, a .texlshard file
    /// (a %d or %04d in its name becomes K); `texl merge` joins all N into
    /// the image one machine renders, byte for byte. `auto/N` takes K from
    /// TEXL_TASK_INDEX, SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX, the
    /// first that is set.
    #[arg(long, value_name = "K/N", value_parser = super::farm::parse_task_part, conflicts_with = "probe")]
    pub shard: Option<super::farm::TaskPart>,
    #[command(flatten)]
    pub quality: super::quality_args::QualityArgs,
    #[command(flatten)]
    pub adaptive: super::adaptive_args::AdaptiveArgs,
    /// With a target: also write each pixel's estimated error. `.exr`: per
    /// channel the standard error of the linear value; `.png`: a false-colour
    /// map of the RMS error of the displayed value, log scale, black at 1/4
    /// of an 8-bit step or less through blue, green, yellow, red to white at
    /// 64 steps or more.
    #[arg(long, value_name = "FILE", requires = "target")]
    pub error_map: Option<PathBuf>,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum ModeArg {
    /// Whitted ray tracer with ray differentials (the default).
    Trace,
    /// Z-buffer rasterizer: direct light only, shadows from shadow Z-buffers.
    Raster,
}

/// The `.texl` compiler scenes and scripts go through, at `quality`. The VM
/// plugs in here.
pub fn texture_compiler(quality: &RenderQuality) -> Box<dyn TextureFactory> {
    Box::new(quality.texture_factory())
}

pub fn run(args: RenderArgs) -> ExitCode {
    let shard =
        match super::shard::resolve(args.shard, &args.output, || settings_description(&args)) {
            Ok(shard) => shard,
            Err(code) => return code,
        };
    if shard.is_none() && OutputFormat::from_path(&args.output).is_none() {
        eprintln!(
            "error: {}: unknown image extension (use .png, .exr or .hdr)",
            args.output.display()
        );
        return ExitCode::from(2);
    }
    if let Some(threads) = args.threads
        && let Err(error) = validate_threads(threads)
    {
        eprintln!("error: --threads: {error}");
        return ExitCode::from(2);
    }
    let adaptive = match args.adaptive.resolve() {
        Ok(adaptive) => adaptive,
        Err(error) => {
            eprintln!("error: {error}");
            return ExitCode::from(2);
        }
    };
    if adaptive.is_some() && shard.is_some() {
        // A shard holds fixed-spp accumulators; an adaptive render's rounds
        // decide on the whole image's estimate.
        eprintln!("error: --shard renders a fixed sample count: drop --target-psnr/--target-rmse");
        return ExitCode::from(2);
    }
    if let Some(error_map) = &args.error_map
        && OutputFormat::from_path(error_map).is_none_or(|format| format == OutputFormat::Hdr)
    {
        eprintln!(
            "error: --error-map {}: use .exr (the estimate) or .png (a false-colour map)",
            error_map.display()
        );
        return ExitCode::from(2);
    }
    let start = Instant::now();
    let (quality, preset_spp) = args.quality.resolve();
    let compiler = texture_compiler(&quality);
    let scene = match (&args.scene, &args.texture_file) {
        (Some(scene_path), _) => {
            match load_scene_with_quality(scene_path, compiler.as_ref(), &quality) {
                Ok(scene) => scene,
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
            if let Err(code) = check_script_is_readable(texture_path) {
                return code;
            }
            let texture = match compiler.compile(&TextureRequest {
                source_path: texture_path,
                texture_name: args.texture.as_deref(),
                parameters: &parameters,
                lattice: None,
            }) {
                Ok(texture) => texture,
                Err(diagnostic) => {
                    eprintln!(
                        "error: cannot compile {}:\n{}",
                        texture_path.display(),
                        diagnostic.trim_end()
                    );
                    return ExitCode::from(1);
                }
            };
            let object = args
                .object
                .as_deref()
                .and_then(DefaultObject::from_name)
                .unwrap_or_default();
            let mut scene = default_scene(texture, object);
            quality.apply_to_scene(&mut scene);
            scene
        }
        (None, None) => {
            eprintln!("error: give a FILE.texl or --scene SCENE.toml");
            return ExitCode::from(2);
        }
    };
    let loading = start.elapsed();

    // Every input is read by now: refuse an output that is one of them, or
    // that cannot be written, before rendering.
    let output_checked = match &shard {
        Some(shard) => texl::files::check_output_path(&shard.path).map_err(|e| e.to_string()),
        None => texl::render::film::check_image_output(&args.output).map_err(|e| e.to_string()),
    };
    if let Err(error) = output_checked {
        eprintln!("error: {error}");
        return ExitCode::from(2);
    }
    if let Some(error_map) = &args.error_map {
        if error_map == &args.output {
            eprintln!(
                "error: --error-map {}: is the output image too",
                error_map.display()
            );
            return ExitCode::from(2);
        }
        if let Err(error) = texl::render::film::check_image_output(error_map) {
            eprintln!("error: --error-map: {error}");
            return ExitCode::from(2);
        }
    }
    let mut options = RenderOptions {
        width: args.size.map(|(width, _)| width),
        height: args.size.map(|(_, height)| height),
        samples_per_pixel: args.spp.or(preset_spp),
        mode: match args.mode {
            ModeArg::Trace => RenderMode::Trace,
            ModeArg::Raster => RenderMode::Raster,
        },
        threads: args.threads,
        keep_going: args.keep_going,
        shard: shard.as_ref().map(|shard| shard.selection),
        ..RenderOptions::default()
    };
    if let Some((x, y)) = args.probe {
        return super::probe::run(&scene, &options, x, y);
    }
    if let Some(adaptive) = adaptive {
        return run_adaptive(&args, &scene, options, &adaptive, start, loading);
    }
    let (width, height, spp) =
        match texl::render::integrate::options::resolve_settings(&scene, &options) {
            Ok(settings) => settings,
            Err(error) => {
                eprintln!("error: {error}");
                return ExitCode::from(1);
            }
        };
    let progress_bar = if std::io::stderr().is_terminal() {
        let rows = shard.as_ref().map_or(height, |shard| shard.rows(height));
        let bar = indicatif::ProgressBar::new(rows as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} rows, {elapsed} (eta {eta})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        let for_callback = bar.clone();
        options.progress = Some(Arc::new(move |rows| for_callback.inc(rows as u64)));
        Some(bar)
    } else {
        None
    };
    if let Some(shard) = shard {
        let stats = match super::shard::render(&scene, &options, &shard, progress_bar) {
            Ok(stats) => stats,
            Err(code) => return code,
        };
        eprint!(
            "{}",
            non_finite_warnings(
                scene.runtime_error().as_ref(),
                stats.nan_samples,
                stats.infinite_samples
            )
        );
        eprintln!("{}", shard.summary(&stats, start, loading));
        if args.stats {
            eprint!(
                "{}",
                format_stats(&SceneStats::collect(&scene, &stats), options.mode)
            );
        }
        return ExitCode::SUCCESS;
    }
    let output = match render_scene(&scene, &options) {
        Ok(output) => output,
        Err(error) => {
            if let Some(bar) = progress_bar {
                bar.finish_and_clear();
            }
            eprintln!("error: {error}");
            if matches!(error, RenderError::Runtime(_)) {
                eprintln!(
                    "error: {} was not written (--keep-going writes it with those samples black)",
                    args.output.display()
                );
            }
            return ExitCode::from(1);
        }
    };
    if let Some(bar) = progress_bar {
        bar.finish_and_clear();
    }
    if let Err(error) = write_image(&output.image, &args.output) {
        eprintln!("error: {error}");
        return ExitCode::from(2);
    }
    let stats = &output.stats;
    eprint!(
        "{}",
        non_finite_warnings(
            scene.runtime_error().as_ref(),
            stats.nan_samples,
            stats.infinite_samples
        )
    );
    eprintln!(
        "{}: {width}x{height}, {spp} spp, {:.2} s ({:.2} s loading and compiling, {:.2} s rendering), {:.2} M samples/s ({} rays, {} shadow rays)",
        args.output.display(),
        start.elapsed().as_secs_f64(),
        loading.as_secs_f64(),
        stats.elapsed.as_secs_f64(),
        stats.samples_per_second() / 1e6,
        stats.rays,
        stats.shadow_rays,
    );
    if args.stats {
        let mode = match args.mode {
            ModeArg::Trace => RenderMode::Trace,
            ModeArg::Raster => RenderMode::Raster,
        };
        eprint!(
            "{}",
            format_stats(&SceneStats::collect(&scene, stats), mode)
        );
    }
    ExitCode::SUCCESS
}

/// The arguments that decide the image, as text, for a shard's manifest:
/// all but where the output goes, how many threads, which shard, what is
/// printed, and the input paths (their contents are in the manifest's
/// input hashes, so a shard rendered from another directory still merges).
fn settings_description(args: &RenderArgs) -> String {
    let mut args = args.clone();
    args.output = PathBuf::new();
    args.threads = None;
    args.shard = None;
    args.stats = false;
    args.probe = None;
    let has_scene = args.scene.take().is_some();
    let has_script = args.texture_file.take().is_some();
    format!("scene: {has_scene}, script: {has_script}, {args:?}")
}

/// A script given on the command line must be a readable UTF-8 file:
/// otherwise the error (and exit code 2) every command gives for one.
pub fn check_script_is_readable(path: &Path) -> Result<(), ExitCode> {
    match texl::files::read_text_bounded(path, texl::files::InputKind::Script) {
        Ok(_) => Ok(()),
        Err(error) => {
            eprintln!("error: cannot read {error}");
            Err(ExitCode::from(2))
        }
    }
}

/// The warnings after a render that kept going through runtime errors
/// (`--keep-going`: how many samples, the first error at its line, and that
/// they are black) and that replaced NaN or infinite samples by black (a
/// runtime error's samples are among those).
pub fn non_finite_warnings(
    runtime_error: Option<&RuntimeErrorReport>,
    nan_samples: u64,
    infinite_samples: u64,
) -> String {
    let mut text = String::new();
    if let Some(report) = runtime_error {
        text += &format!(
            "warning: {}\nwarning: kept going: those samples are black in the image\n",
            report.describe()
        );
    }
    if nan_samples + infinite_samples > 0 {
        text += &format!(
            "warning: {nan_samples} NaN and {infinite_samples} infinite samples were replaced by black{}\n",
            if runtime_error.is_some() {
                " (including those of the runtime error)"
            } else {
                ""
            }
        );
    }
    text
}

/// The `--stats` report, one `stats:` line per fact.
pub fn format_stats(stats: &SceneStats, mode: RenderMode) -> String {
    use std::fmt::Write;
    let mut text = format_scene_stats(stats);
    let shadow_maps = &stats.shadow_maps;
    let _ = match mode {
        RenderMode::Raster => writeln!(
            text,
            "stats: shadow maps: {} built ({} depth maps), {} skipped (nothing to shadow)",
            shadow_maps.built, shadow_maps.depth_maps, shadow_maps.skipped
        ),
        _ => writeln!(
            text,
            "stats: shadow maps: none (trace mode casts shadow rays)"
        ),
    };
    let bump = &stats.bump;
    let _ = writeln!(
        text,
        "stats: bump: {} batches bumped, {} extra FD evaluations, {} AD fallbacks",
        bump.batches, bump.extra_evaluations, bump.ad_fallback_batches
    );
    let _ = writeln!(
        text,
        "stats: non-finite samples: {} NaN, {} infinite (replaced by black)",
        stats.nan_samples, stats.infinite_samples
    );
    text
}

/// The scene's part of the report (materials, images, meshes), which
/// `animate --stats` prints too.
pub fn format_scene_stats(stats: &SceneStats) -> String {
    use std::fmt::Write;
    let mut text = String::new();
    let yes_no = |flag: bool| if flag { "yes" } else { "no" };
    for material in &stats.materials {
        let objects = match material.objects {
            1 => "1 object".to_string(),
            count => format!("{count} objects"),
        };
        let bump = match material.bump_method {
            None => String::new(),
            Some(BumpMethod::FiniteDifference) => ", bump by finite differences".into(),
            Some(BumpMethod::AutomaticDifferentiation) => ", bump by AD".into(),
        };
        let texture = match &material.texture {
            None => "no texture".to_string(),
            Some(TextureStats::Native { outputs }) => {
                format!("native texture ({outputs} outputs)")
            }
            Some(TextureStats::Image { path, pyramid }) => match pyramid {
                Some(pyramid) => format!(
                    "image {} ({}x{}, {} pyramid levels built)",
                    path.display(),
                    pyramid.width,
                    pyramid.height,
                    pyramid.levels
                ),
                None => format!("image {} (never looked up: not loaded)", path.display()),
            },
            Some(TextureStats::Program(program)) => {
                format!(
                    "texture `{}` from {}",
                    program.texture_name,
                    program.source.display()
                )
            }
        };
        let _ = writeln!(
            text,
            "stats: material `{}` ({objects}{bump}): {texture}",
            material.name
        );
        if let Some(TextureStats::Program(program)) = &material.texture {
            let _ = writeln!(
                text,
                "stats:   instructions: {} with parameters unbound, {} with parameters folded, {} run{}",
                program.instructions_unspecialised,
                program.instructions_parameters_folded,
                program.instructions,
                if program.outputs_dropped.is_empty() {
                    String::new()
                } else {
                    format!(
                        " (unbound outputs removed: {})",
                        program.outputs_dropped.join(", ")
                    )
                },
            );
            let globals = if program.globals_read.is_empty() {
                "nothing".to_string()
            } else {
                program.globals_read.join(", ")
            };
            let gradient = match program.gradient_instructions {
                Some(count) => format!("{count} instructions"),
                None => "none".into(),
            };
            let _ = writeln!(
                text,
                "stats:   computes {}; reads {globals}; footprint slice: {}; 4D noise: {}; gradient program: {gradient}",
                program.outputs_kept.join(", "),
                yes_no(program.footprint_slice),
                yes_no(program.uses_4d_noise),
            );
            let _ = writeln!(
                text,
                "stats:   far from the origin: {}; batches with an origin: {} split, {} in f64",
                program.far_origin, program.far_batches[0], program.far_batches[1],
            );
        }
    }
    let images = &stats.images;
    let _ = writeln!(
        text,
        "stats: images: {} image textures, {} loaded, {} pyramid levels built",
        images.textures, images.loaded, images.pyramid_levels
    );
    let meshes = &stats.meshes;
    let _ = writeln!(
        text,
        "stats: meshes: {} over {} triangles, {} BVHs built; analytic objects (no BVH): {}",
        meshes.meshes, meshes.triangles, meshes.bvhs_built, meshes.analytic_objects
    );
    text
}

/// `texl render` to a target error (`--target-psnr`/`--target-rmse`): its
/// progress bar (the estimated PSNR so far and the pixels still sampling),
/// summary line, `--error-map` and the `--stats` spp histogram.
fn run_adaptive(
    args: &RenderArgs,
    scene: &Scene,
    mut options: RenderOptions,
    adaptive: &AdaptiveOptions,
    start: Instant,
    loading: Duration,
) -> ExitCode {
    let (width, height, _) =
        match texl::render::integrate::options::resolve_settings(scene, &options) {
            Ok(settings) => settings,
            Err(error) => {
                eprintln!("error: {error}");
                return ExitCode::from(1);
            }
        };
    // Each round is two passes over the pixels still sampling.
    let progress_bar = std::io::stderr().is_terminal().then(|| {
        let bar = indicatif::ProgressBar::new(2 * height as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} round {msg}, {elapsed}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar.set_message("1");
        let for_callback = bar.clone();
        options.progress = Some(Arc::new(move |rows| for_callback.inc(rows as u64)));
        bar
    });
    let result = render_progressive(scene, &options, adaptive, &mut |report| {
        if let Some(bar) = &progress_bar {
            bar.set_position(0);
            bar.set_message(format!(
                "{}: est. {:.1} dB, {:.0}% of pixels sampling",
                report.round + 1,
                report.estimate.psnr,
                100.0 * report.sampling_fraction
            ));
        }
        ControlFlow::Continue(())
    });
    if let Some(bar) = progress_bar {
        bar.finish_and_clear();
    }
    let output = match result {
        Ok(output) => output,
        Err(error @ AdaptiveError::Settings(_)) => {
            eprintln!("error: {error}");
            return ExitCode::from(2);
        }
        Err(error) => {
            eprintln!("error: {error}");
            if matches!(error, AdaptiveError::Render(RenderError::Runtime(_))) {
                eprintln!(
                    "error: {} was not written (--keep-going writes it with those samples black)",
                    args.output.display()
                );
            }
            return ExitCode::from(1);
        }
    };
    if let Err(error) = write_image(&output.image, &args.output) {
        eprintln!("error: {error}");
        return ExitCode::from(2);
    }
    if let Some(path) = &args.error_map {
        let map = match OutputFormat::from_path(path) {
            Some(OutputFormat::Png) => output.errors.to_false_colour(),
            _ => output.errors.to_standard_error_image(),
        };
        if let Err(error) = write_image(&map, path) {
            eprintln!("error: --error-map: {error}");
            return ExitCode::from(2);
        }
    }
    let stats = &output.stats;
    eprint!(
        "{}",
        non_finite_warnings(
            scene.runtime_error().as_ref(),
            stats.nan_samples,
            stats.infinite_samples
        )
    );
    if output.unconverged_pixels > 0 {
        eprintln!(
            "warning: {} pixels ({:.1}%) reached --max-spp {} above the target",
            output.unconverged_pixels,
            100.0 * output.unconverged_pixels as f64 / (width as f64 * height as f64),
            adaptive.max_spp
        );
    }
    eprintln!(
        "{}: {width}x{height}, {}, {:.2} s ({:.2} s loading and compiling, {:.2} s rendering), {:.2} M samples/s ({} rays, {} shadow rays)",
        args.output.display(),
        summary(adaptive, &output),
        start.elapsed().as_secs_f64(),
        loading.as_secs_f64(),
        stats.elapsed.as_secs_f64(),
        stats.samples_per_second() / 1e6,
        stats.rays,
        stats.shadow_rays,
    );
    if args.stats {
        eprint!(
            "{}",
            format_stats(&SceneStats::collect(scene, stats), options.mode)
        );
        eprint!("{}", format_histogram(&output.errors));
    }
    ExitCode::SUCCESS
}

/// The summary's adaptive part: target, estimate reached, samples.
fn summary(adaptive: &AdaptiveOptions, output: &ProgressiveOutput) -> String {
    let target = match adaptive.target {
        Some(ErrorTarget::Psnr(psnr)) => format!("target {psnr} dB"),
        Some(ErrorTarget::Rmse(rmse)) => format!("target RMSE {rmse}"),
        None => "no target".to_string(),
    };
    format!(
        "{target}: estimated {:.2} dB (linear RMSE {:.5}), mean {:.1} spp ({}..{} spp, {} rounds)",
        output.estimate.psnr,
        output.estimate.rmse,
        output.estimate.mean_spp,
        adaptive.min_spp,
        output.stats.samples_per_pixel,
        output.rounds,
    )
}

/// `--stats`: how many pixels got each sample count.
fn format_histogram(errors: &ErrorMap) -> String {
    use std::fmt::Write;
    let pixels = errors.samples.len().max(1) as f64;
    let mut text = String::new();
    for (samples, count) in errors.spp_histogram() {
        let share = count as f64 / pixels;
        let _ = writeln!(
            text,
            "stats: spp {samples:>6}: {count:>8} pixels {:>5.1}% {}",
            100.0 * share,
            "#".repeat((share * 40.0).round() as usize)
        );
    }
    text
}
