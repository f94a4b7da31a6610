//! Environment maps (Watt §8.6): cube-face convention, lat-long and sphere
//! map coordinates, pole treatment, cone filtering, Miller–Hoffman
//! prefiltering.

use glam::{Mat3, Vec2, Vec3, Vec4};
use std::f32::consts::{FRAC_1_SQRT_2, PI};
use std::sync::Arc;
use texl::texture::{
    CubeEnvironmentMap, CubeFace, LatLongEnvironmentMap, LatLongProjection, MipMap,
    PrefilterSettings, SphereEnvironmentMap, prefilter_miller_hoffman, reflected_view_direction,
};

fn constant_mipmap(width: u32, height: u32, colour: Vec4) -> Arc<MipMap> {
    Arc::new(
        MipMap::from_linear_rgba(width, height, vec![colour; (width * height) as usize]).unwrap(),
    )
}

fn mipmap_from_fn(width: u32, height: u32, f: impl Fn(Vec2) -> Vec4) -> Arc<MipMap> {
    let mut texels = Vec::new();
    for y in 0..height {
        for x in 0..width {
            texels.push(f(Vec2::new(
                (x as f32 + 0.5) / width as f32,
                (y as f32 + 0.5) / height as f32,
            )));
        }
    }
    Arc::new(MipMap::from_linear_rgba(width, height, texels).unwrap())
}

#[test]
fn cube_map_picks_the_face_of_the_largest_component() {
    let faces = std::array::from_fn(|i| constant_mipmap(4, 4, Vec4::splat(i as f32)));
    let cube = CubeEnvironmentMap::new(faces).unwrap();
    for (direction, face) in [
        (Vec3::X, CubeFace::PositiveX),
        (Vec3::NEG_X, CubeFace::NegativeX),
        (Vec3::Y, CubeFace::PositiveY),
        (Vec3::NEG_Y, CubeFace::NegativeY),
        (Vec3::Z, CubeFace::PositiveZ),
        (Vec3::NEG_Z, CubeFace::NegativeZ),
        (Vec3::new(1.0, 0.5, -0.9), CubeFace::PositiveX),
        (Vec3::new(0.1, -0.2, -0.3), CubeFace::NegativeZ),
    ] {
        assert_eq!(
            cube.lookup(direction, 0.0).x,
            face.index() as f32,
            "{direction}"
        );
        assert_eq!(cube.lookup(5.0 * direction, 0.3).x, face.index() as f32);
    }
    // Zero and NaN directions: the documented mean.
    assert_eq!(cube.lookup(Vec3::ZERO, 0.0).x, 2.5);
    assert_eq!(cube.lookup(Vec3::NAN, 0.0).x, 2.5);
}

#[test]
fn cube_face_coordinates_follow_watts_convention() {
    // Each face image stores its own (s, t) in red and green; a linear ramp
    // is reproduced exactly by bilinear filtering between texel centres.
    let faces =
        std::array::from_fn(|_| mipmap_from_fn(16, 16, |st| Vec4::new(st.x, st.y, 0.0, 1.0)));
    let cube = CubeEnvironmentMap::new(faces).unwrap();
    // Watt §8.6.1: through the face normal to −Y (the unit cube, |y| = ½),
    // u = x + 0.5 and v = −z + 0.5.
    for (x, z) in [(0.1, 0.2), (-0.3, 0.35), (0.0, -0.4)] {
        let value = cube.lookup(Vec3::new(x, -0.5, z), 0.0);
        assert!(
            (value.x - (x + 0.5)).abs() < 1e-5 && (value.y - (-z + 0.5)).abs() < 1e-5,
            "{value}"
        );
    }
    // The face convention round-trips for every face.
    for face in CubeFace::ALL {
        for st in [Vec2::new(0.2, 0.7), Vec2::new(0.9, 0.1)] {
            let direction = face.direction_of_st(st);
            assert_eq!(CubeFace::of_direction(direction), face);
            assert!((face.face_st(direction).unwrap() - st).length() < 1e-6);
        }
    }
}

#[test]
fn mismatched_cube_faces_are_rejected() {
    let mut faces: [Arc<MipMap>; 6] = std::array::from_fn(|_| constant_mipmap(4, 4, Vec4::ONE));
    faces[3] = constant_mipmap(8, 8, Vec4::ONE);
    assert!(CubeEnvironmentMap::new(faces).is_err());
}

#[test]
fn lat_long_coordinates_are_watts() {
    let blinn = LatLongEnvironmentMap::new(
        constant_mipmap(8, 4, Vec4::ONE),
        LatLongProjection::BlinnNewell,
    );
    let equirect = LatLongEnvironmentMap::new(
        constant_mipmap(8, 4, Vec4::ONE),
        LatLongProjection::Equirectangular,
    );
    // u = ½(1 + atan2(R_y, R_x)/π).
    assert!((equirect.uv_of_direction(Vec3::X) - Vec2::new(0.5, 0.5)).length() < 1e-6);
    assert!((equirect.uv_of_direction(Vec3::Y) - Vec2::new(0.75, 0.5)).length() < 1e-6);
    assert!((equirect.uv_of_direction(Vec3::NEG_Y) - Vec2::new(0.25, 0.5)).length() < 1e-6);
    // v: Watt's (R_z + 1)/2 flipped to image rows, or the polar angle / π.
    let direction = Vec3::new((1.0 - 0.25f32).sqrt(), 0.0, 0.5);
    assert!((blinn.uv_of_direction(direction).y - 0.25).abs() < 1e-6);
    assert!((equirect.uv_of_direction(direction).y - (0.5f32).acos() / PI).abs() < 1e-6);
    // Poles: top and bottom rows; u is ½ by convention.
    assert!((blinn.uv_of_direction(Vec3::Z) - Vec2::new(0.5, 0.0)).length() < 1e-6);
    assert!((equirect.uv_of_direction(Vec3::NEG_Z) - Vec2::new(0.5, 1.0)).length() < 1e-6);
    // Round trip.
    for map in [&blinn, &equirect] {
        for k in 0..100 {
            let z = 1.0 - 2.0 * (k as f32 + 0.5) / 100.0;
            let phi = k as f32 * 2.399_963;
            let d = Vec3::new(
                (1.0 - z * z).sqrt() * phi.cos(),
                (1.0 - z * z).sqrt() * phi.sin(),
                z,
            );
            assert!((map.direction_of_uv(map.uv_of_direction(d)) - d).length() < 1e-4);
        }
    }
}

#[test]
fn lat_long_pole_averages_the_row_and_the_equator_stays_sharp() {
    // Vertical stripes: a function of u only, alternating every texel.
    let stripes = mipmap_from_fn(64, 32, |uv| Vec4::splat(((uv.x * 64.0) as u32 % 2) as f32));
    let map = LatLongEnvironmentMap::new(stripes, LatLongProjection::Equirectangular);
    // At the pole the u footprint spans the whole row: the stripes' mean.
    let pole = map.lookup(Vec3::Z, 0.001);
    assert!((pole.x - 0.5).abs() < 1e-5, "{pole}");
    // Close to the pole a small cone still covers many stripes, because a
    // latitude circle there is short (footprint / sin θ).
    let near_pole = map.lookup(Vec3::new(0.02, 0.0, 1.0), 0.01);
    assert!((near_pole.x - 0.5).abs() < 0.05, "{near_pole}");
    // On the equator the same cone sees a single stripe.
    let u_centre_of_stripe = (20.0 + 0.5) / 64.0;
    let azimuth = (2.0 * u_centre_of_stripe - 1.0) * PI;
    let equator = map.lookup(Vec3::new(azimuth.cos(), azimuth.sin(), 0.0), 0.01);
    assert!((equator.x - 0.0).abs() < 1e-4, "{equator}");
}

#[test]
fn sphere_map_matches_a_mirror_ball() {
    let map = SphereEnvironmentMap::new(constant_mipmap(8, 8, Vec4::ONE));
    // A mirror ball seen from +z: at the ball point with normal n (n_z > 0),
    // the view (0, 0, 1) reflects into R = 2 n_z n − z, and the ball's
    // orthographic image puts that point at (½ + n_x/2, ½ − n_y/2).
    for k in 0..200 {
        let a = k as f32 * 0.37;
        let radius = (k as f32 + 0.5) / 200.0 * 0.99;
        let n = Vec3::new(
            radius * a.cos(),
            radius * a.sin(),
            (1.0 - radius * radius).sqrt(),
        );
        let reflected = 2.0 * n.z * n - Vec3::Z;
        let (uv, _) = map.uv_of_direction(reflected);
        let expected = Vec2::new(0.5 + 0.5 * n.x, 0.5 - 0.5 * n.y);
        assert!((uv - expected).length() < 1e-4, "{n}: {uv} vs {expected}");
    }
    // R = +x: n at 45°, u = ½ + sin45°/2.
    assert!(
        (map.uv_of_direction(Vec3::X).0 - Vec2::new(0.5 + 0.5 * FRAC_1_SQRT_2, 0.5)).length()
            < 1e-6
    );
    // The singular direction −z: the documented rim point.
    assert_eq!(map.uv_of_direction(Vec3::NEG_Z).0, Vec2::new(1.0, 0.5));
    assert!(map.lookup(Vec3::NEG_Z, 0.1).is_finite());
}

#[test]
fn orientation_rotates_the_lookup() {
    // A map that is bright only towards +z of its own frame, turned so that
    // its +z is the world's +y (a y-up scene).
    let bright_up = mipmap_from_fn(32, 16, |uv| {
        Vec4::splat(if uv.y < 0.25 { 1.0 } else { 0.0 })
    });
    let mut map = LatLongEnvironmentMap::new(bright_up, LatLongProjection::Equirectangular);
    map.map_from_world = Mat3::from_cols(Vec3::X, Vec3::NEG_Z, Vec3::Y).transpose();
    assert!((map.map_from_world * Vec3::Y - Vec3::Z).length() < 1e-6);
    assert_eq!(map.lookup(Vec3::Y, 0.0).x, 1.0);
    assert_eq!(map.lookup(Vec3::Z, 0.0).x, 0.0);
}

#[test]
fn cone_width_blurs_and_never_gives_nan() {
    let checks = mipmap_from_fn(64, 32, |uv| {
        Vec4::splat((((uv.x * 16.0) as u32 + (uv.y * 8.0) as u32) % 2) as f32)
    });
    let map = LatLongEnvironmentMap::new(checks, LatLongProjection::BlinnNewell);
    // The centre of check (5, 2), which is white; its centre lies on a
    // texel boundary between two texels of the same check.
    let direction = map.direction_of_uv(Vec2::new(5.5 / 16.0, 2.5 / 8.0));
    let sharp = map.lookup(direction, 0.0).x;
    assert!((sharp - 1.0).abs() < 1e-4, "{sharp}");
    let blurred = map.lookup(direction, 3.0).x;
    assert!((blurred - 0.5).abs() < 0.1, "{blurred}");
    for cone in [f32::NAN, f32::INFINITY, -1.0, 0.0, 1e30] {
        for d in [
            Vec3::ZERO,
            Vec3::NAN,
            Vec3::Z,
            Vec3::NEG_Z,
            Vec3::splat(f32::INFINITY),
            Vec3::splat(1e-40),
        ] {
            assert!(map.lookup(d, cone).is_finite());
        }
    }
}

#[test]
fn constant_environment_prefilters_to_the_constant() {
    let colour = Vec4::new(0.3, 0.6, 1.2, 1.0);
    for projection in [
        LatLongProjection::BlinnNewell,
        LatLongProjection::Equirectangular,
    ] {
        let source = LatLongEnvironmentMap::new(constant_mipmap(64, 32, colour), projection);
        let prefiltered = prefilter_miller_hoffman(
            &source,
            &PrefilterSettings {
                output_width: 16,
                output_height: 8,
                specular_exponent: 20.0,
                max_source_width: 32,
            },
        )
        .unwrap();
        for map in [&prefiltered.diffuse, &prefiltered.specular] {
            for texel in &map.mipmap().level(0).texels {
                assert!(
                    (*texel - colour).abs().max_element() < 1e-5,
                    "{projection:?}: {texel}"
                );
            }
        }
    }
}

#[test]
fn diffuse_prefilter_of_a_bright_sky_is_the_cosine_weighted_fraction() {
    // Radiance 1 above the horizon (z > 0), 0 below. The clamped-cosine
    // average seen by a normal N is the sky's share of the irradiance,
    // (1/π) ∫_sky max(N·L, 0) dω = (1 + N_z)/2 (the sky view factor of a
    // plane tilted by acos N_z): 1 facing up, 0 facing down, ½ horizontal.
    let sky = mipmap_from_fn(128, 64, |uv| {
        Vec4::splat(if uv.y < 0.5 { 1.0 } else { 0.0 })
    });
    let source = LatLongEnvironmentMap::new(sky, LatLongProjection::Equirectangular);
    let prefiltered = prefilter_miller_hoffman(
        &source,
        &PrefilterSettings {
            output_width: 16,
            output_height: 8,
            specular_exponent: 32.0,
            max_source_width: 128,
        },
    )
    .unwrap();
    for normal in [
        Vec3::Z,
        Vec3::NEG_Z,
        Vec3::X,
        Vec3::new(0.0, 0.6, 0.8),
        Vec3::new(0.6, 0.0, -0.8),
    ] {
        let expected = (1.0 + normal.z) / 2.0;
        let value = prefiltered.diffuse.lookup(normal, 0.0).x;
        assert!(
            (value - expected).abs() < 0.03,
            "{normal}: {value} vs {expected}"
        );
    }
    // The specular lobe is narrower: well inside the sky it is 1, well
    // below it is 0.
    assert!((prefiltered.specular.lookup(Vec3::new(0.0, 0.6, 0.8), 0.0).x - 1.0).abs() < 0.02);
    assert!(
        prefiltered
            .specular
            .lookup(Vec3::new(0.6, 0.0, -0.8), 0.0)
            .x
            < 0.02
    );
}

#[test]
fn reflected_view_direction_is_watts_equation_8_2() {
    // N = +z, V = (1, 0, 1)/√2 ⇒ R = (−1, 0, 1)/√2; unnormalised input too.
    let r = reflected_view_direction(2.0 * Vec3::Z, Vec3::new(3.0, 0.0, 3.0));
    assert!((r - Vec3::new(-FRAC_1_SQRT_2, 0.0, FRAC_1_SQRT_2)).length() < 1e-6);
    assert_eq!(reflected_view_direction(Vec3::ZERO, Vec3::X), -Vec3::X);
    assert_eq!(reflected_view_direction(Vec3::NAN, Vec3::X), Vec3::ZERO);
}
