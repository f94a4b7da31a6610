//! Environment maps (Watt §8.6): cube maps, latitude–longitude maps and
//! sphere maps, looked up by a direction (normally the reflected view vector
//! `R = 2(N·V)N − V`, eq. 8.2) and filtered over a cone of directions, plus
//! Miller and Hoffman's prefiltered diffuse and specular maps (§8.6.4).
//!
//! Directions are given in the caller's space and turned into the map's own
//! frame by `map_from_world` (identity by default). In the map's frame the
//! lat-long and sphere maps follow Watt: the lat-long poles are ±z, the
//! sphere map was photographed looking down −z (the viewer on +z).
//!
//! **Cone width** is the full angle, in radians, of the cone of directions a
//! sample stands for (the reflection beam of Figure 8.15(c)); it becomes the
//! uv footprint that selects the mip level. Zero means a single direction.
//!
//! A zero or non-finite direction returns the map mean; a NaN cone width
//! counts as zero, an infinite one as the whole map.

use glam::{Mat3, Vec2, Vec3, Vec4};
use std::f32::consts::{PI, TAU};
use std::sync::Arc;

use super::mapping::{CubeFace, cube_face_and_st};
use super::mipmap::{FilterMode, MipMap, SamplerSettings, TextureError, WrapMode};

/// Watt eq. 8.2: the reflected view vector `R = 2(N·V)N − V` for the
/// normal N and V pointing from the surface towards the eye (V = −I for the
/// incident ray direction I); both are normalised first. A zero normal
/// gives −V (the ray passes straight on); a non-finite input gives the zero
/// vector, which every lookup below answers with the map mean.
pub fn reflected_view_direction(normal: Vec3, view_direction: Vec3) -> Vec3 {
    if !(normal.is_finite() && view_direction.is_finite()) {
        return Vec3::ZERO;
    }
    let n = normal.normalize_or_zero();
    let v = view_direction.normalize_or_zero();
    let reflected = 2.0 * n.dot(v) * n - v;
    if reflected.is_finite() {
        reflected
    } else {
        Vec3::ZERO
    }
}

fn sanitise_cone(cone_width: f32) -> f32 {
    if cone_width.is_nan() {
        0.0
    } else {
        cone_width.abs()
    }
}

/// The direction in the map's frame, unit length, or `None` when it has none.
fn map_direction(map_from_world: &Mat3, direction: Vec3) -> Option<Vec3> {
    if !direction.is_finite() {
        return None;
    }
    (*map_from_world * direction)
        .try_normalize()
        .filter(|d| d.is_finite())
}

/// Sample with an isotropic footprint of `du` by `dv` in uv units.
fn sample_footprint(map: &MipMap, uv: Vec2, du: f32, dv: f32, settings: &SamplerSettings) -> Vec4 {
    map.sample(uv, Vec2::new(du, 0.0), Vec2::new(0.0, dv), settings)
}

/// Six square images on the faces of a cube centred on the map's origin,
/// each indexed by the OpenGL/Watt §8.6.1 face convention (see
/// [`CubeFace::face_st`]). Filtering does not cross face seams: each face
/// is clamped at its edges.
#[derive(Clone, Debug)]
pub struct CubeEnvironmentMap {
    faces: [Arc<MipMap>; 6],
    pub map_from_world: Mat3,
}

impl CubeEnvironmentMap {
    /// Faces in [`CubeFace::ALL`] order: +X, −X, +Y, −Y, +Z, −Z.
    pub fn new(faces: [Arc<MipMap>; 6]) -> Result<CubeEnvironmentMap, TextureError> {
        let size = faces[0].width();
        if faces
            .iter()
            .any(|face| face.width() != size || face.height() != size)
        {
            return Err(TextureError::CubeFacesMismatch);
        }
        Ok(CubeEnvironmentMap {
            faces,
            map_from_world: Mat3::IDENTITY,
        })
    }

    pub fn face(&self, face: CubeFace) -> &Arc<MipMap> {
        &self.faces[face.index()]
    }

    /// Filtered radiance arriving from `direction`.
    pub fn lookup(&self, direction: Vec3, cone_width: f32) -> Vec4 {
        let Some(direction) = map_direction(&self.map_from_world, direction) else {
            return self.mean();
        };
        let (face, st) = cube_face_and_st(direction);
        // On a face at unit distance, face coordinates sc/ma span [−1, 1]
        // over s ∈ [0, 1]; an angle δ moves sc/ma by δ·(1 + a² + b²) at
        // (a, b) = (sc/ma, tc/ma) (the derivative of tan, sec², with the
        // off-axis stretch), so s moves by half of that.
        let a = 2.0 * st.x - 1.0;
        let b = 2.0 * st.y - 1.0;
        let footprint = 0.5 * sanitise_cone(cone_width) * (1.0 + a * a + b * b);
        let settings = SamplerSettings {
            wrap_u: WrapMode::Clamp,
            wrap_v: WrapMode::Clamp,
            filter: FilterMode::Trilinear,
        };
        sample_footprint(
            &self.faces[face.index()],
            st,
            footprint,
            footprint,
            &settings,
        )
    }

    /// The mean over the six faces (each face covers a different solid angle
    /// per texel, so this is the mean of the images, not of the sphere).
    pub fn mean(&self) -> Vec4 {
        self.faces.iter().map(|face| face.mean()).sum::<Vec4>() / 6.0
    }
}

/// How a latitude–longitude map's v encodes the polar angle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LatLongProjection {
    /// Blinn and Newell's (Watt §8.6.2): `u = ½(1 + atan2(R_y, R_x)/π)`,
    /// `v = (R_z + 1)/2` — v linear in z, an equal-area projection. Here v is
    /// flipped to `(1 − R_z)/2` so that the top image row is the +z pole.
    BlinnNewell,
    /// The usual panorama ("equirectangular") form: the same u, v linear in
    /// the polar angle, `v = acos(R_z)/π`.
    #[default]
    Equirectangular,
}

/// A latitude–longitude environment map (Watt §8.6.2).
///
/// **Pole treatment** (Watt: "modulating the horizontal resolution of the
/// map with sin θ"): a circle of latitude at polar angle θ has circumference
/// 2π sin θ, so the u footprint of a cone is divided by sin θ and the lookup
/// moves to coarser (horizontally averaged) mip levels towards the poles.
/// At the pole itself (R_x = R_y = 0) u is taken as ½ (atan2(0, 0) = 0) and
/// the footprint spans the whole row, so the lookup is the row's average.
/// The mip level follows the footprint's short side (v), with up to 16 taps
/// along u for the long side; beyond an aspect ratio of 16 the level is
/// raised, blurring v too.
#[derive(Clone, Debug)]
pub struct LatLongEnvironmentMap {
    map: Arc<MipMap>,
    pub projection: LatLongProjection,
    pub map_from_world: Mat3,
}

impl LatLongEnvironmentMap {
    pub fn new(map: Arc<MipMap>, projection: LatLongProjection) -> LatLongEnvironmentMap {
        LatLongEnvironmentMap {
            map,
            projection,
            map_from_world: Mat3::IDENTITY,
        }
    }

    pub fn mipmap(&self) -> &Arc<MipMap> {
        &self.map
    }

    /// The uv of a unit direction in the map's frame.
    pub fn uv_of_direction(&self, direction: Vec3) -> Vec2 {
        let u = 0.5 * (1.0 + direction.y.atan2(direction.x) / PI);
        let z = direction.z.clamp(-1.0, 1.0);
        let v = match self.projection {
            LatLongProjection::BlinnNewell => 0.5 * (1.0 - z),
            LatLongProjection::Equirectangular => z.acos() / PI,
        };
        Vec2::new(u, v)
    }

    /// The unit direction (map frame) at uv; the inverse of `uv_of_direction`.
    pub fn direction_of_uv(&self, uv: Vec2) -> Vec3 {
        let azimuth = (2.0 * uv.x - 1.0) * PI;
        let z = match self.projection {
            LatLongProjection::BlinnNewell => 1.0 - 2.0 * uv.y,
            LatLongProjection::Equirectangular => (uv.y * PI).cos(),
        };
        let ring = (1.0 - z * z).max(0.0).sqrt();
        Vec3::new(ring * azimuth.cos(), ring * azimuth.sin(), z)
    }

    /// Filtered radiance arriving from `direction`.
    pub fn lookup(&self, direction: Vec3, cone_width: f32) -> Vec4 {
        let Some(direction) = map_direction(&self.map_from_world, direction) else {
            return self.map.mean();
        };
        let uv = self.uv_of_direction(direction);
        let cone = sanitise_cone(cone_width);
        let sin_polar = (direction.x * direction.x + direction.y * direction.y).sqrt();
        // u covers 2π of azimuth, but a cone of angle δ spans δ / sin θ of it.
        let du = if sin_polar > 0.0 {
            (cone / (TAU * sin_polar)).min(1.0)
        } else {
            1.0
        };
        let dv = match self.projection {
            // v = (1 − cos θ)/2, so dv = sin θ dθ / 2. It vanishes at the
            // poles, where du already spans the whole row.
            LatLongProjection::BlinnNewell => 0.5 * cone * sin_polar,
            LatLongProjection::Equirectangular => cone / PI,
        };
        let settings = SamplerSettings {
            wrap_u: WrapMode::Repeat,
            wrap_v: WrapMode::Clamp,
            filter: FilterMode::Trilinear,
        };
        // The footprint is long in u near the poles. An isotropic mip lookup
        // of the long side would blur v over the whole map, so the level is
        // chosen for the short side and up to MAX_ANISOTROPY taps spread
        // along u cover the long one (as pbrt's EWA bounds eccentricity).
        const MAX_ANISOTROPY: f32 = 16.0;
        let n_taps = if du <= dv {
            1.0
        } else if dv > 0.0 {
            (du / dv).ceil().min(MAX_ANISOTROPY)
        } else {
            MAX_ANISOTROPY
        };
        let du_per_tap = du / n_taps;
        let n_taps = n_taps as u32;
        let mut sum = Vec4::ZERO;
        for tap in 0..n_taps {
            let offset = du * ((tap as f32 + 0.5) / n_taps as f32 - 0.5);
            sum += sample_footprint(
                &self.map,
                uv + Vec2::new(offset, 0.0),
                du_per_tap,
                dv,
                &settings,
            );
        }
        sum / n_taps as f32
    }

    /// The solid angle of texel row `row` of level `level` (all texels in a
    /// row have the same).
    fn texel_solid_angle(&self, level: usize, row: u32) -> f32 {
        let mip = self.map.level(level);
        let texel_azimuth = TAU / mip.width as f32;
        match self.projection {
            // Equal area: 4π shared evenly.
            LatLongProjection::BlinnNewell => 4.0 * PI / (mip.width as f32 * mip.height as f32),
            LatLongProjection::Equirectangular => {
                // ∫ sin θ dθ over the row's polar band, exactly.
                let polar_top = PI * row as f32 / mip.height as f32;
                let polar_bottom = PI * (row + 1) as f32 / mip.height as f32;
                texel_azimuth * (polar_top.cos() - polar_bottom.cos())
            }
        }
    }
}

/// A sphere map (Watt §8.6.2; Haeberli and Segal 1993): the orthographic
/// image of a mirror ball seen from +z. A reflected direction R indexes it at
/// `u = R_x/m + ½`, `v = ½ − R_y/m` with `m = 2√(R_x² + R_y² + (R_z + 1)²)`.
/// (The text prints `(R_x + 1)²`; the mirror-ball geometry, and Haeberli and
/// Segal, give `(R_z + 1)²`. Watt's v grows upwards; it is flipped here for
/// image row order.) The one singular direction, R = −z, is the whole rim of
/// the map; it is given the rim point uv = (1, ½).
#[derive(Clone, Debug)]
pub struct SphereEnvironmentMap {
    map: Arc<MipMap>,
    pub map_from_world: Mat3,
}

impl SphereEnvironmentMap {
    pub fn new(map: Arc<MipMap>) -> SphereEnvironmentMap {
        SphereEnvironmentMap {
            map,
            map_from_world: Mat3::IDENTITY,
        }
    }

    /// The uv of a unit direction in the map's frame, and Watt's m.
    pub fn uv_of_direction(&self, direction: Vec3) -> (Vec2, f32) {
        let m = 2.0
            * (direction.x * direction.x
                + direction.y * direction.y
                + (direction.z + 1.0) * (direction.z + 1.0))
                .sqrt();
        if m < 1e-6 {
            return (Vec2::new(1.0, 0.5), m);
        }
        (Vec2::new(direction.x / m + 0.5, 0.5 - direction.y / m), m)
    }

    /// Filtered radiance arriving from `direction`.
    pub fn lookup(&self, direction: Vec3, cone_width: f32) -> Vec4 {
        let Some(direction) = map_direction(&self.map_from_world, direction) else {
            return self.map.mean();
        };
        let (uv, m) = self.uv_of_direction(direction);
        // For R at angle α from +z the map radius is sin(α/2)/2 and
        // m = 4 cos(α/2); an angle δ moves the uv by at most δ/m (tangentially;
        // radially by δ·cos(α/2)/4, which is smaller).
        let footprint = (sanitise_cone(cone_width) / m.max(1e-6)).min(1.0);
        let settings = SamplerSettings {
            wrap_u: WrapMode::Clamp,
            wrap_v: WrapMode::Clamp,
            filter: FilterMode::Trilinear,
        };
        sample_footprint(&self.map, uv, footprint, footprint, &settings)
    }
}

/// Miller and Hoffman's prefiltered maps (Watt §8.6.4), both lat-long maps
/// with the projection of their source: `diffuse` is indexed by the surface
/// normal, `specular` by the reflected view vector.
#[derive(Clone, Debug)]
pub struct PrefilteredEnvironment {
    pub diffuse: LatLongEnvironmentMap,
    pub specular: LatLongEnvironmentMap,
}

/// Sizes and lobe of the prefilter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrefilterSettings {
    pub output_width: u32,
    pub output_height: u32,
    /// The Phong exponent n of the specular lobe `max(R·L, 0)^n`.
    pub specular_exponent: f32,
    /// The source is read from the finest mip level no wider than this,
    /// which bounds the cost at output texels × source texels.
    pub max_source_width: u32,
}

impl Default for PrefilterSettings {
    fn default() -> Self {
        PrefilterSettings {
            output_width: 64,
            output_height: 32,
            specular_exponent: 32.0,
            max_source_width: 128,
        }
    }
}

/// Build Miller and Hoffman's diffuse and specular maps from a lat-long
/// environment.
///
/// Watt's diffuse map is `D(N) = Σ_L I(L) Area(L) f_d(N·L) / 4π` with
/// `f_d(x) = k_d max(x, 0)`. Here each sum is divided by its own kernel
/// integral `Σ_L Area(L) f(N·L)` instead of 4π (and k_d is left to the
/// shader), so both maps are weighted averages of the environment: a
/// constant environment prefilters to the same constant, the diffuse map
/// holds irradiance/π (what a white Lambertian surface reflects), and
/// Watt's value is ours × k_d/4. The specular map uses the Phong lobe
/// `f_s(x) = max(x, 0)^n`. The sum runs over the texels of one source mip
/// level (see [`PrefilterSettings::max_source_width`]); the result's
/// `map_from_world` is the source's.
pub fn prefilter_miller_hoffman(
    source: &LatLongEnvironmentMap,
    settings: &PrefilterSettings,
) -> Result<PrefilteredEnvironment, TextureError> {
    let source_level = (0..source.map.n_levels())
        .find(|&level| source.map.level(level).width <= settings.max_source_width.max(1))
        .unwrap_or(source.map.n_levels() - 1);
    let mip = source.map.level(source_level);
    // The source as (direction, radiance × solid angle, solid angle) triples.
    let mut samples = Vec::with_capacity(mip.texels.len());
    for row in 0..mip.height {
        let solid_angle = source.texel_solid_angle(source_level, row);
        for column in 0..mip.width {
            let uv = Vec2::new(
                (column as f32 + 0.5) / mip.width as f32,
                (row as f32 + 0.5) / mip.height as f32,
            );
            let radiance = mip.texels[(row * mip.width + column) as usize];
            samples.push((source.direction_of_uv(uv), radiance, solid_angle));
        }
    }
    let (width, height) = (settings.output_width.max(1), settings.output_height.max(1));
    let exponent = if settings.specular_exponent.is_finite() {
        settings.specular_exponent.max(0.0)
    } else {
        0.0
    };
    let mut diffuse = Vec::with_capacity((width * height) as usize);
    let mut specular = Vec::with_capacity((width * height) as usize);
    for row in 0..height {
        for column in 0..width {
            let uv = Vec2::new(
                (column as f32 + 0.5) / width as f32,
                (row as f32 + 0.5) / height as f32,
            );
            let axis = source.direction_of_uv(uv);
            let (mut diffuse_sum, mut diffuse_weight) = (Vec4::ZERO, 0.0f32);
            let (mut specular_sum, mut specular_weight) = (Vec4::ZERO, 0.0f32);
            for (direction, radiance, solid_angle) in &samples {
                let cosine = axis.dot(*direction);
                if cosine > 0.0 {
                    let weight = cosine * solid_angle;
                    diffuse_sum += *radiance * weight;
                    diffuse_weight += weight;
                    let weight = cosine.powf(exponent) * solid_angle;
                    specular_sum += *radiance * weight;
                    specular_weight += weight;
                }
            }
            // With a coarse source a narrow lobe can miss every texel centre:
            // fall back to the plain lookup along the lobe's axis.
            let fallback = || {
                source
                    .map
                    .sample_bilinear(0, uv, WrapMode::Repeat, WrapMode::Clamp)
            };
            diffuse.push(if diffuse_weight > 0.0 {
                diffuse_sum / diffuse_weight
            } else {
                fallback()
            });
            specular.push(if specular_weight > 0.0 && specular_sum.is_finite() {
                specular_sum / specular_weight
            } else {
                fallback()
            });
        }
    }
    let build = |texels| -> Result<LatLongEnvironmentMap, TextureError> {
        Ok(LatLongEnvironmentMap {
            map: Arc::new(MipMap::from_linear_rgba(width, height, texels)?),
            projection: source.projection,
            map_from_world: source.map_from_world,
        })
    };
    Ok(PrefilteredEnvironment {
        diffuse: build(diffuse)?,
        specular: build(specular)?,
    })
}
