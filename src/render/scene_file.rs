//! The scene file: TOML read with serde, every table `deny_unknown_fields`
//! (an unused key is an error, as in pbrt), errors carrying file, line,
//! column and the offending key, and paths resolved against the scene
//! file's directory.
//!
//! ```toml
//! [render]
//! size = [640, 480]
//! spp = 16
//!
//! [camera]
//! look_from = [0, 1.5, 5]
//! look_at = [0, 0.8, 0]
//! fov = 40
//!
//! [[lights]]
//! type = "sphere"
//! position = [4, 6, 3]
//! radius = 0.5
//! intensity = [60, 60, 60]
//!
//! [materials.marble]
//! model = "phong"
//! texture = { file = "marble.texl", name = "marble", parameters = { scale = 3.0 } }
//! bind = { diffuse = "color" }
//!
//! [[objects]]
//! shape = { type = "sphere", radius = 1 }
//! material = "marble"
//! translate = [0, 1, 0]
//! ```

use super::film::Filter;
use super::geometry::camera::CameraDesc;
use super::geometry::light::Light;
use super::geometry::mesh::{TriangleMesh, VaseProfile};
use super::geometry::shape::{MeshShape, SceneObject, Shape};
use super::reflection::{Distribution, FresnelMode, ReflectionModel, SurfaceCoefficients};
use super::scene::{Material, MaterialBindings, RenderSettings, Scene};
use super::shading::{OutputKind, SurfaceTexture};
use super::texturing::bump::{BumpMethod, BumpSettings};
use super::texturing::environment::{EnvironmentSection, SceneEnvironment};
use super::texturing::factory::{ParameterValue, TextureFactory, TextureRequest};
use super::texturing::image::{ImageSurfaceTexture, ImageTextureKeys, MappingSection, WrapSection};
use super::texturing::native::create_native;
use super::texturing::space::{SurfaceSpace, TextureSpace, TextureSpaceSettings};
use glam::{Affine3A, EulerRot, Quat, Vec3};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use toml::Spanned;

/// A scene-file error, positioned in the file.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneError {
    pub path: PathBuf,
    /// 1-based; 0 when the error is about the file as a whole.
    pub line: usize,
    pub column: usize,
    pub message: String,
}

impl std::fmt::Display for SceneError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.line == 0 {
            write!(f, "{}: {}", self.path.display(), self.message)
        } else {
            write!(
                f,
                "{}:{}:{}: {}",
                self.path.display(),
                self.line,
                self.column,
                self.message
            )
        }
    }
}

impl std::error::Error for SceneError {}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneSection {
    #[serde(default)]
    render: RenderSection,
    camera: CameraSection,
    #[serde(default)]
    lights: Vec<LightSection>,
    #[serde(default)]
    materials: BTreeMap<String, Spanned<MaterialSection>>,
    #[serde(default)]
    objects: Vec<ObjectSection>,
    /// Environment map for escaped rays (Watt §8.6); see `texturing::environment`.
    environment: Option<Spanned<EnvironmentSection>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RenderSection {
    size: Option<Spanned<[u32; 2]>>,
    spp: Option<Spanned<u32>>,
    max_depth: Option<u32>,
    filter: Option<FilterName>,
    background: Option<[f32; 3]>,
    ambient: Option<[f32; 3]>,
    time: Option<f32>,
    seed: Option<u64>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "snake_case")]
enum FilterName {
    Box,
    Tent,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraSection {
    look_from: [f32; 3],
    look_at: [f32; 3],
    #[serde(default = "default_up")]
    up: [f32; 3],
    /// Vertical field of view in degrees.
    fov: Spanned<f32>,
    aperture: Option<Spanned<f32>>,
}

fn default_up() -> [f32; 3] {
    [0.0, 1.0, 0.0]
}

/// A light. Flat rather than an internally tagged enum so that serde does
/// not buffer it and every bad value keeps its exact position; which keys
/// each `type` takes is checked by `build_light`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightSection {
    #[serde(rename = "type")]
    kind: Spanned<LightKind>,
    position: Option<Spanned<[f32; 3]>>,
    direction: Option<Spanned<[f32; 3]>>,
    intensity: Option<Spanned<[f32; 3]>>,
    radiance: Option<Spanned<[f32; 3]>>,
    radius: Option<Spanned<f32>>,
    samples: Option<Spanned<u32>>,
}

#[derive(Deserialize, Clone, Copy, Debug)]
#[serde(rename_all = "snake_case")]
enum LightKind {
    Point,
    Directional,
    Sphere,
}

fn default_light_samples() -> u32 {
    16
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "snake_case")]
enum ModelName {
    Phong,
    BlinnPhong,
    CookTorrance,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "snake_case")]
enum DistributionName {
    Beckmann,
    Gaussian,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "snake_case")]
enum FresnelName {
    Schlick,
    Full,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialSection {
    #[serde(default = "default_model")]
    model: ModelName,
    #[serde(default = "default_diffuse")]
    diffuse: [f32; 3],
    #[serde(default)]
    specular: Option<[f32; 3]>,
    #[serde(default = "default_shininess")]
    shininess: f32,
    #[serde(default = "default_roughness")]
    roughness: f32,
    #[serde(default = "default_distribution")]
    distribution: DistributionName,
    #[serde(default = "default_fresnel")]
    fresnel: FresnelName,
    #[serde(default)]
    mirror: [f32; 3],
    #[serde(default)]
    transmission: [f32; 3],
    #[serde(default = "default_ior")]
    ior: f32,
    #[serde(default = "default_opacity")]
    opacity: f32,
    texture: Option<Spanned<TextureSection>>,
    bind: Option<BindSection>,
    /// Multiplies the bump height (Watt §8.4); see `texturing::bump`.
    bump_scale: Option<Spanned<f32>>,
    /// "fd" (finite differences, default) or "ad" (the texture's gradient).
    bump_method: Option<Spanned<String>>,
    /// "object" (default) or "world": the space the texture sees P, N and
    /// the footprint in (`texturing::space`).
    space: Option<Spanned<String>>,
    /// Scale, rotate and translate from that space into texture space, as
    /// an object's transform takes them.
    texture_transform: Option<Spanned<TransformSection>>,
}

/// A transform as an object takes it: scale, then rotate (degrees about x,
/// then y, then z), then translate. Objects carry these keys inline; a
/// material's `texture_transform` is this table.
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct TransformSection {
    #[serde(default)]
    translate: [f32; 3],
    #[serde(default)]
    rotate: [f32; 3],
    #[serde(default)]
    scale: Option<ScaleSection>,
}

impl TransformSection {
    /// `translate · rotate · scale`, or the scale when it is zero or not
    /// finite (the caller words the error).
    fn to_affine(&self) -> Result<Affine3A, Vec3> {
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
struct TextureSection {
    /// A `.texl` file, relative to the scene file.
    file: Option<Spanned<String>>,
    /// The texture inside `file`.
    name: Option<String>,
    /// A built-in texture: "constant" or "checker".
    native: Option<Spanned<String>>,
    #[serde(default)]
    parameters: BTreeMap<String, Spanned<ParameterSection>>,
    /// An image file (PNG / JPEG / EXR), relative to the scene file; see
    /// `texturing::image` for the keys below.
    image: Option<Spanned<String>>,
    filter: Option<Spanned<String>>,
    wrap: Option<Spanned<WrapSection>>,
    mapping: Option<Spanned<MappingSection>>,
    colour_space: Option<Spanned<String>>,
    uv_scale: Option<Spanned<[f32; 2]>>,
}

#[derive(Deserialize, Clone)]
#[serde(untagged)]
enum ParameterSection {
    Bool(bool),
    Integer(i64),
    Float(f64),
    Vector(Vec<f64>),
    Text(String),
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct BindSection {
    diffuse: Option<Spanned<String>>,
    specular: Option<Spanned<String>>,
    roughness: Option<Spanned<String>>,
    opacity: Option<Spanned<String>>,
    bump: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectSection {
    shape: ShapeSection,
    material: Spanned<String>,
    #[serde(default)]
    translate: [f32; 3],
    /// Rotation in degrees about x, then y, then z.
    #[serde(default)]
    rotate: [f32; 3],
    #[serde(default)]
    scale: Option<ScaleSection>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(untagged)]
enum ScaleSection {
    Uniform(f32),
    PerAxis([f32; 3]),
}

/// A shape, flat for exact error positions like [`LightSection`].
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ShapeSection {
    #[serde(rename = "type")]
    kind: Spanned<ShapeKind>,
    radius: Option<Spanned<f32>>,
    height: Option<Spanned<f32>>,
    size: Option<Spanned<[f32; 3]>>,
    capped: Option<Spanned<bool>>,
    /// An OBJ file for `type = "mesh"`, relative to the scene file.
    file: Option<Spanned<String>>,
    /// Steps around the axis for `type = "vase"`.
    segments: Option<Spanned<u32>>,
    /// Subdivisions per Bézier patch side for `type = "teapot"`.
    subdivisions: Option<Spanned<u32>>,
}

#[derive(Deserialize, Clone, Copy, Debug)]
#[serde(rename_all = "snake_case")]
enum ShapeKind {
    Sphere,
    Plane,
    Disc,
    Box,
    Cylinder,
    Mesh,
    Vase,
    Teapot,
}

/// Reads and builds a scene file. Texture files are resolved relative to
/// the scene file and handed to `factory`.
pub fn load_scene(path: &Path, factory: &dyn TextureFactory) -> Result<Scene, SceneError> {
    let text = std::fs::read_to_string(path).map_err(|error| SceneError {
        path: path.into(),
        line: 0,
        column: 0,
        message: format!("cannot read scene file: {error}"),
    })?;
    parse_scene(&text, path, factory)
}

/// Builds a scene from TOML text; `path` names it in errors and anchors
/// relative paths.
pub fn parse_scene(
    text: &str,
    path: &Path,
    factory: &dyn TextureFactory,
) -> Result<Scene, SceneError> {
    let base_directory = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let error_at = |span: Option<Range<usize>>, message: String| {
        let (line, column) = span.map_or((0, 0), |span| line_and_column(text, span.start));
        SceneError {
            path: path.into(),
            line,
            column,
            message,
        }
    };
    let section: SceneSection = toml::from_str(text)
        .map_err(|error| error_at(error.span(), error.message().trim().to_string()))?;

    let mut settings = RenderSettings::default();
    let render = &section.render;
    if let Some(size) = &render.size {
        let [width, height] = *size.get_ref();
        if let Err(error) = super::film::validate_image_settings(width, height, 1) {
            return Err(error_at(Some(size.span()), format!("render.size: {error}")));
        }
        settings.width = width;
        settings.height = height;
    }
    if let Some(spp) = &render.spp {
        if let Err(error) = super::film::validate_image_settings(1, 1, *spp.get_ref()) {
            return Err(error_at(Some(spp.span()), format!("render.spp: {error}")));
        }
        settings.samples_per_pixel = *spp.get_ref();
    }
    if let Some(max_depth) = render.max_depth {
        settings.max_depth = max_depth;
    }
    if let Some(filter) = render.filter {
        settings.filter = match filter {
            FilterName::Box => Filter::Box,
            FilterName::Tent => Filter::Tent,
        };
    }
    if let Some(background) = render.background {
        settings.background = background.into();
    }
    if let Some(ambient) = render.ambient {
        settings.ambient = ambient.into();
    }
    if let Some(time) = render.time {
        settings.time = time;
    }
    if let Some(seed) = render.seed {
        settings.seed = seed;
    }

    let camera_section = &section.camera;
    if let Some(aperture) = camera_section
        .aperture
        .as_ref()
        .filter(|a| *a.get_ref() != 0.0)
    {
        return Err(error_at(
            Some(aperture.span()),
            "camera.aperture: only a pinhole camera (aperture = 0) is supported".into(),
        ));
    }
    let fov = *camera_section.fov.get_ref();
    if !(fov > 0.0 && fov < 180.0) {
        return Err(error_at(
            Some(camera_section.fov.span()),
            format!("camera.fov: {fov} degrees is not in (0, 180)"),
        ));
    }
    let camera = CameraDesc {
        look_from: camera_section.look_from.into(),
        look_at: camera_section.look_at.into(),
        up: camera_section.up.into(),
        vertical_fov_degrees: fov,
    };

    let lights = section
        .lights
        .iter()
        .map(|light| build_light(light, &error_at))
        .collect::<Result<Vec<_>, _>>()?;

    let mut materials = Vec::new();
    let mut material_indices = BTreeMap::new();
    for (name, material_section) in &section.materials {
        let material = build_material(name, material_section, &base_directory, factory, &error_at)?;
        material_indices.insert(name.clone(), materials.len());
        materials.push(material);
    }

    let mut objects = Vec::new();
    for object_section in &section.objects {
        let material_name = object_section.material.get_ref();
        let Some(&material_index) = material_indices.get(material_name) else {
            let known: Vec<&str> = material_indices.keys().map(String::as_str).collect();
            return Err(error_at(
                Some(object_section.material.span()),
                format!(
                    "unknown material `{material_name}` (the scene defines: {})",
                    if known.is_empty() {
                        "none".into()
                    } else {
                        known.join(", ")
                    }
                ),
            ));
        };
        let (shape, object_from_shape) =
            build_shape(&object_section.shape, &base_directory, &error_at)?;
        let world_from_object = TransformSection {
            translate: object_section.translate,
            rotate: object_section.rotate,
            scale: object_section.scale,
        }
        .to_affine()
        .map_err(|scale| {
            error_at(
                Some(object_section.material.span()),
                format!(
                    "object with material `{material_name}`: scale {scale} must be finite and non-zero"
                ),
            )
        })?;
        let mut object =
            SceneObject::new(shape, material_index, world_from_object * object_from_shape);
        if let Shape::Mesh(mesh_shape) = &object.shape {
            object.centroid_object = mesh_shape.mesh.centroid().into();
        }
        objects.push(object);
    }

    // Texture spaces need the objects' final transforms (world space).
    bind_texture_spaces(&mut materials, &objects);

    let environment = match &section.environment {
        None => None,
        Some(environment) => Some(Arc::new(
            SceneEnvironment::create(environment, &base_directory)
                .map_err(|error| error_at(error.span, error.message))?,
        )),
    };

    Ok(Scene {
        camera,
        lights,
        materials,
        objects,
        settings,
        environment,
    })
}

/// Present optional keys, by name, with their spans.
type KeySpans = Vec<(&'static str, Range<usize>)>;

/// Rejects keys that do not apply to `kind` (naming the ones that do) and
/// requires the keys that must be there.
fn check_keys(
    what: &str,
    kind_span: Range<usize>,
    present: &KeySpans,
    allowed: &[&str],
    required: &[&str],
    error_at: &dyn Fn(Option<Range<usize>>, String) -> SceneError,
) -> Result<(), SceneError> {
    for (key, span) in present {
        if !allowed.contains(key) {
            return Err(error_at(
                Some(span.clone()),
                format!(
                    "`{key}` does not apply to a {what} (it takes: {})",
                    if allowed.is_empty() {
                        "nothing more".into()
                    } else {
                        allowed.join(", ")
                    }
                ),
            ));
        }
    }
    for key in required {
        if !present.iter().any(|(present_key, _)| present_key == key) {
            return Err(error_at(
                Some(kind_span.clone()),
                format!("a {what} needs `{key}`"),
            ));
        }
    }
    Ok(())
}

fn positive(
    value: &Option<Spanned<f32>>,
    key: &str,
    error_at: &dyn Fn(Option<Range<usize>>, String) -> SceneError,
) -> Result<f32, SceneError> {
    let value = value.as_ref().expect("checked by check_keys");
    let number = *value.get_ref();
    if number > 0.0 && number.is_finite() {
        Ok(number)
    } else {
        Err(error_at(
            Some(value.span()),
            format!("`{key}` must be positive, not {number}"),
        ))
    }
}

fn build_light(
    section: &LightSection,
    error_at: &dyn Fn(Option<Range<usize>>, String) -> SceneError,
) -> Result<Light, SceneError> {
    let mut present: KeySpans = Vec::new();
    let mut note = |key: &'static str, span: Option<Range<usize>>| {
        if let Some(span) = span {
            present.push((key, span));
        }
    };
    note("position", section.position.as_ref().map(Spanned::span));
    note("direction", section.direction.as_ref().map(Spanned::span));
    note("intensity", section.intensity.as_ref().map(Spanned::span));
    note("radiance", section.radiance.as_ref().map(Spanned::span));
    note("radius", section.radius.as_ref().map(Spanned::span));
    note("samples", section.samples.as_ref().map(Spanned::span));
    let kind = *section.kind.get_ref();
    let (what, allowed, required): (&str, &[&str], &[&str]) = match kind {
        LightKind::Point => (
            "point light",
            &["position", "intensity"],
            &["position", "intensity"],
        ),
        LightKind::Directional => (
            "directional light",
            &["direction", "radiance"],
            &["direction", "radiance"],
        ),
        LightKind::Sphere => (
            "sphere light",
            &["position", "radius", "intensity", "samples"],
            &["position", "radius", "intensity"],
        ),
    };
    check_keys(
        what,
        section.kind.span(),
        &present,
        allowed,
        required,
        error_at,
    )?;
    let vector =
        |value: &Option<Spanned<[f32; 3]>>| Vec3::from(*value.as_ref().expect("checked").get_ref());
    Ok(match kind {
        LightKind::Point => Light::Point {
            position: vector(&section.position).into(),
            intensity: vector(&section.intensity),
        },
        LightKind::Directional => {
            let direction = vector(&section.direction);
            if direction.length_squared() == 0.0 || !direction.is_finite() {
                return Err(error_at(
                    section.direction.as_ref().map(Spanned::span),
                    "`direction` must be a non-zero vector".into(),
                ));
            }
            Light::Directional {
                direction: direction.normalize().into(),
                radiance: vector(&section.radiance),
            }
        }
        LightKind::Sphere => Light::Sphere {
            centre: vector(&section.position).into(),
            radius: positive(&section.radius, "radius", error_at)?,
            intensity: vector(&section.intensity),
            samples: section
                .samples
                .as_ref()
                .map_or(default_light_samples(), |samples| *samples.get_ref())
                .max(1),
        },
    })
}

/// The shape, and the fixed transform from its own space to the object's:
/// the mesh module's generated vase and teapot are z-up, the scene is
/// y-up, so they are turned by −90° about x; OBJ files are taken as y-up.
fn build_shape(
    section: &ShapeSection,
    base_directory: &Path,
    error_at: &dyn Fn(Option<Range<usize>>, String) -> SceneError,
) -> Result<(Shape, Affine3A), SceneError> {
    let mut present: KeySpans = Vec::new();
    let mut note = |key: &'static str, span: Option<Range<usize>>| {
        if let Some(span) = span {
            present.push((key, span));
        }
    };
    note("radius", section.radius.as_ref().map(Spanned::span));
    note("height", section.height.as_ref().map(Spanned::span));
    note("size", section.size.as_ref().map(Spanned::span));
    note("capped", section.capped.as_ref().map(Spanned::span));
    note("file", section.file.as_ref().map(Spanned::span));
    note("segments", section.segments.as_ref().map(Spanned::span));
    note(
        "subdivisions",
        section.subdivisions.as_ref().map(Spanned::span),
    );
    let kind = *section.kind.get_ref();
    let (what, allowed, required): (&str, &[&str], &[&str]) = match kind {
        ShapeKind::Sphere => ("sphere", &["radius"], &["radius"]),
        ShapeKind::Plane => ("plane", &[], &[]),
        ShapeKind::Disc => ("disc", &["radius"], &["radius"]),
        ShapeKind::Box => ("box", &["size"], &["size"]),
        ShapeKind::Cylinder => (
            "cylinder",
            &["radius", "height", "capped"],
            &["radius", "height"],
        ),
        ShapeKind::Mesh => ("mesh", &["file"], &["file"]),
        ShapeKind::Vase => ("vase", &["segments"], &[]),
        ShapeKind::Teapot => ("teapot", &["subdivisions"], &[]),
    };
    check_keys(
        what,
        section.kind.span(),
        &present,
        allowed,
        required,
        error_at,
    )?;
    let y_up_from_z_up = Affine3A::from_rotation_x(-std::f32::consts::FRAC_PI_2);
    match kind {
        ShapeKind::Mesh => {
            let file = section.file.as_ref().expect("checked by check_keys");
            let path = base_directory.join(file.get_ref());
            let mesh = TriangleMesh::from_obj(&path)
                .map_err(|error| error_at(Some(file.span()), error.to_string()))?;
            return Ok((
                Shape::Mesh(Arc::new(MeshShape::new(mesh))),
                Affine3A::IDENTITY,
            ));
        }
        ShapeKind::Vase => {
            let segments = section
                .segments
                .as_ref()
                .map_or(96, |s| *s.get_ref())
                .clamp(3, 4096);
            let mesh = TriangleMesh::vase(&VaseProfile::watt_vase(), segments);
            return Ok((Shape::Mesh(Arc::new(MeshShape::new(mesh))), y_up_from_z_up));
        }
        ShapeKind::Teapot => {
            let subdivisions = section
                .subdivisions
                .as_ref()
                .map_or(12, |s| *s.get_ref())
                .clamp(1, 256);
            let mesh = TriangleMesh::teapot(subdivisions);
            return Ok((Shape::Mesh(Arc::new(MeshShape::new(mesh))), y_up_from_z_up));
        }
        _ => {}
    }
    let shape = match kind {
        ShapeKind::Sphere => Shape::Sphere {
            radius: positive(&section.radius, "radius", error_at)?,
        },
        ShapeKind::Plane => Shape::Plane,
        ShapeKind::Disc => Shape::Disc {
            radius: positive(&section.radius, "radius", error_at)?,
        },
        ShapeKind::Box => {
            let size = section.size.as_ref().expect("checked");
            let extent = Vec3::from(*size.get_ref());
            if !(extent.min_element() > 0.0 && extent.is_finite()) {
                return Err(error_at(
                    Some(size.span()),
                    format!("`size` must be positive in every axis, not {extent}"),
                ));
            }
            Shape::Cuboid {
                half_size: extent * 0.5,
            }
        }
        ShapeKind::Cylinder => Shape::Cylinder {
            radius: positive(&section.radius, "radius", error_at)?,
            height: positive(&section.height, "height", error_at)?,
            capped: section
                .capped
                .as_ref()
                .is_none_or(|capped| *capped.get_ref()),
        },
        ShapeKind::Mesh | ShapeKind::Vase | ShapeKind::Teapot => unreachable!("handled above"),
    };
    Ok((shape, Affine3A::IDENTITY))
}

fn build_material(
    name: &str,
    spanned_section: &Spanned<MaterialSection>,
    base_directory: &Path,
    factory: &dyn TextureFactory,
    error_at: &dyn Fn(Option<Range<usize>>, String) -> SceneError,
) -> Result<Material, SceneError> {
    let section = spanned_section.get_ref();
    let model = match section.model {
        ModelName::Phong => ReflectionModel::Phong,
        ModelName::BlinnPhong => ReflectionModel::BlinnPhong,
        ModelName::CookTorrance => ReflectionModel::CookTorrance {
            distribution: match section.distribution {
                DistributionName::Beckmann => Distribution::Beckmann,
                DistributionName::Gaussian => Distribution::Gaussian,
            },
            fresnel: match section.fresnel {
                FresnelName::Schlick => FresnelMode::Schlick,
                FresnelName::Full => FresnelMode::Full,
            },
        },
    };
    // Phong's ks defaults to a modest white highlight; Cook–Torrance's F0
    // to 0.04, a plastic (μ = 1.5, Watt §7.6.4).
    let default_specular = match model {
        ReflectionModel::CookTorrance { .. } => [0.04; 3],
        _ => [0.3; 3],
    };
    let texture = match &section.texture {
        None => None,
        Some(texture_section) => Some(build_texture(
            name,
            texture_section,
            base_directory,
            factory,
            error_at,
        )?),
    };
    let mut bindings = MaterialBindings::default();
    if let Some(bind) = &section.bind {
        let Some(texture) = &texture else {
            return Err(error_at(
                Some(spanned_section.span()),
                format!("material `{name}` binds texture outputs but has no texture"),
            ));
        };
        let outputs = texture.outputs();
        let resolve = |binding: &Option<Spanned<String>>,
                       input: &str,
                       float_only: bool|
         -> Result<Option<usize>, SceneError> {
            let Some(binding) = binding else {
                return Ok(None);
            };
            let wanted = binding.get_ref();
            let Some(index) = outputs.iter().position(|output| &output.name == wanted) else {
                let names: Vec<&str> = outputs.iter().map(|o| o.name.as_str()).collect();
                return Err(error_at(
                    Some(binding.span()),
                    format!(
                        "bind.{input}: the texture has no output `{wanted}` (it has: {})",
                        names.join(", ")
                    ),
                ));
            };
            if float_only && outputs[index].kind != OutputKind::Float {
                return Err(error_at(
                    Some(binding.span()),
                    format!("bind.{input}: output `{wanted}` is a colour; {input} needs a float"),
                ));
            }
            Ok(Some(index))
        };
        bindings = MaterialBindings {
            diffuse: resolve(&bind.diffuse, "diffuse", false)?,
            specular: resolve(&bind.specular, "specular", false)?,
            roughness: resolve(&bind.roughness, "roughness", false)?,
            opacity: resolve(&bind.opacity, "opacity", false)?,
            bump: resolve(&bind.bump, "bump", true)?,
        };
    }
    let mut material = Material {
        name: name.into(),
        model,
        coefficients: SurfaceCoefficients {
            diffuse: section.diffuse.into(),
            specular: section.specular.unwrap_or(default_specular).into(),
            shininess: section.shininess,
            roughness: section.roughness,
        },
        mirror: section.mirror.into(),
        transmission: section.transmission.into(),
        ior: section.ior,
        opacity: section.opacity,
        texture: None,
        bindings,
        bump: build_bump_settings(section, error_at)?,
        texture_space: build_texture_space_settings(spanned_section, texture.is_some(), error_at)?,
    };
    if let Some(texture) = texture {
        if section.bind.is_none() {
            material = material.with_texture_by_convention(texture);
        } else {
            // The bindings are resolved against every output the script
            // declares (so errors name them all); then the texture is
            // re-specialised on the bound ones, the rest being dead code.
            material.texture = Some(texture);
            material
                .specialise_texture_to_bindings()
                .map_err(|message| {
                    error_at(
                        section.texture.as_ref().map(Spanned::span),
                        format!("material `{name}`: {message}"),
                    )
                })?;
        }
    }
    Ok(material)
}

/// A material's `space` and `texture_transform` (`texturing::space`).
fn build_texture_space_settings(
    spanned_section: &Spanned<MaterialSection>,
    has_texture: bool,
    error_at: &dyn Fn(Option<Range<usize>>, String) -> SceneError,
) -> Result<TextureSpaceSettings, SceneError> {
    let section = spanned_section.get_ref();
    let mut settings = TextureSpaceSettings::default();
    if let Some(space) = &section.space {
        settings.space = match space.get_ref().as_str() {
            "object" => SurfaceSpace::Object,
            "world" => SurfaceSpace::World,
            other => {
                return Err(error_at(
                    Some(space.span()),
                    format!("space `{other}` is not \"object\" or \"world\""),
                ));
            }
        };
    }
    if let Some(transform) = &section.texture_transform {
        settings.texture_from_space = transform.get_ref().to_affine().map_err(|scale| {
            error_at(
                Some(transform.span()),
                format!("texture_transform: scale {scale} must be finite and non-zero"),
            )
        })?;
    }
    let first_key = section
        .space
        .as_ref()
        .map(Spanned::span)
        .or_else(|| section.texture_transform.as_ref().map(Spanned::span));
    if let (Some(span), false) = (first_key, has_texture) {
        return Err(error_at(
            Some(span),
            "`space` and `texture_transform` apply to a material with a texture".into(),
        ));
    }
    Ok(settings)
}

fn build_bump_settings(
    section: &MaterialSection,
    error_at: &dyn Fn(Option<Range<usize>>, String) -> SceneError,
) -> Result<BumpSettings, SceneError> {
    let mut settings = BumpSettings::default();
    if let Some(scale) = &section.bump_scale {
        if !scale.get_ref().is_finite() {
            return Err(error_at(
                Some(scale.span()),
                "bump_scale must be finite".into(),
            ));
        }
        settings.scale = *scale.get_ref();
    }
    if let Some(method) = &section.bump_method {
        settings.method = match method.get_ref().as_str() {
            "fd" => BumpMethod::FiniteDifference,
            "ad" => BumpMethod::AutomaticDifferentiation,
            other => {
                return Err(error_at(
                    Some(method.span()),
                    format!("bump_method `{other}` is not \"fd\" or \"ad\""),
                ));
            }
        };
    }
    Ok(settings)
}

fn build_texture(
    material_name: &str,
    spanned_section: &Spanned<TextureSection>,
    base_directory: &Path,
    factory: &dyn TextureFactory,
    error_at: &dyn Fn(Option<Range<usize>>, String) -> SceneError,
) -> Result<Arc<dyn SurfaceTexture>, SceneError> {
    let section = spanned_section.get_ref();
    let mut parameters = BTreeMap::new();
    for (key, value) in &section.parameters {
        let converted = match value.get_ref().clone() {
            ParameterSection::Bool(flag) => ParameterValue::Bool(flag),
            ParameterSection::Integer(integer) => ParameterValue::Float(integer as f32),
            ParameterSection::Float(float) => ParameterValue::Float(float as f32),
            ParameterSection::Vector(vector) => {
                if !(2..=4).contains(&vector.len()) {
                    return Err(error_at(
                        Some(value.span()),
                        format!("parameter `{key}`: a vector needs 2, 3 or 4 numbers"),
                    ));
                }
                ParameterValue::Vector(vector.into_iter().map(|x| x as f32).collect())
            }
            ParameterSection::Text(text) => ParameterValue::Text(text),
        };
        parameters.insert(key.clone(), converted);
    }
    let image_keys_without_image = section.image.is_none()
        && (section.filter.is_some()
            || section.wrap.is_some()
            || section.mapping.is_some()
            || section.colour_space.is_some()
            || section.uv_scale.is_some());
    if image_keys_without_image {
        return Err(error_at(
            Some(spanned_section.span()),
            format!(
                "material `{material_name}`: filter, wrap, mapping, colour_space and uv_scale apply to `image` textures"
            ),
        ));
    }
    if let Some(image) = &section.image {
        if section.file.is_some() || section.native.is_some() || !section.parameters.is_empty() {
            return Err(error_at(
                Some(spanned_section.span()),
                format!(
                    "material `{material_name}`: an `image` texture takes no `file`, `native` or `parameters`"
                ),
            ));
        }
        let texture = ImageSurfaceTexture::create(
            &ImageTextureKeys {
                image,
                filter: section.filter.as_ref(),
                wrap: section.wrap.as_ref(),
                mapping: section.mapping.as_ref(),
                colour_space: section.colour_space.as_ref(),
                uv_scale: section.uv_scale.as_ref(),
                mip_mapping: factory.image_mip_mapping(),
            },
            base_directory,
        )
        .map_err(|error| {
            error_at(
                error.span,
                format!("material `{material_name}`: {}", error.message),
            )
        })?;
        return Ok(Arc::new(texture));
    }
    match (&section.file, &section.native) {
        (Some(file), None) => {
            let source_path = base_directory.join(file.get_ref());
            if !source_path.is_file() {
                return Err(error_at(
                    Some(file.span()),
                    format!(
                        "material `{material_name}`: texture file {} not found",
                        source_path.display()
                    ),
                ));
            }
            factory
                .compile(&TextureRequest {
                    source_path: &source_path,
                    texture_name: section.name.as_deref(),
                    parameters: &parameters,
                })
                .map_err(|diagnostic| {
                    error_at(
                        Some(file.span()),
                        format!(
                            "material `{material_name}`: texture failed to compile:\n{diagnostic}"
                        ),
                    )
                })
        }
        (None, Some(native)) => {
            if section.name.is_some() {
                return Err(error_at(
                    Some(spanned_section.span()),
                    "texture.name applies to .texl files, not native textures".into(),
                ));
            }
            create_native(native.get_ref(), &parameters)
                .map_err(|message| error_at(Some(native.span()), message))
        }
        _ => Err(error_at(
            Some(spanned_section.span()),
            format!(
                "material `{material_name}`: a texture needs exactly one of `file`, `native` or `image`"
            ),
        )),
    }
}

/// Wraps every textured material whose texture space is not plain object
/// space in a [`TextureSpace`], using the objects' transforms for world
/// space. Call it once, after the objects are final (the scene loader
/// does); calling it again would apply the transform twice.
pub fn bind_texture_spaces(materials: &mut [Material], objects: &[SceneObject]) {
    for material in materials {
        if material.texture_space.is_plain_object_space() {
            continue;
        }
        if let Some(texture) = material.texture.take() {
            material.texture = Some(Arc::new(TextureSpace::new(
                texture,
                material.texture_space,
                objects,
            )));
        }
    }
}

/// 1-based line and column (in characters) of a byte offset.
fn line_and_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |index| index + 1);
    (line, before[line_start..].chars().count() + 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::texturing::factory::NoTextureFactory;

    const MINIMAL: &str = r#"
[camera]
look_from = [0, 1, 5]
look_at = [0, 1, 0]
fov = 40

[materials.grey]
diffuse = [0.5, 0.5, 0.5]

[[objects]]
shape = { type = "sphere", radius = 1 }
material = "grey"
"#;

    fn parse(text: &str) -> Result<Scene, SceneError> {
        parse_scene(text, Path::new("dir/test.toml"), &NoTextureFactory)
    }

    #[test]
    fn minimal_scene_parses() {
        let scene = parse(MINIMAL).unwrap();
        assert_eq!(scene.objects.len(), 1);
        assert_eq!(scene.materials[0].coefficients.diffuse, Vec3::splat(0.5));
    }

    #[test]
    fn unknown_key_in_shape_is_named_with_position() {
        let text = MINIMAL.replace("radius = 1 }", "radius = 1, radus = 2 }");
        let error = parse(&text).unwrap_err();
        assert!(error.message.contains("radus"), "{error}");
        assert_eq!((error.line, error.column), (11, 40), "{error}");
    }

    #[test]
    fn key_of_another_shape_is_named() {
        let text = MINIMAL.replace("radius = 1 }", "radius = 1, height = 2 }");
        let error = parse(&text).unwrap_err();
        assert!(
            error
                .message
                .contains("`height` does not apply to a sphere"),
            "{error}"
        );
        assert_eq!((error.line, error.column), (11, 49), "{error}");
        let text = MINIMAL.replace("radius = 1 }", "radius = -1 }");
        let error = parse(&text).unwrap_err();
        assert!(error.message.contains("positive"), "{error}");
        let text = MINIMAL.replace(
            "type = \"sphere\", radius = 1",
            "type = \"cylinder\", radius = 1",
        );
        let error = parse(&text).unwrap_err();
        assert!(error.message.contains("needs `height`"), "{error}");
    }

    #[test]
    fn unknown_top_level_key_is_an_error() {
        let error = parse(&format!("{MINIMAL}\n[extra]\nx = 1\n")).unwrap_err();
        assert!(error.message.contains("extra"), "{error}");
        assert!(error.line > 0);
    }

    #[test]
    fn unknown_material_names_the_known_ones() {
        let text = MINIMAL.replace("material = \"grey\"", "material = \"gray\"");
        let error = parse(&text).unwrap_err();
        assert!(
            error.message.contains("gray") && error.message.contains("grey"),
            "{error}"
        );
        assert_eq!((error.line, error.column), (12, 12), "{error}");
    }

    #[test]
    fn line_and_column_count_characters() {
        assert_eq!(line_and_column("ab\ncé\nx", 6), (2, 3));
        assert_eq!(line_and_column("abc", 0), (1, 1));
    }
}
