//! The batched interpreter: runs [`Code`] over `LANES` samples at once.
//!
//! Registers are structure-of-arrays (`[R; LANES]` per register), so every
//! instruction is a tight loop over lanes that the compiler vectorises, and
//! the dispatch cost (one `match` per instruction) is paid once per batch,
//! not once per sample. Noise instructions call the noise library's batch
//! forms once per batch. [`Scratch`] is allocated once per thread; running
//! a batch allocates nothing.

// Lane loops index several same-length arrays by the lane number; that
// form is the one the compiler vectorises and the clearest to read.
#![allow(clippy::needless_range_loop)]

use super::bytecode::{FReg, Inst};
use super::emit::{Code, Reg};
use crate::check::size::{charge_loop, over_work_budget_message};
use crate::ir::{Constant, MAX_LOOP_TRIPS, SourceSpan, gather_index};
use crate::lanes::{
    Intrinsic, Real, div_int, eval_intrinsic, noise_calls, pattern_calls, rem_int, shift_left,
    shift_right,
};
use crate::noise;
use crate::syntax::diagnostic::{Diagnostic, Diagnostics};
use crate::syntax::source::SourceFile;

/// The default batch width. 32 lanes measured fastest on marble (see
/// `benches/vm.rs`): wide enough to amortise dispatch, narrow enough that
/// a few hundred registers stay in L1/L2.
pub const DEFAULT_LANES: usize = 32;

/// The most arguments a batch noise intrinsic takes: (x, y, z, t, four
/// periods, jitter or footprint) of a periodic 4D cellular call or a
/// band-limited periodic 4D fractal.
const MAX_NOISE_BATCH_ARGUMENTS: usize = 9;

/// A runtime error, pointing at the script.
#[derive(Clone, Debug, PartialEq)]
pub struct RuntimeError {
    pub message: String,
    pub span: SourceSpan,
}

impl RuntimeError {
    /// The error as a diagnostic in `files` (the checked program's
    /// [`Program::files`](crate::check::typed::Program::files)), rendered
    /// like a checker error: `--> file:line:col` and the source line.
    pub fn diagnostics(&self, files: &[SourceFile]) -> Diagnostics {
        let known = (self.span.file as usize) < files.len();
        Diagnostics {
            files: files.to_vec(),
            items: if known {
                vec![Diagnostic::error(
                    self.span.file(),
                    self.span.bytes(),
                    self.message.clone(),
                )]
            } else {
                Vec::new()
            },
        }
    }

    /// [`Self::diagnostics`] rendered without colour; the bare message when
    /// the span's file is not in `files`.
    pub fn render(&self, files: &[SourceFile]) -> String {
        let diagnostics = self.diagnostics(files);
        if diagnostics.is_empty() {
            format!("error: {self}\n")
        } else {
            diagnostics.render(false)
        }
    }
}

/// Without the source files only the span's numbers are known; users see
/// [`RuntimeError::render`].
impl std::fmt::Display for RuntimeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} (file #{}, bytes {}..{})",
            self.message, self.span.file, self.span.start, self.span.end
        )
    }
}

impl std::error::Error for RuntimeError {}

/// Per-thread register files for one program.
pub struct Scratch<R: Real, const LANES: usize> {
    pub(crate) f: Vec<[R; LANES]>,
    pub(crate) i: Vec<[i32; LANES]>,
    pub(crate) b: Vec<[bool; LANES]>,
    /// Lane-by-lane argument staging for `CallN`.
    arguments: Vec<R>,
    /// `Code::knots` in the lane type, for `SplineConst`.
    knots: Vec<R>,
    /// `Code::float_table` in the lane type, for `GatherF`.
    float_table: Vec<R>,
    /// Print every instruction and its lane-0 result to stderr.
    pub trace: bool,
    /// Each lane's work so far in this batch, charged at loop entry
    /// against the per-sample budget (`check::size::MAX_SAMPLE_WORK`).
    work: [u64; LANES],
    /// Whether `work` is non-zero (a loop guard ran in the last batch).
    work_charged: bool,
    /// The origin of each `SplitNoise` slot for the current batch
    /// (`Code::split_rows` applied to the batch's origin).
    pub(crate) origins: Vec<[noise::ExactCoordinate; 4]>,
}

impl<R: Real, const LANES: usize> Scratch<R, LANES> {
    /// Registers for `code`, with its constants filled in.
    pub fn new(code: &Code) -> Self {
        let mut scratch = Scratch {
            f: vec![[R::ZERO; LANES]; code.float_registers as usize],
            i: vec![[0; LANES]; code.int_registers as usize],
            b: vec![[false; LANES]; code.bool_registers as usize],
            arguments: vec![R::ZERO; code.arguments.len().max(1)],
            knots: code.knots.iter().map(|&k| R::from_f64(k)).collect(),
            float_table: code.float_table.iter().map(|&k| R::from_f64(k)).collect(),
            trace: false,
            work: [0; LANES],
            work_charged: false,
            origins: vec![[noise::ExactCoordinate::ZERO; 4]; code.split_rows.len()],
        };
        for &(reg, constant) in &code.constants {
            match (reg, constant) {
                (Reg::F(r), Constant::Float(x)) => scratch.f[r as usize] = [R::from_f64(x); LANES],
                (Reg::I(r), Constant::Int(x)) => scratch.i[r as usize] = [x; LANES],
                (Reg::B(r), Constant::Bool(x)) => scratch.b[r as usize] = [x; LANES],
                _ => panic!("constant {constant:?} in register {reg:?}"),
            }
        }
        scratch
    }

    /// Lane values of a register as floats (ints converted, bools 0/1).
    pub fn read(&self, reg: Reg, lane: usize) -> R {
        match reg {
            Reg::F(r) => self.f[r as usize][lane],
            Reg::I(r) => R::from_i32(self.i[r as usize][lane]),
            Reg::B(r) => {
                if self.b[r as usize][lane] {
                    R::ONE
                } else {
                    R::ZERO
                }
            }
        }
    }
}

/// Runs `body` on register `dst` (mutably) and the registers `sources`
/// of the same file. When `dst` is none of the sources they are borrowed
/// in place; otherwise (an in-place update) the sources are copied first,
/// as every instruction used to do. Copying two or three `[R; LANES]`
/// arrays per instruction was a third of a cheap texture's run time.
#[inline(always)]
fn with_sources<T: Copy, const LANES: usize, const K: usize>(
    registers: &mut [[T; LANES]],
    dst: usize,
    sources: [usize; K],
    body: impl FnOnce(&mut [T; LANES], [&[T; LANES]; K]),
) {
    if sources.iter().all(|&s| s != dst) {
        let (low, rest) = registers.split_at_mut(dst);
        let (d, high) = rest.split_first_mut().expect("register in range");
        let (low, high): (&[[T; LANES]], &[[T; LANES]]) = (low, high);
        // A plain loop, not `array::map` (which was not inlined here and
        // cost more than the lane loops of a cheap texture).
        let Some(first) = low.first().or(high.first()) else {
            unreachable!("a source other than dst exists")
        };
        let mut refs = [first; K];
        for k in 0..K {
            let s = sources[k];
            refs[k] = if s < dst { &low[s] } else { &high[s - dst - 1] };
        }
        body(d, refs)
    } else {
        let mut copies = [registers[dst]; K];
        for k in 0..K {
            copies[k] = registers[sources[k]];
        }
        body(&mut registers[dst], copies.each_ref())
    }
}

macro_rules! lanes2 {
    ($regs:expr, $dst:expr, $a:expr, $b:expr, |$x:ident, $y:ident| $e:expr) => {{
        with_sources(
            &mut $regs[..],
            $dst as usize,
            [$a as usize, $b as usize],
            #[inline(always)]
            |d, [a, b]| {
                for l in 0..LANES {
                    let ($x, $y) = (a[l], b[l]);
                    d[l] = $e;
                }
            },
        )
    }};
}

macro_rules! compare {
    ($s:expr, $file:ident, $dst:expr, $a:expr, $b:expr, |$x:ident, $y:ident| $e:expr) => {{
        // Different register files: borrowed in place.
        let a = &$s.$file[$a as usize];
        let b = &$s.$file[$b as usize];
        let d = &mut $s.b[$dst as usize];
        for l in 0..LANES {
            let ($x, $y) = (a[l], b[l]);
            d[l] = $e;
        }
    }};
}

/// `match $f { Name => body with $g = Intrinsic::Name, ..., other => body
/// with $g = other }`: the body is instantiated once per listed intrinsic
/// with a literal, so `eval_intrinsic` folds its dispatch away.
macro_rules! dispatch_intrinsic {
    ($f:expr, [$($name:ident),* $(,)?], |$g:ident| $body:expr) => {
        match $f {
            $(Intrinsic::$name => {
                let $g = Intrinsic::$name;
                $body
            })*
            other => {
                let $g = other;
                $body
            }
        }
    };
}

/// Copies a batched call's argument registers (at most
/// `MAX_NOISE_BATCH_ARGUMENTS`) out of the register file, so the
/// destination can be borrowed mutably even when it is also an argument.
#[inline(always)]
fn stage_arguments<R: Real, const LANES: usize>(
    registers: &[[R; LANES]],
    arguments: &[FReg],
) -> [[R; LANES]; MAX_NOISE_BATCH_ARGUMENTS] {
    let mut staged = [[R::ZERO; LANES]; MAX_NOISE_BATCH_ARGUMENTS];
    for (slot, &reg) in arguments.iter().enumerate() {
        staged[slot] = registers[reg as usize];
    }
    staged
}

/// `GatherF` and `GatherI`: each lane reads the table at its index, clamped
/// into the table (`lanes::gather_index`).
#[inline(always)]
fn gather_lanes<T: Copy, const LANES: usize>(
    table: &[T],
    index: &[i32; LANES],
    dst: &mut [T; LANES],
) {
    for l in 0..LANES {
        dst[l] = table[gather_index(index[l], table.len())];
    }
}

/// Run `code` over one batch whose inputs are already in `scratch` (globals
/// filled and the valid mask set).
pub fn run<R: Real, const LANES: usize>(
    code: &Code,
    s: &mut Scratch<R, LANES>,
) -> Result<(), RuntimeError> {
    // One batch holds one sample per lane: the work budget starts afresh
    // (cleared only after a batch that charged it: most programs have no
    // loops, and a cheap texture's batch is not much longer than this).
    if s.work_charged {
        s.work = [0; LANES];
        s.work_charged = false;
    }
    let mut pc = 0usize;
    let instructions = &code.instructions;
    while pc < instructions.len() {
        let inst = instructions[pc];
        pc += 1;
        match inst {
            Inst::AddF { dst, a, b } => lanes2!(s.f, dst, a, b, |x, y| x + y),
            Inst::SubF { dst, a, b } => lanes2!(s.f, dst, a, b, |x, y| x - y),
            Inst::MulF { dst, a, b } => lanes2!(s.f, dst, a, b, |x, y| x * y),
            Inst::DivF { dst, a, b } => {
                lanes2!(s.f, dst, a, b, |x, y| if y == R::ZERO {
                    R::ZERO
                } else {
                    x / y
                })
            }
            Inst::NegF { dst, a } => with_sources(
                &mut s.f[..],
                dst as usize,
                [a as usize],
                #[inline(always)]
                |d, [a]| {
                    for l in 0..LANES {
                        d[l] = -a[l];
                    }
                },
            ),
            Inst::AddI { dst, a, b } => lanes2!(s.i, dst, a, b, |x, y| x.wrapping_add(y)),
            Inst::SubI { dst, a, b } => lanes2!(s.i, dst, a, b, |x, y| x.wrapping_sub(y)),
            Inst::MulI { dst, a, b } => lanes2!(s.i, dst, a, b, |x, y| x.wrapping_mul(y)),
            Inst::DivI { dst, a, b } => {
                lanes2!(s.i, dst, a, b, |x, y| div_int(x, y))
            }
            Inst::RemI { dst, a, b } => {
                lanes2!(s.i, dst, a, b, |x, y| rem_int(x, y))
            }
            Inst::NegI { dst, a } => {
                let a = s.i[a as usize];
                let d = &mut s.i[dst as usize];
                for l in 0..LANES {
                    d[l] = a[l].wrapping_neg();
                }
            }
            Inst::AndI { dst, a, b } => lanes2!(s.i, dst, a, b, |x, y| x & y),
            Inst::OrI { dst, a, b } => lanes2!(s.i, dst, a, b, |x, y| x | y),
            Inst::XorI { dst, a, b } => lanes2!(s.i, dst, a, b, |x, y| x ^ y),
            Inst::ShlI { dst, a, b } => lanes2!(s.i, dst, a, b, |x, y| shift_left(x, y)),
            Inst::ShrI { dst, a, b } => lanes2!(s.i, dst, a, b, |x, y| shift_right(x, y)),
            Inst::NotI { dst, a } => {
                let a = s.i[a as usize];
                let d = &mut s.i[dst as usize];
                for l in 0..LANES {
                    d[l] = !a[l];
                }
            }
            Inst::LtF { dst, a, b } => compare!(s, f, dst, a, b, |x, y| x < y),
            Inst::LeF { dst, a, b } => compare!(s, f, dst, a, b, |x, y| x <= y),
            Inst::EqF { dst, a, b } => compare!(s, f, dst, a, b, |x, y| x == y),
            Inst::NeF { dst, a, b } => compare!(s, f, dst, a, b, |x, y| x != y),
            Inst::LtI { dst, a, b } => compare!(s, i, dst, a, b, |x, y| x < y),
            Inst::LeI { dst, a, b } => compare!(s, i, dst, a, b, |x, y| x <= y),
            Inst::EqI { dst, a, b } => compare!(s, i, dst, a, b, |x, y| x == y),
            Inst::NeI { dst, a, b } => compare!(s, i, dst, a, b, |x, y| x != y),
            Inst::AndB { dst, a, b } => lanes2!(s.b, dst, a, b, |x, y| x & y),
            Inst::AndNotB { dst, a, b } => lanes2!(s.b, dst, a, b, |x, y| x & !y),
            Inst::OrB { dst, a, b } => lanes2!(s.b, dst, a, b, |x, y| x | y),
            Inst::EqB { dst, a, b } => lanes2!(s.b, dst, a, b, |x, y| x == y),
            Inst::NeB { dst, a, b } => lanes2!(s.b, dst, a, b, |x, y| x != y),
            Inst::NotB { dst, a } => {
                let a = s.b[a as usize];
                let d = &mut s.b[dst as usize];
                for l in 0..LANES {
                    d[l] = !a[l];
                }
            }
            Inst::IntToFloat { dst, a } => {
                let a = s.i[a as usize];
                let d = &mut s.f[dst as usize];
                for l in 0..LANES {
                    d[l] = R::from_i32(a[l]);
                }
            }
            Inst::FloatToInt { dst, a } => {
                let a = s.f[a as usize];
                let d = &mut s.i[dst as usize];
                for l in 0..LANES {
                    d[l] = a[l].to_i32_saturating();
                }
            }
            Inst::SelectF { dst, cond, a, b } => {
                let c = &s.b[cond as usize];
                with_sources(
                    &mut s.f[..],
                    dst as usize,
                    [a as usize, b as usize],
                    #[inline(always)]
                    |d, [a, b]| {
                        for l in 0..LANES {
                            d[l] = if c[l] { a[l] } else { b[l] };
                        }
                    },
                )
            }
            Inst::SelectI { dst, cond, a, b } => {
                let c = s.b[cond as usize];
                let (a, b) = (s.i[a as usize], s.i[b as usize]);
                let d = &mut s.i[dst as usize];
                for l in 0..LANES {
                    d[l] = if c[l] { a[l] } else { b[l] };
                }
            }
            Inst::SelectB { dst, cond, a, b } => {
                let c = s.b[cond as usize];
                let (a, b) = (s.b[a as usize], s.b[b as usize]);
                let d = &mut s.b[dst as usize];
                for l in 0..LANES {
                    d[l] = if c[l] { a[l] } else { b[l] };
                }
            }
            Inst::MovF { dst, src } => s.f[dst as usize] = s.f[src as usize],
            Inst::MovI { dst, src } => s.i[dst as usize] = s.i[src as usize],
            Inst::MovB { dst, src } => s.b[dst as usize] = s.b[src as usize],
            Inst::MovFMasked { dst, src, mask } => {
                let (m, src) = (s.b[mask as usize], s.f[src as usize]);
                let d = &mut s.f[dst as usize];
                for l in 0..LANES {
                    if m[l] {
                        d[l] = src[l];
                    }
                }
            }
            Inst::MovIMasked { dst, src, mask } => {
                let (m, src) = (s.b[mask as usize], s.i[src as usize]);
                let d = &mut s.i[dst as usize];
                for l in 0..LANES {
                    if m[l] {
                        d[l] = src[l];
                    }
                }
            }
            Inst::MovBMasked { dst, src, mask } => {
                let (m, src) = (s.b[mask as usize], s.b[src as usize]);
                let d = &mut s.b[dst as usize];
                for l in 0..LANES {
                    if m[l] {
                        d[l] = src[l];
                    }
                }
            }
            // The intrinsic is matched once per batch, not once per lane:
            // each arm below is a lane loop over `eval_intrinsic` with a
            // literal intrinsic, which inlines to that one formula (the
            // same definition, so the same bits) and vectorises where the
            // formula does.
            Inst::Math1 { f, dst, a } => with_sources(
                &mut s.f[..],
                dst as usize,
                [a as usize],
                #[inline(always)]
                |d, [a]| {
                    dispatch_intrinsic!(
                        f,
                        [
                            Sin, Cos, Tan, Asin, Acos, Atan, Sqrt, Exp, Log, Log2, Abs, Floor,
                            Ceil, Fract, Sign
                        ],
                        |g| for l in 0..LANES {
                            d[l] = eval_intrinsic(g, &[a[l]]);
                        }
                    )
                },
            ),
            Inst::Math2 { f, dst, a, b } => with_sources(
                &mut s.f[..],
                dst as usize,
                [a as usize, b as usize],
                #[inline(always)]
                |d, [a, b]| {
                    dispatch_intrinsic!(f, [Atan2, Pow, Mod, Fmod, Min, Max, Step], |g| for l in
                        0..LANES
                    {
                        d[l] = eval_intrinsic(g, &[a[l], b[l]]);
                    })
                },
            ),
            Inst::Math3 { f, dst, a, b, c } => {
                let sources = [a as usize, b as usize, c as usize];
                with_sources(
                    &mut s.f[..],
                    dst as usize,
                    sources,
                    #[inline(always)]
                    |d, [a, b, c]| {
                        dispatch_intrinsic!(f, [Clamp, Mix, Smoothstep], |g| for l in 0..LANES {
                            d[l] = eval_intrinsic(g, &[a[l], b[l], c[l]]);
                        })
                    },
                )
            }
            // The arguments are borrowed in place (`with_sources`): copying
            // the four registers of a band-limited turbulence was ≈ 20
            // instructions a sample of `memcpy` on the marble slice.
            Inst::Noise3 { dst, x, y, z } => with_sources(
                &mut s.f[..],
                dst as usize,
                [x as usize, y as usize, z as usize],
                #[inline(always)]
                |d, [x, y, z]| noise::improved_noise3_batch(x, y, z, d),
            ),
            Inst::Turbulence3 {
                dst,
                x,
                y,
                z,
                octaves,
            } => with_sources(
                &mut s.f[..],
                dst as usize,
                [x as usize, y as usize, z as usize],
                #[inline(always)]
                |d, [x, y, z]| noise_calls::turbulence3_batch(x, y, z, octaves, d),
            ),
            Inst::Turbulence3Band {
                dst,
                x,
                y,
                z,
                footprint,
                max_octaves,
            } => with_sources(
                &mut s.f[..],
                dst as usize,
                [x as usize, y as usize, z as usize, footprint as usize],
                #[inline(always)]
                |d, [x, y, z, footprint]| {
                    noise_calls::turbulence3_band_batch(x, y, z, footprint, max_octaves, d)
                },
            ),
            Inst::CallN {
                f,
                dst,
                first,
                count,
            } => {
                let registers = &code.arguments[first as usize..(first + count) as usize];
                for l in 0..LANES {
                    for (slot, &reg) in registers.iter().enumerate() {
                        s.arguments[slot] = s.f[reg as usize][l];
                    }
                    s.f[dst as usize][l] = eval_intrinsic(f, &s.arguments[..count as usize]);
                }
            }
            Inst::SplineConst {
                f,
                dst,
                t,
                first,
                count,
            } => {
                let knots = &s.knots[first as usize..(first + count) as usize];
                let t = s.f[t as usize];
                let d = &mut s.f[dst as usize];
                // The knots are constants here, so the batch forms (vector
                // kernels, bit for bit the scalar functions) apply.
                match f {
                    Intrinsic::SplineLinear { .. } => noise::spline_linear_batch(&t, knots, d),
                    _ => noise::spline_catmull_rom_batch(&t, knots, d),
                }
            }
            Inst::GatherF {
                dst,
                index,
                first,
                count,
            } => {
                let table = &s.float_table[first as usize..(first + count) as usize];
                gather_lanes(table, &s.i[index as usize], &mut s.f[dst as usize]);
            }
            Inst::GatherI {
                dst,
                index,
                first,
                count,
            } => {
                let table = &code.int_table[first as usize..(first + count) as usize];
                let index = s.i[index as usize];
                gather_lanes(table, &index, &mut s.i[dst as usize]);
            }
            Inst::NoiseBatch {
                f,
                dst,
                first,
                count,
            } => {
                let registers = &code.arguments[first as usize..(first + count) as usize];
                let staged = stage_arguments(&s.f, registers);
                let slices: [&[R]; MAX_NOISE_BATCH_ARGUMENTS] =
                    std::array::from_fn(|slot| &staged[slot][..]);
                let (args, out) = (&slices[..registers.len()], &mut s.f[dst as usize]);
                if f.is_pattern() {
                    pattern_calls::pattern_intrinsic_batch(f, args, out);
                } else {
                    noise_calls::basis_intrinsic_batch(f, args, out);
                }
            }
            Inst::SplitNoise {
                f,
                dst,
                first,
                count,
                origin,
            } => {
                let registers = &code.arguments[first as usize..(first + count) as usize];
                let staged = stage_arguments(&s.f, registers);
                let slices: [&[R]; MAX_NOISE_BATCH_ARGUMENTS] =
                    std::array::from_fn(|slot| &staged[slot][..]);
                noise_calls::split_intrinsic_batch(
                    f,
                    &s.origins[origin as usize],
                    &slices[..registers.len()],
                    &mut s.f[dst as usize],
                );
            }
            Inst::ValueAndPartials {
                kernel,
                value,
                partials,
                first,
                count,
            } => {
                use super::bytecode::NO_REGISTER;
                let registers = &code.arguments[first as usize..(first + count) as usize];
                for l in 0..LANES {
                    for (slot, &reg) in registers.iter().enumerate() {
                        s.arguments[slot] = s.f[reg as usize][l];
                    }
                    let (v, g) =
                        noise_calls::value_and_partials(kernel, &s.arguments[..count as usize]);
                    if value != NO_REGISTER {
                        s.f[value as usize][l] = v;
                    }
                    for (k, &reg) in partials.iter().enumerate() {
                        if reg != NO_REGISTER {
                            s.f[reg as usize][l] = g[k];
                        }
                    }
                }
            }
            Inst::Jump { target } => pc = target as usize,
            Inst::BranchIfNone { mask, target } => {
                if !s.b[mask as usize].iter().any(|&m| m) {
                    pc = target as usize;
                }
            }
            Inst::LoopGuard {
                start,
                end,
                mask,
                weight,
            } => {
                s.work_charged = true;
                let (start, end, m) = (s.i[start as usize], s.i[end as usize], s.b[mask as usize]);
                for l in 0..LANES {
                    if !m[l] {
                        continue;
                    }
                    let trips = end[l] as i64 - start[l] as i64;
                    let message = if trips > MAX_LOOP_TRIPS {
                        format!(
                            "loop would run {trips} times, more than the maximum of {MAX_LOOP_TRIPS}"
                        )
                    } else if !charge_loop(&mut s.work[l], trips, weight as u64) {
                        over_work_budget_message()
                    } else {
                        continue;
                    };
                    return Err(RuntimeError {
                        message,
                        span: code.spans[pc - 1],
                    });
                }
            }
        }
        if s.trace {
            trace_line(code, pc - 1, s);
        }
    }
    Ok(())
}

fn trace_line<R: Real, const LANES: usize>(code: &Code, pc: usize, s: &Scratch<R, LANES>) {
    let text = super::disasm::instruction_text(code, pc);
    match code.instructions[pc].float_dst() {
        Some(dst) => eprintln!(
            "trace {pc:5}: {text:<48} ; lane0 = {:?}",
            s.f[dst as usize][0]
        ),
        None => eprintln!("trace {pc:5}: {text}"),
    }
}
