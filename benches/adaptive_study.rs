//! The adaptive-sampling study (`docs/ADAPTIVE.md`): for every example
//! scene and the default marble scene (`texl render examples/marble.texl`),
//! the estimated PSNR of `render_progressive` against the truth, and the
//! time to reach a true PSNR adaptively against fixed spp. It prints
//! Markdown tables and asserts nothing (the assertions on a few scenes are
//! `tests/adaptive.rs`):
//!
//! ```sh
//! nice -n 5 cargo bench --profile ci --bench adaptive_study
//! ```
//!
//! `TEXL_STUDY_SCENES=default_marble,checkerboard_mip` limits it to some
//! scenes; `TEXL_STUDY_SIZE=WxH` changes the image size (default 128x96);
//! `TEXL_STUDY_REFERENCE_SPP=N` the reference's samples (default 1024);
//! `TEXL_STUDY_ESTIMATE_ONLY=1` skips the time-to-quality runs;
//! `TEXL_STUDY_MIN_SPP=N` the adaptive runs' `min_spp` (default 8).
//!
//! The reference is two fixed `render_scene`s of N/2 spp with different
//! seeds, averaged: with `max_spp` 1024 the adaptive sampler keeps the
//! texture footprint of 1024 spp, so both converge to the same image. The
//! truth is the 8-bit image's MSE against the reference's exact displayed
//! values less the reference's own noise (a quarter of the two renders'
//! mean squared display difference: E[(C − R)²] = MSE(C) + Var(R) for
//! independent renders), as a PSNR.
//!
//! 1. Estimate against truth. Rows: targets of 30, 35, 40 and 45 dB (min
//!    8, max 1024 spp); the cost is the rays traced (camera, secondary and
//!    shadow), which the load of the machine does not change, and seconds.
//! 2. Time to quality, against the same reference: fixed spp at 4, 8, …,
//!    128; the goals are the true PSNRs of fixed 16, 32 and 64 spp (what a
//!    user would otherwise render), and adaptive runs (min 8, max 1024)
//!    target from 4 dB below the first goal up in 2 dB steps until one is
//!    1 dB past the last; for each goal, the seconds and rays each needs to
//!    reach it, interpolated log-linearly between the two runs around it
//!    (`not reached` where no adaptive run did). The speed-up is fixed over
//!    adaptive. One thread, so the times of one scene are comparable
//!    on a shared machine.

#[path = "../tests/common/mod.rs"]
mod common;

use common::psnr::psnr_srgb8_against_exact;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;
use texl::render::film::linear_to_srgb;
use texl::render::integrate::adaptive::{
    AdaptiveOptions, ErrorTarget, psnr_of_mse, render_progressive,
};
use texl::render::scene::default_scene::{DefaultObject, default_scene};
use texl::render::texturing::texl::{VmTexture, VmTextureFactory};
use texl::render::{Image, RenderOptions, Scene, load_scene, render_scene};

struct Run {
    true_psnr: f64,
    seconds: f64,
    rays: u64,
    /// The fixed spp, or the adaptive mean spp.
    spp: f64,
}

/// The converged image's stand-in and its own noise.
struct Reference {
    image: Image,
    /// Display MSE (8-bit units²) of the reference's noise.
    noise_mse: f64,
}

fn reference(scene: &Scene) -> Reference {
    let spp: u32 = std::env::var("TEXL_STUDY_REFERENCE_SPP")
        .map(|text| text.parse().expect("TEXL_STUDY_REFERENCE_SPP is a number"))
        .unwrap_or(1024);
    let mut other = scene.clone();
    other.settings.seed ^= 0x5e_ed0f_2e7e;
    let (first, ..) = fixed(scene, spp / 2);
    let (second, ..) = fixed(&other, spp / 2);
    let display = |v: f32| linear_to_srgb(v) as f64 * 255.0;
    let mut noise = 0.0;
    let mut pixels = Vec::with_capacity(first.pixels.len());
    for (a, b) in first.pixels.iter().zip(&second.pixels) {
        for (x, y) in [(a.x, b.x), (a.y, b.y), (a.z, b.z)] {
            noise += (display(x) - display(y)).powi(2) / 4.0;
        }
        pixels.push((*a + *b) / 2.0);
    }
    Reference {
        noise_mse: noise / (3 * pixels.len()) as f64,
        image: Image { pixels, ..first },
    }
}

/// The true PSNR of `image`: against the reference, its noise taken out.
fn true_psnr(image: &Image, reference: &Reference) -> f64 {
    let measured = psnr_srgb8_against_exact(image, &reference.image);
    let measured_mse = 255.0f64 * 255.0 / 10f64.powf(measured / 10.0);
    psnr_of_mse((measured_mse - reference.noise_mse).max(1e-3))
}

/// The default marble scene's name in the tables.
const DEFAULT_MARBLE: &str = "default_marble";

fn scenes() -> Vec<(String, Scene)> {
    let only: Option<Vec<String>> = std::env::var("TEXL_STUDY_SCENES")
        .ok()
        .map(|list| list.split(',').map(str::to_string).collect());
    let wanted = |name: &str| {
        only.as_ref()
            .is_none_or(|names| names.iter().any(|n| n == name))
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut paths: Vec<PathBuf> = std::fs::read_dir(root.join("examples"))
        .unwrap()
        .map(|entry| entry.unwrap().path())
        .filter(|path| path.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    let mut scenes = Vec::new();
    if wanted(DEFAULT_MARBLE) {
        let marble = root.join("examples/marble.texl");
        let texture = VmTexture::compile_file(&marble, None, std::iter::empty())
            .expect("examples/marble.texl compiles");
        scenes.push((
            DEFAULT_MARBLE.to_string(),
            default_scene(Arc::new(texture), DefaultObject::Sphere),
        ));
    }
    for path in paths {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        if wanted(&name) {
            let scene = load_scene(&path, &VmTextureFactory::default())
                .unwrap_or_else(|error| panic!("{error}"));
            scenes.push((name, scene));
        }
    }
    assert!(!scenes.is_empty(), "no scene selected");
    scenes
}

fn size() -> (u32, u32) {
    let text = std::env::var("TEXL_STUDY_SIZE").unwrap_or_else(|_| "128x96".into());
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

/// The cost (seconds, rays, spp) of reaching a true PSNR of `goal` on a
/// curve of runs, interpolated log-linearly between the last run below and
/// the first at or above it (in the runs' order, by increasing cost).
fn cost_to_reach(runs: &[Run], goal: f64) -> Option<(f64, f64, f64)> {
    let above = runs.iter().position(|run| run.true_psnr >= goal)?;
    let high = &runs[above];
    if above == 0 {
        return Some((high.seconds, high.rays as f64, high.spp));
    }
    let low = &runs[above - 1];
    let t = ((goal - low.true_psnr) / (high.true_psnr - low.true_psnr)).clamp(0.0, 1.0);
    let lerp_log = |a: f64, b: f64| (a.ln() + (b.ln() - a.ln()) * t).exp();
    Some((
        lerp_log(low.seconds, high.seconds),
        lerp_log(low.rays as f64, high.rays as f64),
        lerp_log(low.spp, high.spp),
    ))
}

/// The fixed renders of the time-to-quality curve, and those whose true
/// PSNR are the goals (targets a fixed render needs at least 16 spp for).
const FIXED_SPP: [u32; 6] = [4, 8, 16, 32, 64, 128];
const GOAL_SPP: [u32; 3] = [16, 32, 64];
/// Below the PSNR 8-bit rounding alone allows (58.9 dB).
const MAX_TARGET: f64 = 58.0;

/// The adaptive options of a target.
fn to_target(psnr: f64) -> AdaptiveOptions {
    AdaptiveOptions {
        target: Some(ErrorTarget::Psnr(psnr)),
        min_spp: std::env::var("TEXL_STUDY_MIN_SPP")
            .map(|text| text.parse().expect("TEXL_STUDY_MIN_SPP is a number"))
            .unwrap_or(8),
        max_spp: 1024,
    }
}

fn main() {
    let (width, height) = size();
    println!("Image {width}x{height}, one thread.\n");
    let mut estimate_rows = Vec::new();
    let mut speed_rows = Vec::new();
    for (name, scene) in scenes() {
        eprintln!("{name}: reference");
        let reference = reference(&scene);
        eprintln!("{name}: estimate against truth");
        for target in [30.0, 35.0, 40.0, 45.0] {
            let (image, estimate, mean_spp, rays, seconds) = adaptive(&scene, to_target(target));
            let truth = true_psnr(&image, &reference);
            estimate_rows.push(format!(
                "| {name} | {target} dB | {estimate:.2} | {truth:.2} | {:+.2} | {mean_spp:.1} | {:.2} | {seconds:.2} |",
                estimate - truth,
                rays as f64 / 1e6,
            ));
        }

        if std::env::var("TEXL_STUDY_ESTIMATE_ONLY").is_ok() {
            continue;
        }
        eprintln!("{name}: time to quality");
        let mut fixed_runs = Vec::new();
        for spp in FIXED_SPP {
            let (image, rays, seconds) = fixed(&scene, spp);
            fixed_runs.push(Run {
                true_psnr: true_psnr(&image, &reference),
                seconds,
                rays,
                spp: spp as f64,
            });
        }
        // The goals: what fixed 16, 32 and 64 spp reach.
        let goals: Vec<f64> = GOAL_SPP
            .iter()
            .map(|&spp| fixed_runs[FIXED_SPP.iter().position(|&s| s == spp).unwrap()].true_psnr)
            .collect();
        let last_goal = goals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mut adaptive_runs = Vec::new();
        let mut target = (goals[0] - 4.0).floor();
        while target < MAX_TARGET {
            let (image, _, mean_spp, rays, seconds) = adaptive(&scene, to_target(target));
            let true_psnr = true_psnr(&image, &reference);
            adaptive_runs.push(Run {
                true_psnr,
                seconds,
                rays,
                spp: mean_spp,
            });
            if true_psnr > last_goal + 1.0 {
                break;
            }
            target += 2.0;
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
        for &goal in &goals {
            let cell = match (
                cost_to_reach(&fixed_runs, goal),
                cost_to_reach(&adaptive_runs, goal),
            ) {
                (Some(fixed), Some(adaptive)) => format!(
                    "{goal:.1} dB: {:.2} s / {:.2} s = **{:.2}×** (rays {:.2}×, {:.0} spp)",
                    fixed.0,
                    adaptive.0,
                    fixed.0 / adaptive.0,
                    fixed.1 / adaptive.1,
                    adaptive.2,
                ),
                (_, None) => format!("{goal:.1} dB: not reached adaptively"),
                (None, _) => unreachable!("the goals are fixed runs"),
            };
            cells.push(cell);
        }
        speed_rows.push(format!("| {name} | {} |", cells.join(" | ")));
    }
    println!(
        "Estimate against truth (truth: against the reference, its noise taken out; cost: M rays incl. shadow rays)\n"
    );
    println!(
        "| scene | target | estimated dB | true dB | error dB | mean spp | M rays | seconds |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|");
    for row in &estimate_rows {
        println!("{row}");
    }
    println!(
        "\nTime to reach the true PSNR of fixed 16, 32 and 64 spp: fixed seconds / adaptive seconds = speed-up (rays: the same ratio of rays traced; spp: adaptive mean spp there)\n"
    );
    println!("| scene | fixed 16 spp | fixed 32 spp | fixed 64 spp |");
    println!("|---|---|---|---|");
    for row in &speed_rows {
        println!("{row}");
    }
}
