//! The 2D slice of a solid texture (Watt §8.7, Figure 8.20a): the texture
//! evaluated on the plane z = Z over [0, scale]², with no lighting, one
//! VM evaluation per pixel centre. Behind `texl slice`.
//!
//! Pixel (column, row) samples the texture at
//! `P = ((column + ½) / width · scale, (1 − (row + ½) / height) · scale, Z)`,
//! so y grows upwards in the picture as it does in the scene (a flame
//! stands upright). The footprint of every sample is one pixel's width in
//! texture space, `scale / width`, so band-limited turbulence drops the
//! octaves the pixel grid cannot show (Watt §8.7.2).
//!
//! As in a render, a NaN or infinite pixel is counted and replaced by black,
//! so the caller can report it and no file gets a raw NaN.

use crate::render::film::{Image, ImageSettingsError, validate_image_settings};
use crate::vm::{DEFAULT_LANES, Program, RuntimeError};
use glam::Vec3;

/// Where and when to cut the slice, and how finely.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SliceSettings {
    pub width: u32,
    pub height: u32,
    /// The plane z = `z`.
    pub z: f64,
    /// The slice covers [0, scale]² in x and y.
    pub scale: f64,
    pub time: f64,
    /// Added to every sample's x and y (0 by default): `texl slice
    /// --tileable` renders the tile shifted by one period to check it.
    pub offset: [f64; 2],
}

impl Default for SliceSettings {
    fn default() -> Self {
        SliceSettings {
            width: 512,
            height: 512,
            z: 0.0,
            scale: 1.0,
            time: 0.0,
            offset: [0.0, 0.0],
        }
    }
}

/// How one program output becomes a pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SliceOutput {
    /// Three output lanes starting at this lane index: linear RGB.
    Colour { first_lane: usize },
    /// One output lane shown as grey (value → (v, v, v)).
    Grey { lane: usize },
}

impl SliceOutput {
    /// The output a slice shows, with its name: the one named `wanted`, or
    /// else the first colour output, or else the first float output. `Err`
    /// lists the outputs when none fits.
    pub fn choose(
        program: &Program,
        wanted: Option<&str>,
    ) -> Result<(String, SliceOutput), String> {
        let mut first_lane = 0;
        let mut colour = None;
        let mut grey = None;
        let mut named = None;
        for output in program.outputs() {
            let candidate = match (output.type_name.as_str(), output.lanes.len()) {
                ("color" | "vec3", 3) => Some(SliceOutput::Colour { first_lane }),
                ("float" | "int", 1) => Some(SliceOutput::Grey { lane: first_lane }),
                _ => None,
            };
            if let Some(candidate) = candidate {
                let candidate = (output.name.clone(), candidate);
                if wanted == Some(output.name.as_str()) {
                    named = Some(candidate.clone());
                }
                match candidate.1 {
                    SliceOutput::Colour { .. } if colour.is_none() => colour = Some(candidate),
                    SliceOutput::Grey { .. } if grey.is_none() => grey = Some(candidate),
                    _ => {}
                }
            }
            first_lane += output.lanes.len();
        }
        let describe = || {
            program
                .outputs()
                .iter()
                .map(|o| {
                    if o.name.is_empty() {
                        format!("(unnamed) {}", o.type_name)
                    } else {
                        format!("{}: {}", o.name, o.type_name)
                    }
                })
                .collect::<Vec<_>>()
                .join(", ")
        };
        match wanted {
            Some(name) => named.ok_or_else(|| {
                format!(
                    "no colour or float output `{name}`; the texture's outputs are: {}",
                    describe()
                )
            }),
            None => colour.or(grey).ok_or_else(|| {
                format!(
                    "the texture has no colour or float output to show; its outputs are: {}",
                    describe()
                )
            }),
        }
    }
}

/// Why a slice could not be made.
#[derive(Debug)]
pub enum SliceError {
    /// The size is empty or over the film's limits.
    Size(ImageSettingsError),
    ThreadPool(String),
    Runtime(RuntimeError),
}

impl std::fmt::Display for SliceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SliceError::Size(error) => write!(f, "slice: {error}"),
            SliceError::ThreadPool(message) => write!(f, "cannot start worker threads: {message}"),
            SliceError::Runtime(error) => write!(f, "{error}"),
        }
    }
}

impl std::error::Error for SliceError {}

/// A rendered slice and the NaN and infinite pixels it replaced by black.
#[derive(Clone, Debug, PartialEq)]
pub struct SliceImage {
    pub image: Image,
    pub nan_samples: u64,
    pub infinite_samples: u64,
}

/// Evaluates `program` over the slice, one rayon task per row, each row
/// evaluated in batches of the VM's lanes (f32). Every pixel depends only
/// on its own coordinates, so the bytes are the same for any thread count.
pub fn render_slice(
    program: &Program,
    output: SliceOutput,
    settings: &SliceSettings,
    threads: Option<usize>,
) -> Result<SliceImage, SliceError> {
    let (width, height) = (settings.width, settings.height);
    validate_image_settings(width, height, 1).map_err(SliceError::Size)?;
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(threads) = threads {
        builder = builder.num_threads(threads.max(1));
    }
    let pool = builder
        .build()
        .map_err(|error| SliceError::ThreadPool(error.to_string()))?;
    let rows: Vec<Result<Vec<Vec3>, RuntimeError>> = pool.install(|| {
        use rayon::prelude::*;
        (0..height)
            .into_par_iter()
            .map_init(
                || program.new_scratch::<f32, DEFAULT_LANES>(),
                |scratch, row| slice_row(program, output, settings, row, scratch),
            )
            .collect()
    });
    let mut pixels = Vec::with_capacity(width as usize * height as usize);
    for row in rows {
        pixels.extend(row.map_err(SliceError::Runtime)?);
    }
    let (mut nan_samples, mut infinite_samples) = (0, 0);
    for pixel in &mut pixels {
        if pixel.is_nan() {
            nan_samples += 1;
            *pixel = Vec3::ZERO;
        } else if !pixel.is_finite() {
            infinite_samples += 1;
            *pixel = Vec3::ZERO;
        }
    }
    Ok(SliceImage {
        image: Image {
            width,
            height,
            pixels,
        },
        nan_samples,
        infinite_samples,
    })
}

/// One row of the slice: the globals of its pixel centres, one VM call.
fn slice_row(
    program: &Program,
    output: SliceOutput,
    settings: &SliceSettings,
    row: u32,
    scratch: &mut crate::vm::Scratch<f32, DEFAULT_LANES>,
) -> Result<Vec<Vec3>, RuntimeError> {
    let width = settings.width as usize;
    let scale = settings.scale;
    // Pixel centres; y points up the picture (row 0 is the top, y = scale).
    let [offset_x, offset_y] = settings.offset.map(|o| o as f32);
    let y = ((1.0 - (row as f64 + 0.5) / settings.height as f64) * scale) as f32 + offset_y;
    let xs: Vec<f32> = (0..width)
        .map(|column| ((column as f64 + 0.5) / width as f64 * scale) as f32 + offset_x)
        .collect();
    let ys = vec![y; width];
    let zs = vec![settings.z as f32; width];
    let us: Vec<f32> = xs.iter().map(|&x| (x as f64 / scale) as f32).collect();
    let vs = vec![(y as f64 / scale) as f32; width];
    // The plane faces +z and is seen from +z: N = +z, I = −z.
    let normal_z = vec![1.0f32; width];
    let incident_z = vec![-1.0f32; width];
    let time = vec![settings.time as f32; width];
    // One pixel's width in texture space (band-limiting, Watt §8.7.2).
    let footprint = vec![(scale / width as f64) as f32; width];
    let globals = crate::vm::GlobalSlices {
        count: width,
        p: [&xs, &ys, &zs],
        n: [&[], &[], &normal_z],
        i: [&[], &[], &incident_z],
        uv: [&us, &vs],
        time: &time,
        footprint: &footprint,
        // A slice has no camera: Dx, Dy, dPdx and dPdy are 0 here.
        ..crate::vm::GlobalSlices::empty(width)
    };
    let mut lanes = vec![vec![0.0f32; width]; program.output_lane_count()];
    {
        let mut slices: Vec<&mut [f32]> = lanes.iter_mut().map(Vec::as_mut_slice).collect();
        program.evaluate(scratch, &globals, &mut slices)?;
    }
    Ok((0..width)
        .map(|column| match output {
            SliceOutput::Colour { first_lane } => Vec3::new(
                lanes[first_lane][column],
                lanes[first_lane + 1][column],
                lanes[first_lane + 2][column],
            ),
            SliceOutput::Grey { lane } => Vec3::splat(lanes[lane][column]),
        })
        .collect())
}
