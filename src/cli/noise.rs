//! `texl noise`: evaluate one noise or fractal function at one point and
//! print the value with round-trip precision (the shortest decimal that
//! parses back to the same float).

use clap::{Args, ValueEnum};
use std::process::ExitCode;
use texl::builtins::MAX_EXPLICIT_OCTAVES;
use texl::noise::{self, FractalParams, NoiseBasis, NoiseLattice, Real};

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum NoiseKind {
    /// Perlin's 2002 improved (gradient) noise.
    Gradient,
    /// Value noise, trilinear.
    ValueLinear,
    /// Value noise, tricubic Catmull-Rom.
    ValueCubic,
    /// Σ |noise(2^i p)| / 2^i over the octaves.
    Turbulence,
    /// Σ noise(2^i p) / 2^i over the octaves.
    Fbm,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Precision {
    F32,
    F64,
}

/// Evaluate a noise function at one point.
#[derive(Args, Debug)]
pub struct NoiseArgs {
    /// The point, as x,y,z.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub at: String,
    /// Time: evaluates the 4D form noise(x, y, z, t).
    #[arg(long, allow_hyphen_values = true)]
    pub time: Option<f64>,
    /// Which function.
    #[arg(long, value_enum, default_value = "gradient")]
    pub kind: NoiseKind,
    /// Octaves of turbulence / fbm, 0 to 32 (others are clamped, with a
    /// note, as the language clamps an explicit octave count).
    #[arg(long, default_value_t = 8, allow_negative_numbers = true)]
    pub octaves: i64,
    /// Sample footprint for band-limited turbulence / fbm (0 = all octaves).
    #[arg(long, allow_negative_numbers = true)]
    pub footprint: Option<f64>,
    /// Arithmetic precision.
    #[arg(long, value_enum, default_value = "f64")]
    pub precision: Precision,
    /// The integer lattice (perlin: the reference, period 256; long:
    /// period 2^32).
    #[arg(long, value_enum, value_name = "LATTICE")]
    pub noise_lattice: Option<super::quality_args::NoiseLatticeArg>,
}

fn parse_point(text: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!("--at wants x,y,z (three numbers), got {text:?}"));
    }
    let mut point = [0.0; 3];
    for (slot, part) in point.iter_mut().zip(&parts) {
        *slot = part
            .parse::<f64>()
            .map_err(|_| format!("--at: {part:?} is not a number"))?;
    }
    Ok(point)
}

fn evaluate<R: Real>(args: &NoiseArgs, octaves: u32, point: [f64; 3]) -> R {
    let p = point.map(R::from_f64);
    let time = args.time.map(R::from_f64);
    let footprint = args.footprint.map(R::from_f64);
    let lattice = args
        .noise_lattice
        .map_or(NoiseLattice::Perlin, |arg| arg.lattice());
    let params = FractalParams {
        max_octaves: octaves,
        lattice,
        ..FractalParams::default()
    };
    // On Perlin's lattice these are exactly improved_noise3/4 and value_noise*.
    let noise3 = |basis| noise::basis_noise3_on(lattice, basis, p[0], p[1], p[2]);
    let noise4 = |basis, t| noise::basis_noise4_on(lattice, basis, p[0], p[1], p[2], t);
    match (args.kind, time) {
        (NoiseKind::Gradient, None) => noise3(NoiseBasis::GradientQuintic),
        (NoiseKind::Gradient, Some(t)) => noise4(NoiseBasis::GradientQuintic, t),
        (NoiseKind::ValueLinear, None) => noise3(NoiseBasis::ValueLinear),
        (NoiseKind::ValueLinear, Some(t)) => noise4(NoiseBasis::ValueLinear, t),
        (NoiseKind::ValueCubic, None) => noise3(NoiseBasis::ValueCubic),
        (NoiseKind::ValueCubic, Some(_)) => unreachable!("rejected in run"),
        (NoiseKind::Turbulence, None) => match footprint {
            None => noise::turbulence3(p, &params),
            Some(w) => noise::turbulence3_bandlimited(p, w, &params),
        },
        (NoiseKind::Turbulence, Some(t)) => match footprint {
            None => noise::turbulence4(p, t, &params),
            Some(w) => noise::turbulence4_bandlimited(p, t, w, &params),
        },
        (NoiseKind::Fbm, None) => match footprint {
            None => noise::fbm3(p, &params),
            Some(w) => noise::fbm3_bandlimited(p, w, &params),
        },
        (NoiseKind::Fbm, Some(t)) => match footprint {
            None => noise::fbm4(p, t, &params),
            Some(w) => noise::fbm4_bandlimited(p, t, w, &params),
        },
    }
}

pub fn run(args: NoiseArgs) -> ExitCode {
    let point = match parse_point(&args.at) {
        Ok(point) => point,
        Err(message) => {
            eprintln!("error: {message}");
            return ExitCode::from(2);
        }
    };
    if args.kind == NoiseKind::ValueCubic && args.time.is_some() {
        eprintln!("error: --kind value-cubic has no 4D form; drop --time or use value-linear");
        return ExitCode::from(2);
    }
    if let Some(footprint) = args.footprint
        && !(footprint.is_finite() && footprint >= 0.0)
    {
        eprintln!("error: --footprint must be a finite number of at least 0, got {footprint}");
        return ExitCode::from(2);
    }
    if args.footprint.is_some() && !matches!(args.kind, NoiseKind::Turbulence | NoiseKind::Fbm) {
        eprintln!("error: --footprint applies only to --kind turbulence or fbm");
        return ExitCode::from(2);
    }
    let octaves = args.octaves.clamp(0, i64::from(MAX_EXPLICIT_OCTAVES));
    if octaves != args.octaves {
        eprintln!(
            "note: --octaves {} clamped to {octaves}: the language's range is 0 to {MAX_EXPLICIT_OCTAVES}",
            args.octaves
        );
    }
    let octaves = octaves as u32;
    // Rust's `Display` for floats prints the shortest round-trip decimal.
    match args.precision {
        Precision::F64 => println!("{}", evaluate::<f64>(&args, octaves, point)),
        Precision::F32 => println!("{}", evaluate::<f32>(&args, octaves, point)),
    }
    ExitCode::SUCCESS
}
