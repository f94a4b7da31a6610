//! Local reflection models of Watt chapter 7: Phong, Blinn–Phong and
//! Cook–Torrance, plus the Fresnel formulas the tracer also uses for
//! refraction.
//!
//! Every model returns the factor that multiplies a light sample's radiance:
//! `kd (N·L) + specular term`, with the ambient term added by the integrator.

use glam::{Vec3, Vec3A};

/// The microfacet distribution of Cook–Torrance (Watt §7.6.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Distribution {
    /// D = exp(-(tan α / m)²) / (4 m² cos⁴ α) (Cook & Torrance 1982).
    Beckmann,
    /// D = exp(-(α / m)²), the simple Gaussian of Watt §7.6.1 with k = 1.
    Gaussian,
}

/// How the Fresnel term is computed from the normal-incidence reflectance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FresnelMode {
    /// F = F0 + (1 − cos φ)⁵ (1 − F0) (Schlick 1993).
    Schlick,
    /// The unpolarised formula 7.1, with μ recovered from F0 per channel.
    Full,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ReflectionModel {
    /// Specular (R·V)^n (Watt §1.4 / Phong 1975).
    Phong,
    /// Specular (N·H)^n (Blinn 1977).
    BlinnPhong,
    /// Specular D G F / (N·V) (Watt §7.6, Cook & Torrance 1982).
    CookTorrance {
        distribution: Distribution,
        fresnel: FresnelMode,
    },
}

/// The coefficients one shading sample uses, after texture modulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceCoefficients {
    pub diffuse: Vec3,
    /// Phong / Blinn–Phong: ks. Cook–Torrance: F0 per channel (metals carry
    /// their colour here, plastics ≈ 0.04 grey: Watt §7.6.4).
    pub specular: Vec3,
    /// The Phong exponent n.
    pub shininess: f32,
    /// Cook–Torrance m (rms slope).
    pub roughness: f32,
}

/// The unpolarised Fresnel reflectance (Watt eq. 7.1) in the c, g form of
/// Cook & Torrance: c = cos φ, g² = μ² + c² − 1,
/// F = ½ (g−c)²/(g+c)² [1 + (c(g+c) − 1)² / (c(g−c) + 1)²].
/// `relative_ior` is μ (transmitted over incident); total internal
/// reflection (g² < 0) gives 1.
pub fn fresnel_dielectric(cos_incident: f32, relative_ior: f32) -> f32 {
    let c = cos_incident.abs().min(1.0);
    let g_squared = relative_ior * relative_ior + c * c - 1.0;
    if g_squared <= 0.0 {
        return 1.0;
    }
    let g = g_squared.sqrt();
    let difference = g - c;
    let sum = g + c;
    let top = c * sum - 1.0;
    let bottom = c * difference + 1.0;
    (0.5 * (difference * difference) / (sum * sum) * (1.0 + (top * top) / (bottom * bottom)))
        .clamp(0.0, 1.0)
}

/// μ from normal-incidence reflectance: F0 = (μ−1)²/(μ+1)² inverted.
pub fn ior_from_f0(f0: f32) -> f32 {
    let root = f0.clamp(0.0, 0.999_999).sqrt();
    (1.0 + root) / (1.0 - root)
}

pub fn fresnel_schlick(cos_incident: f32, f0: f32) -> f32 {
    let one_minus_cos = (1.0 - cos_incident.abs().min(1.0)).max(0.0);
    f0 + (1.0 - f0) * one_minus_cos.powi(5)
}

fn fresnel_colour(mode: FresnelMode, cos_incident: f32, f0: Vec3) -> Vec3 {
    let per_channel = |f0: f32| match mode {
        FresnelMode::Schlick => fresnel_schlick(cos_incident, f0),
        FresnelMode::Full => fresnel_dielectric(cos_incident, ior_from_f0(f0)),
    };
    Vec3::new(per_channel(f0.x), per_channel(f0.y), per_channel(f0.z))
}

/// Microfacet distribution at the angle α between N and H.
pub fn microfacet_distribution(distribution: Distribution, cos_alpha: f32, m: f32) -> f32 {
    let cos_alpha = cos_alpha.clamp(1e-6, 1.0);
    let m = m.max(1e-4);
    match distribution {
        Distribution::Beckmann => {
            let cos_squared = cos_alpha * cos_alpha;
            let tan_squared = (1.0 - cos_squared) / cos_squared;
            (-tan_squared / (m * m)).exp() / (4.0 * m * m * cos_squared * cos_squared)
        }
        Distribution::Gaussian => {
            let alpha = cos_alpha.acos();
            (-(alpha / m) * (alpha / m)).exp()
        }
    }
}

/// Blinn's G = min(1, Gs, Gm) with Gm = 2(N·H)(N·V)/(V·H),
/// Gs = 2(N·H)(N·L)/(V·H) (Watt §7.6.2).
pub fn geometric_attenuation(n_dot_h: f32, n_dot_v: f32, n_dot_l: f32, v_dot_h: f32) -> f32 {
    let v_dot_h = v_dot_h.max(1e-6);
    let masking = 2.0 * n_dot_h * n_dot_v / v_dot_h;
    let shadowing = 2.0 * n_dot_h * n_dot_l / v_dot_h;
    1.0f32.min(masking).min(shadowing).max(0.0)
}

impl ReflectionModel {
    /// The factor multiplying light radiance arriving from unit direction
    /// `to_light` at a point with unit normal `n`, seen from unit `to_viewer`.
    /// Zero when the light is behind the surface.
    pub fn evaluate(
        &self,
        coefficients: &SurfaceCoefficients,
        n: Vec3A,
        to_viewer: Vec3A,
        to_light: Vec3A,
    ) -> Vec3 {
        let n_dot_l = n.dot(to_light);
        if n_dot_l <= 0.0 {
            return Vec3::ZERO;
        }
        let n_dot_v = n.dot(to_viewer).max(0.0);
        let diffuse = coefficients.diffuse * n_dot_l;
        let specular = match *self {
            // A black specular contributes nothing whatever the lobe: skip
            // the `powf` (a libm call per light sample on a diffuse-only
            // surface). The shininess is finite and non-negative and the
            // cosine in [0, 1], so the lobe is finite and 0 × lobe = 0.
            ReflectionModel::Phong | ReflectionModel::BlinnPhong
                if coefficients.specular == Vec3::ZERO =>
            {
                Vec3::ZERO
            }
            ReflectionModel::Phong => {
                // R = 2 (N·L) N − L, the mirror direction of the light.
                let reflected = n * (2.0 * n_dot_l) - to_light;
                let r_dot_v = reflected.dot(to_viewer).max(0.0);
                coefficients.specular * r_dot_v.powf(coefficients.shininess)
            }
            ReflectionModel::BlinnPhong => {
                let half = (to_light + to_viewer).normalize_or_zero();
                let n_dot_h = n.dot(half).max(0.0);
                coefficients.specular * n_dot_h.powf(coefficients.shininess)
            }
            ReflectionModel::CookTorrance {
                distribution,
                fresnel,
            } => {
                if n_dot_v <= 1e-4 {
                    Vec3::ZERO
                } else {
                    let half = (to_light + to_viewer).normalize_or_zero();
                    let n_dot_h = n.dot(half).max(0.0);
                    let v_dot_h = to_viewer.dot(half).max(0.0);
                    let d = microfacet_distribution(distribution, n_dot_h, coefficients.roughness);
                    let g = geometric_attenuation(n_dot_h, n_dot_v, n_dot_l, v_dot_h);
                    let f = fresnel_colour(fresnel, v_dot_h, coefficients.specular);
                    // Watt §7.6.4: specular component = D G F / (N·V).
                    f * (d * g / n_dot_v)
                }
            }
        };
        diffuse + specular
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Formula 7.1 in its angle form, as an independent oracle for the c, g form.
    fn fresnel_angles(phi: f32, mu: f32) -> f32 {
        let theta = (phi.sin() / mu).asin();
        let s = (phi - theta).sin().powi(2) / (phi + theta).sin().powi(2);
        let t = (phi - theta).tan().powi(2) / (phi + theta).tan().powi(2);
        0.5 * (s + t)
    }

    #[test]
    fn fresnel_cg_form_matches_angle_form() {
        for i in 1..89 {
            let phi = (i as f32).to_radians();
            for mu in [1.33f32, 1.5, 2.4] {
                let expected = fresnel_angles(phi, mu);
                let got = fresnel_dielectric(phi.cos(), mu);
                assert!(
                    (expected - got).abs() < 1e-4,
                    "phi {i} mu {mu}: {expected} vs {got}"
                );
            }
        }
        // Normal incidence: F0 = ((μ−1)/(μ+1))².
        assert!((fresnel_dielectric(1.0, 1.5) - 0.04).abs() < 1e-6);
        assert!((ior_from_f0(0.04) - 1.5).abs() < 1e-4);
        // Inside glass beyond the critical angle: total internal reflection.
        assert_eq!(fresnel_dielectric(0.3, 1.0 / 1.5), 1.0);
    }

    #[test]
    fn schlick_agrees_with_full_fresnel_at_the_ends() {
        assert!((fresnel_schlick(1.0, 0.04) - 0.04).abs() < 1e-7);
        assert!((fresnel_schlick(0.0, 0.04) - 1.0).abs() < 1e-7);
        // In between Schlick is an approximation: at 60° for μ = 1.5 the full
        // formula gives 0.0892 (hand-computed), Schlick 0.0700.
        let (full, approximate) = (fresnel_dielectric(0.5, 1.5), fresnel_schlick(0.5, 0.04));
        assert!((full - 0.0892).abs() < 1e-3, "{full}");
        assert!((approximate - 0.07).abs() < 1e-6, "{approximate}");
    }

    #[test]
    fn geometric_attenuation_is_one_at_normal_incidence() {
        assert_eq!(geometric_attenuation(1.0, 1.0, 1.0, 1.0), 1.0);
        assert!(geometric_attenuation(0.9, 0.05, 0.8, 0.7) < 0.2);
    }

    #[test]
    fn lambert_term_and_highlight_peak() {
        let coefficients = SurfaceCoefficients {
            diffuse: Vec3::splat(0.5),
            specular: Vec3::splat(0.5),
            shininess: 20.0,
            roughness: 0.2,
        };
        let n = Vec3A::Y;
        let l = Vec3A::new(1.0, 1.0, 0.0).normalize();
        let mirror = Vec3A::new(-1.0, 1.0, 0.0).normalize();
        for model in [
            ReflectionModel::Phong,
            ReflectionModel::BlinnPhong,
            ReflectionModel::CookTorrance {
                distribution: Distribution::Beckmann,
                fresnel: FresnelMode::Full,
            },
            ReflectionModel::CookTorrance {
                distribution: Distribution::Gaussian,
                fresnel: FresnelMode::Schlick,
            },
        ] {
            let at_mirror = model.evaluate(&coefficients, n, mirror, l);
            let off_mirror = model.evaluate(&coefficients, n, Vec3A::Y, l);
            assert!(at_mirror.x > off_mirror.x, "{model:?}");
            assert_eq!(model.evaluate(&coefficients, n, mirror, -l), Vec3::ZERO);
            // Off the lobe the diffuse part dominates: kd (N·L) = 0.5 cos 45°.
            assert!(off_mirror.x >= 0.5 * l.y - 1e-6);
        }
    }
}
