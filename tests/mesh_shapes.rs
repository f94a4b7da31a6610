//! Generated meshes: the teapot's data and closure, the tessellated analytic
//! shapes' uv conventions and areas, the vase profile round trip, centroids,
//! transforms and the surface frame at a hit.

use std::f32::consts::{PI, TAU};

use glam::{Mat4, Quat, Vec2, Vec3};
use texl::render::geometry::mesh::teapot::teapot_patches;
use texl::render::geometry::mesh::teapot_data::{TEAPOT_CONTROL_POINTS, TEAPOT_PATCHES};
use texl::render::geometry::mesh::{Bvh, MeshHit, TriangleMesh, VaseProfile};

/// Every triangle's winding normal agrees with its (interpolated) vertex
/// normals, and every normal is unit length and finite.
fn assert_normals_consistent(mesh: &TriangleMesh) {
    let normals = mesh.normals.as_ref().expect("generators emit normals");
    for normal in normals {
        assert!(
            normal.is_finite() && (normal.length() - 1.0).abs() < 1e-4,
            "bad normal {normal}"
        );
    }
    for (triangle, corners) in mesh.indices.iter().enumerate() {
        let face = mesh.triangle_area_vector(triangle);
        assert!(face.length() > 0.0, "zero-area triangle {triangle}");
        let average: Vec3 = corners.iter().map(|&i| normals[i as usize]).sum();
        assert!(
            face.dot(average) > 0.0,
            "triangle {triangle} winds against its normals"
        );
    }
}

fn azimuth(p: Vec3) -> f32 {
    p.y.atan2(p.x).rem_euclid(TAU)
}

/// |a - b| on the circle of circumference 1 (u = 0 and u = 1 are the seam).
fn periodic_distance(a: f32, b: f32) -> f32 {
    let d = (a - b).rem_euclid(1.0);
    d.min(1.0 - d)
}

#[test]
fn teapot_data_has_32_patches_over_306_control_points() {
    assert_eq!(TEAPOT_PATCHES.len(), 32);
    assert_eq!(TEAPOT_CONTROL_POINTS.len(), 306);
    assert_eq!(teapot_patches().len(), 32);
    let max_index = TEAPOT_PATCHES.iter().flatten().copied().max().unwrap();
    assert_eq!(max_index, 305);
    // Bézier patches interpolate their corner control points.
    for patch in teapot_patches() {
        let (corner, _, _) = patch.evaluate(1.0, 1.0);
        assert!((corner - patch.points[3][3]).length() < 1e-6);
    }
}

#[test]
fn teapot_tessellation_is_closed_except_its_known_open_rims() {
    let coarse = TriangleMesh::teapot(4);
    let fine = TriangleMesh::teapot(8);
    coarse.validate().unwrap();
    assert_normals_consistent(&coarse);
    assert_normals_consistent(&fine);
    let coarse_topology = coarse.topology(1e-5);
    let fine_topology = fine.topology(1e-5);
    // Triangles: 32 patches × 2n² minus those collapsed at the 8 pole
    // patches (lid knob and bottom), one per pole-row quad: 8 × n.
    assert_eq!(coarse.triangle_count(), 32 * 2 * 16 - 8 * 4);
    assert_eq!(fine.triangle_count(), 32 * 2 * 64 - 8 * 8);
    for topology in [coarse_topology, fine_topology] {
        assert_eq!(topology.degenerate_triangle_count, 0);
        assert_eq!(topology.non_manifold_edge_count, 0, "{topology:?}");
        assert_eq!(topology.misoriented_edge_count, 0, "{topology:?}");
    }
    // The only holes are curves of the original design (the lid's edge and
    // the body's rim, where lid and pot do not touch, and the ends of the
    // handle and spout): boundary edges lie along patch edges, so their
    // number grows linearly with the subdivision, not quadratically.
    assert!(coarse_topology.boundary_edge_count > 0);
    assert_eq!(
        fine_topology.boundary_edge_count,
        2 * coarse_topology.boundary_edge_count
    );
}

#[test]
fn teapot_stands_on_the_ground_with_its_published_extent() {
    let teapot = TriangleMesh::teapot(8);
    let bounds = teapot.bounds();
    // Spout tip at x = 3.45 .. handle at x = -3.0; body radius 2; lid knob 3.15.
    assert!((bounds.min.z - 0.0).abs() < 1e-6);
    assert!((bounds.max.z - 3.15).abs() < 1e-3, "{bounds:?}");
    assert!(
        (bounds.min.x + 3.0).abs() < 0.05 && bounds.max.x > 3.3 && bounds.max.x < 3.53,
        "{bounds:?}"
    );
    assert!((bounds.max.y - 2.0).abs() < 1e-3);
}

#[test]
fn sphere_uv_is_phi_over_two_pi_and_theta_over_pi() {
    let sphere = TriangleMesh::sphere(16, 32);
    assert_normals_consistent(&sphere);
    let uvs = sphere.uvs.as_ref().unwrap();
    for (p, uv) in sphere.positions.iter().zip(uvs) {
        assert!((p.length() - 1.0).abs() < 1e-6);
        let theta = p.z.clamp(-1.0, 1.0).acos();
        assert!((uv.y - theta / PI).abs() < 1e-5, "{p} {uv}");
        let at_pole = p.x.hypot(p.y) < 1e-6;
        if !at_pole {
            assert!(
                periodic_distance(uv.x, azimuth(*p) / TAU) < 1e-5,
                "{p} {uv}"
            );
        }
    }
    // Closed once the seam and pole vertices are welded.
    let topology = sphere.topology(1e-6);
    assert_eq!(topology.boundary_edge_count, 0, "{topology:?}");
    assert_eq!(topology.misoriented_edge_count, 0);
    // Area converges to 4π from below (the tessellation is inscribed).
    let fine = TriangleMesh::sphere(64, 128);
    let area = fine.surface_area();
    assert!(area < 4.0 * PI && area > 0.995 * 4.0 * PI, "area {area}");
    assert!(fine.centroid().length() < 1e-5);
}

#[test]
fn cylinder_and_disc_uv_follow_pbrt() {
    let cylinder = TriangleMesh::cylinder(0.5, -1.0, 2.0, 24, 3);
    assert_normals_consistent(&cylinder);
    for (p, uv) in cylinder
        .positions
        .iter()
        .zip(cylinder.uvs.as_ref().unwrap())
    {
        assert!((p.x.hypot(p.y) - 0.5).abs() < 1e-6);
        assert!((uv.y - (p.z + 1.0) / 3.0).abs() < 1e-6);
        assert!(periodic_distance(uv.x, azimuth(*p) / TAU) < 1e-5);
    }
    // Open at both ends: each rim is a loop of n_phi edges.
    assert_eq!(cylinder.topology(1e-6).boundary_edge_count, 2 * 24);
    let fine_area = TriangleMesh::cylinder(0.5, -1.0, 2.0, 256, 1).surface_area();
    assert!((fine_area / (TAU * 0.5 * 3.0) - 1.0).abs() < 1e-3);

    let disc = TriangleMesh::disc(2.0, 32, 4);
    assert_normals_consistent(&disc);
    for (p, uv) in disc.positions.iter().zip(disc.uvs.as_ref().unwrap()) {
        let rho = p.x.hypot(p.y);
        assert!((uv.y - (1.0 - rho / 2.0)).abs() < 1e-6);
        if rho > 1e-6 {
            assert!(periodic_distance(uv.x, azimuth(*p) / TAU) < 1e-5);
        }
    }
    for triangle in 0..disc.triangle_count() {
        assert!(
            disc.triangle_area_vector(triangle)
                .normalize()
                .abs_diff_eq(Vec3::Z, 1e-6)
        );
    }
    assert_eq!(disc.topology(1e-6).boundary_edge_count, 32);
}

#[test]
fn quad_plane_and_cuboid() {
    let quad = TriangleMesh::quad(3, 2);
    for (p, uv) in quad.positions.iter().zip(quad.uvs.as_ref().unwrap()) {
        assert_eq!(Vec2::new(p.x, p.y), *uv);
        assert_eq!(p.z, 0.0);
    }
    assert!((quad.surface_area() - 1.0).abs() < 1e-6);
    let plane = TriangleMesh::plane(10.0, 4);
    assert!((plane.surface_area() - 400.0).abs() < 1e-3);
    assert_normals_consistent(&plane);

    let half = Vec3::new(1.0, 2.0, 0.5);
    let cuboid = TriangleMesh::cuboid(half);
    assert_normals_consistent(&cuboid);
    let expected_area = 8.0 * (half.x * half.y + half.y * half.z + half.z * half.x);
    assert!((cuboid.surface_area() - expected_area).abs() < 1e-5);
    let topology = cuboid.topology(1e-6);
    assert_eq!(
        (
            topology.boundary_edge_count,
            topology.misoriented_edge_count
        ),
        (0, 0)
    );
    // Faces point away from the centre.
    for triangle in 0..cuboid.triangle_count() {
        let [p0, p1, p2] = cuboid.triangle_positions(triangle);
        assert!(cuboid.triangle_area_vector(triangle).dot(p0 + p1 + p2) > 0.0);
    }
    // Side faces have v pointing up (+z), so dP/dv ∝ +z there.
    let bvh = Bvh::build(&cuboid);
    let hit = bvh
        .intersect(
            &cuboid,
            Vec3::new(5.0, 0.3, 0.1),
            Vec3::NEG_X,
            0.0,
            f32::INFINITY,
        )
        .unwrap();
    let surface = cuboid.surface_at(&hit);
    assert!(
        surface.dpdv.normalize().abs_diff_eq(Vec3::Z, 1e-5),
        "{surface:?}"
    );
    assert!(
        surface.dpdu.cross(surface.dpdv).dot(Vec3::X) > 0.0,
        "uv mirrored on +x"
    );
}

#[test]
fn vase_profile_round_trips_through_the_mesh() {
    let profile = VaseProfile::watt_vase();
    let fractions = profile.arc_length_fractions();
    assert_eq!(fractions[0], 0.0);
    assert_eq!(*fractions.last().unwrap(), 1.0);
    assert!(fractions.windows(2).all(|w| w[0] < w[1]));
    let segments = 40;
    let vase = TriangleMesh::vase(&profile, segments);
    vase.validate().unwrap();
    assert_normals_consistent(&vase);
    // Each vertex recovers the profile point at v and the angle at u.
    for (p, uv) in vase.positions.iter().zip(vase.uvs.as_ref().unwrap()) {
        let expected = profile.point_at_fraction(uv.y);
        let recovered = Vec2::new(p.x.hypot(p.y), p.z);
        assert!(
            (recovered - expected).length() < 1e-4,
            "{p} {uv} {expected}"
        );
        if recovered.x > 1e-6 {
            assert!(periodic_distance(uv.x, azimuth(*p) / TAU) < 1e-5);
        }
    }
    // Closed at the bottom (starts on the axis), open at the lip: exactly one
    // boundary loop of `segments` edges.
    let topology = vase.topology(1e-6);
    assert_eq!(
        topology.boundary_edge_count, segments as usize,
        "{topology:?}"
    );
    assert_eq!(topology.misoriented_edge_count, 0);
    // The default shape: belly wider than neck, lip wider than neck.
    let widest = profile.points().iter().map(|p| p.x).fold(0.0, f32::max);
    let neck = profile
        .points()
        .iter()
        .filter(|p| p.y > 1.1 && p.y < 1.45)
        .map(|p| p.x)
        .fold(1.0, f32::min);
    assert!(widest > 0.55 && neck < 0.25 && profile.points().last().unwrap().x > neck);
}

#[test]
fn vase_profile_rejects_bad_points() {
    assert!(VaseProfile::from_points(vec![Vec2::new(1.0, 0.0)]).is_err());
    assert!(VaseProfile::from_points(vec![Vec2::new(1.0, 0.0), Vec2::new(1.0, 0.0)]).is_err());
    assert!(VaseProfile::from_points(vec![Vec2::new(-1.0, 0.0), Vec2::new(1.0, 1.0)]).is_err());
    assert!(VaseProfile::from_points(vec![Vec2::new(f32::NAN, 0.0), Vec2::new(1.0, 1.0)]).is_err());
    // A straight segment revolved is a cylinder with uv v = z / height.
    let straight =
        VaseProfile::from_points(vec![Vec2::new(1.0, 0.0), Vec2::new(1.0, 2.0)]).unwrap();
    let tube = TriangleMesh::vase(&straight, 16);
    for (p, uv) in tube.positions.iter().zip(tube.uvs.as_ref().unwrap()) {
        assert!((uv.y - p.z / 2.0).abs() < 1e-6);
    }
}

#[test]
fn centroid_is_area_weighted_over_the_surface() {
    // Two triangles, areas 2 and 0.5, with centroids computed by hand: the
    // vertex mean would be pulled towards the small triangle's extra vertices.
    let mesh = TriangleMesh::new(
        vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
            Vec3::new(10.0, 0.0, 0.0),
            Vec3::new(11.0, 0.0, 0.0),
            Vec3::new(10.0, 1.0, 0.0),
        ],
        None,
        None,
        vec![[0, 1, 2], [3, 4, 5]],
    )
    .unwrap();
    let big = Vec3::new(2.0 / 3.0, 2.0 / 3.0, 0.0);
    let small = Vec3::new(31.0 / 3.0, 1.0 / 3.0, 0.0);
    let expected = (2.0 * big + 0.5 * small) / 2.5;
    assert!(
        (mesh.centroid() - expected).length() < 1e-5,
        "{} vs {expected}",
        mesh.centroid()
    );

    // Archimedes: the surface centroid of a hemispherical shell is at R/2.
    let sphere = TriangleMesh::sphere(64, 128);
    let mut hemisphere = sphere.clone();
    hemisphere.indices.retain(|corners| {
        corners
            .iter()
            .all(|&i| sphere.positions[i as usize].z >= -1e-6)
    });
    let centroid = hemisphere.centroid();
    assert!(
        (centroid.z - 0.5).abs() < 2e-3 && centroid.truncate().length() < 1e-4,
        "{centroid}"
    );

    assert_eq!(TriangleMesh::default().centroid(), Vec3::ZERO);
}

#[test]
fn transform_moves_positions_and_normals_and_keeps_winding_outward() {
    let mut sphere = TriangleMesh::sphere(8, 16);
    let matrix = Mat4::from_scale_rotation_translation(
        Vec3::new(2.0, 2.0, 2.0),
        Quat::from_rotation_x(0.7),
        Vec3::new(1.0, -2.0, 3.0),
    );
    sphere.transform(&matrix);
    let bounds = sphere.bounds();
    assert!((bounds.centre() - Vec3::new(1.0, -2.0, 3.0)).length() < 1e-2);
    assert!((sphere.centroid() - Vec3::new(1.0, -2.0, 3.0)).length() < 1e-4);
    assert_normals_consistent(&sphere);

    // A mirror (negative determinant) must not turn the mesh inside out.
    let mut mirrored = TriangleMesh::cuboid(Vec3::ONE);
    mirrored.transform(&Mat4::from_scale(Vec3::new(-1.0, 2.0, 1.0)));
    assert_normals_consistent(&mirrored);
    for triangle in 0..mirrored.triangle_count() {
        let [p0, p1, p2] = mirrored.triangle_positions(triangle);
        assert!(mirrored.triangle_area_vector(triangle).dot(p0 + p1 + p2) > 0.0);
    }
}

#[test]
fn surface_frame_at_sphere_hit_matches_the_analytic_derivatives() {
    let sphere = TriangleMesh::sphere(64, 128);
    let bvh = Bvh::build(&sphere);
    let origin = Vec3::new(3.0, 1.0, 0.5);
    let hit = bvh
        .intersect(&sphere, origin, -origin, 0.0, f32::INFINITY)
        .unwrap();
    let surface = sphere.surface_at(&hit);
    let p = surface.p;
    // Analytic sphere: P = (sinθ cosφ, sinθ sinφ, cosθ), u = φ/2π, v = θ/π:
    // ∂P/∂u = 2π (-y, x, 0), ∂P/∂v = π (cosθ cosφ, cosθ sinφ, -sinθ).
    let theta = p.z.acos();
    let phi = azimuth(p);
    let dpdu = TAU * Vec3::new(-p.y, p.x, 0.0);
    let dpdv = PI
        * Vec3::new(
            theta.cos() * phi.cos(),
            theta.cos() * phi.sin(),
            -theta.sin(),
        );
    assert!(
        (surface.dpdu - dpdu).length() < 0.02 * dpdu.length(),
        "{} vs {dpdu}",
        surface.dpdu
    );
    assert!(
        (surface.dpdv - dpdv).length() < 0.02 * dpdv.length(),
        "{} vs {dpdv}",
        surface.dpdv
    );
    assert!((surface.uv.x - phi / TAU).abs() < 1e-3 && (surface.uv.y - theta / PI).abs() < 1e-3);
    assert!(surface.ns.abs_diff_eq(p.normalize(), 1e-3));
    assert!(surface.ng.dot(surface.ns) > 0.99);
}

#[test]
fn surface_frame_falls_back_without_uv_or_with_degenerate_uv() {
    let positions = vec![
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(2.0, 0.0, 0.0),
        Vec3::new(0.0, 3.0, 0.0),
    ];
    let hit = MeshHit {
        t: 1.0,
        triangle: 0,
        b1: 0.25,
        b2: 0.25,
    };

    // No uvs: pbrt's default (0,0), (1,0), (1,1), so dP/du = p1 - p0 and
    // dP/dv = p2 - p1.
    let plain = TriangleMesh::new(positions.clone(), None, None, vec![[0, 1, 2]]).unwrap();
    let surface = plain.surface_at(&hit);
    assert!(surface.dpdu.abs_diff_eq(Vec3::new(2.0, 0.0, 0.0), 1e-6));
    assert!(surface.dpdv.abs_diff_eq(Vec3::new(-2.0, 3.0, 0.0), 1e-6));
    assert!(surface.uv.abs_diff_eq(Vec2::new(0.5, 0.25), 1e-6));
    assert_eq!(surface.ng, Vec3::Z);
    assert_eq!(surface.ns, Vec3::Z);

    // All three uvs equal: no uv → P map; an orthonormal pair around ng.
    let collapsed = TriangleMesh::new(
        positions,
        None,
        Some(vec![Vec2::splat(0.5); 3]),
        vec![[0, 1, 2]],
    )
    .unwrap();
    let surface = collapsed.surface_at(&hit);
    assert!(surface.dpdu.is_finite() && surface.dpdv.is_finite());
    assert!(
        (surface.dpdu.length() - 1.0).abs() < 1e-6 && (surface.dpdv.length() - 1.0).abs() < 1e-6
    );
    assert!(
        surface
            .dpdu
            .cross(surface.dpdv)
            .abs_diff_eq(surface.ng, 1e-6)
    );

    // A degenerate triangle (zero area) still gives finite values.
    let flat = TriangleMesh::new(
        vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0],
        None,
        None,
        vec![[0, 1, 2]],
    )
    .unwrap();
    let surface = flat.surface_at(&hit);
    for v in [
        surface.p,
        surface.ng,
        surface.ns,
        surface.dpdu,
        surface.dpdv,
    ] {
        assert!(v.is_finite(), "{surface:?}");
    }
}
