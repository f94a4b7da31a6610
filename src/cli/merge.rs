//! `texl merge SHARDS… -o out.png|exr|hdr`: the shard files of one
//! `texl render --shard K/N` render joined into its image, byte-identical
//! to the render on one machine (`texl::render::studies::shard`).

use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;
use texl::render::studies::shard::{
    SHARD_EXTENSION, ShardError, balance, merge_shards, read_shard,
};
use texl::render::write_image;

#[derive(Args, Debug)]
pub struct MergeArgs {
    /// Every shard file of the render (.texlshard), in any order, or
    /// directories holding them (every .texlshard file in each). Each is
    /// checked: the same render (texl version, settings, input files'
    /// contents), each shard exactly once, none truncated or damaged.
    #[arg(required = true, value_name = "SHARDS")]
    pub shards: Vec<PathBuf>,
    /// Output image: .png (8-bit sRGB) or .exr / .hdr (linear float),
    /// replaced atomically, never by a partial image.
    #[arg(short = 'o', long)]
    pub output: PathBuf,
}

pub fn run(args: MergeArgs) -> ExitCode {
    let start = Instant::now();
    if texl::render::film::OutputFormat::from_path(&args.output).is_none() {
        eprintln!(
            "error: {}: unknown image extension (use .png, .exr or .hdr)",
            args.output.display()
        );
        return ExitCode::from(2);
    }
    let paths = match shard_paths(&args.shards) {
        Ok(paths) => paths,
        Err(message) => {
            eprintln!("error: {message}");
            return ExitCode::from(1);
        }
    };
    let mut shards = Vec::with_capacity(paths.len());
    for path in &paths {
        match read_shard(path) {
            Ok(shard) => shards.push(shard),
            Err(error) => return fail(error),
        }
    }
    // Every shard is read: refuse an output that is one of them.
    if let Err(error) = texl::render::film::check_image_output(&args.output) {
        eprintln!("error: {error}");
        return ExitCode::from(2);
    }
    let merged = match merge_shards(shards) {
        Ok(merged) => merged,
        Err(error) => return fail(error),
    };
    if let Err(error) = write_image(&merged.image, &args.output) {
        eprintln!("error: {error}");
        return ExitCode::from(2);
    }
    let costs = &merged.costs;
    let manifest = &merged.manifest;
    let nan: u64 = costs.iter().map(|c| c.nan_samples).sum();
    let infinite: u64 = costs.iter().map(|c| c.infinite_samples).sum();
    eprint!(
        "{}",
        super::render::non_finite_warnings(None, nan, infinite)
    );
    let seconds: Vec<f64> = costs.iter().map(|c| c.render_seconds).collect();
    let slowest = seconds.iter().copied().fold(0.0, f64::max);
    let mean = seconds.iter().sum::<f64>() / seconds.len() as f64;
    eprintln!(
        "{}: {} shards, {}x{}, {} spp, {}; merged in {:.3} s; shard render time slowest {slowest:.3} s, mean {mean:.3} s (slowest/mean {:.2}), {} rays",
        args.output.display(),
        manifest.shards,
        manifest.width,
        manifest.height,
        manifest.samples_per_pixel,
        manifest.mode,
        start.elapsed().as_secs_f64(),
        balance(costs),
        costs.iter().map(|c| c.rays).sum::<u64>(),
    );
    ExitCode::SUCCESS
}

/// The shard files named, a directory standing for its `.texlshard` files
/// in name order (a temporary being written ends in `.tmp`, so it is not
/// one of them).
fn shard_paths(arguments: &[PathBuf]) -> Result<Vec<PathBuf>, String> {
    let mut paths = Vec::new();
    for argument in arguments {
        if !argument.is_dir() {
            paths.push(argument.clone());
            continue;
        }
        let entries = std::fs::read_dir(argument)
            .map_err(|error| format!("cannot list {}: {error}", argument.display()))?;
        let mut found = Vec::new();
        for entry in entries {
            let entry =
                entry.map_err(|error| format!("cannot list {}: {error}", argument.display()))?;
            let path = entry.path();
            if path
                .extension()
                .is_some_and(|extension| extension == SHARD_EXTENSION)
            {
                found.push(path);
            }
        }
        if found.is_empty() {
            return Err(format!(
                "{}: no .{SHARD_EXTENSION} files in this directory",
                argument.display()
            ));
        }
        found.sort();
        paths.extend(found);
    }
    Ok(paths)
}

/// A shard that cannot be read is an I/O error (2); one that is not of
/// the render, damaged, doubled or missing is bad input (1).
fn fail(error: ShardError) -> ExitCode {
    eprintln!("error: {error}");
    match error {
        ShardError::Read(ref read) if !read.is_not_found() => ExitCode::from(2),
        _ => ExitCode::from(1),
    }
}
