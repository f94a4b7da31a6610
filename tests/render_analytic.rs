//! Analytic scenes whose answers are known in closed form (pbrt's style of
//! renderer test): coverage fractions, a Lambertian mean, the footprint.
//! Where the answer does not depend on the integrator, each test runs
//! both, with the same bound for both.

mod common;

use common::render::{FootprintRecorder, MODES, render, scene_from};
use glam::Vec3;
use std::sync::Arc;
use texl::render::{RenderOptions, render_scene};

/// A disc of radius R facing the camera on its axis at distance D projects
/// to a circle of radius R / (D tan(fov/2)) half-heights, so with ambient 1,
/// diffuse 1, no lights and a black background the mean pixel is the
/// covered fraction π ρ² (H/2)² / (W H). The rasterized disc is a polygon
/// of n segments whose area is (n / 2π) sin(2π/n) of the circle's; the
/// tessellation keeps that within the same tolerance.
#[test]
fn disc_facing_camera_covers_its_projected_area() {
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
    let rho = radius / (distance * (fov_degrees.to_radians() / 2.0).tan());
    let (width, height) = (160.0f64, 120.0f64);
    let expected = std::f64::consts::PI * (rho * height / 2.0).powi(2) / (width * height);
    for mode in MODES {
        let mean = render(&scene, mode, None).mean().x as f64;
        assert!(
            (mean - expected).abs() < 0.003,
            "{mode:?}: mean {mean}, expected coverage {expected}"
        );
    }
}

/// A ground plane seen by a camera at height h pitched down by θ: the
/// horizon sits tan θ / tan(fov/2) half-heights above the centre, so the
/// plane covers (1 + tan θ / tan(fov/2)) / 2 of the frame. The rasterized
/// plane (a finite grid of rings out to ~6·10⁴ units) must reach the
/// horizon too.
#[test]
fn ground_plane_covers_the_frame_below_the_horizon() {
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
    let expected = (1.0 + pitch.tan() / (fov / 2.0).tan()) / 2.0;
    for mode in MODES {
        let mean = render(&scene, mode, None).mean().x as f64;
        // Near the horizon the plane is hit at huge distances; one pixel
        // row of 200 is the tolerance.
        assert!(
            (mean - expected).abs() < 1.0 / 200.0,
            "{mode:?}: mean {mean}, expected {expected}"
        );
    }
}

/// A Lambertian sphere lit by a directional light along the view direction.
/// Orthographically N·L over the projected disc averages 2/3; in
/// perspective the silhouette normals tilt by up to asin(r/D), an O(r/D)
/// change, so the expected mean is the exact f64 quadrature over the
/// image plane of kd E (N·L) on the ray through each film radius s:
/// mean = ∫ kd E n_z(s) 2π s ds / (film area).
#[test]
fn lambertian_sphere_lit_from_the_camera_has_known_mean() {
    let (distance, radius, kd, irradiance) = (100.0f64, 1.0f64, 0.7f64, 1.2f64);
    let tan_half_fov = radius / distance / 0.8;
    let fov_degrees = 2.0 * tan_half_fov.atan().to_degrees();
    let scene = scene_from(&format!(
        r#"
[render]
size = [100, 100]
spp = 16
filter = "box"
background = [0, 0, 0]
ambient = [0, 0, 0]
[camera]
look_from = [0, 0, {distance}]
look_at = [0, 0, 0]
fov = {fov_degrees}
[[lights]]
type = "directional"
direction = [0, 0, -1]
radiance = [{irradiance}, {irradiance}, {irradiance}]
[materials.matte]
diffuse = [{kd}, {kd}, {kd}]
specular = [0, 0, 0]
[[objects]]
shape = {{ type = "sphere", radius = {radius} }}
material = "matte"
"#
    ));
    let output = render_scene(&scene, &RenderOptions::default()).unwrap();
    // Film radius s is tan(angle off axis); the silhouette is at
    // s_max = tan(asin(r/D)). Midpoint rule with 100 000 steps.
    let silhouette = (radius / distance).asin().tan();
    let steps = 100_000;
    let mut integral = 0.0;
    for step in 0..steps {
        let s = (step as f64 + 0.5) / steps as f64 * silhouette;
        // Ray from (0, 0, D) along (s, 0, -1)/|…| meets the sphere at t.
        let norm = (1.0 + s * s).sqrt();
        let dz = -1.0 / norm;
        let half_b = distance * dz;
        let c = distance * distance - radius * radius;
        let t = -half_b - (half_b * half_b - c).max(0.0).sqrt();
        let normal_z = (distance + t * dz) / radius;
        integral += normal_z * 2.0 * std::f64::consts::PI * s * (silhouette / steps as f64);
    }
    let film_area = (2.0 * tan_half_fov) * (2.0 * tan_half_fov);
    let expected = kd * irradiance * integral / film_area;
    let orthographic = kd
        * irradiance
        * (2.0 / 3.0)
        * std::f64::consts::PI
        * (silhouette / tan_half_fov * 50.0).powi(2)
        / (100.0 * 100.0);
    assert!((expected - orthographic).abs() / orthographic < 0.02);
    let mean = output.image.mean().x as f64;
    assert!(
        (mean - expected).abs() / expected < 0.003,
        "mean {mean}, expected {expected} (orthographic estimate {orthographic})"
    );
    assert_eq!(output.stats.nan_samples + output.stats.infinite_samples, 0);
}

/// On a plane facing the camera at distance D, neighbouring samples are
/// 2 D tan(fov/2) / H / sqrt(spp) apart at the centre of the image: the
/// footprint the ray differentials (trace) or the 2×2-quad differences
/// (raster) must report. The plane's uv is its object x, -z, so |duv/dx|
/// is the same number.
#[test]
fn footprint_matches_sample_spacing_on_a_facing_plane() {
    let (distance, fov_degrees, height, spp) = (5.0f32, 30.0f32, 90u32, 4u32);
    let expected = 2.0 * distance * (fov_degrees.to_radians() / 2.0).tan()
        / height as f32
        / (spp as f32).sqrt();
    for mode in MODES {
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
        let recorder = FootprintRecorder::new();
        scene.materials[0] = scene.materials[0]
            .clone()
            .with_texture_by_convention(recorder.clone());
        render(&scene, mode, Some(1));
        let samples = recorder.samples.lock().unwrap();
        assert_eq!(samples.len(), (90 * height * spp) as usize, "{mode:?}");
        assert!(
            samples.iter().all(|sample| sample.batch_len <= 64),
            "{mode:?}: a batch over 64 samples"
        );
        let centre = samples
            .iter()
            .min_by(|a, b| a.p_world.length().total_cmp(&b.p_world.length()))
            .unwrap();
        assert!(
            (centre.footprint - expected).abs() / expected < 0.01,
            "{mode:?}: footprint {}, expected {expected}",
            centre.footprint
        );
        assert!(
            (centre.duvdx - expected).abs() / expected < 0.01,
            "{mode:?}: |duv/dx| {}, expected {expected}",
            centre.duvdx
        );
    }
}

/// Every built-in object renders on the default scene without NaNs, and
/// covers a plausible part of the frame (not empty, not everything).
#[test]
fn default_scene_renders_every_object() {
    use texl::render::scene::default_scene::{DefaultObject, default_scene};
    use texl::render::texturing::native::ConstantTexture;
    for mode in MODES {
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
                    mode,
                    ..RenderOptions::default()
                },
            )
            .unwrap();
            assert_eq!(
                output.stats.nan_samples + output.stats.infinite_samples,
                0,
                "{mode:?} {name}"
            );
            // Red-dominant pixels are the textured object (the ground is
            // grey, the sky blue-grey).
            let red_fraction = output
                .image
                .pixels
                .iter()
                .filter(|p| p.x > 2.0 * p.y.max(p.z) && p.x > 0.02)
                .count() as f32
                / output.image.pixels.len() as f32;
            // The plane is the textured object itself and may fill the frame.
            let upper = if name == "plane" { 1.0 } else { 0.95 };
            assert!(
                red_fraction > 0.03 && red_fraction <= upper,
                "{mode:?} {name}: {red_fraction}"
            );
        }
    }
}

/// The shading-normal derivative of a smooth mesh (the reflected ray
/// differentials use it) against the analytic answer on the sphere it
/// tessellates: for a unit sphere the unit normal is P itself, so a step dp
/// in the tangent plane turns it by dp (radius 1). A flat quad's is zero.
#[test]
fn smooth_mesh_normal_derivative_matches_the_sphere_it_tessellates() {
    use texl::render::geometry::mesh::{MeshHit, TriangleMesh};
    let sphere = TriangleMesh::sphere(64, 128);
    assert!(
        sphere.normals.is_some(),
        "the tessellated sphere has vertex normals"
    );
    let mut checked = 0;
    for triangle in (0..sphere.triangle_count() as u32).step_by(97) {
        let hit = MeshHit {
            t: 0.0,
            triangle,
            b1: 0.3,
            b2: 0.3,
        };
        let surface = sphere.surface_at(&hit);
        let (tangent, _) = surface.ns.any_orthonormal_pair();
        let step = tangent * 1e-3;
        let derivative = sphere.shading_normal_differential(&hit, step);
        let expected = step - surface.ns * surface.ns.dot(step);
        let error = (derivative - expected).length() / step.length();
        // Near the poles the triangles are slivers; the rest are fine.
        if surface.ns.z.abs() < 0.9 {
            assert!(
                error < 0.05,
                "triangle {triangle}: {derivative:?} vs {expected:?}"
            );
            checked += 1;
        }
    }
    assert!(checked > 100, "only {checked} triangles checked");
    let quad = TriangleMesh::quad(2, 2);
    let hit = MeshHit {
        t: 0.0,
        triangle: 0,
        b1: 0.2,
        b2: 0.3,
    };
    assert_eq!(
        quad.shading_normal_differential(&hit, Vec3::new(1e-3, 2e-3, 0.0)),
        Vec3::ZERO
    );
}
