//! texl: a procedural texture language, its compiler and batched VM, and a
//! renderer that calls the VM at every shading sample.
//!
//! The pipeline, one module per stage (see ARCHITECTURE.md):
//! `syntax` (text → AST) → `check` (AST → typed AST) → `ir` (lowering and
//! optimisation) → `vm` (bytecode and batched interpreter), with `eval` the
//! tree-walking oracle, `builtins` the one builtin table, `noise` and
//! `texture` the numeric libraries, and `render` the ray tracer and rasterizer.

pub mod builtins;
pub mod check;
pub mod eval;
pub mod files;
pub mod ir;
pub mod lanes;
pub mod noise;
pub mod render;
pub mod syntax;
pub mod texture;
pub mod types;
pub mod vm;
