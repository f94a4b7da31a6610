//! Subcommands of the `texl` binary. Each lives in its own file and returns
//! an exit code: 0 success, 1 a problem in the user's input (diagnostics
//! printed), 2 a usage or I/O error.

mod check;

use clap::{Parser, Subcommand};
use std::process::ExitCode;
use texl::render::ParameterValue;

mod noise;
mod render;

mod disasm;
mod eval;

mod animate;
mod quality_args;
mod slice;

/// texl: a procedural texture language and rendering engine.
#[derive(Parser, Debug)]
#[command(name = "texl", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Check a texture script: diagnostics only, exit 1 on error.
    Check(check::CheckArgs),
    /// Evaluate a noise function at one point and print the value.
    Noise(noise::NoiseArgs),
    /// Render a scene file, or a .texl texture on the built-in scene.
    Render(render::RenderArgs),
    /// Evaluate a texture at points through the VM; print or write CSV.
    Eval(eval::EvalArgs),
    /// Print a texture's bytecode with instruction counts.
    Disasm(disasm::DisasmArgs),
    /// Show a texture on the plane z = Z, unlit (a 2D slice of a solid texture).
    Slice(slice::SliceArgs),
    /// Render frames at successive times: an animated GIF or a PNG sequence.
    Animate(animate::AnimateArgs),
}

pub fn run(cli: Cli) -> ExitCode {
    match cli.command {
        Command::Check(args) => check::run(args),
        Command::Noise(args) => noise::run(args),
        Command::Render(args) => render::run(args),
        Command::Eval(args) => eval::run(args),
        Command::Disasm(args) => disasm::run(args),
        Command::Slice(args) => slice::run(args),
        Command::Animate(args) => animate::run(args),
    }
}

// Argument parsers shared by the subcommands.

/// `WIDTHxHEIGHT`, e.g. `512x384`.
pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (width, height) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{text}` is not WIDTHxHEIGHT"))?;
    let parse = |side: &str| {
        side.trim()
            .parse::<u32>()
            .map_err(|error| format!("`{side}` in `{text}`: {error}"))
    };
    Ok((parse(width)?, parse(height)?))
}

/// `--set name=value`: a number, `true`/`false`, `x,y,z`, or text (the
/// texture compiler checks the value against the parameter's type).
pub fn parse_parameter(text: &str) -> Result<(String, ParameterValue), String> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| format!("--set `{text}`: expected name=value"))?;
    let value = value.trim();
    let parsed = if let Ok(float) = value.parse::<f32>() {
        ParameterValue::Float(float)
    } else if let Ok(flag) = value.parse::<bool>() {
        ParameterValue::Bool(flag)
    } else if let Ok(vector) = value
        .split(',')
        .map(|part| part.trim().parse::<f32>())
        .collect::<Result<Vec<f32>, _>>()
    {
        ParameterValue::Vector(vector)
    } else {
        ParameterValue::Text(value.to_string())
    };
    Ok((name.trim().to_string(), parsed))
}
