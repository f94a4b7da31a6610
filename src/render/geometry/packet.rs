//! Packets of rays against a scene's objects: up to [`PACKET_WIDTH`] rays
//! in structure-of-arrays form, tested object by object, each lane keeping
//! its own nearest distance, so the tracer's wavefronts and shadow rays pay
//! for each object's transform and shape test once per packet, in vector
//! registers, instead of once per ray.
//!
//! Lane-exact: every lane computes, operation for operation, what the
//! scalar [`SceneObject::intersect`] and [`SceneObject::occludes`] compute
//! for its ray — the affine transform in glam's order (x column, + y
//! column, + z column, + translation), the dot products as glam's SSE2
//! `dot3` ((x·x′ + y·y′) + z·z′), no fused multiply-adds (Rust never
//! contracts them) — so a packet's hits are the scalar hits to the bit
//! (`tests` below compare them over random, grazing, inside and degenerate
//! rays). Spheres, planes and discs are tested in packets; every other
//! shape (cuboids, cylinders, meshes) lane by lane through the scalar test.

// The lane loops index several arrays by one lane number: that is the
// structure-of-arrays form the vectoriser turns into one operation per
// coordinate, clearer than zipping six iterators.
#![allow(clippy::needless_range_loop)]

use super::mesh::MeshHit;
use super::shape::{ObjectHit, Ray, SceneObject, Shape};
use glam::{Affine3A, Vec3A};

/// Rays per packet: two SSE registers, one AVX register per coordinate.
pub const PACKET_WIDTH: usize = 8;

type Lanes = [f32; PACKET_WIDTH];

/// Three coordinates of up to [`PACKET_WIDTH`] vectors.
#[derive(Clone, Copy, Debug)]
struct Lanes3 {
    x: Lanes,
    y: Lanes,
    z: Lanes,
}

impl Lanes3 {
    const ZERO: Lanes3 = Lanes3 {
        x: [0.0; PACKET_WIDTH],
        y: [0.0; PACKET_WIDTH],
        z: [0.0; PACKET_WIDTH],
    };

    fn lane(&self, lane: usize) -> Vec3A {
        Vec3A::new(self.x[lane], self.y[lane], self.z[lane])
    }

    /// `transform.matrix3 * v (+ translation)`, glam's `mul_vec3a` order.
    #[inline(always)]
    fn transformed(&self, transform: &Affine3A, translate: bool) -> Lanes3 {
        let m = &transform.matrix3;
        let t = if translate {
            transform.translation
        } else {
            Vec3A::ZERO
        };
        let mut out = Lanes3::ZERO;
        for l in 0..PACKET_WIDTH {
            let (x, y, z) = (self.x[l], self.y[l], self.z[l]);
            let ox = m.x_axis.x * x + m.y_axis.x * y + m.z_axis.x * z;
            let oy = m.x_axis.y * x + m.y_axis.y * y + m.z_axis.y * z;
            let oz = m.x_axis.z * x + m.y_axis.z * y + m.z_axis.z * z;
            if translate {
                out.x[l] = ox + t.x;
                out.y[l] = oy + t.y;
                out.z[l] = oz + t.z;
            } else {
                out.x[l] = ox;
                out.y[l] = oy;
                out.z[l] = oz;
            }
        }
        out
    }
}

/// Up to [`PACKET_WIDTH`] rays; lanes past `len` repeat the first ray and
/// their results are never reported.
#[derive(Clone, Copy, Debug)]
pub struct RayPacket {
    origin: Lanes3,
    direction: Lanes3,
    len: usize,
}

impl RayPacket {
    /// The packet of `len` (1 ..= [`PACKET_WIDTH`]) rays, lane `l` being
    /// `ray(l)`; the lanes past `len` repeat the last ray.
    #[inline]
    pub fn from_fn(len: usize, mut ray: impl FnMut(usize) -> Ray) -> Self {
        assert!((1..=PACKET_WIDTH).contains(&len), "packet of {len} rays");
        let mut packet = RayPacket {
            origin: Lanes3::ZERO,
            direction: Lanes3::ZERO,
            len,
        };
        for lane in 0..PACKET_WIDTH {
            let r = ray(lane.min(len - 1));
            packet.origin.x[lane] = r.origin.x;
            packet.origin.y[lane] = r.origin.y;
            packet.origin.z[lane] = r.origin.z;
            packet.direction.x[lane] = r.direction.x;
            packet.direction.y[lane] = r.direction.y;
            packet.direction.z[lane] = r.direction.z;
        }
        packet
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    fn ray(&self, lane: usize) -> Ray {
        Ray::new(self.origin.lane(lane), self.direction.lane(lane))
    }

    /// The packet in `object`'s space ([`Ray::transformed`] per lane).
    #[inline(always)]
    fn in_object_space(&self, object: &SceneObject) -> (Lanes3, Lanes3) {
        (
            self.origin.transformed(&object.object_from_world, true),
            self.direction.transformed(&object.object_from_world, false),
        )
    }
}

/// `if mask { a } else { b }` per lane, in a form that vectorises.
#[inline(always)]
fn select(mask: bool, a: f32, b: f32) -> f32 {
    if mask { a } else { b }
}

/// Per lane, the distance of the shape's nearest hit with 0 < t < t_max,
/// or NaN for none: what `Shape::intersect` finds for the lane's
/// object-space ray. `None` for a shape without a packet test. Every lane
/// runs the whole computation and a miss is selected away at the end, so
/// the loops compile to vector code.
#[inline(always)]
fn packet_shape_hits(
    shape: &Shape,
    origin: &Lanes3,
    direction: &Lanes3,
    t_max: &Lanes,
) -> Option<Lanes> {
    let t_min = 0.0f32;
    let mut t_hit = [f32::NAN; PACKET_WIDTH];
    match *shape {
        Shape::Sphere { radius } => {
            // `intersect_sphere`, lane by lane.
            let r2 = radius * radius;
            for l in 0..PACKET_WIDTH {
                let (ox, oy, oz) = (origin.x[l], origin.y[l], origin.z[l]);
                let (dx, dy, dz) = (direction.x[l], direction.y[l], direction.z[l]);
                let a = dx * dx + dy * dy + dz * dz;
                let half_b = ox * dx + oy * dy + oz * dz;
                let c = (ox * ox + oy * oy + oz * oz) - r2;
                let k = half_b / a;
                let (cx, cy, cz) = (ox - dx * k, oy - dy * k, oz - dz * k);
                let discriminant = a * (r2 - (cx * cx + cy * cy + cz * cz));
                let q = -(half_b + discriminant.sqrt().copysign(half_b));
                let t0 = q / a;
                let t1 = select(q != 0.0, c / q, t0);
                let swap = t0 > t1;
                let near = select(swap, t1, t0);
                let far = select(swap, t0, t1);
                let missed = discriminant < 0.0 || a == 0.0;
                let near_ok = near > t_min && near < t_max[l];
                let far_ok = far > t_min && far < t_max[l];
                let t = select(near_ok, near, select(far_ok, far, f32::NAN));
                t_hit[l] = select(missed, f32::NAN, t);
            }
        }
        Shape::Plane => {
            // `intersect_plane_y`.
            for l in 0..PACKET_WIDTH {
                let t = -origin.y[l] / direction.y[l];
                let hit = direction.y[l] != 0.0 && t > t_min && t < t_max[l];
                t_hit[l] = select(hit, t, f32::NAN);
            }
        }
        Shape::Disc { radius } => {
            // The plane, and the radius test on `ray.at(t)`.
            let r2 = radius * radius;
            for l in 0..PACKET_WIDTH {
                let t = -origin.y[l] / direction.y[l];
                let px = origin.x[l] + direction.x[l] * t;
                let pz = origin.z[l] + direction.z[l] * t;
                let hit =
                    direction.y[l] != 0.0 && t > t_min && t < t_max[l] && px * px + pz * pz <= r2;
                t_hit[l] = select(hit, t, f32::NAN);
            }
        }
        _ => return None,
    }
    Some(t_hit)
}

/// No object: [`PacketHits::object`]'s value for a lane that hit nothing.
const NO_OBJECT: u32 = u32::MAX;

/// The nearest hits of a packet ([`closest_hits`]), lane by lane.
#[derive(Clone, Debug)]
pub struct PacketHits {
    t: Lanes,
    object: [u32; PACKET_WIDTH],
    /// The hit point in the hit object's space.
    p_object: Lanes3,
    /// What only the lane-by-lane shapes report: the part, the triangle.
    part: [u8; PACKET_WIDTH],
    mesh_hit: [Option<MeshHit>; PACKET_WIDTH],
}

impl PacketHits {
    /// Lane `lane`'s hit: the object's index and the hit, or `None`.
    #[inline]
    pub fn get(&self, lane: usize) -> Option<(usize, ObjectHit)> {
        (self.object[lane] != NO_OBJECT).then(|| {
            (
                self.object[lane] as usize,
                ObjectHit {
                    t: self.t[lane],
                    part: self.part[lane],
                    p_object: self.p_object.lane(lane),
                    mesh_hit: self.mesh_hit[lane],
                },
            )
        })
    }
}

/// The nearest hit of every lane among `objects` (0 < t < ∞): per lane
/// exactly what testing the objects in order with the scalar
/// [`SceneObject::intersect`], shrinking t_max to each hit, returns.
/// Compiled for AVX too (one register per coordinate), picked at run time;
/// both forms run the same IEEE operations, so they agree bit for bit.
pub fn closest_hits(objects: &[SceneObject], packet: &RayPacket) -> PacketHits {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU supports AVX, checked just above.
        return unsafe { closest_hits_avx(objects, packet) };
    }
    closest_hits_portable(objects, packet)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn closest_hits_avx(objects: &[SceneObject], packet: &RayPacket) -> PacketHits {
    closest_hits_portable(objects, packet)
}

#[inline(always)]
fn closest_hits_portable(objects: &[SceneObject], packet: &RayPacket) -> PacketHits {
    let mut hits = PacketHits {
        t: [f32::INFINITY; PACKET_WIDTH],
        object: [NO_OBJECT; PACKET_WIDTH],
        p_object: Lanes3::ZERO,
        part: [0; PACKET_WIDTH],
        mesh_hit: [None; PACKET_WIDTH],
    };
    for (object_index, object) in objects.iter().enumerate() {
        let (origin, direction) = packet.in_object_space(object);
        match packet_shape_hits(&object.shape, &origin, &direction, &hits.t) {
            Some(t_hit) => {
                for l in 0..PACKET_WIDTH {
                    let t = t_hit[l];
                    // NaN is no hit; any other value is a hit (< t_max ≤ ∞).
                    // Not `t < ∞`: LLVM compiles that to `vcmpneq_oqss`,
                    // whose NaN result valgrind 3.19 gets wrong (it treats
                    // the AVX predicates NEQ_OQ and EQ_UQ as NEQ_UQ and
                    // EQ_OQ), so callgrind saw every miss as a hit at NaN.
                    let hit = !t.is_nan();
                    hits.t[l] = select(hit, t, hits.t[l]);
                    // `object_ray.at(t)`.
                    hits.p_object.x[l] =
                        select(hit, origin.x[l] + direction.x[l] * t, hits.p_object.x[l]);
                    hits.p_object.y[l] =
                        select(hit, origin.y[l] + direction.y[l] * t, hits.p_object.y[l]);
                    hits.p_object.z[l] =
                        select(hit, origin.z[l] + direction.z[l] * t, hits.p_object.z[l]);
                    if hit {
                        hits.object[l] = object_index as u32;
                        hits.part[l] = 0;
                        hits.mesh_hit[l] = None;
                    }
                }
            }
            None => {
                for lane in 0..packet.len {
                    if let Some(hit) = object.intersect(&packet.ray(lane), 0.0, hits.t[lane]) {
                        hits.t[lane] = hit.t;
                        hits.object[lane] = object_index as u32;
                        hits.p_object.x[lane] = hit.p_object.x;
                        hits.p_object.y[lane] = hit.p_object.y;
                        hits.p_object.z[lane] = hit.p_object.z;
                        hits.part[lane] = hit.part;
                        hits.mesh_hit[lane] = hit.mesh_hit;
                    }
                }
            }
        }
    }
    hits.object[packet.len..].fill(NO_OBJECT);
    hits
}

/// Whether each lane's ray is blocked before its `t_max` (from 0) by any
/// of `objects`: per lane what [`SceneObject::occludes`] over the objects
/// returns. Lanes past the packet's length report false. Dispatched as
/// [`closest_hits`] is.
pub fn occluded(
    objects: &[SceneObject],
    packet: &RayPacket,
    t_max: &[f32; PACKET_WIDTH],
) -> [bool; PACKET_WIDTH] {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU supports AVX, checked just above.
        return unsafe { occluded_avx(objects, packet, t_max) };
    }
    occluded_portable(objects, packet, t_max)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn occluded_avx(
    objects: &[SceneObject],
    packet: &RayPacket,
    t_max: &[f32; PACKET_WIDTH],
) -> [bool; PACKET_WIDTH] {
    occluded_portable(objects, packet, t_max)
}

#[inline(always)]
fn occluded_portable(
    objects: &[SceneObject],
    packet: &RayPacket,
    t_max: &[f32; PACKET_WIDTH],
) -> [bool; PACKET_WIDTH] {
    let mut blocked = [false; PACKET_WIDTH];
    for object in objects {
        let (origin, direction) = packet.in_object_space(object);
        match packet_shape_hits(&object.shape, &origin, &direction, t_max) {
            Some(t_hit) => {
                for l in 0..PACKET_WIDTH {
                    blocked[l] |= !t_hit[l].is_nan();
                }
            }
            None => {
                for lane in 0..packet.len {
                    if !blocked[lane] {
                        blocked[lane] = object.occludes(&packet.ray(lane), 0.0, t_max[lane]);
                    }
                }
            }
        }
        if blocked[..packet.len].iter().all(|&b| b) {
            break;
        }
    }
    blocked[packet.len..].fill(false);
    blocked
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::film::SampleRng;
    use crate::render::geometry::mesh::TriangleMesh;
    use crate::render::geometry::shape::MeshShape;
    use glam::{Mat3A, Quat, Vec3};

    fn objects() -> Vec<SceneObject> {
        let placed = |shape: Shape, scale: Vec3, angle: f32, translation: Vec3| {
            SceneObject::new(
                shape,
                0,
                Affine3A::from_scale_rotation_translation(
                    scale,
                    Quat::from_axis_angle(Vec3::new(0.3, 1.0, -0.2).normalize(), angle),
                    translation,
                ),
            )
        };
        vec![
            placed(Shape::Plane, Vec3::ONE, 0.0, Vec3::ZERO),
            placed(
                Shape::Sphere { radius: 1.0 },
                Vec3::ONE,
                0.0,
                Vec3::new(0.0, 1.0, 0.0),
            ),
            placed(
                Shape::Sphere { radius: 0.7 },
                Vec3::new(1.5, 0.5, 1.0),
                0.7,
                Vec3::new(-1.5, 0.6, -0.5),
            ),
            placed(
                Shape::Disc { radius: 0.8 },
                Vec3::ONE,
                1.1,
                Vec3::new(1.4, 0.9, 0.3),
            ),
            placed(
                Shape::Cuboid {
                    half_size: Vec3::new(0.3, 0.4, 0.5),
                },
                Vec3::ONE,
                0.4,
                Vec3::new(1.2, 0.4, -1.3),
            ),
            SceneObject::placed(
                Shape::Sphere { radius: 0.5 },
                0,
                Mat3A::from_diagonal(Vec3::new(1.0, -2.0, 0.5)),
                glam::DVec3::new(0.5, 2.5, 1.0),
            ),
        ]
    }

    /// Rays from outside, from inside the spheres, from on the plane,
    /// grazing, parallel to the plane, unnormalised, zero and NaN.
    fn rays() -> Vec<Ray> {
        let mut rng = SampleRng::new(7, 1, 2, 3, 0);
        let mut rays = vec![
            Ray::new(Vec3A::new(0.0, 1.0, 0.0), Vec3A::X),
            Ray::new(Vec3A::new(0.0, 0.0, 3.0), Vec3A::NEG_Z),
            Ray::new(Vec3A::new(3.0, 2.0, 0.0), Vec3A::NEG_X),
            Ray::new(Vec3A::new(0.0, 2.0, 5.0), Vec3A::ZERO),
            Ray::new(Vec3A::new(0.0, 2.0, 5.0), Vec3A::new(f32::NAN, 0.0, -1.0)),
            Ray::new(Vec3A::new(0.0, 2.0, 5.0), Vec3A::new(0.0, -0.3, -3.0)),
            Ray::new(Vec3A::new(1e5, 3.0, -2e5), Vec3A::new(-0.4, -1e-5, 0.8)),
        ];
        for _ in 0..3000 {
            let mut u = || rng.next_f32() * 2.0 - 1.0;
            let origin = Vec3A::new(u() * 4.0, u() * 3.0 + 1.0, u() * 4.0);
            let direction = Vec3A::new(u(), u(), u());
            rays.push(Ray::new(origin, direction.normalize_or(Vec3A::Y)));
            rays.push(Ray::new(origin, direction * 3.0));
        }
        rays
    }

    fn scalar_closest(objects: &[SceneObject], ray: &Ray) -> Option<(usize, ObjectHit)> {
        let mut t_max = f32::INFINITY;
        let mut best = None;
        for (index, object) in objects.iter().enumerate() {
            if let Some(hit) = object.intersect(ray, 0.0, t_max) {
                t_max = hit.t;
                best = Some((index, hit));
            }
        }
        best
    }

    fn bits(hit: &Option<(usize, ObjectHit)>) -> Option<(usize, u32, u8, [u32; 3])> {
        hit.map(|(index, hit)| {
            (
                index,
                hit.t.to_bits(),
                hit.part,
                hit.p_object.to_array().map(f32::to_bits),
            )
        })
    }

    /// Every lane's hit, in packets of every length, is the scalar
    /// closest hit to the bit; many lanes hit something, many miss.
    #[test]
    fn packet_closest_hits_are_the_scalar_hits_bit_for_bit() {
        let mut objects = objects();
        objects.push(SceneObject::new(
            Shape::Mesh(std::sync::Arc::new(MeshShape::new(TriangleMesh::sphere(
                6, 8,
            )))),
            0,
            Affine3A::from_translation(Vec3::new(-0.5, 2.0, 1.5)),
        ));
        let rays = rays();
        let (mut hits, mut misses) = (0, 0);
        for (chunk_index, chunk) in rays.chunks(PACKET_WIDTH).enumerate() {
            let len = chunk.len() - chunk_index % 3 * (chunk.len() > 3) as usize;
            let packet = RayPacket::from_fn(len, |lane| chunk[lane]);
            let found = closest_hits(&objects, &packet);
            let portable = closest_hits_portable(&objects, &packet);
            for lane in 0..len {
                assert_eq!(bits(&found.get(lane)), bits(&portable.get(lane)));
                let expected = scalar_closest(&objects, &chunk[lane]);
                assert_eq!(
                    bits(&found.get(lane)),
                    bits(&expected),
                    "ray {:?}",
                    chunk[lane]
                );
                match expected {
                    Some(_) => hits += 1,
                    None => misses += 1,
                }
            }
            assert!((len..PACKET_WIDTH).all(|lane| found.get(lane).is_none()));
        }
        assert!(hits > 1000 && misses > 1000, "{hits} hits, {misses} misses");
    }

    /// Shadow rays: per lane the scalar `occludes` over the objects, for
    /// finite and infinite distances.
    #[test]
    fn packet_occlusion_is_the_scalar_occlusion() {
        let objects = objects();
        let rays = rays();
        let (mut blocked, mut clear) = (0, 0);
        for chunk in rays.chunks(PACKET_WIDTH) {
            let mut t_max = [0.0; PACKET_WIDTH];
            for (lane, t) in t_max.iter_mut().enumerate().take(chunk.len()) {
                *t = if lane % 2 == 0 {
                    f32::INFINITY
                } else {
                    lane as f32 * 0.4
                };
            }
            let packet = RayPacket::from_fn(chunk.len(), |lane| chunk[lane]);
            let found = occluded(&objects, &packet, &t_max);
            assert_eq!(found, occluded_portable(&objects, &packet, &t_max));
            for (lane, ray) in chunk.iter().enumerate() {
                let expected = objects
                    .iter()
                    .any(|object| object.occludes(ray, 0.0, t_max[lane]));
                assert_eq!(found[lane], expected, "ray {ray:?} to {}", t_max[lane]);
                if expected {
                    blocked += 1;
                } else {
                    clear += 1;
                }
            }
        }
        assert!(
            blocked > 1000 && clear > 1000,
            "{blocked} blocked, {clear} clear"
        );
    }
}
