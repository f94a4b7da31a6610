//! The scene file: TOML read with serde, every table `deny_unknown_fields`
//! (an unused key is an error, as in pbrt), errors carrying file, line,
//! column and the offending key, and paths resolved against the scene
//! file's directory.
//!
//! `schema` is the serde form of the file, `build` turns each table into
//! the renderer's types, `error` positions the errors; this module reads
//! the file and builds the scene in order: settings, camera, lights,
//! materials, objects, texture spaces, environment.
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

mod build;
pub mod error;
mod schema;

use crate::render::scene::description::Scene;
use crate::render::texturing::environment::SceneEnvironment;
use crate::render::texturing::factory::TextureFactory;
use build::{
    bind_texture_spaces, build_camera, build_light, build_material, build_object, build_settings,
};
use error::SceneError;
use schema::SceneSection;
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::Path;
use std::sync::Arc;

/// Reads and builds a scene file. Texture files are resolved relative to
/// the scene file and handed to `factory`.
pub fn load_scene(path: &Path, factory: &dyn TextureFactory) -> Result<Scene, SceneError> {
    let text =
        crate::files::read_text_bounded(path, crate::files::InputKind::Scene).map_err(|error| {
            SceneError {
                path: path.into(),
                line: 0,
                column: 0,
                message: format!("cannot read scene file: {}", error.reason()),
            }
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
    let error_at =
        |span: Option<Range<usize>>, message: String| SceneError::at(text, path, span, message);
    let section: SceneSection = toml::from_str(text)
        .map_err(|error| error_at(error.span(), error.message().trim().to_string()))?;

    let settings = build_settings(&section.render, &error_at)?;
    let camera = build_camera(&section.camera, &error_at)?;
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
        objects.push(build_object(
            object_section,
            &material_indices,
            &base_directory,
            &error_at,
        )?);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::texturing::factory::NoTextureFactory;
    use glam::Vec3;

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
}
