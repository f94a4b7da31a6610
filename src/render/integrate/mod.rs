//! How pixels are computed: [`render_scene`] validates the settings, builds
//! the `shade::RenderContext` and hands it to one of two integrators, the
//! Whitted ray tracer (`trace`) or the z-buffer rasterizer (`raster`);
//! [`render_film`] stops before the film is resolved, for a shard.
//!
//! Both share everything but visibility: `options` (what a render is asked
//! and reports), `shade` (the shading sample of a surface point, texture
//! evaluation, bump, direct lighting, what escaped rays see) and `band`
//! (camera samples of a band of rows, the filter splat, the film). Neither
//! integrator imports the other. `adaptive` renders to a target error in
//! rounds of passes of these same integrators (`render_progressive`);
//! `pass` runs one integrator pass in a thread pool.

pub mod adaptive;
pub mod band;
pub mod options;
pub mod pass;
pub mod probe;
pub mod raster;
pub mod shade;
pub mod trace;

use crate::render::scene::description::Scene;
use band::Film;
use options::{RenderError, RenderOptions, RenderOutput, RenderStats};
use pass::{run_integrator, thread_pool};
use shade::RenderContext;
use std::time::Instant;

/// Renders `scene` with `options`: the library entry point behind `texl render`.
pub fn render_scene(scene: &Scene, options: &RenderOptions) -> Result<RenderOutput, RenderError> {
    let (film, stats) = render_film(scene, options)?;
    Ok(RenderOutput {
        image: film.resolve(),
        stats,
    })
}

/// [`render_scene`] before the film is resolved: the exact accumulators of
/// the bands `options.shard` selects (all of them without), behind
/// `texl render --shard`.
pub fn render_film(
    scene: &Scene,
    options: &RenderOptions,
) -> Result<(Film, RenderStats), RenderError> {
    let context = RenderContext::new(scene, options)?;
    let (width, height, spp) = (context.width, context.height, context.samples_per_pixel);
    let start = Instant::now();
    let pool = thread_pool(options)?;
    let (film, mut stats) = run_integrator(&pool, &context, options)?;
    stats.width = width;
    stats.height = height;
    stats.samples_per_pixel = spp;
    stats.elapsed = start.elapsed();
    // A runtime error left NaN samples (black in the image): the picture is
    // wrong, so it is not the render's result unless the caller asked.
    if !options.keep_going
        && let Some(report) = scene.runtime_error()
    {
        return Err(RenderError::Runtime(report));
    }
    Ok((film, stats))
}
