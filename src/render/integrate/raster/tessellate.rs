//! Tessellation: every object as triangles in its own object space.

use crate::render::geometry::camera::CameraDesc;
use crate::render::geometry::frame::relative_to;
use crate::render::geometry::mesh::{MeshHit, TriangleMesh};
use crate::render::geometry::shape::{LocalSurface, SceneObject, Shape, ShapePart};
use glam::{DVec3, Vec2, Vec3, Vec3A};
use std::f32::consts::PI;

/// Largest chord error (sagitta) allowed in a tessellated silhouette, in
/// pixels; it sets the angular resolution of spheres, cylinders and discs.
pub(super) const SILHOUETTE_TOLERANCE_PIXELS: f32 = 0.1;

/// An object's triangles in its own object space, and in world space.
pub(super) struct RasterMesh {
    pub(super) positions_object: Vec<Vec3A>,
    pub(super) positions_world: Vec<Vec3A>,
    pub(super) triangles: Vec<[u32; 3]>,
    /// The analytic shape part each triangle lies on (cuboid face,
    /// cylinder side or cap), for the shape's surface function.
    pub(super) parts: Vec<ShapePart>,
    /// Each triangle's corner uvs in the shape's own parameterisation, u
    /// unwrapped across a seam, for the quad derivatives.
    pub(super) corner_uvs: Vec<[Vec2; 3]>,
    pub(super) periodic_side: bool,
}

/// The mesh module's z-up object space to the scene shapes' y-up one:
/// (x, y, z) ↦ (x, z, −y), a rotation of −90° about x.
pub(super) fn y_up_from_z_up(p: Vec3) -> Vec3A {
    Vec3A::new(p.x, p.z, -p.y)
}

/// (x, y, z) ↦ (x, −z, y): the +90° rotation about x, which turns a z-up
/// disc facing +z into one facing −y (a cylinder's bottom cap).
pub(super) fn y_down_from_z_up(p: Vec3) -> Vec3A {
    Vec3A::new(p.x, -p.z, p.y)
}

impl RasterMesh {
    pub(super) fn tessellate(
        object: &SceneObject,
        camera: &CameraDesc,
        frame_origin: DVec3,
        image_height: u32,
    ) -> RasterMesh {
        let segments = angular_segments(object, camera, frame_origin, image_height);
        let mut mesh = RasterMesh {
            positions_object: Vec::new(),
            positions_world: Vec::new(),
            triangles: Vec::new(),
            parts: Vec::new(),
            corner_uvs: Vec::new(),
            periodic_side: false,
        };
        match &object.shape {
            Shape::Sphere { radius } => {
                let sphere = TriangleMesh::sphere(segments / 2, segments);
                let radius = radius * area_preserving_scale(segments);
                mesh.append(&sphere, |p| y_up_from_z_up(p) * radius, 0);
                mesh.periodic_side = true;
            }
            Shape::Plane => {
                let camera_object = object
                    .object_from_world
                    .transform_point3a(relative_to(camera.look_from, frame_origin));
                mesh.append_plane_rings(Vec2::new(camera_object.x, camera_object.z));
            }
            Shape::Disc { radius } => {
                let disc =
                    TriangleMesh::disc(radius * area_preserving_scale(segments), segments, 1);
                mesh.append(&disc, y_up_from_z_up, 0);
            }
            Shape::Cuboid { half_size } => {
                let cube = TriangleMesh::cuboid(Vec3::ONE);
                let half_size = Vec3A::from(*half_size);
                mesh.append(&cube, |p| y_up_from_z_up(p) * half_size, 0);
                // Part = face: 0/1/2 for +x/+y/+z, 3/4/5 for −x/−y/−z (shape.rs).
                for (triangle, part) in mesh.triangles.iter().zip(mesh.parts.iter_mut()) {
                    let [a, b, c] = triangle.map(|i| mesh.positions_object[i as usize]);
                    let normal = (b - a).cross(c - a);
                    let axis = normal.abs().max_position();
                    *part = (axis + if normal[axis] > 0.0 { 0 } else { 3 }) as ShapePart;
                }
            }
            Shape::Cylinder {
                radius,
                height,
                capped,
            } => {
                let half_height = height * 0.5;
                let radius = radius * area_preserving_scale(segments);
                let side = TriangleMesh::cylinder(radius, -half_height, half_height, segments, 1);
                mesh.append(&side, y_up_from_z_up, 0);
                if *capped {
                    // Parts 1 and 2 are the top and bottom caps (shape.rs).
                    let cap = TriangleMesh::disc(radius, segments, 1);
                    mesh.append(
                        &cap,
                        |p| y_up_from_z_up(p) + Vec3A::new(0.0, half_height, 0.0),
                        1,
                    );
                    mesh.append(
                        &cap,
                        |p| y_down_from_z_up(p) - Vec3A::new(0.0, half_height, 0.0),
                        2,
                    );
                }
                mesh.periodic_side = true;
            }
            Shape::Mesh(mesh_shape) => {
                mesh.append(&mesh_shape.mesh, Vec3A::from, 0);
            }
        }
        mesh.corner_uvs = (0..mesh.triangles.len())
            .map(|triangle| mesh.corner_uvs_of(object, triangle))
            .collect();
        mesh.positions_world = mesh
            .positions_object
            .iter()
            .map(|&p| object.world_from_object.transform_point3a(p))
            .collect();
        mesh
    }

    pub(super) fn append(
        &mut self,
        source: &TriangleMesh,
        map: impl Fn(Vec3) -> Vec3A,
        part: ShapePart,
    ) {
        let base = self.positions_object.len() as u32;
        self.positions_object
            .extend(source.positions.iter().map(|&p| map(p)));
        self.triangles
            .extend(source.indices.iter().map(|t| t.map(|i| i + base)));
        self.parts
            .extend(std::iter::repeat_n(part, source.indices.len()));
    }

    /// The plane y = 0 as a 16 × 16 grid of half-extent 16 around `centre`
    /// (the camera's foot), then rings of eight quads out to 8× the previous
    /// extent, to 8192: each vertex is within a factor 8 of the distance of
    /// the points it helps interpolate, so f32 barycentric interpolation
    /// loses no more than a few ulps of the local scale, and the far edge
    /// sits well under a pixel below the horizon.
    pub(super) fn append_plane_rings(&mut self, centre: Vec2) {
        let quad = |min: Vec2, max: Vec2, mesh: &mut RasterMesh| {
            let base = mesh.positions_object.len() as u32;
            for (x, z) in [
                (min.x, max.y),
                (max.x, max.y),
                (max.x, min.y),
                (min.x, min.y),
            ] {
                mesh.positions_object
                    .push(Vec3A::new(centre.x + x, 0.0, centre.y + z));
            }
            mesh.triangles.push([base, base + 1, base + 2]);
            mesh.triangles.push([base, base + 2, base + 3]);
            mesh.parts.extend([0, 0]);
        };
        let inner_extent = 16.0;
        let inner_cells = 16;
        let cell = 2.0 * inner_extent / inner_cells as f32;
        for row in 0..inner_cells {
            for column in 0..inner_cells {
                let min = Vec2::new(
                    -inner_extent + column as f32 * cell,
                    -inner_extent + row as f32 * cell,
                );
                quad(min, min + Vec2::splat(cell), self);
            }
        }
        let mut extent = inner_extent;
        while extent < 8192.0 {
            let outer = extent * 8.0;
            let edges = [-outer, -extent, extent, outer];
            for row in 0..3 {
                for column in 0..3 {
                    if row == 1 && column == 1 {
                        continue;
                    }
                    quad(
                        Vec2::new(edges[column], edges[row]),
                        Vec2::new(edges[column + 1], edges[row + 1]),
                        self,
                    );
                }
            }
            extent = outer;
        }
    }

    /// The corner uvs of a triangle as the shape parameterises it. On the
    /// side of a sphere or cylinder u is periodic: each corner's u is taken
    /// nearest the triangle centroid's (a corner at a pole, where u is
    /// undefined, takes the centroid's).
    pub(super) fn corner_uvs_of(&self, object: &SceneObject, triangle: usize) -> [Vec2; 3] {
        let corners = self.triangles[triangle];
        if let Shape::Mesh(mesh_shape) = &object.shape {
            return match &mesh_shape.mesh.uvs {
                Some(uvs) => corners.map(|i| uvs[i as usize]),
                None => [Vec2::ZERO, Vec2::X, Vec2::ONE],
            };
        }
        let part = self.parts[triangle];
        let positions = corners.map(|i| self.positions_object[i as usize]);
        let mut uvs = positions.map(|p| object.shape.surface_at(p, part).uv);
        if self.periodic_side && part == 0 {
            let centroid = (positions[0] + positions[1] + positions[2]) / 3.0;
            let centroid_u = object.shape.surface_at(centroid, part).uv.x;
            for (uv, p) in uvs.iter_mut().zip(positions) {
                if p.x.hypot(p.z) < 1e-6 * p.length().max(1.0) {
                    uv.x = centroid_u;
                } else {
                    uv.x += (centroid_u - uv.x).round();
                }
            }
        }
        uvs
    }

    /// A triangle's corner positions (object space) and uvs.
    #[inline]
    pub(super) fn corners(&self, triangle: usize) -> TriangleCorners {
        // Indexed by hand: `array::map` here was not inlined (≈ 140
        // instructions a camera sample through `try_map` and its closures).
        let [a, b, c] = self.triangles[triangle];
        let positions = &self.positions_object;
        TriangleCorners {
            positions: [
                positions[a as usize],
                positions[b as usize],
                positions[c as usize],
            ],
            uvs: self.corner_uvs[triangle],
        }
    }

    /// The local surface at barycentrics (b0, b1, b2) of a triangle, whose
    /// interpolated object-space point is `point`; without `parameterised`,
    /// an analytic shape leaves uv, dP/du and dP/dv zero
    /// ([`Shape::surface_point`]: the same P and normals).
    #[inline]
    pub(super) fn surface(
        &self,
        object: &SceneObject,
        triangle: usize,
        barycentric: Vec3A,
        point: Vec3A,
        parameterised: bool,
    ) -> LocalSurface {
        if let Shape::Mesh(mesh_shape) = &object.shape {
            let surface = mesh_shape.mesh.surface_at(&MeshHit {
                t: 0.0,
                triangle: triangle as u32,
                b1: barycentric.y,
                b2: barycentric.z,
            });
            return LocalSurface {
                p: surface.p.into(),
                ng: surface.ng.into(),
                ns: surface.ns.into(),
                uv: surface.uv,
                dpdu: surface.dpdu.into(),
                dpdv: surface.dpdv.into(),
            };
        }
        // The shape's own surface function projects the point back onto the
        // true surface (a sphere's radius, a cylinder's side) and
        // parameterises it.
        let part = self.parts[triangle];
        if parameterised {
            object.shape.surface_at(point, part)
        } else {
            object.shape.surface_point(point, part)
        }
    }
}

/// A triangle's corners, for interpolating at barycentrics.
#[derive(Clone, Copy, Debug)]
pub(super) struct TriangleCorners {
    positions: [Vec3A; 3],
    uvs: [Vec2; 3],
}

impl TriangleCorners {
    /// The interpolated (tessellated, not projected) object-space point and
    /// corner uv at barycentrics. Linear, so a difference of barycentrics
    /// gives the difference of the points and uvs.
    #[inline]
    pub(super) fn point_and_uv(&self, barycentric: Vec3A) -> (Vec3A, Vec2) {
        let [uv_a, uv_b, uv_c] = self.uvs;
        (
            self.point(barycentric),
            uv_a * barycentric.x + uv_b * barycentric.y + uv_c * barycentric.z,
        )
    }

    /// The interpolated object-space point alone.
    #[inline]
    pub(super) fn point(&self, barycentric: Vec3A) -> Vec3A {
        let [a, b, c] = self.positions;
        a * barycentric.x + b * barycentric.y + c * barycentric.z
    }
}

/// The radial scale that gives a regular n-gon the area of its circle:
/// the inscribed n-gon has (n / 2π) sin(2π / n) of it, so scaling by the
/// inverse square root makes silhouettes straddle the true outline and the
/// covered area unbiased. Shading is unaffected: the shape's surface
/// function projects every point back onto the true surface.
pub(super) fn area_preserving_scale(segments: u32) -> f32 {
    let angle = std::f32::consts::TAU / segments as f32;
    (angle / angle.sin()).sqrt()
}

/// Angular segments for a shape of revolution so that its silhouette's
/// chord error stays under SILHOUETTE_TOLERANCE_PIXELS: a chord of a circle
/// of radius r cut into n segments misses it by the sagitta
/// r (1 − cos(π/n)) ≈ r π² / (2 n²), so n ≥ π sqrt(r / (2 tolerance)).
pub(super) fn angular_segments(
    object: &SceneObject,
    camera: &CameraDesc,
    frame_origin: DVec3,
    image_height: u32,
) -> u32 {
    let Some((low, high)) = object.shape.bounds() else {
        return 64;
    };
    let mut world_low = Vec3A::splat(f32::INFINITY);
    let mut world_high = Vec3A::splat(f32::NEG_INFINITY);
    for corner in 0..8 {
        let p = Vec3A::new(
            if corner & 1 == 0 { low.x } else { high.x },
            if corner & 2 == 0 { low.y } else { high.y },
            if corner & 4 == 0 { low.z } else { high.z },
        );
        let world = object.world_from_object.transform_point3a(p);
        world_low = world_low.min(world);
        world_high = world_high.max(world);
    }
    let centre = (world_low + world_high) * 0.5;
    let radius = (world_high - world_low).length() * 0.5;
    let distance = (centre - relative_to(camera.look_from, frame_origin)).length() - radius;
    let focal_pixels =
        image_height as f32 * 0.5 / (camera.vertical_fov_degrees.to_radians() * 0.5).tan();
    let radius_pixels = radius * focal_pixels / distance.max(radius * 0.05).max(1e-6);
    let segments = PI * (radius_pixels / (2.0 * SILHOUETTE_TOLERANCE_PIXELS)).sqrt();
    if segments.is_finite() {
        (segments.ceil() as u32).clamp(16, 1024)
    } else {
        1024
    }
}
