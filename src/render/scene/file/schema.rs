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
use serde::Deserialize;
use std::collections::BTreeMap;
use toml::Spanned;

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
    pub size: Option<Spanned<[u32; 2]>>,
    pub spp: Option<Spanned<u32>>,
    pub max_depth: Option<u32>,
    pub filter: Option<FilterName>,
    pub background: Option<[f32; 3]>,
    pub ambient: Option<[f32; 3]>,
    pub time: Option<f32>,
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
    pub look_from: [f32; 3],
    pub look_at: [f32; 3],
    #[serde(default = "default_up")]
    pub up: [f32; 3],
    /// Vertical field of view in degrees.
    pub fov: Spanned<f32>,
    pub aperture: Option<Spanned<f32>>,
}

fn default_up() -> [f32; 3] {
    [0.0, 1.0, 0.0]
}

/// A light. Flat rather than an internally tagged enum so that serde does
/// not buffer it and every bad value keeps its exact position; which keys
/// each `type` takes is checked by `build_light`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightSection {
    #[serde(rename = "type")]
    pub kind: Spanned<LightKind>,
    pub position: Option<Spanned<[f32; 3]>>,
    pub direction: Option<Spanned<[f32; 3]>>,
    pub intensity: Option<Spanned<[f32; 3]>>,
    pub radiance: Option<Spanned<[f32; 3]>>,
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
    #[serde(default = "default_diffuse")]
    pub diffuse: [f32; 3],
    #[serde(default)]
    pub specular: Option<[f32; 3]>,
    #[serde(default = "default_shininess")]
    pub shininess: f32,
    #[serde(default = "default_roughness")]
    pub roughness: f32,
    #[serde(default = "default_distribution")]
    pub distribution: DistributionName,
    #[serde(default = "default_fresnel")]
    pub fresnel: FresnelName,
    #[serde(default)]
    pub mirror: [f32; 3],
    #[serde(default)]
    pub transmission: [f32; 3],
    #[serde(default = "default_ior")]
    pub ior: f32,
    #[serde(default = "default_opacity")]
    pub opacity: f32,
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
    #[serde(default)]
    pub translate: [f32; 3],
    #[serde(default)]
    pub rotate: [f32; 3],
    #[serde(default)]
    pub scale: Option<ScaleSection>,
}

impl TransformSection {
    /// `translate · rotate · scale`, or the scale when it is zero or not
    /// finite (the caller words the error).
    pub fn to_affine(&self) -> Result<Affine3A, Vec3> {
        let scale = match self.scale {
            None => Vec3::ONE,
            Some(ScaleSection::Uniform(factor)) => Vec3::splat(factor),
            Some(ScaleSection::PerAxis(factors)) => factors.into(),
        };
        if scale.cmpeq(Vec3::ZERO).any() || !scale.is_finite() {
            return Err(scale);
        }
        let [rx, ry, rz] = self.rotate.map(f32::to_radians);
        let affine = Affine3A::from_scale_rotation_translation(
            scale,
            Quat::from_euler(EulerRot::ZYX, rz, ry, rx),
            self.translate.into(),
        );
        if affine.is_finite() {
            Ok(affine)
        } else {
            Err(scale)
        }
    }
}

fn default_model() -> ModelName {
    ModelName::Phong
}
fn default_diffuse() -> [f32; 3] {
    [0.8, 0.8, 0.8]
}
fn default_shininess() -> f32 {
    32.0
}
fn default_roughness() -> f32 {
    0.3
}
fn default_distribution() -> DistributionName {
    DistributionName::Beckmann
}
fn default_fresnel() -> FresnelName {
    FresnelName::Full
}
fn default_ior() -> f32 {
    1.5
}
fn default_opacity() -> f32 {
    1.0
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
    #[serde(default)]
    pub translate: [f32; 3],
    /// Rotation in degrees about x, then y, then z.
    #[serde(default)]
    pub rotate: [f32; 3],
    #[serde(default)]
    pub scale: Option<ScaleSection>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(untagged)]
pub enum ScaleSection {
    Uniform(f32),
    PerAxis([f32; 3]),
}

/// A shape, flat for exact error positions like [`LightSection`].
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShapeSection {
    #[serde(rename = "type")]
    pub kind: Spanned<ShapeKind>,
    pub radius: Option<Spanned<f32>>,
    pub height: Option<Spanned<f32>>,
    pub size: Option<Spanned<[f32; 3]>>,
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
