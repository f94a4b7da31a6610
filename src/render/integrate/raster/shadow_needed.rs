//! Which lights need a shadow Z-buffer.

use crate::render::geometry::frame::relative_to;
use crate::render::geometry::light::Light;
use crate::render::geometry::shape::{SceneObject, Shape};
use crate::render::integrate::shade::RenderContext;
use glam::Vec3A;

/// Where an object lies in the world, as far as shadows go: a bounding
/// sphere, and for flat shapes (plane, disc) their plane. The infinite
/// plane has no sphere.
pub(super) struct ShadowExtent {
    pub(super) sphere: Option<(Vec3A, f32)>,
    /// A point of the plane and its unit normal.
    pub(super) flat: Option<(Vec3A, Vec3A)>,
}

impl ShadowExtent {
    pub(super) fn of(object: &SceneObject) -> ShadowExtent {
        let flat_plane = || {
            let point = object.world_from_object.transform_point3a(Vec3A::ZERO);
            let normal = (object.normal_from_object * Vec3A::Y).normalize_or_zero();
            (point, normal)
        };
        let flat = match object.shape {
            Shape::Plane | Shape::Disc { .. } => Some(flat_plane()),
            _ => None,
        };
        let sphere = object.shape.bounds().map(|(low, high)| {
            // The box's eight corners in the world: their centre is the
            // box centre's image, and the farthest corner bounds the shape.
            let centre = object
                .world_from_object
                .transform_point3a((low + high) * 0.5);
            let radius = (0..8)
                .map(|corner| {
                    let pick = |bit: usize, axis: usize| {
                        if corner & bit == 0 {
                            low[axis]
                        } else {
                            high[axis]
                        }
                    };
                    let corner = Vec3A::new(pick(1, 0), pick(2, 1), pick(4, 2));
                    object
                        .world_from_object
                        .transform_point3a(corner)
                        .distance(centre)
                })
                .fold(0.0f32, f32::max);
            // Float slack, so a touching caster counts as touching.
            (centre, radius * (1.0 + 1e-4) + 1e-5)
        });
        ShadowExtent { sphere, flat }
    }
}

/// Signed heights above the plane (`point`, `normal`) that `light` occupies
/// (a sphere light spans its radius), or `None` for a directional light.
pub(super) fn light_heights(light: &Light, point: Vec3A, normal: Vec3A) -> Option<(f32, f32)> {
    let (centre, radius) = match *light {
        Light::Point { position, .. } => (position, 0.0),
        Light::Sphere { centre, radius, .. } => (centre, radius),
        Light::Directional { .. } => return None,
    };
    let height = (centre - point).dot(normal);
    Some((height - radius, height + radius))
}

/// Whether `caster` (a different object) may block `light` from some point
/// of `receiver`. Conservative: `true` unless the geometry proves otherwise.
pub(super) fn may_shadow(light: &Light, caster: &ShadowExtent, receiver: &ShadowExtent) -> bool {
    match (caster.sphere, receiver.sphere, receiver.flat) {
        // A bounded caster and a bounded receiver: the blocking segments run
        // from the receiver's sphere to the light (a ball of the light's
        // radius, or a direction at infinity); their union lies in a capsule
        // around the centres' segment (or a half-infinite cylinder along the
        // light), which the caster's sphere must reach.
        (Some((caster_centre, caster_radius)), Some((receiver_centre, receiver_radius)), _) => {
            match *light {
                Light::Directional { direction, .. } => {
                    let towards_light = -direction.normalize_or_zero();
                    let along = (caster_centre - receiver_centre)
                        .dot(towards_light)
                        .max(0.0);
                    let nearest = receiver_centre + towards_light * along;
                    nearest.distance(caster_centre) <= caster_radius + receiver_radius
                }
                Light::Point { position, .. } => {
                    distance_to_segment(caster_centre, receiver_centre, position)
                        <= caster_radius + receiver_radius
                }
                Light::Sphere { centre, radius, .. } => {
                    distance_to_segment(caster_centre, receiver_centre, centre)
                        <= caster_radius + receiver_radius.max(radius)
                }
            }
        }
        // A bounded caster over an infinite plane: the blocking segments
        // run from the plane (height 0) up to the light's heights, so the
        // caster's height interval must meet that range.
        (Some((caster_centre, caster_radius)), None, Some((point, normal))) => {
            let height = (caster_centre - point).dot(normal);
            let (low, high) = (height - caster_radius, height + caster_radius);
            match light_heights(light, point, normal) {
                Some((light_low, light_high)) => {
                    low <= light_high.max(0.0) && high >= light_low.min(0.0)
                }
                None => {
                    let Light::Directional { direction, .. } = *light else {
                        return true;
                    };
                    let light_side = -direction.dot(normal);
                    if light_side > 0.0 {
                        high >= 0.0
                    } else if light_side < 0.0 {
                        low <= 0.0
                    } else {
                        true
                    }
                }
            }
        }
        // An infinite plane as caster: it blocks only points on the other
        // side of it from the light.
        (None, Some((receiver_centre, receiver_radius)), _) => {
            let Some((point, normal)) = caster.flat else {
                return true;
            };
            let height = (receiver_centre - point).dot(normal);
            let (low, high) = (height - receiver_radius, height + receiver_radius);
            let light_side = match light_heights(light, point, normal) {
                Some((light_low, _)) if light_low > 0.0 => 1.0,
                Some((_, light_high)) if light_high < 0.0 => -1.0,
                Some(_) => return true,
                None => match *light {
                    Light::Directional { direction, .. } => -direction.dot(normal),
                    _ => return true,
                },
            };
            !(light_side > 0.0 && low > 0.0 || light_side < 0.0 && high < 0.0)
        }
        // Two infinite planes, or anything unforeseen.
        _ => true,
    }
}

pub(super) fn distance_to_segment(point: Vec3A, start: Vec3A, end: Vec3A) -> f32 {
    let segment = end - start;
    let length_squared = segment.length_squared();
    let t = if length_squared > 0.0 {
        ((point - start).dot(segment) / length_squared).clamp(0.0, 1.0)
    } else {
        0.0
    };
    point.distance(start + segment * t)
}

/// Whether a shadow Z-buffer of `light` can change the image: `false` only
/// when no object in view that the light can reach could be shadowed from
/// it by any object, itself included (Watt §9.3.4's shadow maps, skipped
/// when there is nothing to shadow). Conservative by construction:
///
/// * a receiver is an object whose bounding sphere meets the camera's view
///   cone (the infinite plane always does), except a flat, unbumped one
///   seen from the side away from the light (its samples face the camera,
///   so the light never reaches them);
/// * a receiver can shadow itself unless it is flat (plane, disc): even a
///   convex solid can, where a silhouette sample's normal is flipped to
///   face the camera;
/// * another object can shadow it unless [`may_shadow`]'s bounds prove that
///   it lies outside every segment from the receiver to the light.
///
/// A skipped light's lookups return exactly 1 (no tap taken); the taps of
/// the other lights are unchanged, each light having its own stream.
pub(crate) fn shadow_map_needed(light: &Light, context: &RenderContext, aspect: f32) -> bool {
    let scene = context.scene;
    let extents: Vec<ShadowExtent> = context.objects.iter().map(ShadowExtent::of).collect();
    let camera = &scene.camera;
    let eye = relative_to(camera.look_from, context.origin);
    let forward = (relative_to(camera.look_at, context.origin) - eye).normalize_or_zero();
    // Half the view's diagonal angle: the cone around `forward` that holds
    // the whole frustum.
    let half_tan = (camera.vertical_fov_degrees.to_radians() * 0.5).tan();
    let half_diagonal = (half_tan * (1.0 + aspect * aspect).sqrt()).atan();
    let in_view = |extent: &ShadowExtent| -> bool {
        let Some((centre, radius)) = extent.sphere else {
            return true;
        };
        let to_centre = centre - eye;
        let distance = to_centre.length();
        if distance <= radius || forward == Vec3A::ZERO {
            return true;
        }
        let angle = (to_centre.dot(forward) / distance).clamp(-1.0, 1.0).acos();
        angle - (radius / distance).min(1.0).asin() <= half_diagonal
    };
    for (receiver_index, (receiver, extent)) in context.objects.iter().zip(&extents).enumerate() {
        if !in_view(extent) {
            continue;
        }
        let material = scene.materials.get(receiver.material_index);
        let bumped = material.is_some_and(|material| {
            material.texture.is_some()
                && material.bindings.bump.is_some()
                && material.bump.scale != 0.0
        });
        if let Some((point, normal)) = extent.flat
            && !bumped
        {
            let eye_height = (eye - point).dot(normal);
            let light_away = match light_heights(light, point, normal) {
                Some((low, high)) => {
                    eye_height > 0.0 && high < 0.0 || eye_height < 0.0 && low > 0.0
                }
                None => match *light {
                    Light::Directional { direction, .. } => {
                        let light_side = -direction.dot(normal);
                        eye_height * light_side < 0.0
                    }
                    _ => false,
                },
            };
            if light_away {
                continue;
            }
        }
        // Only a flat receiver cannot shadow itself. A convex solid could
        // not either if its normals always faced out, but a shading normal
        // faces the incident ray: at a tessellated silhouette the camera
        // can reach the analytic surface from behind, the flipped normal
        // faces the light through the body, and the map rightly shadows it.
        let can_shadow_itself = !matches!(receiver.shape, Shape::Plane | Shape::Disc { .. });
        if can_shadow_itself {
            return true;
        }
        for (caster_index, caster) in extents.iter().enumerate() {
            if caster_index != receiver_index && may_shadow(light, caster, extent) {
                return true;
            }
        }
    }
    false
}
