//! The adaptive-sampling study (`docs/ADAPTIVE.md`): for every example
//! scene, the estimated PSNR of `render_progressive` against the truth,
//! and the time to reach a true PSNR adaptively against fixed spp. It
//! prints Markdown tables and asserts nothing (the assertions on a few
//! scenes are `tests/adaptive.rs`):
//!
//! ```sh
//! nice -n 5 cargo bench --profile ci --bench adaptive_study
//! ```
//!
//! `TEXL_STUDY_SCENES=marble_sphere,checkerboard_mip` limits it to some
//! scenes; `TEXL_STUDY_SIZE=WxH` changes the image size (default 64x48).
//!
//! The reference is a fixed 1024-spp `render_scene`: with `max_spp` 1024
//! the adaptive sampler keeps its texture footprint, so both converge to it.
//!
//! 1. Estimate against truth. The truth is the 8-bit image against the
//!    reference's exact displayed values. Rows: targets of 30, 35, 40 and
//!    45 dB (min 8, max 1024 spp); the cost is the rays traced (camera,
//!    secondary and shadow), which the load of the machine does not
//!    change, and seconds.
//! 2. Time to quality, against the same reference: fixed spp at 4, 8, …,
//!    512, and adaptive at targets
//!    from 26 to 46 dB (min 8, max 1024); for X in 30, 35, 40 dB, the
//!    seconds and rays each needs to reach a true PSNR of X, interpolated
//!    log-linearly between the two runs around X (`—` where no run reached
//!    X). The speed-up is fixed over adaptive. One thread, so the times of
//!    one scene are comparable on a shared machine.

#[path = "../tests/common/mod.rs"]
mod common;

use common::psnr::psnr_srgb8_against_exact;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::Instant;
use texl::render::integrate::adaptive::{AdaptiveOptions, ErrorTarget, render_progressive};
use texl::render::texturing::texl::VmTextureFactory;
use texl::render::{Image, RenderOptions, Scene, load_scene, render_scene};

struct Run {
    true_psnr: f64,
    seconds: f64,
    rays: u64,
}

fn scenes() -> Vec<PathBuf> {
    let only: Option<Vec<String>> = std::env::var("TEXL_STUDY_SCENES")
        .ok()
        .map(|list| list.split(',').map(|name| format!("{name}.toml")).collect());
    let mut scenes: Vec<PathBuf> =
        std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples"))
            .unwrap()
            .map(|entry| entry.unwrap().path())
            .filter(|path| path.extension().is_some_and(|e| e == "toml"))
            .filter(|path| {
                only.as_ref().is_none_or(|names| {
                    names
                        .iter()
                        .any(|name| path.file_name().unwrap() == name.as_str())
                })
            })
            .collect();
    scenes.sort();
    assert!(!scenes.is_empty(), "no example scene selected");
    scenes
}

fn size() -> (u32, u32) {
    let text = std::env::var("TEXL_STUDY_SIZE").unwrap_or_else(|_| "64x48".into());
    let (width, height) = text.split_once('x').expect("TEXL_STUDY_SIZE is WxH");
    (width.parse().unwrap(), height.parse().unwrap())
}

fn options() -> RenderOptions {
    let (width, height) = size();
    RenderOptions {
        width: Some(width),
        height: Some(height),
        threads: Some(1),
        ..RenderOptions::default()
    }
}

fn adaptive(scene: &Scene, adaptive: AdaptiveOptions) -> (Image, f64, f64, u64, f64) {
    let start = Instant::now();
    let output = render_progressive(scene, &options(), &adaptive, &mut |_| {
        ControlFlow::Continue(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let seconds = start.elapsed().as_secs_f64();
    let stats = &output.stats;
    (
        output.image,
        output.estimate.psnr,
        output.estimate.mean_spp,
        stats.rays + stats.shadow_rays,
        seconds,
    )
}

fn fixed(scene: &Scene, spp: u32) -> (Image, u64, f64) {
    let start = Instant::now();
    let output = render_scene(
        scene,
        &RenderOptions {
            samples_per_pixel: Some(spp),
            ..options()
        },
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let seconds = start.elapsed().as_secs_f64();
    (
        output.image,
        output.stats.rays + output.stats.shadow_rays,
        seconds,
    )
}

/// The cost (seconds, rays) of reaching a true PSNR of `goal` on a curve
/// of runs, interpolated log-linearly between the last run below and the
/// first at or above it (in the runs' order, by increasing cost).
fn cost_to_reach(runs: &[Run], goal: f64) -> Option<(f64, f64)> {
    let above = runs.iter().position(|run| run.true_psnr >= goal)?;
    let high = &runs[above];
    if above == 0 {
        return Some((high.seconds, high.rays as f64));
    }
    let low = &runs[above - 1];
    let t = ((goal - low.true_psnr) / (high.true_psnr - low.true_psnr)).clamp(0.0, 1.0);
    let lerp_log = |a: f64, b: f64| (a.ln() + (b.ln() - a.ln()) * t).exp();
    Some((
        lerp_log(low.seconds, high.seconds),
        lerp_log(low.rays as f64, high.rays as f64),
    ))
}

fn main() {
    let (width, height) = size();
    let goals = [30.0, 35.0, 40.0];
    println!("Image {width}x{height}, one thread.\n");
    let mut estimate_rows = Vec::new();
    let mut speed_rows = Vec::new();
    for path in scenes() {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let scene = load_scene(&path, &VmTextureFactory::default())
            .unwrap_or_else(|error| panic!("{error}"));
        eprintln!("{name}: references");
        let (reference, ..) = fixed(&scene, 1024);
        eprintln!("{name}: estimate against truth");
        for (label, target) in [
            ("30 dB", 30.0),
            ("35 dB", 35.0),
            ("40 dB", 40.0),
            ("45 dB", 45.0),
        ] {
            let (image, estimate, mean_spp, rays, seconds) = adaptive(
                &scene,
                AdaptiveOptions {
                    target: Some(ErrorTarget::Psnr(target)),
                    min_spp: 8,
                    max_spp: 1024,
                },
            );
            let truth = psnr_srgb8_against_exact(&image, &reference);
            estimate_rows.push(format!(
                "| {name} | {label} | {estimate:.2} | {truth:.2} | {:+.2} | {mean_spp:.1} | {:.2} | {seconds:.2} |",
                estimate - truth,
                rays as f64 / 1e6,
            ));
        }

        if std::env::var("TEXL_STUDY_ESTIMATE_ONLY").is_ok() {
            continue;
        }
        eprintln!("{name}: time to quality");
        let mut fixed_runs = Vec::new();
        for spp in [4, 8, 16, 32, 64, 128, 256, 512] {
            let (image, rays, seconds) = fixed(&scene, spp);
            fixed_runs.push(Run {
                true_psnr: psnr_srgb8_against_exact(&image, &reference),
                seconds,
                rays,
            });
        }
        let mut adaptive_runs = Vec::new();
        for target in [26.0, 30.0, 34.0, 38.0, 42.0, 46.0] {
            let (image, _, _, rays, seconds) = adaptive(
                &scene,
                AdaptiveOptions {
                    target: Some(ErrorTarget::Psnr(target)),
                    min_spp: 8,
                    max_spp: 1024,
                },
            );
            adaptive_runs.push(Run {
                true_psnr: psnr_srgb8_against_exact(&image, &reference),
                seconds,
                rays,
            });
        }
        // Curves must rise with cost for the interpolation: keep each
        // run's best-so-far PSNR.
        for runs in [&mut fixed_runs, &mut adaptive_runs] {
            let mut best = f64::NEG_INFINITY;
            for run in runs.iter_mut() {
                best = best.max(run.true_psnr);
                run.true_psnr = best;
            }
        }
        let mut cells = Vec::new();
        for goal in goals {
            let cell = match (
                cost_to_reach(&fixed_runs, goal),
                cost_to_reach(&adaptive_runs, goal),
            ) {
                (Some(fixed), Some(adaptive)) => format!(
                    "{:.2} s / {:.2} s = **{:.2}×** (rays {:.2}×)",
                    fixed.0,
                    adaptive.0,
                    fixed.0 / adaptive.0,
                    fixed.1 / adaptive.1
                ),
                (fixed, adaptive) => format!(
                    "{} / {}",
                    fixed.map_or("—".to_string(), |f| format!("{:.2} s", f.0)),
                    adaptive.map_or("—".to_string(), |a| format!("{:.2} s", a.0)),
                ),
            };
            cells.push(cell);
        }
        let best = |runs: &[Run]| runs.last().map_or(f64::NAN, |run| run.true_psnr);
        speed_rows.push(format!(
            "| {name} | {} | {:.1} / {:.1} |",
            cells.join(" | "),
            best(&fixed_runs),
            best(&adaptive_runs)
        ));
    }
    println!(
        "Estimate against truth (truth: against a fixed 1024-spp render; cost: M rays incl. shadow rays)\n"
    );
    println!("| scene | run | estimated dB | true dB | error dB | mean spp | M rays | seconds |");
    println!("|---|---|---:|---:|---:|---:|---:|---:|");
    for row in &estimate_rows {
        println!("{row}");
    }
    println!(
        "\nTime to reach a true PSNR (against a fixed 1024-spp render): fixed spp / adaptive = speed-up\n"
    );
    println!("| scene | 30 dB | 35 dB | 40 dB | best dB fixed / adaptive |");
    println!("|---|---|---|---|---|");
    for row in &speed_rows {
        println!("{row}");
    }
}
