//! Chapter-8 techniques in the renderer: bump (Watt §8.4), image textures
//! and mip-maps (§8.8), two-part mapping (§8.1.2) and environment maps
//! (§8.6), checked against analytic answers and supersampled references.
//!
//! The images under `examples/images/` are made by the generators below;
//! `TEXL_UPDATE_GOLDEN=1 cargo test --release --test render_techniques`
//! rewrites them (the example scenes' golden renders are in
//! `tests/render_examples.rs`).

use glam::{Affine3A, Vec2, Vec3, Vec4};
use image::{Rgb, RgbImage};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use texl::render::geometry::shape::{SceneObject, Shape};
use texl::render::shading::{ShadingBatch, ShadingSample, SurfaceTexture, TextureOutputs};
use texl::render::texturing::bump::{
    BumpMethod, BumpScratch, BumpSettings, BumpStats, bump_batch_normals,
};
use texl::render::texturing::environment::SceneEnvironment;
use texl::render::texturing::native::{HeightField, HeightSpace, HeightTexture};
use texl::render::{Image, NoTextureFactory, RenderOptions, load_scene, parse_scene, render_scene};
use texl::texture::MipMap;
use texl::texture::procedural::checkerboard_image;

fn examples_directory() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples")
}

// ---------------------------------------------------------------------------
// Image generators for the examples.

/// The Fig. 8.3 checkerboard: 8 × 8 checks on 256², light and dark grey.
fn generate_checker() -> RgbImage {
    checkerboard_image(256, 256, 8, 8, [235, 235, 225], [30, 30, 40])
}

/// A 128² picture for the mapping examples: eight coloured vertical bands,
/// white horizontal rules every 16 rows, and a dark ring in the centre, so
/// stretching, seams and orientation all show.
fn generate_pattern() -> RgbImage {
    const BANDS: [[u8; 3]; 8] = [
        [220, 50, 47],
        [240, 140, 30],
        [235, 210, 40],
        [90, 180, 60],
        [40, 160, 170],
        [50, 90, 200],
        [130, 70, 190],
        [210, 80, 150],
    ];
    RgbImage::from_fn(128, 128, |x, y| {
        let (dx, dy) = (x as f32 + 0.5 - 64.0, y as f32 + 0.5 - 40.0);
        let ring = (dx * dx + dy * dy).sqrt();
        if (18.0..26.0).contains(&ring) {
            Rgb([20, 20, 30])
        } else if y % 16 < 2 {
            Rgb([250, 250, 245])
        } else {
            Rgb(BANDS[(x / 16) as usize])
        }
    })
}

/// A 256 × 128 equirectangular sky and ground (top row the zenith): a blue
/// gradient brightening to the horizon, a bright sun disc, and a two-tone
/// checkered ground, so a chrome object's reflection is readable.
fn generate_sky() -> RgbImage {
    let (width, height) = (256u32, 128u32);
    let sun = {
        // The sun at azimuth u = 0.35, 30° above the horizon.
        let (u, elevation) = (0.35f32, 30f32.to_radians());
        let azimuth = (2.0 * u - 1.0) * std::f32::consts::PI;
        Vec3::new(
            elevation.cos() * azimuth.cos(),
            elevation.cos() * azimuth.sin(),
            elevation.sin(),
        )
    };
    RgbImage::from_fn(width, height, |x, y| {
        let u = (x as f32 + 0.5) / width as f32;
        let v = (y as f32 + 0.5) / height as f32;
        let azimuth = (2.0 * u - 1.0) * std::f32::consts::PI;
        let polar = v * std::f32::consts::PI;
        let direction = Vec3::new(
            polar.sin() * azimuth.cos(),
            polar.sin() * azimuth.sin(),
            polar.cos(),
        );
        if direction.z >= 0.0 {
            if direction.dot(sun) > 0.995 {
                return Rgb([255, 250, 225]);
            }
            let t = direction.z.sqrt();
            let horizon = Vec3::new(200.0, 220.0, 240.0);
            let zenith = Vec3::new(40.0, 90.0, 180.0);
            let c = horizon.lerp(zenith, t);
            Rgb([c.x as u8, c.y as u8, c.z as u8])
        } else {
            let checks = ((u * 16.0).floor() as i32 + (v * 16.0).floor() as i32).rem_euclid(2);
            if checks == 0 {
                Rgb([110, 90, 60])
            } else {
                Rgb([70, 110, 60])
            }
        }
    })
}

#[test]
fn example_images_match_their_generators() {
    let directory = examples_directory().join("images");
    let update = std::env::var_os("TEXL_UPDATE_GOLDEN").is_some();
    for (name, generated) in [
        ("checker.png", generate_checker()),
        ("pattern.png", generate_pattern()),
        ("sky.png", generate_sky()),
    ] {
        let path = directory.join(name);
        if update {
            std::fs::create_dir_all(&directory).unwrap();
            generated.save(&path).unwrap();
            continue;
        }
        let stored = image::open(&path)
            .unwrap_or_else(|error| panic!("{}: {error}", path.display()))
            .to_rgb8();
        assert!(stored == generated, "{} differs from its generator", name);
    }
}

// ---------------------------------------------------------------------------
// Bump (Watt §8.4): analytic cases through the renderer's bump stage.

fn plane_objects() -> Vec<SceneObject> {
    vec![SceneObject::new(Shape::Plane, 0, Affine3A::IDENTITY)]
}

/// Lanes on the y = 0 plane (N = +y, P_u = x, P_v = −z, as the renderer's
/// plane) at a few points, with the given uv footprint; `dpdu` zero makes
/// the parametrization degenerate so the solid-gradient path is taken.
fn plane_batch(duv_per_sample: f32, parametric: bool) -> ShadingBatch {
    let mut batch = ShadingBatch::with_capacity(8);
    for i in 0..8 {
        let p = Vec3::new(-1.5 + 0.4 * i as f32, 0.0, 0.3 * i as f32 - 1.0);
        batch.push(&ShadingSample {
            p_object: p,
            p_world: p,
            n_world: Vec3::Y,
            n_object: Vec3::Y,
            ng_world: Vec3::Y,
            incident: Vec3::new(0.3, -1.0, 0.1).normalize(),
            uv: Vec2::new(p.x, -p.z),
            dpdu: if parametric { Vec3::X } else { Vec3::ZERO },
            dpdv: if parametric { Vec3::NEG_Z } else { Vec3::ZERO },
            dpdx_object: Vec3::X * duv_per_sample,
            dpdy_object: Vec3::NEG_Z * duv_per_sample,
            duvdx: Vec2::new(duv_per_sample, 0.0),
            duvdy: Vec2::new(0.0, duv_per_sample),
            ..ShadingSample::default()
        });
    }
    batch
}

fn bumped_normals(
    texture: &HeightTexture,
    batch: &ShadingBatch,
    method: BumpMethod,
    scale: f32,
) -> (Vec<Vec3>, BumpStats) {
    let mut outputs = TextureOutputs::new(texture.outputs(), batch.len());
    texture.evaluate(batch, &mut outputs);
    let mut normals = Vec::new();
    let mut stats = BumpStats::default();
    bump_batch_normals(
        &plane_objects(),
        &BumpSettings { scale, method },
        1,
        texture,
        batch,
        &outputs,
        &mut BumpScratch::default(),
        &mut normals,
        &mut stats,
    );
    (normals, stats)
}

fn ramp(slope: f32) -> HeightTexture {
    HeightTexture::new(HeightField::Ramp { slope }, HeightSpace::Object, Vec3::ONE)
}

#[test]
fn bump_of_a_constant_height_leaves_the_normal_unchanged() {
    for footprint in [0.0, 1e-3, 0.05] {
        for parametric in [true, false] {
            let (normals, _) = bumped_normals(
                &ramp(0.0),
                &plane_batch(footprint, parametric),
                BumpMethod::FiniteDifference,
                1.0,
            );
            for n in normals {
                assert!((n - Vec3::Y).length() < 1e-6, "{n} (footprint {footprint})");
            }
        }
    }
}

/// Tolerance for the tilt of `B = a·x`: forward differences of a linear
/// function are exact but for f32 rounding of B at |x| ≤ 1.5 over a step
/// ≥ 0.0005 (relative error ≈ 1e-7 · 1.5 / 5e-4 ≈ 3e-4), so 1e-3 rad.
const RAMP_TILT_TOLERANCE: f32 = 1e-3;

#[test]
fn bump_of_a_ramp_on_a_plane_tilts_the_normal_by_atan_of_the_slope() {
    for slope in [0.1f32, 0.5, 1.0, 3.0] {
        for (footprint, parametric, method) in [
            (0.0, true, BumpMethod::FiniteDifference),
            (0.01, true, BumpMethod::FiniteDifference),
            (0.01, false, BumpMethod::FiniteDifference),
            (0.0, false, BumpMethod::FiniteDifference),
            (0.01, true, BumpMethod::AutomaticDifferentiation),
        ] {
            let (normals, stats) = bumped_normals(
                &ramp(slope),
                &plane_batch(footprint, parametric),
                method,
                1.0,
            );
            assert_eq!(stats.ad_fallback_batches, 0);
            for n in normals {
                let tilt = n.dot(Vec3::Y).clamp(-1.0, 1.0).acos();
                assert!(
                    (tilt - slope.atan()).abs() < RAMP_TILT_TOLERANCE,
                    "slope {slope}, {method:?}, parametric {parametric}: tilt {tilt} vs {}",
                    slope.atan()
                );
                // Uphill is +x, so the normal leans to −x, staying in the xy plane.
                assert!(n.x < 0.0 && n.z.abs() < 1e-4, "{n}");
            }
        }
    }
}

#[test]
fn automatic_differentiation_agrees_with_finite_differences_and_falls_back_when_missing() {
    let batch = plane_batch(0.01, true);
    let (by_fd, _) = bumped_normals(&ramp(0.7), &batch, BumpMethod::FiniteDifference, 2.0);
    let (by_ad, stats) = bumped_normals(
        &ramp(0.7),
        &batch,
        BumpMethod::AutomaticDifferentiation,
        2.0,
    );
    assert_eq!(stats.extra_evaluations, 0, "AD needs no extra evaluations");
    for (fd, ad) in by_fd.iter().zip(&by_ad) {
        assert!((*fd - *ad).length() < RAMP_TILT_TOLERANCE, "{fd} vs {ad}");
    }
    // fBm has no gradient here: AD falls back to FD and says so.
    let fbm = HeightTexture::new(
        HeightField::Fbm {
            frequency: 3.0,
            amplitude: 0.1,
            octaves: 3,
        },
        HeightSpace::Object,
        Vec3::ONE,
    );
    let (_, stats) = bumped_normals(&fbm, &batch, BumpMethod::AutomaticDifferentiation, 1.0);
    assert_eq!(stats.ad_fallback_batches, 1);
    assert_eq!(stats.extra_evaluations, 2);
}

#[test]
fn bump_never_gives_nan_nor_dips_below_the_geometric_surface() {
    for slope in [1e3f32, 1e30, f32::INFINITY, f32::NAN, -1e30] {
        for parametric in [true, false] {
            for scale in [1.0, -50.0, 1e20] {
                let (normals, _) = bumped_normals(
                    &ramp(slope),
                    &plane_batch(0.0, parametric),
                    BumpMethod::FiniteDifference,
                    scale,
                );
                for n in normals {
                    assert!(n.is_finite(), "slope {slope}: {n}");
                    assert!((n.length() - 1.0).abs() < 1e-4);
                    assert!(
                        n.dot(Vec3::Y) >= 0.0099,
                        "slope {slope}: {n} below the surface"
                    );
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------
// Whole renders.

fn render_file(path: &Path, size: (u32, u32), spp: u32) -> texl::render::RenderOutput {
    let scene = load_scene(path, &NoTextureFactory).unwrap_or_else(|error| panic!("{error}"));
    render_scene(
        &scene,
        &RenderOptions {
            width: Some(size.0),
            height: Some(size.1),
            samples_per_pixel: Some(spp),
            ..RenderOptions::default()
        },
    )
    .unwrap()
}

fn rms_difference(a: &Image, b: &Image) -> f64 {
    let sum: f64 = a
        .pixels
        .iter()
        .zip(&b.pixels)
        .map(|(x, y)| (*x - *y).length_squared() as f64)
        .sum();
    (sum / (3 * a.pixels.len()) as f64).sqrt()
}

/// Watt Fig. 8.3: at 1 spp the mip-mapped checkerboard is closer to a
/// 64-spp supersampled reference than the point-sampled one. (Measured
/// 160 × 120: point ≈ 0.13, trilinear ≈ 0.06 RMS, linear radiance.)
#[test]
fn mip_mapped_checkerboard_is_closer_to_the_supersampled_reference() {
    let examples = examples_directory();
    let size = (160, 120);
    let reference = render_file(&examples.join("checkerboard_point.toml"), size, 64).image;
    let point = render_file(&examples.join("checkerboard_point.toml"), size, 1).image;
    let mip = render_file(&examples.join("checkerboard_mip.toml"), size, 1).image;
    let point_error = rms_difference(&point, &reference);
    let mip_error = rms_difference(&mip, &reference);
    eprintln!("Fig. 8.3 RMS error vs 64 spp: point {point_error:.4}, trilinear {mip_error:.4}");
    assert!(
        mip_error < 0.75 * point_error,
        "trilinear {mip_error} vs point {point_error}"
    );
}

fn scene_from_text(text: &str) -> Result<texl::render::Scene, texl::render::SceneError> {
    parse_scene(
        text,
        &examples_directory().join("inline.toml"),
        &NoTextureFactory,
    )
}

#[test]
fn bump_method_ad_falls_back_and_is_counted_in_the_render_stats() {
    let text = std::fs::read_to_string(examples_directory().join("bumpy_sphere.toml"))
        .unwrap()
        .replace("bump_method = \"fd\"", "bump_method = \"ad\"");
    let scene = scene_from_text(&text).unwrap();
    let output = render_scene(
        &scene,
        &RenderOptions {
            width: Some(32),
            height: Some(32),
            samples_per_pixel: Some(1),
            ..RenderOptions::default()
        },
    )
    .unwrap();
    let bump = output.stats.bump;
    assert!(bump.batches > 0);
    assert_eq!(bump.ad_fallback_batches, bump.batches);
    assert_eq!(bump.extra_evaluations, 2 * bump.batches);
    assert_eq!(output.stats.nan_samples, 0);
}

// ---------------------------------------------------------------------------
// Environment maps (Watt §8.6).

fn constant_environment(value: Vec3) -> Arc<MipMap> {
    Arc::new(MipMap::from_linear_rgba(16, 8, vec![value.extend(1.0); 128]).unwrap())
}

#[test]
fn escaped_rays_see_the_environment_and_prefiltered_maps_of_a_constant_sky_are_constant() {
    let sky = Vec3::new(0.2, 0.5, 0.9);
    let environment = SceneEnvironment::latlong(constant_environment(sky), Vec3::ONE, true);
    for direction in [Vec3::Y, Vec3::NEG_Y, Vec3::X, Vec3::new(0.3, -0.2, 0.9)] {
        assert!((environment.radiance(direction, 0.05) - sky).length() < 1e-4);
        // Both prefiltered maps are weighted averages: a constant stays.
        let light = environment.prefiltered_lighting(Vec3::ONE, Vec3::ZERO, direction, Vec3::Y);
        assert!((light - sky).length() < 1e-3, "{light}");
        let light = environment.prefiltered_lighting(Vec3::ZERO, Vec3::ONE, direction, Vec3::Y);
        assert!((light - sky).length() < 1e-3, "{light}");
    }
    // A scene with no objects shows the environment in every pixel.
    let mut scene = scene_from_text(
        "[render]\nsize = [8, 6]\nspp = 1\n[camera]\nlook_from = [0, 0, 0]\nlook_at = [0, 0, -1]\nfov = 60\n",
    )
    .unwrap();
    scene.environment = Some(Arc::new(environment));
    let image = render_scene(&scene, &RenderOptions::default())
        .unwrap()
        .image;
    for pixel in image.pixels {
        assert!((pixel - sky).length() < 1e-4, "{pixel}");
    }
}

#[test]
fn latlong_environment_puts_the_zenith_at_the_top_row() {
    // Rows: top half red, bottom half blue.
    let texels = (0..8)
        .flat_map(|row| {
            let colour = if row < 4 {
                Vec4::new(1.0, 0.0, 0.0, 1.0)
            } else {
                Vec4::new(0.0, 0.0, 1.0, 1.0)
            };
            std::iter::repeat_n(colour, 16)
        })
        .collect();
    let map = Arc::new(MipMap::from_linear_rgba(16, 8, texels).unwrap());
    let environment = SceneEnvironment::latlong(map, Vec3::ONE, false);
    assert!((environment.radiance(Vec3::Y, 0.0) - Vec3::X).length() < 1e-5);
    assert!((environment.radiance(Vec3::NEG_Y, 0.0) - Vec3::Z).length() < 1e-5);
}

// ---------------------------------------------------------------------------
// Scene keys.

#[test]
fn scene_keys_for_images_mappings_and_environments_are_checked() {
    let base = "[camera]\nlook_from = [0, 0, 3]\nlook_at = [0, 0, 0]\nfov = 40\n";
    let cases = [
        (
            "[materials.m]\ntexture = { image = \"images/checker.png\", filter = \"cubic\" }\n",
            "not one of point, bilinear, trilinear",
        ),
        (
            "[materials.m]\ntexture = { image = \"images/checker.png\", wrap = \"tile\" }\n",
            "not one of repeat, clamp, mirror",
        ),
        (
            "[materials.m]\ntexture = { image = \"images/missing.png\" }\n",
            "missing.png",
        ),
        (
            "[materials.m]\ntexture = { image = \"images/pattern.png\", mapping = { surface = \"torus\", by = \"normal\" } }\n",
            "not one of plane, cylinder, cube, sphere",
        ),
        (
            "[materials.m]\ntexture = { image = \"images/pattern.png\", mapping = { surface = \"plane\", by = \"reflected\" } }\n",
            "needs space = \"world\"",
        ),
        (
            "[materials.m]\ntexture = { native = \"checker\", filter = \"point\" }\n",
            "apply to `image` textures",
        ),
        (
            "[materials.m]\nbump_method = \"symbolic\"\n",
            "is not \"fd\" or \"ad\"",
        ),
    ];
    for (section, expected) in cases {
        let error = scene_from_text(&format!("{base}{section}")).unwrap_err();
        assert!(
            error.message.contains(expected),
            "{section}: {}",
            error.message
        );
        assert!(error.line > 0, "{section}: no position");
    }
    let environment_cases = [
        (
            "environment = { cube = [\"images/sky.png\"] }\n",
            "needs 6 images",
        ),
        (
            "environment = { sphere = \"images/sky.png\", prefiltered = true }\n",
            "needs a `latlong` map",
        ),
        (
            "environment = { latlong = \"images/sky.png\", sphere = \"images/sky.png\" }\n",
            "exactly one of",
        ),
    ];
    for (line, expected) in environment_cases {
        let error = scene_from_text(&format!("{line}{base}")).unwrap_err();
        assert!(
            error.message.contains(expected),
            "{line}: {}",
            error.message
        );
    }
    // Every mapping surface and O mapping builds.
    for surface in ["plane", "cylinder", "cube", "sphere"] {
        for by in ["normal", "centroid", "intermediate"] {
            let text = format!(
                "{base}[materials.m]\ntexture = {{ image = \"images/pattern.png\", mapping = {{ surface = \"{surface}\", by = \"{by}\" }} }}\n"
            );
            scene_from_text(&text).unwrap_or_else(|error| panic!("{surface}/{by}: {error}"));
        }
    }
}
