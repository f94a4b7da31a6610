//! Bump maths (Watt §8.4): constant heights leave N alone, B = a·x on a plane
//! tilts N by atan(a), degenerate and extreme input stays finite, unit and
//! above the geometric surface.

use glam::Vec3;
use proptest::prelude::*;
use texl::texture::bump::{MIN_COSINE_TO_GEOMETRIC_NORMAL, clamp_above_geometric};
use texl::texture::{blinn_bump_normal, bump_finite_difference_step, gradient_bump_normal};

/// The angle between two vectors, by atan2 (acos loses precision at small
/// angles in f32).
fn angle_between(a: Vec3, b: Vec3) -> f32 {
    let (a, b) = (a.normalize(), b.normalize());
    a.cross(b).length().atan2(a.dot(b))
}

fn assert_unit_and_above(n: Vec3, geometric: Vec3) {
    assert!(n.is_finite(), "{n}");
    assert!((n.length() - 1.0).abs() < 1e-4, "{n}");
    let g = geometric.try_normalize().unwrap_or(Vec3::Z);
    assert!(
        n.dot(g) >= MIN_COSINE_TO_GEOMETRIC_NORMAL - 1e-4,
        "{n} below {g}"
    );
}

#[test]
fn constant_height_leaves_the_normal_unchanged() {
    let cases = [
        (Vec3::Z, Vec3::X, Vec3::Y),
        (
            Vec3::new(0.3, -0.4, 0.866),
            Vec3::new(0.866, 0.0, -0.3),
            Vec3::new(0.1, 0.9, 0.2),
        ),
        (
            Vec3::new(1.0, 2.0, 3.0),
            Vec3::new(5.0, 0.0, 0.0),
            Vec3::new(0.0, 0.01, 0.0),
        ),
    ];
    for (n, pu, pv) in cases {
        let unit = n.normalize();
        assert!((blinn_bump_normal(n, n, pu, pv, 0.0, 0.0, 3.0) - unit).length() < 1e-6);
        assert!((gradient_bump_normal(n, n, Vec3::ZERO, 3.0) - unit).length() < 1e-6);
        // A gradient along N has no tangent-plane part: also unchanged.
        assert!((gradient_bump_normal(n, n, 7.0 * n, 1.0) - unit).length() < 1e-5);
        // bump_scale = 0 switches any bump off.
        assert!((blinn_bump_normal(n, n, pu, pv, 4.0, -2.0, 0.0) - unit).length() < 1e-6);
    }
}

#[test]
fn linear_height_on_a_plane_tilts_by_atan_a() {
    for a in [0.01f32, 0.1, 0.5, 1.0, 3.0, 10.0] {
        let expected_angle = a.atan();
        // Plane z = 0, P(u, v) = (u, v, 0), B = a·x = a·u: B_u = a, B_v = 0.
        let blinn = blinn_bump_normal(Vec3::Z, Vec3::Z, Vec3::X, Vec3::Y, a, 0.0, 1.0);
        assert!(
            (angle_between(blinn, Vec3::Z) - expected_angle).abs() < 1e-5,
            "a={a}: {blinn}"
        );
        // It tilts away from the rising height: towards −x.
        assert!(blinn.x < 0.0 && blinn.y.abs() < 1e-6);
        // The same through the solid gradient ∇B = (a, 0, 0).
        let solid = gradient_bump_normal(Vec3::Z, Vec3::Z, Vec3::new(a, 0.0, 0.0), 1.0);
        assert!((solid - blinn).length() < 1e-5, "a={a}: {solid} vs {blinn}");
        // bump_scale multiplies the slope.
        let scaled = blinn_bump_normal(Vec3::Z, Vec3::Z, Vec3::X, Vec3::Y, a, 0.0, 0.5);
        assert!((angle_between(scaled, Vec3::Z) - (0.5 * a).atan()).abs() < 1e-5);
    }
}

#[test]
fn blinn_bump_does_not_depend_on_the_parametrization_scale() {
    // P(u, v) = (2u, 3v, 0): B = a·x has B_u = 2a; the normal must still
    // tilt by atan(a) in x. B = b·y has B_v = 3b and tilts by atan(b) in y.
    let a = 0.7f32;
    let b = 0.2f32;
    let n = blinn_bump_normal(
        Vec3::Z,
        Vec3::Z,
        2.0 * Vec3::X,
        3.0 * Vec3::Y,
        2.0 * a,
        0.0,
        1.0,
    );
    assert!((angle_between(n, Vec3::Z) - a.atan()).abs() < 1e-5);
    let n = blinn_bump_normal(
        Vec3::Z,
        Vec3::Z,
        2.0 * Vec3::X,
        3.0 * Vec3::Y,
        0.0,
        3.0 * b,
        1.0,
    );
    assert!((angle_between(n, Vec3::Z) - b.atan()).abs() < 1e-5);
    assert!(n.y < 0.0);
    // Both together: the exact displaced-surface normal (−a, −b, 1).
    let n = blinn_bump_normal(
        Vec3::Z,
        Vec3::Z,
        2.0 * Vec3::X,
        3.0 * Vec3::Y,
        2.0 * a,
        3.0 * b,
        1.0,
    );
    assert!((n - Vec3::new(-a, -b, 1.0).normalize()).length() < 1e-5);
}

#[test]
fn blinn_bump_on_a_tilted_plane_matches_the_displaced_surface() {
    // A plane through the origin with orthonormal tangents t1, t2 and normal
    // n = t1 × t2; B = a·(distance along t1). The displaced surface is a
    // plane whose normal is n − a·t1 (normalised).
    let t1 = Vec3::new(1.0, 1.0, 0.0).normalize();
    let t2 = Vec3::new(-1.0, 1.0, 1.0).normalize();
    let n = t1.cross(t2);
    let a = 0.4;
    let bumped = blinn_bump_normal(n, n, t1, t2, a, 0.0, 1.0);
    assert!((bumped - (n - a * t1).normalize()).length() < 1e-5);
    let solid = gradient_bump_normal(n, n, a * t1 + 5.0 * n, 1.0);
    assert!((solid - (n - a * t1).normalize()).length() < 1e-5);
}

#[test]
fn extreme_heights_stay_finite_unit_and_above_the_surface() {
    let huge = [
        1e6f32,
        1e30,
        f32::MAX,
        f32::INFINITY,
        f32::NEG_INFINITY,
        -1e30,
    ];
    for &bu in &huge {
        for &bv in &[0.0, 1.0, f32::INFINITY, -1e20] {
            let n = blinn_bump_normal(Vec3::Z, Vec3::Z, Vec3::X, Vec3::Y, bu, bv, 1.0);
            assert_unit_and_above(n, Vec3::Z);
            // Tilted (almost) all the way: at the clamp.
            assert!(n.z < 0.02, "{bu} {bv}: {n}");
        }
        let n = gradient_bump_normal(Vec3::Z, Vec3::Z, Vec3::new(bu, 0.0, 1.0), 1.0);
        assert_unit_and_above(n, Vec3::Z);
        assert!(n.z < 0.02);
    }
    // NaN derivatives: unperturbed.
    assert_eq!(
        blinn_bump_normal(Vec3::Z, Vec3::Z, Vec3::X, Vec3::Y, f32::NAN, 1.0, 1.0),
        Vec3::Z
    );
    assert_eq!(
        gradient_bump_normal(Vec3::Z, Vec3::Z, Vec3::new(1.0, f32::NAN, 0.0), 1.0),
        Vec3::Z
    );
    assert_eq!(
        blinn_bump_normal(Vec3::Z, Vec3::Z, Vec3::X, Vec3::Y, 1.0, 1.0, f32::NAN),
        Vec3::Z
    );
}

#[test]
fn zero_length_and_degenerate_inputs_have_documented_results() {
    // Zero shading normal: the geometric normal is used.
    let n = blinn_bump_normal(Vec3::ZERO, Vec3::Y, Vec3::X, Vec3::NEG_Z, 0.0, 0.0, 1.0);
    assert_eq!(n, Vec3::Y);
    // Both zero: +Z.
    assert!(gradient_bump_normal(Vec3::ZERO, Vec3::ZERO, Vec3::X, 1.0).z > 0.0);
    assert_eq!(
        blinn_bump_normal(Vec3::ZERO, Vec3::ZERO, Vec3::X, Vec3::Y, 0.0, 0.0, 1.0),
        Vec3::Z
    );
    // Degenerate parametrization (P_v = 0, as at a sphere's pole): unperturbed.
    assert_eq!(
        blinn_bump_normal(Vec3::Z, Vec3::Z, Vec3::X, Vec3::ZERO, 5.0, 5.0, 1.0),
        Vec3::Z
    );
    assert_eq!(
        blinn_bump_normal(Vec3::Z, Vec3::Z, Vec3::X, 2.0 * Vec3::X, 5.0, 5.0, 1.0),
        Vec3::Z
    );
    // NaN normal with a good geometric one.
    let n = gradient_bump_normal(Vec3::NAN, Vec3::X, Vec3::ZERO, 1.0);
    assert_eq!(n, Vec3::X);
}

#[test]
fn grazing_shading_normal_is_clamped_above_the_geometric_surface() {
    // A smooth-shading normal already 80° from the geometric one, bumped
    // further over: the result is held at the minimum cosine, on the same
    // side (its tangential direction is kept).
    let geometric = Vec3::Z;
    let shading = Vec3::new(80f32.to_radians().sin(), 0.0, 80f32.to_radians().cos());
    let tangent_u = Vec3::new(-shading.z, 0.0, shading.x); // ⟂ shading, in xz
    let bumped = blinn_bump_normal(shading, geometric, tangent_u, Vec3::Y, -5.0, 0.0, 1.0);
    assert_unit_and_above(bumped, geometric);
    assert!((bumped.dot(geometric) - MIN_COSINE_TO_GEOMETRIC_NORMAL).abs() < 1e-5);
    assert!(bumped.x > 0.99);
    // A normal exactly opposite the geometric normal: some valid direction.
    let flipped = clamp_above_geometric(Vec3::NEG_Z, Vec3::Z);
    assert_unit_and_above(flipped, Vec3::Z);
    // Normals already above are untouched.
    let fine = Vec3::new(0.6, 0.0, 0.8);
    assert_eq!(clamp_above_geometric(fine, Vec3::Z), fine);
}

#[test]
fn finite_difference_step_follows_pbrt() {
    assert_eq!(bump_finite_difference_step(0.02, -0.04), 0.03);
    assert_eq!(bump_finite_difference_step(0.0, 0.0), 0.0005);
    assert_eq!(bump_finite_difference_step(f32::NAN, 1.0), 0.0005);
    assert_eq!(bump_finite_difference_step(f32::INFINITY, 1.0), 0.0005);
}

fn any_vec3(range: f32) -> impl Strategy<Value = Vec3> {
    (-range..range, -range..range, -range..range).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

proptest! {
    #[test]
    fn blinn_bump_is_always_unit_and_above_the_surface(
        normal in any_vec3(10.0),
        geometric in any_vec3(10.0),
        dp_du in any_vec3(100.0),
        dp_dv in any_vec3(100.0),
        db_du in -1e10f32..1e10,
        db_dv in -1e10f32..1e10,
        scale in -100.0f32..100.0,
    ) {
        let n = blinn_bump_normal(normal, geometric, dp_du, dp_dv, db_du, db_dv, scale);
        prop_assert!(n.is_finite());
        prop_assert!((n.length() - 1.0).abs() < 1e-4);
        if let Some(g) = geometric.try_normalize() {
            prop_assert!(n.dot(g) >= MIN_COSINE_TO_GEOMETRIC_NORMAL - 1e-4);
        }
    }

    #[test]
    fn gradient_bump_is_always_unit_and_above_the_surface(
        normal in any_vec3(10.0),
        geometric in any_vec3(10.0),
        gradient in any_vec3(1e20),
        scale in -100.0f32..100.0,
    ) {
        let n = gradient_bump_normal(normal, geometric, gradient, scale);
        prop_assert!(n.is_finite());
        prop_assert!((n.length() - 1.0).abs() < 1e-4);
        if let Some(g) = geometric.try_normalize() {
            prop_assert!(n.dot(g) >= MIN_COSINE_TO_GEOMETRIC_NORMAL - 1e-4);
        }
    }
}
