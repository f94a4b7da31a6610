//! The bytecode and the batched virtual machine.
//!
//! [`bytecode`] is the one instruction enum, [`emit`] turns optimised IR
//! into [`emit::Code`] (with a span table beside the instructions),
//! [`exec`] runs it over batches of lanes under static lane masks,
//! [`disasm`] prints it, [`program`] is the library API the renderer
//! and the CLI call, and [`points`] reads sample points from CSV text.

pub mod bytecode;
pub mod disasm;
pub mod emit;
pub mod exec;
pub mod points;
pub mod program;

pub use exec::{DEFAULT_LANES, RuntimeError, Scratch};
pub use program::{
    CompileError, Compiled, CompiledTexture, FarOriginPath, GlobalSlices, GradientProgramError,
    Program, compile_chosen_texture, compile_source, compile_source_with_quality,
};
