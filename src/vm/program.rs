//! The library API: a compiled texture, specialised into a [`Program`], run
//! over batches of shading samples.
//!
//! ```
//! use texl::ir::{Builder, Function, GlobalLane, OutputInfo, BinaryOp};
//! use texl::lanes::Intrinsic;
//! use texl::ir::specialise::Specialisation;
//! use texl::vm::{CompiledTexture, GlobalSlices, DEFAULT_LANES};
//!
//! // A texture `noise(P * 2)`, built as IR (the front end normally does this).
//! let mut function = Function::new("doubled_noise");
//! let mut b = Builder::new(&mut function);
//! let two = b.const_f(2.0);
//! let lanes: Vec<_> = [GlobalLane::Px, GlobalLane::Py, GlobalLane::Pz]
//!     .into_iter()
//!     .map(|g| { let p = b.global(g); b.binary(BinaryOp::MulF, p, two) })
//!     .collect();
//! let value = b.call(Intrinsic::Noise3, lanes);
//! b.finish();
//! function.outputs.push(OutputInfo { name: String::new(), type_name: "float".into(), lanes: vec![value] });
//!
//! // Compile once, specialise per material; share the Program across threads.
//! let texture = CompiledTexture::from_ir(function);
//! let program = texture.specialise(&Specialisation::default()).unwrap();
//!
//! // Each thread owns its scratch registers; evaluation allocates nothing.
//! let mut scratch = program.new_scratch::<f32, DEFAULT_LANES>();
//! let xs = [0.1f32, 0.7, 1.3];
//! let ys = [0.2f32, 0.2, 0.2];
//! let zs = [0.5f32, 0.5, 0.5];
//! let globals = GlobalSlices { p: [&xs, &ys, &zs], ..GlobalSlices::empty(3) };
//! let mut value_out = [0.0f32; 3];
//! program.evaluate(&mut scratch, &globals, &mut [&mut value_out]).unwrap();
//! assert_eq!(value_out[1], texl::lanes::eval_intrinsic(Intrinsic::Noise3, &[1.4f32, 0.4, 1.0]));
//! ```

// Lane loops index several same-length arrays by the lane number; that
// form is the one the compiler vectorises and the clearest to read.
#![allow(clippy::needless_range_loop)]

use super::emit::{Code, OutputLayout, Reg, emit};
use super::exec::{RuntimeError, Scratch, run};
use crate::ir::quality::{NoiseQuality, apply_noise_quality};
use crate::ir::specialise::{Specialisation, SpecialiseError, specialise};
use crate::ir::{Constant, Function, GlobalLane, OutputInfo, ParamInfo, SourceSpan, footprint};
use crate::lanes::{Intrinsic, Real};
use crate::noise::ExactCoordinate;

/// A texture lowered and optimised, before any material fixes its
/// parameters. Cheap to clone; specialise it into [`Program`]s.
#[derive(Clone, Debug)]
pub struct CompiledTexture {
    function: Function,
    defs_after_lowering: usize,
}

/// Instruction counts before and after the passes, for `texl disasm`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Counts {
    /// IR definitions straight out of lowering.
    pub ir_lowered: usize,
    /// IR definitions after optimisation, parameters still unbound.
    pub ir_optimised: usize,
    /// IR definitions after specialisation.
    pub ir_specialised: usize,
    /// Bytecode instructions of the program.
    pub instructions: usize,
}

impl CompiledTexture {
    /// Take a lowered texture: compute its footprint lanes and optimise it.
    pub fn from_ir(function: Function) -> Self {
        Self::from_ir_with_quality(function, &NoiseQuality::DEFAULT)
    }

    /// [`Self::from_ir`] under the noise quality knobs: the quality pass
    /// (`ir::quality`) rewrites the noise calls first, so folding, the
    /// footprint slice and dead-code elimination all see the chosen basis
    /// and octave counts.
    pub fn from_ir_with_quality(mut function: Function, quality: &NoiseQuality) -> Self {
        let defs_after_lowering = function.count_defs();
        apply_noise_quality(&mut function, quality);
        footprint::propagate(&mut function);
        crate::ir::autodiff::screen_derivatives(&mut function);
        crate::ir::optimise::optimise(&mut function);
        CompiledTexture {
            function,
            defs_after_lowering,
        }
    }

    pub fn name(&self) -> &str {
        &self.function.name
    }

    pub fn params(&self) -> &[ParamInfo] {
        &self.function.params
    }

    pub fn outputs(&self) -> &[OutputInfo] {
        &self.function.outputs
    }

    /// The optimised, unspecialised IR.
    pub fn ir(&self) -> &Function {
        &self.function
    }

    /// Bind every parameter (the given values, the defaults for the rest)
    /// and keep only the used outputs; fold, prune and emit.
    pub fn specialise(&self, spec: &Specialisation) -> Result<Program, SpecialiseError> {
        let mut function = self.function.clone();
        let mut full = spec.clone();
        for param in &function.params {
            if !full.bindings.iter().any(|(name, _)| name == &param.name) {
                full.bindings
                    .push((param.name.clone(), param.default.clone()));
            }
        }
        specialise(&mut function, &full)?;
        Ok(Program::new(
            &function,
            &[],
            Counts {
                ir_lowered: self.defs_after_lowering,
                ir_optimised: self.function.count_defs(),
                ir_specialised: function.count_defs(),
                instructions: 0,
            },
        ))
    }

    /// [`CompiledTexture::specialise`], then forward-mode automatic
    /// differentiation of the float output `height_output` with respect to
    /// `P` ([`crate::ir::autodiff`]): the program's outputs are the usual
    /// ones (the spec's used outputs, `height_output` always among them),
    /// then three float outputs ∂B/∂P.x, ∂B/∂P.y, ∂B/∂P.z (named by
    /// [`crate::ir::autodiff::partial_output_names`]), in the same space as
    /// the `P` global (object space in the renderer).
    pub fn specialise_with_gradient(
        &self,
        spec: &Specialisation,
        height_output: &str,
    ) -> Result<Program, GradientProgramError> {
        let mut function = self.function.clone();
        let mut full = spec.clone();
        for param in &function.params {
            if !full.bindings.iter().any(|(name, _)| name == &param.name) {
                full.bindings
                    .push((param.name.clone(), param.default.clone()));
            }
        }
        if let Some(used) = &mut full.used_outputs
            && !used.iter().any(|name| name == height_output)
        {
            used.push(height_output.to_string());
        }
        specialise(&mut function, &full).map_err(GradientProgramError::Specialise)?;
        crate::ir::autodiff::differentiate(&mut function, height_output)
            .map_err(GradientProgramError::Autodiff)?;
        crate::ir::optimise::optimise(&mut function);
        Ok(Program::new(
            &function,
            &[],
            Counts {
                ir_lowered: self.defs_after_lowering,
                ir_optimised: self.function.count_defs(),
                ir_specialised: function.count_defs(),
                instructions: 0,
            },
        ))
    }

    /// A program that keeps parameters as run-time registers holding their
    /// defaults (no specialisation): the baseline specialisation is measured
    /// against.
    pub fn unspecialised(&self) -> Program {
        let defaults: Vec<Vec<Constant>> = self
            .function
            .params
            .iter()
            .map(|p| p.default.clone())
            .collect();
        let n = self.function.count_defs();
        Program::new(
            &self.function,
            &defaults,
            Counts {
                ir_lowered: self.defs_after_lowering,
                ir_optimised: n,
                ir_specialised: n,
                instructions: 0,
            },
        )
    }
}

/// Why [`CompiledTexture::specialise_with_gradient`] failed.
#[derive(Clone, Debug, PartialEq)]
pub enum GradientProgramError {
    Specialise(SpecialiseError),
    Autodiff(crate::ir::autodiff::AutodiffError),
}

impl std::fmt::Display for GradientProgramError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GradientProgramError::Specialise(e) => write!(f, "{e}"),
            GradientProgramError::Autodiff(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for GradientProgramError {}

/// Emitted bytecode for one material: `Send + Sync`, shared by all threads.
#[derive(Clone, Debug)]
pub struct Program {
    code: Code,
    /// What a batch with a non-zero origin runs (`ir::split`).
    far: FarOriginCode,
    counts: Counts,
    uses_time: bool,
    uses_4d_noise: bool,
}

/// The shading globals of a batch of samples, one slice per scalar lane
/// (structure of arrays). An empty slice reads as zeros.
#[derive(Clone, Copy, Debug)]
pub struct GlobalSlices<'a, R> {
    pub count: usize,
    pub p: [&'a [R]; 3],
    pub n: [&'a [R]; 3],
    pub i: [&'a [R]; 3],
    pub uv: [&'a [R]; 2],
    pub time: &'a [R],
    pub footprint: &'a [R],
    /// The screen differentials of P and uv, read only by programs that
    /// use `Dx`, `Dy`, `dPdx` or `dPdy` (empty otherwise: zeros).
    pub dpdx: [&'a [R]; 3],
    pub dpdy: [&'a [R]; 3],
    pub duvdx: [&'a [R]; 2],
    pub duvdy: [&'a [R]; 2],
}

impl<'a, R> GlobalSlices<'a, R> {
    /// `count` samples with every global zero; fill in the fields you have.
    pub fn empty(count: usize) -> Self {
        GlobalSlices {
            count,
            p: [&[], &[], &[]],
            n: [&[], &[], &[]],
            i: [&[], &[], &[]],
            uv: [&[], &[]],
            time: &[],
            footprint: &[],
            dpdx: [&[], &[], &[]],
            dpdy: [&[], &[], &[]],
            duvdx: [&[], &[]],
            duvdy: [&[], &[]],
        }
    }

    fn lane(&self, lane: GlobalLane) -> &'a [R] {
        match lane {
            GlobalLane::Px => self.p[0],
            GlobalLane::Py => self.p[1],
            GlobalLane::Pz => self.p[2],
            GlobalLane::Nx => self.n[0],
            GlobalLane::Ny => self.n[1],
            GlobalLane::Nz => self.n[2],
            GlobalLane::Ix => self.i[0],
            GlobalLane::Iy => self.i[1],
            GlobalLane::Iz => self.i[2],
            GlobalLane::U => self.uv[0],
            GlobalLane::V => self.uv[1],
            GlobalLane::Time => self.time,
            GlobalLane::Footprint => self.footprint,
            GlobalLane::DPdxX => self.dpdx[0],
            GlobalLane::DPdxY => self.dpdx[1],
            GlobalLane::DPdxZ => self.dpdx[2],
            GlobalLane::DPdyX => self.dpdy[0],
            GlobalLane::DPdyY => self.dpdy[1],
            GlobalLane::DPdyZ => self.dpdy[2],
            GlobalLane::DuDx => self.duvdx[0],
            GlobalLane::DvDx => self.duvdx[1],
            GlobalLane::DuDy => self.duvdy[0],
            GlobalLane::DvDy => self.duvdy[1],
        }
    }
}

/// How a program evaluates a batch whose points are `origin + offset`
/// with a non-zero origin (see `ir::split`).
#[derive(Clone, Debug)]
enum FarOriginCode {
    /// P reaches no noise and no output: the plain code is exact.
    Unaffected,
    /// The plain code with these noise calls taking split points.
    Split { code: Box<Code>, calls: usize },
    /// P is used otherwise: the caller evaluates in f64 with P = O + o.
    Promote { reason: String, span: SourceSpan },
}

/// What a far origin does to a program, for reports (`--stats`).
#[derive(Clone, Debug, PartialEq)]
pub enum FarOriginPath {
    /// The program does not depend on P through noise or outputs.
    Unaffected,
    /// `calls` noise calls take the split point (exact lattice cell, f32
    /// fraction); everything else runs on the f32 offsets unchanged.
    Split { calls: usize },
    /// P is used in a way that needs the full point (`reason`, first at
    /// `span`): the texture is evaluated in f64 with P = origin + offset.
    PromotedToF64 { reason: String, span: SourceSpan },
}

impl Program {
    fn new(function: &Function, param_values: &[Vec<Constant>], mut counts: Counts) -> Self {
        let code = emit(function, param_values);
        let far = match crate::ir::split::split_plan(function) {
            crate::ir::split::SplitPlan::Split(calls) if calls.is_empty() => {
                FarOriginCode::Unaffected
            }
            crate::ir::split::SplitPlan::Split(calls) => FarOriginCode::Split {
                code: Box::new(super::emit::emit_with_split_calls(
                    function,
                    param_values,
                    &calls,
                )),
                calls: calls.len(),
            },
            crate::ir::split::SplitPlan::Promote { reason, span } => {
                FarOriginCode::Promote { reason, span }
            }
        };
        counts.instructions = code.instructions.len();
        let uses_time = code.globals[GlobalLane::Time.index()].is_some();
        Program {
            uses_4d_noise: function.count_calls(Intrinsic::is_4d) > 0,
            code,
            far,
            counts,
            uses_time,
        }
    }

    pub fn code(&self) -> &Code {
        &self.code
    }

    pub fn counts(&self) -> Counts {
        self.counts
    }

    /// Whether the program reads `time` (a renderer can render one frame of
    /// a texture that does not and reuse it).
    pub fn uses_time(&self) -> bool {
        self.uses_time
    }

    pub fn uses_4d_noise(&self) -> bool {
        self.uses_4d_noise
    }

    /// Whether the program reads global `lane` (in its plain or its split
    /// code): the lanes a caller must fill.
    pub fn reads_global(&self, lane: GlobalLane) -> bool {
        let in_split = match &self.far {
            FarOriginCode::Split { code, .. } => code.globals[lane.index()].is_some(),
            _ => false,
        };
        self.code.globals[lane.index()].is_some() || in_split
    }

    /// The outputs in order; each has one lane per component, and
    /// [`Program::evaluate`] takes one output slice per lane in this order.
    pub fn outputs(&self) -> &[OutputLayout] {
        &self.code.outputs
    }

    /// The total number of output lanes (slices `evaluate` writes).
    pub fn output_lane_count(&self) -> usize {
        self.code.outputs.iter().map(|o| o.lanes.len()).sum()
    }

    /// Registers for one thread, allocated once.
    pub fn new_scratch<R: Real, const LANES: usize>(&self) -> Scratch<R, LANES> {
        Scratch::new(&self.code)
    }

    /// The disassembly, with counts.
    pub fn disassemble(&self) -> String {
        super::disasm::disassemble(&self.code)
    }

    /// Evaluate `globals.count` samples, `LANES` at a time, writing output
    /// lane `k` of sample `s` to `outputs[k][s]`. Allocates nothing.
    pub fn evaluate<R: Real, const LANES: usize>(
        &self,
        scratch: &mut Scratch<R, LANES>,
        globals: &GlobalSlices<R>,
        outputs: &mut [&mut [R]],
    ) -> Result<(), RuntimeError> {
        self.evaluate_code(&self.code, scratch, globals, outputs)
    }

    /// What a non-zero origin does to this program.
    pub fn far_origin_path(&self) -> FarOriginPath {
        match &self.far {
            FarOriginCode::Unaffected => FarOriginPath::Unaffected,
            FarOriginCode::Split { calls, .. } => FarOriginPath::Split { calls: *calls },
            FarOriginCode::Promote { reason, span } => FarOriginPath::PromotedToF64 {
                reason: reason.clone(),
                span: *span,
            },
        }
    }

    /// Whether a far origin needs the f64 point ([`FarOriginPath::PromotedToF64`]).
    pub fn far_origin_is_promoted(&self) -> bool {
        matches!(self.far, FarOriginCode::Promote { .. })
    }

    /// Registers for [`Self::evaluate_split`] (the split code's own), or
    /// None when the program has no split code (unaffected or promoted).
    pub fn new_split_scratch<R: Real, const LANES: usize>(&self) -> Option<Scratch<R, LANES>> {
        match &self.far {
            FarOriginCode::Split { code, .. } => Some(Scratch::new(code)),
            _ => None,
        }
    }

    /// Evaluate samples whose points are `origin + P` (`globals.p` the f32
    /// offsets, `origin` exact): noise calls on P take their lattice cell
    /// from the origin. `scratch` comes from [`Self::new_split_scratch`]
    /// when the program has split code, else from [`Self::new_scratch`];
    /// a promoted program (`FarOriginPath::PromotedToF64`) must instead be
    /// evaluated in f64 at the full point (this panics).
    pub fn evaluate_split<R: Real, const LANES: usize>(
        &self,
        scratch: &mut Scratch<R, LANES>,
        origin: [f64; 3],
        globals: &GlobalSlices<R>,
        outputs: &mut [&mut [R]],
    ) -> Result<(), RuntimeError> {
        match &self.far {
            FarOriginCode::Unaffected => self.evaluate_code(&self.code, scratch, globals, outputs),
            FarOriginCode::Split { code, .. } => {
                let origin = origin.map(ExactCoordinate::new);
                for (slot, rows) in scratch.origins.iter_mut().zip(&code.split_rows) {
                    *slot = rows.map(|row| {
                        row.iter()
                            .zip(origin)
                            .filter(|(a, _)| **a != 0.0)
                            .fold(ExactCoordinate::ZERO, |sum, (&a, o)| sum.plus(o.scaled(a)))
                    });
                }
                self.evaluate_code(code, scratch, globals, outputs)
            }
            FarOriginCode::Promote { reason, .. } => {
                panic!("evaluate_split on a program promoted to f64 ({reason})")
            }
        }
    }

    fn evaluate_code<R: Real, const LANES: usize>(
        &self,
        code: &Code,
        scratch: &mut Scratch<R, LANES>,
        globals: &GlobalSlices<R>,
        outputs: &mut [&mut [R]],
    ) -> Result<(), RuntimeError> {
        assert_eq!(
            outputs.len(),
            self.output_lane_count(),
            "one output slice per output lane"
        );
        let count = globals.count;
        let mut start = 0;
        while start < count {
            let n = (count - start).min(LANES);
            for lane in GlobalLane::ALL {
                if let Some(reg) = code.globals[lane.index()] {
                    fill_global(&mut scratch.f[reg as usize], globals.lane(lane), start, n);
                }
            }
            let valid = &mut scratch.b[code.valid_mask as usize];
            for (l, v) in valid.iter_mut().enumerate() {
                *v = l < n;
            }
            run(code, scratch)?;
            let mut slot = 0;
            for output in &code.outputs {
                for &reg in &output.lanes {
                    read_output(scratch, reg, &mut outputs[slot][start..start + n]);
                    slot += 1;
                }
            }
            start += n;
        }
        Ok(())
    }
}

/// A global's register for the batch of `n` samples from `start`: the
/// source's values, zeros past `n` (and past a short or absent source).
/// The whole-slice copy is the common case; the cheap textures' cost was
/// mostly this fill done lane by lane with bounds checks.
#[inline(always)]
fn fill_global<R: Real, const LANES: usize>(
    register: &mut [R; LANES],
    source: &[R],
    start: usize,
    n: usize,
) {
    match source.get(start..start + n) {
        Some(values) => {
            register[..n].copy_from_slice(values);
            register[n..].fill(R::ZERO);
        }
        None => {
            for (l, r) in register.iter_mut().enumerate() {
                *r = if l < n {
                    source.get(start + l).copied().unwrap_or(R::ZERO)
                } else {
                    R::ZERO
                };
            }
        }
    }
}

/// Copies an output register's first `out.len()` lanes out (ints
/// converted, bools 0/1), matching the register file once per batch.
#[inline(always)]
fn read_output<R: Real, const LANES: usize>(scratch: &Scratch<R, LANES>, reg: Reg, out: &mut [R]) {
    let n = out.len();
    match reg {
        Reg::F(r) => out.copy_from_slice(&scratch.f[r as usize][..n]),
        _ => {
            for (l, o) in out.iter_mut().enumerate() {
                *o = scratch.read(reg, l);
            }
        }
    }
}

/// Why a texture could not be compiled.
#[derive(Debug)]
pub enum CompileError {
    /// Checker diagnostics, and a construct lowering cannot express, as a
    /// diagnostic at its span.
    Diagnostics(Box<crate::syntax::Diagnostics>),
    /// No texture of that name (or the file declares several and none was named).
    NoSuchTexture {
        wanted: Option<String>,
        available: Vec<String>,
    },
}

impl std::fmt::Display for CompileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CompileError::Diagnostics(d) => write!(f, "{}", d.render(false)),
            CompileError::NoSuchTexture { wanted, available } => match wanted {
                Some(name) => write!(
                    f,
                    "no texture `{name}`; the file declares: {}",
                    available.join(", ")
                ),
                None if available.is_empty() => write!(f, "the file declares no texture"),
                None => write!(
                    f,
                    "the file declares {} textures ({}); name the one to use (`--texture NAME`, or `name` in a scene's texture table)",
                    available.len(),
                    available.join(", ")
                ),
            },
        }
    }
}

impl std::error::Error for CompileError {}

/// A checked program and one of its textures, compiled.
pub struct Compiled {
    pub program: crate::check::typed::Program,
    pub texture: CompiledTexture,
    /// The texture's id in `program`, for the reference evaluator.
    pub texture_id: crate::check::typed::FunctionId,
}

impl Compiled {
    /// A runtime error of one of this texture's programs, rendered in the
    /// program's source files: `--> file:line:col` and the source line.
    pub fn render_runtime_error(&self, error: &RuntimeError) -> String {
        error.render(&self.program.files)
    }
}

/// Check `source`, pick a texture (`name`, or the last one declared when
/// `name` is `None`), lower and optimise it.
pub fn compile_source(
    file_name: &str,
    source: &str,
    loader: &dyn crate::check::SourceLoader,
    name: Option<&str>,
) -> Result<Compiled, CompileError> {
    compile_source_with_quality(file_name, source, loader, name, &NoiseQuality::DEFAULT)
}

/// The texture a user chose: `name`, or with none named the file's only
/// texture. A file of several with none named is
/// [`CompileError::NoSuchTexture`] listing them, never silently one of
/// them (the command line's `--texture` and a scene's `texture.name` go
/// through here).
pub fn compile_chosen_texture(
    file_name: &str,
    source: &str,
    loader: &dyn crate::check::SourceLoader,
    name: Option<&str>,
    quality: &NoiseQuality,
) -> Result<Compiled, CompileError> {
    let compiled = compile_source_with_quality(file_name, source, loader, name, quality)?;
    if name.is_none() && compiled.program.textures.len() > 1 {
        return Err(CompileError::NoSuchTexture {
            wanted: None,
            available: compiled
                .program
                .textures
                .iter()
                .map(|&id| compiled.program.function(id).name.clone())
                .collect(),
        });
    }
    Ok(compiled)
}

/// [`compile_source`] under the noise quality knobs (basis, band-limiting,
/// octave cap; see `ir::quality`).
pub fn compile_source_with_quality(
    file_name: &str,
    source: &str,
    loader: &dyn crate::check::SourceLoader,
    name: Option<&str>,
    quality: &NoiseQuality,
) -> Result<Compiled, CompileError> {
    let program =
        crate::check::check_source(file_name, source, loader).map_err(CompileError::Diagnostics)?;
    let available: Vec<String> = program
        .textures
        .iter()
        .map(|&id| program.function(id).name.clone())
        .collect();
    let texture_id = match name {
        Some(wanted) => program
            .textures
            .iter()
            .copied()
            .find(|&id| program.function(id).name == wanted),
        None => program.textures.last().copied(),
    }
    .ok_or_else(|| CompileError::NoSuchTexture {
        wanted: name.map(str::to_string),
        available: available.clone(),
    })?;
    let function = crate::ir::lower::lower_texture(&program, program.function(texture_id))
        .map_err(|error| {
            CompileError::Diagnostics(Box::new(crate::syntax::Diagnostics {
                files: program.files.clone(),
                items: vec![crate::syntax::Diagnostic::error(
                    error.span.file(),
                    error.span.bytes(),
                    error.message,
                )],
            }))
        })?;
    Ok(Compiled {
        texture: CompiledTexture::from_ir_with_quality(function, quality),
        program,
        texture_id,
    })
}
