//! The scene file: TOML read with serde, every table `deny_unknown_fields`
//! (an unused key is an error, as in pbrt), errors carrying file, line,
//! column and the offending key, and paths resolved against the scene
//! file's directory.
//!
//! `schema` is the serde form of the file, `build` turns each table into
//! the renderer's types, `values` checks single values (finite, in range,
//! the bounds on a scene's work), `error` positions the errors; this module reads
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
pub mod values;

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

    /// MINIMAL with a sphere light, `replace`d by `with`; the error it
    /// gives must contain `fragment` and be at the first line of `with`
    /// that is new (not a table header).
    fn assert_rejected(replace: &str, with: &str, fragment: &str) {
        let scene = format!(
            "{MINIMAL}\n[[lights]]\ntype = \"sphere\"\nposition = [4, 6, 3]\nradius = 0.5\nintensity = [60, 60, 60]\n"
        );
        assert!(scene.contains(replace), "{replace}");
        let text = scene.replacen(replace, with, 1);
        let error = match parse(&text) {
            Ok(_) => panic!("accepted: {with}"),
            Err(error) => error,
        };
        let new_line = with
            .lines()
            .find(|l| !l.starts_with('[') && !scene.lines().any(|old| old == *l))
            .unwrap();
        let line = text.lines().position(|l| l == new_line).unwrap() + 1;
        assert_eq!(error.line, line, "{with}: {error}");
        assert!(error.column > 0, "{error}");
        assert!(error.message.contains(fragment), "{with}: {error}");
    }

    #[test]
    fn camera_at_its_target_is_rejected() {
        assert_rejected(
            "look_at = [0, 1, 0]",
            "look_at = [0, 1, 5]",
            "is the camera's own position",
        );
    }

    #[test]
    fn camera_up_along_the_view_or_zero_is_rejected() {
        assert_rejected(
            "fov = 40",
            "up = [0, 0, -3]\nfov = 40",
            "parallel to the view",
        );
        assert_rejected("fov = 40", "up = [0, 0, 0]\nfov = 40", "non-zero");
    }

    #[test]
    fn non_finite_camera_values_are_rejected() {
        assert_rejected("look_from = [0, 1, 5]", "look_from = [nan, 1, 5]", "finite");
        assert_rejected("look_at = [0, 1, 0]", "look_at = [0, inf, 0]", "finite");
        assert_rejected("fov = 40", "up = [0, nan, 0]\nfov = 40", "finite");
    }

    #[test]
    fn non_finite_material_values_are_rejected() {
        let diffuse = "diffuse = [0.5, 0.5, 0.5]";
        assert_rejected(diffuse, "ior = nan", "`ior`");
        assert_rejected(diffuse, "ior = 0", "`ior`");
        assert_rejected(diffuse, "roughness = nan", "`roughness`");
        assert_rejected(diffuse, "roughness = inf", "`roughness`");
        assert_rejected(diffuse, "shininess = -1e30", "`shininess`");
        assert_rejected(diffuse, "shininess = inf", "`shininess`");
        assert_rejected(diffuse, "opacity = nan", "`opacity`");
        assert_rejected(diffuse, "diffuse = [nan, 0, 0]", "`diffuse`");
        assert_rejected(diffuse, "mirror = [-1, 0, 0]", "`mirror`");
    }

    #[test]
    fn non_finite_render_time_is_rejected() {
        assert_rejected("[camera]", "[render]\ntime = nan\n\n[camera]", "`time`");
    }

    #[test]
    fn wrong_arity_arrays_are_rejected() {
        assert_rejected(
            "[camera]",
            "[render]\nsize = [64, 48, 3]\n\n[camera]",
            "expected an array of 2 values, found 3",
        );
        assert_rejected(
            "look_from = [0, 1, 5]",
            "look_from = [0, 1, 5, 7]",
            "expected an array of 3 values, found 4",
        );
    }

    #[test]
    fn negative_light_intensity_is_rejected() {
        assert_rejected(
            "intensity = [60, 60, 60]",
            "intensity = [-60, 60, 60]",
            "not negative",
        );
    }

    #[test]
    fn light_samples_out_of_range_are_errors_not_clamps() {
        let radius = "radius = 0.5";
        assert_rejected(
            radius,
            "radius = 0.5\nsamples = 0",
            "`samples` = 0 is out of range (1 to 4096)",
        );
        assert_rejected(
            radius,
            "radius = 0.5\nsamples = 1000000000",
            "out of range (1 to 4096)",
        );
    }

    #[test]
    fn max_depth_beyond_the_maximum_is_rejected() {
        assert_rejected(
            "[camera]",
            "[render]\nmax_depth = 4000000000\n\n[camera]",
            "out of range (0 to 64)",
        );
    }

    #[test]
    fn vase_segments_and_teapot_subdivisions_out_of_range_are_errors_not_clamps() {
        let shape = "shape = { type = \"sphere\", radius = 1 }";
        assert_rejected(
            shape,
            "shape = { type = \"vase\", segments = 0 }",
            "`segments` = 0 is out of range (3 to 4096)",
        );
        assert_rejected(
            shape,
            "shape = { type = \"vase\", segments = 4000000000 }",
            "out of range (3 to 4096)",
        );
        assert_rejected(
            shape,
            "shape = { type = \"teapot\", subdivisions = 1000000 }",
            "`subdivisions` = 1000000 is out of range (1 to 64)",
        );
    }

    #[test]
    fn nan_rotate_is_blamed_on_rotate() {
        let material = "material = \"grey\"";
        assert_rejected(
            material,
            "material = \"grey\"\nrotate = [nan, 0, 0]",
            "`rotate` [NaN, 0, 0] must be finite",
        );
        assert_rejected(
            material,
            "material = \"grey\"\ntranslate = [0, inf, 0]",
            "`translate` [0, inf, 0] must be finite",
        );
        assert_rejected(
            material,
            "material = \"grey\"\nscale = 0",
            "`scale` [0, 0, 0] must be finite and non-zero",
        );
    }
}
