//! The quality knobs end to end: each one changes what it should,
//! and equals the noise library's own function for that setting.
//!
//! - noise basis: the VM in f64 equals `noise::basis_noise3/4` and the
//!   fractal sums with `FractalParams::basis` bit for bit; a script's
//!   explicit `vnoise` (value noise) keeps its meaning;
//! - band-limiting off: `turbulence(p)` equals the plain 8-octave sum, and
//!   the footprint global is no longer read;
//! - octave cap: equals an explicit octave count;
//! - precision: f64 textures agree with f32 within tolerance, not bitwise;
//! - mip-mapping off: a mip-mapped image render changes, and equals the
//!   same scene with `filter = "bilinear"`;
//! - bump override: reaches every material;
//! - the CLI flags and presets, with exit code 2 for bad values.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use texl::check::FileSystemLoader;
use texl::ir::GlobalLane;
use texl::ir::quality::NoiseQuality;
use texl::ir::specialise::Specialisation;
use texl::noise::{self, FractalParams, NoiseBasis};
use texl::render::scene::default_scene::DefaultObject;
use texl::render::studies::quality::{
    QualityPreset, RenderQuality, default_scene_with_quality, load_scene_with_quality,
};
use texl::render::texturing::bump::BumpMethod;
use texl::render::texturing::texl::{Precision, TextureQuality};
use texl::render::{Image, RenderOptions, load_scene, render_scene};
use texl::vm::{DEFAULT_LANES, GlobalSlices, Program, compile_source_with_quality};

fn repo_path(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(relative)
}

/// Sample points (x, y, z, t, footprint): spread over several lattice
/// cells, negative coordinates included, footprints from 0 to coarse.
fn sample_points() -> Vec<[f64; 5]> {
    (0..97)
        .map(|i| {
            let i = i as f64;
            [
                i * 0.173 - 7.9,
                (i * 0.61).sin() * 5.0 + 0.37,
                i * -0.047 + 2.2,
                i * 0.031,
                (i * 0.37).fract() * 0.2,
            ]
        })
        .collect()
}

fn compile(source: &str, quality: &NoiseQuality) -> Program {
    let compiled =
        compile_source_with_quality("knob.texl", source, &FileSystemLoader, None, quality)
            .unwrap_or_else(|error| panic!("{error}"));
    compiled
        .texture
        .specialise(&Specialisation::default())
        .unwrap()
}

/// The texture's single float output at every point, in f64.
fn evaluate(program: &Program, points: &[[f64; 5]]) -> Vec<f64> {
    let column = |k: usize| -> Vec<f64> { points.iter().map(|p| p[k]).collect() };
    let (xs, ys, zs, ts, fps) = (column(0), column(1), column(2), column(3), column(4));
    let globals = GlobalSlices {
        p: [&xs, &ys, &zs],
        time: &ts,
        footprint: &fps,
        ..GlobalSlices::empty(points.len())
    };
    let mut values = vec![0.0f64; points.len()];
    let mut scratch = program.new_scratch::<f64, DEFAULT_LANES>();
    program
        .evaluate(&mut scratch, &globals, &mut [&mut values])
        .unwrap();
    values
}

fn with_basis(basis: NoiseBasis) -> NoiseQuality {
    NoiseQuality {
        basis,
        ..NoiseQuality::DEFAULT
    }
}

fn params(octaves: u32, basis: NoiseBasis) -> FractalParams {
    FractalParams {
        max_octaves: octaves,
        lacunarity: 2.0,
        gain: 0.5,
        basis,
        lattice: texl::noise::NoiseLattice::Perlin,
    }
}

/// `a == b` bit for bit, with the point in the message.
fn assert_bitwise(got: &[f64], expected: impl Fn(&[f64; 5]) -> f64, what: &str) {
    for (point, &value) in sample_points().iter().zip(got) {
        let wanted = expected(point);
        assert_eq!(
            value.to_bits(),
            wanted.to_bits(),
            "{what} at {point:?}: VM {value}, noise library {wanted}"
        );
    }
}

fn differs_somewhere(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).any(|(x, y)| (x - y).abs() > 1e-6)
}

#[test]
fn every_basis_is_the_noise_library_function_of_that_basis() {
    let points = sample_points();
    let default_noise = evaluate(
        &compile("texture t() -> float { noise(P) }", &NoiseQuality::DEFAULT),
        &points,
    );
    for basis in NoiseBasis::ALL {
        let quality = with_basis(basis);
        let noise3 = evaluate(
            &compile("texture t() -> float { noise(P) }", &quality),
            &points,
        );
        assert_bitwise(
            &noise3,
            |p| noise::basis_noise3(basis, p[0], p[1], p[2]),
            &format!("noise(P) under {basis:?}"),
        );
        let noise4 = evaluate(
            &compile("texture t() -> float { noise(P, time) }", &quality),
            &points,
        );
        assert_bitwise(
            &noise4,
            |p| noise::basis_noise4(basis, p[0], p[1], p[2], p[3]),
            &format!("noise(P, time) under {basis:?}"),
        );
        let turbulence = evaluate(
            &compile("texture t() -> float { turbulence(P) }", &quality),
            &points,
        );
        assert_bitwise(
            &turbulence,
            |p| noise::turbulence3_bandlimited([p[0], p[1], p[2]], p[4], &params(8, basis)),
            &format!("band-limited turbulence(P) under {basis:?}"),
        );
        let fbm4 = evaluate(
            &compile("texture t() -> float { fbm(P, time, 5) }", &quality),
            &points,
        );
        assert_bitwise(
            &fbm4,
            |p| noise::fbm4([p[0], p[1], p[2]], p[3], &params(5, basis)),
            &format!("fbm(P, time, 5) under {basis:?}"),
        );
        assert_eq!(
            basis != NoiseBasis::GradientQuintic,
            differs_somewhere(&noise3, &default_noise),
            "{basis:?} must change noise(P) exactly when it is not the default"
        );
    }
}

#[test]
fn an_explicit_vnoise_call_keeps_its_meaning_under_any_basis() {
    let points = sample_points();
    let source = "texture t() -> float { vnoise(P) + vnoise(P, time) }";
    for basis in NoiseBasis::ALL {
        let values = evaluate(&compile(source, &with_basis(basis)), &points);
        assert_bitwise(
            &values,
            |p| {
                noise::value_noise3_cubic(p[0], p[1], p[2])
                    + noise::value_noise4_linear(p[0], p[1], p[2], p[3])
            },
            &format!("vnoise under {basis:?}"),
        );
    }
}

#[test]
fn band_limit_off_is_the_plain_eight_octave_sum_and_reads_no_footprint() {
    let points = sample_points();
    let source = "texture t() -> float { turbulence(P * 3.0) + fbm(P) }";
    let off = NoiseQuality {
        band_limit: false,
        ..NoiseQuality::DEFAULT
    };
    let program_off = compile(source, &off);
    let values_off = evaluate(&program_off, &points);
    assert_bitwise(
        &values_off,
        |p| {
            let scaled = [p[0] * 3.0, p[1] * 3.0, p[2] * 3.0];
            noise::turbulence3(scaled, &params(8, NoiseBasis::GradientQuintic))
                + noise::fbm3([p[0], p[1], p[2]], &params(8, NoiseBasis::GradientQuintic))
        },
        "turbulence + fbm with band-limiting off",
    );
    let explicit = evaluate(
        &compile(
            "texture t() -> float { turbulence(P * 3.0, 8) + fbm(P, 8) }",
            &NoiseQuality::DEFAULT,
        ),
        &points,
    );
    assert_eq!(values_off, explicit);
    let program_on = compile(source, &NoiseQuality::DEFAULT);
    assert!(
        differs_somewhere(&evaluate(&program_on, &points), &values_off),
        "non-zero footprints must drop octaves when band-limiting is on"
    );
    // The footprint slice is dead code: the global is not even loaded.
    let footprint = GlobalLane::Footprint.index();
    assert!(program_on.code().globals[footprint].is_some());
    assert!(program_off.code().globals[footprint].is_none());
    assert!(program_off.counts().instructions < program_on.counts().instructions);
}

#[test]
fn the_octave_cap_equals_an_explicit_octave_count() {
    let points = sample_points();
    let capped = NoiseQuality {
        octave_cap: Some(3),
        ..NoiseQuality::DEFAULT
    };
    // A fixed count above the cap is cut to the cap; below it, untouched.
    let values = evaluate(
        &compile(
            "texture t() -> float { turbulence(P, 6) + fbm(P, time, 2) }",
            &capped,
        ),
        &points,
    );
    let expected = evaluate(
        &compile(
            "texture t() -> float { turbulence(P, 3) + fbm(P, time, 2) }",
            &NoiseQuality::DEFAULT,
        ),
        &points,
    );
    assert_eq!(values, expected);
    // A band-limited call's cap: 3 octaves at most, still band-limited.
    let band = evaluate(
        &compile("texture t() -> float { turbulence(P) }", &capped),
        &points,
    );
    assert_bitwise(
        &band,
        |p| {
            noise::turbulence3_bandlimited(
                [p[0], p[1], p[2]],
                p[4],
                &params(3, NoiseBasis::GradientQuintic),
            )
        },
        "band-limited turbulence capped at 3 octaves",
    );
}

#[test]
fn basis_and_cap_combine_in_one_call() {
    let points = sample_points();
    let quality = NoiseQuality {
        basis: NoiseBasis::GradientCubicFade,
        band_limit: false,
        octave_cap: Some(4),
        ..NoiseQuality::DEFAULT
    };
    let values = evaluate(
        &compile("texture t() -> float { turbulence(P, time) }", &quality),
        &points,
    );
    assert_bitwise(
        &values,
        |p| {
            noise::turbulence4(
                [p[0], p[1], p[2]],
                p[3],
                &params(4, NoiseBasis::GradientCubicFade),
            )
        },
        "4D turbulence, gradient-cubic, unfiltered, 4 octaves",
    );
}

fn small_render(scene: &texl::render::Scene) -> Image {
    let options = RenderOptions {
        width: Some(48),
        height: Some(36),
        samples_per_pixel: Some(1),
        threads: Some(1),
        ..RenderOptions::default()
    };
    render_scene(scene, &options).unwrap().image
}

fn marble_render(quality: &RenderQuality) -> Image {
    let scene = default_scene_with_quality(
        &repo_path("examples/marble.texl"),
        None,
        &BTreeMap::new(),
        DefaultObject::Sphere,
        quality,
    )
    .unwrap();
    small_render(&scene)
}

#[test]
fn f64_textures_agree_with_f32_but_are_computed_differently() {
    let f32_image = marble_render(&RenderQuality::DEFAULT);
    let f64_image = marble_render(&RenderQuality {
        texture: TextureQuality {
            precision: Precision::F64,
            ..TextureQuality::DEFAULT
        },
        ..RenderQuality::DEFAULT
    });
    let mut largest_difference = 0.0f32;
    for (a, b) in f32_image.pixels.iter().zip(&f64_image.pixels) {
        largest_difference = largest_difference.max((*a - *b).abs().max_element());
    }
    // f32 noise is within 1e-5 of the reference near the origin; marble
    // amplifies it through sin and a spline, so allow 1e-3 in radiance.
    assert!(largest_difference < 1e-3, "{largest_difference}");
    assert_ne!(
        f32_image.pixels, f64_image.pixels,
        "the f64 path must not silently evaluate in f32"
    );
}

#[test]
fn a_noise_basis_changes_a_rendered_texture() {
    let reference = marble_render(&RenderQuality::DEFAULT);
    for basis in [
        NoiseBasis::ValueLinear,
        NoiseBasis::ValueCubic,
        NoiseBasis::GradientCubicFade,
    ] {
        let image = marble_render(&RenderQuality {
            texture: TextureQuality {
                noise_basis: basis,
                ..TextureQuality::DEFAULT
            },
            ..RenderQuality::DEFAULT
        });
        assert_ne!(image.pixels, reference.pixels, "{basis:?}");
    }
}

#[test]
fn mip_mapping_off_samples_level_zero_bilinearly() {
    let scene_path = repo_path("examples/checkerboard_mip.toml");
    let compiler = RenderQuality::DEFAULT.texture_factory();
    let mipmapped = small_render(
        &load_scene_with_quality(&scene_path, &compiler, &RenderQuality::DEFAULT).unwrap(),
    );
    let no_mip = RenderQuality {
        mip_mapping: false,
        ..RenderQuality::DEFAULT
    };
    let unfiltered =
        small_render(&load_scene_with_quality(&scene_path, &compiler, &no_mip).unwrap());
    assert_ne!(mipmapped.pixels, unfiltered.pixels);
    // Exactly the same scene asking for bilinear filtering itself.
    let text = std::fs::read_to_string(&scene_path).unwrap();
    assert!(text.contains("filter = \"trilinear\""));
    let bilinear_text = text.replace("filter = \"trilinear\"", "filter = \"bilinear\"");
    let bilinear_scene = texl::render::parse_scene(&bilinear_text, &scene_path, &compiler).unwrap();
    assert_eq!(unfiltered.pixels, small_render(&bilinear_scene).pixels);
}

#[test]
fn the_bump_override_reaches_every_material() {
    let scene_path = repo_path("examples/bumpy_sphere.toml");
    let compiler = RenderQuality::DEFAULT.texture_factory();
    let as_written = load_scene(&scene_path, &compiler).unwrap();
    for method in [
        BumpMethod::FiniteDifference,
        BumpMethod::AutomaticDifferentiation,
    ] {
        let quality = RenderQuality {
            bump_method: Some(method),
            ..RenderQuality::DEFAULT
        };
        let scene = load_scene_with_quality(&scene_path, &compiler, &quality).unwrap();
        assert!(!scene.materials.is_empty());
        for material in &scene.materials {
            assert_eq!(material.bump.method, method, "material {}", material.name);
        }
    }
    // No override: the scene's own methods.
    let untouched =
        load_scene_with_quality(&scene_path, &compiler, &RenderQuality::DEFAULT).unwrap();
    let methods = |scene: &texl::render::Scene| -> Vec<BumpMethod> {
        scene.materials.iter().map(|m| m.bump.method).collect()
    };
    assert_eq!(methods(&untouched), methods(&as_written));
}

#[test]
fn presets_are_one_table() {
    let draft = QualityPreset::Draft.settings();
    let best = QualityPreset::Best.settings();
    assert!(draft.samples_per_pixel < best.samples_per_pixel);
    assert_eq!(best.quality.texture.precision, Precision::F64);
    assert_eq!(
        QualityPreset::Good.settings().quality,
        RenderQuality::DEFAULT
    );
}

// --- the command line -------------------------------------------------------

fn texl(args: &[&str]) -> (i32, String, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_texl"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    (
        output.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&output.stdout).into_owned(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

#[test]
fn bad_knob_values_are_usage_errors_naming_the_choices() {
    let marble = "examples/marble.texl";
    let cases: [(&[&str], &str); 6] = [
        (&["render", marble, "--quality", "ultra"], "draft"),
        (
            &["render", marble, "--noise-basis", "perlin"],
            "value-linear",
        ),
        (&["render", marble, "--precision", "f16"], "f64"),
        (&["render", marble, "--bump-method", "analytic"], "fd"),
        (
            &["animate", marble, "--frames", "2", "--max-octaves", "0"],
            "0",
        ),
        (
            &["disasm", marble, "--noise-basis", "simplex"],
            "gradient-quintic",
        ),
    ];
    for (args, mentioned) in cases {
        let (code, _, stderr) = texl(args);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(stderr.contains("invalid value"), "{args:?}: {stderr}");
        assert!(stderr.contains(mentioned), "{args:?}: {stderr}");
    }
}

#[test]
fn the_help_documents_every_knob() {
    for command in ["render", "animate"] {
        let (code, stdout, _) = texl(&[command, "--help"]);
        assert_eq!(code, 0);
        for flag in [
            "--quality",
            "--precision",
            "--noise-basis",
            "--no-band-limit",
            "--max-octaves",
            "--bump-method",
            "--no-mip",
        ] {
            assert!(stdout.contains(flag), "{command} --help lacks {flag}");
        }
    }
    for command in ["eval", "disasm"] {
        let (_, stdout, _) = texl(&[command, "--help"]);
        for flag in ["--noise-basis", "--no-band-limit", "--max-octaves"] {
            assert!(stdout.contains(flag), "{command} --help lacks {flag}");
        }
    }
}

#[test]
fn disasm_and_eval_follow_the_noise_flags() {
    let (code, stdout, stderr) = texl(&[
        "disasm",
        "examples/marble.texl",
        "--noise-basis",
        "value-cubic",
        "--max-octaves",
        "3",
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("turbulence3band[value-cubic]") && stdout.contains("octaves=3"),
        "{stdout}"
    );
    let (_, unfiltered, _) = texl(&["disasm", "examples/marble.texl", "--no-band-limit"]);
    assert!(!unfiltered.contains("= footprint"), "{unfiltered}");
    assert!(!unfiltered.contains("turb3b"), "{unfiltered}");

    let at = ["eval", "examples/noise.texl", "--at", "0.3,1.7,-2.2"];
    let (_, default_value, _) = texl(&at);
    let (code, value_linear, stderr) =
        texl(&[&at[..], &["--noise-basis", "value-linear"]].concat());
    assert_eq!(code, 0, "{stderr}");
    assert_ne!(default_value, value_linear);
}

#[test]
fn render_takes_the_preset_samples_unless_spp_is_given() {
    let directory = std::env::temp_dir().join(format!("texl-quality-{}", std::process::id()));
    std::fs::create_dir_all(&directory).unwrap();
    let output = directory.join("draft.png");
    let output = output.to_str().unwrap();
    let draft_spp = QualityPreset::Draft.settings().samples_per_pixel;
    let (code, _, stderr) = texl(&[
        "render",
        "examples/marble.texl",
        "--size",
        "8x8",
        "--quality",
        "draft",
        "-o",
        output,
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stderr.contains(&format!("{draft_spp} spp")), "{stderr}");
    let (code, _, stderr) = texl(&[
        "render",
        "examples/marble.texl",
        "--size",
        "8x8",
        "--quality",
        "best",
        "--spp",
        "2",
        "--no-mip",
        "--bump-method",
        "fd",
        "-o",
        output,
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stderr.contains(", 2 spp"), "{stderr}");
    let _ = std::fs::remove_dir_all(&directory);
}
