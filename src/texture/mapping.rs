//! Two-part texture mapping (Watt §8.1.2, after Bier and Sloan 1986).
//!
//! A 2D texture `T(u, v)` is first wrapped onto a simple **intermediate
//! surface** — a plane, the curved side of a cylinder, the faces of a cube or
//! a sphere — by the **S mapping**, and the intermediate surface is then
//! related to the object by the **O mapping**: the intermediate point for an
//! object point is where one of four lines meets the intermediate surface:
//!
//! 1. [`OMapping::ReflectedRay`]: the reflected view ray (this is environment
//!    mapping, §8.6);
//! 2. [`OMapping::SurfaceNormal`]: the object's surface normal;
//! 3. [`OMapping::Centroid`]: the line from the object centroid through the
//!    point ("shrink-wrap" with a cylinder or sphere);
//! 4. [`OMapping::IntermediateNormal`]: the line through the point along the
//!    intermediate surface's own normal (for a plane, the slide projector).
//!
//! Watt's worked shrink-wrap formula, `(θ, h) = (tan⁻¹(y_w/x_w), z_w)`,
//! joins the point to the cylinder's axis *at the point's own height*; that
//! is exactly mapping 4 on a cylinder. Mapping 3 instead joins it to one
//! fixed centroid, so h changes along the line too.
//!
//! [`two_part_map`] runs any of the 16 combinations; [`two_part_map_with_derivatives`]
//! adds the screen-space uv derivatives that mip-mapping needs.
//!
//! # Conventions
//!
//! * Texture space: `(u, v)` with (0, 0) at the top-left of an image, u to
//!   the right, v down (image row order). A plane or cylinder tiles the
//!   texture beyond [0, 1]; the sampler's wrap mode decides what that means.
//! * Plane: `u = x/scale_u`, `v = y/scale_v` for the local coordinates
//!   (x, y) of the point in the plane's frame; the plane is local z = 0.
//! * Cylinder (Watt's S mapping, §8.1.2): `u = (r/c)(θ − θ₀)`,
//!   `v = (h − h₀)/d`, with θ the angle about the frame's w axis measured
//!   from its u axis and wrapped so that `θ − θ₀ ∈ [0, 2π)`, h the height
//!   along w. Only the curved side is a surface; it is infinitely long. With
//!   a positive `d`, v grows upwards, so an image appears upside down
//!   (image rows go down); give `d` a negative value to stand it upright.
//! * Sphere: longitude θ about w from the u axis, `u = θ/2π ∈ [0, 1)`;
//!   polar angle φ from +w, `v = φ/π ∈ [0, 1]` (v = 0 at the +w pole).
//! * Cube: the faces in order +X, −X, +Y, −Y, +Z, −Z (of the frame), each
//!   with the face (s, t) convention of OpenGL cube maps (which includes
//!   Watt's §8.6.1 example, `u = x + 0.5, v = −z + 0.5`, as the −Y face),
//!   packed into one texture as a 3 × 2 atlas: face `f` occupies column
//!   `f % 3`, row `f / 3`, so `uv = ((f % 3 + s)/3, (f / 3 + t)/2)`.
//!
//! # Which intersection, and what happens when there is none
//!
//! The reflected view ray (mapping 1) is a ray: only intersections in front
//! of the point count, the nearest one. The normal and centroid lines
//! (mappings 2 and 3) prefer the nearest intersection in front of the point
//! (along the normal, or away from the centroid) and fall back to the nearest
//! one behind it. When the line does not meet the surface at all — a ray
//! parallel to the plane, a ray missing a sphere or cylinder, a line parallel
//! to the cylinder's axis, a zero-length direction — the result is the point
//! given by mapping 4 for the same object point, with `valid = false`.
//!
//! Mapping 4's own singular points: a point on the cylinder's axis takes
//! θ = θ₀ (u = 0); the sphere's centre maps to the equator at θ = 0 (uv =
//! (0, 0.5)); the cube's centre maps to the centre of the +X face; all with
//! `valid = false`. A point beyond a cube face's edge is clamped to the edge
//! (`valid = false`). The sphere's poles are *not* invalid: the point is
//! well defined, only its longitude is arbitrary, and it is taken as θ = 0
//! (u = 0).
//!
//! Non-finite input (a NaN or infinite position, normal, view direction or
//! centroid, or surface parameters that make the uv non-finite) gives
//! `uv = (0, 0)`, `valid = false`. The uv is never NaN.

use glam::{Vec2, Vec3};
use std::f32::consts::{PI, TAU};

use super::frame::Frame;

/// A plane: the local z = 0 plane of `frame`; the texture's unit square
/// covers `scale_u × scale_v` world units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneSurface {
    pub frame: Frame,
    pub scale_u: f32,
    pub scale_v: f32,
}

/// The curved side of a cylinder of radius `radius` about the frame's w axis,
/// with Watt's texture placement parameters (§8.1.2):
/// `u = (r/c)(θ − θ₀)`, `v = (h − h₀)/d`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CylinderSurface {
    pub frame: Frame,
    pub radius: f32,
    /// Horizontal scale c: world arc length per unit of u.
    pub c: f32,
    /// Vertical scale d: world height per unit of v.
    pub d: f32,
    pub theta0: f32,
    pub h0: f32,
}

/// An axis-aligned (in its frame) cube of half edge `half_size` centred at
/// the frame's origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CubeSurface {
    pub frame: Frame,
    pub half_size: f32,
}

/// A sphere of radius `radius` centred at the frame's origin, poles on ±w.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphereSurface {
    pub frame: Frame,
    pub radius: f32,
}

/// One of Bier and Sloan's four intermediate surfaces (Watt §8.1.2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IntermediateSurface {
    Plane(PlaneSurface),
    Cylinder(CylinderSurface),
    Cube(CubeSurface),
    Sphere(SphereSurface),
}

/// The four O mappings of Watt §8.1.2 (Figure 8.5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum OMapping {
    /// (1) The reflected view ray `R = 2(N·V)N − V` (Watt eq. 8.2).
    ReflectedRay,
    /// (2) The object's surface normal at the point.
    SurfaceNormal,
    /// (3) The line from the object's centroid through the point.
    Centroid,
    /// (4) The line through the point along the intermediate surface's normal.
    IntermediateNormal,
}

/// What the O mapping needs to know about the object point. All vectors are
/// in the same space as the intermediate surface's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MappingInput {
    pub position: Vec3,
    /// The object's (shading) normal; need not be unit length.
    pub normal: Vec3,
    /// Watt's V: from the point towards the eye; need not be unit length.
    pub view_direction: Vec3,
    pub centroid: Vec3,
}

/// The texture coordinate of an object point, the intermediate point it came
/// from, and whether the O-mapping line really met the surface (see the
/// module documentation for the value used when it did not).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MappedUv {
    pub uv: Vec2,
    pub valid: bool,
    pub point: Vec3,
}

/// How the inputs change from one pixel to the next (ray differentials):
/// the change in position, normal and view direction per pixel step in x
/// and y. Zero fields mean "does not change".
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MappingDifferentials {
    pub dposition_dx: Vec3,
    pub dposition_dy: Vec3,
    pub dnormal_dx: Vec3,
    pub dnormal_dy: Vec3,
    pub dview_dx: Vec3,
    pub dview_dy: Vec3,
}

/// A mapped uv with its screen-space derivatives, ready for
/// [`crate::texture::MipMap::sample`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MappedUvDerivatives {
    pub mapped: MappedUv,
    pub duv_dx: Vec2,
    pub duv_dy: Vec2,
}

/// The cube faces, in atlas and cube-map order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CubeFace {
    PositiveX = 0,
    NegativeX = 1,
    PositiveY = 2,
    NegativeY = 3,
    PositiveZ = 4,
    NegativeZ = 5,
}

impl CubeFace {
    pub const ALL: [CubeFace; 6] = [
        CubeFace::PositiveX,
        CubeFace::NegativeX,
        CubeFace::PositiveY,
        CubeFace::NegativeY,
        CubeFace::PositiveZ,
        CubeFace::NegativeZ,
    ];

    pub fn index(self) -> usize {
        self as usize
    }

    /// The outward unit normal of the face.
    pub fn normal(self) -> Vec3 {
        match self {
            CubeFace::PositiveX => Vec3::X,
            CubeFace::NegativeX => Vec3::NEG_X,
            CubeFace::PositiveY => Vec3::Y,
            CubeFace::NegativeY => Vec3::NEG_Y,
            CubeFace::PositiveZ => Vec3::Z,
            CubeFace::NegativeZ => Vec3::NEG_Z,
        }
    }

    /// The face a direction points through: the largest absolute component
    /// (ties go to x, then y). The zero vector (and NaN) gives +X.
    pub fn of_direction(direction: Vec3) -> CubeFace {
        let a = direction.abs();
        if a.x >= a.y && a.x >= a.z {
            if direction.x < 0.0 {
                CubeFace::NegativeX
            } else {
                CubeFace::PositiveX
            }
        } else if a.y >= a.z {
            if direction.y < 0.0 {
                CubeFace::NegativeY
            } else {
                CubeFace::PositiveY
            }
        } else if direction.z < 0.0 {
            CubeFace::NegativeZ
        } else {
            CubeFace::PositiveZ
        }
    }

    /// The OpenGL cube-map face coordinates (sc, tc) and major axis value ma
    /// of a direction, for this face.
    fn sc_tc_ma(self, d: Vec3) -> (f32, f32, f32) {
        match self {
            CubeFace::PositiveX => (-d.z, -d.y, d.x),
            CubeFace::NegativeX => (d.z, -d.y, -d.x),
            CubeFace::PositiveY => (d.x, d.z, d.y),
            CubeFace::NegativeY => (d.x, -d.z, -d.y),
            CubeFace::PositiveZ => (d.x, -d.y, d.z),
            CubeFace::NegativeZ => (-d.x, -d.y, -d.z),
        }
    }

    /// Face coordinates (s, t) ∈ [0, 1]² of `direction` projected from the
    /// cube's centre onto this face's plane: `s = (sc/ma + 1)/2`,
    /// `t = (tc/ma + 1)/2` (the OpenGL convention, Watt §8.6.1). `None` when
    /// the direction does not point towards the face's side (ma ≤ 0).
    pub fn face_st(self, direction: Vec3) -> Option<Vec2> {
        let (sc, tc, ma) = self.sc_tc_ma(direction);
        if ma > 0.0 && ma.is_finite() {
            Some(Vec2::new(0.5 * (sc / ma + 1.0), 0.5 * (tc / ma + 1.0)))
        } else {
            None
        }
    }

    /// The direction through face coordinates (s, t), with major component 1.
    pub fn direction_of_st(self, st: Vec2) -> Vec3 {
        let sc = 2.0 * st.x - 1.0;
        let tc = 2.0 * st.y - 1.0;
        // Invert the sc/tc table of `sc_tc_ma` with ma = 1.
        match self {
            CubeFace::PositiveX => Vec3::new(1.0, -tc, -sc),
            CubeFace::NegativeX => Vec3::new(-1.0, -tc, sc),
            CubeFace::PositiveY => Vec3::new(sc, 1.0, tc),
            CubeFace::NegativeY => Vec3::new(sc, -1.0, -tc),
            CubeFace::PositiveZ => Vec3::new(sc, -tc, 1.0),
            CubeFace::NegativeZ => Vec3::new(-sc, -tc, -1.0),
        }
    }
}

/// The face and face coordinates of a direction (Watt §8.6.1: find the face
/// by the largest component, then map the other two into (u, v)).
pub fn cube_face_and_st(direction: Vec3) -> (CubeFace, Vec2) {
    let face = CubeFace::of_direction(direction);
    let st = face.face_st(direction).unwrap_or(Vec2::splat(0.5));
    (face, st)
}

/// Pack face coordinates into the 3 × 2 cube atlas.
fn cube_atlas_uv(face: CubeFace, st: Vec2) -> Vec2 {
    let column = (face.index() % 3) as f32;
    let row = (face.index() / 3) as f32;
    Vec2::new((column + st.x) / 3.0, (row + st.y) / 2.0)
}

/// Unpack an atlas uv into a face and its face coordinates. uv outside
/// [0, 1]² is clamped to the atlas.
fn cube_atlas_face(uv: Vec2) -> (CubeFace, Vec2) {
    let x = (uv.x.clamp(0.0, 1.0) * 3.0).min(3.0);
    let y = (uv.y.clamp(0.0, 1.0) * 2.0).min(2.0);
    let column = (x.floor() as usize).min(2);
    let row = (y.floor() as usize).min(1);
    let face = CubeFace::ALL[row * 3 + column];
    (
        face,
        Vec2::new(x - column as f32, y - row as f32).clamp(Vec2::ZERO, Vec2::ONE),
    )
}

/// Wrap an angle difference into [0, 2π).
fn wrap_angle_positive(angle: f32) -> f32 {
    let wrapped = angle.rem_euclid(TAU);
    // rem_euclid can round up to exactly TAU for tiny negative input.
    if wrapped >= TAU { 0.0 } else { wrapped }
}

/// The smaller of two candidate line parameters that is ≥ 0, or, for a
/// line, the larger negative one when neither is in front.
fn choose_parameter(candidates: &[f32], ray_only: bool) -> Option<f32> {
    let in_front = candidates
        .iter()
        .copied()
        .filter(|t| t.is_finite() && *t >= 0.0)
        .min_by(f32::total_cmp);
    if in_front.is_some() || ray_only {
        return in_front;
    }
    candidates
        .iter()
        .copied()
        .filter(|t| t.is_finite() && *t < 0.0)
        .max_by(f32::total_cmp)
}

/// Roots of `a t² + b t + c = 0`, computed in the cancellation-free form
/// (Numerical Recipes §5.6), or `None` when there is no real root.
fn solve_quadratic(a: f32, b: f32, c: f32) -> Option<[f32; 2]> {
    let discriminant = b * b - 4.0 * a * c;
    if discriminant.is_nan() || discriminant < 0.0 || a == 0.0 {
        return None;
    }
    let q = -0.5 * (b + b.signum() * discriminant.sqrt());
    if q == 0.0 {
        // b = 0 and c = 0: a double root at 0.
        return Some([0.0, 0.0]);
    }
    Some([q / a, c / q])
}

impl IntermediateSurface {
    pub fn frame(&self) -> &Frame {
        match self {
            IntermediateSurface::Plane(s) => &s.frame,
            IntermediateSurface::Cylinder(s) => &s.frame,
            IntermediateSurface::Cube(s) => &s.frame,
            IntermediateSurface::Sphere(s) => &s.frame,
        }
    }

    /// The S mapping in the inverse direction: the (u, v) of a point *on*
    /// the intermediate surface (points off it are treated as if projected
    /// onto it along mapping 4). Never NaN for finite input and parameters.
    pub fn uv_at(&self, point: Vec3) -> Vec2 {
        let local = self.frame().point_to_local(point);
        match self {
            IntermediateSurface::Plane(plane) => {
                Vec2::new(local.x / plane.scale_u, local.y / plane.scale_v)
            }
            IntermediateSurface::Cylinder(cylinder) => {
                // Watt §8.1.2: (θ, h) = (tan⁻¹(y/x), z), then
                // (u, v) = ((r/c)(θ − θ₀), (h − h₀)/d). atan2(0, 0) = 0 puts a
                // point on the axis at θ = 0.
                let theta = local.y.atan2(local.x);
                let angle_from_start = wrap_angle_positive(theta - cylinder.theta0);
                Vec2::new(
                    cylinder.radius / cylinder.c * angle_from_start,
                    (local.z - cylinder.h0) / cylinder.d,
                )
            }
            IntermediateSurface::Cube(_) => {
                let (face, st) = cube_face_and_st(local);
                cube_atlas_uv(face, st)
            }
            IntermediateSurface::Sphere(_) => {
                let length = local.length();
                let cos_polar = if length > 0.0 {
                    (local.z / length).clamp(-1.0, 1.0)
                } else {
                    1.0
                };
                // At the poles x = y = 0: θ = 0 (u = 0) by convention, set
                // explicitly because atan2(±0, −0) would give ±π.
                let longitude = if local.x == 0.0 && local.y == 0.0 {
                    0.0
                } else {
                    wrap_angle_positive(local.y.atan2(local.x))
                };
                Vec2::new(longitude / TAU, cos_polar.acos() / PI)
            }
        }
    }

    /// The S mapping forward: the point on the intermediate surface with
    /// texture coordinate `uv`. `uv_at(point_at(uv)) == uv` for uv inside
    /// the surface's parameter range (u ∈ [0, 2πr/c) on the cylinder, the
    /// unit square on the sphere and the cube atlas, anything on a plane).
    pub fn point_at(&self, uv: Vec2) -> Vec3 {
        let local = match self {
            IntermediateSurface::Plane(plane) => {
                Vec3::new(uv.x * plane.scale_u, uv.y * plane.scale_v, 0.0)
            }
            IntermediateSurface::Cylinder(cylinder) => {
                // Invert u = (r/c)(θ − θ₀) and v = (h − h₀)/d.
                let theta = cylinder.theta0 + uv.x * cylinder.c / cylinder.radius;
                let height = cylinder.h0 + uv.y * cylinder.d;
                Vec3::new(
                    cylinder.radius * theta.cos(),
                    cylinder.radius * theta.sin(),
                    height,
                )
            }
            IntermediateSurface::Cube(cube) => {
                let (face, st) = cube_atlas_face(uv);
                cube.half_size * face.direction_of_st(st)
            }
            IntermediateSurface::Sphere(sphere) => {
                let longitude = uv.x * TAU;
                let polar = uv.y * PI;
                sphere.radius
                    * Vec3::new(
                        polar.sin() * longitude.cos(),
                        polar.sin() * longitude.sin(),
                        polar.cos(),
                    )
            }
        };
        self.frame().point_to_world(local)
    }

    /// Intersect the line `origin + t·direction` with the surface; see the
    /// module documentation for which intersection is chosen.
    pub fn intersect_line(&self, origin: Vec3, direction: Vec3, ray_only: bool) -> Option<Vec3> {
        let frame = self.frame();
        let o = frame.point_to_local(origin);
        let d = frame.direction_to_local(direction);
        let direction_length_squared = d.length_squared();
        if direction_length_squared.is_nan()
            || direction_length_squared <= 0.0
            || !direction_length_squared.is_finite()
        {
            return None;
        }
        let t = match self {
            IntermediateSurface::Plane(_) => {
                // A ray parallel to the plane (|d·w| tiny relative to |d|) misses.
                if d.z.abs() <= 1e-7 * direction_length_squared.sqrt() {
                    return None;
                }
                choose_parameter(&[-o.z / d.z], ray_only)?
            }
            IntermediateSurface::Cylinder(cylinder) => {
                // (ox + t dx)² + (oy + t dy)² = r²: the infinite curved side.
                let a = d.x * d.x + d.y * d.y;
                if a <= 1e-12 * direction_length_squared {
                    return None; // parallel to the axis
                }
                let b = 2.0 * (o.x * d.x + o.y * d.y);
                let c = o.x * o.x + o.y * o.y - cylinder.radius * cylinder.radius;
                choose_parameter(&solve_quadratic(a, b, c)?, ray_only)?
            }
            IntermediateSurface::Sphere(sphere) => {
                let a = direction_length_squared;
                let b = 2.0 * o.dot(d);
                let c = o.length_squared() - sphere.radius * sphere.radius;
                choose_parameter(&solve_quadratic(a, b, c)?, ray_only)?
            }
            IntermediateSurface::Cube(cube) => {
                // Slab method: the entry and exit parameters of the box.
                let h = cube.half_size;
                let mut t_near = f32::NEG_INFINITY;
                let mut t_far = f32::INFINITY;
                for axis in 0..3 {
                    if d[axis] == 0.0 {
                        if o[axis].abs() > h {
                            return None;
                        }
                        continue;
                    }
                    let t1 = (-h - o[axis]) / d[axis];
                    let t2 = (h - o[axis]) / d[axis];
                    t_near = t_near.max(t1.min(t2));
                    t_far = t_far.min(t1.max(t2));
                }
                if t_near.is_nan() || t_far.is_nan() || t_near > t_far {
                    return None;
                }
                choose_parameter(&[t_near, t_far], ray_only)?
            }
        };
        let hit = frame.point_to_world(o + t * d);
        hit.is_finite().then_some(hit)
    }

    /// O mapping (4): the intermediate point on the line through `position`
    /// along the intermediate surface's normal, and whether it was regular
    /// (see the module documentation for the singular values).
    pub fn project_along_surface_normal(&self, position: Vec3) -> (Vec3, bool) {
        let frame = self.frame();
        let local = frame.point_to_local(position);
        let (projected, regular) = match self {
            IntermediateSurface::Plane(_) => (Vec3::new(local.x, local.y, 0.0), true),
            IntermediateSurface::Cylinder(cylinder) => {
                let radial = Vec2::new(local.x, local.y);
                let distance_to_axis = radial.length();
                let regular = distance_to_axis > 1e-6 * cylinder.radius.abs().max(1e-30);
                let theta = if regular {
                    local.y.atan2(local.x)
                } else {
                    cylinder.theta0
                };
                (
                    Vec3::new(
                        cylinder.radius * theta.cos(),
                        cylinder.radius * theta.sin(),
                        local.z,
                    ),
                    regular,
                )
            }
            IntermediateSurface::Sphere(sphere) => match local.try_normalize() {
                Some(direction) => (sphere.radius * direction, true),
                None => (Vec3::new(sphere.radius, 0.0, 0.0), false),
            },
            IntermediateSurface::Cube(cube) => {
                let h = cube.half_size;
                if local == Vec3::ZERO {
                    (Vec3::new(h, 0.0, 0.0), false)
                } else {
                    let face = CubeFace::of_direction(local);
                    let normal = face.normal();
                    // Put the point on the face plane, then keep it on the face.
                    let on_plane = local - local.dot(normal) * normal + h * normal;
                    let clamped = on_plane.clamp(Vec3::splat(-h), Vec3::splat(h));
                    (clamped, (clamped - on_plane).length() <= 1e-6 * h.abs())
                }
            }
        };
        (frame.point_to_world(projected), regular)
    }

    /// The uv change from `centre_point` (whose uv is `centre_uv`) to
    /// `offset_point`, measured in the centre's chart: across the cylinder's
    /// or sphere's seam the u difference is wrapped to the short way round,
    /// and on the cube the offset point is projected onto the centre's face
    /// plane so that a footprint crossing an edge does not jump across the
    /// atlas.
    fn uv_difference(&self, centre_point: Vec3, centre_uv: Vec2, offset_point: Vec3) -> Vec2 {
        let offset_uv = self.uv_at(offset_point);
        let difference = match self {
            IntermediateSurface::Plane(_) => offset_uv - centre_uv,
            IntermediateSurface::Cylinder(cylinder) => {
                let period = (TAU * cylinder.radius / cylinder.c).abs();
                let mut du = offset_uv.x - centre_uv.x;
                if period.is_finite() && period > 0.0 {
                    du -= period * (du / period).round();
                }
                Vec2::new(du, offset_uv.y - centre_uv.y)
            }
            IntermediateSurface::Sphere(_) => {
                let mut du = offset_uv.x - centre_uv.x;
                du -= du.round();
                Vec2::new(du, offset_uv.y - centre_uv.y)
            }
            IntermediateSurface::Cube(_) => {
                let frame = self.frame();
                let face = CubeFace::of_direction(frame.point_to_local(centre_point));
                let centre_st = face.face_st(frame.point_to_local(centre_point));
                let offset_st = face.face_st(frame.point_to_local(offset_point));
                match (centre_st, offset_st) {
                    // The atlas shrinks a face by 3 in u and 2 in v.
                    (Some(c), Some(o)) => Vec2::new((o.x - c.x) / 3.0, (o.y - c.y) / 2.0),
                    _ => Vec2::ZERO,
                }
            }
        };
        if difference.is_finite() {
            difference
        } else {
            Vec2::ZERO
        }
    }
}

/// Find the intermediate point for an object point by the O mapping, then its
/// texture coordinate by the S mapping (Watt §8.1.2, the inverse process of
/// Figure 8.6). Any of the 16 surface × mapping combinations; see the module
/// documentation for conventions and singular cases.
pub fn two_part_map(
    surface: &IntermediateSurface,
    mapping: OMapping,
    input: &MappingInput,
) -> MappedUv {
    let invalid = MappedUv {
        uv: Vec2::ZERO,
        valid: false,
        point: surface.frame().origin,
    };
    if !input.position.is_finite() {
        return invalid;
    }
    // The line the O mapping follows, if it is not mapping 4.
    let line = match mapping {
        OMapping::ReflectedRay => {
            if !(input.normal.is_finite() && input.view_direction.is_finite()) {
                return invalid;
            }
            // Watt eq. 8.2: R = 2(N·V)N − V, with unit N and V.
            let n = input.normal.normalize_or_zero();
            let v = input.view_direction.normalize_or_zero();
            Some((2.0 * n.dot(v) * n - v, true))
        }
        OMapping::SurfaceNormal => {
            if !input.normal.is_finite() {
                return invalid;
            }
            Some((input.normal, false))
        }
        OMapping::Centroid => {
            if !input.centroid.is_finite() {
                return invalid;
            }
            Some((input.position - input.centroid, false))
        }
        OMapping::IntermediateNormal => None,
    };
    let hit = line.and_then(|(direction, ray_only)| {
        surface.intersect_line(input.position, direction, ray_only)
    });
    let (point, valid) = match hit {
        Some(point) => (point, true),
        None => {
            let (point, regular) = surface.project_along_surface_normal(input.position);
            (point, regular && line.is_none())
        }
    };
    let uv = surface.uv_at(point);
    if uv.is_finite() && point.is_finite() {
        MappedUv { uv, valid, point }
    } else {
        invalid
    }
}

/// [`two_part_map`] plus the uv derivatives per pixel in x and y, by forward
/// differences: the mapping is repeated at the inputs offset by one pixel's
/// differentials, and the uv change is measured in the centre's chart (see
/// `uv_difference`). An offset sample that is not valid contributes a zero
/// derivative (the lookup then uses the finest mip level for that axis).
pub fn two_part_map_with_derivatives(
    surface: &IntermediateSurface,
    mapping: OMapping,
    input: &MappingInput,
    differentials: &MappingDifferentials,
) -> MappedUvDerivatives {
    let mapped = two_part_map(surface, mapping, input);
    let derivative = |dposition: Vec3, dnormal: Vec3, dview: Vec3| -> Vec2 {
        if !mapped.valid {
            return Vec2::ZERO;
        }
        let offset_input = MappingInput {
            position: input.position + dposition,
            normal: input.normal + dnormal,
            view_direction: input.view_direction + dview,
            centroid: input.centroid,
        };
        let offset = two_part_map(surface, mapping, &offset_input);
        if offset.valid {
            surface.uv_difference(mapped.point, mapped.uv, offset.point)
        } else {
            Vec2::ZERO
        }
    };
    MappedUvDerivatives {
        mapped,
        duv_dx: derivative(
            differentials.dposition_dx,
            differentials.dnormal_dx,
            differentials.dview_dx,
        ),
        duv_dy: derivative(
            differentials.dposition_dy,
            differentials.dnormal_dy,
            differentials.dview_dy,
        ),
    }
}
