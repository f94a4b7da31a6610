//! Numerical stability at the extremes: one suite, one
//! documented case per function. Every case asserts that nothing panics and
//! that no NaN or ∞ reaches the output, and states (and asserts) a bound on
//! the error wherever one can be stated. The figures and the table of cases
//! are in `docs/EXTREMES.md`; print the measured figures with
//!
//! ```text
//! cargo test --profile ci --test extremes -- --nocapture
//! ```
//!
//! Images are small (at most 64×48, 1–4 spp) so the suite stays fast.

mod common;

use common::psnr::psnr_srgb8;
use glam::{Vec2, Vec3, Vec4};
use std::path::{Path, PathBuf};
use texl::check::MemoryLoader;
use texl::ir::specialise::Specialisation;
use texl::lanes::Real;
use texl::render::geometry::light::Light;
use texl::render::texturing::texl::VmTextureFactory;
use texl::render::{
    Image, RenderMode, RenderOptions, RenderOutput, Scene, parse_scene, render_scene,
};
use texl::texture::bump::{FALLBACK_BUMP_STEP, MIN_COSINE_TO_GEOMETRIC_NORMAL};
use texl::texture::mipmap::{MipMap, SamplerSettings};
use texl::texture::{blinn_bump_normal, bump_finite_difference_step, gradient_bump_normal};
use texl::vm::{GlobalSlices, Program, compile_source};

// ---------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------

/// A fresh scratch directory for one case's scene and texture files.
fn scratch_directory(case: &str) -> PathBuf {
    let directory =
        std::env::temp_dir().join(format!("texl-extremes-{}-{case}", std::process::id()));
    std::fs::create_dir_all(&directory).unwrap();
    directory
}

/// Writes `files` (name, contents) into `directory` and parses `scene_text`
/// as if it were `directory/scene.toml`, so relative texture paths resolve.
fn scene_in(directory: &Path, scene_text: &str, files: &[(&str, &str)]) -> Scene {
    for (name, contents) in files {
        std::fs::write(directory.join(name), contents).unwrap();
    }
    parse_scene(
        scene_text,
        &directory.join("scene.toml"),
        &VmTextureFactory::default(),
    )
    .unwrap_or_else(|error| panic!("{error}\n{scene_text}"))
}

/// A scene whose only file references are to `examples/` (images).
fn example_relative_scene(scene_text: &str) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/extremes_case.toml");
    parse_scene(scene_text, &path, &VmTextureFactory::default())
        .unwrap_or_else(|error| panic!("{error}\n{scene_text}"))
}

fn render_with(scene: &Scene, width: u32, height: u32, spp: u32, mode: RenderMode) -> RenderOutput {
    render_scene(
        scene,
        &RenderOptions {
            width: Some(width),
            height: Some(height),
            samples_per_pixel: Some(spp),
            threads: Some(2),
            mode,
            ..RenderOptions::default()
        },
    )
    .expect("render settings are valid")
}

fn render_small(scene: &Scene, width: u32, height: u32, spp: u32) -> RenderOutput {
    render_with(scene, width, height, spp, RenderMode::Trace)
}

/// The film holds only finite, non-negative radiance, and the PNG the user
/// gets decodes to the film's size.
fn assert_image_finite(image: &Image, what: &str) {
    assert_eq!(
        image.pixels.len(),
        (image.width * image.height) as usize,
        "{what}"
    );
    for (index, pixel) in image.pixels.iter().enumerate() {
        assert!(
            pixel.is_finite() && pixel.min_element() >= 0.0,
            "{what}: pixel {index} is {pixel:?}"
        );
    }
    assert_eq!(
        image.to_srgb8().len(),
        3 * image.pixels.len(),
        "{what}: 8-bit encoding"
    );
}

/// Finite film and not a single NaN or ∞ sample replaced along the way.
fn assert_clean(output: &RenderOutput, what: &str) {
    assert_image_finite(&output.image, what);
    assert_eq!(
        (output.stats.nan_samples, output.stats.infinite_samples),
        (0, 0),
        "{what}: NaN / infinite samples were replaced"
    );
}

fn bits(image: &Image) -> Vec<u32> {
    image
        .pixels
        .iter()
        .flat_map(|p| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()])
        .collect()
}

/// A `.texl` texture compiled and specialised with its defaults.
fn compile_texture(source: &str) -> Program {
    compile_source("extremes.texl", source, &MemoryLoader::default(), None)
        .unwrap_or_else(|error| panic!("{error}"))
        .texture
        .specialise(&Specialisation::default())
        .unwrap()
}

/// One float output of `program` at `points`, with the given footprints,
/// in precision `R` (the batched VM in f32 or f64).
fn evaluate_points<R: Real>(program: &Program, points: &[[R; 3]], footprints: &[R]) -> Vec<R> {
    let lanes: [Vec<R>; 3] = std::array::from_fn(|axis| points.iter().map(|p| p[axis]).collect());
    let globals = GlobalSlices {
        p: [&lanes[0], &lanes[1], &lanes[2]],
        footprint: footprints,
        ..GlobalSlices::empty(points.len())
    };
    let mut values = vec![R::ZERO; points.len()];
    program
        .evaluate(
            &mut program.new_scratch::<R, 32>(),
            &globals,
            &mut [values.as_mut_slice()],
        )
        .unwrap();
    values
}

/// Deterministic points in the unit cube (a Weyl sequence: no RNG crate).
fn unit_cube_points(count: usize) -> Vec<[f64; 3]> {
    let generators = [
        0.819_172_513_396_164_4,
        0.671_043_606_703_789_2,
        0.549_700_477_901_970_4,
    ];
    (1..=count)
        .map(|i| std::array::from_fn(|axis| (0.5 + i as f64 * generators[axis]).fract()))
        .collect()
}

/// The spacing of f32 values at magnitude `x` (one unit in the last place).
fn f32_ulp(x: f64) -> f64 {
    let x = (x.abs() as f32).max(f32::MIN_POSITIVE);
    (f32::from_bits(x.to_bits() + 1) - x) as f64
}

fn f64_ulp(x: f64) -> f64 {
    let x = x.abs().max(f64::MIN_POSITIVE);
    f64::from_bits(x.to_bits() + 1) - x
}

// ---------------------------------------------------------------------------
// 1. Coordinates far from (and very near) the origin: texture evaluation
// ---------------------------------------------------------------------------

/// The texture frequency of the precision study: `P * 4` (features about
/// 0.25 units across, marble's default scale).
const TEXTURE_SCALE: f64 = 4.0;
/// Improved noise repeats every 256 lattice cells, so at `TEXTURE_SCALE` = 4
/// a texture of `noise(P * 4)` (and every fBm octave of it) repeats every
/// 64 units. That is the oracle: at a distance d that is a multiple of 64,
/// the exact value at `d + o` is the value at `o`, evaluated near the
/// origin in f64 (where the VM matches Perlin's reference to 1e-12).
const PERIOD: f64 = 256.0 / TEXTURE_SCALE;
/// The distances of the study (each rounded to a multiple of `PERIOD`
/// except the tiny one, which is a scale, not an offset).
const DISTANCES: [f64; 10] = [1e-6, 64.0, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9];

struct PrecisionRow {
    distance: f64,
    f32_ulp: f64,
    f32_max_error: f64,
    f32_rms_error: f64,
    f64_max_error: f64,
    /// The f64 VM fed the f32-rounded point: what the renderer's f64 knob
    /// computes, since shading points reach textures as f32.
    f64_of_f32_point_max_error: f64,
}

/// Measures f32 and f64 VM error against the periodic oracle for `source`
/// (a texture of `P` alone) at every distance of [`DISTANCES`].
fn precision_study(source: &str) -> Vec<PrecisionRow> {
    let program = compile_texture(source);
    let offsets = unit_cube_points(512);
    DISTANCES
        .iter()
        .map(|&target| {
            // Tiny coordinates: the points themselves are of size 1e-6 and
            // the truth is the f64 value at the same point. Otherwise the
            // points are d + o with d a multiple of the period.
            let tiny = target < 1.0;
            let distance = if tiny {
                target
            } else {
                (target / PERIOD).round().max(1.0) * PERIOD
            };
            let far: Vec<[f64; 3]> = offsets
                .iter()
                .map(|o| {
                    if tiny {
                        o.map(|c| c * distance)
                    } else {
                        o.map(|c| c + distance)
                    }
                })
                .collect();
            let truth_points: Vec<[f64; 3]> = if tiny { far.clone() } else { offsets.clone() };
            let zero64 = vec![0.0f64; far.len()];
            let zero32 = vec![0.0f32; far.len()];
            let truth = evaluate_points::<f64>(&program, &truth_points, &zero64);
            let far64 = evaluate_points::<f64>(&program, &far, &zero64);
            let far32_points: Vec<[f32; 3]> = far.iter().map(|p| p.map(|c| c as f32)).collect();
            let far32 = evaluate_points::<f32>(&program, &far32_points, &zero32);
            let widened: Vec<[f64; 3]> = far32_points.iter().map(|p| p.map(f64::from)).collect();
            let far64_of_rounded = evaluate_points::<f64>(&program, &widened, &zero64);
            let f64_of_f32_point_max_error = truth
                .iter()
                .zip(&far64_of_rounded)
                .map(|(&exact, &value)| (value - exact).abs())
                .fold(0.0f64, f64::max);
            let mut f32_max_error = 0.0f64;
            let mut f32_squared = 0.0f64;
            let mut f64_max_error = 0.0f64;
            for ((&exact, &double), &single) in truth.iter().zip(&far64).zip(&far32) {
                assert!(
                    double.is_finite() && single.is_finite(),
                    "{source} at {distance}"
                );
                let single_error = (single as f64 - exact).abs();
                f32_max_error = f32_max_error.max(single_error);
                f32_squared += single_error * single_error;
                f64_max_error = f64_max_error.max((double - exact).abs());
            }
            PrecisionRow {
                distance,
                f32_ulp: f32_ulp(distance),
                f32_max_error,
                f32_rms_error: (f32_squared / truth.len() as f64).sqrt(),
                f64_max_error,
                f64_of_f32_point_max_error,
            }
        })
        .collect()
}

/// A bound on |∇ noise| for Perlin's improved noise, in value per lattice
/// cell. Each of the 8 corner terms is a gradient of length ≤ √2 dotted
/// with an offset, times a quintic fade whose slope is at most 15/8;
/// summing the worst cases gives about 8; the measured maximum is near 2.
/// fBm's octaves add ∑ 2^i / 2^i = one such term per octave.
const NOISE_GRADIENT_BOUND: f64 = 8.0;

/// The error bound of a texture `noise(P * s)` (or `octaves` of fBm) at
/// distance d in a precision whose spacing at x is `ulp(x)`, while the
/// position error is a small fraction of a lattice cell: the input rounds
/// by half an ulp of d per axis, and `P * s` rounds again by half an ulp
/// of s·d, so the lattice-space error is at most √3 (s ulp(d) + ulp(s d)) / 2;
/// times the gradient bound per octave (weights 1/2^i), plus the
/// precision's own evaluation error per octave (`accuracy`: 1e-5 in f32,
/// 1e-12 in f64, the DESIGN accuracy bars).
fn noise_error_bound(distance: f64, octaves: u32, ulp: fn(f64) -> f64, accuracy: f64) -> f64 {
    let mut bound = 0.0;
    for octave in 0..octaves {
        let frequency = TEXTURE_SCALE * 2f64.powi(octave as i32);
        let lattice_error =
            3f64.sqrt() * 0.5 * (frequency * ulp(distance) + ulp(frequency * distance));
        bound += NOISE_GRADIENT_BOUND * lattice_error / 2f64.powi(octave as i32);
    }
    bound + accuracy * octaves as f64
}

fn print_precision_table(title: &str, rows: &[PrecisionRow]) {
    println!("\n{title}");
    println!(
        "| distance | f32 ulp | ulp / feature (0.25) | f32 max error | f32 RMS error | f64 max error | f64 of the f32 point, max error |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|");
    for row in rows {
        println!(
            "| {:.0e} | {:.3e} | {:.2e} | {:.2e} | {:.2e} | {:.2e} | {:.2e} |",
            row.distance,
            row.f32_ulp,
            row.f32_ulp / (1.0 / TEXTURE_SCALE),
            row.f32_max_error,
            row.f32_rms_error,
            row.f64_max_error,
            row.f64_of_f32_point_max_error
        );
    }
}

/// Asserts the precision bounds on one study: f32 within
/// [`noise_error_bound`] while the finest octave's position error is at
/// most a quarter of a lattice cell, otherwise only finite and within the
/// texture's range (`range_error`); f64 within its bound everywhere; and
/// f64 arithmetic on the f32-rounded point (the renderer's f64 knob)
/// within the bound of the input rounding alone.
fn assert_precision_bounds(rows: &[PrecisionRow], octaves: u32, range_error: f64) {
    let finest = TEXTURE_SCALE * 2f64.powi(octaves as i32 - 1);
    for row in rows {
        if finest * row.f32_ulp <= 0.25 {
            let bound = noise_error_bound(row.distance, octaves, f32_ulp, 1e-5);
            assert!(
                row.f32_max_error <= bound,
                "f32 at {:e}: max error {:e} over the bound {bound:e}",
                row.distance,
                row.f32_max_error
            );
        } else {
            assert!(
                row.f32_max_error <= range_error,
                "f32 at {:e}",
                row.distance
            );
        }
        // f64 arithmetic on an f32-rounded point: only the input's half
        // ulp per axis remains, √3 ulp_f32(d) / 2 per unit of frequency,
        // and it can never beat f64 nor (much) lose to f32.
        if finest * row.f32_ulp <= 0.25 {
            let mut input_only = 1e-12 * octaves as f64;
            for octave in 0..octaves {
                let frequency = TEXTURE_SCALE * 2f64.powi(octave as i32);
                input_only += NOISE_GRADIENT_BOUND * 3f64.sqrt() * 0.5 * frequency * row.f32_ulp
                    / 2f64.powi(octave as i32);
            }
            assert!(
                row.f64_of_f32_point_max_error <= input_only,
                "f64 of the f32 point at {:e}: {:e} > {input_only:e}",
                row.distance,
                row.f64_of_f32_point_max_error
            );
        }
        let bound = noise_error_bound(row.distance, octaves, f64_ulp, 1e-12);
        assert!(
            row.f64_max_error <= bound,
            "f64 at {:e}: {:e} > {bound:e}",
            row.distance,
            row.f64_max_error
        );
    }
}

/// **World-space noise, f32 vs f64, 1e-6 to 1e9 from the origin.**
/// `noise(P * 4)` (features 0.25 across) at 512 points per distance,
/// against the periodic oracle above. Bounds:
/// * f32, while the position error is below a quarter of a lattice cell
///   (to 1e5): at most [`noise_error_bound`]. At 1e6 the f32 position
///   ulp is 0.0625, a quarter of a feature (max error 0.27, RMS 0.09); at
///   1e7 it is 1.0, four features: the texture is then noise of the
///   rounding, uncorrelated with the truth (RMS error 0.25, the size of
///   the signal). There only finiteness and the range (|error| ≤ 2.2,
///   improved noise stays within about ±1.04) are asserted.
/// * f64 within the same bound with f64's ulp at every distance: 6e-7 at
///   1e9 (its ulp there is 1.2e-7).
/// * The cliff, stated: f32 is good (< 1e-3) to 1e3, and useless (RMS
///   error ≥ 0.1) from 1e7 on.
#[test]
fn world_space_noise_precision_f32_versus_f64() {
    let rows = precision_study("texture t() -> float { noise(P * 4.0) }");
    print_precision_table(
        "noise(P * 4), 512 points per distance (f32 and f64 VM vs the periodic oracle)",
        &rows,
    );
    assert_precision_bounds(&rows, 1, 2.2);
    for row in &rows {
        if row.distance <= 1.1e3 {
            assert!(row.f32_max_error < 1e-3, "f32 at {:e}", row.distance);
        }
        if row.distance >= 1e7 {
            assert!(row.f32_rms_error > 0.1, "f32 at {:e}", row.distance);
        }
    }
}

/// **World-space fBm (5 octaves), f32 vs f64.** The finest octave has 16×
/// the frequency, so f32 loses it 16× nearer: the bound is the sum of the
/// per-octave bounds (weights 1/2^i), asserted while the finest octave's
/// position error is below a quarter cell (to 1e4); beyond, finite and
/// |error| ≤ 4 (fBm's range is (−2, 2)). f64: its bound everywhere
/// (1.2e-6 at 1e9).
#[test]
fn world_space_fbm_precision_f32_versus_f64() {
    let rows = precision_study("texture t() -> float { fbm(P * 4.0, 5) }");
    print_precision_table("fbm(P * 4, 5 octaves), 512 points per distance", &rows);
    assert_precision_bounds(&rows, 5, 4.0);
}

// ---------------------------------------------------------------------------
// 2. Coordinates far from the origin: the renderer
// ---------------------------------------------------------------------------

/// A grey sphere (radius 1) resting on a checked plane at (d, 0, d), a point
/// light and the camera moved along; every offset is a small integer, so
/// the camera and light are exactly translated (the scene file's positions
/// are f64). Textures are in object space, so only the geometry (hits,
/// shadow rays) feels the distance.
fn far_scene_text(distance: f64) -> String {
    let d = distance;
    format!(
        r#"
[render]
background = [0.1, 0.1, 0.12]
ambient = [0.1, 0.1, 0.1]
filter = "box"
[camera]
look_from = [{x0}, 3, {z6}]
look_at = [{x0}, 1, {z0}]
fov = 40
[[lights]]
type = "point"
position = [{x4}, 6, {z3}]
intensity = [40, 40, 40]
[materials.ground]
diffuse = [0.8, 0.8, 0.8]
specular = [0, 0, 0]
texture = {{ native = "checker", parameters = {{ space = "object", frequency = 1.0, color_a = [1, 1, 1], color_b = [0.3, 0.3, 0.3] }} }}
[materials.ball]
model = "blinn_phong"
diffuse = [0.7, 0.3, 0.2]
specular = [0.3, 0.3, 0.3]
shininess = 40
[[objects]]
shape = {{ type = "plane" }}
material = "ground"
translate = [{x0}, 0, {z0}]
[[objects]]
shape = {{ type = "sphere", radius = 1 }}
material = "ball"
translate = [{x0}, 1, {z0}]
"#,
        x0 = d,
        z0 = d,
        z6 = d + 6.0,
        x4 = d + 4.0,
        z3 = d + 3.0,
    )
}

/// **Sphere on a plane translated 1e3 … 1e9 from the origin**, against the
/// same scene at the origin (64×48, 4 spp, PSNR of the 8-bit images).
/// Before the render frame, f32 world coordinates had an ulp of
/// |P| · 1.2e-7, so the world hit point (and every shadow-ray origin) was
/// rounded to 0.0625 at 1e6 and 1.0 at 1e7 (28 and 15 dB were the bounds),
/// at 1e8 no point could be placed on a radius-1 sphere, and at 1e9 the
/// camera's 6-unit offset rounded away (the loader rejected the camera).
/// Now the scene is held in f64 and rendered in f32 relative to a frame
/// origin near the camera (`geometry::frame`). These distances are
/// multiples of the frame's 32-unit grid, so the frame coordinates are the
/// origin scene's own and the images are identical (∞ dB; the
/// render-frame case below moves the scene off the grid). Bound: ≥ 40 dB
/// at every distance, and the rasterizer renders without NaN at each.
#[test]
fn objects_far_from_origin_render_like_at_the_origin() {
    let (width, height, spp) = (64, 48, 4);
    let reference = render_small(
        &example_free_scene(&far_scene_text(0.0)),
        width,
        height,
        spp,
    );
    assert_clean(&reference, "origin");
    println!("\nfar from the origin: sphere on a plane, 64x48, 4 spp, PSNR vs the origin render");
    println!("| distance | f32 ulp | PSNR (dB) | bound (dB) |");
    println!("|---:|---:|---:|---:|");
    for distance in [1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9] {
        let bound_db = 40.0;
        let output = render_small(
            &example_free_scene(&far_scene_text(distance)),
            width,
            height,
            spp,
        );
        assert_clean(&output, &format!("distance {distance:e}"));
        // The rasterizer at the same distance: no NaN, no panic (its
        // shadow-map bias is its own; no bound asserted).
        let raster = render_with(
            &example_free_scene(&far_scene_text(distance)),
            width,
            height,
            1,
            RenderMode::Raster,
        );
        assert_clean(&raster, &format!("raster at distance {distance:e}"));
        let psnr = psnr_srgb8(&reference.image, &output.image);
        println!(
            "| {distance:.0e} | {:.3e} | {psnr:.1} | {bound_db} |",
            f32_ulp(distance),
        );
        assert!(
            psnr >= bound_db,
            "at {distance:e}: {psnr:.1} dB < {bound_db} dB"
        );
    }
}

/// **The f32-vs-f64 knob on a world-space texture far from the origin**
/// (`examples/far_from_origin.toml`: world-space marble at 1e6). Batches
/// carry the frame's exact origin; marble's `sin(stripes · p.x)` is not
/// affine in P before noise, so in f32 a far batch is promoted to f64 at
/// origin + offset — what `--precision f64` does. Bound: both render
/// without NaN, to identical bits. (Before the exact origin, P reached the
/// texture rounded to f32, 1/16 unit at 1e6, and f64 evaluation could not
/// undo that: the two agreed only to 30 dB, both grainy.)
#[test]
fn world_space_marble_far_out_renders_the_same_in_f32_and_f64() {
    use texl::render::texturing::texl::{Precision, TextureQuality};
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/far_from_origin.toml");
    let render_in = |precision: Precision| {
        let compiler = VmTextureFactory::with_quality(TextureQuality {
            precision,
            ..TextureQuality::DEFAULT
        });
        let scene = texl::render::load_scene(&path, &compiler).unwrap();
        render_small(&scene, 64, 48, 2)
    };
    let single = render_in(Precision::F32);
    let double = render_in(Precision::F64);
    assert_clean(&single, "far_from_origin f32");
    assert_clean(&double, "far_from_origin f64");
    let psnr = psnr_srgb8(&single.image, &double.image);
    println!("\nfar_from_origin.toml (world-space marble at 1e6): f32 vs f64 render, {psnr:.1} dB");
    assert_eq!(bits(&single.image), bits(&double.image), "{psnr:.1} dB");
}

/// A scene with no file references (native textures only).
fn example_free_scene(text: &str) -> Scene {
    parse_scene(
        text,
        Path::new("extremes.toml"),
        &VmTextureFactory::default(),
    )
    .unwrap_or_else(|error| panic!("{error}\n{text}"))
}

/// **Shadow acne at the origin and far away**: the lit top of the ground
/// plane, seen where no shadow can fall, must be exactly as bright as the
/// analytic value (ambient + kd I cos θ / r², uniform kd = 0.8 here) in
/// every pixel: a self-intersecting shadow ray would darken some of them
/// (acne). Bound: every such pixel within 1% of the analytic value, at the
/// origin and at 1e6, where the world hit point is rounded to 1/16 unit.
#[test]
fn no_shadow_acne_on_a_lit_plane_near_and_far() {
    for distance in [0.0f64, 1e6] {
        let d = distance;
        let text = format!(
            r#"
[render]
background = [0, 0, 0]
ambient = [0, 0, 0]
filter = "box"
[camera]
look_from = [{d}, 4, {d}]
look_at = [{d}, 0, {dm1}]
fov = 30
[[lights]]
type = "directional"
direction = [0, -1, 0]
radiance = [1, 1, 1]
[materials.ground]
diffuse = [0.8, 0.8, 0.8]
specular = [0, 0, 0]
[[objects]]
shape = {{ type = "plane" }}
material = "ground"
translate = [{d}, 0, {d}]
"#,
            dm1 = d - 1.0
        );
        let output = render_small(&example_free_scene(&text), 48, 32, 1);
        assert_clean(&output, "lit plane");
        for pixel in &output.image.pixels {
            // Light straight down: cos θ = 1, irradiance 1, kd 0.8.
            assert!(
                (pixel.x - 0.8).abs() <= 0.008,
                "acne at distance {distance:e}: {pixel:?}"
            );
        }
    }
}

/// **No acne on the lit top of a box, a capped cylinder and a mesh, near
/// and far.** Each fills the whole frame of a camera looking down at it,
/// lit straight from above (directional, irradiance 1, kd 0.8, ambient 0),
/// so every pixel is exactly 0.8: a shadow ray that re-hit its own face
/// would leave a black pixel. This is the case for the hit projection of
/// box faces and cylinder caps (their o + t d is off by t's rounding) and
/// the mesh's vertex-scaled error. Bound: every pixel within 1 % of 0.8,
/// at the origin and at 1e6 (world points rounded to 1/16 unit).
#[test]
fn no_shadow_acne_on_box_cylinder_and_mesh_faces_near_and_far() {
    let directory = scratch_directory("faces");
    let quad = "v -5 0 5\nv 5 0 5\nv 5 0 -5\nv -5 0 -5\nf 1 2 3\nf 1 3 4\n";
    for shape in [
        "{ type = \"box\", size = [10, 1, 10] }",
        "{ type = \"cylinder\", radius = 5, height = 1, capped = true }",
        "{ type = \"mesh\", file = \"quad.obj\" }",
    ] {
        for distance in [0.0f64, 1e6] {
            let d = distance;
            let text = format!(
                r#"
[render]
background = [0, 0, 0]
ambient = [0, 0, 0]
filter = "box"
[camera]
look_from = [{d}, 6, {dp1}]
look_at = [{d}, 0, {d}]
fov = 30
[[lights]]
type = "directional"
direction = [0, -1, 0]
radiance = [1, 1, 1]
[materials.grey]
diffuse = [0.8, 0.8, 0.8]
specular = [0, 0, 0]
[[objects]]
shape = {shape}
material = "grey"
translate = [{d}, 0, {d}]
"#,
                dp1 = d + 1.0
            );
            let scene = scene_in(&directory, &text, &[("quad.obj", quad)]);
            let output = render_small(&scene, 48, 32, 1);
            let what = format!("{shape} at {distance:e}");
            assert_clean(&output, &what);
            for pixel in &output.image.pixels {
                assert!((pixel.x - 0.8).abs() <= 0.008, "acne on {what}: {pixel:?}");
            }
        }
    }
}

// ---------------------------------------------------------------------------
// 2b. The render frame: f64 scene, f32 relative to the camera
// ---------------------------------------------------------------------------

/// The distances of the render-frame study: about 1e6, 1e9, 1e12 and 1e15,
/// each plus a different offset off the frame's 32-unit grid (a scene on a
/// grid point would render bit-identically to the origin's, which proves
/// less). Every coordinate below is d plus a multiple of 1/8, exact in f64
/// to 2⁵⁰ (the loader's bound, `geometry::frame::MAX_COORDINATE`).
const FRAME_DISTANCES: [f64; 4] = [1e6 + 13.375, 1e9 + 7.625, 1e12 + 21.25, 1e15 + 2.5];

/// A sphere, a mesh (a box-shaped OBJ, flat-shaded) and a ground plane with
/// an object-space checker, lit by a point light that makes both objects
/// cast shadows on the plane, all translated by (d, 0, d) with the camera
/// a few units away. Materials are constant or object space, so only
/// geometry (hits, normals, shadow rays and maps, projection) feels d.
fn frame_scene_text(d: f64) -> String {
    let at = |x: f64, z: f64| (d + x, d + z);
    let (camera_x, camera_z) = at(0.5, 6.5);
    let (look_x, look_z) = at(0.0, 0.0);
    let (light_x, light_z) = at(-3.0, 4.0);
    let (sphere_x, sphere_z) = at(-1.0, 0.0);
    let (mesh_x, mesh_z) = at(1.25, -0.5);
    format!(
        r#"
[render]
background = [0.1, 0.1, 0.12]
ambient = [0.05, 0.05, 0.05]
filter = "box"
[camera]
look_from = [{camera_x}, 3, {camera_z}]
look_at = [{look_x}, 0.5, {look_z}]
fov = 45
[[lights]]
type = "point"
position = [{light_x}, 5, {light_z}]
intensity = [50, 50, 50]
[materials.ground]
diffuse = [0.8, 0.8, 0.8]
specular = [0, 0, 0]
texture = {{ native = "checker", parameters = {{ space = "object", frequency = 1.0, color_a = [1, 1, 1], color_b = [0.3, 0.3, 0.3] }} }}
[materials.ball]
model = "blinn_phong"
diffuse = [0.7, 0.3, 0.2]
specular = [0.3, 0.3, 0.3]
shininess = 40
[materials.block]
diffuse = [0.2, 0.4, 0.7]
specular = [0.1, 0.1, 0.1]
[[objects]]
shape = {{ type = "plane" }}
material = "ground"
translate = [{d}, 0, {d}]
[[objects]]
shape = {{ type = "sphere", radius = 1 }}
material = "ball"
translate = [{sphere_x}, 1, {sphere_z}]
[[objects]]
shape = {{ type = "mesh", file = "block.obj" }}
material = "block"
translate = [{mesh_x}, 0, {mesh_z}]
rotate = [0, 30, 0]
"#
    )
}

/// A 1 × 1.5 × 1 box standing on y = 0, as an OBJ with flat faces
/// (no vertex normals), counter-clockwise seen from outside.
const BLOCK_OBJ: &str = "\
v -0.5 0 -0.5\nv 0.5 0 -0.5\nv 0.5 0 0.5\nv -0.5 0 0.5\n\
v -0.5 1.5 -0.5\nv 0.5 1.5 -0.5\nv 0.5 1.5 0.5\nv -0.5 1.5 0.5\n\
f 1 2 3\nf 1 3 4\nf 5 8 7\nf 5 7 6\nf 1 5 6\nf 1 6 2\n\
f 2 6 7\nf 2 7 3\nf 3 7 8\nf 3 8 4\nf 4 8 5\nf 4 5 1\n";

/// **A sphere, a mesh and a plane with shadows, 1e6 … 1e15 from the
/// origin, camera a few units away**, against the same scene at the
/// origin, traced and rasterized (64×48, 4 spp, PSNR of the 8-bit sRGB
/// images). The scene is held in f64 and each render rounds it once into
/// a frame whose origin is the camera snapped to a 32-unit grid
/// (`geometry::frame`), so every f32 coordinate the renderer sees is a few
/// tens of units at most, wherever the scene is: the far render differs
/// from the origin's only by the rounding of those small coordinates.
/// Bound: ≥ 45 dB at every distance in both modes (measured: see
/// docs/EXTREMES.md; before the frame, 1e8 and beyond had no picture).
#[test]
fn sphere_mesh_and_plane_far_from_origin_render_like_at_the_origin() {
    let directory = scratch_directory("frame");
    let scene_at = |d: f64| {
        scene_in(
            &directory,
            &frame_scene_text(d),
            &[("block.obj", BLOCK_OBJ)],
        )
    };
    let (width, height, spp) = (64, 48, 4);
    let origin_scene = scene_at(0.0);
    let modes = [RenderMode::Trace, RenderMode::Raster];
    let references: Vec<RenderOutput> = modes
        .iter()
        .map(|&mode| {
            let reference = render_with(&origin_scene, width, height, spp, mode);
            assert_clean(&reference, &format!("{mode:?} at the origin"));
            // The origin render shows the scene: shadowed and lit ground.
            let luminance = |p: &Vec3| p.x + p.y + p.z;
            let darkest = reference
                .image
                .pixels
                .iter()
                .map(luminance)
                .fold(f32::INFINITY, f32::min);
            let brightest = reference
                .image
                .pixels
                .iter()
                .map(luminance)
                .fold(0.0, f32::max);
            assert!(
                brightest > 4.0 * darkest,
                "{mode:?}: a flat image ({darkest}, {brightest})"
            );
            reference
        })
        .collect();
    println!(
        "\nrender frame: sphere, mesh and plane with shadows, 64x48, 4 spp, PSNR vs the origin"
    );
    println!("| distance | f32 ulp at d | trace PSNR (dB) | raster PSNR (dB) | bound (dB) |");
    println!("|---:|---:|---:|---:|---:|");
    let mut rows = 0;
    for &distance in &FRAME_DISTANCES {
        let scene = scene_at(distance);
        let psnr: Vec<f64> = modes
            .iter()
            .zip(&references)
            .map(|(&mode, reference)| {
                let output = render_with(&scene, width, height, spp, mode);
                assert_clean(&output, &format!("{mode:?} at {distance:e}"));
                psnr_srgb8(&reference.image, &output.image)
            })
            .collect();
        println!(
            "| {distance:.0e} | {:.1e} | {:.1} | {:.1} | 45 |",
            f32_ulp(distance),
            psnr[0],
            psnr[1]
        );
        for (mode, psnr) in modes.iter().zip(&psnr) {
            assert!(
                *psnr >= 45.0,
                "{mode:?} at {distance:e}: {psnr:.1} dB < 45 dB"
            );
        }
        rows += 1;
    }
    assert_eq!(rows, FRAME_DISTANCES.len());
}

/// **A position beyond the frame's bound is a scene error, with its line.**
/// Past 2⁵⁰ ≈ 1.13e15 f64 spaces values more than 0.25 apart (at 2⁵³ not
/// even the integers), so a camera a few units from what it looks at, or a
/// unit sphere, cannot be placed: the loader says so at the key rather
/// than render a rounded-away scene. Bound: 1e15 + 13.375 loads (the study
/// above renders it); 2e15 is rejected for the camera, a light and an
/// object, each message naming the key, the file and the line.
#[test]
fn positions_beyond_the_frame_bound_are_rejected_at_their_line() {
    let directory = scratch_directory("frame_bound");
    let scene_text = |d: f64| frame_scene_text(d);
    let nearest = scene_in(
        &directory,
        &scene_text(FRAME_DISTANCES[3]),
        &[("block.obj", BLOCK_OBJ)],
    );
    assert_eq!(nearest.objects.len(), 3);
    let far = 2e15;
    let origin_text = scene_text(0.0);
    let cases = [
        (
            "look_from",
            "look_from = [0.5, 3, 6.5]",
            format!("look_from = [{far}, 3, 6.5]"),
        ),
        (
            "position",
            "position = [-3, 5, 4]",
            format!("position = [-3, 5, {far}]"),
        ),
        (
            "translate",
            "translate = [-1, 1, 0]",
            format!("translate = [{far}, 1, 0]"),
        ),
    ];
    for (key, near, rejected) in cases {
        assert!(
            origin_text.contains(near),
            "{key}: {near} not in\n{origin_text}"
        );
        let text = origin_text.replace(near, &rejected);
        let line = text
            .lines()
            .position(|l| l.contains(&rejected))
            .expect("the replaced line")
            + 1;
        let path = directory.join("far.toml");
        let error = parse_scene(&text, &path, &VmTextureFactory::default())
            .err()
            .unwrap_or_else(|| panic!("{key} at {far:e} was accepted"));
        let message = error.to_string();
        assert!(message.contains("too far from the origin"), "{message}");
        assert!(message.contains(&format!("`{key}`")), "{message}");
        assert!(
            message.contains(&format!("far.toml:{line}:")),
            "line {line}: {message}"
        );
    }
}

/// **The pixel probe reports far points exactly.** The renderer shades in
/// f32 offsets from its frame origin; the probe adds the origin back in
/// f64, so the world point it reports for a pixel of the render-frame scene
/// at 1e9 + 7.625 is the origin scene's point for the same pixel plus the
/// translation, to the f32 rounding of the small offset (an absolute f32
/// point would be off by up to 32 there). Bound: every hit sample within
/// 1e-4 of the translated origin point, and the ground's height exactly 0.
#[test]
fn probe_reports_far_world_points_in_f64() {
    let directory = scratch_directory("frame_probe");
    let scene_at = |d: f64| {
        scene_in(
            &directory,
            &frame_scene_text(d),
            &[("block.obj", BLOCK_OBJ)],
        )
    };
    let distance = FRAME_DISTANCES[1];
    let options = RenderOptions {
        width: Some(64),
        height: Some(48),
        samples_per_pixel: Some(2),
        ..RenderOptions::default()
    };
    let mut checked = 0;
    // A ground pixel near the bottom and a sphere pixel left of centre.
    for (x, y) in [(32, 46), (20, 24)] {
        let near = texl::render::probe_pixel(&scene_at(0.0), &options, x, y).unwrap();
        let far = texl::render::probe_pixel(&scene_at(distance), &options, x, y).unwrap();
        for (near, far) in near.samples.iter().zip(&far.samples) {
            let (Some(near), Some(far)) = (&near.hit, &far.hit) else {
                panic!("pixel {x},{y} misses the scene");
            };
            assert_eq!(near.object, far.object);
            let expected = [
                near.p_world[0] + distance,
                near.p_world[1],
                near.p_world[2] + distance,
            ];
            for axis in 0..3 {
                assert!(
                    (far.p_world[axis] - expected[axis]).abs() < 1e-4,
                    "pixel {x},{y} axis {axis}: {:?} vs {expected:?}",
                    far.p_world
                );
            }
            if far.object == 0 {
                assert_eq!(far.p_world[1], 0.0, "the ground is at y = 0");
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 4);
}

/// **A world-space checker far from the origin keeps its cells.** The
/// native checker in world space (`space = "world"` on the material) finds
/// its cell from the exact point, the frame origin plus the f32 offset, in
/// f64. Translated by (1e9 + 8, 0, 1e9 + 8) — an even number of cells,
/// off the frame grid — the checked plane must look as at the origin; with
/// absolute f32 points (ulp 64 at 1e9) there were no cells at all. Bound:
/// ≥ 45 dB against the origin render, trace and raster.
#[test]
fn world_space_checker_far_from_origin_keeps_its_cells() {
    let text = |d: f64| {
        format!(
            r#"
[render]
background = [0.1, 0.1, 0.12]
ambient = [0.2, 0.2, 0.2]
filter = "box"
[camera]
look_from = [{cx}, 3, {cz}]
look_at = [{d}, 0, {d}]
fov = 50
[[lights]]
type = "directional"
direction = [0.2, -1, 0.1]
radiance = [1, 1, 1]
[materials.ground]
diffuse = [0.8, 0.8, 0.8]
specular = [0, 0, 0]
space = "world"
texture = {{ native = "checker", parameters = {{ space = "object", frequency = 1.0, color_a = [1, 1, 1], color_b = [0.2, 0.2, 0.2] }} }}
[[objects]]
shape = {{ type = "plane" }}
material = "ground"
translate = [{d}, 0, {d}]
"#,
            cx = d + 0.25,
            cz = d + 5.0,
        )
    };
    for mode in [RenderMode::Trace, RenderMode::Raster] {
        let reference = render_with(&example_free_scene(&text(0.0)), 64, 48, 2, mode);
        let far = render_with(&example_free_scene(&text(1e9 + 8.0)), 64, 48, 2, mode);
        assert_clean(&far, "world-space checker at 1e9");
        let psnr = psnr_srgb8(&reference.image, &far.image);
        println!("world-space checker at 1e9 + 8, {mode:?}: {psnr:.1} dB");
        assert!(psnr >= 45.0, "{mode:?}: {psnr:.1} dB");
    }
}

// ---------------------------------------------------------------------------
// 3. Cameras inside objects and grazing rays
// ---------------------------------------------------------------------------

/// **Camera inside a sphere, light at its centre.** Every camera ray hits
/// the inside of the sphere head-on at distance r, with the facing normal
/// pointing back at the centre, so every pixel is exactly
/// kd (ambient + I / r²) (Phong diffuse, N·L = 1, no specular). Bound:
/// every pixel within 1e-4 relative of that (rounding only); a missed
/// inside hit would show the background, a self-shadowed one only ambient.
#[test]
fn camera_inside_a_sphere_sees_a_uniformly_lit_inside() {
    let (radius, intensity, kd, ambient) = (5.0f32, 50.0f32, 0.6f32, 0.1f32);
    let text = format!(
        r#"
[render]
background = [1, 0, 1]
ambient = [{ambient}, {ambient}, {ambient}]
filter = "box"
[camera]
look_from = [0, 0, 0]
look_at = [0.3, 0.2, -1]
fov = 90
[[lights]]
type = "point"
position = [0, 0, 0]
intensity = [{intensity}, {intensity}, {intensity}]
[materials.inside]
diffuse = [{kd}, {kd}, {kd}]
specular = [0, 0, 0]
[[objects]]
shape = {{ type = "sphere", radius = {radius} }}
material = "inside"
"#
    );
    let output = render_small(&example_free_scene(&text), 48, 32, 2);
    assert_clean(&output, "camera inside a sphere");
    let expected = kd * (ambient + intensity / (radius * radius));
    for pixel in &output.image.pixels {
        assert!(
            (pixel.x - expected).abs() <= 1e-4 * expected && pixel.z == pixel.x,
            "pixel {pixel:?}, expected {expected}"
        );
    }
}

/// **Rays tangent to a sphere.** A unit-white sphere under ambient 1 on
/// black covers the disc of its silhouette cone (half-angle asin(r/D)),
/// radius ρ = tan(asin(r/D)) / tan(fov/2) half-heights; the silhouette
/// pixels are the grazing rays. Bound: the covered fraction within one
/// pixel ring (2πρ(H/2) / (W H)) of π(ρH/2)² / (W H), and no NaN.
#[test]
fn rays_tangent_to_a_sphere_cover_its_silhouette() {
    let (distance, radius, fov_degrees) = (6.0f64, 1.0f64, 30.0f64);
    let text = format!(
        r#"
[render]
background = [0, 0, 0]
ambient = [1, 1, 1]
filter = "box"
[camera]
look_from = [0, 0, {distance}]
look_at = [0, 0, 0]
fov = {fov_degrees}
[materials.white]
diffuse = [1, 1, 1]
specular = [0, 0, 0]
[[objects]]
shape = {{ type = "sphere", radius = {radius} }}
material = "white"
"#
    );
    let (width, height) = (64.0f64, 48.0f64);
    let output = render_small(&example_free_scene(&text), 64, 48, 4);
    assert_clean(&output, "tangent rays");
    let rho = (radius / distance).asin().tan() / (fov_degrees.to_radians() / 2.0).tan();
    let covered_radius_pixels = rho * height / 2.0;
    let expected = std::f64::consts::PI * covered_radius_pixels.powi(2) / (width * height);
    let ring = 2.0 * std::f64::consts::PI * covered_radius_pixels / (width * height);
    let mean = output.image.mean().x as f64;
    assert!(
        (mean - expected).abs() <= ring,
        "covered {mean}, expected {expected} ± {ring}"
    );
}

/// **Camera in the plane of a plane, and a hair above it.** Exactly in
/// the plane (y = 0) every camera ray starts *on* the surface, t = 0, and
/// hits nothing (t must be > 0): the plane is seen edge-on, a set of
/// measure zero, so the frame is all sky. At y = 1e-6 the rays below the
/// horizon graze the plane at slopes down to 1e-7 and hit it at t up to
/// ~1e7: the lower half is ground. A light in the plane lights nothing
/// (N·L = 0), so ground is exactly ambient · kd. Bound: no NaN; every
/// pixel sky (0, 0, 1), ground (0.5, 0, 0) or a filter blend of the two.
#[test]
fn camera_and_light_in_the_plane_of_a_plane() {
    for (camera_height, sees_ground) in [(0.0f32, false), (1e-6, true)] {
        let text = format!(
            r#"
[render]
background = [0, 0, 1]
ambient = [0.5, 0.5, 0.5]
filter = "box"
[camera]
look_from = [0, {camera_height}, 0]
look_at = [0, {camera_height}, -1]
fov = 40
[[lights]]
type = "point"
position = [0, 0, -3]
intensity = [10, 10, 10]
[materials.ground]
diffuse = [1, 0, 0]
specular = [0, 0, 0]
[[objects]]
shape = {{ type = "plane" }}
material = "ground"
"#
        );
        for height in [48u32, 47] {
            let output = render_small(&example_free_scene(&text), 64, height, 1);
            let what = format!("camera at y = {camera_height}, {height} rows");
            assert_clean(&output, &what);
            for pixel in &output.image.pixels {
                // A blend s (0.5, 0, 0) + (1 − s) (0, 0, 1).
                let ground_share = 1.0 - pixel.z;
                assert!(
                    pixel.y == 0.0 && (pixel.x - 0.5 * ground_share).abs() < 1e-5,
                    "{what}: {pixel:?}"
                );
            }
            let mean = output.image.mean();
            if sees_ground {
                assert!(
                    (mean.x - 0.25).abs() < 0.5 / height as f32,
                    "{what}: {mean:?}"
                );
            } else {
                assert_eq!(mean, Vec3::new(0.0, 0.0, 1.0), "{what}");
            }
        }
    }
}

// ---------------------------------------------------------------------------
// 4. Degenerate meshes
// ---------------------------------------------------------------------------

/// **Degenerate triangles in an OBJ** (zero area: three equal vertices;
/// collinear vertices; a triangle using one vertex twice) beside one good
/// triangle: the BVH builds, intersection never returns a degenerate
/// triangle (which would have no normal), the good triangle is rendered.
/// Bound: the good triangle (legs 2, area 2) at distance 4 covers its
/// projected area within a pixel ring; no NaN from the degenerate ones.
#[test]
fn degenerate_triangles_are_skipped_by_bvh_and_renderer() {
    let directory = scratch_directory("degenerate");
    let obj = "\
v -1 -1 0
v 1 -1 0
v -1 1 0
v 0.5 0.5 0
v 0.2 0.2 0
v 0.4 0.4 0
v 0.6 0.6 0
v 0.3 -0.2 0
f 1 2 3
f 4 4 4
f 5 6 7
f 8 8 2
f 5 5 6
";
    let text = r#"
[render]
background = [0, 0, 0]
ambient = [1, 1, 1]
filter = "box"
[camera]
look_from = [0, 0, 4]
look_at = [0, 0, 0]
fov = 40
[materials.white]
diffuse = [1, 1, 1]
specular = [0, 0, 0]
[[objects]]
shape = { type = "mesh", file = "degenerate.obj" }
material = "white"
"#;
    let scene = scene_in(&directory, text, &[("degenerate.obj", obj)]);
    let output = render_small(&scene, 64, 48, 4);
    assert_clean(&output, "degenerate OBJ");
    // Projected right triangle with legs 2 at distance 4: in half-heights
    // each leg is 2 / (4 tan 20°).
    let leg_pixels = 2.0 / (4.0 * 20f64.to_radians().tan()) * 24.0;
    let expected = 0.5 * leg_pixels * leg_pixels / (64.0 * 48.0);
    let ring = (2.0 + 2f64.sqrt()) * leg_pixels / (64.0 * 48.0);
    let mean = output.image.mean().x as f64;
    assert!(
        (mean - expected).abs() <= ring,
        "covered {mean}, expected {expected} ± {ring}"
    );
}

/// **NaN and ∞ vertices in an OBJ** are rejected when the scene loads, with
/// a message naming the file (not a panic, not a silently broken BVH).
#[test]
fn non_finite_obj_vertices_are_a_load_error() {
    let directory = scratch_directory("nan_obj");
    for (name, bad_vertex) in [("nan.obj", "v nan 0 0"), ("inf.obj", "v 0 inf 0")] {
        let obj = format!("v 0 0 0\nv 1 0 0\n{bad_vertex}\nf 1 2 3\n");
        std::fs::write(directory.join(name), obj).unwrap();
        let text = format!(
            r#"
[camera]
look_from = [0, 0, 4]
look_at = [0, 0, 0]
fov = 40
[materials.white]
diffuse = [1, 1, 1]
[[objects]]
shape = {{ type = "mesh", file = "{name}" }}
material = "white"
"#
        );
        let error = parse_scene(
            &text,
            &directory.join("scene.toml"),
            &VmTextureFactory::default(),
        )
        .err()
        .unwrap_or_else(|| panic!("{name} loaded"));
        let message = error.to_string();
        assert!(
            message.contains(name) && message.contains("finite"),
            "{name}: {message}"
        );
    }
}

// ---------------------------------------------------------------------------
// 5. Degenerate lights
// ---------------------------------------------------------------------------

fn lit_sphere_on_plane(lights: &str) -> String {
    format!(
        r#"
[render]
background = [0.1, 0.1, 0.1]
ambient = [0.05, 0.05, 0.05]
filter = "box"
[camera]
look_from = [0, 2, 6]
look_at = [0, 0.8, 0]
fov = 40
{lights}
[materials.ground]
diffuse = [0.8, 0.8, 0.8]
specular = [0, 0, 0]
[materials.ball]
model = "blinn_phong"
diffuse = [0.3, 0.5, 0.8]
specular = [0.4, 0.4, 0.4]
shininess = 30
[[objects]]
shape = {{ type = "plane" }}
material = "ground"
[[objects]]
shape = {{ type = "sphere", radius = 1 }}
material = "ball"
translate = [0, 1, 0]
"#
    )
}

const POINT_LIGHT: &str = r#"
[[lights]]
type = "point"
position = [3, 5, 2]
intensity = [30, 30, 30]
"#;

/// **A sphere light of radius 0** cannot be written in a scene (radius
/// must be positive: a clear error), and built directly it is a point
/// light: the cone of directions collapses to the axis. Bound: ≥ 50 dB
/// against the point light of the same intensity (identical up to the
/// rounding of the distance computation).
#[test]
fn zero_radius_sphere_light_is_a_point_light() {
    let written = lit_sphere_on_plane(
        "[[lights]]\ntype = \"sphere\"\nposition = [3, 5, 2]\nradius = 0\nintensity = [30, 30, 30]\n",
    );
    let error = parse_scene(
        &written,
        Path::new("zero.toml"),
        &VmTextureFactory::default(),
    )
    .expect_err("radius 0 is rejected");
    assert!(error.to_string().contains("positive"), "{error}");

    let point = example_free_scene(&lit_sphere_on_plane(POINT_LIGHT));
    let mut zero_sphere = point.clone();
    zero_sphere.lights = vec![Light::Sphere {
        centre: glam::DVec3::new(3.0, 5.0, 2.0),
        radius: 0.0,
        intensity: Vec3::splat(30.0),
        samples: 4,
    }];
    let reference = render_small(&point, 64, 48, 2);
    let output = render_small(&zero_sphere, 64, 48, 2);
    assert_clean(&output, "zero-radius sphere light");
    let psnr = psnr_srgb8(&reference.image, &output.image);
    assert!(psnr >= 50.0, "{psnr:.1} dB");
}

/// **A light inside an opaque object, and a light of zero intensity**,
/// change nothing: every shadow ray from outside is blocked (or the light
/// is behind the surface), and a zero intensity adds exactly zero. Bound:
/// the same bytes as the scene without that light.
#[test]
fn lights_inside_objects_and_zero_intensity_lights_add_nothing() {
    let reference = render_small(
        &example_free_scene(&lit_sphere_on_plane(POINT_LIGHT)),
        64,
        48,
        2,
    );
    for extra in [
        // Inside the ball (centre (0, 1, 0), radius 1).
        "[[lights]]\ntype = \"point\"\nposition = [0, 1.2, 0.1]\nintensity = [500, 500, 500]\n",
        "[[lights]]\ntype = \"sphere\"\nposition = [0, 1, 0]\nradius = 0.5\nintensity = [500, 500, 500]\nsamples = 4\n",
        // Zero intensity.
        "[[lights]]\ntype = \"point\"\nposition = [-3, 4, 3]\nintensity = [0, 0, 0]\n",
        "[[lights]]\ntype = \"directional\"\ndirection = [0, -1, 0]\nradiance = [0, 0, 0]\n",
    ] {
        let lights = format!("{POINT_LIGHT}{extra}");
        let output = render_small(
            &example_free_scene(&lit_sphere_on_plane(&lights)),
            64,
            48,
            2,
        );
        assert_clean(&output, extra);
        assert!(
            bits(&output.image) == bits(&reference.image),
            "{extra}: {:.1} dB",
            psnr_srgb8(&reference.image, &output.image)
        );
    }
}

/// **A shading point at the centre of a sphere light** (the light inside
/// the very object that is shaded, here a sphere light centred on a plane
/// point): the sample is treated as a point light at the centre with the
/// distance clamped, so radiance is finite (no 1/0).
#[test]
fn light_sample_at_its_own_centre_is_finite() {
    for light in [
        Light::Sphere {
            centre: glam::Vec3A::ZERO,
            radius: 0.5,
            intensity: Vec3::ONE,
            samples: 4,
        },
        Light::Sphere {
            centre: glam::Vec3A::ZERO,
            radius: 0.0,
            intensity: Vec3::ONE,
            samples: 4,
        },
    ] {
        for p in [glam::Vec3A::ZERO, glam::Vec3A::new(0.0, 1e-30, 0.0)] {
            let sample = light.sample(p, 0, 4, 0.5, 0.5);
            assert!(
                sample.radiance.is_finite() && sample.distance.is_finite(),
                "{light:?} at {p:?}: {sample:?}"
            );
        }
    }
}

// ---------------------------------------------------------------------------
// 6. Footprints: 0, enormous, ∞, NaN
// ---------------------------------------------------------------------------

const EXTREME_FOOTPRINTS: [f64; 7] = [0.0, 1e-30, 1e30, f64::INFINITY, f64::NAN, -1e30, -0.01];

/// **Band-limited turbulence with extreme footprints** (through the VM, f32
/// and f64). Bounds: footprint 0 (and 1e-30, below every octave) is the
/// full 8-octave sum: equal to `turbulence(p, 8)` to 1e-12 in f64;
/// 1e30, ∞ and NaN drop every octave, leaving one constant (the mean of
/// the dropped octaves) at every point; a negative footprint w is |w|
/// (bit for bit the same values).
/// Every value is finite and in turbulence's range [0, 2).
#[test]
fn band_limited_turbulence_with_extreme_footprints() {
    let filtered = compile_texture("texture t() -> float { turbulence(P * 4.0) }");
    let explicit = compile_texture("texture t() -> float { turbulence(P * 4.0, 8) }");
    let points: Vec<[f64; 3]> = unit_cube_points(64);
    let points32: Vec<[f32; 3]> = points.iter().map(|p| p.map(|c| c as f32)).collect();
    let full = evaluate_points::<f64>(&explicit, &points, &vec![0.0; points.len()]);
    for footprint in EXTREME_FOOTPRINTS {
        let values = evaluate_points::<f64>(&filtered, &points, &vec![footprint; points.len()]);
        let values32 =
            evaluate_points::<f32>(&filtered, &points32, &vec![footprint as f32; points.len()]);
        for (&value, &value32) in values.iter().zip(&values32) {
            assert!(
                value.is_finite() && (0.0..2.0).contains(&value),
                "footprint {footprint}: {value}"
            );
            assert!(value32.is_finite() && (0.0..2.0).contains(&value32));
        }
        if footprint < 0.0 {
            let positive =
                evaluate_points::<f64>(&filtered, &points, &vec![-footprint; points.len()]);
            assert!(
                values
                    .iter()
                    .zip(&positive)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "footprint {footprint} is not |footprint|"
            );
        } else if footprint.is_nan() || footprint > 1.0 {
            assert!(
                values.iter().all(|&v| v == values[0]),
                "footprint {footprint}: not constant"
            );
        } else {
            for (&value, &exact) in values.iter().zip(&full) {
                assert!(
                    (value - exact).abs() <= 1e-12,
                    "footprint {footprint}: {value} vs {exact}"
                );
            }
        }
    }
}

/// **Mip level selection and lookup with extreme uv derivatives.** Bounds:
/// Williams' D is in [0, levels − 1] for every input (NaN counts as 0,
/// ∞ and 1e30 select the coarsest, 1×1 level, whose value is the image
/// mean); the trilinear lookup is finite and inside the texel range.
#[test]
fn mip_level_selection_with_extreme_footprints() {
    let (width, height) = (16u32, 8u32);
    let texels: Vec<Vec4> = (0..width * height)
        .map(|i| Vec4::new((i % 7) as f32 / 6.0, (i % 3) as f32 / 2.0, 0.25, 1.0))
        .collect();
    let mipmap = MipMap::from_linear_rgba(width, height, texels).unwrap();
    let coarsest = (mipmap.n_levels() - 1) as f32;
    let settings = SamplerSettings::default();
    for derivative in [0.0f32, 1e-30, 1e30, f32::INFINITY, f32::NAN, -1e30] {
        for duv in [
            (Vec2::splat(derivative), Vec2::splat(derivative)),
            (Vec2::new(derivative, 0.0), Vec2::ZERO),
        ] {
            let level = mipmap.williams_level(duv.0, duv.1);
            assert!(
                (0.0..=coarsest).contains(&level),
                "{derivative}: level {level}"
            );
            if derivative.is_infinite() || derivative.abs() >= 1e30 {
                assert_eq!(level, coarsest);
            }
            for uv in [Vec2::new(0.3, 0.7), Vec2::new(1e30, -1e30), Vec2::NAN] {
                let value = mipmap.sample(uv, duv.0, duv.1, &settings);
                assert!(
                    value.is_finite() && value.min_element() >= 0.0 && value.max_element() <= 1.0,
                    "{derivative} at {uv}: {value}"
                );
            }
        }
    }
}

/// **Bump finite-difference steps and normals with extreme inputs.**
/// Bounds: the step is positive and finite for every footprint (0, NaN, ∞
/// fall back to pbrt's 0.0005); the normal is unit and at least
/// `MIN_COSINE_TO_GEOMETRIC_NORMAL` above the geometric normal for height
/// derivatives of 0, 1e30, ∞ and NaN.
#[test]
fn bump_steps_and_normals_with_extreme_inputs() {
    for (dx, dy) in [
        (0.0f32, 0.0f32),
        (f32::NAN, 1.0),
        (f32::INFINITY, 0.0),
        (1e30, 1e30),
        (-0.0, -0.0),
    ] {
        let step = bump_finite_difference_step(dx, dy);
        assert!(step > 0.0 && step.is_finite(), "({dx}, {dy}): {step}");
        if !(dx.is_finite() && dy.is_finite()) || (dx == 0.0 && dy == 0.0) {
            assert_eq!(step, FALLBACK_BUMP_STEP);
        }
    }
    let n = Vec3::Y;
    let (dpdu, dpdv) = (Vec3::X, Vec3::NEG_Z);
    for derivative in [0.0f32, 1e30, f32::INFINITY, f32::NEG_INFINITY, f32::NAN] {
        for bump_scale in [1.0f32, 1e30, f32::INFINITY] {
            let normals = [
                blinn_bump_normal(n, n, dpdu, dpdv, derivative, derivative, bump_scale),
                blinn_bump_normal(n, n, Vec3::ZERO, Vec3::ZERO, derivative, 1.0, bump_scale),
                gradient_bump_normal(n, n, Vec3::splat(derivative), bump_scale),
            ];
            for bumped in normals {
                assert!(
                    bumped.is_finite()
                        && (bumped.length() - 1.0).abs() < 1e-5
                        && bumped.dot(n) >= MIN_COSINE_TO_GEOMETRIC_NORMAL - 1e-6,
                    "B' = {derivative}, scale {bump_scale}: {bumped}"
                );
            }
        }
    }
}

// ---------------------------------------------------------------------------
// 7. Two-part mappings at their poles and axes; bump at grazing angles
// ---------------------------------------------------------------------------

/// **Every two-part mapping (4 S surfaces × 4 O mappings) at its
/// singularities**, from a scene: a sphere seen from straight above, so
/// the centre pixel is its north pole, the axis of the cylinder and the
/// sphere and cube centres lie inside it, and the plane mapping's normal
/// (+y) is perpendicular to the view ray at the silhouette (ray parallel
/// to the plane). Bound: no NaN, and every pixel at most the brightest
/// the texture can make it (texel ≤ 1: ambient + light, kd = 1).
#[test]
fn two_part_mappings_at_poles_and_axes() {
    let surfaces = [
        "surface = \"plane\", axis = [0, 1, 0], scale = 2",
        "surface = \"cylinder\", axis = [0, 1, 0], radius = 1",
        "surface = \"sphere\", axis = [0, 1, 0], radius = 1",
        "surface = \"cube\", half_size = 1",
    ];
    let mappings = ["reflected", "normal", "centroid", "intermediate"];
    for surface in surfaces {
        for by in mappings {
            // The reflected ray is known in world space only.
            let space = if by == "reflected" {
                ", space = \"world\""
            } else {
                ""
            };
            let text = format!(
                r#"
[render]
background = [0, 0, 0]
ambient = [0.2, 0.2, 0.2]
filter = "box"
[camera]
look_from = [0, 4, 0.0001]
look_at = [0, 0, 0]
fov = 35
[[lights]]
type = "directional"
direction = [0, -1, 0]
radiance = [0.8, 0.8, 0.8]
[materials.mapped]
diffuse = [1, 1, 1]
specular = [0, 0, 0]
texture = {{ image = "images/checker.png", mapping = {{ {surface}, by = "{by}"{space} }} }}
[[objects]]
shape = {{ type = "sphere", radius = 1 }}
material = "mapped"
"#
            );
            let output = render_small(&example_relative_scene(&text), 32, 24, 1);
            let what = format!("{surface} by {by}");
            assert_clean(&output, &what);
            for pixel in &output.image.pixels {
                assert!(pixel.max_element() <= 1.0 + 1e-5, "{what}: {pixel:?}");
            }
            assert!(output.image.mean().x > 0.0, "{what}: nothing rendered");
        }
    }
}

/// **Bump at grazing angles and with huge B.** A bumped sphere is seen
/// edge-on at its silhouette (grazing view rays) and lit by a light in the
/// plane of its terminator (grazing light), with bump scales 1, 1e6 and
/// 1e30 (derivatives far beyond any physical bump, up to overflow).
/// Bound: no NaN; every pixel within [0, the unbumped maximum radiance
/// ambient + kd E + ks E] since the clamped normals stay unit.
#[test]
fn bump_at_grazing_angles_and_with_huge_heights() {
    for bump_scale in ["1.0", "1e6", "1e30"] {
        for method in ["fd", "ad"] {
            let text = format!(
                r#"
[render]
background = [0, 0, 0]
ambient = [0.1, 0.1, 0.1]
filter = "box"
[camera]
look_from = [0, 0, 5]
look_at = [0, 0, 0]
fov = 25
[[lights]]
type = "directional"
direction = [-1, 0, 0]
radiance = [1, 1, 1]
[materials.bumpy]
model = "blinn_phong"
diffuse = [0.5, 0.5, 0.5]
specular = [0.5, 0.5, 0.5]
shininess = 20
texture = {{ native = "fbm_height", parameters = {{ frequency = 6.0, amplitude = 0.05, octaves = 4 }} }}
bind = {{ bump = "height", diffuse = "color" }}
bump_scale = {bump_scale}
bump_method = "{method}"
[[objects]]
shape = {{ type = "sphere", radius = 1 }}
material = "bumpy"
"#
            );
            let output = render_small(&example_free_scene(&text), 48, 48, 2);
            let what = format!("bump_scale {bump_scale}, {method}");
            assert_clean(&output, &what);
            for pixel in &output.image.pixels {
                assert!(
                    pixel.max_element() <= 0.1 + 0.5 + 0.5 + 1e-4,
                    "{what}: {pixel:?}"
                );
            }
        }
    }
}

// ---------------------------------------------------------------------------
// 8. Textures returning NaN or ∞
// ---------------------------------------------------------------------------

fn textured_sphere_scene(directory: &Path, texture_source: &str) -> Scene {
    let text = r#"
[render]
background = [0, 0, 0.5]
ambient = [0.2, 0.2, 0.2]
filter = "box"
[camera]
look_from = [0, 0, 4]
look_at = [0, 0, 0]
fov = 40
[[lights]]
type = "point"
position = [2, 3, 4]
intensity = [20, 20, 20]
[materials.textured]
specular = [0, 0, 0]
texture = { file = "bad.texl" }
bind = { diffuse = "color" }
[[objects]]
shape = { type = "sphere", radius = 1 }
material = "textured"
"#;
    scene_in(directory, text, &[("bad.texl", texture_source)])
}

/// **Textures returning NaN or ∞** (`log(-1)`, `sqrt(-1)`, `exp(1000)` in
/// f32 = ∞, and `0/0`-style `∞ − ∞`): every affected camera sample is
/// counted in `RenderStats::nan_samples` / `infinite_samples` and replaced
/// by black (radiance 0) before the reconstruction filter, so a pixel all
/// of whose samples are bad is exactly black and a background pixel is
/// untouched. `1 / 0` is 0 by the language SPEC, so it is *not* counted.
/// Both integrators (trace, raster) share the replacement.
#[test]
fn nan_and_infinite_textures_are_counted_and_replaced_by_black() {
    let directory = scratch_directory("nan_texture");
    let cases = [
        (
            "log",
            "texture t() -> color { rgb(log(P.x - 10.0), 0.5, 0.5) }",
            true,
        ),
        (
            "sqrt",
            "texture t() -> color { rgb(0.5, sqrt(P.y - 10.0), 0.5) }",
            true,
        ),
        (
            "exp",
            "texture t() -> color { rgb(exp(1000.0 + P.x), 0.5, 0.5) }",
            true,
        ),
        (
            "inf_minus_inf",
            "texture t() -> color { let big = exp(1000.0 + P.z); rgb(big - big, 0.5, 0.5) }",
            true,
        ),
        (
            "divide_by_zero",
            "texture t() -> color { rgb(1.0 / (P.x - P.x), 0.5, 0.5) }",
            false,
        ),
    ];
    for (name, source, bad) in cases {
        let scene = textured_sphere_scene(&directory, source);
        for mode in [RenderMode::Trace, RenderMode::Raster] {
            let output = render_with(&scene, 32, 24, 2, mode);
            let what = format!("{name} ({mode:?})");
            assert_image_finite(&output.image, &what);
            let replaced = output.stats.nan_samples + output.stats.infinite_samples;
            if bad {
                // The sphere covers the centre of the frame: its pixel is
                // all bad samples, so exactly black; a corner is background.
                assert!(replaced > 0, "{what}: nothing counted");
                assert_eq!(output.image.pixel(16, 12), Vec3::ZERO, "{what}");
                assert_eq!(output.image.pixel(0, 0), Vec3::new(0.0, 0.0, 0.5), "{what}");
            } else {
                assert_eq!(replaced, 0, "{what}");
                assert!(output.image.pixel(16, 12).x >= 0.0);
            }
        }
    }
}

/// **The CLI reports replaced samples.** `texl render` of a NaN texture
/// succeeds (exit 0), writes a decodable PNG of the requested size, and
/// says on stderr how many NaN and infinite samples were replaced by black.
#[test]
fn cli_reports_nan_samples_on_stderr() {
    let directory = scratch_directory("cli_nan");
    let texture = directory.join("nan.texl");
    std::fs::write(
        &texture,
        "texture t() -> color { rgb(sqrt(-1.0 - P.y * P.y), 0.5, 0.5) }\n",
    )
    .unwrap();
    let output_path = directory.join("nan.png");
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_texl"))
        .args(["render"])
        .arg(&texture)
        .arg("-o")
        .arg(&output_path)
        .args(["--size", "32x24", "--spp", "1"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(
        stderr.contains("NaN and") && stderr.contains("replaced by black"),
        "{stderr}"
    );
    let count: u64 = stderr
        .split("warning: ")
        .nth(1)
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no count in {stderr}"));
    assert!(count > 0, "{stderr}");
    let decoded = image::open(&output_path).unwrap().to_rgb8();
    assert_eq!((decoded.width(), decoded.height()), (32, 24));
}

// ---------------------------------------------------------------------------
// Split texture coordinates: a batch's texture-space points as an exact f64
// origin plus f32 offsets (`ShadingBatch::p_object_origin`), evaluated by
// the VM with the lattice cell from the origin (`ir::split`, `noise::split`).
// ---------------------------------------------------------------------------

/// Marble's veins without its `sin(x)` ramp: P reaches the texture only
/// through turbulence, so the whole texture takes the split path. (Perlin's
/// marble reads `sin(stripes · p.x)` too, which needs the full point: it is
/// promoted to f64, see `marble_far_from_origin_is_promoted_to_f64`.)
const SPLIT_VEINS: &str =
    "texture veins(scale: float = 2.5, stripes: float = 2.5, veins: float = 1.2) -> color {
    let p = P * scale;
    let t = sin(stripes * veins * turbulence(p));
    spline(0.5 + 0.5 * t, [rgb(0.95, 0.93, 0.90), rgb(0.95, 0.93, 0.90), rgb(0.85, 0.80, 0.76),
                           rgb(0.55, 0.48, 0.44), rgb(0.15, 0.11, 0.10), rgb(0.15, 0.11, 0.10)])
}";

/// A 96×96 grid of texture-space offsets on a slanted 2×2 patch (what a
/// camera a few units away shades), as one batch per 256 samples, with
/// `origin`; returns the colours as an image.
fn texture_image_at(
    texture: &dyn texl::render::shading::SurfaceTexture,
    origin: glam::DVec3,
    absolute: bool,
) -> Image {
    use texl::render::shading::{ShadingBatch, ShadingSample, TextureOutputs};
    let size = 96u32;
    let mut pixels = Vec::new();
    let points: Vec<Vec3> = (0..size * size)
        .map(|i| {
            let (x, y) = (
                (i % size) as f32 / size as f32,
                (i / size) as f32 / size as f32,
            );
            Vec3::new(2.0 * x, 0.3 + 0.5 * y, 2.0 * y)
        })
        .collect();
    for chunk in points.chunks(256) {
        let mut batch = ShadingBatch::default();
        for &offset in chunk {
            let p_object = if absolute {
                // What the renderer did before: the f32-rounded full point.
                (origin + offset.as_dvec3()).as_vec3()
            } else {
                offset
            };
            batch.push(&ShadingSample {
                p_object,
                n_object: Vec3::Y,
                ..ShadingSample::default()
            });
        }
        if !absolute {
            batch.p_object_origin = origin;
        }
        let mut out = TextureOutputs::new(texture.outputs(), batch.len());
        texture.evaluate(&batch, &mut out);
        for lane in 0..batch.len() {
            let c = out.color_at(0, lane);
            pixels.push(c);
        }
    }
    Image {
        width: size,
        height: size,
        pixels,
    }
}

/// The origins of the texture rows: about 1e6 … 1e15 along (1, 0, 1),
/// rounded to a multiple of 512 so that `P · 2.5` moves by a multiple of
/// the lattice period 256 (1280 = 5 · 256): the exact picture is the
/// origin's.
fn lattice_periodic_distance(distance: f64) -> f64 {
    (distance / 512.0).round() * 512.0
}

#[test]
fn world_space_veins_far_from_origin_look_like_at_the_origin() {
    let compiled = compile_source("veins.texl", SPLIT_VEINS, &MemoryLoader::default(), None)
        .unwrap()
        .texture;
    let path = compiled
        .specialise(&Specialisation::default())
        .unwrap()
        .far_origin_path();
    assert!(
        matches!(path, texl::vm::FarOriginPath::Split { .. }),
        "veins: {path:?}"
    );
    let texture = texl::render::texturing::texl::VmTexture::from_compiled(
        compiled,
        Specialisation::default(),
    )
    .unwrap();
    let at_origin = texture_image_at(&texture, glam::DVec3::ZERO, true);
    println!("| distance | PSNR split f32 (dB) | PSNR f32 point (dB) |");
    // (distance, asserted bound): the goals are 45 dB at 1e9, 40 at 1e12.
    let rows = [(1e6, 45.0), (1e9, 45.0), (1e12, 40.0), (1e15, 40.0)];
    for (distance, bound) in rows {
        let d = lattice_periodic_distance(distance);
        let origin = glam::DVec3::new(d, 0.0, d);
        let split = texture_image_at(&texture, origin, false);
        let rounded = texture_image_at(&texture, origin, true);
        let psnr_split = psnr_srgb8(&split, &at_origin);
        let psnr_rounded = psnr_srgb8(&rounded, &at_origin);
        println!("| {distance:.0e} | {psnr_split:.1} | {psnr_rounded:.1} |");
        assert!(
            psnr_split >= bound,
            "split at {distance:e}: {psnr_split:.1} dB < {bound} dB"
        );
        assert_image_finite(&split, "split veins");
        // An origin with a fraction: the exact picture is the origin's
        // shifted by it, so the split batch must match absolute points
        // `fraction + offset` (f32 at magnitude ~2: rounding 1e-7). The
        // fraction is a multiple of 1/8, so `d + fraction` is exact in f64
        // even at 1e15 (ulp 0.125).
        let fraction = glam::DVec3::new(0.375, 0.0, 0.625);
        let shifted = texture_image_at(&texture, origin + fraction, false);
        let near = texture_image_at(&texture, fraction, true);
        let psnr_fraction = psnr_srgb8(&shifted, &near);
        println!("|   + fraction | {psnr_fraction:.1} | |");
        assert!(
            psnr_fraction >= bound,
            "split at {distance:e} + fraction: {psnr_fraction:.1} dB < {bound} dB"
        );
    }
}

/// Perlin's marble reads `sin(stripes · p.x)`: not affine before noise, so
/// a far batch is evaluated with P = origin + offset in f64 (the report
/// says why), and that agrees with an f64 evaluation of the exact points.
#[test]
fn marble_far_from_origin_is_promoted_to_f64() {
    let source = std::fs::read_to_string("examples/marble.texl").unwrap();
    let program = compile_texture(&source);
    match program.far_origin_path() {
        texl::vm::FarOriginPath::PromotedToF64 { reason, .. } => {
            assert!(reason.contains("other than noise"), "{reason}")
        }
        other => panic!("marble: {other:?}"),
    }
    let compiled = compile_source("marble.texl", &source, &MemoryLoader::default(), None)
        .unwrap()
        .texture;
    let texture = texl::render::texturing::texl::VmTexture::from_compiled(
        compiled,
        Specialisation::default(),
    )
    .unwrap();
    let d = lattice_periodic_distance(1e9);
    let origin = glam::DVec3::new(d, 0.0, d);
    let promoted = texture_image_at(&texture, origin, false);
    // The same points in f64 by hand: offsets widened, origin added.
    let program_f64 = compile_texture(&source);
    let size = 96u32;
    let points: Vec<[f64; 3]> = (0..size * size)
        .map(|i| {
            let (x, y) = (
                (i % size) as f32 / size as f32,
                (i / size) as f32 / size as f32,
            );
            let o = Vec3::new(2.0 * x, 0.3 + 0.5 * y, 2.0 * y).as_dvec3();
            [d + o.x, o.y, d + o.z]
        })
        .collect();
    let lanes: [Vec<f64>; 3] = std::array::from_fn(|axis| points.iter().map(|p| p[axis]).collect());
    let globals = GlobalSlices {
        p: [&lanes[0], &lanes[1], &lanes[2]],
        ..GlobalSlices::empty(points.len())
    };
    let mut rgb = vec![vec![0.0f64; points.len()]; 3];
    let [r, g, b] = &mut rgb[..] else {
        unreachable!()
    };
    program_f64
        .evaluate(
            &mut program_f64.new_scratch::<f64, 32>(),
            &globals,
            &mut [r.as_mut_slice(), g.as_mut_slice(), b.as_mut_slice()],
        )
        .unwrap();
    let reference = Image {
        width: size,
        height: size,
        pixels: (0..points.len())
            .map(|i| Vec3::new(rgb[0][i] as f32, rgb[1][i] as f32, rgb[2][i] as f32))
            .collect(),
    };
    assert_eq!(bits(&promoted), bits(&reference));
}

/// `texl eval --precision f32` at far points: their rounded mean becomes
/// an exact origin and the points f32 offsets from it, so f32 values at
/// 1e9 (a multiple of the period, so the truth is the near points') match
/// the f64 ones to 1e-5; before, f32 at 1e9 was noise of the rounding.
#[test]
fn eval_cli_evaluates_far_points_split_in_f32() {
    use common::cli::{path, scratch_dir, texl};
    let dir = scratch_dir("extremes", "eval_far_points");
    let script = dir.join("veins.texl");
    std::fs::write(&script, SPLIT_VEINS.replace("-> color", "-> float").replace(
        "spline(0.5 + 0.5 * t, [rgb(0.95, 0.93, 0.90), rgb(0.95, 0.93, 0.90), rgb(0.85, 0.80, 0.76),\n                           rgb(0.55, 0.48, 0.44), rgb(0.15, 0.11, 0.10), rgb(0.15, 0.11, 0.10)])",
        "t",
    ))
    .unwrap();
    let d = lattice_periodic_distance(1e9);
    let offsets: Vec<[f64; 3]> = unit_cube_points(64);
    let csv = |origin: f64| {
        let mut text = String::from("x,y,z\n");
        for o in &offsets {
            text.push_str(&format!("{},{},{}\n", origin + o[0], o[1], origin + o[2]));
        }
        text
    };
    let values = |origin: f64, precision: &str| -> Vec<f64> {
        let points = dir.join(format!("points-{origin}.csv"));
        std::fs::write(&points, csv(origin)).unwrap();
        let output = texl(&[
            "eval",
            path(&script),
            "--points",
            path(&points),
            "--precision",
            precision,
        ]);
        assert!(output.status.success(), "{}", common::cli::stderr(&output));
        String::from_utf8(output.stdout)
            .unwrap()
            .lines()
            .skip(1)
            .map(|line| line.rsplit(',').next().unwrap().parse().unwrap())
            .collect()
    };
    let near = values(0.0, "f64");
    let far = values(d, "f32");
    assert_eq!(near.len(), offsets.len());
    let worst = near
        .iter()
        .zip(&far)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst <= 1e-5, "f32 split at 1e9: max error {worst}");
}

/// **A world-space marble-veins scene 1e9 and 1e12 from the origin,
/// rendered**: the camera-relative frame and the texture's exact origin
/// together, through the renderer. The veins (marble's turbulence and
/// spline without the `sin(x)` ramp, so every use of P is affine before
/// noise and far batches take the split f32 path) in world space on a
/// sphere and a plane, the whole scene moved by (d, 0, d) with d a
/// multiple of 102.4 (256 / 2.5), so `P · 2.5` moves by a multiple of the
/// lattice period and the exact picture is the origin's; the camera a few
/// units away. d is off the frame's 32-unit grid (3 · 102.4 past a
/// multiple of 512), so the far render's f32 coordinates are not the
/// origin's and only the bound, not bit-equality, can hold.
/// Bound: ≥ 45 dB at 1e9, ≥ 40 dB at 1e12, traced and rasterized (before
/// the frame and the split origin: 27.6 dB at 1e6 for the full marble, no
/// picture at 1e9). Perlin's full marble is promoted to f64 far out
/// (`marble_far_from_origin_is_promoted_to_f64`); its `sin(stripes · p.x)`
/// is not periodic in the lattice, so no far placement reproduces the
/// origin's picture exactly.
#[test]
fn world_space_veins_scene_far_from_origin_renders_like_at_the_origin() {
    let directory = scratch_directory("veins-scene");
    let text = |d: f64| {
        format!(
            r#"
[render]
filter = "box"
[camera]
look_from = [{d}, 2.0, {cz}]
look_at = [{d}, 0.9, {d}]
fov = 38
[[lights]]
type = "point"
position = [{lx}, 6, {lz}]
intensity = [70, 70, 70]
[materials.ground]
diffuse = [0.6, 0.6, 0.58]
specular = [0, 0, 0]
[materials.veins]
model = "blinn_phong"
specular = [0.25, 0.25, 0.25]
shininess = 80
texture = {{ file = "veins.texl" }}
bind = {{ diffuse = "color" }}
space = "world"
[[objects]]
shape = {{ type = "plane" }}
material = "veins"
translate = [{d}, 0, {d}]
[[objects]]
shape = {{ type = "sphere", radius = 1 }}
material = "veins"
translate = [{d}, 1, {d}]
"#,
            cz = d + 5.5,
            lx = d + 4.0,
            lz = d + 3.0,
        )
    };
    let scene_at = |d: f64| scene_in(&directory, &text(d), &[("veins.texl", SPLIT_VEINS)]);
    let origin_scene = scene_at(0.0);
    for mode in [RenderMode::Trace, RenderMode::Raster] {
        let reference = render_with(&origin_scene, 64, 48, 2, mode);
        assert_clean(&reference, "world-space veins at the origin");
        for (distance, bound) in [(1e9, 45.0), (1e12, 40.0)] {
            let d = lattice_periodic_distance(distance) + 3.0 * 102.4;
            let far = render_with(&scene_at(d), 64, 48, 2, mode);
            assert_clean(&far, "world-space veins far from the origin");
            let psnr = psnr_srgb8(&reference.image, &far.image);
            println!("world-space veins scene at {distance:e}, {mode:?}: {psnr:.1} dB");
            assert!(
                psnr >= bound,
                "{mode:?} at {distance:e}: {psnr:.1} dB < {bound}"
            );
        }
    }
}

// ---------------------------------------------------------------------------
// The long-period lattice (`noise::NoiseLattice::Long`): the integer cell
// mod 2^32 hashed, so a world-space texture does not repeat every 256
// lattice cells. Far out it has no origin to repeat, so its oracle is an
// f64 evaluation of the same far points, or, at whole long periods, the
// origin's picture.
// ---------------------------------------------------------------------------

/// The veins texture compiled under `quality` from a scratch file.
fn veins_texture(
    quality: texl::render::texturing::texl::TextureQuality,
) -> texl::render::texturing::texl::VmTexture {
    let directory = scratch_directory("long-lattice-veins");
    let path = directory.join("veins.texl");
    std::fs::write(&path, SPLIT_VEINS).unwrap();
    texl::render::texturing::texl::VmTexture::compile_file_with_quality(
        &path,
        None,
        std::iter::empty(),
        &quality,
    )
    .unwrap()
}

/// A whole number of long periods of `P · 2.5` in texture space along an
/// axis: 2^32 / 2.5 units is not exact in binary, 2^33 is (2.5 · 2^33 =
/// 5 · 2^32 cells).
const LONG_VEINS_PERIOD: f64 = 8_589_934_592.0;

/// **World-space veins on the long lattice, 1e6 to 1e15 from the origin.**
/// The split f32 path (the cell mod 2^32 from the exact origin, the
/// fraction from the f32 offset) against `--precision f64` (the whole
/// texture in f64 at origin + offset) of the same far points, and, where
/// the distance is a whole number of long periods (1e12 and 1e15 rounded
/// to multiples of 2^33: `P · 2.5` moves by whole multiples of 2^32 cells),
/// against the origin's picture, the exact one. PSNR of 8-bit sRGB.
/// Bounds: split vs f64 ≥ 45 dB at 1e6 and 1e9 (there f64's own position
/// error, ulp(d) · 2.5 · 2^7 at the finest octave, is below 1e-4 of a
/// cell); split vs the origin's picture ≥ 45 dB at whole periods (measured
/// identical bytes). f64 itself drifts at 1e12 (ulp 1.2e-4) and is
/// meaningless at 1e15 (ulp 0.125, a third of a cell): there the f64
/// column is f64's error, not the split path's, and is only printed.
#[test]
fn long_lattice_veins_far_from_origin_match_f64_and_their_periods() {
    use texl::noise::NoiseLattice;
    use texl::render::texturing::texl::{Precision, TextureQuality};
    let long = |precision| TextureQuality {
        noise_lattice: NoiseLattice::Long,
        precision,
        ..TextureQuality::DEFAULT
    };
    let split = veins_texture(long(Precision::F32));
    let reference = veins_texture(long(Precision::F64));
    let perlin = veins_texture(TextureQuality::DEFAULT);
    let at_origin = texture_image_at(&split, glam::DVec3::ZERO, true);
    // The long lattice is a different pattern from Perlin's.
    let perlin_origin = texture_image_at(&perlin, glam::DVec3::ZERO, true);
    let differs = psnr_srgb8(&at_origin, &perlin_origin);
    assert!(
        differs < 30.0,
        "long vs Perlin at the origin: {differs:.1} dB"
    );
    println!(
        "| distance | d | PSNR split f32 vs f64 (dB) | PSNR split f32 vs origin (dB) | PSNR f64 vs origin (dB) |"
    );
    let rows = [(1e6, false), (1e9, false), (1e12, true), (1e15, true)];
    for (distance, whole_periods) in rows {
        let d = if whole_periods {
            (distance / LONG_VEINS_PERIOD).round() * LONG_VEINS_PERIOD
        } else {
            distance + 0.375
        };
        let origin = glam::DVec3::new(d, 0.0, d);
        let far = texture_image_at(&split, origin, false);
        let far_f64 = texture_image_at(&reference, origin, false);
        assert_image_finite(&far, "long-lattice veins, split");
        assert_image_finite(&far_f64, "long-lattice veins, f64");
        let against_f64 = psnr_srgb8(&far, &far_f64);
        let (against_origin, f64_against_origin) = if whole_periods {
            (
                psnr_srgb8(&far, &at_origin),
                psnr_srgb8(&far_f64, &at_origin),
            )
        } else {
            (f64::NAN, f64::NAN)
        };
        println!(
            "| {distance:.0e} | {d} | {against_f64:.1} | {against_origin:.1} | {f64_against_origin:.1} |"
        );
        if whole_periods {
            assert!(
                against_origin >= 45.0,
                "split at {d}: {against_origin:.1} dB against the origin's picture"
            );
        } else {
            assert!(
                against_f64 >= 45.0,
                "split at {d}: {against_f64:.1} dB against f64"
            );
        }
    }
}

/// **A long-lattice world-space veins scene at 1e6 and 1e9, rendered**: the
/// scene's `lattice = "long"` key through the loader, frame and split path;
/// the default f32 render against the same scene rendered with f64
/// textures (`--precision f64`). Bound ≥ 45 dB at both distances, and the
/// key changes the picture (the long lattice is not Perlin's).
#[test]
fn long_lattice_veins_scene_far_from_origin_matches_its_f64_render() {
    use texl::render::texturing::texl::{Precision, TextureQuality};
    let directory = scratch_directory("long-lattice-scene");
    std::fs::write(directory.join("veins.texl"), SPLIT_VEINS).unwrap();
    let text = |d: f64, lattice: &str| {
        format!(
            r#"
[render]
filter = "box"
[camera]
look_from = [{d}, 2.0, {cz}]
look_at = [{d}, 0.9, {d}]
fov = 38
[[lights]]
type = "point"
position = [{lx}, 6, {lz}]
intensity = [70, 70, 70]
[materials.veins]
model = "blinn_phong"
specular = [0.25, 0.25, 0.25]
shininess = 80
texture = {{ file = "veins.texl"{lattice} }}
bind = {{ diffuse = "color" }}
space = "world"
[[objects]]
shape = {{ type = "plane" }}
material = "veins"
translate = [{d}, 0, {d}]
[[objects]]
shape = {{ type = "sphere", radius = 1 }}
material = "veins"
translate = [{d}, 1, {d}]
"#,
            cz = d + 5.5,
            lx = d + 4.0,
            lz = d + 3.0,
        )
    };
    let scene = |d: f64, lattice: &str, precision| {
        let factory = VmTextureFactory::with_quality(TextureQuality {
            precision,
            ..TextureQuality::DEFAULT
        });
        parse_scene(&text(d, lattice), &directory.join("scene.toml"), &factory)
            .unwrap_or_else(|error| panic!("{error}"))
    };
    let long = r#", lattice = "long""#;
    for distance in [1e6, 1e9] {
        let d = distance + 3.0 * 102.4;
        let f32_render = render_with(
            &scene(d, long, Precision::F32),
            64,
            48,
            2,
            RenderMode::Trace,
        );
        let f64_render = render_with(
            &scene(d, long, Precision::F64),
            64,
            48,
            2,
            RenderMode::Trace,
        );
        let perlin = render_with(&scene(d, "", Precision::F32), 64, 48, 2, RenderMode::Trace);
        assert_clean(&f32_render, "long-lattice veins scene, f32");
        assert_clean(&f64_render, "long-lattice veins scene, f64");
        let psnr = psnr_srgb8(&f32_render.image, &f64_render.image);
        let versus_perlin = psnr_srgb8(&f32_render.image, &perlin.image);
        println!(
            "long-lattice veins scene at {distance:e}: f32 vs f64 {psnr:.1} dB (vs Perlin's lattice {versus_perlin:.1} dB)"
        );
        assert!(psnr >= 45.0, "at {distance:e}: {psnr:.1} dB < 45");
        assert!(
            versus_perlin < 35.0,
            "the lattice key changed nothing: {versus_perlin:.1} dB"
        );
    }
}
