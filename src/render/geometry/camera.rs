//! A pinhole camera that generates rays with ray differentials
//! (Igehy 1999; pbrt-v3 §2.5.1), so every shading sample knows its footprint.

use super::frame::{frame_origin, relative_to};
use super::shape::Ray;
use glam::{DVec3, Vec3, Vec3A};

/// Where the camera is and what it sees, in exact (f64) world
/// coordinates. `vertical_fov_degrees` spans the full image height.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraDesc {
    pub look_from: DVec3,
    pub look_at: DVec3,
    pub up: Vec3,
    pub vertical_fov_degrees: f32,
}

impl CameraDesc {
    /// The exact world point a render of this camera measures its f32
    /// coordinates from (`geometry::frame`).
    pub fn frame_origin(&self) -> DVec3 {
        frame_origin(self.look_from)
    }
}

/// The differential rays for a one-sample step in film x and in film y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayDifferential {
    pub x_origin: Vec3A,
    pub x_direction: Vec3A,
    pub y_origin: Vec3A,
    pub y_direction: Vec3A,
}

/// The camera prepared for one image size, in the render frame (positions
/// relative to the frame origin it was made for).
#[derive(Clone, Copy, Debug)]
pub struct Camera {
    origin: Vec3A,
    forward: Vec3A,
    /// Film-plane vectors at unit distance, already scaled by the half
    /// extents: a film point maps to forward + sx * right + sy * up, sx, sy ∈ [-1, 1].
    right: Vec3A,
    up: Vec3A,
    width: f32,
    height: f32,
}

impl Camera {
    /// The camera of `desc` in the frame whose origin is `frame_origin`.
    pub fn new(desc: &CameraDesc, frame_origin: DVec3, width: u32, height: u32) -> Self {
        let look_from = relative_to(desc.look_from, frame_origin);
        let look_at = relative_to(desc.look_at, frame_origin);
        let forward = (look_at - look_from).normalize();
        let right_unit = forward.cross(Vec3A::from(desc.up)).normalize();
        let up_unit = right_unit.cross(forward);
        let half_height = (desc.vertical_fov_degrees.to_radians() * 0.5).tan();
        let half_width = half_height * width as f32 / height as f32;
        Self {
            origin: look_from,
            forward,
            right: right_unit * half_width,
            up: up_unit * half_height,
            width: width as f32,
            height: height as f32,
        }
    }

    /// The (unnormalised) direction through film point (x, y) in pixels,
    /// x to the right and y down from the top-left corner.
    fn direction_through(&self, film_x: f32, film_y: f32) -> Vec3A {
        let screen_x = 2.0 * film_x / self.width - 1.0;
        let screen_y = 1.0 - 2.0 * film_y / self.height;
        self.forward + self.right * screen_x + self.up * screen_y
    }

    /// The primary ray through a film point, with differentials for a step
    /// of `differential_scale` pixels (1/sqrt(spp): pbrt's ScaleDifferentials,
    /// so the footprint shrinks as samples get denser).
    pub fn generate_ray(
        &self,
        film_x: f32,
        film_y: f32,
        differential_scale: f32,
    ) -> (Ray, RayDifferential) {
        (
            self.primary_ray(film_x, film_y),
            self.ray_differential(film_x, film_y, differential_scale),
        )
    }

    /// The primary ray of [`Camera::generate_ray`] alone, for a tracer that
    /// asks for the differential only where a hit reads it.
    #[inline]
    pub fn primary_ray(&self, film_x: f32, film_y: f32) -> Ray {
        let direction = self.direction_through(film_x, film_y);
        Ray::new(self.origin, direction * direction.length_recip())
    }

    /// The differential of [`Camera::generate_ray`] alone: the same
    /// arithmetic from the same film point, so computing it later gives the
    /// same bits as computing it with the ray.
    #[inline]
    pub fn ray_differential(
        &self,
        film_x: f32,
        film_y: f32,
        differential_scale: f32,
    ) -> RayDifferential {
        let direction = self.direction_through(film_x, film_y);
        let step_x =
            (self.direction_through(film_x + 1.0, film_y) - direction) * differential_scale;
        let step_y =
            (self.direction_through(film_x, film_y + 1.0) - direction) * differential_scale;
        let inverse_length = direction.length_recip();
        RayDifferential {
            x_origin: self.origin,
            x_direction: ((direction + step_x) * inverse_length).normalize(),
            y_origin: self.origin,
            y_direction: ((direction + step_y) * inverse_length).normalize(),
        }
    }

    /// Projects a world point to film coordinates (pixels) and its depth
    /// along the view axis; `None` behind the camera.
    pub fn project(&self, p: Vec3A) -> Option<(f32, f32, f32)> {
        let relative = p - self.origin;
        let depth = relative.dot(self.forward);
        if depth <= 0.0 {
            return None;
        }
        let screen_x = relative.dot(self.right) / (depth * self.right.length_squared());
        let screen_y = relative.dot(self.up) / (depth * self.up.length_squared());
        Some((
            (screen_x + 1.0) * 0.5 * self.width,
            (1.0 - screen_y) * 0.5 * self.height,
            depth,
        ))
    }

    pub fn origin(&self) -> Vec3A {
        self.origin
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn test_camera() -> Camera {
        Camera::new(
            &CameraDesc {
                look_from: DVec3::new(0.0, 1.0, 5.0),
                look_at: DVec3::new(0.0, 1.0, 0.0),
                up: Vec3::Y,
                vertical_fov_degrees: 60.0,
            },
            DVec3::ZERO,
            200,
            100,
        )
    }

    #[test]
    fn centre_ray_looks_at_target_and_projects_back() {
        let camera = test_camera();
        let (ray, _) = camera.generate_ray(100.0, 50.0, 1.0);
        assert!((ray.direction - Vec3A::NEG_Z).length() < 1e-6);
        let p = ray.at(3.0) + Vec3A::new(0.3, -0.2, 0.0);
        let (ray2, _) = {
            let (x, y, _) = camera.project(p).unwrap();
            camera.generate_ray(x, y, 1.0)
        };
        let to_p = (p - camera.origin()).normalize();
        assert!((ray2.direction - to_p).length() < 1e-5);
    }

    /// The ray and the differential computed apart (the tracer asks for
    /// the differential only where a hit reads it) are generate_ray's bits.
    #[test]
    fn primary_ray_and_differential_apart_are_generate_rays() {
        let camera = test_camera();
        for (x, y) in [(0.0, 0.0), (100.25, 50.75), (199.9, 99.9), (3.5, 71.0)] {
            let (ray, differential) = camera.generate_ray(x, y, 0.25);
            assert_eq!(camera.primary_ray(x, y), ray);
            assert_eq!(camera.ray_differential(x, y, 0.25), differential);
        }
    }

    #[test]
    fn top_edge_is_half_fov_up() {
        let camera = test_camera();
        let (ray, differential) = camera.generate_ray(100.0, 0.0, 1.0);
        let angle = ray.direction.y.atan2(-ray.direction.z).to_degrees();
        assert!((angle - 30.0).abs() < 1e-3);
        // A step down in film y tilts the differential ray downwards.
        assert!(differential.y_direction.y < ray.direction.y);
    }
}
