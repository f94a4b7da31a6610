//! Builders: each turns one table of the scene file's schema into the
//! renderer's type, checking what serde cannot (which keys a light or shape
//! `type` takes, ranges, names), and positions every error at its key.
//! A texture table is handed to the texture that builds from it
//! (`texturing::native`, `texturing::image`, or the `TextureFactory` for
//! `.texl` files).

use super::error::{ErrorAt, SceneError};
use super::schema::{
    CameraSection, DEFAULT_UP, DistributionName, FilterName, FresnelName, LightKind, LightSection,
    MaterialSection, ModelName, ObjectSection, ParameterSection, Point3, RenderSection, ShapeKind,
    ShapeSection, TextureSection, TransformSection, Vector3, default_light_samples,
};
use super::values::{
    LIGHT_SAMPLES, SHININESS, TEAPOT_SUBDIVISIONS, VASE_SEGMENTS, colour, colour_or, count_in,
    finite_number, finite_vector, number_in, positive_at_most, positive_number, world_position,
};
use crate::noise::NoiseLattice;
use crate::render::film::{Filter, validate_image_settings};
use crate::render::geometry::camera::CameraDesc;
use crate::render::geometry::light::{Light, LightDesc};
use crate::render::geometry::mesh::{TriangleMesh, VaseProfile};
use crate::render::geometry::shape::{MeshShape, SceneObject, Shape};
use crate::render::reflection::{Distribution, FresnelMode, ReflectionModel, SurfaceCoefficients};
use crate::render::scene::description::{MAX_DEPTH, RenderSettings};
use crate::render::scene::material::{Material, MaterialBindings};
use crate::render::shading::{OutputKind, SurfaceTexture};
use crate::render::texturing::bump::{BumpMethod, BumpSettings};
use crate::render::texturing::factory::{ParameterValue, TextureFactory, TextureRequest};
use crate::render::texturing::image::{ImageSurfaceTexture, ImageTextureKeys};
use crate::render::texturing::native::create_native;
use crate::render::texturing::space::{SurfaceSpace, TextureSpace, TextureSpaceSettings};
use glam::{Affine3A, Vec3};
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::Path;
use std::sync::Arc;
use toml::Spanned;

/// The `[render]` table over the defaults, the size and sample count
/// checked against the film's limits.
pub(super) fn build_settings(
    render: &RenderSection,
    error_at: &ErrorAt<'_>,
) -> Result<RenderSettings, SceneError> {
    let mut settings = RenderSettings::default();
    if let Some(size) = &render.size {
        let [width, height] = size.get_ref().0;
        if let Err(error) = validate_image_settings(width, height, 1) {
            return Err(error_at(Some(size.span()), format!("render.size: {error}")));
        }
        settings.width = width;
        settings.height = height;
    }
    if let Some(spp) = &render.spp {
        if let Err(error) = validate_image_settings(1, 1, *spp.get_ref()) {
            return Err(error_at(Some(spp.span()), format!("render.spp: {error}")));
        }
        settings.samples_per_pixel = *spp.get_ref();
    }
    if let Some(max_depth) = &render.max_depth {
        settings.max_depth = count_in(max_depth, "max_depth", &(0..=MAX_DEPTH), error_at)?;
    }
    if let Some(filter) = render.filter {
        settings.filter = match filter {
            FilterName::Box => Filter::Box,
            FilterName::Tent => Filter::Tent,
        };
    }
    settings.background = colour_or(
        &render.background,
        "background",
        settings.background,
        error_at,
    )?;
    settings.ambient = colour_or(&render.ambient, "ambient", settings.ambient, error_at)?;
    if let Some(time) = &render.time {
        settings.time = finite_number(time, "time", error_at)?;
    }
    if let Some(seed) = render.seed {
        settings.seed = seed;
    }
    Ok(settings)
}

/// The `[camera]` table: a pinhole camera with a field of view in (0°, 180°).
pub(super) fn build_camera(
    camera_section: &CameraSection,
    error_at: &ErrorAt<'_>,
) -> Result<CameraDesc, SceneError> {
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
    let look_from = world_position(&camera_section.look_from, "look_from", error_at)?;
    let look_at = world_position(&camera_section.look_at, "look_at", error_at)?;
    let up = match &camera_section.up {
        Some(up) => finite_vector(up, "up", error_at)?,
        None => DEFAULT_UP,
    };
    // `try_normalize` is `None` for a zero vector and for one whose length
    // overflows f32.
    let Some(view) = (look_at - look_from).try_normalize() else {
        return Err(error_at(
            Some(camera_section.look_at.span()),
            format!(
                "camera.look_at {look_at} is the camera's own position: there is no view direction"
            ),
        ));
    };
    // The image's vertical is `up` projected off the view: it must be a
    // direction that is not along the view (sin of the angle over 1e-6,
    // about f32's resolution of a unit vector).
    let up_span = camera_section
        .up
        .as_ref()
        .map_or(camera_section.look_at.span(), Spanned::span);
    let Some(up_direction) = up.try_normalize() else {
        return Err(error_at(
            Some(up_span),
            format!("camera.up {up} must be a non-zero direction"),
        ));
    };
    if view.cross(up_direction.as_dvec3()).length() <= 1e-6 {
        return Err(error_at(
            Some(up_span),
            format!(
                "camera.up {up} is parallel to the view direction {view}: the image's vertical is undefined"
            ),
        ));
    }
    Ok(CameraDesc {
        look_from,
        look_at,
        up,
        vertical_fov_degrees: fov,
    })
}

/// One `[[objects]]` entry: its shape placed by its transform, and the
/// index of the material it names.
pub(super) fn build_object(
    object_section: &ObjectSection,
    material_indices: &BTreeMap<String, usize>,
    base_directory: &Path,
    error_at: &ErrorAt<'_>,
) -> Result<SceneObject, SceneError> {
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
    let (shape, object_from_shape) = build_shape(&object_section.shape, base_directory, error_at)?;
    // The object's turn and scale; its translation is placed in f64.
    let object_linear = TransformSection {
        translate: None,
        rotate: object_section.rotate.clone(),
        scale: object_section.scale.clone(),
    }
    .to_affine()
    .map_err(|error| {
        error_at(
            error.span.clone().or(Some(object_section.material.span())),
            format!(
                "object with material `{material_name}`: {}",
                error.message()
            ),
        )
    })?;
    let world_position = match &object_section.translate {
        Some(translate) => world_position(translate, "translate", error_at)?,
        None => glam::DVec3::ZERO,
    };
    let mut object = SceneObject::placed(
        shape,
        material_index,
        (object_linear * object_from_shape).matrix3,
        world_position,
    );
    if let Shape::Mesh(mesh_shape) = &object.shape {
        object.centroid_object = mesh_shape.mesh.centroid().into();
    }
    Ok(object)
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
    error_at: &ErrorAt<'_>,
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
    error_at: &ErrorAt<'_>,
) -> Result<f32, SceneError> {
    positive_number(
        value.as_ref().expect("checked by check_keys"),
        key,
        error_at,
    )
}

pub(super) fn build_light(
    section: &LightSection,
    error_at: &ErrorAt<'_>,
) -> Result<LightDesc, SceneError> {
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
    let vector = |value: &Option<Spanned<Vector3>>, key: &str| {
        finite_vector(value.as_ref().expect("checked"), key, error_at)
    };
    let position = |value: &Option<Spanned<Point3>>, key: &str| {
        world_position(value.as_ref().expect("checked"), key, error_at)
    };
    let intensity = |value: &Option<Spanned<Vector3>>, key: &str| {
        colour(value.as_ref().expect("checked"), key, error_at)
    };
    Ok(match kind {
        LightKind::Point => Light::Point {
            position: position(&section.position, "position")?,
            intensity: intensity(&section.intensity, "intensity")?,
        },
        LightKind::Directional => {
            let direction = vector(&section.direction, "direction")?;
            if direction.length_squared() == 0.0 || !direction.is_finite() {
                return Err(error_at(
                    section.direction.as_ref().map(Spanned::span),
                    "`direction` must be a non-zero vector".into(),
                ));
            }
            Light::Directional {
                direction: direction.normalize().into(),
                radiance: intensity(&section.radiance, "radiance")?,
            }
        }
        LightKind::Sphere => Light::Sphere {
            centre: position(&section.position, "position")?,
            radius: positive(&section.radius, "radius", error_at)?,
            intensity: intensity(&section.intensity, "intensity")?,
            samples: match &section.samples {
                None => default_light_samples(),
                Some(samples) => count_in(samples, "samples", &LIGHT_SAMPLES, error_at)?,
            },
        },
    })
}

/// The shape, and the fixed transform from its own space to the object's:
/// the mesh module's generated vase and teapot are z-up, the scene is
/// y-up, so they are turned by −90° about x; OBJ files are taken as y-up.
pub(super) fn build_shape(
    section: &ShapeSection,
    base_directory: &Path,
    error_at: &ErrorAt<'_>,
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
            let segments = match &section.segments {
                None => 96,
                Some(segments) => count_in(segments, "segments", &VASE_SEGMENTS, error_at)?,
            };
            let mesh = TriangleMesh::vase(&VaseProfile::watt_vase(), segments);
            return Ok((Shape::Mesh(Arc::new(MeshShape::new(mesh))), y_up_from_z_up));
        }
        ShapeKind::Teapot => {
            let subdivisions = match &section.subdivisions {
                None => 12,
                Some(subdivisions) => {
                    count_in(subdivisions, "subdivisions", &TEAPOT_SUBDIVISIONS, error_at)?
                }
            };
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

pub(super) fn build_material(
    name: &str,
    spanned_section: &Spanned<MaterialSection>,
    base_directory: &Path,
    factory: &dyn TextureFactory,
    error_at: &ErrorAt<'_>,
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
        ReflectionModel::CookTorrance { .. } => Vec3::splat(0.04),
        _ => Vec3::splat(0.3),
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
            diffuse: colour_or(&section.diffuse, "diffuse", Vec3::splat(0.8), error_at)?,
            specular: colour_or(&section.specular, "specular", default_specular, error_at)?,
            shininess: section.shininess.as_ref().map_or(Ok(32.0), |shininess| {
                number_in(shininess, "shininess", &SHININESS, error_at)
            })?,
            roughness: section.roughness.as_ref().map_or(Ok(0.3), |roughness| {
                positive_at_most(roughness, "roughness", 1.0, error_at)
            })?,
        },
        mirror: colour_or(&section.mirror, "mirror", Vec3::ZERO, error_at)?,
        transmission: colour_or(&section.transmission, "transmission", Vec3::ZERO, error_at)?,
        ior: section
            .ior
            .as_ref()
            .map_or(Ok(1.5), |ior| positive_number(ior, "ior", error_at))?,
        opacity: section.opacity.as_ref().map_or(Ok(1.0), |opacity| {
            number_in(opacity, "opacity", &(0.0..=1.0), error_at)
        })?,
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
    error_at: &ErrorAt<'_>,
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
        settings.texture_from_space = transform.get_ref().to_affine().map_err(|error| {
            error_at(
                error.span.clone().or(Some(transform.span())),
                format!("texture_transform: {}", error.message()),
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
    error_at: &ErrorAt<'_>,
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
    error_at: &ErrorAt<'_>,
) -> Result<Arc<dyn SurfaceTexture>, SceneError> {
    let section = spanned_section.get_ref();
    let mut parameters = BTreeMap::new();
    for (key, value) in &section.parameters {
        let converted = match value.get_ref().clone() {
            ParameterSection::Bool(flag) => ParameterValue::Bool(flag),
            ParameterSection::Integer(integer) => ParameterValue::Int(integer),
            ParameterSection::Float(float) => ParameterValue::Float(float),
            ParameterSection::Vector(vector) => {
                if !(2..=4).contains(&vector.len()) {
                    return Err(error_at(
                        Some(value.span()),
                        format!("parameter `{key}`: a vector needs 2, 3 or 4 numbers"),
                    ));
                }
                ParameterValue::Vector(vector)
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
    let lattice = match &section.lattice {
        None => None,
        Some(_) if section.file.is_none() => {
            return Err(error_at(
                section.lattice.as_ref().map(Spanned::span),
                format!("material `{material_name}`: texture.lattice applies to .texl files"),
            ));
        }
        Some(name) => Some(NoiseLattice::from_name(name.get_ref()).ok_or_else(|| {
            error_at(
                Some(name.span()),
                format!(
                    "material `{material_name}`: texture.lattice `{}` is not \"perlin\" or \"long\"",
                    name.get_ref()
                ),
            )
        })?),
    };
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
            match crate::files::check_input(&source_path, crate::files::InputKind::Script) {
                Ok(()) => {}
                Err(error) if error.is_not_found() => {
                    return Err(error_at(
                        Some(file.span()),
                        format!(
                            "material `{material_name}`: texture file {} not found",
                            source_path.display()
                        ),
                    ));
                }
                Err(error) => {
                    return Err(error_at(
                        Some(file.span()),
                        format!("material `{material_name}`: texture file {error}"),
                    ));
                }
            }
            factory
                .compile(&TextureRequest {
                    source_path: &source_path,
                    texture_name: section.name.as_deref(),
                    parameters: &parameters,
                    lattice,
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
pub(super) fn bind_texture_spaces(materials: &mut [Material], objects: &[SceneObject]) {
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
