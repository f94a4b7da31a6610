//! An orthonormal frame: the position and orientation of an intermediate
//! surface (or an environment map) in the space its caller works in.

use glam::Vec3;

/// A right-handed orthonormal frame: `axis_u × axis_v = axis_w`.
///
/// `local_from_world` and `world_from_local` below convert points and
/// directions; the frame never scales (each surface carries its own scale
/// parameters, as Bier and Sloan's surfaces do).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub origin: Vec3,
    pub axis_u: Vec3,
    pub axis_v: Vec3,
    pub axis_w: Vec3,
}

impl Default for Frame {
    /// The identity frame: origin 0, axes x, y, z.
    fn default() -> Self {
        Frame {
            origin: Vec3::ZERO,
            axis_u: Vec3::X,
            axis_v: Vec3::Y,
            axis_w: Vec3::Z,
        }
    }
}

impl Frame {
    /// A frame at `origin` whose third axis is `axis_w` (the plane's normal,
    /// the cylinder's axis, the sphere's pole) and whose first axis is the
    /// part of `reference_u` perpendicular to it (the direction of θ = 0 or
    /// of increasing u).
    ///
    /// Degenerate input is repaired, never rejected: a zero or non-finite
    /// `axis_w` becomes +Z, and a `reference_u` parallel to `axis_w` (or zero)
    /// is replaced by an arbitrary perpendicular vector, so the frame is
    /// always orthonormal.
    pub fn new(origin: Vec3, axis_w: Vec3, reference_u: Vec3) -> Frame {
        let axis_w = axis_w
            .try_normalize()
            .filter(|w| w.is_finite())
            .unwrap_or(Vec3::Z);
        // Gram–Schmidt: remove the part of the reference along w.
        let projected = reference_u - reference_u.dot(axis_w) * axis_w;
        let axis_u = projected
            .try_normalize()
            .filter(|u| u.is_finite() && u.dot(axis_w).abs() < 1e-3)
            .unwrap_or_else(|| axis_w.any_orthonormal_vector());
        let axis_v = axis_w.cross(axis_u);
        let origin = if origin.is_finite() {
            origin
        } else {
            Vec3::ZERO
        };
        Frame {
            origin,
            axis_u,
            axis_v,
            axis_w,
        }
    }

    /// A translated copy of the identity frame.
    pub fn at(origin: Vec3) -> Frame {
        Frame {
            origin,
            ..Frame::default()
        }
    }

    /// Coordinates of a point in this frame.
    pub fn point_to_local(&self, point: Vec3) -> Vec3 {
        self.direction_to_local(point - self.origin)
    }

    /// Coordinates of a direction (no translation) in this frame.
    pub fn direction_to_local(&self, direction: Vec3) -> Vec3 {
        Vec3::new(
            direction.dot(self.axis_u),
            direction.dot(self.axis_v),
            direction.dot(self.axis_w),
        )
    }

    /// The point with local coordinates `local`.
    pub fn point_to_world(&self, local: Vec3) -> Vec3 {
        self.origin + self.direction_to_world(local)
    }

    /// The direction with local coordinates `local`.
    pub fn direction_to_world(&self, local: Vec3) -> Vec3 {
        local.x * self.axis_u + local.y * self.axis_v + local.z * self.axis_w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degenerate_axes_are_repaired_to_an_orthonormal_frame() {
        for (w, u) in [
            (Vec3::ZERO, Vec3::X),
            (Vec3::Z, Vec3::Z),
            (Vec3::new(f32::NAN, 0.0, 1.0), Vec3::ZERO),
            (Vec3::new(1.0, 2.0, 3.0), Vec3::new(2.0, 4.0, 6.0)),
        ] {
            let frame = Frame::new(Vec3::ZERO, w, u);
            assert!((frame.axis_u.length() - 1.0).abs() < 1e-6);
            assert!((frame.axis_w.length() - 1.0).abs() < 1e-6);
            assert!(frame.axis_u.dot(frame.axis_w).abs() < 1e-6);
            assert!((frame.axis_u.cross(frame.axis_v) - frame.axis_w).length() < 1e-5);
        }
    }

    #[test]
    fn local_and_world_round_trip() {
        let frame = Frame::new(Vec3::new(1.0, -2.0, 0.5), Vec3::new(0.3, 1.0, 0.2), Vec3::X);
        let p = Vec3::new(0.7, 3.0, -1.25);
        assert!((frame.point_to_world(frame.point_to_local(p)) - p).length() < 1e-5);
    }
}
