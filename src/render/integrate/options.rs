//! What a render is asked and what it reports: [`RenderOptions`] (the
//! overrides of a scene's settings and how to run), [`RenderStats`] and
//! [`RenderOutput`], and [`RenderError`].

use crate::render::film::{Image, ImageSettingsError, validate_image_settings};
use crate::render::scene::description::Scene;
use crate::render::texturing::bump::BumpStats;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum RenderMode {
    #[default]
    Trace,
    Raster,
}

/// Overrides of the scene's own settings, and how to run.
#[derive(Clone, Default)]
pub struct RenderOptions {
    pub width: Option<u32>,
    pub height: Option<u32>,
    pub samples_per_pixel: Option<u32>,
    pub max_depth: Option<u32>,
    pub mode: RenderMode,
    /// Worker threads; `None` uses rayon's default (one per core).
    pub threads: Option<usize>,
    pub time: Option<f32>,
    /// Called with the number of image rows just finished, from any thread.
    pub progress: Option<Arc<dyn Fn(u32) + Send + Sync>>,
    /// Raster mode: render every light's shadow Z-buffer, even those
    /// `raster::shadow_map_needed` proves unnecessary (for testing that
    /// skipping them changes nothing).
    pub build_every_shadow_map: bool,
    /// Set it to stop the render in flight (a live preview whose script
    /// changed): bands not yet started are skipped and `render_scene`
    /// returns [`RenderError::Cancelled`].
    pub cancel: Option<Arc<AtomicBool>>,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct RenderStats {
    pub width: u32,
    pub height: u32,
    pub samples_per_pixel: u32,
    pub camera_samples: u64,
    /// Camera, reflected, refracted and see-through rays.
    pub rays: u64,
    pub shadow_rays: u64,
    pub texture_batches: u64,
    /// Samples whose radiance came out NaN or infinite; they were replaced
    /// by black and must be reported to the user.
    pub nan_samples: u64,
    pub infinite_samples: u64,
    /// The bump stage (Watt §8.4): batches bumped, extra FD evaluations,
    /// and AD requests that fell back to finite differences.
    pub bump: BumpStats,
    /// Raster mode's shadow Z-buffers, built and skipped (zero when tracing).
    pub shadow_maps: ShadowMapStats,
    pub elapsed: Duration,
}

impl RenderStats {
    pub fn samples_per_second(&self) -> f64 {
        self.camera_samples as f64 / self.elapsed.as_secs_f64().max(1e-9)
    }
}

#[derive(Clone, Debug)]
pub struct RenderOutput {
    pub image: Image,
    pub stats: RenderStats,
}

#[derive(Clone, Debug, PartialEq)]
pub enum RenderError {
    /// The image size or sample count is outside the film's limits.
    Settings(ImageSettingsError),
    ThreadPool(String),
    /// [`RenderOptions::cancel`] was set before the render finished.
    Cancelled,
}

impl std::fmt::Display for RenderError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RenderError::Settings(error) => write!(f, "{error}"),
            RenderError::ThreadPool(message) => write!(f, "cannot start worker threads: {message}"),
            RenderError::Cancelled => write!(f, "the render was cancelled"),
        }
    }
}

impl std::error::Error for RenderError {}

/// The size and sample count a render will use, validated.
pub fn resolve_settings(
    scene: &Scene,
    options: &RenderOptions,
) -> Result<(u32, u32, u32), RenderError> {
    let width = options.width.unwrap_or(scene.settings.width);
    let height = options.height.unwrap_or(scene.settings.height);
    let spp = options
        .samples_per_pixel
        .unwrap_or(scene.settings.samples_per_pixel);
    validate_image_settings(width, height, spp).map_err(RenderError::Settings)?;
    Ok((width, height, spp))
}

/// Shadow Z-buffers of a raster render (a trace render uses shadow rays and
/// builds none).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ShadowMapStats {
    /// Lights whose shadow map was rendered.
    pub built: u32,
    /// Lights whose shadow map was skipped because nothing in the scene can
    /// shadow what the light shines on (`raster::shadow_map_needed`).
    pub skipped: u32,
    /// Depth maps rendered over the built lights (6 per cube map, 1 per
    /// orthographic map).
    pub depth_maps: u32,
}
