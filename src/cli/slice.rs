//! `texl slice FILE.texl [--texture NAME] [--size 512x512] [--z 0] [--scale 1]
//! [--time t] [--threads N] [--set k=v]... [--tileable] -o slice.png`: the
//! texture on the plane z = Z over [0, scale]², unlit (Watt Figure 8.20a).
//! The work is `texl::render::studies::slice::render_slice`; this file
//! parses and reports.
//!
//! `--tileable` writes a seamless tile: the slice's extent is the period.
//! The pixel centres are one period's uniform grid, so copies of the image
//! abut exactly when the texture repeats every `scale` in x and y (a
//! script's `pnoise`/`pturbulence`/`pfbm` with that period, or one that
//! divides it). The flag checks this before writing: it renders the tile
//! again shifted by one period in x and y and refuses (exit 1) a texture
//! whose shifted copy differs, naming the first pixel.

use std::path::PathBuf;
use std::process::ExitCode;

use texl::ir::specialise::Specialisation;
use texl::render::studies::slice::{SliceError, SliceOutput, SliceSettings, render_slice};
use texl::render::write_image;

#[derive(clap::Args, Debug)]
pub struct SliceArgs {
    /// The texture script.
    pub file: PathBuf,
    /// The texture to show when the file declares several.
    #[arg(long)]
    pub texture: Option<String>,
    /// The output to show (default: the first colour output, else the first float, as grey).
    #[arg(long)]
    pub output_name: Option<String>,
    /// Image size as WIDTHxHEIGHT.
    #[arg(long, default_value = "512x512", value_parser = super::args::parse_size)]
    pub size: (u32, u32),
    /// The slice is the plane z = Z.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub z: f64,
    /// The slice covers [0, scale]² in x and y.
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub scale: f64,
    /// The value of the `time` global.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub time: f64,
    /// Worker threads (default: one per core; at most 1024).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Bind a parameter: `name=value` (a vector as `x,y,z`, a mode by the
    /// name of its choice). Repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub set: Vec<String>,
    /// Write a seamless tile: check that the texture repeats every `scale`
    /// in x and y (the slice's extent is the period; use pnoise,
    /// pturbulence or pfbm with that period) by rendering the tile shifted
    /// by one period, and refuse it otherwise.
    #[arg(long)]
    pub tileable: bool,
    /// Output image (.png: 8-bit sRGB; .exr / .hdr: linear float).
    /// Checked before rendering: its directory must exist, and it must not
    /// be an input, a directory or a symbolic link; replaced atomically.
    #[arg(short = 'o', long, default_value = "slice.png")]
    pub output: PathBuf,
}

pub fn run(args: SliceArgs) -> ExitCode {
    if texl::render::film::OutputFormat::from_path(&args.output).is_none() {
        eprintln!(
            "error: {}: unknown image extension (use .png, .exr or .hdr)",
            args.output.display()
        );
        return ExitCode::from(2);
    }
    if let Some(threads) = args.threads
        && let Err(error) = texl::render::integrate::options::validate_threads(threads)
    {
        eprintln!("error: --threads: {error}");
        return ExitCode::from(2);
    }
    if !(args.scale.is_finite() && args.scale > 0.0) {
        eprintln!(
            "error: --scale must be a positive number, got {}",
            args.scale
        );
        return ExitCode::from(2);
    }
    let compiled = match super::eval::load(&args.file, args.texture.as_deref()) {
        Ok(compiled) => compiled,
        Err(code) => return code,
    };
    // The script and its imports are read: refuse an output that is one of
    // them, or that cannot be written, before rendering.
    if let Err(error) = texl::render::film::check_image_output(&args.output) {
        eprintln!("error: {error}");
        return ExitCode::from(2);
    }
    let bindings = match super::eval::parse_sets(&args.set, &compiled.texture) {
        Ok(bindings) => bindings,
        Err(message) => {
            eprintln!("error: {message}");
            return ExitCode::from(1);
        }
    };
    let program = match compiled.texture.specialise(&Specialisation {
        bindings: bindings.clone(),
        used_outputs: None,
    }) {
        Ok(program) => program,
        Err(error) => {
            eprintln!("error: {error}");
            return ExitCode::from(1);
        }
    };
    let (shown_name, _) = match SliceOutput::choose(&program, args.output_name.as_deref()) {
        Ok(choice) => choice,
        Err(message) => {
            eprintln!("error: {message}");
            return ExitCode::from(1);
        }
    };
    // Specialise again keeping only the shown output, so the others cost
    // nothing (an unused `opacity` is not computed).
    let program = match compiled.texture.specialise(&Specialisation {
        bindings,
        used_outputs: Some(vec![shown_name.clone()]),
    }) {
        Ok(program) => program,
        Err(error) => {
            eprintln!("error: {error}");
            return ExitCode::from(1);
        }
    };
    let output = match SliceOutput::choose(&program, None) {
        Ok((_, output)) => output,
        Err(message) => {
            eprintln!("error: {message}");
            return ExitCode::from(1);
        }
    };
    let settings = SliceSettings {
        width: args.size.0,
        height: args.size.1,
        z: args.z,
        scale: args.scale,
        time: args.time,
        offset: [0.0, 0.0],
    };
    let start = std::time::Instant::now();
    // A failed slice is reported once, at its line for a runtime error.
    let render = |settings: &SliceSettings| {
        render_slice(&program, output, settings, args.threads).map_err(|error| {
            match error {
                SliceError::Runtime(error) => eprint!("{}", compiled.render_runtime_error(&error)),
                error => eprintln!("error: {error}"),
            }
            ExitCode::from(1)
        })
    };
    let slice = match render(&settings) {
        Ok(slice) => slice,
        Err(code) => return code,
    };
    if args.tileable {
        let shifted_settings = SliceSettings {
            offset: [args.scale, args.scale],
            ..settings
        };
        let shifted = match render(&shifted_settings) {
            Ok(shifted) => shifted,
            Err(code) => return code,
        };
        if let Some(message) = seam(&slice.image, &shifted.image, &settings) {
            eprintln!("error: --tileable: {message}");
            return ExitCode::from(1);
        }
    }
    let elapsed = start.elapsed();
    if let Err(error) = write_image(&slice.image, &args.output) {
        eprintln!("error: {error}");
        return ExitCode::from(2);
    }
    eprint!(
        "{}",
        super::render::non_finite_warnings(None, slice.nan_samples, slice.infinite_samples)
    );
    let samples = settings.width as f64 * settings.height as f64;
    eprintln!(
        "{}: {}x{} slice z = {} over [0, {}]², time {}, output `{}`, {:.3} s, {:.2} M samples/s",
        args.output.display(),
        settings.width,
        settings.height,
        settings.z,
        settings.scale,
        settings.time,
        if shown_name.is_empty() {
            "value"
        } else {
            shown_name.as_str()
        },
        elapsed.as_secs_f64(),
        samples / elapsed.as_secs_f64().max(1e-9) / 1e6
    );
    ExitCode::SUCCESS
}

/// The largest difference a seamless tile may show against its copy
/// shifted by one period: the shifted points are computed in f32, so where
/// `x + scale` is not exact the texture is evaluated an ulp away.
const SEAM_TOLERANCE: f32 = 1e-4;

/// Why `tile` is not seamless (its copy shifted by one period in x and y
/// differs at some pixel), or None.
fn seam(
    tile: &texl::render::film::Image,
    shifted: &texl::render::film::Image,
    settings: &SliceSettings,
) -> Option<String> {
    for row in 0..settings.height {
        for column in 0..settings.width {
            let (a, b) = (tile.pixel(column, row), shifted.pixel(column, row));
            let difference = (a - b).abs().max_element();
            if difference > SEAM_TOLERANCE || difference.is_nan() {
                let x = (column as f64 + 0.5) / settings.width as f64 * settings.scale;
                let y = (1.0 - (row as f64 + 0.5) / settings.height as f64) * settings.scale;
                return Some(format!(
                    "the texture does not repeat every {scale} in x and y: at ({x}, {y}) it is \
                     {a}, at ({x} + {scale}, {y} + {scale}) {b}; make it periodic with that \
                     period (pnoise(p, period), pturbulence, pfbm) or change --scale",
                    scale = settings.scale,
                    a = fmt_colour(a),
                    b = fmt_colour(b),
                ));
            }
        }
    }
    None
}

fn fmt_colour(c: glam::Vec3) -> String {
    format!("({}, {}, {})", c.x, c.y, c.z)
}
