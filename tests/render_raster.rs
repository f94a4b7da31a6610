//! `--mode raster`: agreement with the tracer (means, PSNR on the example
//! scenes without mirrors or glass, bump), determinism across thread
//! counts, and no NaN on any example. The analytic scenes both integrators
//! must get right (coverage, footprints, every built-in object) are in
//! `render_analytic.rs`.

mod common;

use common::psnr::{psnr_srgb8, psnr_srgb8_bytes};
use common::render::{render, scene_from};
use glam::Vec3;
use std::path::{Path, PathBuf};
use texl::render::{
    Image, NoTextureFactory, RenderMode, RenderOptions, Scene, load_scene, render_scene,
};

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

fn examples_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples")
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
    let kept = |image: &Image| -> Vec<u8> {
        image
            .to_srgb8()
            .chunks_exact(3)
            .zip(excluded)
            .filter(|(_, excluded)| !**excluded)
            .flat_map(|(pixel, _)| pixel.iter().copied())
            .collect()
    };
    psnr_srgb8_bytes(&kept(a), &kept(b))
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

        let psnr_all = psnr_srgb8(&traced, &rasterized);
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

/// Every example scene (mirrors and glass included: raster mode shades
/// them without the extra rays) renders in raster mode with no NaN or ∞.
/// (Every built-in object: `render_analytic.rs`.)
#[test]
fn raster_renders_every_example_without_nan() {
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
    let bumped_vs_trace = psnr_srgb8(&traced.image, &rasterized.image);
    let flat_vs_trace = psnr_srgb8(&traced.image, &rasterized_flat.image);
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
