//! `texl eval FILE.texl --at x,y,z [--time t] [--dx x,y,z --dy x,y,z]
//! [--set name=value]...` and
//! `texl eval FILE.texl --points points.csv [--precision f32|f64]`: run a
//! texture through the batched VM and print its outputs (far points split
//! in f32: see `--precision`) (`--trace` with
//! `--at`: every instruction the VM runs, on stderr). A runtime error is
//! shown at its line, in the file it was written in.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use texl::check::FileSystemLoader;
use texl::files::{InputKind, read_text_bounded};
use texl::ir::Constant;
use texl::ir::quality::NoiseQuality;
use texl::ir::specialise::Specialisation;
use texl::lanes::Real;
use texl::render::texturing::texl::bind_parameters;
use texl::vm::points::{INPUT_COUNT, Points};
use texl::vm::{CompileError, GlobalSlices, Program, RuntimeError, compile_chosen_texture};

#[derive(clap::Args, Debug)]
pub struct EvalArgs {
    /// The texture script.
    pub file: PathBuf,
    /// One point `x,y,z`.
    #[arg(long, allow_hyphen_values = true)]
    pub at: Option<String>,
    /// A CSV file with a header containing x,y,z (optionally t, footprint, nx,ny,nz, u,v,
    /// and the screen differentials dPdx.x,dPdx.y,dPdx.z,dPdy.x,dPdy.y,dPdy.z).
    #[arg(long)]
    pub points: Option<PathBuf>,
    /// The time for `--at`.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub time: f64,
    /// The footprint for `--at` (0: no band-limiting; not negative).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub footprint: f64,
    /// The screen differential dPdx for `--at`: `x,y,z`, the change of P to
    /// the next sample along the screen's x (what `Dx` and `dPdx` see; 0 if
    /// not given). Finite.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub dx: Option<String>,
    /// The screen differential dPdy for `--at` (as `--dx`, along y).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub dy: Option<String>,
    /// Bind a parameter: `name=value` (a vector as `x,y,z`, a mode by the
    /// name of its choice). Repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub set: Vec<String>,
    /// The texture to evaluate when the file declares several.
    #[arg(long)]
    pub texture: Option<String>,
    /// Evaluation precision. `f64`: everything in f64. `f32`: f32 lanes on
    /// an exact lattice — when the points' rounded mean is 1024 or more
    /// from the origin on some axis, it becomes an exact f64 origin and the
    /// points f32 offsets from it, so noise takes its lattice cell from the
    /// origin and only its fraction from f32 (a texture that uses P other
    /// than affinely before noise is then evaluated in f64; a note says so).
    #[arg(long, default_value = "f64", value_parser = ["f32", "f64"])]
    pub precision: String,
    /// Print every VM instruction as it runs, with its lane-0 result, to
    /// stderr (with `--at`: the one point).
    #[arg(long, requires = "at")]
    pub trace: bool,
    #[command(flatten)]
    pub noise_quality: super::quality_args::NoiseQualityArgs,
}

/// Read and compile a script, returning the exit code on failure.
pub fn load(file: &Path, texture: Option<&str>) -> Result<texl::vm::Compiled, ExitCode> {
    load_with_quality(file, texture, &NoiseQuality::DEFAULT)
}

/// [`load`] under the noise quality knobs (`--noise-basis`,
/// `--no-band-limit`, `--max-octaves`).
pub fn load_with_quality(
    file: &Path,
    texture: Option<&str>,
    quality: &NoiseQuality,
) -> Result<texl::vm::Compiled, ExitCode> {
    let name = file.to_string_lossy().into_owned();
    let source = match read_text_bounded(file, InputKind::Script) {
        Ok(source) => source,
        Err(error) => {
            eprintln!("error: cannot read {error}");
            return Err(ExitCode::from(2));
        }
    };
    match compile_chosen_texture(&name, &source, &FileSystemLoader, texture, quality) {
        Ok(compiled) => Ok(compiled),
        Err(CompileError::Diagnostics(d)) => {
            eprint!("{}", d.render(false));
            Err(ExitCode::from(1))
        }
        Err(error) => {
            eprintln!("error: {name}: {error}");
            Err(ExitCode::from(1))
        }
    }
}

/// Parse `--set name=value` against the texture's parameters.
pub fn parse_sets(
    sets: &[String],
    texture: &texl::vm::CompiledTexture,
) -> Result<Vec<(String, Vec<Constant>)>, String> {
    let values = super::args::parse_parameters(sets)?;
    bind_parameters(
        texture.name(),
        texture.params(),
        values.iter().map(|(name, value)| (name.as_str(), value)),
    )
}

/// The CSV column names of the program's outputs.
pub fn output_columns(program: &Program) -> Vec<String> {
    let mut columns = Vec::new();
    for output in program.outputs() {
        let suffixes: &[&str] = match output.type_name.as_str() {
            "color" => &["r", "g", "b"],
            "vec3" => &["x", "y", "z"],
            "vec2" => &["x", "y"],
            _ => &[""],
        };
        for suffix in suffixes.iter().take(output.lanes.len()) {
            let column = match (output.name.is_empty(), suffix.is_empty()) {
                (true, true) => "value".to_string(),
                (true, false) => suffix.to_string(),
                (false, true) => output.name.clone(),
                (false, false) => format!("{}.{suffix}", output.name),
            };
            columns.push(column);
        }
    }
    columns
}

fn read_points(path: &Path) -> Result<Points, String> {
    let text = read_text_bounded(path, InputKind::Points)
        .map_err(|error| format!("cannot read {error}"))?;
    Points::parse_csv(&text)
}

/// From this distance on (per axis, of the points' rounded mean) an f32
/// evaluation takes its points split: f32 spacing there is 1.2e-4.
const SPLIT_FROM: f64 = 1024.0;

/// The split origin of `points` for an f32 evaluation: their mean, rounded
/// to an integer (exact in f64), when it is at least [`SPLIT_FROM`] away.
fn split_origin(points: &Points) -> Option<[f64; 3]> {
    let count = points.rows.len().max(1) as f64;
    let origin: [f64; 3] =
        std::array::from_fn(|axis| (points.columns[axis].iter().sum::<f64>() / count).round());
    origin
        .iter()
        .any(|o| o.abs() >= SPLIT_FROM && o.is_finite())
        .then_some(origin)
}

/// Evaluates `points` in f32; far points (see [`split_origin`]) as an
/// exact origin plus f32 offsets (noise takes its lattice cell from the
/// origin), or in f64 when the texture uses P otherwise.
fn evaluate_points_f32(
    program: &Program,
    points: &Points,
    trace: bool,
) -> Result<Vec<Vec<f64>>, RuntimeError> {
    let widen = |v: Vec<Vec<f32>>| -> Vec<Vec<f64>> {
        v.into_iter()
            .map(|c| c.into_iter().map(f64::from).collect())
            .collect()
    };
    match split_origin(points) {
        None => evaluate_points::<f32>(program, points, None, trace).map(widen),
        Some(_) if program.far_origin_is_promoted() => {
            if let texl::vm::FarOriginPath::PromotedToF64 { reason, .. } = program.far_origin_path()
            {
                eprintln!("note: far points evaluated in f64: {reason}");
            }
            evaluate_points::<f64>(program, points, None, trace)
        }
        Some(origin) => evaluate_points::<f32>(program, points, Some(origin), trace).map(widen),
    }
}

fn evaluate_points<R: Real>(
    program: &Program,
    points: &Points,
    split: Option<[f64; 3]>,
    trace: bool,
) -> Result<Vec<Vec<R>>, RuntimeError> {
    let origin = split.unwrap_or([0.0; 3]);
    let lanes: Vec<Vec<R>> = points
        .columns
        .iter()
        .enumerate()
        .map(|(column, c)| {
            let o = if column < 3 { origin[column] } else { 0.0 };
            c.iter().map(|&x| R::from_f64(x - o)).collect()
        })
        .collect();
    // `t` and `time` are both accepted for the time column.
    let time = if points.header.iter().any(|h| h == "t") {
        &lanes[3]
    } else {
        &lanes[10]
    };
    let count = points.rows.len();
    let globals = GlobalSlices {
        count,
        p: [&lanes[0], &lanes[1], &lanes[2]],
        n: [&lanes[5], &lanes[6], &lanes[7]],
        i: [&[], &[], &[]],
        uv: [&lanes[8], &lanes[9]],
        time,
        footprint: &lanes[4],
        dpdx: [&lanes[11], &lanes[12], &lanes[13]],
        dpdy: [&lanes[14], &lanes[15], &lanes[16]],
        duvdx: [&[], &[]],
        duvdy: [&[], &[]],
    };
    let mut out = vec![vec![R::ZERO; count]; program.output_lane_count()];
    let mut slices: Vec<&mut [R]> = out.iter_mut().map(|v| v.as_mut_slice()).collect();
    const LANES: usize = texl::vm::DEFAULT_LANES;
    match split {
        Some(origin) => {
            let mut scratch = program
                .new_split_scratch::<R, LANES>()
                .unwrap_or_else(|| program.new_scratch());
            scratch.trace = trace;
            program.evaluate_split(&mut scratch, origin, &globals, &mut slices)?;
        }
        None => {
            let mut scratch = program.new_scratch::<R, LANES>();
            scratch.trace = trace;
            program.evaluate(&mut scratch, &globals, &mut slices)?;
        }
    }
    Ok(out)
}

/// `x,y,z` as three numbers.
fn parse_vector3(text: &str) -> Option<[f64; 3]> {
    let parts: Vec<f64> = text
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .ok()?;
    parts.try_into().ok()
}

fn format_value(x: f64) -> String {
    // Rust's shortest representation that round-trips exactly.
    format!("{x}")
}

pub fn run(args: EvalArgs) -> ExitCode {
    let quality = args.noise_quality.noise_quality();
    let compiled = match load_with_quality(&args.file, args.texture.as_deref(), &quality) {
        Ok(compiled) => compiled,
        Err(code) => return code,
    };
    let bindings = match parse_sets(&args.set, &compiled.texture) {
        Ok(bindings) => bindings,
        Err(message) => {
            eprintln!("error: {message}");
            return ExitCode::from(1);
        }
    };
    let program = match compiled.texture.specialise(&Specialisation {
        bindings,
        used_outputs: None,
    }) {
        Ok(program) => program,
        Err(error) => {
            eprintln!("error: {error}");
            return ExitCode::from(1);
        }
    };
    if !(args.footprint.is_finite() && args.footprint >= 0.0) {
        eprintln!(
            "error: --footprint must be a finite number of at least 0, got {}",
            args.footprint
        );
        return ExitCode::from(2);
    }
    let differential = |flag: &str, value: &Option<String>| -> Result<[f64; 3], ExitCode> {
        let Some(text) = value else {
            return Ok([0.0; 3]);
        };
        if args.at.is_none() {
            eprintln!("error: --{flag} goes with --at; with --points give dPdx.x … dPdy.z columns");
            return Err(ExitCode::from(2));
        }
        match parse_vector3(text) {
            Some(v) if v.iter().all(|x| x.is_finite()) => Ok(v),
            _ => {
                eprintln!("error: --{flag} expects finite x,y,z, got `{text}`");
                Err(ExitCode::from(2))
            }
        }
    };
    let (dpdx, dpdy) = match (differential("dx", &args.dx), differential("dy", &args.dy)) {
        (Ok(dpdx), Ok(dpdy)) => (dpdx, dpdy),
        (Err(code), _) | (_, Err(code)) => return code,
    };
    let points = match (&args.at, &args.points) {
        (Some(at), None) => {
            let parts: Vec<&str> = at.split(',').map(str::trim).collect();
            let Ok(xyz) = parts
                .iter()
                .map(|p| p.parse::<f64>())
                .collect::<Result<Vec<_>, _>>()
            else {
                eprintln!("error: --at expects x,y,z, got `{at}`");
                return ExitCode::from(2);
            };
            if xyz.len() != 3 {
                eprintln!("error: --at expects x,y,z, got `{at}`");
                return ExitCode::from(2);
            }
            let mut columns: [Vec<f64>; INPUT_COUNT] = Default::default();
            columns[0].push(xyz[0]);
            columns[1].push(xyz[1]);
            columns[2].push(xyz[2]);
            columns[3].push(args.time);
            columns[4].push(args.footprint);
            for c in columns.iter_mut().skip(5) {
                c.push(0.0);
            }
            for axis in 0..3 {
                columns[11 + axis][0] = dpdx[axis];
                columns[14 + axis][0] = dpdy[axis];
            }
            Points {
                header: vec!["x".into(), "y".into(), "z".into(), "t".into()],
                rows: vec![vec![]],
                columns,
            }
        }
        (None, Some(path)) => match read_points(path) {
            Ok(points) => points,
            Err(message) => {
                eprintln!("error: {message}");
                return ExitCode::from(2);
            }
        },
        _ => {
            eprintln!("error: give exactly one of --at x,y,z or --points FILE.csv");
            return ExitCode::from(2);
        }
    };
    let values: Result<Vec<Vec<f64>>, RuntimeError> = if args.precision == "f32" {
        evaluate_points_f32(&program, &points, args.trace)
    } else {
        evaluate_points::<f64>(&program, &points, None, args.trace)
    };
    let values = match values {
        Ok(values) => values,
        Err(error) => {
            eprint!("{}", compiled.render_runtime_error(&error));
            return ExitCode::from(1);
        }
    };
    let columns = output_columns(&program);
    if args.at.is_some() {
        for (name, column) in columns.iter().zip(&values) {
            println!("{name} = {}", format_value(column[0]));
        }
    } else {
        let mut header = points.header.clone();
        header.extend(columns);
        println!("{}", header.join(","));
        for (row, cells) in points.rows.iter().enumerate() {
            let mut line = cells.clone();
            line.extend(values.iter().map(|c| format_value(c[row])));
            println!("{}", line.join(","));
        }
    }
    ExitCode::SUCCESS
}
