//! The BVH against brute force, the watertight triangle test against an
//! independent f64 Möller–Trumbore, and hostile rays.

use glam::{Vec2, Vec3};
use proptest::prelude::*;
use texl::render::geometry::mesh::bvh::WatertightRay;
use texl::render::geometry::mesh::{
    Bvh, BvhBuildStrategy, MeshHit, TraversalCounts, TriangleMesh, intersect_triangle_watertight,
};

/// The oracle for traversal: every triangle tested in order with the same
/// triangle test the BVH uses, so a disagreement is a traversal bug.
fn brute_force_closest(
    mesh: &TriangleMesh,
    origin: Vec3,
    dir: Vec3,
    t_min: f32,
    t_max: f32,
) -> Option<MeshHit> {
    let ray = WatertightRay::new(origin, dir)?;
    let mut closest: Option<MeshHit> = None;
    for triangle in 0..mesh.triangle_count() {
        let corners = mesh.triangle_positions(triangle);
        let area_vector = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
        if area_vector == Vec3::ZERO {
            continue;
        }
        let limit = closest.map_or(t_max, |hit| hit.t);
        if let Some((t, b1, b2)) = intersect_triangle_watertight(&ray, corners, t_min, limit) {
            closest = Some(MeshHit {
                t,
                triangle: triangle as u32,
                b1,
                b2,
            });
        }
    }
    closest
}

/// Same t bit for bit; when two triangles tie at that t (a shared edge), the
/// BVH's triangle must also be hit at exactly that t.
fn assert_same_hit(
    mesh: &TriangleMesh,
    bvh_hit: Option<MeshHit>,
    brute: Option<MeshHit>,
    origin: Vec3,
    dir: Vec3,
) {
    match (bvh_hit, brute) {
        (None, None) => {}
        (Some(a), Some(b)) => {
            assert_eq!(
                a.t.to_bits(),
                b.t.to_bits(),
                "t differs for ray {origin} {dir}: {a:?} vs {b:?}"
            );
            if a.triangle != b.triangle {
                let ray = WatertightRay::new(origin, dir).unwrap();
                let corners = mesh.triangle_positions(a.triangle as usize);
                let again = intersect_triangle_watertight(&ray, corners, 0.0, f32::INFINITY);
                assert_eq!(again.map(|h| h.0.to_bits()), Some(a.t.to_bits()));
            }
        }
        (a, b) => panic!("BVH {a:?} vs brute force {b:?} for ray {origin} {dir}"),
    }
}

/// Deterministic xorshift so failures reproduce.
struct XorShift(u64);
impl XorShift {
    fn next_f32(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
    fn in_box(&mut self, min: Vec3, max: Vec3) -> Vec3 {
        min + Vec3::new(self.next_f32(), self.next_f32(), self.next_f32()) * (max - min)
    }
}

#[test]
fn teapot_bvh_hits_equal_brute_force_for_both_strategies() {
    let teapot = TriangleMesh::teapot(6);
    let bounds = teapot.bounds();
    let margin = Vec3::splat(1.0);
    let mut random = XorShift(12345);
    for strategy in [BvhBuildStrategy::BinnedSah, BvhBuildStrategy::MedianSplit] {
        let bvh = Bvh::build_with(&teapot, strategy);
        let mut hit_count = 0;
        for _ in 0..3000 {
            let origin = random.in_box(bounds.min - margin, bounds.max + margin);
            let target = random.in_box(bounds.min, bounds.max);
            let dir = target - origin;
            let bvh_hit = bvh.intersect(&teapot, origin, dir, 1e-4, f32::INFINITY);
            let brute = brute_force_closest(&teapot, origin, dir, 1e-4, f32::INFINITY);
            assert_same_hit(&teapot, bvh_hit, brute, origin, dir);
            assert_eq!(
                bvh.occluded(&teapot, origin, dir, 1e-4, f32::INFINITY),
                brute.is_some()
            );
            // A shadow ray stopping just short of the closest hit is clear.
            if let Some(hit) = brute {
                hit_count += 1;
                assert!(!bvh.occluded(&teapot, origin, dir, 1e-4, hit.t * 0.999_99));
            }
        }
        // Rays aim inside the bounding box; most must hit or the test is idle.
        assert!(
            hit_count > 1000,
            "only {hit_count} of 3000 rays hit the teapot"
        );
    }
}

fn random_mesh_strategy() -> impl Strategy<Value = TriangleMesh> {
    // Up to 60 triangles with corners in [-2, 2]³; some corners repeated to
    // make degenerate triangles.
    prop::collection::vec(
        (
            prop::array::uniform3(prop::array::uniform3(-2.0f32..2.0)),
            0u8..10,
        ),
        1..60,
    )
    .prop_map(|triangles| {
        let mut mesh = TriangleMesh::default();
        for (corners, kind) in triangles {
            let mut corners = corners.map(Vec3::from_array);
            match kind {
                0 => corners[2] = corners[1],                        // repeated corner
                1 => corners[2] = corners[0].lerp(corners[1], 0.25), // collinear
                _ => {}
            }
            let base = mesh.positions.len() as u32;
            mesh.positions.extend_from_slice(&corners);
            mesh.indices.push([base, base + 1, base + 2]);
        }
        mesh
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn random_mesh_bvh_hits_equal_brute_force(
        mesh in random_mesh_strategy(),
        rays in prop::collection::vec((prop::array::uniform3(-3.0f32..3.0), prop::array::uniform3(-1.0f32..1.0)), 20),
    ) {
        for strategy in [BvhBuildStrategy::BinnedSah, BvhBuildStrategy::MedianSplit] {
            let bvh = Bvh::build_with(&mesh, strategy);
            for &(origin, dir) in &rays {
                let (origin, dir) = (Vec3::from_array(origin), Vec3::from_array(dir));
                let bvh_hit = bvh.intersect(&mesh, origin, dir, 0.0, 10.0);
                let brute = brute_force_closest(&mesh, origin, dir, 0.0, 10.0);
                assert_same_hit(&mesh, bvh_hit, brute, origin, dir);
                prop_assert_eq!(bvh.occluded(&mesh, origin, dir, 0.0, 10.0), brute.is_some());
            }
        }
    }

    /// The watertight test against an independent f64 Möller–Trumbore:
    /// where the ray passes clearly inside or clearly outside the triangle
    /// (all barycentrics at least 1e-3 away from 0), both agree on hit or
    /// miss, t and the barycentrics.
    #[test]
    fn watertight_agrees_with_f64_moller_trumbore(
        corners in prop::array::uniform3(prop::array::uniform3(-1.0f32..1.0)),
        origin in prop::array::uniform3(-3.0f32..3.0),
        target in prop::array::uniform3(-1.0f32..1.0),
    ) {
        let corners = corners.map(Vec3::from_array);
        let origin = Vec3::from_array(origin);
        let dir = Vec3::from_array(target) - origin;
        let Some(reference) = moller_trumbore_f64(corners, origin, dir) else { return Ok(()) };
        let (t, b1, b2, inside_margin) = reference;
        prop_assume!(inside_margin.abs() > 1e-3 && t > 1e-3);
        let ray = WatertightRay::new(origin, dir).unwrap();
        let hit = intersect_triangle_watertight(&ray, corners, 0.0, f32::INFINITY);
        if inside_margin > 0.0 {
            let (wt, wb1, wb2) = hit.expect("f64 reference hits, watertight misses");
            prop_assert!((f64::from(wt) - t).abs() < 1e-3 * t.max(1.0), "t {wt} vs {t}");
            prop_assert!((f64::from(wb1) - b1).abs() < 1e-3);
            prop_assert!((f64::from(wb2) - b2).abs() < 1e-3);
        } else {
            prop_assert!(hit.is_none(), "f64 reference misses, watertight hits");
        }
    }
}

/// Möller–Trumbore in f64 (1997): returns (t, b1, b2, margin) for the ray's
/// line, where margin = min(b0, b1, b2) (negative outside the triangle), or
/// None when the ray is nearly parallel to the plane.
fn moller_trumbore_f64(
    corners: [Vec3; 3],
    origin: Vec3,
    dir: Vec3,
) -> Option<(f64, f64, f64, f64)> {
    let [p0, p1, p2] = corners.map(|c| c.as_dvec3());
    let (o, d) = (origin.as_dvec3(), dir.as_dvec3());
    let e1 = p1 - p0;
    let e2 = p2 - p0;
    let p = d.cross(e2);
    let determinant = e1.dot(p);
    if determinant.abs() < 1e-6 * e1.length() * e2.length() * d.length() {
        return None;
    }
    let s = o - p0;
    let b1 = s.dot(p) / determinant;
    let q = s.cross(e1);
    let b2 = d.dot(q) / determinant;
    let t = e2.dot(q) / determinant;
    let b0 = 1.0 - b1 - b2;
    Some((t, b1, b2, b0.min(b1).min(b2)))
}

#[test]
fn rays_from_inside_a_closed_sphere_always_hit_even_through_vertices_and_edges() {
    // Watertightness: aim exactly at every vertex and every edge midpoint.
    let sphere = TriangleMesh::sphere(12, 24);
    let bvh = Bvh::build(&sphere);
    let origin = Vec3::new(0.0, 0.0, 0.0);
    let mut targets: Vec<Vec3> = sphere.positions.clone();
    for corners in &sphere.indices {
        for k in 0..3 {
            let a = sphere.positions[corners[k] as usize];
            let b = sphere.positions[corners[(k + 1) % 3] as usize];
            targets.push(0.5 * (a + b));
        }
    }
    for target in targets {
        let hit = bvh.intersect(&sphere, origin, target - origin, 0.0, f32::INFINITY);
        assert!(
            hit.is_some(),
            "ray towards {target} escaped the closed sphere"
        );
        assert!(bvh.occluded(&sphere, origin, target - origin, 0.0, f32::INFINITY));
    }
}

#[test]
fn rays_in_the_plane_of_a_triangle_or_parallel_to_it_miss() {
    let quad = TriangleMesh::quad(1, 1);
    let bvh = Bvh::build(&quad);
    // In the plane z = 0, crossing the quad.
    assert_eq!(
        bvh.intersect(
            &quad,
            Vec3::new(-1.0, 0.5, 0.0),
            Vec3::X,
            0.0,
            f32::INFINITY
        ),
        None
    );
    assert!(!bvh.occluded(
        &quad,
        Vec3::new(-1.0, 0.5, 0.0),
        Vec3::X,
        0.0,
        f32::INFINITY
    ));
    // Along the diagonal shared by the two triangles, in the plane.
    assert_eq!(
        bvh.intersect(
            &quad,
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            0.0,
            9.0
        ),
        None
    );
    // Parallel, above the plane.
    assert_eq!(
        bvh.intersect(
            &quad,
            Vec3::new(-1.0, 0.5, 0.5),
            Vec3::X,
            0.0,
            f32::INFINITY
        ),
        None
    );
    // Control: straight down hits at t = 1.
    let hit = bvh
        .intersect(
            &quad,
            Vec3::new(0.25, 0.5, 1.0),
            Vec3::NEG_Z,
            0.0,
            f32::INFINITY,
        )
        .unwrap();
    assert!((hit.t - 1.0).abs() < 1e-6);
}

#[test]
fn degenerate_triangles_are_skipped_and_never_hit() {
    let mesh = TriangleMesh::new(
        vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.5, 0.5, 0.5),
        ],
        None,
        None,
        vec![
            [0, 1, 2], // the only real triangle
            [0, 1, 3], // collinear
            [4, 4, 4], // a point
            [1, 1, 2], // repeated corner
        ],
    )
    .unwrap();
    let bvh = Bvh::build(&mesh);
    assert_eq!(bvh.stats().skipped_triangle_count, 3);
    let hit = bvh
        .intersect(
            &mesh,
            Vec3::new(0.2, 0.2, 1.0),
            Vec3::NEG_Z,
            0.0,
            f32::INFINITY,
        )
        .unwrap();
    assert_eq!(hit.triangle, 0);
    // Straight through the point triangle and along the collinear one.
    assert_eq!(
        bvh.intersect(&mesh, Vec3::new(0.5, 0.5, 1.0), Vec3::NEG_Z, 0.0, 0.9),
        None
    );
    assert_eq!(
        bvh.intersect(
            &mesh,
            Vec3::new(1.5, 0.0, 1.0),
            Vec3::NEG_Z,
            0.0,
            f32::INFINITY
        ),
        None
    );
    // A mesh of nothing but degenerate triangles builds an empty tree.
    let only_degenerate =
        TriangleMesh::new(vec![Vec3::ZERO; 3], None, None, vec![[0, 1, 2]]).unwrap();
    let empty = Bvh::build(&only_degenerate);
    assert_eq!(
        empty.intersect(&only_degenerate, Vec3::Z, Vec3::NEG_Z, 0.0, f32::INFINITY),
        None
    );
    assert!(!empty.occluded(&only_degenerate, Vec3::Z, Vec3::NEG_Z, 0.0, f32::INFINITY));
}

#[test]
fn nan_and_infinite_rays_never_panic_and_never_hit() {
    let teapot = TriangleMesh::teapot(3);
    let bvh = Bvh::build(&teapot);
    let nan = f32::NAN;
    let inf = f32::INFINITY;
    let origins = [
        Vec3::new(0.0, -10.0, 1.5),
        Vec3::splat(nan),
        Vec3::new(nan, 0.0, 0.0),
        Vec3::new(inf, 0.0, 1.0),
        Vec3::new(0.0, -inf, 1.0),
    ];
    let dirs = [
        Vec3::new(nan, 1.0, 0.0),
        Vec3::new(0.0, inf, 0.0),
        Vec3::new(-inf, inf, 0.0),
        Vec3::ZERO,
        Vec3::new(0.0, 1.0, nan),
    ];
    for origin in origins {
        for dir in dirs {
            for (t_min, t_max) in [(0.0, inf), (nan, inf), (0.0, nan), (inf, inf), (-inf, inf)] {
                assert_eq!(bvh.intersect(&teapot, origin, dir, t_min, t_max), None);
                assert!(!bvh.occluded(&teapot, origin, dir, t_min, t_max));
            }
        }
    }
    // A finite ray that does hit stops hitting when t_min or t_max is NaN.
    let (origin, dir) = (Vec3::new(0.0, -10.0, 1.5), Vec3::Y);
    assert!(bvh.intersect(&teapot, origin, dir, 0.0, inf).is_some());
    assert_eq!(bvh.intersect(&teapot, origin, dir, nan, inf), None);
    assert_eq!(bvh.intersect(&teapot, origin, dir, 0.0, nan), None);
}

#[test]
fn sah_tree_is_cheaper_than_median_tree_on_the_teapot() {
    let teapot = TriangleMesh::teapot(8);
    let sah = Bvh::build_with(&teapot, BvhBuildStrategy::BinnedSah).stats();
    let median = Bvh::build_with(&teapot, BvhBuildStrategy::MedianSplit).stats();
    assert!(
        sah.sah_cost < median.sah_cost,
        "SAH {sah:?} vs median {median:?}"
    );
    assert!(sah.max_depth < 64);
    assert_eq!(
        sah.skipped_triangle_count, 0,
        "teapot() already drops collapsed triangles"
    );
}

#[test]
fn hit_distance_scales_with_direction_length() {
    // t is in units of dir's length: doubling dir halves t.
    let quad = TriangleMesh::quad(2, 2);
    let bvh = Bvh::build(&quad);
    let origin = Vec3::new(0.3, 0.6, 2.0);
    let unit = bvh
        .intersect(&quad, origin, Vec3::NEG_Z, 0.0, f32::INFINITY)
        .unwrap();
    let double = bvh
        .intersect(&quad, origin, 2.0 * Vec3::NEG_Z, 0.0, f32::INFINITY)
        .unwrap();
    assert!((unit.t - 2.0).abs() < 1e-6 && (double.t - 1.0).abs() < 1e-6);
    let surface = quad.surface_at(&unit);
    assert!((surface.p - Vec3::new(0.3, 0.6, 0.0)).length() < 1e-6);
    assert!((surface.uv - Vec2::new(0.3, 0.6)).length() < 1e-6);
}

#[test]
fn sah_tree_does_less_traversal_work_than_median_tree() {
    // Machine-independent: node visits and triangle tests per ray on the
    // same rays (printed with --nocapture for the measurements table).
    let teapot = TriangleMesh::teapot(16);
    let bounds = teapot.bounds();
    let mut work = Vec::new();
    for strategy in [BvhBuildStrategy::BinnedSah, BvhBuildStrategy::MedianSplit] {
        let bvh = Bvh::build_with(&teapot, strategy);
        let mut counts = TraversalCounts::default();
        let mut random = XorShift(777);
        for _ in 0..2000 {
            let origin =
                random.in_box(bounds.min - Vec3::splat(2.0), bounds.max + Vec3::splat(2.0));
            let dir = random.in_box(bounds.min, bounds.max) - origin;
            bvh.intersect_counting(&teapot, origin, dir, 0.0, f32::INFINITY, &mut counts);
        }
        let per_ray = |n: u64| n as f64 / counts.ray_count as f64;
        println!(
            "{strategy:?}: {:.1} nodes and {:.1} triangles per ray",
            per_ray(counts.node_visit_count),
            per_ray(counts.triangle_test_count)
        );
        work.push(counts);
    }
    assert_eq!(work[0].ray_count, 2000);
    assert!(
        work[0].triangle_test_count < work[1].triangle_test_count,
        "{work:?}"
    );
}
