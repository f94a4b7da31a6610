//! The bind stage: a `.texl` texture, compiled to VM bytecode and specialised
//! on a material's constant parameters, behind the renderer's
//! [`SurfaceTexture`] interface.
//!
//! The renderer hands over batches of up to [`SHADING_BATCH_SIZE`] samples in
//! array-of-structs form; [`VmTexture::evaluate`] transposes them into one
//! slice per scalar lane (the VM's structure-of-arrays globals) in a
//! per-thread workspace taken from a small pool, so the lane buffers and VM
//! registers are allocated once per thread, not per batch.
//!
//! The quality knobs fixed when a texture is compiled ([`TextureQuality`],
//! with the lane type [`Precision`]) live here, beside the only code that
//! reads them.
//!
//! Texture space: `P` and `N` are object space (Watt §8.7: a solid texture is
//! carved from the block and moves with it), `I` is the incident direction in
//! world space, `uv` the surface parameterisation, `footprint` the sample's
//! width in object space.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

use glam::Vec3;

use super::factory::{ParameterValue, TextureFactory, TextureRequest};
use crate::ir::quality::NoiseQuality;
use crate::ir::specialise::Specialisation;
use crate::ir::{Constant, GlobalLane, ParamInfo, ScalarType};
use crate::lanes::Real;
use crate::noise::{NoiseBasis, NoiseLattice};
use crate::render::shading::{
    BandLimitedCall, OutputDesc, OutputKind, ProgramStats, RuntimeErrorReport, SHADING_BATCH_SIZE,
    ShadingBatch, SurfaceTexture, TextureOutputs, TextureStats, globals_read,
};

use crate::syntax::source::{FileSystemLoader, SourceFile};
use crate::vm::{CompileError, CompiledTexture, FarOriginPath, Program, RuntimeError, Scratch};

/// VM lanes per run: the shading batch is evaluated in runs of this many.
const VM_LANES: usize = 32;

/// The floating-point type textures are evaluated in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Precision {
    /// Single precision, the fast default: f32 fractions on an exact
    /// lattice. A batch whose points are `p_object_origin + p_object`
    /// (non-zero origin) runs the program's split code: noise calls affine
    /// in P take their lattice cell from the f64 origin and their fraction
    /// from the f32 offsets (`ir::split`); a texture that uses P otherwise
    /// is evaluated in f64 at the full point. A zero origin is the plain
    /// f32 program, bit for bit.
    #[default]
    F32,
    /// Everything in f64: the batch's origin plus offset widened to f64,
    /// about 1.5× the VM time on marble (benches/quality.rs). Bit-exact
    /// with Perlin's reference (`tests/golden/`).
    F64,
}

impl Precision {
    pub const ALL: [Precision; 2] = [Precision::F32, Precision::F64];

    /// `f32` or `f64`.
    pub fn name(self) -> &'static str {
        match self {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        }
    }

    pub fn from_name(name: &str) -> Option<Precision> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }
}

/// The knobs fixed when a `.texl` texture is compiled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TextureQuality {
    /// The lattice noise behind `noise`, `turbulence` and `fbm`.
    pub noise_basis: NoiseBasis,
    /// The integer lattice they are hashed on, for textures whose scene
    /// entry names none (`TextureRequest::lattice` wins).
    pub noise_lattice: NoiseLattice,
    /// Band-limited `turbulence(p)` / `fbm(p)` (Watt §8.7.2); off sums all
    /// octaves unfiltered.
    pub band_limit: bool,
    /// At most this many octaves in every fractal call.
    pub octave_cap: Option<u32>,
    /// The VM's lane type.
    pub precision: Precision,
}

impl TextureQuality {
    /// The language's meaning: quintic gradient noise, band-limited, no
    /// cap, f32.
    pub const DEFAULT: TextureQuality = TextureQuality {
        noise_basis: NoiseBasis::GradientQuintic,
        noise_lattice: NoiseLattice::Perlin,
        band_limit: true,
        octave_cap: None,
        precision: Precision::F32,
    };

    /// The compile-time noise knobs, for `ir::quality`.
    pub fn noise_quality(&self) -> NoiseQuality {
        NoiseQuality {
            basis: self.noise_basis,
            lattice: self.noise_lattice,
            band_limit: self.band_limit,
            octave_cap: self.octave_cap,
        }
    }
}

impl Default for TextureQuality {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The [`TextureFactory`] of scenes (and `texl render FILE.texl`): it
/// compiles `.texl` files to VM programs under a [`TextureQuality`] (noise
/// basis, band-limiting, octave cap, f32 or f64 evaluation) fixed at
/// compile time. `VmTextureFactory::default()` is the language's defaults.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct VmTextureFactory {
    quality: TextureQuality,
}

impl VmTextureFactory {
    /// A factory whose textures are compiled and evaluated under `quality`.
    pub fn with_quality(quality: TextureQuality) -> Self {
        Self { quality }
    }

    pub fn quality(&self) -> TextureQuality {
        self.quality
    }

    /// The texture `request` asks for, as the concrete [`VmTexture`] (a
    /// study that inspects the compiled program uses this; scenes go
    /// through [`TextureFactory::compile`]).
    pub fn compile_vm_texture(&self, request: &TextureRequest) -> Result<VmTexture, String> {
        let quality = TextureQuality {
            noise_lattice: request.lattice.unwrap_or(self.quality.noise_lattice),
            ..self.quality
        };
        VmTexture::compile_file_with_quality(
            request.source_path,
            request.texture_name,
            request.parameters.iter().map(|(k, v)| (k.as_str(), v)),
            &quality,
        )
    }
}

impl TextureFactory for VmTextureFactory {
    fn compile(&self, request: &TextureRequest) -> Result<Arc<dyn SurfaceTexture>, String> {
        Ok(Arc::new(self.compile_vm_texture(request)?))
    }
}

/// Scalar lanes of the VM's globals, transposed from a [`ShadingBatch`],
/// in the evaluation precision `R` (f32, or f64 for
/// [`Precision::F64`]: the batch's f32 values widened exactly, the outputs
/// rounded back to f32 for the renderer).
struct Workspace<R: Real> {
    scratch: Box<Scratch<R, VM_LANES>>,
    /// Lanes 0–2 P, 3–5 N, 6–8 I, 9–10 uv, 11 time, 12 footprint, 13–22
    /// the differentials (for a batch, only the lanes the program reads
    /// are filled).
    globals: [Vec<R>; GlobalLane::COUNT],
    /// One slice per output lane, in `Program::outputs` order.
    outputs: Vec<Vec<R>>,
    /// Registers of the program's split code (batches with a non-zero
    /// origin), made on the first such batch.
    split_scratch: Option<Box<Scratch<R, VM_LANES>>>,
}

/// Where a batch's texture-space points are measured from, and how the
/// VM takes them (`ShadingBatch::p_object_origin`).
#[derive(Clone, Copy, Debug, PartialEq)]
enum PointOrigin {
    /// Zero: P is the batch's f32 point, as it always was.
    Absolute,
    /// P is the f32 offset and noise calls take their lattice cell from
    /// the exact origin (`Program::evaluate_split`).
    Split([f64; 3]),
    /// P is `origin + offset` in f64 (the f64 VM): `--precision f64`, and
    /// f32 textures that use P other than affinely before noise.
    Widened([f64; 3]),
}

/// Per-thread workspaces of one precision, reused across batches.
type WorkspacePool<R> = Mutex<Vec<Workspace<R>>>;

/// The texture before specialisation and the material's parameter values:
/// kept so that the bind stage can re-specialise on the outputs a material
/// binds (`SurfaceTexture::with_only_outputs`) and `--stats` can count what
/// specialisation removed.
struct Unspecialised {
    compiled: CompiledTexture,
    source: PathBuf,
    bindings: Vec<(String, Vec<Constant>)>,
    /// Instruction count with the parameters folded and every output kept.
    instructions_parameters_folded: usize,
    /// The checked program's source files (the script, its imports, the
    /// prelude), to show a runtime error at its line; empty for a texture
    /// built from a bare [`CompiledTexture`].
    files: Vec<SourceFile>,
}

/// A compiled, specialised texture ready for the renderer.
pub struct VmTexture {
    program: Program,
    /// `None` for a texture built from a bare [`Program`].
    unspecialised: Option<Arc<Unspecialised>>,
    outputs: Vec<OutputDesc>,
    /// Lanes per output (1 for float, 3 for colour), in `outputs` order.
    output_lanes: Vec<usize>,
    /// The VM's lane type, chosen at compile time.
    precision: Precision,
    workspaces: WorkspacePool<f32>,
    workspaces_f64: WorkspacePool<f64>,
    /// The first runtime error (e.g. a loop over its trip limit); the lanes
    /// of a failed batch are NaN, so the film counts them too.
    first_runtime_error: OnceLock<RuntimeError>,
    /// Samples of the batches that hit a runtime error.
    runtime_error_samples: AtomicU64,
    /// Per output channel, its gradient program once asked for.
    gradient_programs: Vec<OnceLock<Option<GradientEvaluator>>>,
    /// Batches with a non-zero origin evaluated split / widened to f64.
    far_batches_split: AtomicU64,
    far_batches_widened: AtomicU64,
}

/// A gradient program (∂B/∂P by automatic differentiation) and its
/// per-thread workspaces in both lane types.
struct GradientEvaluator {
    program: Program,
    workspaces: WorkspacePool<f32>,
    workspaces_f64: WorkspacePool<f64>,
}

impl VmTexture {
    /// Read, check, compile and specialise `path`'s texture `texture_name`
    /// (the file's only texture when `None`) with the given parameter values.
    /// Errors are rendered diagnostics, ready to print.
    pub fn compile_file<'a>(
        path: &Path,
        texture_name: Option<&str>,
        parameters: impl IntoIterator<Item = (&'a str, &'a ParameterValue)>,
    ) -> Result<Self, String> {
        Self::compile_file_with_quality(path, texture_name, parameters, &TextureQuality::DEFAULT)
    }

    /// [`Self::compile_file`] under the texture quality knobs: the noise
    /// ones go into the compile (`ir::quality`), the precision picks the
    /// VM's lane type.
    pub fn compile_file_with_quality<'a>(
        path: &Path,
        texture_name: Option<&str>,
        parameters: impl IntoIterator<Item = (&'a str, &'a ParameterValue)>,
        quality: &TextureQuality,
    ) -> Result<Self, String> {
        let name = path.to_string_lossy().into_owned();
        let source = crate::files::read_text_bounded(path, crate::files::InputKind::Script)
            .map_err(|error| format!("cannot read {error}"))?;
        let compiled = crate::vm::compile_chosen_texture(
            &name,
            &source,
            &FileSystemLoader,
            texture_name,
            &quality.noise_quality(),
        )
        .map_err(|error| match error {
            CompileError::Diagnostics(diagnostics) => diagnostics.render(false),
            other => other.to_string(),
        })?;
        Self::specialised_on(
            compiled.texture,
            path.to_path_buf(),
            compiled.program.files,
            parameters,
            quality.precision,
        )
    }

    /// This texture with other parameter values (those not given take
    /// their defaults): the compiled texture specialised again, without
    /// reading or compiling the script, so a live preview can follow a
    /// slider. `Err` for a texture built from a bare program, or a value
    /// the texture does not take.
    pub fn with_parameters<'a>(
        &self,
        parameters: impl IntoIterator<Item = (&'a str, &'a ParameterValue)>,
    ) -> Result<Self, String> {
        let Some(origin) = &self.unspecialised else {
            return Err("this texture was built from a bare program: it has no parameters".into());
        };
        Self::specialised_on(
            origin.compiled.clone(),
            origin.source.clone(),
            origin.files.clone(),
            parameters,
            self.precision,
        )
    }

    /// `compiled` specialised on `parameters`, remembering where it came
    /// from (for re-specialisation and runtime errors at their line).
    fn specialised_on<'a>(
        compiled: CompiledTexture,
        source: PathBuf,
        files: Vec<SourceFile>,
        parameters: impl IntoIterator<Item = (&'a str, &'a ParameterValue)>,
        precision: Precision,
    ) -> Result<Self, String> {
        let bindings = bind_parameters(compiled.name(), compiled.params(), parameters)?;
        let program = compiled
            .specialise(&Specialisation {
                bindings: bindings.clone(),
                used_outputs: None,
            })
            .map_err(|error| error.to_string())?;
        let unspecialised = Arc::new(Unspecialised {
            instructions_parameters_folded: program.counts().instructions,
            compiled,
            source,
            bindings,
            files,
        });
        let mut texture = Self::from_program(program)?;
        texture.unspecialised = Some(unspecialised);
        texture.precision = precision;
        Ok(texture)
    }

    /// This texture re-specialised to compute only `used` (display names,
    /// as [`SurfaceTexture::outputs`] gives them), in the order the texture
    /// declares them. `Ok(None)` when it cannot be (built from a bare
    /// program) or would not change.
    pub fn specialised_to_outputs(&self, used: &[&str]) -> Result<Option<VmTexture>, String> {
        let Some(unspecialised) = &self.unspecialised else {
            return Ok(None);
        };
        for name in used {
            if !self.outputs.iter().any(|output| output.name == *name) {
                let known: Vec<&str> = self.outputs.iter().map(|o| o.name.as_str()).collect();
                return Err(format!(
                    "the texture has no output `{name}` (it has: {})",
                    known.join(", ")
                ));
            }
        }
        // Display names back to the script's names (a single unnamed output
        // is shown as `color` or `value`), in declaration order.
        let kept: Vec<String> = self
            .outputs
            .iter()
            .zip(self.program.outputs())
            .filter(|(desc, _)| used.contains(&desc.name.as_str()))
            .map(|(_, layout)| layout.name.clone())
            .collect();
        if kept.len() == self.outputs.len() {
            return Ok(None);
        }
        let program = unspecialised
            .compiled
            .specialise(&Specialisation {
                bindings: unspecialised.bindings.clone(),
                used_outputs: Some(kept),
            })
            .map_err(|error| error.to_string())?;
        let mut texture = Self::from_program(program)?;
        texture.unspecialised = Some(Arc::clone(unspecialised));
        texture.precision = self.precision;
        Ok(Some(texture))
    }

    /// Wrap an already specialised program. Outputs must be `float` or
    /// 3-lane (`color`, `vec3`) values: those are what materials bind.
    pub fn from_program(program: Program) -> Result<Self, String> {
        let mut outputs = Vec::new();
        let mut output_lanes = Vec::new();
        for output in program.outputs() {
            let name = display_name(&output.name, &output.type_name);
            let kind = match output.lanes.len() {
                1 if output.type_name == "float" => OutputKind::Float,
                3 => OutputKind::Color,
                _ => {
                    return Err(format!(
                        "output `{name}` has type {}; a material binds float or color outputs",
                        output.type_name
                    ));
                }
            };
            outputs.push(OutputDesc::new(name, kind));
            output_lanes.push(output.lanes.len());
        }
        let output_count = outputs.len();
        Ok(Self {
            program,
            unspecialised: None,
            outputs,
            output_lanes,
            precision: Precision::F32,
            workspaces: Mutex::new(Vec::new()),
            workspaces_f64: Mutex::new(Vec::new()),
            first_runtime_error: OnceLock::new(),
            runtime_error_samples: AtomicU64::new(0),
            gradient_programs: (0..output_count).map(|_| OnceLock::new()).collect(),
            far_batches_split: AtomicU64::new(0),
            far_batches_widened: AtomicU64::new(0),
        })
    }

    /// Wrap a compiled texture specialised by `specialisation` (its
    /// bindings; every output kept), keeping the texture so
    /// [`SurfaceTexture::height_gradient`] can build gradient programs
    /// (automatic differentiation) on demand.
    pub fn from_compiled(
        texture: CompiledTexture,
        specialisation: Specialisation,
    ) -> Result<Self, String> {
        let program = texture
            .specialise(&specialisation)
            .map_err(|error| error.to_string())?;
        let mut vm_texture = Self::from_program(program)?;
        vm_texture.unspecialised = Some(Arc::new(Unspecialised {
            instructions_parameters_folded: vm_texture.program.counts().instructions,
            compiled: texture,
            source: PathBuf::new(),
            bindings: specialisation.bindings,
            files: Vec::new(),
        }));
        Ok(vm_texture)
    }

    /// The gradient program of output channel `output` (built on first
    /// use; `None` when the output cannot be differentiated, e.g. it reads
    /// uv, or the texture was built from a bare program).
    pub fn gradient_program(&self, output: usize) -> Option<&Program> {
        self.gradient_evaluator(output).map(|g| &g.program)
    }

    fn gradient_evaluator(&self, output: usize) -> Option<&GradientEvaluator> {
        let slot = self.gradient_programs.get(output)?;
        slot.get_or_init(|| {
            // Built from the unspecialised texture (with the material's
            // bindings), so a re-specialised texture differentiates too.
            let unspecialised = self.unspecialised.as_ref()?;
            if self.outputs[output].kind != OutputKind::Float {
                return None;
            }
            let name = &self.program.outputs()[output].name;
            let spec = Specialisation {
                bindings: unspecialised.bindings.clone(),
                used_outputs: Some(vec![name.clone()]),
            };
            let program = unspecialised
                .compiled
                .specialise_with_gradient(&spec, name)
                .ok()?;
            Some(GradientEvaluator {
                program,
                workspaces: Mutex::new(Vec::new()),
                workspaces_f64: Mutex::new(Vec::new()),
            })
        })
        .as_ref()
    }

    /// The VM lane type this texture evaluates in.
    pub fn precision(&self) -> Precision {
        self.precision
    }

    /// The texture as compiled and optimised, before any material's
    /// parameters were bound (`None` for a texture built from a bare
    /// program): its IR says which builtins the script calls.
    pub fn compiled(&self) -> Option<&CompiledTexture> {
        self.unspecialised.as_ref().map(|origin| &origin.compiled)
    }

    /// The specialised program (for instruction counts and disassembly).
    pub fn program(&self) -> &Program {
        &self.program
    }

    fn take_workspace<R: Real>(&self, pool: &WorkspacePool<R>) -> Workspace<R> {
        let pooled = pool.lock().ok().and_then(|mut pool| pool.pop());
        pooled.unwrap_or_else(|| Workspace {
            scratch: Box::new(self.program.new_scratch::<R, VM_LANES>()),
            globals: std::array::from_fn(|_| Vec::with_capacity(SHADING_BATCH_SIZE)),
            outputs: vec![Vec::with_capacity(SHADING_BATCH_SIZE); self.program.output_lane_count()],
            split_scratch: None,
        })
    }

    /// The `--stats` line of [`ProgramStats::far_origin`].
    fn far_origin_report(&self) -> String {
        if self.precision == Precision::F64 {
            return "f64: --precision f64 (origin + offset widened)".to_string();
        }
        match self.program.far_origin_path() {
            FarOriginPath::Unaffected => "unaffected".to_string(),
            FarOriginPath::Split { calls } => format!(
                "split: {calls} noise call{} (exact lattice cell, f32 fraction)",
                if calls == 1 { "" } else { "s" }
            ),
            FarOriginPath::PromotedToF64 { reason, span } => {
                let files = self
                    .unspecialised
                    .as_ref()
                    .map_or(&[][..], |origin| origin.files.as_slice());
                match files.get(span.file as usize) {
                    Some(file) if span != crate::ir::SourceSpan::default() => {
                        let (line, column) =
                            crate::syntax::diagnostic::line_col(&file.text, span.start as usize);
                        format!("f64: {reason} at {}:{line}:{column}", file.name)
                    }
                    _ => format!("f64: {reason}"),
                }
            }
        }
    }

    /// How this texture takes `batch`'s points.
    fn point_origin(&self, batch: &ShadingBatch) -> PointOrigin {
        let origin = batch.p_object_origin;
        if origin == glam::DVec3::ZERO {
            return PointOrigin::Absolute;
        }
        let origin = origin.to_array();
        if self.precision == Precision::F32 && !self.program.far_origin_is_promoted() {
            self.far_batches_split.fetch_add(1, Ordering::Relaxed);
            PointOrigin::Split(origin)
        } else {
            self.far_batches_widened.fetch_add(1, Ordering::Relaxed);
            PointOrigin::Widened(origin)
        }
    }
}

/// The name a material binds an output by: the script's field name, or for
/// a texture returning a single value, `value` (a float) or `color`.
fn display_name(script_name: &str, type_name: &str) -> String {
    match (script_name, type_name) {
        ("", "float") => "value".to_string(),
        ("", _) => "color".to_string(),
        (name, _) => name.to_string(),
    }
}

/// Parameter values (a scene's `parameters`, `--set name=value`) as the
/// VM's bindings of texture `texture`'s parameters `params`. An unknown name
/// or a value of the wrong type is an error naming the valid parameters or
/// the type.
pub fn bind_parameters<'a>(
    texture: &str,
    params: &[ParamInfo],
    values: impl IntoIterator<Item = (&'a str, &'a ParameterValue)>,
) -> Result<Vec<(String, Vec<Constant>)>, String> {
    let mut bindings = Vec::new();
    for (name, value) in values {
        let Some(param) = params.iter().find(|p| p.name == name) else {
            let known: Vec<&str> = params.iter().map(|p| p.name.as_str()).collect();
            return Err(format!(
                "texture `{texture}`: unknown parameter `{name}`; the texture's parameters are: {}",
                if known.is_empty() {
                    "(none)".to_string()
                } else {
                    known.join(", ")
                }
            ));
        };
        bindings.push((name.to_string(), parameter_constants(param, value)?));
    }
    Ok(bindings)
}

/// A scene or `--set` value as the VM's per-lane constants of `param`:
/// an integer is exact for an `int` (within its 32 bits) and converted for
/// a `float`; a float is an `int` only when it is a whole number in range.
fn parameter_constants(param: &ParamInfo, value: &ParameterValue) -> Result<Vec<Constant>, String> {
    // A mode is set by the name of one of its choices.
    if let Some(choices) = &param.choices {
        let chosen = match value {
            ParameterValue::Text(name) => choices.iter().position(|c| c == name),
            _ => None,
        };
        return match chosen {
            Some(index) => Ok(vec![Constant::Int(index as i32)]),
            None => Err(format!(
                "parameter `{}` is a mode; {value} is not one of its choices: {}",
                param.name,
                choices.join(", ")
            )),
        };
    }
    let components: Vec<ParameterValue> = match value {
        ParameterValue::Vector(values) => {
            values.iter().map(|&v| ParameterValue::Float(v)).collect()
        }
        other => vec![other.clone()],
    };
    let lane_count = param.lane_types.len();
    // A single number for a vector parameter is broadcast, as in the language.
    let components = if components.len() == 1 && lane_count > 1 {
        vec![components[0].clone(); lane_count]
    } else {
        components
    };
    let expected = with_article(&param.type_name);
    if components.len() != lane_count {
        return Err(format!(
            "parameter `{}` is {expected} ({lane_count} component{}); {value} has {}",
            param.name,
            if lane_count == 1 { "" } else { "s" },
            components.len()
        ));
    }
    let mismatch = || {
        format!(
            "parameter `{}` is {expected}; {value} is {}",
            param.name,
            value.kind()
        )
    };
    components
        .iter()
        .zip(&param.lane_types)
        .map(|(component, ty)| match (component, ty) {
            (ParameterValue::Float(v), ScalarType::Float) => Ok(Constant::Float(*v)),
            (ParameterValue::Int(v), ScalarType::Float) => Ok(Constant::Float(*v as f64)),
            (ParameterValue::Int(v), ScalarType::Int) => i32::try_from(*v)
                .map(Constant::Int)
                .map_err(|_| int_out_of_range(&param.name, &v.to_string())),
            (ParameterValue::Float(v), ScalarType::Int) if v.fract() == 0.0 => {
                if (f64::from(i32::MIN)..=f64::from(i32::MAX)).contains(v) {
                    Ok(Constant::Int(*v as i32))
                } else {
                    Err(int_out_of_range(&param.name, &v.to_string()))
                }
            }
            (ParameterValue::Float(v), ScalarType::Int) => Err(format!(
                "parameter `{}` is an int; {v} is not a whole number",
                param.name
            )),
            (ParameterValue::Bool(b), ScalarType::Bool) => Ok(Constant::Bool(*b)),
            _ => Err(mismatch()),
        })
        .collect()
}

/// `an int`, `a float`, `a vec3`: a type name with its article.
fn with_article(type_name: &str) -> String {
    let vowel = type_name.starts_with(['a', 'e', 'i', 'o', 'u']);
    format!("{} {type_name}", if vowel { "an" } else { "a" })
}

fn int_out_of_range(name: &str, value: &str) -> String {
    format!(
        "parameter `{name}` is an int; {value} is out of its range ({} to {})",
        i32::MIN,
        i32::MAX
    )
}

impl SurfaceTexture for VmTexture {
    fn outputs(&self) -> &[OutputDesc] {
        &self.outputs
    }

    fn with_only_outputs(&self, used: &[&str]) -> Option<Result<Arc<dyn SurfaceTexture>, String>> {
        match self.specialised_to_outputs(used) {
            Ok(None) => None,
            Ok(Some(texture)) => Some(Ok(Arc::new(texture))),
            Err(error) => Some(Err(error)),
        }
    }

    fn runtime_error(&self) -> Option<RuntimeErrorReport> {
        let error = self.first_runtime_error.get()?;
        let files = self
            .unspecialised
            .as_ref()
            .map_or(&[][..], |origin| origin.files.as_slice());
        Some(RuntimeErrorReport {
            samples: self.runtime_error_samples.load(Ordering::Relaxed),
            first: error.render(files),
        })
    }

    fn band_limited_calls(&self, batch: &ShadingBatch) -> Vec<BandLimitedCall> {
        let Some(origin) = &self.unspecialised else {
            return Vec::new();
        };
        if batch.is_empty() {
            return Vec::new();
        }
        // The IR interpreter runs the compiled function at lane 0 with the
        // material's parameter values; each band-limited call's footprint
        // argument is then read from its value.
        let function = origin.compiled.ir();
        let params: Vec<Vec<Constant>> = function
            .params
            .iter()
            .map(|param| {
                origin
                    .bindings
                    .iter()
                    .find(|(name, _)| name == &param.name)
                    .map_or_else(|| param.default.clone(), |(_, lanes)| lanes.clone())
            })
            .collect();
        let mut lanes: [Vec<f64>; GlobalLane::COUNT] = Default::default();
        transpose_globals(batch, &mut lanes);
        let globals: [f64; GlobalLane::COUNT] = std::array::from_fn(|index| lanes[index][0]);
        let Ok(values) = crate::ir::interp::interpret_values(function, &globals, &params) else {
            return Vec::new();
        };
        let mut calls = Vec::new();
        collect_band_limited_calls(&function.body, &values, &origin.files, &mut calls);
        calls
    }

    fn stats(&self) -> TextureStats {
        let code = self.program.code();
        let mut lanes_read = [false; GlobalLane::COUNT];
        for lane in GlobalLane::ALL {
            lanes_read[lane.index()] = code.globals[lane.index()].is_some();
        }
        let instructions = self.program.counts().instructions;
        let outputs_kept: Vec<String> = self.outputs.iter().map(|o| o.name.clone()).collect();
        let (texture_name, source, instructions_unspecialised, folded, dropped) =
            match &self.unspecialised {
                Some(origin) => {
                    let dropped = origin
                        .compiled
                        .outputs()
                        .iter()
                        .map(|o| display_name(&o.name, &o.type_name))
                        .filter(|name| !outputs_kept.contains(name))
                        .collect();
                    (
                        origin.compiled.name().to_string(),
                        origin.source.clone(),
                        origin.compiled.unspecialised().counts().instructions,
                        origin.instructions_parameters_folded,
                        dropped,
                    )
                }
                None => (
                    String::new(),
                    PathBuf::new(),
                    instructions,
                    instructions,
                    Vec::new(),
                ),
            };
        TextureStats::Program(ProgramStats {
            texture_name,
            source,
            instructions_unspecialised,
            instructions_parameters_folded: folded,
            instructions,
            outputs_kept,
            outputs_dropped: dropped,
            globals_read: globals_read(&lanes_read),
            footprint_slice: lanes_read[GlobalLane::Footprint.index()],
            uses_4d_noise: self.program.uses_4d_noise(),
            // The gradient programs this texture has built so far (one per
            // AD-bumped output, built on the first `height_gradient`).
            gradient_instructions: self
                .gradient_programs
                .iter()
                .filter_map(|slot| slot.get().and_then(Option::as_ref))
                .map(|gradient| gradient.program.counts().instructions)
                .reduce(|a, b| a + b),
            far_origin: self.far_origin_report(),
            far_batches: [
                self.far_batches_split.load(Ordering::Relaxed),
                self.far_batches_widened.load(Ordering::Relaxed),
            ],
        })
    }

    fn evaluate(&self, batch: &ShadingBatch, out: &mut TextureOutputs) {
        let origin = self.point_origin(batch);
        match (self.precision, origin) {
            (_, PointOrigin::Widened(_)) | (Precision::F64, _) => {
                self.evaluate_in(&self.workspaces_f64, batch, origin, out)
            }
            (Precision::F32, _) => self.evaluate_in(&self.workspaces, batch, origin, out),
        }
    }

    /// ∂B/∂P_object by the VM's forward-mode AD: the gradient program of
    /// output `output` (built once, on the first call) is run on the batch
    /// in the texture's precision and its last three output lanes are the
    /// partials. `false` (the renderer falls back to finite differences and
    /// counts it) when the output cannot be differentiated or a batch hits
    /// a runtime error.
    fn height_gradient(&self, output: usize, batch: &ShadingBatch, gradients: &mut [Vec3]) -> bool {
        let Some(evaluator) = self.gradient_evaluator(output) else {
            return false;
        };
        // Far from the origin the gradient program (its partials need the
        // full point) runs in f64 at origin + offset.
        let far = batch.p_object_origin != glam::DVec3::ZERO;
        match self.precision {
            Precision::F32 if !far => {
                gradient_in(&evaluator.program, &evaluator.workspaces, batch, gradients)
            }
            _ => gradient_in(
                &evaluator.program,
                &evaluator.workspaces_f64,
                batch,
                gradients,
            ),
        }
    }
}

/// Runs a gradient program on `batch` in lane type `R` and writes its last
/// three output lanes (∂B/∂P) into `gradients`; `false` on a runtime error.
fn gradient_in<R: Real>(
    program: &Program,
    pool: &WorkspacePool<R>,
    batch: &ShadingBatch,
    gradients: &mut [Vec3],
) -> bool {
    let count = batch.len();
    let pooled = pool.lock().ok().and_then(|mut pool| pool.pop());
    let mut workspace = pooled.unwrap_or_else(|| Workspace {
        scratch: Box::new(program.new_scratch::<R, VM_LANES>()),
        globals: std::array::from_fn(|_| Vec::with_capacity(SHADING_BATCH_SIZE)),
        outputs: vec![Vec::with_capacity(SHADING_BATCH_SIZE); program.output_lane_count()],
        split_scratch: None,
    });
    let Workspace {
        scratch,
        globals,
        outputs,
        ..
    } = &mut workspace;
    transpose_globals(batch, globals);
    for lane in outputs.iter_mut() {
        lane.clear();
        lane.resize(count, R::ZERO);
    }
    let slices = crate::vm::GlobalSlices {
        count,
        p: [&globals[0], &globals[1], &globals[2]],
        n: [&globals[3], &globals[4], &globals[5]],
        i: [&globals[6], &globals[7], &globals[8]],
        uv: [&globals[9], &globals[10]],
        time: &globals[11],
        footprint: &globals[12],
        dpdx: [&globals[13], &globals[14], &globals[15]],
        dpdy: [&globals[16], &globals[17], &globals[18]],
        duvdx: [&globals[19], &globals[20]],
        duvdy: [&globals[21], &globals[22]],
    };
    let mut output_slices: Vec<&mut [R]> =
        outputs.iter_mut().map(|lane| lane.as_mut_slice()).collect();
    let ok = program
        .evaluate(scratch, &slices, &mut output_slices)
        .is_ok();
    if ok {
        let first = outputs.len() - 3;
        let lane = |k: usize, s: usize| outputs[first + k][s].to_f64() as f32;
        for (s, gradient) in gradients[..count].iter_mut().enumerate() {
            *gradient = Vec3::new(lane(0, s), lane(1, s), lane(2, s));
        }
    }
    if let Ok(mut pool) = pool.lock() {
        pool.push(workspace);
    }
    ok
}

/// The batch's globals as one slice per scalar lane in lane type `R` (the
/// layout of [`Workspace::globals`]; f32 → R is exact).
/// The band-limited noise calls of `body` (nested regions included), in
/// program order, with the octaves kept for their footprint argument's
/// value in `values`.
fn collect_band_limited_calls(
    body: &[crate::ir::Stmt],
    values: &[crate::lanes::Scalar<f64>],
    files: &[SourceFile],
    calls: &mut Vec<BandLimitedCall>,
) {
    use crate::ir::{Op, StmtKind};
    use crate::lanes::Intrinsic;
    for stmt in body {
        match &stmt.kind {
            StmtKind::Def {
                op: Op::Call(intrinsic, args),
                ..
            } => {
                let (function, max_octaves) = match *intrinsic {
                    Intrinsic::Turbulence3Band { max_octaves }
                    | Intrinsic::Turbulence4Band { max_octaves } => ("turbulence", max_octaves),
                    Intrinsic::Fbm3Band { max_octaves } | Intrinsic::Fbm4Band { max_octaves } => {
                        ("fbm", max_octaves)
                    }
                    _ => continue,
                };
                let Some(footprint) = args.last().map(|id| values[id.index()].as_real()) else {
                    continue;
                };
                let octaves_kept = crate::noise::fractal::bandlimited_octave_count(
                    footprint,
                    &crate::lanes::noise_calls::fractal_params(max_octaves),
                );
                let location = match files.get(stmt.span.file as usize) {
                    Some(file) => {
                        let (line, column) = crate::syntax::diagnostic::line_col(
                            &file.text,
                            stmt.span.start as usize,
                        );
                        format!("{}:{line}:{column}", file.name)
                    }
                    None => "(unknown)".to_string(),
                };
                calls.push(BandLimitedCall {
                    location,
                    function: function.to_string(),
                    footprint,
                    max_octaves,
                    octaves_kept,
                });
            }
            StmtKind::Def { .. } => {}
            StmtKind::If {
                then_body,
                else_body,
                ..
            } => {
                collect_band_limited_calls(then_body, values, files, calls);
                collect_band_limited_calls(else_body, values, files, calls);
            }
            StmtKind::For { body, .. } => collect_band_limited_calls(body, values, files, calls),
        }
    }
}

fn transpose_globals<R: Real>(batch: &ShadingBatch, globals: &mut [Vec<R>; GlobalLane::COUNT]) {
    // P lanes are the offsets; `widen_points` adds the origin.
    transpose_base_globals(batch, globals, |_| true);
    push_differentials(batch, globals);
    widen_points(batch.p_object_origin.to_array(), globals);
}

/// The batch's P, N, I, uv, time and footprint (lanes 0–12 of
/// [`Workspace::globals`]) in `R`, f32 → R exactly: the lanes `read` names
/// filled a column at a time, the others left empty. Sample by sample,
/// pushing all 13, this was ≈ 90 instructions per textured sample on
/// peer_marble, which reads two of them.
fn transpose_base_globals<R: Real>(
    batch: &ShadingBatch,
    globals: &mut [Vec<R>; GlobalLane::COUNT],
    read: impl Fn(GlobalLane) -> bool,
) {
    fn column<R: Real, T>(lane: &mut Vec<R>, items: &[T], field: impl Fn(&T) -> f32) {
        lane.extend(items.iter().map(|item| R::from_f64(f64::from(field(item)))));
    }
    let count = batch.len();
    for (&name, lane) in GlobalLane::ALL[..GlobalLane::DPdxX.index()]
        .iter()
        .zip(globals.iter_mut())
    {
        lane.clear();
        if !read(name) {
            continue;
        }
        let (p, n, i) = (
            &batch.p_object[..count],
            &batch.n_object[..count],
            &batch.incident[..count],
        );
        match name {
            GlobalLane::Px => column(lane, p, |v| v.x),
            GlobalLane::Py => column(lane, p, |v| v.y),
            GlobalLane::Pz => column(lane, p, |v| v.z),
            GlobalLane::Nx => column(lane, n, |v| v.x),
            GlobalLane::Ny => column(lane, n, |v| v.y),
            GlobalLane::Nz => column(lane, n, |v| v.z),
            GlobalLane::Ix => column(lane, i, |v| v.x),
            GlobalLane::Iy => column(lane, i, |v| v.y),
            GlobalLane::Iz => column(lane, i, |v| v.z),
            GlobalLane::U => column(lane, &batch.uv[..count], |v| v.x),
            GlobalLane::V => column(lane, &batch.uv[..count], |v| v.y),
            GlobalLane::Time => column(lane, &batch.time[..count], |&t| t),
            GlobalLane::Footprint => column(lane, &batch.footprint[..count], |&w| w),
            // `push_differentials` fills these.
            _ => {}
        }
    }
}

/// Whether a program reads a screen-differential lane (`Dx`, `Dy`,
/// `dPdx`, `dPdy`): only then are those ten lanes transposed.
fn reads_differentials(code: &crate::vm::emit::Code) -> bool {
    GlobalLane::ALL[GlobalLane::DPdxX.index()..]
        .iter()
        .any(|lane| code.globals[lane.index()].is_some())
}

/// Fills the differential lanes (`GlobalLane::DPdxX` on) from the batch's
/// texture-space `dpdx_object`/`dpdy_object` and uv differentials; the
/// other lanes are untouched.
fn push_differentials<R: Real>(batch: &ShadingBatch, globals: &mut [Vec<R>; GlobalLane::COUNT]) {
    let first = GlobalLane::DPdxX.index();
    for lane in &mut globals[first..] {
        lane.clear();
    }
    for s in 0..batch.len() {
        let (dx, dy) = (batch.dpdx_object[s], batch.dpdy_object[s]);
        let (duvdx, duvdy) = (batch.duvdx[s], batch.duvdy[s]);
        let values = [
            dx.x, dx.y, dx.z, dy.x, dy.y, dy.z, duvdx.x, duvdx.y, duvdy.x, duvdy.y,
        ];
        for (lane, value) in globals[first..].iter_mut().zip(values) {
            lane.push(R::from_f64(f64::from(value)));
        }
    }
}

/// Adds the batch's origin to the P lanes (in `R`; a no-op at a zero
/// origin, so absolute batches keep their bits).
fn widen_points<R: Real>(origin: [f64; 3], globals: &mut [Vec<R>; GlobalLane::COUNT]) {
    for (axis, &o) in origin.iter().enumerate() {
        if o != 0.0 {
            for value in globals[axis].iter_mut() {
                *value = R::from_f64(o + value.to_f64());
            }
        }
    }
}

impl VmTexture {
    /// One shading batch through the VM in lane type `R`.
    fn evaluate_in<R: Real>(
        &self,
        pool: &WorkspacePool<R>,
        batch: &ShadingBatch,
        origin: PointOrigin,
        out: &mut TextureOutputs,
    ) {
        let count = batch.len();
        let mut workspace = self.take_workspace(pool);
        let Workspace {
            scratch,
            globals,
            outputs,
            split_scratch,
        } = &mut workspace;

        // Transpose the batch into one slice per scalar lane read. P lanes
        // are the offsets: a split batch passes its origin to the VM, a
        // widened one adds it below.
        transpose_base_globals(batch, globals, |lane| self.program.reads_global(lane));
        if reads_differentials(self.program.code()) {
            push_differentials(batch, globals);
        }
        if let PointOrigin::Widened(origin) = origin {
            widen_points(origin, globals);
        }
        for lane in outputs.iter_mut() {
            lane.clear();
            lane.resize(count, R::ZERO);
        }
        let slices = crate::vm::GlobalSlices {
            count,
            p: [&globals[0], &globals[1], &globals[2]],
            n: [&globals[3], &globals[4], &globals[5]],
            i: [&globals[6], &globals[7], &globals[8]],
            uv: [&globals[9], &globals[10]],
            time: &globals[11],
            footprint: &globals[12],
            dpdx: [&globals[13], &globals[14], &globals[15]],
            dpdy: [&globals[16], &globals[17], &globals[18]],
            duvdx: [&globals[19], &globals[20]],
            duvdy: [&globals[21], &globals[22]],
        };
        let mut output_slices: Vec<&mut [R]> =
            outputs.iter_mut().map(|lane| lane.as_mut_slice()).collect();
        let result = match origin {
            PointOrigin::Split(origin) => {
                if split_scratch.is_none() {
                    *split_scratch = self.program.new_split_scratch().map(Box::new);
                }
                // A program without split code (P reaches no noise) runs
                // its plain code on the offsets: nothing depends on O.
                let scratch = split_scratch.as_deref_mut().unwrap_or(scratch);
                self.program
                    .evaluate_split(scratch, origin, &slices, &mut output_slices)
            }
            PointOrigin::Absolute | PointOrigin::Widened(_) => {
                self.program.evaluate(scratch, &slices, &mut output_slices)
            }
        };
        if let Err(error) = result {
            let _ = self.first_runtime_error.set(error);
            self.runtime_error_samples
                .fetch_add(count as u64, Ordering::Relaxed);
            for lane in output_slices.iter_mut() {
                lane.fill(R::from_f64(f64::NAN));
            }
        }

        // Scatter the output lanes into the renderer's channels (f64
        // results rounded to the renderer's f32).
        let lane_value = |lane: usize, s: usize| outputs[lane][s].to_f64() as f32;
        let mut lane_index = 0;
        for (channel, &lanes) in self.output_lanes.iter().enumerate() {
            if lanes == 1 {
                for (s, value) in out.float_mut(channel)[..count].iter_mut().enumerate() {
                    *value = lane_value(lane_index, s);
                }
            } else {
                let colours = out.color_mut(channel);
                for (s, colour) in colours[..count].iter_mut().enumerate() {
                    *colour = glam::Vec3::new(
                        lane_value(lane_index, s),
                        lane_value(lane_index + 1, s),
                        lane_value(lane_index + 2, s),
                    );
                }
            }
            lane_index += lanes;
        }
        if let Ok(mut pool) = pool.lock() {
            pool.push(workspace);
        }
    }
}
