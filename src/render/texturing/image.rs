//! Image textures in the renderer (Watt §8.8): a native [`SurfaceTexture`]
//! reading a PNG / JPEG / EXR through a mip pyramid, its uv taken from the
//! surface or from a two-part S/O mapping (Watt §8.1.2, Bier and Sloan).
//!
//! ```toml
//! texture = { image = "images/checker.png", filter = "trilinear", wrap = "repeat",
//!             mapping = { surface = "cylinder", by = "centroid", radius = 1, d = -2 } }
//! ```
//!
//! * Images go through one process-wide mip-map cache
//!   ([`shared_mipmap_cache`]), so an image used by
//!   several materials (or scenes in one process) is decoded once; a scene
//!   load only checks the file's header, and the pyramid is built on the
//!   first lookup, so an image is loaded only if something is shaded with it.
//! * Outputs: `color` (linear RGB), `alpha`, and `luminance` (Rec. 709, a
//!   float a material can bind to `bump` for an image bump map).
//! * Mip level: Williams' D from the renderer's duv/dx, duv/dy for surface
//!   uv; for a mapping, from [`two_part_map_with_derivatives`] with the
//!   object-space dP/dx, dP/dy (the normal's and view's changes are not in
//!   the shading batch, so mappings by normal or reflection use the
//!   position's change only).
//! * Space: the mapping lives in the object's space by default (the texture
//!   stays on the object when it moves); `space = "world"` places the
//!   intermediate surface in the world, which `by = "reflected"` requires
//!   (the batch carries the view direction in world space only).
//!
//! The texture builds itself from its scene keys
//! ([`ImageSurfaceTexture::create`], [`TwoPartMapping::create`]); the serde
//! forms of its `wrap` and `mapping` tables are declared here, beside the
//! code that reads them, and the scene schema embeds them.

use super::factory::SceneKeyError;
use super::image_cache::shared_mipmap_cache;
use crate::render::shading::{
    OutputDesc, OutputKind, PyramidStats, ShadingBatch, SurfaceTexture, TextureOutputs,
    TextureStats,
};
use crate::texture::{
    ColourSpace, CubeSurface, CylinderSurface, FilterMode, Frame, IntermediateSurface,
    MappingDifferentials, MappingInput, MipMap, OMapping, PlaneSurface, SamplerSettings,
    SphereSurface, WrapMode, two_part_map_with_derivatives,
};
use glam::{Vec2, Vec3, Vec4};
use serde::Deserialize;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};
use toml::Spanned;

/// The space the intermediate surface is placed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MappingSpace {
    Object,
    World,
}

/// A two-part mapping: the intermediate surface, the O mapping, the space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoPartMapping {
    pub surface: IntermediateSurface,
    pub by: OMapping,
    pub space: MappingSpace,
}

impl TwoPartMapping {
    /// uv and its derivatives for one lane of a batch.
    pub fn map_lane(&self, batch: &ShadingBatch, lane: usize) -> (Vec2, Vec2, Vec2) {
        let (input, differentials) = match self.space {
            MappingSpace::Object => (
                MappingInput {
                    position: batch.p_object[lane],
                    normal: batch.n_object[lane],
                    // Not used by the object-space mappings (see the module doc).
                    view_direction: -batch.incident[lane],
                    centroid: batch.centroid_object[lane],
                },
                MappingDifferentials {
                    dposition_dx: batch.dpdx_object[lane],
                    dposition_dy: batch.dpdy_object[lane],
                    ..MappingDifferentials::default()
                },
            ),
            MappingSpace::World => (
                MappingInput {
                    // The mappings are f32: the exact world point, rounded.
                    position: batch.p_world_rounded(lane),
                    normal: batch.n_world[lane],
                    view_direction: -batch.incident[lane],
                    centroid: Vec3::ZERO,
                },
                MappingDifferentials::default(),
            ),
        };
        let mapped = two_part_map_with_derivatives(&self.surface, self.by, &input, &differentials);
        (mapped.mapped.uv, mapped.duv_dx, mapped.duv_dy)
    }
}

/// An image as a surface texture (outputs `color`, `alpha`, `luminance`).
pub struct ImageSurfaceTexture {
    path: PathBuf,
    colour_space: ColourSpace,
    mipmap: OnceLock<Arc<MipMap>>,
    pub sampler: SamplerSettings,
    pub mapping: Option<TwoPartMapping>,
    /// uv = uv_scale · uv (surface uv only; a mapping has its own scales).
    pub uv_scale: Vec2,
    outputs: Vec<OutputDesc>,
}

impl std::fmt::Debug for ImageSurfaceTexture {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ImageSurfaceTexture")
            .field("path", &self.path)
            .field("sampler", &self.sampler)
            .field("mapping", &self.mapping)
            .finish()
    }
}

/// Magenta: what an image that stopped decoding after the header check
/// shows, so the failure is visible rather than silent black.
const UNREADABLE_IMAGE_COLOUR: Vec4 = Vec4::new(1.0, 0.0, 1.0, 1.0);

impl ImageSurfaceTexture {
    /// A texture on the image at `path`, loaded on first use.
    pub fn new(
        path: PathBuf,
        colour_space: ColourSpace,
        sampler: SamplerSettings,
        mapping: Option<TwoPartMapping>,
    ) -> Self {
        Self {
            path,
            colour_space,
            mipmap: OnceLock::new(),
            sampler,
            mapping,
            uv_scale: Vec2::ONE,
            outputs: vec![
                OutputDesc::new("color", OutputKind::Color),
                OutputDesc::new("alpha", OutputKind::Float),
                OutputDesc::new("luminance", OutputKind::Float),
            ],
        }
    }

    /// Decodes the image and builds its pyramid now, if not done yet
    /// ([`Self::create`] does, so scene errors come at load time).
    pub fn load(&self) -> Result<&Arc<MipMap>, crate::texture::TextureError> {
        if let Some(mipmap) = self.mipmap.get() {
            return Ok(mipmap);
        }
        let mipmap = shared_mipmap_cache().get_or_load(&self.path, self.colour_space)?;
        Ok(self.mipmap.get_or_init(|| mipmap))
    }

    /// The pyramid, loading it on first use; `None` if it cannot be decoded
    /// (only for a texture made with [`Self::new`], which defers the load).
    pub fn mipmap(&self) -> Option<&Arc<MipMap>> {
        match self.load() {
            Ok(mipmap) => Some(mipmap),
            Err(error) => {
                static REPORTED: OnceLock<()> = OnceLock::new();
                REPORTED.get_or_init(|| eprintln!("warning: {error}; shading it magenta"));
                None
            }
        }
    }

    /// The linear RGBA value for one lane.
    pub fn sample_lane(&self, mipmap: &MipMap, batch: &ShadingBatch, lane: usize) -> Vec4 {
        let (uv, duv_dx, duv_dy) = match &self.mapping {
            Some(mapping) => mapping.map_lane(batch, lane),
            None => (
                batch.uv[lane] * self.uv_scale,
                batch.duvdx[lane] * self.uv_scale,
                batch.duvdy[lane] * self.uv_scale,
            ),
        };
        mipmap.sample(uv, duv_dx, duv_dy, &self.sampler)
    }
}

impl SurfaceTexture for ImageSurfaceTexture {
    fn outputs(&self) -> &[OutputDesc] {
        &self.outputs
    }

    /// The pyramid is reported only once something was shaded with it.
    fn stats(&self) -> TextureStats {
        TextureStats::Image {
            path: self.path.clone(),
            pyramid: self.mipmap.get().map(|mipmap| PyramidStats {
                width: mipmap.width(),
                height: mipmap.height(),
                levels: mipmap.n_levels(),
            }),
        }
    }

    fn evaluate(&self, batch: &ShadingBatch, out: &mut TextureOutputs) {
        let mipmap = self.mipmap();
        for lane in 0..batch.len() {
            let value = match mipmap {
                Some(mipmap) => self.sample_lane(mipmap, batch, lane),
                None => UNREADABLE_IMAGE_COLOUR,
            };
            let colour = value.truncate();
            out.color_mut(0)[lane] = colour;
            out.float_mut(1)[lane] = value.w;
            out.float_mut(2)[lane] = colour.dot(crate::texture::REC709_LUMA_F32);
        }
    }
}

/// `wrap = "repeat"` or `wrap = ["repeat", "clamp"]` (u, v).
#[derive(Deserialize, Clone)]
#[serde(untagged)]
pub enum WrapSection {
    Both(String),
    PerAxis([String; 2]),
}

/// The `mapping` table of an image texture.
#[derive(Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct MappingSection {
    surface: Spanned<String>,
    by: Spanned<String>,
    #[serde(default)]
    space: Option<Spanned<String>>,
    /// Centre / origin of the intermediate surface.
    #[serde(default)]
    origin: [f32; 3],
    /// The plane's normal, the cylinder's and sphere's axis, the cube's w.
    #[serde(default = "default_axis")]
    axis: [f32; 3],
    /// The direction of the frame's u axis (projected perpendicular to axis).
    #[serde(default = "default_reference")]
    reference: [f32; 3],
    /// Plane: world size of the texture's unit square (one number or [u, v]).
    #[serde(default)]
    scale: Option<ScaleSection>,
    radius: Option<f32>,
    c: Option<f32>,
    d: Option<f32>,
    #[serde(default)]
    theta0: f32,
    #[serde(default)]
    h0: f32,
    half_size: Option<f32>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(untagged)]
enum ScaleSection {
    Uniform(f32),
    PerAxis([f32; 2]),
}

fn default_axis() -> [f32; 3] {
    [0.0, 1.0, 0.0]
}
fn default_reference() -> [f32; 3] {
    [1.0, 0.0, 0.0]
}

/// The image-texture keys of a scene's texture table, as
/// [`ImageSurfaceTexture::create`] reads them (`wrap` and `mapping` in the
/// serde forms above; the rest of the table is the scene loader's).
pub struct ImageTextureKeys<'a> {
    pub image: &'a Spanned<String>,
    pub filter: Option<&'a Spanned<String>>,
    pub wrap: Option<&'a Spanned<WrapSection>>,
    pub mapping: Option<&'a Spanned<MappingSection>>,
    pub colour_space: Option<&'a Spanned<String>>,
    pub uv_scale: Option<&'a Spanned<[f32; 2]>>,
    /// The mip-mapping quality knob: false turns `trilinear` (mip-mapped)
    /// into `bilinear` at level 0, whatever the scene asked for.
    pub mip_mapping: bool,
}

fn parse_wrap(text: &str) -> Option<WrapMode> {
    match text {
        "repeat" => Some(WrapMode::Repeat),
        "clamp" => Some(WrapMode::Clamp),
        "mirror" => Some(WrapMode::Mirror),
        _ => None,
    }
}

fn finite_positive(value: f32, what: &str, span: &Range<usize>) -> Result<f32, SceneKeyError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(SceneKeyError::new(
            Some(span.clone()),
            format!("mapping.{what} must be finite and positive, not {value}"),
        ))
    }
}

impl TwoPartMapping {
    /// Builds the intermediate surface and O mapping of a `mapping` table.
    pub fn create(section: &Spanned<MappingSection>) -> Result<TwoPartMapping, SceneKeyError> {
        let span = section.span();
        let table = section.get_ref();
        let axis = Vec3::from(table.axis);
        if !(axis.is_finite() && axis.length() > 0.0) {
            return Err(SceneKeyError::new(
                Some(span),
                "mapping.axis must be a non-zero vector".into(),
            ));
        }
        let frame = Frame::new(table.origin.into(), axis, table.reference.into());
        let surface = match table.surface.get_ref().as_str() {
            "plane" => {
                let (scale_u, scale_v) = match table.scale {
                    None => (1.0, 1.0),
                    Some(ScaleSection::Uniform(s)) => (s, s),
                    Some(ScaleSection::PerAxis([u, v])) => (u, v),
                };
                // A negative scale flips that axis (e.g. to stand an image upright).
                if !(scale_u.is_finite() && scale_v.is_finite() && scale_u != 0.0 && scale_v != 0.0)
                {
                    return Err(SceneKeyError::new(
                        Some(span),
                        "mapping.scale must be finite and non-zero".into(),
                    ));
                }
                IntermediateSurface::Plane(PlaneSurface {
                    frame,
                    scale_u,
                    scale_v,
                })
            }
            "cylinder" => {
                let radius = finite_positive(table.radius.unwrap_or(1.0), "radius", &span)?;
                // Default c = r makes u = θ − θ₀ ... one turn is u ∈ [0, 2π);
                // c = 2πr/1 wraps the image once around, the useful default.
                let c = table.c.unwrap_or(std::f32::consts::TAU * radius);
                let d = table.d.unwrap_or(-1.0);
                if !(c.is_finite() && c != 0.0 && d.is_finite() && d != 0.0) {
                    return Err(SceneKeyError::new(
                        Some(span),
                        "mapping.c and mapping.d must be finite and non-zero".into(),
                    ));
                }
                IntermediateSurface::Cylinder(CylinderSurface {
                    frame,
                    radius,
                    c,
                    d,
                    theta0: table.theta0,
                    h0: table.h0,
                })
            }
            "cube" => IntermediateSurface::Cube(CubeSurface {
                frame,
                half_size: finite_positive(table.half_size.unwrap_or(1.0), "half_size", &span)?,
            }),
            "sphere" => IntermediateSurface::Sphere(SphereSurface {
                frame,
                radius: finite_positive(table.radius.unwrap_or(1.0), "radius", &span)?,
            }),
            other => {
                return Err(SceneKeyError::new(
                    Some(table.surface.span()),
                    format!(
                        "mapping.surface `{other}` is not one of plane, cylinder, cube, sphere"
                    ),
                ));
            }
        };
        let by = match table.by.get_ref().as_str() {
            "reflected" => OMapping::ReflectedRay,
            "normal" => OMapping::SurfaceNormal,
            "centroid" => OMapping::Centroid,
            "intermediate" => OMapping::IntermediateNormal,
            other => {
                return Err(SceneKeyError::new(
                    Some(table.by.span()),
                    format!(
                        "mapping.by `{other}` is not one of reflected, normal, centroid, intermediate"
                    ),
                ));
            }
        };
        let space = match table.space.as_ref().map(|s| s.get_ref().as_str()) {
            None | Some("object") => MappingSpace::Object,
            Some("world") => MappingSpace::World,
            Some(other) => {
                return Err(SceneKeyError::new(
                    table.space.as_ref().map(|s| s.span()),
                    format!("mapping.space `{other}` is not object or world"),
                ));
            }
        };
        if by == OMapping::ReflectedRay && space == MappingSpace::Object {
            return Err(SceneKeyError::new(
            Some(table.by.span()),
            "mapping.by = \"reflected\" needs space = \"world\" (the view direction is known in world space only)".into(),
        ));
        }
        Ok(TwoPartMapping { surface, by, space })
    }
}

impl ImageSurfaceTexture {
    /// Builds an image texture from its scene keys; `base_directory` anchors
    /// the image path. Decodes the image now (through the shared cache), so
    /// an unreadable, corrupt or oversized image is an error at its scene
    /// key, never a texture that fails while rendering.
    pub fn create(
        section: &ImageTextureKeys,
        base_directory: &Path,
    ) -> Result<ImageSurfaceTexture, SceneKeyError> {
        let path = base_directory.join(section.image.get_ref());
        let filter = match section.filter.map(|f| f.get_ref().as_str()) {
            None | Some("trilinear") => FilterMode::Trilinear,
            Some("bilinear") => FilterMode::Bilinear,
            Some("point") => FilterMode::Point,
            Some(other) => {
                return Err(SceneKeyError::new(
                    section.filter.map(|f| f.span()),
                    format!("texture.filter `{other}` is not one of point, bilinear, trilinear"),
                ));
            }
        };
        // Mip-mapping off: the same reconstruction at full resolution, so the
        // knob isolates the pyramid (point sampling stays point sampling).
        let filter = if !section.mip_mapping && filter == FilterMode::Trilinear {
            FilterMode::Bilinear
        } else {
            filter
        };
        let (wrap_u, wrap_v) = match section.wrap {
            None => (WrapMode::Repeat, WrapMode::Repeat),
            Some(wrap) => {
                let bad = |text: &str| {
                    SceneKeyError::new(
                        Some(wrap.span()),
                        format!("texture.wrap `{text}` is not one of repeat, clamp, mirror"),
                    )
                };
                match wrap.get_ref() {
                    WrapSection::Both(mode) => {
                        let mode = parse_wrap(mode).ok_or_else(|| bad(mode))?;
                        (mode, mode)
                    }
                    WrapSection::PerAxis([u, v]) => (
                        parse_wrap(u).ok_or_else(|| bad(u))?,
                        parse_wrap(v).ok_or_else(|| bad(v))?,
                    ),
                }
            }
        };
        let colour_space = match section.colour_space.map(|c| c.get_ref().as_str()) {
            None | Some("auto") => ColourSpace::Auto,
            Some("srgb") => ColourSpace::Srgb,
            Some("linear") => ColourSpace::Linear,
            Some(other) => {
                return Err(SceneKeyError::new(
                    section.colour_space.map(|c| c.span()),
                    format!("texture.colour_space `{other}` is not one of auto, srgb, linear"),
                ));
            }
        };
        let mapping = section.mapping.map(TwoPartMapping::create).transpose()?;
        let mut texture = ImageSurfaceTexture::new(
            path,
            colour_space,
            SamplerSettings {
                wrap_u,
                wrap_v,
                filter,
            },
            mapping,
        );
        if let Some(scale) = section.uv_scale {
            let scale = Vec2::from(*scale.get_ref());
            if !scale.is_finite() {
                return Err(SceneKeyError::new(
                    Some(section.uv_scale.unwrap().span()),
                    "texture.uv_scale must be finite".into(),
                ));
            }
            texture.uv_scale = scale;
        }
        texture
            .load()
            .map_err(|error| SceneKeyError::new(Some(section.image.span()), error.to_string()))?;
        Ok(texture)
    }
}
