//! `--mode raster`: analytic coverage, agreement with the tracer (means,
//! footprints, PSNR on the example scenes without mirrors or glass),
//! determinism across thread counts, and no NaN on any built-in object.

use glam::Vec3;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use texl::render::shading::{OutputKind, ShadingBatch, SurfaceTexture, TextureOutputs};
use texl::render::{
    Image, NoTextureFactory, OutputDesc, RenderMode, RenderOptions, Scene, load_scene, parse_scene,
    render_scene,
};

fn scene_from(text: &str) -> Scene {
    parse_scene(text, Path::new("raster.toml"), &NoTextureFactory).expect("test scene parses")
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

/// PSNR (8-bit sRGB) over the pixels whose `excluded` flag is false.
fn masked_psnr_8bit(a: &Image, b: &Image, excluded: &[bool]) -> f64 {
    let (a, b) = (a.to_srgb8(), b.to_srgb8());
    let mut squared_error = 0.0f64;
    let mut count = 0usize;
    for (pixel, _) in excluded
        .iter()
        .enumerate()
        .filter(|(_, excluded)| !**excluded)
    {
        for channel in 0..3 {
            let index = pixel * 3 + channel;
            squared_error += (a[index] as f64 - b[index] as f64).powi(2);
            count += 1;
        }
    }
    let mean = squared_error / count.max(1) as f64;
    if mean == 0.0 {
        f64::INFINITY
    } else {
        10.0 * (255.0f64 * 255.0 / mean).log10()
    }
}

/// Pixels where the two images differ by more than `threshold` (8-bit, any
/// channel), grown by one pixel in every direction (the tent filter's reach).
fn difference_mask(a: &Image, b: &Image, threshold: u8) -> Vec<bool> {
    let (width, height) = (a.width as i64, a.height as i64);
    let (a, b) = (a.to_srgb8(), b.to_srgb8());
    let differs: Vec<bool> = (0..(width * height) as usize)
        .map(|pixel| (0..3).any(|c| a[pixel * 3 + c].abs_diff(b[pixel * 3 + c]) > threshold))
        .collect();
    let mut grown = vec![false; differs.len()];
    for y in 0..height {
        for x in 0..width {
            if !differs[(y * width + x) as usize] {
                continue;
            }
            for ny in (y - 1).max(0)..=(y + 1).min(height - 1) {
                for nx in (x - 1).max(0)..=(x + 1).min(width - 1) {
                    grown[(ny * width + nx) as usize] = true;
                }
            }
        }
    }
    grown
}

/// The scene with every object a flat, self-lit colour of its own (ambient
/// 1, no lights, black background): trace and raster renders of it differ
/// only where the tessellated silhouettes differ from the analytic ones.
fn object_id_scene(scene: &Scene) -> Scene {
    let mut id_scene = scene.clone();
    id_scene.lights.clear();
    id_scene.environment = None;
    id_scene.settings.ambient = Vec3::ONE;
    id_scene.settings.background = Vec3::ZERO;
    id_scene.materials = (0..scene.objects.len())
        .map(|index| {
            // Well-separated colours, none dark: index through three coprime strides.
            let component = |stride: usize, modulus: usize| {
                0.25 + 0.75 * ((index * stride + 1) % modulus) as f32 / modulus as f32
            };
            texl::render::Material::matte(
                &format!("id{index}"),
                Vec3::new(component(5, 7), component(3, 11), component(7, 13)),
            )
        })
        .collect();
    for (index, object) in id_scene.objects.iter_mut().enumerate() {
        object.material_index = index;
    }
    id_scene
}

/// The scene with each spherical light shrunk to a point light at its
/// centre: where its trace render differs from the area-lit one is the
/// penumbra (and the area light's sampling noise).
fn point_light_scene(scene: &Scene) -> Scene {
    use texl::render::geometry::light::Light;
    let mut point_scene = scene.clone();
    for light in &mut point_scene.lights {
        if let Light::Sphere {
            centre, intensity, ..
        } = *light
        {
            *light = Light::Point {
                position: centre,
                intensity,
            };
        }
    }
    point_scene
}

/// Trace vs raster on the example scenes that have no mirror or glass
/// (raster mode has neither), PSNR (8-bit sRGB, 240×180×16) over three
/// pixel sets:
///
/// - **all** pixels;
/// - **masked**: without the pixels where the two integrators legitimately
///   differ, each mask found from renders that do not involve the
///   comparison itself: (1) silhouettes, where a flat-colour object-ID
///   render differs between trace and raster (tessellated outlines of the
///   analytic shapes); (2) penumbrae, where the tracer's render with the
///   spherical lights shrunk to points differs from the area-lit one by
///   more than 16 levels (PCSS from the light's centre cannot match
///   sampled shadow rays there); (3) unconverged pixels, where two tracer
///   renders with different seeds differ by more than 4 levels (the
///   reference's own noise: penumbra sampling, and the unfiltered checker
///   aliasing towards the horizon);
/// - **hard shadows**: both integrators with point lights, silhouettes and
///   unconverged pixels masked: shadow map against shadow ray where both
///   have a single answer.
///
/// Measured on this branch (2 threads): checker_sphere 42.8 dB all, 58.1 dB
/// masked (29 % excluded), 70.8 dB hard shadows; meshes 41.4 / 55.3 (15 %
/// excluded) / 63.7 dB (66.7 before merging main at 05:35). (Before the fix of the orthographic shadow map,
/// whose clamped edge texels shadowed the far ground from the directional
/// light, these were 30.1 and 26.0 dB over all pixels.) Bounds leave
/// ~1.5–2 dB of margin.
#[test]
fn raster_agrees_with_trace_on_mirror_free_examples() {
    for (name, min_all, min_masked, min_hard) in [
        ("checker_sphere.toml", 41.0, 56.0, 68.0),
        // Hard shadows 63.9 dB since the tracer's shadow rays start at the
        // f32 error bound of P instead of 1e-4 |P| (docs/EXTREMES.md): the
        // tracer changed, not the rasterizer.
        ("meshes.toml", 39.5, 53.0, 62.0),
    ] {
        let scene = load_scene(&examples_dir().join(name), &NoTextureFactory).unwrap();
        assert!(
            scene
                .materials
                .iter()
                .all(|m| m.mirror == Vec3::ZERO && m.transmission == Vec3::ZERO),
            "{name} has a mirror or glass"
        );
        let render = |scene: &Scene, mode| render_scene(scene, &small_options(mode, 2)).unwrap();
        let traced = render(&scene, RenderMode::Trace).image;
        let rasterized = render(&scene, RenderMode::Raster).image;

        let id_scene = object_id_scene(&scene);
        let silhouettes = difference_mask(
            &render(&id_scene, RenderMode::Trace).image,
            &render(&id_scene, RenderMode::Raster).image,
            2,
        );
        let point_scene = point_light_scene(&scene);
        let point_traced = render(&point_scene, RenderMode::Trace).image;
        let penumbrae = difference_mask(&traced, &point_traced, 16);
        let mut reseeded = scene.clone();
        reseeded.settings.seed ^= 0x5eed;
        let unconverged = difference_mask(&traced, &render(&reseeded, RenderMode::Trace).image, 4);
        let fraction =
            |mask: &[bool]| mask.iter().filter(|&&e| e).count() as f64 / mask.len() as f64;
        let excluded: Vec<bool> = (0..silhouettes.len())
            .map(|pixel| silhouettes[pixel] || penumbrae[pixel] || unconverged[pixel])
            .collect();
        let excluded_fraction = fraction(&excluded);
        eprintln!(
            "{name}: masks: silhouettes {:.1} %, penumbrae {:.1} %, unconverged {:.1} %",
            100.0 * fraction(&silhouettes),
            100.0 * fraction(&penumbrae),
            100.0 * fraction(&unconverged)
        );

        let psnr_all = psnr_8bit(&traced, &rasterized);
        let psnr_masked = masked_psnr_8bit(&traced, &rasterized, &excluded);
        let silhouettes_or_unconverged: Vec<bool> = (0..silhouettes.len())
            .map(|pixel| silhouettes[pixel] || unconverged[pixel])
            .collect();
        let psnr_hard = masked_psnr_8bit(
            &point_traced,
            &render(&point_scene, RenderMode::Raster).image,
            &silhouettes_or_unconverged,
        );
        eprintln!(
            "{name}: trace vs raster PSNR {psnr_all:.2} dB all pixels, {psnr_masked:.2} dB \
             without silhouettes, penumbrae and unconverged pixels ({:.1} % excluded), {psnr_hard:.2} dB \
             with point lights (hard shadows; silhouettes and unconverged pixels excluded)",
            100.0 * excluded_fraction
        );
        assert!(
            excluded_fraction < 0.35,
            "{name}: mask covers {excluded_fraction}"
        );
        assert!(
            psnr_all >= min_all,
            "{name}: PSNR {psnr_all:.2} dB < {min_all}"
        );
        assert!(
            psnr_masked >= min_masked,
            "{name}: masked PSNR {psnr_masked:.2} dB < {min_masked}"
        );
        assert!(
            psnr_hard >= min_hard,
            "{name}: hard-shadow PSNR {psnr_hard:.2} dB < {min_hard}"
        );
    }
}

/// The rasterizer's bytes do not depend on the thread count.
#[test]
fn raster_threads_1_and_2_give_identical_bytes() {
    for name in ["checker_sphere.toml", "meshes.toml"] {
        let scene = load_scene(&examples_dir().join(name), &NoTextureFactory).unwrap();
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
    use texl::render::scene::default_scene::{DefaultObject, default_scene};
    use texl::render::texturing::native::ConstantTexture;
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
        let scene = load_scene(
            &path,
            &texl::render::texturing::texl::VmTextureFactory::default(),
        )
        .unwrap();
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

/// The rasterizer runs the same bump stage as the tracer (Watt §8.4): on the
/// bumpy sphere it bumps every textured batch, agrees with the tracer, and
/// differs from the same scene with the bump switched off.
#[test]
fn raster_bumps_like_the_tracer() {
    let scene = load_scene(&examples_dir().join("bumpy_sphere.toml"), &NoTextureFactory).unwrap();
    let options = |mode| RenderOptions {
        width: Some(120),
        height: Some(120),
        samples_per_pixel: Some(4),
        mode,
        threads: Some(2),
        ..RenderOptions::default()
    };
    let traced = render_scene(&scene, &options(RenderMode::Trace)).unwrap();
    let rasterized = render_scene(&scene, &options(RenderMode::Raster)).unwrap();
    assert!(rasterized.stats.bump.batches > 0, "raster bumped nothing");
    assert_eq!(
        rasterized.stats.bump.batches, rasterized.stats.texture_batches,
        "every textured raster batch of the bumpy sphere is bumped"
    );
    let mut flat = scene.clone();
    for material in &mut flat.materials {
        material.bump.scale = 0.0;
    }
    let rasterized_flat = render_scene(&flat, &options(RenderMode::Raster)).unwrap();
    let bumped_vs_trace = psnr_8bit(&traced.image, &rasterized.image);
    let flat_vs_trace = psnr_8bit(&traced.image, &rasterized_flat.image);
    eprintln!(
        "bumpy_sphere 120x120x4: raster vs trace {bumped_vs_trace:.2} dB; unbumped raster vs trace {flat_vs_trace:.2} dB"
    );
    assert!(
        bumped_vs_trace >= 30.0,
        "raster vs trace {bumped_vs_trace:.2} dB"
    );
    assert!(
        bumped_vs_trace > flat_vs_trace + 5.0,
        "bumped raster ({bumped_vs_trace:.2} dB) is not closer to the tracer than unbumped ({flat_vs_trace:.2} dB)"
    );
}
