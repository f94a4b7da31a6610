//! `texl render --shard K/N`: which shard this task renders (`farm`), the
//! file it goes to, and writing its film and manifest
//! (`texl::render::studies::shard`); `render.rs` calls it and prints the
//! warnings. `texl merge` reads the shards back.

use super::farm::TaskPart;
use indicatif::ProgressBar;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};
use texl::render::RenderStats;
use texl::render::integrate::band::{BAND_ROWS, band_count};
use texl::render::integrate::options::{RenderError, ShardSelection};
use texl::render::studies::animate::frame_path;
use texl::render::studies::shard::{SHARD_EXTENSION, ShardCost, ShardManifest, write_shard};
use texl::render::{RenderMode, RenderOptions, Scene, render_film};

/// The shard a `texl render --shard` task renders.
pub struct ResolvedShard {
    pub selection: ShardSelection,
    /// `-o` with its frame-number placeholder, if any, replaced by K.
    pub path: PathBuf,
    /// The variable `auto` read K from.
    pub source: Option<&'static str>,
    /// What decides the image besides the input files, for the manifest.
    pub settings: String,
}

impl ResolvedShard {
    /// The image rows this shard renders (for the progress bar).
    pub fn rows(&self, height: u32) -> u32 {
        (0..band_count(height))
            .filter(|&band| self.selection.owns(band))
            .map(|band| BAND_ROWS.min(height - band * BAND_ROWS))
            .sum()
    }
}

/// `--shard`'s index and output path (`None` without `--shard`); a usage
/// error is printed and exits 2. `settings` describes what decides the
/// image besides the input files.
pub fn resolve(
    part: Option<TaskPart>,
    output: &Path,
    settings: impl FnOnce() -> String,
) -> Result<Option<ResolvedShard>, ExitCode> {
    let Some(part) = part else {
        return Ok(None);
    };
    let usage = |message: String| {
        eprintln!("error: {message}");
        ExitCode::from(2)
    };
    let (index, source) =
        super::farm::task_index_from_environment("--shard", part).map_err(usage)?;
    let pattern = output.to_string_lossy();
    let path = frame_path(&pattern, index);
    let is_shard = path
        .extension()
        .is_some_and(|extension| extension.eq_ignore_ascii_case(SHARD_EXTENSION));
    if !is_shard {
        return Err(usage(format!(
            "{}: --shard writes a .{SHARD_EXTENSION} file (such as shards/part_%04d.{SHARD_EXTENSION}); `texl merge` makes the image",
            path.display()
        )));
    }
    Ok(Some(ResolvedShard {
        selection: ShardSelection {
            index,
            count: part.count,
        },
        path,
        source,
        settings: settings(),
    }))
}

/// Renders the shard and writes it; the render's statistics, or exit 1
/// for a render error, 2 for an output that cannot be written.
pub fn render(
    scene: &Scene,
    options: &RenderOptions,
    shard: &ResolvedShard,
    progress_bar: Option<ProgressBar>,
) -> Result<RenderStats, ExitCode> {
    let result = render_film(scene, options);
    if let Some(bar) = progress_bar {
        bar.finish_and_clear();
    }
    let (film, stats) = match result {
        Ok(rendered) => rendered,
        Err(error) => {
            eprintln!("error: {error}");
            if matches!(error, RenderError::Runtime(_)) {
                eprintln!(
                    "error: {} was not written (--keep-going writes it with those samples black)",
                    shard.path.display()
                );
            }
            return Err(ExitCode::from(1));
        }
    };
    let bands = film.bands().len() as u32;
    let manifest = ShardManifest {
        texl_version: env!("CARGO_PKG_VERSION").to_string(),
        shard: shard.selection.index,
        shards: shard.selection.count,
        width: stats.width,
        height: stats.height,
        samples_per_pixel: stats.samples_per_pixel,
        filter_radius: film.filter_radius(),
        mode: match options.mode {
            RenderMode::Trace => "trace",
            RenderMode::Raster => "raster",
        }
        .to_string(),
        settings: shard.settings.clone(),
        inputs: ShardManifest::inputs_read(),
        cost: ShardCost::from_stats(&stats, bands),
    };
    if let Err(error) = write_shard(&shard.path, &manifest, &film) {
        eprintln!("error: {error}");
        return Err(ExitCode::from(2));
    }
    Ok(stats)
}

impl ResolvedShard {
    /// The line `texl render --shard` ends with.
    pub fn summary(&self, stats: &RenderStats, start: Instant, loading: Duration) -> String {
        let bands = (0..band_count(stats.height))
            .filter(|&band| self.selection.owns(band))
            .count();
        format!(
            "{}: shard {}/{}{}, {bands} of {} bands of {BAND_ROWS} rows, {}x{}, {} spp, {:.2} s ({:.2} s loading and compiling, {:.2} s rendering), {} rays, {} shadow rays",
            self.path.display(),
            self.selection.index,
            self.selection.count,
            self.source
                .map_or(String::new(), |name| format!(" (from {name})")),
            band_count(stats.height),
            stats.width,
            stats.height,
            stats.samples_per_pixel,
            start.elapsed().as_secs_f64(),
            loading.as_secs_f64(),
            stats.elapsed.as_secs_f64(),
            stats.rays,
            stats.shadow_rays,
        )
    }
}
