//! `texl render --target-psnr/--target-rmse`: the render to a target error
//! (`texl::render::integrate::adaptive`), its progress bar (the estimated
//! PSNR so far and the pixels still sampling), summary line, `--error-map`
//! and the `--stats` spp histogram.

use super::render::{RenderArgs, format_stats, non_finite_warnings};
use std::io::IsTerminal;
use std::ops::ControlFlow;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::{Duration, Instant};
use texl::render::film::OutputFormat;
use texl::render::integrate::adaptive::{
    AdaptiveError, AdaptiveOptions, ErrorMap, ErrorTarget, ProgressiveOutput, render_progressive,
};
use texl::render::integrate::options::RenderError;
use texl::render::studies::stats::SceneStats;
use texl::render::{RenderOptions, Scene, write_image};

pub fn run(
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
pub fn format_histogram(errors: &ErrorMap) -> String {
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
