//! The pixel probe: what the tracer's camera samples of one pixel see
//! before lighting — the object hit, P in world, object and texture space,
//! the footprint, every output the material's texture computed there, and
//! the octaves each band-limited noise call kept.
//! `texl render --probe X,Y` prints it; `ProbeReport` serialises for tools.
//!
//! The samples are the render's own (`band::band_camera_samples` positions,
//! the camera's ray differentials), and the texture is evaluated through
//! the material's texture space exactly as a render evaluates it.

use serde::Serialize;

use super::band::{CameraSample, band_camera_samples};
use super::options::{RenderError, RenderOptions};
use super::shade::RenderContext;
use super::trace::{HitNeeds, interaction_at};
use crate::render::scene::description::Scene;
use crate::render::shading::{BandLimitedCall, OutputKind, ShadingBatch, TextureOutputs};
use crate::render::texturing::space::TextureSpace;

/// Every camera sample of one pixel.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProbeReport {
    /// `[x, y]`, from the top-left pixel `[0, 0]`.
    pub pixel: [u32; 2],
    /// The image size the samples were placed for.
    pub width: u32,
    pub height: u32,
    pub samples: Vec<ProbeSample>,
}

/// One camera sample: where it is on the film, and what its primary ray hit.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProbeSample {
    /// Film coordinates in pixels.
    pub film: [f32; 2],
    /// `None` when the ray escaped the scene.
    pub hit: Option<ProbeHit>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProbeHit {
    /// Index of the object in the scene.
    pub object: usize,
    pub material: String,
    /// The exact world point (f64: the render frame's origin plus the f32
    /// offset the renderer shaded, so it is right however far out).
    pub p_world: [f64; 3],
    pub p_object: [f32; 3],
    /// P as the texture sees it (object or world space, then the
    /// material's texture transform), exact as `p_world` is.
    pub p_texture: [f64; 3],
    /// The sample's footprint in texture space (0 = a point sample).
    pub footprint: f32,
    pub n_world: [f32; 3],
    pub uv: [f32; 2],
    pub time: f32,
    /// Every output of the material's texture (none when it has no texture).
    pub outputs: Vec<ProbeOutput>,
    /// Each band-limited `turbulence`/`fbm` call the texture made here and
    /// how many octaves band-limiting kept.
    pub band_limited_calls: Vec<BandLimitedCall>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProbeOutput {
    pub name: String,
    /// One value for a float output, three for a colour.
    pub value: Vec<f32>,
}

/// Why a probe could not run.
#[derive(Debug)]
pub enum ProbeError {
    Render(RenderError),
    /// The pixel is not in the image.
    OutsideImage {
        pixel: [u32; 2],
        width: u32,
        height: u32,
    },
}

impl std::fmt::Display for ProbeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ProbeError::Render(error) => write!(f, "{error}"),
            ProbeError::OutsideImage {
                pixel: [x, y],
                width,
                height,
            } => write!(
                f,
                "pixel {x},{y} is outside the {width}x{height} image (x in 0..{width}, y in 0..{height})"
            ),
        }
    }
}

impl std::error::Error for ProbeError {}

/// Probe pixel (`x`, `y`) of `scene` rendered with `options` (size, spp and
/// time as a render would use them).
pub fn probe_pixel(
    scene: &Scene,
    options: &RenderOptions,
    x: u32,
    y: u32,
) -> Result<ProbeReport, ProbeError> {
    let context = RenderContext::new(scene, options).map_err(ProbeError::Render)?;
    if x >= context.width || y >= context.height {
        return Err(ProbeError::OutsideImage {
            pixel: [x, y],
            width: context.width,
            height: context.height,
        });
    }
    let mut row: Vec<CameraSample> = Vec::new();
    band_camera_samples(&context, y, y + 1, &mut row);
    let spp = context.samples_per_pixel as usize;
    let samples = row[x as usize * spp..(x as usize + 1) * spp]
        .iter()
        .map(|sample| ProbeSample {
            film: [sample.film_x, sample.film_y],
            hit: probe_sample(&context, sample),
        })
        .collect();
    Ok(ProbeReport {
        pixel: [x, y],
        width: context.width,
        height: context.height,
        samples,
    })
}

fn probe_sample(context: &RenderContext, sample: &CameraSample) -> Option<ProbeHit> {
    let (ray, differential) =
        context
            .camera
            .generate_ray(sample.film_x, sample.film_y, context.differential_scale);
    let (object_index, hit) = context.closest_hit(&ray)?;
    let (_, shading) = interaction_at(
        context,
        &ray,
        Some(&differential),
        object_index,
        &hit,
        HitNeeds::ALL,
    );
    let scene = context.scene;
    let material = &scene.materials[context.objects[object_index].material_index];
    let mut batch = ShadingBatch::with_capacity(1);
    batch.push(&shading);
    batch.p_world_origin = context.origin;
    // What the texture sees: the batch through the material's texture
    // space, by the same code a render runs.
    let seen = match &material.texture {
        Some(texture) if !material.texture_space.is_plain_object_space() => {
            let space = TextureSpace::new(texture.clone(), material.texture_space, &scene.objects);
            let mut seen = ShadingBatch::with_capacity(1);
            space.transform_batch(&batch, &mut seen);
            seen
        }
        _ => batch.clone(),
    };
    let outputs = match &material.texture {
        Some(texture) => {
            let mut out = TextureOutputs::new(texture.outputs(), 1);
            texture.evaluate(&batch, &mut out);
            texture
                .outputs()
                .iter()
                .enumerate()
                .map(|(index, desc)| ProbeOutput {
                    name: desc.name.clone(),
                    value: match desc.kind {
                        OutputKind::Float => vec![out.float_at(index, 0)],
                        OutputKind::Color => out.color_at(index, 0).to_array().to_vec(),
                    },
                })
                .collect()
        }
        None => Vec::new(),
    };
    let band_limited_calls = material
        .texture
        .as_ref()
        .map_or_else(Vec::new, |texture| texture.band_limited_calls(&batch));
    Some(ProbeHit {
        object: object_index,
        material: material.name.clone(),
        p_world: batch.p_world_absolute(0).to_array(),
        p_object: shading.p_object.to_array(),
        p_texture: seen.p_object_absolute(0).to_array(),
        footprint: seen.footprint[0],
        n_world: shading.n_world.to_array(),
        uv: shading.uv.to_array(),
        time: shading.time,
        outputs,
        band_limited_calls,
    })
}
