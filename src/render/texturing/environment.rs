//! Environment maps in the renderer (Watt §8.6): what a ray that leaves the
//! scene sees, looked up by its direction — for a mirror, that is the
//! reflected view ray, O mapping (1) of §8.1.2 — and, as an option, Miller
//! and Hoffman's prefiltered diffuse and specular maps (§8.6.4) as extra
//! lighting on every surface.
//!
//! Scene syntax (paths relative to the scene file):
//!
//! ```toml
//! environment = { latlong = "images/sky.png", prefiltered = true, intensity = 1.0 }
//! environment = { cube = ["px.png", "nx.png", "py.png", "ny.png", "pz.png", "nz.png"] }
//! environment = { sphere = "images/ball.png" }
//! ```
//!
//! **World frame.** Scenes are y-up. A lat-long map's pole axis is its own
//! +z, so world +y is turned onto the map's +z (`map = (x, −z, y)`): the top
//! image row is the zenith. Cube and sphere maps use the world frame as it
//! is (cube faces +X, −X, +Y, −Y, +Z, −Z in OpenGL order, which is y-up;
//! the sphere map's viewer looks along −z).
//!
//! The environment builds itself from its scene table
//! ([`SceneEnvironment::create`], serde form [`EnvironmentSection`] declared
//! here beside the code that reads it).
//!
//! **Filtering.** An escaped ray's cone is the angle between it and its
//! ray differentials, so a curved mirror's reflection is read from coarser
//! mip levels where neighbouring pixels' reflected rays diverge (pbrt-v3
//! §10.1; Watt's "cone" of §8.6.3).

use super::factory::SceneKeyError;
use super::image_cache::shared_mipmap_cache;
use crate::render::geometry::camera::RayDifferential;
use crate::render::geometry::shape::Ray;
use crate::texture::{
    ColourSpace, CubeEnvironmentMap, LatLongEnvironmentMap, LatLongProjection, MipMap,
    PrefilterSettings, PrefilteredEnvironment, SphereEnvironmentMap, prefilter_miller_hoffman,
};
use glam::{Mat3, Vec3, Vec3A};
use serde::Deserialize;
use std::path::Path;
use std::sync::Arc;
use toml::Spanned;

/// One of the three environment-map forms of Watt §8.6.
#[derive(Clone, Debug)]
pub enum EnvironmentMap {
    LatLong(LatLongEnvironmentMap),
    Cube(CubeEnvironmentMap),
    Sphere(SphereEnvironmentMap),
}

/// A scene's environment: the map, a radiance multiplier, and optionally
/// the prefiltered maps.
#[derive(Clone, Debug)]
pub struct SceneEnvironment {
    pub map: EnvironmentMap,
    pub intensity: Vec3,
    pub prefiltered: Option<PrefilteredEnvironment>,
}

/// The lat-long maps' frame: world +y (up) onto the map's +z pole.
pub fn latlong_map_from_world() -> Mat3 {
    Mat3::from_rotation_x(std::f32::consts::FRAC_PI_2)
}

impl SceneEnvironment {
    /// A lat-long environment in the y-up world frame.
    pub fn latlong(mipmap: Arc<MipMap>, intensity: Vec3, prefiltered: bool) -> Self {
        let mut map = LatLongEnvironmentMap::new(mipmap, LatLongProjection::Equirectangular);
        map.map_from_world = latlong_map_from_world();
        let prefiltered = if prefiltered {
            // A 64 × 32 output over a ≤ 128-wide source: about 2·10⁷ kernel
            // terms, tens of milliseconds, once per scene load.
            prefilter_miller_hoffman(&map, &PrefilterSettings::default()).ok()
        } else {
            None
        };
        Self {
            map: EnvironmentMap::LatLong(map),
            intensity,
            prefiltered,
        }
    }

    /// Filtered radiance arriving from world `direction` within a cone of
    /// `cone_width` radians. Finite for every input (the maps answer a
    /// degenerate direction with their mean).
    pub fn radiance(&self, direction: Vec3, cone_width: f32) -> Vec3 {
        let value = match &self.map {
            EnvironmentMap::LatLong(map) => map.lookup(direction, cone_width),
            EnvironmentMap::Cube(map) => map.lookup(direction, cone_width),
            EnvironmentMap::Sphere(map) => map.lookup(direction, cone_width),
        };
        let radiance = value.truncate() * self.intensity;
        if radiance.is_finite() {
            radiance
        } else {
            Vec3::ZERO
        }
    }

    /// Miller–Hoffman lighting (Watt §8.6.4): `k_d D(N) + k_s S(R)` with D
    /// indexed by the normal and S by the reflected view vector
    /// `R = 2(N·V)N − V`. Zero without prefiltered maps.
    pub fn prefiltered_lighting(
        &self,
        diffuse: Vec3,
        specular: Vec3,
        normal: Vec3,
        to_viewer: Vec3,
    ) -> Vec3 {
        let Some(prefiltered) = &self.prefiltered else {
            return Vec3::ZERO;
        };
        let reflected = crate::texture::reflected_view_direction(normal, to_viewer);
        let d = prefiltered.diffuse.lookup(normal, 0.0).truncate();
        let s = prefiltered.specular.lookup(reflected, 0.0).truncate();
        let light = (diffuse * d + specular * s) * self.intensity;
        if light.is_finite() { light } else { Vec3::ZERO }
    }
}

/// The cone of a ray and its differentials: the larger angle to the x and
/// y offset directions (0 without differentials).
pub fn differential_cone(ray: &Ray, differential: &RayDifferential) -> f32 {
    let direction = ray.direction.normalize_or_zero();
    let spread = |other: Vec3A| -> f32 {
        let other = other.normalize_or_zero();
        let angle = direction.dot(other).clamp(-1.0, 1.0).acos();
        if angle.is_finite() { angle } else { 0.0 }
    };
    spread(differential.x_direction).max(spread(differential.y_direction))
}

/// The `environment` table of a scene file.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentSection {
    latlong: Option<Spanned<String>>,
    cube: Option<Spanned<Vec<String>>>,
    sphere: Option<Spanned<String>>,
    #[serde(default)]
    prefiltered: Option<Spanned<bool>>,
    /// Radiance multiplier: one number or [r, g, b].
    intensity: Option<Spanned<IntensitySection>>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(untagged)]
enum IntensitySection {
    Grey(f32),
    Colour([f32; 3]),
}

fn load_map(base_directory: &Path, file: &Spanned<String>) -> Result<Arc<MipMap>, SceneKeyError> {
    let path = base_directory.join(file.get_ref());
    shared_mipmap_cache()
        .get_or_load(&path, ColourSpace::Auto)
        .map_err(|error| SceneKeyError::new(Some(file.span()), format!("environment: {error}")))
}

/// A map's shape: width over height, for the projections that need one.
#[derive(Clone, Copy)]
enum MapShape {
    /// Lat-long: 360° of longitude over 180° of latitude.
    TwoToOne,
    /// A sphere (mirror-ball) map: the disc fills a square.
    Square,
}

/// Loads a map and refuses one whose aspect ratio its projection cannot
/// use: the width must be the shape's multiple of the height within 1 %
/// (or one pixel, for tiny maps), else directions would be stretched.
fn load_shaped_map(
    base_directory: &Path,
    file: &Spanned<String>,
    shape: MapShape,
) -> Result<Arc<MipMap>, SceneKeyError> {
    let map = load_map(base_directory, file)?;
    let (width, height) = (f64::from(map.width()), f64::from(map.height()));
    let (ratio, what) = match shape {
        MapShape::TwoToOne => (2.0, "a lat-long map must be twice as wide as it is high"),
        MapShape::Square => (1.0, "a sphere map must be square"),
    };
    let expected_width = ratio * height;
    if (width - expected_width).abs() > (0.01 * expected_width).max(1.0) {
        return Err(SceneKeyError::new(
            Some(file.span()),
            format!(
                "environment: {} is {}×{}; {what} (within 1 %)",
                base_directory.join(file.get_ref()).display(),
                map.width(),
                map.height()
            ),
        ));
    }
    Ok(map)
}

impl SceneEnvironment {
    /// Builds the scene environment from its table (images through the shared
    /// mip-map cache, so a map used twice loads once).
    pub fn create(
        section: &Spanned<EnvironmentSection>,
        base_directory: &Path,
    ) -> Result<SceneEnvironment, SceneKeyError> {
        let table = section.get_ref();
        let intensity = match table.intensity.as_ref().map(|i| *i.get_ref()) {
            None => Vec3::ONE,
            Some(IntensitySection::Grey(grey)) => Vec3::splat(grey),
            Some(IntensitySection::Colour(colour)) => colour.into(),
        };
        if !(intensity.is_finite() && intensity.min_element() >= 0.0) {
            return Err(SceneKeyError::new(
                table.intensity.as_ref().map(|i| i.span()),
                "environment.intensity must be finite and not negative".into(),
            ));
        }
        let prefiltered = table.prefiltered.as_ref().is_some_and(|p| *p.get_ref());
        match (&table.latlong, &table.cube, &table.sphere) {
        (Some(file), None, None) => Ok(SceneEnvironment::latlong(
            load_shaped_map(base_directory, file, MapShape::TwoToOne)?,
            intensity,
            prefiltered,
        )),
        (None, Some(_), None) | (None, None, Some(_)) if prefiltered => Err(SceneKeyError::new(
                table.prefiltered.as_ref().map(|p| p.span()),
                "environment.prefiltered needs a `latlong` map (the Miller–Hoffman prefilter is built on lat-long maps)".into(),
            )),
        (None, Some(files), None) => {
            let names = files.get_ref();
            if names.len() != 6 {
                return Err(SceneKeyError::new(
                    Some(files.span()),
                    format!(
                        "environment.cube needs 6 images (+X, −X, +Y, −Y, +Z, −Z), not {}",
                        names.len()
                    ),
                ));
            }
            let mut faces = Vec::with_capacity(6);
            for name in names {
                let spanned = Spanned::new(files.span(), name.clone());
                faces.push(load_map(base_directory, &spanned)?);
            }
            let faces: [Arc<MipMap>; 6] = faces.try_into().expect("six faces checked above");
            let map = CubeEnvironmentMap::new(faces)
                .map_err(|error| SceneKeyError::new(Some(files.span()), format!("environment.cube: {error}")))?;
            Ok(SceneEnvironment {
                map: EnvironmentMap::Cube(map),
                intensity,
                prefiltered: None,
            })
        }
        (None, None, Some(file)) => Ok(SceneEnvironment {
            map: EnvironmentMap::Sphere(SphereEnvironmentMap::new(load_shaped_map(
                base_directory,
                file,
                MapShape::Square,
            )?)),
            intensity,
            prefiltered: None,
        }),
        _ => Err(SceneKeyError::new(
            Some(section.span()),
            "environment needs exactly one of `latlong`, `cube` or `sphere`".into(),
        )),
    }
    }
}
