//! Lights: point, directional and spherical area lights (soft shadows).
//!
//! All three are evaluated the Whitted way: each gives one or more
//! (direction, distance, radiance) samples towards a shading point, and a
//! shadow ray decides whether each sample is visible (Watt §10.3.1).
//!
//! A scene holds its lights with exact world positions ([`LightDesc`],
//! f64); a render samples them in its frame ([`Light`], f32 relative to the
//! frame origin, `geometry::frame`), where `LightDesc::in_frame` put them.

use super::frame::relative_to;
use glam::{DVec3, Vec3, Vec3A};
use std::f32::consts::TAU;

/// A light whose position is a `P`: `Vec3A` in the render frame (what the
/// integrators sample), `DVec3` in the scene ([`LightDesc`]).
#[derive(Clone, Debug, PartialEq)]
pub enum Light<P = Vec3A> {
    /// Radiant intensity `intensity` at `position`, falling off as 1/d².
    Point { position: P, intensity: Vec3 },
    /// Light arriving along `direction` (the way it travels) with
    /// irradiance `radiance` on a surface facing it.
    Directional { direction: Vec3A, radiance: Vec3 },
    /// A sphere of radius `radius` with total intensity `intensity`,
    /// sampled `samples` times per shading point for the penumbra.
    Sphere {
        centre: P,
        radius: f32,
        intensity: Vec3,
        samples: u32,
    },
}

/// One light sample as seen from a shading point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit direction from the shading point towards the light.
    pub direction: Vec3A,
    /// Distance to the sampled point on the light (∞ for directional).
    pub distance: f32,
    /// The light's contribution before the reflection model and shadowing,
    /// as if the whole light shone from the sampled point (the caller
    /// averages over the samples it takes).
    pub radiance: Vec3,
}

/// A light as the scene holds it: positions exact in world space.
pub type LightDesc = Light<DVec3>;

impl LightDesc {
    /// This light in the render frame whose origin is `origin`: its
    /// position relative to the origin, rounded to f32 once.
    pub fn in_frame(&self, origin: DVec3) -> Light {
        match *self {
            Light::Point {
                position,
                intensity,
            } => Light::Point {
                position: relative_to(position, origin),
                intensity,
            },
            Light::Directional {
                direction,
                radiance,
            } => Light::Directional {
                direction,
                radiance,
            },
            Light::Sphere {
                centre,
                radius,
                intensity,
                samples,
            } => Light::Sphere {
                centre: relative_to(centre, origin),
                radius,
                intensity,
                samples,
            },
        }
    }
}

impl<P> Light<P> {
    pub fn sample_count(&self) -> u32 {
        match self {
            Light::Sphere { samples, .. } => (*samples).max(1),
            _ => 1,
        }
    }
}

impl Light {
    /// A sample towards `p` in stratum `stratum` of `strata` (the sphere
    /// light stratifies cos θ); `(u1, u2)` are uniform in [0, 1) (only the
    /// sphere light uses them).
    #[inline]
    pub fn sample(&self, p: Vec3A, stratum: u32, strata: u32, u1: f32, u2: f32) -> LightSample {
        match *self {
            Light::Point {
                position,
                intensity,
            } => {
                let to_light = position - p;
                let distance = to_light.length();
                LightSample {
                    direction: to_light / distance,
                    distance,
                    radiance: intensity / (distance * distance),
                }
            }
            Light::Directional {
                direction,
                radiance,
            } => LightSample {
                direction: -direction,
                distance: f32::INFINITY,
                radiance,
            },
            Light::Sphere {
                centre,
                radius,
                intensity,
                ..
            } => {
                let strata = strata.max(1);
                let to_centre = centre - p;
                let centre_distance = to_centre.length();
                let axis = to_centre / centre_distance;
                let weight = intensity;
                if centre_distance <= radius {
                    // Inside the light: treat it as a point at its centre.
                    return LightSample {
                        direction: axis,
                        distance: centre_distance,
                        radiance: weight / (centre_distance * centre_distance).max(1e-8),
                    };
                }
                // Uniform directions in the cone the sphere subtends
                // (pbrt-v3 §14.2.2), stratified in cos θ by sample index.
                let sin_max_squared = (radius / centre_distance).powi(2);
                let cos_max = (1.0 - sin_max_squared).max(0.0).sqrt();
                let stratified = (stratum as f32 + u1) / strata as f32;
                let cos_theta = 1.0 - stratified * (1.0 - cos_max);
                let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
                let phi = TAU * u2;
                let (tangent, bitangent) = orthonormal_basis(axis);
                let direction = (tangent * (sin_theta * phi.cos())
                    + bitangent * (sin_theta * phi.sin())
                    + axis * cos_theta)
                    .normalize();
                // Distance to the near side of the sphere along `direction`.
                let projection = direction.dot(to_centre);
                let half_chord_squared = (radius * radius
                    - (centre_distance * centre_distance - projection * projection))
                    .max(0.0);
                let distance = (projection - half_chord_squared.sqrt()).max(1e-6);
                LightSample {
                    direction,
                    distance,
                    radiance: weight / (distance * distance),
                }
            }
        }
    }
}

/// Two unit vectors completing `n` to a right-handed orthonormal basis
/// (Duff et al. 2017, "Building an orthonormal basis, revisited").
pub fn orthonormal_basis(n: Vec3A) -> (Vec3A, Vec3A) {
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3A::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3A::new(b, sign + n.y * n.y * a, -n.y),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_light_falls_off_with_inverse_square() {
        let light = Light::Point {
            position: Vec3A::new(0.0, 4.0, 0.0),
            intensity: Vec3::splat(16.0),
        };
        let sample = light.sample(Vec3A::ZERO, 0, 1, 0.0, 0.0);
        assert_eq!(sample.direction, Vec3A::Y);
        assert!((sample.radiance.x - 1.0).abs() < 1e-6);
    }

    #[test]
    fn sphere_light_samples_lie_on_the_sphere() {
        let centre = Vec3A::new(1.0, 5.0, -2.0);
        let light = Light::Sphere {
            centre,
            radius: 0.5,
            intensity: Vec3::ONE,
            samples: 8,
        };
        let p = Vec3A::new(0.2, 0.0, 0.3);
        for index in 0..8 {
            let sample = light.sample(p, index, 8, 0.37, index as f32 / 8.0);
            let on_light = p + sample.direction * sample.distance;
            assert!(((on_light - centre).length() - 0.5).abs() < 1e-3);
        }
    }

    #[test]
    fn basis_is_orthonormal() {
        for n in [
            Vec3A::X,
            Vec3A::NEG_Z,
            Vec3A::new(0.3, -0.4, 0.866).normalize(),
        ] {
            let (t, b) = orthonormal_basis(n);
            assert!(t.dot(n).abs() < 1e-6 && b.dot(n).abs() < 1e-6 && t.dot(b).abs() < 1e-6);
            assert!((t.cross(b) - n).length() < 1e-5);
        }
    }
}
