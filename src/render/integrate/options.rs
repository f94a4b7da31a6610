//! What a render is asked and what it reports: [`RenderOptions`] (the
//! overrides of a scene's settings and how to run, and which bands:
//! [`ShardSelection`]), [`RenderStats`] and
//! [`RenderOutput`], [`RenderError`], and the bounds on a render's work
//! that the film's limits do not cover ([`MAX_DEPTH`], [`MAX_THREADS`]).

use crate::render::film::{Image, ImageSettingsError, validate_image_settings};
use crate::render::scene::description::{MAX_DEPTH, Scene};
use crate::render::shading::RuntimeErrorReport;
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
    /// Finish a render whose textures hit runtime errors (those samples
    /// black) instead of failing it with [`RenderError::Runtime`].
    pub keep_going: bool,
    /// Set it to stop the render in flight (a live preview whose script
    /// changed): bands not yet started are skipped and `render_scene`
    /// returns [`RenderError::Cancelled`].
    pub cancel: Option<Arc<AtomicBool>>,
    /// Render only this shard's bands (`texl render --shard K/N`); the
    /// other pixels of the image are black, and [`render_film`]'s film
    /// holds only the shard's accumulators.
    ///
    /// [`render_film`]: crate::render::integrate::render_film
    pub shard: Option<ShardSelection>,
}

/// Which bands a render owns: band `b` belongs to shard `b mod count`.
/// Interleaving 4-row bands spreads the costly parts of an image (the
/// marble, not the sky) evenly over the shards, whatever their position.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShardSelection {
    pub index: u32,
    pub count: u32,
}

impl ShardSelection {
    pub fn owns(self, band: u32) -> bool {
        band % self.count == self.index
    }
}

/// The most worker threads a render may ask for. More threads than cores
/// only cost memory and start-up (each has its own stack and workspace);
/// this bound stops a typo from spawning millions before any work.
pub const MAX_THREADS: usize = 1024;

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
    /// Adds the counts of work another part of the render did (a band, or
    /// an adaptive pass): samples, rays, batches, non-finite samples and
    /// bump work; sizes, shadow maps and time are the caller's.
    pub fn accumulate(&mut self, other: &RenderStats) {
        self.camera_samples += other.camera_samples;
        self.rays += other.rays;
        self.shadow_rays += other.shadow_rays;
        self.texture_batches += other.texture_batches;
        self.nan_samples += other.nan_samples;
        self.infinite_samples += other.infinite_samples;
        self.bump.batches += other.bump.batches;
        self.bump.extra_evaluations += other.bump.extra_evaluations;
        self.bump.ad_fallback_batches += other.bump.ad_fallback_batches;
    }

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
    /// `max_depth` over [`MAX_DEPTH`].
    TooDeep(u32),
    /// `threads` over [`MAX_THREADS`].
    TooManyThreads(usize),
    ThreadPool(String),
    /// A texture hit a runtime error (a loop over its trip limit, …) and
    /// the render was not asked to keep going; the image is discarded.
    Runtime(RuntimeErrorReport),
    /// [`RenderOptions::cancel`] was set before the render finished.
    Cancelled,
    /// A shard index not below its count, or a count of zero.
    Shard(ShardSelection),
}

impl std::fmt::Display for RenderError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RenderError::Settings(error) => write!(f, "{error}"),
            RenderError::TooDeep(depth) => write!(
                f,
                "max_depth {depth} is too deep (at most {MAX_DEPTH} bounces)"
            ),
            RenderError::TooManyThreads(threads) => write!(
                f,
                "{threads} worker threads is too many (at most {MAX_THREADS})"
            ),
            RenderError::ThreadPool(message) => write!(f, "cannot start worker threads: {message}"),
            RenderError::Runtime(report) => write!(f, "{}", report.describe()),
            RenderError::Cancelled => write!(f, "the render was cancelled"),
            RenderError::Shard(shard) => write!(
                f,
                "shard {}/{}: the index must be below the count, counting from 0",
                shard.index, shard.count
            ),
        }
    }
}

impl std::error::Error for RenderError {}

/// The size and sample count a render will use, validated, with the
/// recursion depth and thread count checked against their bounds (before
/// any thread is started).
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
    let max_depth = options.max_depth.unwrap_or(scene.settings.max_depth);
    if max_depth > MAX_DEPTH {
        return Err(RenderError::TooDeep(max_depth));
    }
    if let Some(threads) = options.threads {
        validate_threads(threads)?;
    }
    if let Some(shard) = options.shard
        && shard.index >= shard.count
    {
        return Err(RenderError::Shard(shard));
    }
    Ok((width, height, spp))
}

/// A requested worker-thread count against [`MAX_THREADS`] (0 means one).
pub fn validate_threads(threads: usize) -> Result<(), RenderError> {
    if threads > MAX_THREADS {
        return Err(RenderError::TooManyThreads(threads));
    }
    Ok(())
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
