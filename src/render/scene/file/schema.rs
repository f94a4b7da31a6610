//! The scene file's schema: one serde type per table, every one
//! `deny_unknown_fields` (an unused key is an error, as in pbrt), and the
//! values that carry an error position `Spanned`. Lights and shapes are
//! flat tables rather than tagged enums, so that serde does not buffer
//! them and each bad value keeps its exact position; which keys each
//! `type` takes is checked by the builders (`build.rs`).
//!
//! The keys a texture or the environment reads beyond these (an image's
//! `wrap` and `mapping`, the `environment` table) are declared by the
//! texturing module that builds from them (`texturing::image`,
//! `texturing::environment`): scenes may import textures, not the reverse.

use crate::render::texturing::environment::EnvironmentSection;
use crate::render::texturing::image::{MappingSection, WrapSection};
use glam::{Affine3A, EulerRot, Quat, Vec3};
use serde::{Deserialize, Deserializer};
use std::collections::BTreeMap;
use toml::Spanned;

/// An array of exactly `N` values. Serde reads a TOML array into `[T; N]`
/// by taking the first `N` elements and ignoring the rest, so
/// `size = [64, 48, 3]` would pass; this type rejects any other length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Exact<T, const N: usize>(pub [T; N]);

/// Three numbers: a direction, a colour, angles.
pub type Vector3 = Exact<f32, 3>;

/// Three numbers that place something in the world (a camera, a light, an
/// object's translation): read as f64, so a scene far from the origin is
/// placed exactly (`geometry::frame`).
pub type Point3 = Exact<f64, 3>;

impl<'de, T: Deserialize<'de>, const N: usize> Deserialize<'de> for Exact<T, N> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let values = Vec::<T>::deserialize(deserializer)?;
        let count = values.len();
        values.try_into().map(Exact).map_err(|_| {
            serde::de::Error::custom(format!("expected an array of {N} values, found {count}"))
        })
    }
}

impl From<Vector3> for Vec3 {
    fn from(value: Vector3) -> Vec3 {
        Vec3::from(value.0)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneSection {
    #[serde(default)]
    pub render: RenderSection,
    pub camera: CameraSection,
    #[serde(default)]
    pub lights: Vec<LightSection>,
    #[serde(default)]
    pub materials: BTreeMap<String, Spanned<MaterialSection>>,
    #[serde(default)]
    pub objects: Vec<ObjectSection>,
    /// Environment map for escaped rays (Watt §8.6); see `texturing::environment`.
    pub environment: Option<Spanned<EnvironmentSection>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RenderSection {
    pub size: Option<Spanned<Exact<u32, 2>>>,
    pub spp: Option<Spanned<u32>>,
    pub max_depth: Option<Spanned<u32>>,
    pub filter: Option<FilterName>,
    pub background: Option<Spanned<Vector3>>,
    pub ambient: Option<Spanned<Vector3>>,
    pub time: Option<Spanned<f32>>,
    pub seed: Option<u64>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "snake_case")]
pub enum FilterName {
    Box,
    Tent,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSection {
    pub look_from: Spanned<Point3>,
    pub look_at: Spanned<Point3>,
    pub up: Option<Spanned<Vector3>>,
    /// Vertical field of view in degrees.
    pub fov: Spanned<f32>,
    pub aperture: Option<Spanned<f32>>,
}

/// The camera's `up` when the scene gives none.
pub const DEFAULT_UP: Vec3 = Vec3::Y;

/// A light. Flat rather than an internally tagged enum so that serde does
/// not buffer it and every bad value keeps its exact position; which keys
/// each `type` takes is checked by `build_light`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightSection {
    #[serde(rename = "type")]
    pub kind: Spanned<LightKind>,
    pub position: Option<Spanned<Point3>>,
    pub direction: Option<Spanned<Vector3>>,
    pub intensity: Option<Spanned<Vector3>>,
    pub radiance: Option<Spanned<Vector3>>,
    pub radius: Option<Spanned<f32>>,
    pub samples: Option<Spanned<u32>>,
}

#[derive(Deserialize, Clone, Copy, Debug)]
#[serde(rename_all = "snake_case")]
pub enum LightKind {
    Point,
    Directional,
    Sphere,
}

pub fn default_light_samples() -> u32 {
    16
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "snake_case")]
pub enum ModelName {
    Phong,
    BlinnPhong,
    CookTorrance,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "snake_case")]
pub enum DistributionName {
    Beckmann,
    Gaussian,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "snake_case")]
pub enum FresnelName {
    Schlick,
    Full,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSection {
    #[serde(default = "default_model")]
    pub model: ModelName,
    pub diffuse: Option<Spanned<Vector3>>,
    pub specular: Option<Spanned<Vector3>>,
    pub shininess: Option<Spanned<f32>>,
    pub roughness: Option<Spanned<f32>>,
    #[serde(default = "default_distribution")]
    pub distribution: DistributionName,
    #[serde(default = "default_fresnel")]
    pub fresnel: FresnelName,
    pub mirror: Option<Spanned<Vector3>>,
    pub transmission: Option<Spanned<Vector3>>,
    pub ior: Option<Spanned<f32>>,
    pub opacity: Option<Spanned<f32>>,
    pub texture: Option<Spanned<TextureSection>>,
    pub bind: Option<BindSection>,
    /// Multiplies the bump height (Watt §8.4); see `texturing::bump`.
    pub bump_scale: Option<Spanned<f32>>,
    /// "fd" (finite differences, default) or "ad" (the texture's gradient).
    pub bump_method: Option<Spanned<String>>,
    /// "object" (default) or "world": the space the texture sees P, N and
    /// the footprint in (`texturing::space`).
    pub space: Option<Spanned<String>>,
    /// Scale, rotate and translate from that space into texture space, as
    /// an object's transform takes them.
    pub texture_transform: Option<Spanned<TransformSection>>,
}

/// A transform as an object takes it: scale, then rotate (degrees about x,
/// then y, then z), then translate. Objects carry these keys inline; a
/// material's `texture_transform` is this table.
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct TransformSection {
    pub translate: Option<Spanned<Vector3>>,
    pub rotate: Option<Spanned<Vector3>>,
    pub scale: Option<Spanned<ScaleSection>>,
}

/// A transform key whose value cannot place anything: which key, where,
/// and what it holds (the caller words the error).
#[derive(Clone, Debug, PartialEq)]
pub struct TransformError {
    pub key: &'static str,
    pub span: Option<std::ops::Range<usize>>,
    pub value: Vec3,
}

impl TransformError {
    /// "`rotate` [NaN, 0, 0] must be finite" (a scale also non-zero).
    pub fn message(&self) -> String {
        let requirement = if self.key == "scale" {
            "finite and non-zero"
        } else {
            "finite"
        };
        format!("`{}` {} must be {requirement}", self.key, self.value)
    }
}

impl TransformSection {
    /// `translate · rotate · scale`, or the key whose value is not finite
    /// (or, for the scale, zero).
    pub fn to_affine(&self) -> Result<Affine3A, TransformError> {
        let key_value = |key: &'static str, value: &Option<Spanned<Vector3>>, default: Vec3| {
            let vector = value.as_ref().map_or(default, |v| Vec3::from(*v.get_ref()));
            if vector.is_finite() {
                Ok(vector)
            } else {
                Err(TransformError {
                    key,
                    span: value.as_ref().map(Spanned::span),
                    value: vector,
                })
            }
        };
        let translate = key_value("translate", &self.translate, Vec3::ZERO)?;
        let rotate = key_value("rotate", &self.rotate, Vec3::ZERO)?;
        let scale = match self.scale.as_ref().map(|s| *s.get_ref()) {
            None => Vec3::ONE,
            Some(ScaleSection::Uniform(factor)) => Vec3::splat(factor),
            Some(ScaleSection::PerAxis(factors)) => factors.into(),
        };
        if scale.cmpeq(Vec3::ZERO).any() || !scale.is_finite() {
            return Err(TransformError {
                key: "scale",
                span: self.scale.as_ref().map(Spanned::span),
                value: scale,
            });
        }
        let [rx, ry, rz] = rotate.to_array().map(f32::to_radians);
        Ok(Affine3A::from_scale_rotation_translation(
            scale,
            Quat::from_euler(EulerRot::ZYX, rz, ry, rx),
            translate,
        ))
    }
}

fn default_model() -> ModelName {
    ModelName::Phong
}
fn default_distribution() -> DistributionName {
    DistributionName::Beckmann
}
fn default_fresnel() -> FresnelName {
    FresnelName::Full
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TextureSection {
    /// A `.texl` file, relative to the scene file.
    pub file: Option<Spanned<String>>,
    /// The texture inside `file`.
    pub name: Option<String>,
    /// A built-in texture: "constant" or "checker".
    pub native: Option<Spanned<String>>,
    /// The noise lattice of a `.texl` texture's noise, turbulence and fbm:
    /// "perlin" (the reference, period 256) or "long" (period 2^32).
    pub lattice: Option<Spanned<String>>,
    #[serde(default)]
    pub parameters: BTreeMap<String, Spanned<ParameterSection>>,
    /// An image file (PNG / JPEG / EXR), relative to the scene file; see
    /// `texturing::image` for the keys below.
    pub image: Option<Spanned<String>>,
    pub filter: Option<Spanned<String>>,
    pub wrap: Option<Spanned<WrapSection>>,
    pub mapping: Option<Spanned<MappingSection>>,
    pub colour_space: Option<Spanned<String>>,
    pub uv_scale: Option<Spanned<[f32; 2]>>,
}

#[derive(Deserialize, Clone)]
#[serde(untagged)]
pub enum ParameterSection {
    Bool(bool),
    Integer(i64),
    Float(f64),
    Vector(Vec<f64>),
    Text(String),
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct BindSection {
    pub diffuse: Option<Spanned<String>>,
    pub specular: Option<Spanned<String>>,
    pub roughness: Option<Spanned<String>>,
    pub opacity: Option<Spanned<String>>,
    pub bump: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSection {
    pub shape: ShapeSection,
    pub material: Spanned<String>,
    pub translate: Option<Spanned<Point3>>,
    /// Rotation in degrees about x, then y, then z.
    pub rotate: Option<Spanned<Vector3>>,
    pub scale: Option<Spanned<ScaleSection>>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(untagged, expecting = "`scale` is a number or an array of 3 numbers")]
pub enum ScaleSection {
    Uniform(f32),
    PerAxis(Vector3),
}

/// A shape, flat for exact error positions like [`LightSection`].
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShapeSection {
    #[serde(rename = "type")]
    pub kind: Spanned<ShapeKind>,
    pub radius: Option<Spanned<f32>>,
    pub height: Option<Spanned<f32>>,
    pub size: Option<Spanned<Vector3>>,
    pub capped: Option<Spanned<bool>>,
    /// An OBJ file for `type = "mesh"`, relative to the scene file.
    pub file: Option<Spanned<String>>,
    /// Steps around the axis for `type = "vase"`.
    pub segments: Option<Spanned<u32>>,
    /// Subdivisions per Bézier patch side for `type = "teapot"`.
    pub subdivisions: Option<Spanned<u32>>,
}

#[derive(Deserialize, Clone, Copy, Debug)]
#[serde(rename_all = "snake_case")]
pub enum ShapeKind {
    Sphere,
    Plane,
    Disc,
    Box,
    Cylinder,
    Mesh,
    Vase,
    Teapot,
}
