//! `--mode raster`: analytic coverage, agreement with the tracer (means,
//! footprints, PSNR on the example scenes without mirrors or glass),
//! determinism across thread counts, and no NaN on any built-in object.

use glam::Vec3;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use texl::render::shading::{OutputKind, ShadingBatch, SurfaceTexture, TextureOutputs};
use texl::render::{
    Image, NoTextureCompiler, OutputDesc, RenderMode, RenderOptions, Scene, load_scene,
    parse_scene, render_scene,
};

fn scene_from(text: &str) -> Scene {
    parse_scene(text, Path::new("raster.toml"), &NoTextureCompiler).expect("test scene parses")
}

fn render(scene: &Scene, mode: RenderMode, threads: Option<usize>) -> Image {
    let output = render_scene(
        scene,
        &RenderOptions {
            mode,
            threads,
            ..RenderOptions::default()
        },
    )
    .unwrap();
    assert_eq!(output.stats.nan_samples + output.stats.infinite_samples, 0);
    assert!(output.image.pixels.iter().all(|p| p.is_finite()));
    output.image
}

/// A disc of radius R facing the camera on its axis at distance D projects
/// to a circle of radius R / (D tan(fov/2)) half-heights; with ambient 1,
/// diffuse 1, no lights and a black background the mean pixel is the
/// covered fraction π ρ² (H/2)² / (W H). The rasterized disc is a polygon
/// of n segments whose area is (n / 2π) sin(2π/n) of the circle's; the
/// tessellation keeps that within the tolerance.
#[test]
fn raster_disc_covers_its_projected_area() {
    let (distance, radius, fov_degrees) = (4.0f64, 1.0f64, 40.0f64);
    let scene = scene_from(&format!(
        r#"
[render]
size = [160, 120]
spp = 16
filter = "box"
background = [0, 0, 0]
ambient = [1, 1, 1]
[camera]
look_from = [0, 0, {distance}]
look_at = [0, 0, 0]
fov = {fov_degrees}
[materials.white]
diffuse = [1, 1, 1]
specular = [0, 0, 0]
[[objects]]
shape = {{ type = "disc", radius = {radius} }}
material = "white"
rotate = [90, 0, 0]
"#
    ));
    let image = render(&scene, RenderMode::Raster, None);
    let rho = radius / (distance * (fov_degrees.to_radians() / 2.0).tan());
    let expected = std::f64::consts::PI * (rho * 60.0).powi(2) / (160.0 * 120.0);
    let mean = image.mean().x as f64;
    assert!(
        (mean - expected).abs() < 0.003,
        "mean {mean}, expected coverage {expected}"
    );
}

/// A ground plane seen from height 1 pitched down by θ covers
/// (1 + tan θ / tan(fov/2)) / 2 of the frame: the rasterized plane (a
/// finite grid of rings out to ~6·10⁴ units) must reach the horizon too.
#[test]
fn raster_ground_plane_covers_the_frame_below_the_horizon() {
    let pitch = 10.0f64.to_radians();
    let fov = 50.0f64.to_radians();
    let scene = scene_from(&format!(
        r#"
[render]
size = [64, 200]
spp = 4
filter = "box"
background = [0, 0, 0]
ambient = [1, 1, 1]
[camera]
look_from = [0, 1, 0]
look_at = [0, {}, -1]
fov = {}
[materials.white]
diffuse = [1, 1, 1]
specular = [0, 0, 0]
[[objects]]
shape = {{ type = "plane" }}
material = "white"
"#,
        1.0 - pitch.tan(),
        fov.to_degrees()
    ));
    let image = render(&scene, RenderMode::Raster, None);
    let expected = (1.0 + pitch.tan() / (fov / 2.0).tan()) / 2.0;
    let mean = image.mean().x as f64;
    assert!(
        (mean - expected).abs() < 1.0 / 200.0,
        "mean {mean}, expected {expected}"
    );
}

/// A Lambertian sphere lit by a point light at the camera, over nothing:
/// the raster mean pixel matches the tracer's (same shading code, the only
/// differences are the polygonal silhouette and the shadow map, which here
/// shadows nothing).
#[test]
fn raster_lambertian_sphere_mean_matches_the_tracer() {
    let scene = scene_from(
        r#"
[render]
size = [120, 120]
spp = 16
filter = "box"
background = [0, 0, 0]
ambient = [0, 0, 0]
[camera]
look_from = [0, 0, 6]
look_at = [0, 0, 0]
fov = 30
[[lights]]
type = "point"
position = [0, 0, 6]
intensity = [30, 30, 30]
[materials.matte]
diffuse = [0.7, 0.7, 0.7]
specular = [0, 0, 0]
[[objects]]
shape = { type = "sphere", radius = 1 }
material = "matte"
"#,
    );
    let traced = render(&scene, RenderMode::Trace, None).mean().x as f64;
    let rasterized = render(&scene, RenderMode::Raster, None).mean().x as f64;
    assert!(traced > 0.05, "the sphere is lit: {traced}");
    assert!(
        (rasterized - traced).abs() / traced < 0.003,
        "raster mean {rasterized}, trace mean {traced}"
    );
}

/// Records the footprint and duv/dx of every sample it shades.
struct FootprintRecorder {
    outputs: Vec<OutputDesc>,
    footprints: Mutex<Vec<(f32, f32, Vec3)>>,
}

impl SurfaceTexture for FootprintRecorder {
    fn outputs(&self) -> &[OutputDesc] {
        &self.outputs
    }
    fn evaluate(&self, batch: &ShadingBatch, out: &mut TextureOutputs) {
        let mut footprints = self.footprints.lock().unwrap();
        for lane in 0..batch.len() {
            footprints.push((
                batch.footprint[lane],
                batch.duvdx[lane].length(),
                batch.p_world[lane],
            ));
            out.color_mut(0)[lane] = Vec3::ONE;
        }
    }
}

/// On a plane facing the camera at distance D, neighbouring samples are
/// 2 D tan(fov/2) / H / sqrt(spp) apart at the centre of the image: the
/// 2×2-quad differences must give that footprint (and the plane's uv is
/// its object x, -z, so |duv/dx| is the same number).
#[test]
fn raster_footprint_matches_sample_spacing_on_a_facing_plane() {
    let (distance, fov_degrees, height, spp) = (5.0f32, 30.0f32, 90u32, 4u32);
    let mut scene = scene_from(&format!(
        r#"
[render]
size = [90, {height}]
spp = {spp}
[camera]
look_from = [0, 0, {distance}]
look_at = [0, 0, 0]
fov = {fov_degrees}
[materials.recorded]
diffuse = [1, 1, 1]
[[objects]]
shape = {{ type = "plane" }}
material = "recorded"
rotate = [90, 0, 0]
"#
    ));
    let recorder = Arc::new(FootprintRecorder {
        outputs: vec![OutputDesc::new("color", OutputKind::Color)],
        footprints: Mutex::new(Vec::new()),
    });
    scene.materials[0] = scene.materials[0]
        .clone()
        .with_texture_by_convention(recorder.clone());
    render(&scene, RenderMode::Raster, Some(1));
    let footprints = recorder.footprints.lock().unwrap();
    assert_eq!(footprints.len(), (90 * height * spp) as usize);
    let expected = 2.0 * distance * (fov_degrees.to_radians() / 2.0).tan()
        / height as f32
        / (spp as f32).sqrt();
    let &(centre_footprint, centre_duv, _) = footprints
        .iter()
        .min_by(|a, b| a.2.length().total_cmp(&b.2.length()))
        .unwrap();
    assert!(
        (centre_footprint - expected).abs() / expected < 0.01,
        "footprint {centre_footprint}, expected {expected}"
    );
    assert!(
        (centre_duv - expected).abs() / expected < 0.01,
        "|duv/dx| {centre_duv}, expected {expected}"
    );
}

fn examples_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples")
}

fn psnr_8bit(a: &Image, b: &Image) -> f64 {
    let (a, b) = (a.to_srgb8(), b.to_srgb8());
    assert_eq!(a.len(), b.len());
    let squared_error: f64 = a
        .iter()
        .zip(&b)
        .map(|(&x, &y)| (x as f64 - y as f64).powi(2))
        .sum::<f64>()
        / a.len() as f64;
    if squared_error == 0.0 {
        f64::INFINITY
    } else {
        10.0 * (255.0f64 * 255.0 / squared_error).log10()
    }
}

fn small_options(mode: RenderMode, threads: usize) -> RenderOptions {
    RenderOptions {
        width: Some(240),
        height: Some(180),
        samples_per_pixel: Some(16),
        mode,
        threads: Some(threads),
        ..RenderOptions::default()
    }
}

/// Trace vs raster on the example scenes that have no mirror or glass
/// (raster mode has neither). What legitimately differs: the polygonal
/// silhouettes (a tenth of a pixel of chord error), the shadow-map
/// penumbrae (PCSS from the light's centre against the tracer's sampled
/// sphere, and Reeves' stochastic taps add their own noise) and the
/// unfiltered checker near the horizon, where a last-bit change of P flips
/// a cell. Measured at 240×180×16 (8-bit sRGB): checker_sphere 29.9 dB,
/// meshes 25.9 dB; the bounds leave ~2 dB of margin.
#[test]
fn raster_agrees_with_trace_on_mirror_free_examples() {
    for (name, min_psnr) in [("checker_sphere.toml", 28.0), ("meshes.toml", 24.0)] {
        let scene = load_scene(&examples_dir().join(name), &NoTextureCompiler).unwrap();
        assert!(
            scene
                .materials
                .iter()
                .all(|m| m.mirror == Vec3::ZERO && m.transmission == Vec3::ZERO),
            "{name} has a mirror or glass"
        );
        let traced = render_scene(&scene, &small_options(RenderMode::Trace, 2)).unwrap();
        let rasterized = render_scene(&scene, &small_options(RenderMode::Raster, 2)).unwrap();
        let psnr = psnr_8bit(&traced.image, &rasterized.image);
        eprintln!("{name}: trace vs raster PSNR {psnr:.2} dB");
        assert!(psnr >= min_psnr, "{name}: PSNR {psnr:.2} dB < {min_psnr}");
    }
}

/// The rasterizer's bytes do not depend on the thread count.
#[test]
fn raster_threads_1_and_2_give_identical_bytes() {
    for name in ["checker_sphere.toml", "meshes.toml"] {
        let scene = load_scene(&examples_dir().join(name), &NoTextureCompiler).unwrap();
        let options = |threads| RenderOptions {
            width: Some(96),
            height: Some(72),
            samples_per_pixel: Some(4),
            mode: RenderMode::Raster,
            threads: Some(threads),
            ..RenderOptions::default()
        };
        let one = render_scene(&scene, &options(1)).unwrap().image;
        let two = render_scene(&scene, &options(2)).unwrap().image;
        assert_eq!(one.to_srgb8(), two.to_srgb8(), "{name}");
        assert_eq!(one, two, "{name}: linear pixels differ");
    }
}

/// Every built-in object and every example scene (mirrors and glass
/// included: raster mode shades them without the extra rays) renders in
/// raster mode with no NaN or ∞, and the textured object is on screen.
#[test]
fn raster_renders_every_object_and_example_without_nan() {
    use texl::render::default_scene::{DefaultObject, default_scene};
    use texl::render::shading::ConstantTexture;
    for name in DefaultObject::NAMES {
        let object = DefaultObject::from_name(name).unwrap();
        let scene = default_scene(
            Arc::new(ConstantTexture::new(Vec3::new(1.0, 0.0, 0.0))),
            object,
        );
        let output = render_scene(
            &scene,
            &RenderOptions {
                width: Some(64),
                height: Some(48),
                samples_per_pixel: Some(1),
                mode: RenderMode::Raster,
                ..RenderOptions::default()
            },
        )
        .unwrap();
        assert_eq!(
            output.stats.nan_samples + output.stats.infinite_samples,
            0,
            "{name}"
        );
        let red_fraction = output
            .image
            .pixels
            .iter()
            .filter(|p| p.x > 2.0 * p.y.max(p.z) && p.x > 0.02)
            .count() as f32
            / output.image.pixels.len() as f32;
        let upper = if name == "plane" { 1.0 } else { 0.95 };
        assert!(
            red_fraction > 0.03 && red_fraction <= upper,
            "{name}: {red_fraction}"
        );
    }
    for entry in std::fs::read_dir(examples_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|extension| extension != "toml") {
            continue;
        }
        let scene = load_scene(&path, &texl::render::texl_texture::VmTextureCompiler).unwrap();
        let output = render_scene(
            &scene,
            &RenderOptions {
                width: Some(64),
                height: Some(48),
                samples_per_pixel: Some(2),
                mode: RenderMode::Raster,
                ..RenderOptions::default()
            },
        )
        .unwrap();
        assert_eq!(
            output.stats.nan_samples + output.stats.infinite_samples,
            0,
            "{}",
            path.display()
        );
        assert!(output.image.pixels.iter().all(|p| p.is_finite()));
    }
}
