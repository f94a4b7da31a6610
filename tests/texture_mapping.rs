//! Two-part mapping (Watt §8.1.2): S-mapping round trips, hand-computed O
//! mappings (regular and singular), all 16 combinations, uv derivatives.

use glam::{Vec2, Vec3};
use std::f32::consts::{FRAC_1_SQRT_2, PI, SQRT_2, TAU};
use texl::texture::{
    CubeSurface, CylinderSurface, Frame, IntermediateSurface, MappedUv, MappingDifferentials,
    MappingInput, OMapping, PlaneSurface, SphereSurface, two_part_map,
    two_part_map_with_derivatives,
};

const ALL_MAPPINGS: [OMapping; 4] = [
    OMapping::ReflectedRay,
    OMapping::SurfaceNormal,
    OMapping::Centroid,
    OMapping::IntermediateNormal,
];

fn plane_at_height(height: f32, scale: f32) -> IntermediateSurface {
    IntermediateSurface::Plane(PlaneSurface {
        frame: Frame::at(Vec3::new(0.0, 0.0, height)),
        scale_u: scale,
        scale_v: scale,
    })
}

/// Radius 2 about z, c = r so that u = θ, d = 1 so that v = h.
fn unit_scaled_cylinder() -> IntermediateSurface {
    IntermediateSurface::Cylinder(CylinderSurface {
        frame: Frame::default(),
        radius: 2.0,
        c: 2.0,
        d: 1.0,
        theta0: 0.0,
        h0: 0.0,
    })
}

fn sphere(radius: f32) -> IntermediateSurface {
    IntermediateSurface::Sphere(SphereSurface {
        frame: Frame::default(),
        radius,
    })
}

fn cube(half_size: f32) -> IntermediateSurface {
    IntermediateSurface::Cube(CubeSurface {
        frame: Frame::default(),
        half_size,
    })
}

fn input(position: Vec3, normal: Vec3, view_direction: Vec3, centroid: Vec3) -> MappingInput {
    MappingInput {
        position,
        normal,
        view_direction,
        centroid,
    }
}

fn assert_mapped(result: MappedUv, uv: Vec2, point: Vec3, valid: bool) {
    assert!(
        (result.uv - uv).length() < 1e-4,
        "uv {:?}, expected {uv:?}",
        result.uv
    );
    assert!(
        (result.point - point).length() < 1e-4,
        "point {:?}, expected {point:?}",
        result.point
    );
    assert_eq!(result.valid, valid, "valid flag of {result:?}");
}

/// Distance of a point from the surface itself (0 when it lies on it).
fn distance_from_surface(surface: &IntermediateSurface, point: Vec3) -> f32 {
    let local = surface.frame().point_to_local(point);
    match surface {
        IntermediateSurface::Plane(_) => local.z.abs(),
        IntermediateSurface::Cylinder(c) => (local.truncate().length() - c.radius).abs(),
        IntermediateSurface::Sphere(s) => (local.length() - s.radius).abs(),
        IntermediateSurface::Cube(c) => (local.abs().max_element() - c.half_size).abs(),
    }
}

fn tilted_surfaces() -> Vec<IntermediateSurface> {
    let frame = Frame::new(
        Vec3::new(0.3, -0.2, 0.1),
        Vec3::new(0.2, 1.0, 0.4),
        Vec3::new(1.0, 0.0, 0.3),
    );
    vec![
        IntermediateSurface::Plane(PlaneSurface {
            frame: Frame {
                origin: frame.origin + 3.0 * frame.axis_w,
                ..frame
            },
            scale_u: 1.5,
            scale_v: 0.75,
        }),
        IntermediateSurface::Cylinder(CylinderSurface {
            frame,
            radius: 3.0,
            c: 1.7,
            d: -2.0,
            theta0: 0.4,
            h0: -1.0,
        }),
        IntermediateSurface::Cube(CubeSurface {
            frame,
            half_size: 3.0,
        }),
        IntermediateSurface::Sphere(SphereSurface { frame, radius: 3.0 }),
    ]
}

#[test]
fn s_mapping_round_trips_uv_to_point_to_uv() {
    for surface in tilted_surfaces() {
        let u_range = match surface {
            IntermediateSurface::Cylinder(c) => TAU * c.radius / c.c,
            _ => 1.0,
        };
        for i in 0..23 {
            for j in 0..17 {
                // Stay off the cube atlas's internal face boundaries, where
                // the uv of a point on a cube edge is legitimately ambiguous.
                let uv = Vec2::new((i as f32 + 0.37) / 23.0 * u_range, (j as f32 + 0.41) / 17.0);
                if let IntermediateSurface::Cube(_) = surface {
                    let fx = (uv.x * 3.0).fract();
                    let fy = (uv.y * 2.0).fract();
                    if !(0.02..=0.98).contains(&fx) || !(0.02..=0.98).contains(&fy) {
                        continue;
                    }
                }
                let point = surface.point_at(uv);
                assert!(distance_from_surface(&surface, point) < 1e-4);
                let back = surface.uv_at(point);
                assert!(
                    (back - uv).length() < 2e-4,
                    "{surface:?}: {uv:?} → {point:?} → {back:?}"
                );
            }
        }
    }
}

#[test]
fn s_mapping_round_trips_point_to_uv_to_point() {
    for surface in tilted_surfaces() {
        let frame = *surface.frame();
        for k in 0..200 {
            // Deterministic scattered directions (a Fibonacci sphere).
            let z = 1.0 - 2.0 * (k as f32 + 0.5) / 200.0;
            let phi = k as f32 * 2.399_963;
            let direction = Vec3::new(
                (1.0 - z * z).sqrt() * phi.cos(),
                (1.0 - z * z).sqrt() * phi.sin(),
                z,
            );
            let on_surface = match surface {
                IntermediateSurface::Plane(_) => {
                    frame.point_to_world(Vec3::new(4.0 * direction.x, 4.0 * direction.y, 0.0))
                }
                IntermediateSurface::Cylinder(c) => {
                    let radial = direction.truncate().normalize() * c.radius;
                    frame.point_to_world(radial.extend(5.0 * direction.z))
                }
                IntermediateSurface::Sphere(s) => frame.point_to_world(s.radius * direction),
                IntermediateSurface::Cube(c) => {
                    frame.point_to_world(c.half_size * direction / direction.abs().max_element())
                }
            };
            let back = surface.point_at(surface.uv_at(on_surface));
            assert!(
                (back - on_surface).length() < 1e-3,
                "{surface:?}: {on_surface:?} → {back:?}"
            );
        }
    }
}

#[test]
fn plane_s_mapping_uses_position_axes_and_scale() {
    let surface = IntermediateSurface::Plane(PlaneSurface {
        frame: Frame::new(Vec3::new(1.0, 2.0, 0.0), Vec3::Z, Vec3::Y),
        scale_u: 2.0,
        scale_v: 4.0,
    });
    // u runs along +y (the reference axis), v along z × y = −x.
    assert!((surface.uv_at(Vec3::new(1.0, 4.0, 0.0)) - Vec2::new(1.0, 0.0)).length() < 1e-6);
    assert!((surface.uv_at(Vec3::new(-3.0, 2.0, 0.0)) - Vec2::new(0.0, 1.0)).length() < 1e-6);
}

#[test]
fn cylinder_s_mapping_is_watts_formula() {
    // u = (r/c)(θ − θ₀), v = (h − h₀)/d with r = 2, c = 0.5, d = 3.
    let surface = IntermediateSurface::Cylinder(CylinderSurface {
        frame: Frame::default(),
        radius: 2.0,
        c: 0.5,
        d: 3.0,
        theta0: 0.25,
        h0: 1.0,
    });
    let theta = 1.25f32;
    let point = Vec3::new(2.0 * theta.cos(), 2.0 * theta.sin(), 7.0);
    let expected = Vec2::new(2.0 / 0.5 * (theta - 0.25), (7.0 - 1.0) / 3.0);
    assert!((surface.uv_at(point) - expected).length() < 1e-5);
    // θ just below θ₀ wraps to the far end of the range, not negative.
    let before = 0.2f32;
    let point = Vec3::new(2.0 * before.cos(), 2.0 * before.sin(), 1.0);
    let expected_u = 4.0 * (TAU - 0.05);
    assert!((surface.uv_at(point).x - expected_u).abs() < 1e-4);
}

#[test]
fn cube_minus_y_face_is_watts_example() {
    // Watt §8.6.1: u = x + 0.5, v = −z + 0.5 on the unit cube; that face is
    // −Y, atlas column 0, row 1.
    let surface = cube(0.5);
    let point = Vec3::new(0.1, -0.5, 0.2);
    let (x, z) = (0.1f32, 0.2f32);
    let face_uv = Vec2::new(x + 0.5, -z + 0.5);
    let expected = Vec2::new(face_uv.x / 3.0, (1.0 + face_uv.y) / 2.0);
    assert!((surface.uv_at(point) - expected).length() < 1e-6);
}

#[test]
fn plane_o_mappings_hand_computed() {
    // (4) Slide projector: straight down onto z = 0.
    let plane = plane_at_height(0.0, 1.0);
    let at = input(Vec3::new(1.5, 2.5, 7.0), Vec3::Z, Vec3::Z, Vec3::ZERO);
    assert_mapped(
        two_part_map(&plane, OMapping::IntermediateNormal, &at),
        Vec2::new(1.5, 2.5),
        Vec3::new(1.5, 2.5, 0.0),
        true,
    );
    // (2) Normal (1, 0, −1) from (0, 0, 2) meets z = 0 at (2, 0, 0).
    let at = input(
        Vec3::new(0.0, 0.0, 2.0),
        Vec3::new(1.0, 0.0, -1.0),
        Vec3::Z,
        Vec3::ZERO,
    );
    assert_mapped(
        two_part_map(&plane, OMapping::SurfaceNormal, &at),
        Vec2::new(2.0, 0.0),
        Vec3::new(2.0, 0.0, 0.0),
        true,
    );
    // A normal pointing away from the plane: the line behind is used.
    let at = input(
        Vec3::new(0.0, 0.0, 2.0),
        Vec3::new(1.0, 0.0, 1.0),
        Vec3::Z,
        Vec3::ZERO,
    );
    assert_mapped(
        two_part_map(&plane, OMapping::SurfaceNormal, &at),
        Vec2::new(-2.0, 0.0),
        Vec3::new(-2.0, 0.0, 0.0),
        true,
    );
    // (3) Centroid at the origin, point (1, 1, 1), plane z = 3: (3, 3, 3).
    let high_plane = plane_at_height(3.0, 1.0);
    let at = input(Vec3::ONE, Vec3::Z, Vec3::Z, Vec3::ZERO);
    assert_mapped(
        two_part_map(&high_plane, OMapping::Centroid, &at),
        Vec2::new(3.0, 3.0),
        Vec3::new(3.0, 3.0, 3.0),
        true,
    );
}

#[test]
fn plane_reflected_ray_hand_computed_and_singular() {
    // N = +z, V = (1, 0, 1)/√2 ⇒ R = (−1, 0, 1)/√2; from (0, 0, 2) it meets
    // z = 4 at (−2, 0, 4).
    let view = Vec3::new(1.0, 0.0, 1.0) * FRAC_1_SQRT_2;
    let at = input(Vec3::new(0.0, 0.0, 2.0), Vec3::Z, view, Vec3::ZERO);
    assert_mapped(
        two_part_map(&plane_at_height(4.0, 1.0), OMapping::ReflectedRay, &at),
        Vec2::new(-2.0, 0.0),
        Vec3::new(-2.0, 0.0, 4.0),
        true,
    );
    // The plane z = 0 is behind the reflected ray: invalid, and the
    // documented value is the slide-projector point below the object point.
    assert_mapped(
        two_part_map(&plane_at_height(0.0, 1.0), OMapping::ReflectedRay, &at),
        Vec2::ZERO,
        Vec3::ZERO,
        false,
    );
    // V ⟂ N ⇒ R = −V lies in a plane parallel to z = 4: the parallel case.
    let at = input(Vec3::new(0.5, 0.25, 2.0), Vec3::Z, Vec3::X, Vec3::ZERO);
    assert_mapped(
        two_part_map(&plane_at_height(4.0, 1.0), OMapping::ReflectedRay, &at),
        Vec2::new(0.5, 0.25),
        Vec3::new(0.5, 0.25, 4.0),
        false,
    );
}

#[test]
fn cylinder_o_mappings_hand_computed() {
    let cylinder = unit_scaled_cylinder();
    // (3) Centroid at the origin through (1, 1, 1): |(1 + t)(1, 1)| = 2 at
    // the point (√2, √2, √2): θ = π/4, h = √2.
    let at = input(Vec3::ONE, Vec3::Z, Vec3::Z, Vec3::ZERO);
    assert_mapped(
        two_part_map(&cylinder, OMapping::Centroid, &at),
        Vec2::new(PI / 4.0, SQRT_2),
        Vec3::splat(SQRT_2),
        true,
    );
    // (4) Watt's shrink-wrap formula (θ, h) = (tan⁻¹(y/x), z).
    let object_point = Vec3::new(0.3, 0.4, 1.7);
    let at = input(object_point, Vec3::Z, Vec3::Z, Vec3::ZERO);
    let theta = (0.4f32).atan2(0.3);
    assert_mapped(
        two_part_map(&cylinder, OMapping::IntermediateNormal, &at),
        Vec2::new(theta, 1.7),
        Vec3::new(2.0 * theta.cos(), 2.0 * theta.sin(), 1.7),
        true,
    );
    // (2) Normal +y from (1, 0, 3): (1, √3, 3), θ = π/3.
    let at = input(Vec3::new(1.0, 0.0, 3.0), Vec3::Y, Vec3::Z, Vec3::ZERO);
    assert_mapped(
        two_part_map(&cylinder, OMapping::SurfaceNormal, &at),
        Vec2::new(PI / 3.0, 3.0),
        Vec3::new(1.0, 3f32.sqrt(), 3.0),
        true,
    );
    // (1) N = +x, V = (1, 1, 0)/√2 ⇒ R = (1, −1, 0)/√2 from the axis:
    // (√2, −√2, 0), θ = −π/4 wrapped to 7π/4.
    let at = input(Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::ZERO);
    assert_mapped(
        two_part_map(&cylinder, OMapping::ReflectedRay, &at),
        Vec2::new(7.0 * PI / 4.0, 0.0),
        Vec3::new(SQRT_2, -SQRT_2, 0.0),
        true,
    );
}

#[test]
fn cylinder_singular_cases() {
    let cylinder = unit_scaled_cylinder();
    // A reflected ray along the axis never meets the curved side.
    let at = input(Vec3::new(1.0, 0.0, 3.0), Vec3::Z, Vec3::Z, Vec3::ZERO);
    assert_mapped(
        two_part_map(&cylinder, OMapping::ReflectedRay, &at),
        Vec2::new(0.0, 3.0),
        Vec3::new(2.0, 0.0, 3.0),
        false,
    );
    // A point on the axis: mapping 4 takes θ = θ₀ (so u = 0).
    let offset_start = IntermediateSurface::Cylinder(CylinderSurface {
        theta0: 0.5,
        ..match cylinder {
            IntermediateSurface::Cylinder(c) => c,
            _ => unreachable!(),
        }
    });
    let at = input(Vec3::new(0.0, 0.0, 5.0), Vec3::Z, Vec3::Z, Vec3::ZERO);
    assert_mapped(
        two_part_map(&offset_start, OMapping::IntermediateNormal, &at),
        Vec2::new(0.0, 5.0),
        Vec3::new(2.0 * 0.5f32.cos(), 2.0 * 0.5f32.sin(), 5.0),
        false,
    );
    // A ray from outside pointing away misses: documented fallback.
    let at = input(Vec3::new(5.0, 0.0, 0.0), Vec3::X, Vec3::X, Vec3::ZERO);
    assert_mapped(
        two_part_map(&cylinder, OMapping::ReflectedRay, &at),
        Vec2::ZERO,
        Vec3::new(2.0, 0.0, 0.0),
        false,
    );
    // The centroid itself (zero-length line).
    let at = input(
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::Z,
        Vec3::Z,
        Vec3::new(1.0, 0.0, 0.0),
    );
    assert_mapped(
        two_part_map(&cylinder, OMapping::Centroid, &at),
        Vec2::ZERO,
        Vec3::new(2.0, 0.0, 0.0),
        false,
    );
}

#[test]
fn sphere_o_mappings_hand_computed_and_singular() {
    let sphere = sphere(2.0);
    // (3) Through the north pole: the pole is regular, u = 0 by convention.
    let at = input(Vec3::new(0.0, 0.0, 1.0), Vec3::X, Vec3::Z, Vec3::ZERO);
    assert_mapped(
        two_part_map(&sphere, OMapping::Centroid, &at),
        Vec2::new(0.0, 0.0),
        Vec3::new(0.0, 0.0, 2.0),
        true,
    );
    // The south pole, v = 1.
    let at = input(Vec3::new(0.0, 0.0, -1.0), Vec3::X, Vec3::Z, Vec3::ZERO);
    assert_mapped(
        two_part_map(&sphere, OMapping::Centroid, &at),
        Vec2::new(0.0, 1.0),
        Vec3::new(0.0, 0.0, -2.0),
        true,
    );
    // (2) Normal +y from (1, 0, 0): (1, √3, 0), longitude π/3, equator.
    let at = input(Vec3::X, Vec3::Y, Vec3::Z, Vec3::ZERO);
    assert_mapped(
        two_part_map(&sphere, OMapping::SurfaceNormal, &at),
        Vec2::new(1.0 / 6.0, 0.5),
        Vec3::new(1.0, 3f32.sqrt(), 0.0),
        true,
    );
    // (1) Mirror reflection straight back up from the centre.
    let at = input(Vec3::ZERO, Vec3::Z, Vec3::Z, Vec3::ZERO);
    assert_mapped(
        two_part_map(&sphere, OMapping::ReflectedRay, &at),
        Vec2::ZERO,
        Vec3::new(0.0, 0.0, 2.0),
        true,
    );
    // (4) at the centre: the documented equator point at θ = 0.
    assert_mapped(
        two_part_map(&sphere, OMapping::IntermediateNormal, &at),
        Vec2::new(0.0, 0.5),
        Vec3::new(2.0, 0.0, 0.0),
        false,
    );
    // A ray above the sphere misses it: fallback to the radial point.
    let at = input(Vec3::new(0.0, 0.0, 5.0), Vec3::X, Vec3::X, Vec3::ZERO);
    assert_mapped(
        two_part_map(&sphere, OMapping::ReflectedRay, &at),
        Vec2::ZERO,
        Vec3::new(0.0, 0.0, 2.0),
        false,
    );
}

#[test]
fn cube_o_mappings_hand_computed_and_singular() {
    let cube = cube(1.0);
    // (3) From the centre through (0.5, 0.25, 0): (1, 0.5, 0) on +X, where
    // s = (−z + 1)/2 = 0.5, t = (−y + 1)/2 = 0.25; atlas column 0, row 0.
    let at = input(Vec3::new(0.5, 0.25, 0.0), Vec3::Z, Vec3::Z, Vec3::ZERO);
    assert_mapped(
        two_part_map(&cube, OMapping::Centroid, &at),
        Vec2::new(0.5 / 3.0, 0.125),
        Vec3::new(1.0, 0.5, 0.0),
        true,
    );
    // (4) From outside above +Y: projected to (0.3, 1, −0.4), where
    // s = (x + 1)/2 = 0.65, t = (z + 1)/2 = 0.3; atlas column 2, row 0.
    let at = input(Vec3::new(0.3, 2.0, -0.4), Vec3::Z, Vec3::Z, Vec3::ZERO);
    assert_mapped(
        two_part_map(&cube, OMapping::IntermediateNormal, &at),
        Vec2::new(2.65 / 3.0, 0.15),
        Vec3::new(0.3, 1.0, -0.4),
        true,
    );
    // Beyond the face's edge: clamped to the edge, invalid.
    let at = input(Vec3::new(3.0, 2.5, 0.0), Vec3::Z, Vec3::Z, Vec3::ZERO);
    let result = two_part_map(&cube, OMapping::IntermediateNormal, &at);
    assert!((result.point - Vec3::new(1.0, 1.0, 0.0)).length() < 1e-6);
    assert!(!result.valid);
    // The centre: the +X face centre, invalid.
    let at = input(Vec3::ZERO, Vec3::Z, Vec3::Z, Vec3::ZERO);
    assert_mapped(
        two_part_map(&cube, OMapping::IntermediateNormal, &at),
        Vec2::new(0.5 / 3.0, 0.25),
        Vec3::X,
        false,
    );
}

#[test]
fn all_sixteen_combinations_land_on_the_surface_for_an_enclosed_object() {
    // An object point inside every surface of `tilted_surfaces` (the plane
    // is 3 units along its normal), with a generic normal and view.
    let surfaces = tilted_surfaces();
    let frame = *surfaces[1].frame();
    for k in 0..50 {
        let a = k as f32 * 0.7;
        let position = frame.origin + 0.5 * Vec3::new(a.cos(), a.sin(), (2.0 * a).sin());
        let normal = Vec3::new(a.cos(), a.sin(), 0.3).normalize();
        let view = (frame.axis_w + 0.3 * Vec3::new(a.sin(), 0.2, a.cos())).normalize();
        let at = input(
            position,
            normal,
            view,
            frame.origin + Vec3::new(0.05, -0.03, 0.02),
        );
        for surface in &surfaces {
            for mapping in ALL_MAPPINGS {
                let result = two_part_map(surface, mapping, &at);
                assert!(result.uv.is_finite() && result.point.is_finite());
                assert!(
                    distance_from_surface(surface, result.point) < 1e-3,
                    "{mapping:?} onto {surface:?}: {result:?}"
                );
                // Closed surfaces enclosing the point always give a valid hit
                // (the plane may be behind the reflected ray).
                if !matches!(surface, IntermediateSurface::Plane(_)) {
                    assert!(result.valid, "{mapping:?} onto {surface:?}: {result:?}");
                }
                let back = surface.uv_at(result.point);
                assert!((back - result.uv).length() < 1e-5);
            }
        }
    }
}

#[test]
fn nasty_input_never_gives_nan() {
    let nasty = [
        Vec3::ZERO,
        Vec3::splat(f32::NAN),
        Vec3::new(f32::INFINITY, 0.0, 0.0),
        Vec3::new(f32::NEG_INFINITY, 1.0, f32::NAN),
        Vec3::splat(f32::MAX),
        Vec3::splat(1e-30),
        Vec3::Z,
    ];
    let mut surfaces = tilted_surfaces();
    // Degenerate parameters too: zero scales and radii.
    surfaces.push(IntermediateSurface::Plane(PlaneSurface {
        frame: Frame::default(),
        scale_u: 0.0,
        scale_v: 0.0,
    }));
    surfaces.push(IntermediateSurface::Cylinder(CylinderSurface {
        frame: Frame::default(),
        radius: 0.0,
        c: 0.0,
        d: 0.0,
        theta0: f32::NAN,
        h0: 0.0,
    }));
    surfaces.push(sphere(0.0));
    surfaces.push(cube(0.0));
    for surface in &surfaces {
        for mapping in ALL_MAPPINGS {
            for &position in &nasty {
                for &normal in &nasty {
                    for &view in &[Vec3::ZERO, Vec3::splat(f32::NAN), Vec3::X] {
                        let at = input(position, normal, view, Vec3::ZERO);
                        let result = two_part_map(surface, mapping, &at);
                        assert!(
                            result.uv.is_finite(),
                            "{mapping:?} {surface:?} {at:?}: {result:?}"
                        );
                        let derivatives = two_part_map_with_derivatives(
                            surface,
                            mapping,
                            &at,
                            &MappingDifferentials {
                                dposition_dx: normal,
                                dposition_dy: position,
                                ..Default::default()
                            },
                        );
                        assert!(derivatives.duv_dx.is_finite() && derivatives.duv_dy.is_finite());
                    }
                }
            }
        }
    }
}

#[test]
fn plane_derivatives_follow_the_scale() {
    let plane = plane_at_height(0.0, 2.0);
    let at = input(Vec3::new(0.3, 0.7, 1.0), Vec3::Z, Vec3::Z, Vec3::ZERO);
    let derivatives = two_part_map_with_derivatives(
        &plane,
        OMapping::IntermediateNormal,
        &at,
        &MappingDifferentials {
            dposition_dx: Vec3::new(0.01, 0.0, 0.0),
            dposition_dy: Vec3::new(0.0, -0.04, 0.5),
            ..Default::default()
        },
    );
    assert!((derivatives.duv_dx - Vec2::new(0.005, 0.0)).length() < 1e-6);
    assert!((derivatives.duv_dy - Vec2::new(0.0, -0.02)).length() < 1e-6);
}

#[test]
fn cylinder_derivative_matches_analytic_and_survives_the_seam() {
    let cylinder = unit_scaled_cylinder();
    // Point at radius ρ = 1 just below θ = 0 (u ≈ 2π); a tangential step δ
    // changes θ by δ/ρ, and with u = θ the u derivative is δ/ρ — also when
    // the step crosses the seam to u ≈ 0.
    let theta = -0.001f32;
    let position = Vec3::new(theta.cos(), theta.sin(), 0.0);
    let step = 0.002f32;
    let tangent = Vec3::new(-theta.sin(), theta.cos(), 0.0);
    let derivatives = two_part_map_with_derivatives(
        &cylinder,
        OMapping::IntermediateNormal,
        &input(position, Vec3::Z, Vec3::Z, Vec3::ZERO),
        &MappingDifferentials {
            dposition_dx: step * tangent,
            dposition_dy: Vec3::new(0.0, 0.0, 0.25),
            ..Default::default()
        },
    );
    assert!(derivatives.mapped.uv.x > 6.0);
    assert!(
        (derivatives.duv_dx.x - step).abs() < 1e-4,
        "{derivatives:?}"
    );
    assert!((derivatives.duv_dy - Vec2::new(0.0, 0.25)).length() < 1e-5);
}

#[test]
fn sphere_and_cube_derivatives_do_not_jump_across_seams() {
    let sphere = sphere(1.0);
    let theta = -0.002f32;
    let position = 0.5 * Vec3::new(theta.cos(), theta.sin(), 0.0);
    let derivatives = two_part_map_with_derivatives(
        &sphere,
        OMapping::Centroid,
        &input(position, Vec3::Z, Vec3::Z, Vec3::ZERO),
        &MappingDifferentials {
            dposition_dx: Vec3::new(0.0, 0.002, 0.0),
            ..Default::default()
        },
    );
    // About 0.004 rad of longitude, i.e. 0.004/2π of u.
    assert!(
        (derivatives.duv_dx.x - 0.004 / TAU).abs() < 2e-5,
        "{derivatives:?}"
    );

    // Near the +X/+Y edge of the cube, stepping onto +Y: measured on the
    // +X face plane, the object step of 0.01 in y moves the intermediate
    // point by about 0.02 (the face is twice as far from the centroid), so
    // t = (−y/x + 1)/2 moves by about −0.01, which is −0.005 in the atlas.
    let cube = cube(1.0);
    let derivatives = two_part_map_with_derivatives(
        &cube,
        OMapping::Centroid,
        &input(Vec3::new(0.5, 0.495, 0.0), Vec3::Z, Vec3::Z, Vec3::ZERO),
        &MappingDifferentials {
            dposition_dx: Vec3::new(0.0, 0.01, 0.0),
            ..Default::default()
        },
    );
    assert!(
        (derivatives.duv_dx - Vec2::new(0.0, -0.005)).length() < 1e-4,
        "{derivatives:?}"
    );
}

#[test]
fn reflected_ray_derivative_uses_the_normal_differential() {
    // Environment-style: the object at the centre of a big sphere, mirror
    // normal turning by a small angle ε about z turns R by 2ε; at the
    // equator that moves u by 2ε/2π.
    let sphere = sphere(100.0);
    let epsilon = 0.001f32;
    let derivatives = two_part_map_with_derivatives(
        &sphere,
        OMapping::ReflectedRay,
        &input(Vec3::ZERO, Vec3::X, Vec3::X, Vec3::ZERO),
        &MappingDifferentials {
            dnormal_dx: Vec3::new(0.0, epsilon, 0.0),
            ..Default::default()
        },
    );
    assert!(
        (derivatives.duv_dx.x - 2.0 * epsilon / TAU).abs() < 1e-5,
        "{derivatives:?}"
    );
}

/// Every combination textures an orthographically viewed unit sphere with a
/// checkerboard: each pixel finite, and the checks visible (both colours
/// present). With TEXL_TEXTURE_WRITE_IMAGES=dir set, a 4 × 4 contact sheet
/// (rows plane, cylinder, cube, sphere; columns O mappings 1–4) is written
/// there for a look.
#[test]
fn sixteen_combinations_texture_a_sphere() {
    use texl::texture::procedural::{checkerboard_mipmap, linear_to_srgb8, side_by_side};
    use texl::texture::{FilterMode, SamplerSettings, WrapMode};
    let checks = checkerboard_mipmap(256, 8, [240, 200, 40], [30, 60, 160]).unwrap();
    let settings = SamplerSettings {
        wrap_u: WrapMode::Repeat,
        wrap_v: WrapMode::Repeat,
        filter: FilterMode::Bilinear,
    };
    // Vertical (y) axis for the cylinder, as for a vase.
    let upright = Frame::new(Vec3::ZERO, Vec3::Y, Vec3::X);
    let surfaces = [
        IntermediateSurface::Plane(PlaneSurface {
            frame: Frame::new(Vec3::new(-1.2, -1.2, 2.0), Vec3::Z, Vec3::X),
            scale_u: 2.4,
            scale_v: 2.4,
        }),
        IntermediateSurface::Cylinder(CylinderSurface {
            frame: upright,
            // One texture width around (c = 2πr), one height over 2.4 units.
            radius: 1.5,
            c: std::f32::consts::TAU * 1.5,
            d: -2.4,
            theta0: 0.0,
            h0: 0.0,
        }),
        IntermediateSurface::Cube(CubeSurface {
            frame: Frame::default(),
            half_size: 1.5,
        }),
        IntermediateSurface::Sphere(SphereSurface {
            frame: upright,
            radius: 1.5,
        }),
    ];
    let size = 64u32;
    let mut rows = Vec::new();
    for surface in &surfaces {
        let mut panels = Vec::new();
        for mapping in ALL_MAPPINGS {
            let mut colours_seen = [false; 2];
            let panel = image::RgbImage::from_fn(size, size, |x, y| {
                let sx = 2.4 * ((x as f32 + 0.5) / size as f32 - 0.5);
                let sy = -2.4 * ((y as f32 + 0.5) / size as f32 - 0.5);
                let r2 = sx * sx + sy * sy;
                if r2 >= 1.0 {
                    return image::Rgb([255, 255, 255]);
                }
                let position = Vec3::new(sx, sy, (1.0 - r2).sqrt());
                let at = input(position, position, Vec3::Z, Vec3::new(0.0, 0.3, 0.0));
                let mapped = two_part_map(surface, mapping, &at);
                assert!(mapped.uv.is_finite());
                let colour = checks.sample(mapped.uv, Vec2::ZERO, Vec2::ZERO, &settings);
                assert!(colour.is_finite());
                colours_seen[(colour.x < 0.3) as usize] = true;
                linear_to_srgb8(colour)
            });
            assert!(
                colours_seen[0] && colours_seen[1],
                "{mapping:?} onto {surface:?}"
            );
            panels.push(panel);
        }
        rows.push(side_by_side(&panels, 2, [255, 255, 255]));
    }
    if let Ok(directory) = std::env::var("TEXL_TEXTURE_WRITE_IMAGES") {
        let width = rows[0].width();
        let mut sheet = image::RgbImage::from_pixel(
            width,
            rows.len() as u32 * (size + 2),
            image::Rgb([255, 255, 255]),
        );
        for (k, row) in rows.iter().enumerate() {
            image::imageops::replace(&mut sheet, row, 0, k as i64 * (size as i64 + 2));
        }
        sheet
            .save(std::path::Path::new(&directory).join("two_part_sixteen.png"))
            .unwrap();
    }
}
