//! Rendering to a target error (`render::integrate::adaptive`): the error
//! estimate against the truth on several example scenes, thread-count
//! determinism, the stopping rule, progressive rounds, and the CLI flags.

mod common;

use common::cli::{path, scratch_dir, stderr, texl};
use common::psnr::psnr_srgb8_against_exact;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use texl::render::integrate::adaptive::{
    AdaptiveOptions, ErrorTarget, ProgressiveOutput, psnr_of_mse, render_progressive,
};
use texl::render::texturing::texl::VmTextureFactory;
use texl::render::{RenderMode, RenderOptions, Scene, load_scene};

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

fn load(name: &str) -> Scene {
    load_scene(&example(name), &VmTextureFactory::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn small(width: u32, height: u32, mode: RenderMode, threads: Option<usize>) -> RenderOptions {
    RenderOptions {
        width: Some(width),
        height: Some(height),
        mode,
        threads,
        ..RenderOptions::default()
    }
}

fn render(scene: &Scene, options: &RenderOptions, adaptive: AdaptiveOptions) -> ProgressiveOutput {
    render_progressive(
        scene,
        options,
        &adaptive,
        &mut |_| ControlFlow::Continue(()),
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

/// Scenes with large smooth regions, hard edges and a mip-mapped image,
/// mirrors and refraction.
const VALIDATION_SCENES: [&str; 3] = [
    "marble_sphere.toml",
    "checkerboard_mip.toml",
    "glass_and_mirror.toml",
];

/// The estimated PSNR is within ±1.5 dB of the truth: the 8-bit image
/// against a 512-spp render of the same sampler (the same footprint, so
/// the same converged image), the reference's own estimated noise taken
/// out of the measured error (E[(C − R)²] = MSE(C) + Var(R) for
/// independent renders). After the first round (8 spp, no pixel stopped)
/// and adaptively to 36 dB.
#[test]
fn estimated_psnr_is_within_one_and_a_half_db_of_the_truth() {
    let options = small(64, 48, RenderMode::Trace, None);
    let mut checked = 0;
    for name in VALIDATION_SCENES {
        let scene = load(name);
        let every_pixel = AdaptiveOptions {
            target: None,
            min_spp: 8,
            max_spp: 512,
        };
        let reference = render(&scene, &options, every_pixel);
        let reference_noise: f64 = reference
            .errors
            .display_mse
            .iter()
            .map(|&m| m as f64)
            .sum::<f64>()
            / reference.errors.display_mse.len() as f64;
        let first_round = render_progressive(&scene, &options, &every_pixel, &mut |_| {
            ControlFlow::Break(())
        })
        .unwrap();
        let adaptive = render(
            &scene,
            &options,
            AdaptiveOptions {
                target: Some(ErrorTarget::Psnr(36.0)),
                ..every_pixel
            },
        );
        for (run, output) in [("first round", &first_round), ("36 dB", &adaptive)] {
            let measured = psnr_srgb8_against_exact(&output.image, &reference.image);
            let measured_mse = 255.0f64 * 255.0 / 10f64.powf(measured / 10.0);
            let truth = psnr_of_mse(measured_mse - reference_noise);
            let estimate = output.estimate.psnr;
            assert!(
                (estimate - truth).abs() <= 1.5,
                "{name} {run}: estimated {estimate:.2} dB, true {truth:.2} dB (measured {measured:.2} dB, reference noise {reference_noise:.3})"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 2 * VALIDATION_SCENES.len());
}

/// The same bytes, per-pixel sample counts and estimate on 1 and 3 threads.
#[test]
fn adaptive_bytes_do_not_depend_on_the_thread_count() {
    let scene = load("marble_sphere.toml");
    let adaptive = AdaptiveOptions {
        target: Some(ErrorTarget::Psnr(42.0)),
        min_spp: 8,
        max_spp: 64,
    };
    let one = render(&scene, &small(48, 36, RenderMode::Trace, Some(1)), adaptive);
    let three = render(&scene, &small(48, 36, RenderMode::Trace, Some(3)), adaptive);
    assert_eq!(one.image.to_srgb8(), three.image.to_srgb8());
    assert_eq!(one.errors, three.errors);
    assert!(one.rounds > 2, "{} rounds", one.rounds);
}

/// The rasterizer cannot take an adaptive pass: a clear error, no image.
#[test]
fn raster_mode_is_refused() {
    let scene = load("marble_sphere.toml");
    let result = render_progressive(
        &scene,
        &small(8, 8, RenderMode::Raster, None),
        &AdaptiveOptions::default(),
        &mut |_| ControlFlow::Continue(()),
    );
    let error = result.expect_err("raster refused").to_string();
    assert!(error.contains("--mode trace"), "{error}");
}

/// Smooth pixels stop at the minimum and noisy ones go on; the estimate
/// reached meets the target when no pixel hit the maximum; a harder target
/// costs more samples.
#[test]
fn pixels_stop_where_their_estimate_meets_the_target() {
    let scene = load("checkerboard_mip.toml");
    let options = small(48, 36, RenderMode::Trace, None);
    let at = |psnr: f64| {
        render(
            &scene,
            &options,
            AdaptiveOptions {
                target: Some(ErrorTarget::Psnr(psnr)),
                min_spp: 8,
                max_spp: 1024,
            },
        )
    };
    let easy = at(32.0);
    let hard = at(40.0);
    for output in [&easy, &hard] {
        assert_eq!(output.unconverged_pixels, 0);
        let histogram = output.errors.spp_histogram();
        assert!(histogram.len() > 1, "{histogram:?}");
        // No pixel stops before the second round (8 + 4 samples).
        assert_eq!(histogram[0].0, 12, "{histogram:?}");
    }
    assert!(easy.estimate.psnr >= 32.0, "{:?}", easy.estimate);
    assert!(hard.estimate.psnr >= 40.0, "{:?}", hard.estimate);
    assert!(hard.estimate.mean_spp > 1.5 * easy.estimate.mean_spp);
    // A linear RMSE target stops on the linear estimate.
    let rmse = render(
        &scene,
        &options,
        AdaptiveOptions {
            target: Some(ErrorTarget::Rmse(0.01)),
            min_spp: 8,
            max_spp: 1024,
        },
    );
    assert!(rmse.estimate.rmse <= 0.01, "{:?}", rmse.estimate);
}

/// Progressive rendering: every round reaches the callback with more
/// samples than the last; `Break` ends the render at that round's image.
#[test]
fn progressive_rounds_reach_the_callback_and_can_stop_it() {
    let scene = load("checkerboard_mip.toml");
    let options = small(32, 24, RenderMode::Trace, None);
    let adaptive = AdaptiveOptions {
        target: None,
        min_spp: 4,
        max_spp: 40,
    };
    let mut seen = Vec::new();
    let full = render_progressive(&scene, &options, &adaptive, &mut |report| {
        seen.push((
            report.round,
            report.estimate.mean_spp,
            report.sampling_fraction,
        ));
        ControlFlow::Continue(())
    })
    .unwrap();
    assert_eq!(seen.len() as u32, full.rounds);
    assert!(
        seen.windows(2).all(|pair| pair[1].1 > pair[0].1),
        "{seen:?}"
    );
    assert_eq!(seen.last().unwrap().1, 40.0);
    assert_eq!(seen.last().unwrap().2, 0.0);
    assert!(!full.stopped_early);
    let mut rounds = 0;
    let stopped = render_progressive(&scene, &options, &adaptive, &mut |_| {
        rounds += 1;
        if rounds == 2 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })
    .unwrap();
    assert!(stopped.stopped_early);
    assert_eq!(stopped.rounds, 2);
    assert!(stopped.estimate.mean_spp < 40.0);
    assert!(stopped.estimate.psnr < full.estimate.psnr);
}

#[test]
fn render_cli_targets_an_error_and_reports_it() {
    let dir = scratch_dir("adaptive", "render_cli");
    let image = dir.join("out.png");
    let map_png = dir.join("error.png");
    let map_exr = dir.join("error.exr");
    let scene = example("marble_sphere.toml");
    for map in [&map_png, &map_exr] {
        let output = texl(&[
            "render",
            "--scene",
            path(&scene),
            "--size",
            "40x30",
            "--target-psnr",
            "32",
            "--max-spp",
            "128",
            "--error-map",
            path(map),
            "--stats",
            "-o",
            path(&image),
        ]);
        let text = stderr(&output);
        assert!(output.status.success(), "{text}");
        assert!(
            text.contains("target 32 dB: estimated ") && text.contains("mean "),
            "{text}"
        );
        assert!(text.contains("stats: spp     12:"), "{text}");
        let map_image = image::open(map).unwrap();
        assert_eq!((map_image.width(), map_image.height()), (40, 30));
    }
    assert!(image::open(&image).is_ok());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_adaptive_flags_are_usage_errors() {
    let dir = scratch_dir("adaptive", "bad_flags");
    let scene = example("marble_sphere.toml");
    let out = dir.join("out.png");
    let cases: [(&[&str], &str); 7] = [
        (&["--target-psnr", "30", "--min-spp", "7"], "--min-spp 7"),
        (
            &["--target-psnr", "30", "--max-spp", "4"],
            "below --min-spp",
        ),
        (&["--target-psnr", "70"], "--target-psnr 70"),
        (&["--target-rmse", "-1"], "--target-rmse -1"),
        (&["--min-spp", "8"], "--target"),
        (&["--target-psnr", "30", "--spp", "8"], "--spp"),
        (&["--target-psnr", "30", "--mode", "raster"], "--mode trace"),
    ];
    for (flags, message) in cases {
        let mut args = vec!["render", "--scene", path(&scene), "-o", path(&out)];
        args.extend_from_slice(flags);
        let output = texl(&args);
        let text = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{flags:?}: {text}");
        assert!(text.contains(message), "{flags:?}: {text}");
        assert!(!out.exists());
    }
    // A shard holds fixed-spp accumulators: a target cannot apply to it.
    let shard = dir.join("part.texlshard");
    let output = texl(&[
        "render",
        "--scene",
        path(&scene),
        "-o",
        path(&shard),
        "--shard",
        "0/2",
        "--target-psnr",
        "30",
    ]);
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{text}");
    assert!(
        text.contains("--shard renders a fixed sample count"),
        "{text}"
    );
    assert!(!shard.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn animate_cli_renders_frames_to_a_target() {
    let dir = scratch_dir("adaptive", "animate_cli");
    let frames = dir.join("frame_%02d.png");
    let output = texl(&[
        "animate",
        "--scene",
        path(&example("marble_sphere.toml")),
        "--frames",
        "2",
        "--size",
        "32x24",
        "--target-psnr",
        "30",
        "--max-spp",
        "64",
        "-o",
        path(&frames),
    ]);
    let text = stderr(&output);
    assert!(output.status.success(), "{text}");
    assert!(text.contains("dB or better in every frame"), "{text}");
    assert!(dir.join("frame_00.png").exists() && dir.join("frame_01.png").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
