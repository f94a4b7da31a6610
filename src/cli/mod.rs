//! Subcommands of the `texl` binary. Each lives in its own file and returns
//! an exit code: 0 success, 1 a problem in the user's input (diagnostics
//! printed), 2 a usage or I/O error.

mod check;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod noise;
mod render;

mod disasm;
mod eval;

mod adaptive_args;
mod animate;
mod args;
mod farm;
mod merge;
mod params;
pub mod pipes;
mod preview;
mod probe;
mod quality_args;
mod shard;
mod slice;
mod tradeoff;
mod watch;
mod watcher;

/// texl: a procedural texture language and rendering engine.
#[derive(Parser, Debug)]
#[command(name = "texl", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Check a texture script: errors (exit 1) and warnings (exit 0) on stderr.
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
    /// Render a scene along each quality knob; report time and error vs a reference.
    Tradeoff(tradeoff::TradeoffArgs),
    /// Serve a live page that re-renders a script on every save, with controls for its parameters.
    Preview(preview::PreviewArgs),
    /// `texl render` again on every save of the script, its imports or the scene.
    Watch(watch::WatchArgs),
    /// Join the shard files of `texl render --shard K/N` into the image one machine renders.
    Merge(merge::MergeArgs),
    /// List every texture's parameters (type, default, range), outputs and globals; --json for tools.
    Params(params::ParamsArgs),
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
        Command::Tradeoff(args) => tradeoff::run(args),
        Command::Preview(args) => preview::run(args),
        Command::Watch(args) => watch::run(args),
        Command::Params(args) => params::run(args),
        Command::Merge(args) => merge::run(args),
    }
}
