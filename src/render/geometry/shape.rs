//! Analytic shapes in their own object space, and scene objects that place
//! them in the world with an affine transform.
//!
//! Every shape is centred on its object-space origin (so the object
//! centroid of the two-part mapping is the origin), y is up, and each
//! surface is parameterised so that `dpdu × dpdv` points outwards, the
//! orientation Blinn's bump formula (Watt §8.4) assumes.
//!
//! Precision: placements are f64 (`SceneObject::world_position`) and
//! rendering is f32 in a frame near the camera (`geometry::frame`), so the
//! world coordinates below stay small wherever the scene is. Intersections
//! are solved in object space, where the shapes have their authored size,
//! hit points are projected back onto the surface, and secondary rays
//! leave along the geometric normal by [`SceneObject::ray_offset`], the f32
//! rounding-error bound of the point (pbrt-v3 §3.9): a few ulps of the
//! coordinates, so shadows stay attached to their casters
//! (tests/extremes.rs measures the renderer to 1e15 from the origin;
//! docs/EXTREMES.md has the figures and the limits).

use super::frame::relative_to;
use super::mesh::{Bvh, MeshHit, TriangleMesh};
use glam::{Affine3A, DAffine3, DVec3, Mat3A, Vec2, Vec3, Vec3A};
use std::f32::consts::{PI, TAU};
use std::sync::Arc;

/// A triangle mesh with its BVH, shared by every object that uses it.
pub struct MeshShape {
    pub mesh: TriangleMesh,
    /// Built on the first ray query: raster mode never builds it.
    bvh: std::sync::OnceLock<Bvh>,
}

impl MeshShape {
    pub fn new(mesh: TriangleMesh) -> Self {
        Self {
            mesh,
            bvh: std::sync::OnceLock::new(),
        }
    }

    /// The mesh's BVH, built on first use (the build is sequential, so a
    /// thread waiting here while another builds cannot deadlock a pool).
    pub fn bvh(&self) -> &Bvh {
        self.bvh.get_or_init(|| Bvh::build(&self.mesh))
    }

    /// Whether a ray query has built the BVH yet (for `--stats`).
    pub fn bvh_built(&self) -> bool {
        self.bvh.get().is_some()
    }
}

impl std::fmt::Debug for MeshShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "MeshShape({} triangles)", self.mesh.triangle_count())
    }
}

impl PartialEq for MeshShape {
    /// Meshes compare by identity: two loads of one file are different shapes.
    fn eq(&self, other: &Self) -> bool {
        std::ptr::eq(self, other)
    }
}

/// A ray `origin + t * direction`. The direction need not be unit length
/// once transformed into object space; `t` is shared between spaces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: Vec3A,
    pub direction: Vec3A,
}

impl Ray {
    pub fn new(origin: Vec3A, direction: Vec3A) -> Self {
        Self { origin, direction }
    }

    pub fn at(&self, t: f32) -> Vec3A {
        self.origin + self.direction * t
    }

    pub fn transformed(&self, transform: &Affine3A) -> Ray {
        Ray {
            origin: transform.transform_point3a(self.origin),
            direction: transform.transform_vector3a(self.direction),
        }
    }
}

/// pbrt-v3's γ_n = n u / (1 − n u), u = 2⁻²⁴: the relative error bound of
/// n successive f32 roundings (pbrt-v3 §3.9.1, eq. 3.9).
fn gamma(n: f32) -> f32 {
    let unit_roundoff = f32::EPSILON * 0.5;
    n * unit_roundoff / (1.0 - n * unit_roundoff)
}

/// An analytic shape in object space.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// Centred sphere.
    Sphere { radius: f32 },
    /// The infinite plane y = 0, facing +y.
    Plane,
    /// The disc x² + z² ≤ r² in y = 0, facing +y.
    Disc { radius: f32 },
    /// Axis-aligned box from -half_size to +half_size.
    Cuboid { half_size: Vec3 },
    /// Cylinder around y from -height/2 to +height/2, optionally closed by
    /// two caps (a closed cylinder is a solid that can refract).
    Cylinder {
        radius: f32,
        height: f32,
        capped: bool,
    },
    /// A triangle mesh (OBJ, vase, teapot, tessellations) in its own space.
    Mesh(Arc<MeshShape>),
}

/// Which part of a shape a ray hit: the face of a cuboid, the side or a cap
/// of a cylinder; zero for one-part shapes.
pub type ShapePart = u8;

/// The local differential geometry of a hit, in object space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalSurface {
    pub p: Vec3A,
    /// Outward geometric normal, unit length.
    pub ng: Vec3A,
    /// Shading normal, unit length, on the side of `ng` (interpolated vertex
    /// normals on a mesh; `ng` on analytic shapes).
    pub ns: Vec3A,
    pub uv: Vec2,
    pub dpdu: Vec3A,
    pub dpdv: Vec3A,
}

const CYLINDER_SIDE: ShapePart = 0;
const CYLINDER_TOP: ShapePart = 1;
const CYLINDER_BOTTOM: ShapePart = 2;

impl Shape {
    /// The nearest hit with `t_min < t < t_max`, as `(t, part)`.
    pub fn intersect(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<(f32, ShapePart)> {
        match *self {
            Shape::Sphere { radius } => intersect_sphere(ray, radius, t_min, t_max).map(|t| (t, 0)),
            Shape::Plane => intersect_plane_y(ray, t_min, t_max).map(|t| (t, 0)),
            Shape::Disc { radius } => intersect_plane_y(ray, t_min, t_max)
                .filter(|&t| {
                    let p = ray.at(t);
                    p.x * p.x + p.z * p.z <= radius * radius
                })
                .map(|t| (t, 0)),
            Shape::Cuboid { half_size } => intersect_cuboid(ray, half_size.into(), t_min, t_max),
            Shape::Cylinder {
                radius,
                height,
                capped,
            } => intersect_cylinder(ray, radius, height, capped, t_min, t_max),
            // Meshes are intersected through `intersect_mesh`, which keeps
            // the barycentrics; this entry point only reports t.
            Shape::Mesh(ref mesh_shape) => mesh_shape
                .bvh()
                .intersect(
                    &mesh_shape.mesh,
                    ray.origin.into(),
                    ray.direction.into(),
                    t_min,
                    t_max,
                )
                .map(|hit| (hit.t, 0)),
        }
    }

    /// The surface at object-space point `p` (a hit found by `intersect`).
    pub fn surface_at(&self, p: Vec3A, part: ShapePart) -> LocalSurface {
        match *self {
            Shape::Sphere { radius } => sphere_surface(p, radius),
            Shape::Plane => LocalSurface {
                // uv = (x, -z) so that dpdu × dpdv = x × (-z) = +y.
                p: Vec3A::new(p.x, 0.0, p.z),
                ng: Vec3A::Y,
                ns: Vec3A::Y,
                uv: Vec2::new(p.x, -p.z),
                dpdu: Vec3A::X,
                dpdv: Vec3A::NEG_Z,
            },
            Shape::Disc { radius } => LocalSurface {
                p: Vec3A::new(p.x, 0.0, p.z),
                ng: Vec3A::Y,
                ns: Vec3A::Y,
                uv: Vec2::new(0.5 + p.x / (2.0 * radius), 0.5 - p.z / (2.0 * radius)),
                dpdu: Vec3A::X * (2.0 * radius),
                dpdv: Vec3A::NEG_Z * (2.0 * radius),
            },
            Shape::Cuboid { half_size } => cuboid_surface(p, half_size.into(), part),
            Shape::Cylinder { radius, height, .. } => cylinder_surface(p, radius, height, part),
            Shape::Mesh(_) => {
                panic!("mesh surfaces need the hit's barycentrics: use mesh_surface_at")
            }
        }
    }

    /// [`Shape::surface_at`] without the parameterisation where it costs
    /// (the sphere's and the cylinder side's angles: atan2, acos, sin,
    /// cos): the same P, normals, part, with uv, dP/du and dP/dv zero on
    /// those two, for shading that reads neither.
    pub fn surface_point(&self, p: Vec3A, part: ShapePart) -> LocalSurface {
        let unparameterised = |p: Vec3A, ng: Vec3A| LocalSurface {
            p,
            ng,
            ns: ng,
            uv: Vec2::ZERO,
            dpdu: Vec3A::ZERO,
            dpdv: Vec3A::ZERO,
        };
        match *self {
            Shape::Sphere { radius } => {
                let (p, ng) = sphere_point(p, radius);
                unparameterised(p, ng)
            }
            Shape::Cylinder { radius, .. } if part == CYLINDER_SIDE => {
                let (p, radial) = cylinder_side_point(p, radius);
                unparameterised(p, radial)
            }
            _ => self.surface_at(p, part),
        }
    }

    /// The change of the unit normal for a small step `dp` along the surface
    /// at `p` (object space): dp/r on a sphere, its radial part over r on a
    /// cylinder's side, zero on flat parts. Used for reflected and refracted
    /// ray differentials (pbrt-v3 §10.1.3).
    pub fn normal_differential(&self, p: Vec3A, part: ShapePart, dp: Vec3A) -> Vec3A {
        match *self {
            Shape::Sphere { radius } => {
                let n = p.normalize_or_zero();
                (dp - n * n.dot(dp)) / radius
            }
            Shape::Cylinder { radius, .. } if part == CYLINDER_SIDE => {
                let radial = Vec3A::new(p.x, 0.0, p.z).normalize_or_zero();
                (Vec3A::new(dp.x, 0.0, dp.z) - radial * radial.dot(dp)) / radius
            }
            _ => Vec3A::ZERO,
        }
    }

    /// Object-space axis-aligned bounds; `None` for the infinite plane.
    pub fn bounds(&self) -> Option<(Vec3A, Vec3A)> {
        match *self {
            Shape::Sphere { radius } => Some((Vec3A::splat(-radius), Vec3A::splat(radius))),
            Shape::Plane => None,
            Shape::Disc { radius } => Some((
                Vec3A::new(-radius, 0.0, -radius),
                Vec3A::new(radius, 0.0, radius),
            )),
            Shape::Cuboid { half_size } => Some((-Vec3A::from(half_size), half_size.into())),
            Shape::Cylinder { radius, height, .. } => {
                let half = Vec3A::new(radius, height * 0.5, radius);
                Some((-half, half))
            }
            Shape::Mesh(ref mesh_shape) => {
                let bounds = mesh_shape.mesh.bounds();
                Some((bounds.min.into(), bounds.max.into()))
            }
        }
    }
}

/// Ray–sphere: |o + t d|² = r², solved with the cancellation-free pair of
/// roots q/a and c/q (Numerical Recipes §5.6). The discriminant is taken
/// as a (r² − |f|²), f = o − (o·d / d·d) d the ray's closest approach to
/// the centre (Haines et al., *Ray Tracing Gems* ch. 7): the textbook
/// b² − 4ac cancels catastrophically when |o| ≫ r (a shadow ray from a
/// ground point 10⁴ radii away misses the sphere it passes through).
fn intersect_sphere(ray: &Ray, radius: f32, t_min: f32, t_max: f32) -> Option<f32> {
    let a = ray.direction.length_squared();
    let half_b = ray.origin.dot(ray.direction);
    let c = ray.origin.length_squared() - radius * radius;
    let closest_approach = ray.origin - ray.direction * (half_b / a);
    let discriminant = a * (radius * radius - closest_approach.length_squared());
    if discriminant < 0.0 || a == 0.0 {
        return None;
    }
    let q = -(half_b + discriminant.sqrt().copysign(half_b));
    let (mut t0, mut t1) = (q / a, if q != 0.0 { c / q } else { q / a });
    if t0 > t1 {
        std::mem::swap(&mut t0, &mut t1);
    }
    [t0, t1].into_iter().find(|&t| t > t_min && t < t_max)
}

fn intersect_plane_y(ray: &Ray, t_min: f32, t_max: f32) -> Option<f32> {
    if ray.direction.y == 0.0 {
        return None;
    }
    let t = -ray.origin.y / ray.direction.y;
    (t > t_min && t < t_max).then_some(t)
}

/// Slab test (Kay & Kajiya). Part = face: 0/1/2 for +x/+y/+z, 3/4/5 for -x/-y/-z.
fn intersect_cuboid(
    ray: &Ray,
    half_size: Vec3A,
    t_min: f32,
    t_max: f32,
) -> Option<(f32, ShapePart)> {
    let inverse_direction = ray.direction.recip();
    let t_lower = (-half_size - ray.origin) * inverse_direction;
    let t_upper = (half_size - ray.origin) * inverse_direction;
    let t_near = t_lower.min(t_upper);
    let t_far = t_lower.max(t_upper);
    let (mut entry, mut entry_axis) = (f32::NEG_INFINITY, 0usize);
    let (mut exit, mut exit_axis) = (f32::INFINITY, 0usize);
    for axis in 0..3 {
        // A NaN slab (ray parallel to, and in the plane of, a face) is skipped.
        if t_near[axis] > entry {
            entry = t_near[axis];
            entry_axis = axis;
        }
        if t_far[axis] < exit {
            exit = t_far[axis];
            exit_axis = axis;
        }
    }
    if entry > exit {
        return None;
    }
    let face = |axis: usize, t: f32| -> ShapePart {
        let positive = ray.at(t)[axis] > 0.0;
        (axis + if positive { 0 } else { 3 }) as ShapePart
    };
    if entry > t_min && entry < t_max {
        Some((entry, face(entry_axis, entry)))
    } else if exit > t_min && exit < t_max {
        Some((exit, face(exit_axis, exit)))
    } else {
        None
    }
}

fn intersect_cylinder(
    ray: &Ray,
    radius: f32,
    height: f32,
    capped: bool,
    t_min: f32,
    t_max: f32,
) -> Option<(f32, ShapePart)> {
    let half_height = height * 0.5;
    let mut best: Option<(f32, ShapePart)> = None;
    let mut consider = |t: f32, part: ShapePart| {
        if t > t_min && t < t_max && best.is_none_or(|(best_t, _)| t < best_t) {
            best = Some((t, part));
        }
    };
    // Side: (ox + t dx)² + (oz + t dz)² = r², the sphere solver in 2D
    // (with its closest-approach discriminant).
    let a = ray.direction.x * ray.direction.x + ray.direction.z * ray.direction.z;
    let half_b = ray.origin.x * ray.direction.x + ray.origin.z * ray.direction.z;
    let c = ray.origin.x * ray.origin.x + ray.origin.z * ray.origin.z - radius * radius;
    let (closest_x, closest_z) = if a > 0.0 {
        (
            ray.origin.x - ray.direction.x * (half_b / a),
            ray.origin.z - ray.direction.z * (half_b / a),
        )
    } else {
        (ray.origin.x, ray.origin.z)
    };
    let discriminant = a * (radius * radius - (closest_x * closest_x + closest_z * closest_z));
    if a > 0.0 && discriminant >= 0.0 {
        let q = -(half_b + discriminant.sqrt().copysign(half_b));
        for t in [q / a, if q != 0.0 { c / q } else { q / a }] {
            if ray.at(t).y.abs() <= half_height {
                consider(t, CYLINDER_SIDE);
            }
        }
    }
    if capped && ray.direction.y != 0.0 {
        for (cap_y, part) in [(half_height, CYLINDER_TOP), (-half_height, CYLINDER_BOTTOM)] {
            let t = (cap_y - ray.origin.y) / ray.direction.y;
            let p = ray.at(t);
            if p.x * p.x + p.z * p.z <= radius * radius {
                consider(t, part);
            }
        }
    }
    best
}

/// Sphere parameterisation: φ = atan2(-z, x) ∈ [0, 2π), u = φ / 2π;
/// θ = π v from the south pole (v = 0) to the north pole (v = 1), so
/// p = r (sin θ cos φ, -cos θ, -sin θ sin φ) and dpdu × dpdv points out.
fn sphere_surface(p: Vec3A, radius: f32) -> LocalSurface {
    let (p, ng) = sphere_point(p, radius);
    let mut phi = (-p.z).atan2(p.x);
    if phi < 0.0 {
        phi += TAU;
    }
    let cos_theta = (-ng.y).clamp(-1.0, 1.0);
    let theta = cos_theta.acos();
    let sin_theta = theta.sin();
    let dpdu = Vec3A::new(p.z, 0.0, -p.x) * TAU;
    let dpdv = Vec3A::new(
        radius * cos_theta * phi.cos(),
        radius * sin_theta,
        -radius * cos_theta * phi.sin(),
    ) * PI;
    LocalSurface {
        p,
        ng,
        ns: ng,
        uv: Vec2::new(phi / TAU, theta / PI),
        dpdu,
        dpdv,
    }
}

/// A hit projected onto the sphere, and its outward normal.
#[inline(always)]
fn sphere_point(p: Vec3A, radius: f32) -> (Vec3A, Vec3A) {
    let ng = p.normalize_or(Vec3A::Y);
    (ng * radius, ng)
}

/// A hit projected onto the cylinder's side, and its outward normal.
#[inline(always)]
fn cylinder_side_point(p: Vec3A, radius: f32) -> (Vec3A, Vec3A) {
    let radial = Vec3A::new(p.x, 0.0, p.z).normalize_or(Vec3A::X);
    (
        Vec3A::new(radial.x * radius, p.y, radial.z * radius),
        radial,
    )
}

/// Per-face tangent axes (u, v) with u × v = the face normal.
fn cuboid_face_axes(face: ShapePart) -> (Vec3A, Vec3A, Vec3A) {
    match face {
        0 => (Vec3A::X, Vec3A::NEG_Z, Vec3A::Y),
        1 => (Vec3A::Y, Vec3A::X, Vec3A::NEG_Z),
        2 => (Vec3A::Z, Vec3A::X, Vec3A::Y),
        3 => (Vec3A::NEG_X, Vec3A::Z, Vec3A::Y),
        4 => (Vec3A::NEG_Y, Vec3A::X, Vec3A::Z),
        _ => (Vec3A::NEG_Z, Vec3A::NEG_X, Vec3A::Y),
    }
}

fn cuboid_surface(p: Vec3A, half_size: Vec3A, face: ShapePart) -> LocalSurface {
    let (ng, axis_u, axis_v) = cuboid_face_axes(face);
    // Project the hit onto its face (o + t d is off by the rounding of t,
    // which grows with the ray origin's distance), as the plane does.
    let axis = (face % 3) as usize;
    let mut p = p;
    p[axis] = half_size[axis].copysign(ng[axis]);
    let extent_u = axis_u.abs().dot(half_size);
    let extent_v = axis_v.abs().dot(half_size);
    LocalSurface {
        p,
        ng,
        ns: ng,
        uv: Vec2::new(
            0.5 + p.dot(axis_u) / (2.0 * extent_u),
            0.5 + p.dot(axis_v) / (2.0 * extent_v),
        ),
        dpdu: axis_u * (2.0 * extent_u),
        dpdv: axis_v * (2.0 * extent_v),
    }
}

/// Cylinder side: φ as on the sphere, v = (y + h/2) / h; caps as discs.
fn cylinder_surface(p: Vec3A, radius: f32, height: f32, part: ShapePart) -> LocalSurface {
    match part {
        CYLINDER_SIDE => {
            let (p, radial) = cylinder_side_point(p, radius);
            let mut phi = (-p.z).atan2(p.x);
            if phi < 0.0 {
                phi += TAU;
            }
            LocalSurface {
                p,
                ng: radial,
                ns: radial,
                uv: Vec2::new(phi / TAU, p.y / height + 0.5),
                dpdu: Vec3A::new(p.z, 0.0, -p.x) * TAU,
                dpdv: Vec3A::Y * height,
            }
        }
        CYLINDER_TOP => LocalSurface {
            // Projected onto the cap plane, like the side onto its radius.
            p: Vec3A::new(p.x, height * 0.5, p.z),
            ng: Vec3A::Y,
            ns: Vec3A::Y,
            uv: Vec2::new(0.5 + p.x / (2.0 * radius), 0.5 - p.z / (2.0 * radius)),
            dpdu: Vec3A::X * (2.0 * radius),
            dpdv: Vec3A::NEG_Z * (2.0 * radius),
        },
        _ => LocalSurface {
            p: Vec3A::new(p.x, -height * 0.5, p.z),
            ng: Vec3A::NEG_Y,
            ns: Vec3A::NEG_Y,
            uv: Vec2::new(0.5 + p.x / (2.0 * radius), 0.5 + p.z / (2.0 * radius)),
            dpdu: Vec3A::X * (2.0 * radius),
            dpdv: Vec3A::Z * (2.0 * radius),
        },
    }
}

/// A shape placed in the world: `world_from_object` maps object space to
/// the render frame (world space relative to the frame origin,
/// `geometry::frame`; the world itself for an object as the scene holds
/// it); normals go through the inverse transpose. Where the object is,
/// exactly, is `world_position` (f64): `in_frame` rounds it into a frame.
#[derive(Clone, Debug)]
pub struct SceneObject {
    pub shape: Shape,
    pub material_index: usize,
    /// The exact world position of the object-space origin: the
    /// translation of the world placement, of which `world_from_object`
    /// holds the f32 rounding relative to a frame origin.
    pub world_position: DVec3,
    pub world_from_object: Affine3A,
    pub object_from_world: Affine3A,
    /// Inverse transpose of the linear part, for normals.
    pub normal_from_object: Mat3A,
    /// The object's centroid in object space (the origin for analytic shapes).
    pub centroid_object: Vec3A,
    /// The largest object-space coordinate magnitude of a mesh's vertices
    /// (0 for analytic shapes): a mesh hit point is interpolated from its
    /// triangle's corners, so its rounding error scales with them, not
    /// with the point (pbrt-v3 §3.9.4).
    pub vertex_magnitude: f32,
    /// What [`SceneObject::ray_offset`] needs of the placement, formed
    /// once per placement instead of per hit.
    offset_terms: RayOffsetTerms,
}

/// The per-placement parts of [`SceneObject::ray_offset`]'s bound: |M|,
/// |t| and the facet clearance vector, each the same f32 operations the
/// bound would run per hit, so the offset is the same to the bit.
#[derive(Clone, Copy, Debug)]
struct RayOffsetTerms {
    absolute_linear: Mat3A,
    absolute_translation: Vec3A,
    facet_clearance: Vec3A,
}

impl RayOffsetTerms {
    fn new(world_from_object: &Affine3A, vertex_magnitude: f32) -> Self {
        let linear = world_from_object.matrix3;
        let absolute_linear = Mat3A::from_cols(
            linear.x_axis.abs(),
            linear.y_axis.abs(),
            linear.z_axis.abs(),
        );
        Self {
            absolute_linear,
            absolute_translation: world_from_object.translation.abs(),
            facet_clearance: absolute_linear * Vec3A::splat(1e-4 * vertex_magnitude),
        }
    }
}

impl SceneObject {
    /// An object placed by an f32 transform (its world position is that
    /// transform's translation, exactly).
    pub fn new(shape: Shape, material_index: usize, world_from_object: Affine3A) -> Self {
        let world_position = world_from_object.translation.as_dvec3();
        Self::placed(
            shape,
            material_index,
            world_from_object.matrix3,
            world_position,
        )
    }

    /// An object turned and scaled by `linear` with its origin at the exact
    /// world point `world_position` (held as the scene holds it: the frame
    /// is the world, so `world_from_object` is absolute, rounded to f32).
    pub fn placed(
        shape: Shape,
        material_index: usize,
        linear: Mat3A,
        world_position: DVec3,
    ) -> Self {
        let world_from_object = Affine3A {
            matrix3: linear,
            translation: relative_to(world_position, DVec3::ZERO),
        };
        let object_from_world = world_from_object.inverse();
        let vertex_magnitude = match &shape {
            Shape::Mesh(mesh_shape) => {
                let bounds = mesh_shape.mesh.bounds();
                bounds.min.abs().max(bounds.max.abs()).max_element()
            }
            _ => 0.0,
        };
        let vertex_magnitude = if vertex_magnitude.is_finite() {
            vertex_magnitude
        } else {
            0.0
        };
        Self {
            shape,
            material_index,
            world_position,
            world_from_object,
            object_from_world,
            normal_from_object: object_from_world.matrix3.transpose(),
            centroid_object: Vec3A::ZERO,
            vertex_magnitude,
            offset_terms: RayOffsetTerms::new(&world_from_object, vertex_magnitude),
        }
    }

    /// This object in the render frame whose origin is `origin`: its
    /// placement relative to the origin formed in f64 and rounded to f32
    /// once (the linear part is the object's own, whatever the frame).
    pub fn in_frame(&self, origin: DVec3) -> SceneObject {
        let world_from_object = Affine3A {
            matrix3: self.world_from_object.matrix3,
            translation: relative_to(self.world_position, origin),
        };
        SceneObject {
            world_from_object,
            object_from_world: world_from_object.inverse(),
            offset_terms: RayOffsetTerms::new(&world_from_object, self.vertex_magnitude),
            ..self.clone()
        }
    }

    /// The exact (f64) map from object space to world space.
    pub fn world_placement(&self) -> DAffine3 {
        DAffine3 {
            matrix3: self.world_from_object.matrix3.as_dmat3(),
            translation: self.world_position,
        }
    }

    /// How far a secondary ray leaving the surface point `p_object` must
    /// start off the surface, measured along the unit world geometric
    /// normal `ng_world`, so that rounding cannot put its origin on the
    /// wrong side (pbrt-v3 §3.9.5, `OffsetRayOrigin`).
    ///
    /// The bound adds up, per world axis: the object-space error of the
    /// hit point (γ₇ of its coordinates, or of the mesh's vertices: the
    /// analytic shapes project their hits onto the surface, meshes
    /// interpolate corners), the transform to world space
    /// (γ₃ (|M| |p| + |t|), pbrt-v3 eq. 3.11), and once more γ₃ of the
    /// world point for the way back into object space when the next ray is
    /// intersected; then takes its component along the normal
    /// (|n| · error). It is a few ulps of the point's coordinates (γ₃ is
    /// 1.5 ulp per trip): 1e-6 at a unit sphere at the origin, ~0.5 at 1e6,
    /// and 0 across an axis-aligned plane whose height is exact.
    #[inline]
    pub fn ray_offset(&self, p_object: Vec3A, ng_world: Vec3A) -> f32 {
        let object_error = p_object.abs().max(Vec3A::splat(self.vertex_magnitude)) * gamma(7.0);
        let RayOffsetTerms {
            absolute_linear,
            absolute_translation: translation,
            facet_clearance,
        } = self.offset_terms;
        let p_world_magnitude = absolute_linear * p_object.abs() + translation;
        // Once γ₃ for world_from_object, once for object_from_world.
        let world_error = p_world_magnitude * (2.0 * gamma(3.0))
            + absolute_linear * object_error * (1.0 + gamma(3.0));
        let offset = ng_world.abs().dot(world_error);
        // Smooth-shaded meshes: where the interpolated normal sees a light
        // that the facet does not (the shadow terminator), a shadow ray must
        // clear its own facet. 1e-4 of the mesh's own size does, as the
        // tracer's old 1e-4 |P| offset did near the origin, but it does not
        // grow with the distance from the origin.
        let facet_clearance = ng_world.abs().dot(facet_clearance);
        let offset = offset.max(facet_clearance);
        if offset.is_finite() { offset } else { 0.0 }
    }
}

/// The nearest hit of a world ray on one object.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectHit {
    pub t: f32,
    pub part: ShapePart,
    /// The hit point in object space, as found on the object-space ray.
    pub p_object: Vec3A,
    /// The triangle and barycentrics, for mesh objects.
    pub mesh_hit: Option<MeshHit>,
}

impl SceneObject {
    pub fn intersect(&self, world_ray: &Ray, t_min: f32, t_max: f32) -> Option<ObjectHit> {
        let object_ray = world_ray.transformed(&self.object_from_world);
        if let Shape::Mesh(mesh_shape) = &self.shape {
            return mesh_shape
                .bvh()
                .intersect(
                    &mesh_shape.mesh,
                    object_ray.origin.into(),
                    object_ray.direction.into(),
                    t_min,
                    t_max,
                )
                .map(|hit| ObjectHit {
                    t: hit.t,
                    part: 0,
                    p_object: object_ray.at(hit.t),
                    mesh_hit: Some(hit),
                });
        }
        self.shape
            .intersect(&object_ray, t_min, t_max)
            .map(|(t, part)| ObjectHit {
                t,
                part,
                p_object: object_ray.at(t),
                mesh_hit: None,
            })
    }

    /// Whether the object blocks the ray before `t_max` (shadow rays).
    pub fn occludes(&self, world_ray: &Ray, t_min: f32, t_max: f32) -> bool {
        if let Shape::Mesh(mesh_shape) = &self.shape {
            let object_ray = world_ray.transformed(&self.object_from_world);
            return mesh_shape.bvh().occluded(
                &mesh_shape.mesh,
                object_ray.origin.into(),
                object_ray.direction.into(),
                t_min,
                t_max,
            );
        }
        self.intersect(world_ray, t_min, t_max).is_some()
    }

    /// The local surface at a hit found by `intersect`.
    pub fn surface_at(&self, hit: &ObjectHit) -> LocalSurface {
        self.surface_with(hit, true)
    }

    /// [`SceneObject::surface_at`]; without `parameterised`, an analytic
    /// shape may leave uv, dP/du and dP/dv zero ([`Shape::surface_point`]).
    #[inline]
    pub fn surface_with(&self, hit: &ObjectHit, parameterised: bool) -> LocalSurface {
        match (&self.shape, &hit.mesh_hit) {
            (Shape::Mesh(mesh_shape), Some(mesh_hit)) => {
                let surface = mesh_shape.mesh.surface_at(mesh_hit);
                LocalSurface {
                    p: surface.p.into(),
                    ng: surface.ng.into(),
                    ns: surface.ns.into(),
                    uv: surface.uv,
                    dpdu: surface.dpdu.into(),
                    dpdv: surface.dpdv.into(),
                }
            }
            _ if parameterised => self.shape.surface_at(hit.p_object, hit.part),
            _ => self.shape.surface_point(hit.p_object, hit.part),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all_shapes() -> Vec<Shape> {
        vec![
            Shape::Sphere { radius: 1.5 },
            Shape::Plane,
            Shape::Disc { radius: 2.0 },
            Shape::Cuboid {
                half_size: Vec3::new(0.5, 1.0, 2.0),
            },
            Shape::Cylinder {
                radius: 0.7,
                height: 2.0,
                capped: true,
            },
        ]
    }

    /// Rays from a ring of origins towards the origin; every hit must lie on
    /// the surface, and dpdu × dpdv must point along the outward normal.
    #[test]
    fn hits_have_outward_consistent_frames() {
        let mut checked = 0;
        for shape in all_shapes() {
            for i in 0..200 {
                let a = i as f32 * 0.618_034 * TAU;
                let b = (i as f32 / 200.0) * PI;
                let origin = Vec3A::new(a.cos() * b.sin(), b.cos(), a.sin() * b.sin()) * 6.0;
                let target = Vec3A::new((i % 7) as f32 * 0.05, 0.1, (i % 5) as f32 * -0.04);
                let ray = Ray::new(origin, (target - origin).normalize());
                let Some((t, part)) = shape.intersect(&ray, 1e-4, f32::INFINITY) else {
                    continue;
                };
                let surface = shape.surface_at(ray.at(t), part);
                assert!((surface.p - ray.at(t)).length() < 1e-3, "{shape:?}");
                let cross = surface.dpdu.cross(surface.dpdv);
                if cross.length() > 1e-3 {
                    assert!(
                        cross.normalize().dot(surface.ng) > 0.99,
                        "{shape:?} part {part}: {cross:?} vs {:?}",
                        surface.ng
                    );
                }
                // A closed shape is hit from outside, so the ray meets the
                // outward normal head-on; a plane or disc also from below.
                let one_sided = matches!(shape, Shape::Plane | Shape::Disc { .. });
                if !one_sided || origin.y > 0.0 {
                    assert!(ray.direction.dot(surface.ng) < 0.0, "{shape:?}");
                }
                checked += 1;
            }
        }
        assert!(checked > 500, "only {checked} hits checked");
    }

    /// The derivatives must be the derivatives: a small step in u moves P
    /// by dpdu·du (checked on the sphere by finite differences of uv).
    #[test]
    fn sphere_dpdu_matches_finite_difference() {
        let radius = 2.0;
        let p0 = Vec3A::new(1.0, 0.5, -1.2).normalize() * radius;
        let s0 = sphere_surface(p0, radius);
        let step = 1e-3;
        let p1 = p0 + s0.dpdu * step;
        let s1 = sphere_surface(p1, radius);
        assert!((s1.uv.x - s0.uv.x - step).abs() < 1e-4);
        assert!((s1.uv.y - s0.uv.y).abs() < 1e-4);
        let p2 = p0 + s0.dpdv * step;
        let s2 = sphere_surface(p2, radius);
        assert!((s2.uv.y - s0.uv.y - step).abs() < 1e-4);
    }

    /// `surface_point` is `surface_at` without the costly parameterisation:
    /// the same P and normals to the bit on every shape and part.
    #[test]
    fn surface_point_keeps_surface_ats_point_and_normals() {
        for shape in all_shapes() {
            for i in 0..200 {
                let a = i as f32 * 0.618_034 * TAU;
                let origin = Vec3A::new(a.cos() * 5.0, (i % 9) as f32 - 4.0, a.sin() * 5.0);
                let ray = Ray::new(origin, (Vec3A::new(0.1, 0.05, -0.07) - origin).normalize());
                let Some((t, part)) = shape.intersect(&ray, 1e-4, f32::INFINITY) else {
                    continue;
                };
                let full = shape.surface_at(ray.at(t), part);
                let point = shape.surface_point(ray.at(t), part);
                assert_eq!(
                    (point.p, point.ng, point.ns),
                    (full.p, full.ng, full.ns),
                    "{shape:?} part {part}"
                );
            }
        }
    }

    #[test]
    fn ray_from_inside_cuboid_hits_exit_face() {
        let shape = Shape::Cuboid {
            half_size: Vec3::ONE,
        };
        let ray = Ray::new(Vec3A::ZERO, Vec3A::X);
        let (t, part) = shape.intersect(&ray, 1e-4, f32::INFINITY).unwrap();
        assert!((t - 1.0).abs() < 1e-6);
        assert_eq!(part, 0);
    }

    #[test]
    fn transformed_object_hit_uses_world_t() {
        let object = SceneObject::new(
            Shape::Sphere { radius: 1.0 },
            0,
            Affine3A::from_scale_rotation_translation(
                Vec3::splat(2.0),
                glam::Quat::IDENTITY,
                Vec3::new(0.0, 0.0, -10.0),
            ),
        );
        let hit = object
            .intersect(&Ray::new(Vec3A::ZERO, Vec3A::NEG_Z), 1e-4, f32::INFINITY)
            .unwrap();
        assert!((hit.t - 8.0).abs() < 1e-5);
    }
}
