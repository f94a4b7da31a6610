//! The animated flame (Watt §8.7.3) and `texl::render::studies::animate`: the
//! flame's colour against its formula, computed independently from the
//! noise library; frames that change with time and only with time; the GIF
//! and PNG-sequence writers.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use texl::check::FileSystemLoader;
use texl::ir::specialise::Specialisation;
use texl::noise::fractal::{FractalParams, turbulence4};
use texl::noise::spline_catmull_rom;
use texl::render::RenderOptions;
use texl::render::studies::animate::{
    AnimationSettings, AnimationTarget, BILLBOARD_BACKGROUND, BillboardRectangle, billboard_scene,
    frame_path, render_animation, render_frame,
};
use texl::render::texturing::texl::VmTexture;
use texl::vm::{DEFAULT_LANES, GlobalSlices, compile_source};

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

/// The prelude's `flame_colour` (lang/prelude.texl), restated in Rust over
/// the noise library's Catmull-Rom spline: three splines, clamped.
fn flame_colour_oracle(x: f64) -> [f64; 3] {
    let t = x.clamp(0.0, 1.0);
    let red = [1.0, 1.0, 1.0, 0.95, 0.80, 0.50, 0.0, 0.0];
    let green = [1.0, 1.0, 0.85, 0.50, 0.15, 0.0, 0.0, 0.0];
    let blue = [0.8, 0.8, 0.35, 0.05, 0.0, 0.0, 0.0, 0.0];
    [red, green, blue].map(|knots| spline_catmull_rom(t, &knots).clamp(0.0, 1.0))
}

/// Watt's flame(x, t) = (1 − y/h) flame_colour(|x/b| + turbulence(x + (0, tΔy, 0), t)),
/// Δy = −rise, with 8 octaves of 4D turbulence (a zero footprint).
fn flame_oracle(p: [f64; 3], t: f64, b: f64, h: f64, rise: f64) -> [f64; 3] {
    let fade = (1.0 - p[1] / h).clamp(0.0, 1.0);
    let drifted = [p[0], p[1] - t * rise, p[2]];
    let turbulence = turbulence4(drifted, t, &FractalParams::default());
    flame_colour_oracle((p[0] / b).abs() + turbulence).map(|c| fade * c)
}

/// Evaluates examples/flame.texl through the VM in f64 at `points` and
/// `times`: (colour, opacity) per point.
fn flame_through_vm(points: &[[f64; 3]], times: &[f64]) -> Vec<([f64; 3], f64)> {
    let path = example("flame.texl");
    let source = std::fs::read_to_string(&path).unwrap();
    let compiled = compile_source("flame.texl", &source, &FileSystemLoader, None)
        .unwrap_or_else(|e| panic!("{e}"));
    let program = compiled
        .texture
        .specialise(&Specialisation::default())
        .unwrap();
    let names: Vec<&str> = program.outputs().iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["color", "opacity"]);
    let xs: Vec<f64> = points.iter().map(|p| p[0]).collect();
    let ys: Vec<f64> = points.iter().map(|p| p[1]).collect();
    let zs: Vec<f64> = points.iter().map(|p| p[2]).collect();
    let globals = GlobalSlices {
        p: [&xs, &ys, &zs],
        time: times,
        ..GlobalSlices::empty(points.len())
    };
    let mut lanes = vec![vec![0.0f64; points.len()]; 4];
    let mut slices: Vec<&mut [f64]> = lanes.iter_mut().map(Vec::as_mut_slice).collect();
    let mut scratch = program.new_scratch::<f64, DEFAULT_LANES>();
    program
        .evaluate(&mut scratch, &globals, &mut slices)
        .unwrap();
    (0..points.len())
        .map(|i| ([lanes[0][i], lanes[1][i], lanes[2][i]], lanes[3][i]))
        .collect()
}

#[test]
fn flame_colour_at_base_centre_and_top_edge_matches_watts_formula() {
    // flame.texl's defaults: b = 0.5, h = 2, rise = 0.8.
    let (b, h, rise) = (0.5, 2.0, 0.8);
    let points = [
        [0.0, 0.0, 0.0],   // base centre
        [0.0, 0.0, 0.0],   // base centre, later
        [0.3, 1.0, 0.0],   // halfway up, off centre
        [0.0, 2.0, 0.0],   // top edge, centre
        [-0.45, 2.0, 0.0], // top edge, near the side
    ];
    let times = [0.0, 1.75, 0.5, 0.0, 3.0];
    let results = flame_through_vm(&points, &times);
    for ((point, &t), (colour, _)) in points.iter().zip(&times).zip(&results) {
        let expected = flame_oracle(*point, t, b, h, rise);
        for channel in 0..3 {
            assert!(
                (colour[channel] - expected[channel]).abs() < 1e-9,
                "flame at {point:?}, t = {t}: VM {colour:?}, formula {expected:?}"
            );
        }
    }
    // The base centre is hot (red saturated, some green) and the top edge
    // black and clear: (1 − y/h) = 0 there.
    let (base, _) = results[0];
    assert!(base[0] > 0.9 && base[1] > 0.3, "base centre {base:?}");
    for (colour, opacity) in &results[3..] {
        assert_eq!(*colour, [0.0; 3]);
        assert_eq!(*opacity, 0.0);
    }
    // The two base-centre samples differ only by time: the flame moves.
    assert_ne!(results[0].0, results[1].0);
}

#[test]
fn flame_opacity_is_one_in_the_core_and_zero_outside_the_region() {
    let points = [[0.0, 0.01, 0.0], [0.6, 0.5, 0.0], [2.0, 1.0, 0.0]];
    let results = flame_through_vm(&points, &[0.0, 0.0, 0.0]);
    // Near the base centre the argument is turbulence alone (< 0.4 there
    // for these inputs, see the colour check), so opacity ≈ 1 − y/h.
    let edge = turbulence4([0.0, 0.01, 0.0], 0.0, &FractalParams::default());
    assert!(edge < 0.4, "turbulence at the base centre {edge}");
    assert!((results[0].1 - (1.0 - 0.01 / 2.0)).abs() < 1e-9);
    // Outside |x| <= b the argument exceeds 1: clear and black.
    for (colour, opacity) in &results[1..] {
        assert_eq!(*opacity, 0.0);
        assert_eq!(*colour, [0.0; 3]);
    }
}

fn flame_scene() -> texl::render::Scene {
    let texture = VmTexture::compile_file(&example("flame.texl"), None, []).unwrap();
    billboard_scene(
        Arc::new(texture),
        BillboardRectangle {
            half_width: 0.5,
            height: 2.0,
        },
        BILLBOARD_BACKGROUND,
    )
}

fn small_options() -> RenderOptions {
    RenderOptions {
        width: Some(24),
        height: Some(36),
        samples_per_pixel: Some(1),
        threads: Some(2),
        ..RenderOptions::default()
    }
}

#[test]
fn frames_differ_between_times_and_repeat_at_equal_times() {
    let scene = flame_scene();
    let options = small_options();
    let settings = AnimationSettings {
        frames: 8,
        fps: 12.0,
        start: 0.25,
        adaptive: None,
    };
    assert_eq!(settings.frame_time(6), 0.75);
    let (first, _, _) = render_frame(&scene, &options, &settings, 0).unwrap();
    let (later, _, _) = render_frame(&scene, &options, &settings, 6).unwrap();
    let (later_again, _, _) = render_frame(&scene, &options, &settings, 6).unwrap();
    assert_eq!(later.to_srgb8(), later_again.to_srgb8());
    let changed = first
        .to_srgb8()
        .iter()
        .zip(later.to_srgb8())
        .filter(|(a, b)| **a != *b)
        .count();
    assert!(changed > 100, "only {changed} bytes changed between frames");
    // The flame is lit: its centre column is much brighter than the corners.
    let centre = first.pixel(12, 30);
    let corner = first.pixel(0, 0);
    assert!(centre.x > 0.3, "centre {centre:?}");
    assert!(corner.max_element() < 0.01, "corner {corner:?}");
}

fn scratch_directory(name: &str) -> PathBuf {
    let directory = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&directory);
    std::fs::create_dir_all(&directory).unwrap();
    directory
}

#[test]
fn gif_decodes_with_one_image_per_frame() {
    use image::AnimationDecoder;
    let directory = scratch_directory("animate_gif");
    let path = directory.join("flame.gif");
    let settings = AnimationSettings {
        frames: 3,
        fps: 10.0,
        start: 0.0,
        adaptive: None,
    };
    let mut reported = Vec::new();
    let stats = render_animation(
        &flame_scene(),
        &small_options(),
        &settings,
        &AnimationTarget::Gif(path.clone()),
        |index| reported.push(index),
    )
    .unwrap();
    assert_eq!(stats.frames, 3);
    assert_eq!(reported, [0, 1, 2]);
    let file = std::io::BufReader::new(std::fs::File::open(&path).unwrap());
    let frames = image::codecs::gif::GifDecoder::new(file)
        .unwrap()
        .into_frames()
        .collect_frames()
        .unwrap();
    assert_eq!(frames.len(), 3);
    for frame in &frames {
        assert_eq!(frame.buffer().dimensions(), (24, 36));
        let (numerator, denominator) = frame.delay().numer_denom_ms();
        assert_eq!(numerator / denominator, 100, "10 fps is 100 ms per frame");
    }
    // The temporary file was renamed away.
    let leftovers: Vec<_> = std::fs::read_dir(&directory)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(leftovers.len(), 1, "{leftovers:?}");
}

#[test]
fn png_sequence_writes_numbered_frames() {
    let directory = scratch_directory("animate_png");
    let pattern = directory
        .join("frame_%04d.png")
        .to_string_lossy()
        .into_owned();
    let target = AnimationTarget::from_path(&pattern).unwrap();
    assert_eq!(target, AnimationTarget::PngSequence(pattern.clone()));
    let settings = AnimationSettings {
        frames: 2,
        fps: 24.0,
        start: 1.0,
        adaptive: None,
    };
    render_animation(&flame_scene(), &small_options(), &settings, &target, |_| {}).unwrap();
    for index in 0..2 {
        let path = frame_path(&pattern, index);
        assert!(path.ends_with(format!("frame_{index:04}.png")));
        let frame = image::open(&path).unwrap();
        assert_eq!((frame.width(), frame.height()), (24, 36));
    }
    assert!(!frame_path(&pattern, 2).exists());
}

#[test]
fn targets_and_settings_are_checked() {
    assert!(matches!(
        AnimationTarget::from_path("out.gif"),
        Ok(AnimationTarget::Gif(_))
    ));
    assert!(AnimationTarget::from_path("out.png").is_err());
    assert!(AnimationTarget::from_path("frames_%04d.gif").is_err());
    for bad in [
        AnimationSettings {
            frames: 0,
            ..AnimationSettings::default()
        },
        AnimationSettings {
            fps: 0.0,
            ..AnimationSettings::default()
        },
        AnimationSettings {
            start: f32::NAN,
            ..AnimationSettings::default()
        },
    ] {
        assert!(bad.validate().is_err(), "{bad:?}");
    }
}
