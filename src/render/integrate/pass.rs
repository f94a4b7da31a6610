//! One pass of an integrator over the image, or over an adaptive pass's
//! pixels: what `render_scene` runs once and `adaptive` runs per half-round.

use super::band::Film;
use super::options::{RenderError, RenderMode, RenderOptions, RenderStats};
use super::raster::render_raster;
use super::shade::RenderContext;
use super::trace::render_trace;

/// The render's worker threads, `options.threads` of them (rayon's default
/// without).
pub(crate) fn thread_pool(options: &RenderOptions) -> Result<rayon::ThreadPool, RenderError> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(threads) = options.threads {
        builder = builder.num_threads(threads.max(1));
    }
    builder
        .build()
        .map_err(|error| RenderError::ThreadPool(error.to_string()))
}

/// One pass of `context`'s integrator over the image (or an adaptive
/// pass's pixels) in `pool`: the film and the work counts.
pub(crate) fn run_integrator(
    pool: &rayon::ThreadPool,
    context: &RenderContext,
    options: &RenderOptions,
) -> Result<(Film, RenderStats), RenderError> {
    match options.mode {
        RenderMode::Trace => pool.install(|| render_trace(context, options.progress.as_deref())),
        RenderMode::Raster => pool.install(|| render_raster(context, options.progress.as_deref())),
    }
    .ok_or(RenderError::Cancelled)
}
