//! The instruction set: ONE enum, each variant documented by its equation.
//!
//! Registers are typed by file: `f` (floats, `[R; LANES]` each), `i`
//! (`[i32; LANES]`) and `b` (`[bool; LANES]`, also used for lane masks).
//! Every instruction runs over all lanes of the batch; lane masks only guard
//! writes to mutable variables (`Mov*Masked`) and decide whether a branch
//! or loop body runs at all (`BranchIfNone`). Operations on lanes a mask
//! excludes compute throwaway values, which is safe because every operation
//! is total (see `lanes::semantics` and `ir::fold` for the rules).

use crate::lanes::{GradientKernel, Intrinsic};

/// A register slot of [`Inst::ValueAndPartials`] that is not written.
pub const NO_REGISTER: FReg = u32::MAX;

/// A float register index.
pub type FReg = u32;
/// An int register index.
pub type IReg = u32;
/// A bool / mask register index.
pub type BReg = u32;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Inst {
    /// `dst = a + b`
    AddF { dst: FReg, a: FReg, b: FReg },
    /// `dst = a - b`
    SubF { dst: FReg, a: FReg, b: FReg },
    /// `dst = a * b`
    MulF { dst: FReg, a: FReg, b: FReg },
    /// `dst = if b == 0 { 0 } else { a / b }`
    DivF { dst: FReg, a: FReg, b: FReg },
    /// `dst = -a`
    NegF { dst: FReg, a: FReg },
    /// `dst = a + b` (wrapping)
    AddI { dst: IReg, a: IReg, b: IReg },
    /// `dst = a - b` (wrapping)
    SubI { dst: IReg, a: IReg, b: IReg },
    /// `dst = a * b` (wrapping)
    MulI { dst: IReg, a: IReg, b: IReg },
    /// `dst = if b == 0 { 0 } else { a / b }` (truncating, wrapping)
    DivI { dst: IReg, a: IReg, b: IReg },
    /// `dst = if b == 0 { 0 } else { a % b }` (wrapping)
    RemI { dst: IReg, a: IReg, b: IReg },
    /// `dst = -a` (wrapping)
    NegI { dst: IReg, a: IReg },
    /// `dst = a & b`
    AndI { dst: IReg, a: IReg, b: IReg },
    /// `dst = a | b`
    OrI { dst: IReg, a: IReg, b: IReg },
    /// `dst = a ^ b`
    XorI { dst: IReg, a: IReg, b: IReg },
    /// `dst = a << (b mod 32)`
    ShlI { dst: IReg, a: IReg, b: IReg },
    /// `dst = a >> (b mod 32)` (arithmetic)
    ShrI { dst: IReg, a: IReg, b: IReg },
    /// `dst = ~a`
    NotI { dst: IReg, a: IReg },
    /// `dst = a < b` (floats)
    LtF { dst: BReg, a: FReg, b: FReg },
    /// `dst = a <= b` (floats)
    LeF { dst: BReg, a: FReg, b: FReg },
    /// `dst = a == b` (floats)
    EqF { dst: BReg, a: FReg, b: FReg },
    /// `dst = a != b` (floats)
    NeF { dst: BReg, a: FReg, b: FReg },
    /// `dst = a < b` (ints)
    LtI { dst: BReg, a: IReg, b: IReg },
    /// `dst = a <= b` (ints)
    LeI { dst: BReg, a: IReg, b: IReg },
    /// `dst = a == b` (ints)
    EqI { dst: BReg, a: IReg, b: IReg },
    /// `dst = a != b` (ints)
    NeI { dst: BReg, a: IReg, b: IReg },
    /// `dst = a && b`
    AndB { dst: BReg, a: BReg, b: BReg },
    /// `dst = a && !b` (the else-mask of an `if`)
    AndNotB { dst: BReg, a: BReg, b: BReg },
    /// `dst = a || b`
    OrB { dst: BReg, a: BReg, b: BReg },
    /// `dst = a == b` (bools)
    EqB { dst: BReg, a: BReg, b: BReg },
    /// `dst = a != b` (bools)
    NeB { dst: BReg, a: BReg, b: BReg },
    /// `dst = !a`
    NotB { dst: BReg, a: BReg },
    /// `dst = a as float`
    IntToFloat { dst: FReg, a: IReg },
    /// `dst = a as int` (truncating, saturating, NaN → 0)
    FloatToInt { dst: IReg, a: FReg },
    /// `dst = if cond { a } else { b }` (floats)
    SelectF {
        dst: FReg,
        cond: BReg,
        a: FReg,
        b: FReg,
    },
    /// `dst = if cond { a } else { b }` (ints)
    SelectI {
        dst: IReg,
        cond: BReg,
        a: IReg,
        b: IReg,
    },
    /// `dst = if cond { a } else { b }` (bools)
    SelectB {
        dst: BReg,
        cond: BReg,
        a: BReg,
        b: BReg,
    },
    /// `dst = src` (floats)
    MovF { dst: FReg, src: FReg },
    /// `dst = src` (ints)
    MovI { dst: IReg, src: IReg },
    /// `dst = src` (bools)
    MovB { dst: BReg, src: BReg },
    /// `dst = if mask { src } else { dst }` (floats)
    MovFMasked { dst: FReg, src: FReg, mask: BReg },
    /// `dst = if mask { src } else { dst }` (ints)
    MovIMasked { dst: IReg, src: IReg, mask: BReg },
    /// `dst = if mask { src } else { dst }` (bools)
    MovBMasked { dst: BReg, src: BReg, mask: BReg },
    /// `dst = f(a)`, lane by lane, `f` a one-argument intrinsic.
    Math1 { f: Intrinsic, dst: FReg, a: FReg },
    /// `dst = f(a, b)`, lane by lane.
    Math2 {
        f: Intrinsic,
        dst: FReg,
        a: FReg,
        b: FReg,
    },
    /// `dst = f(a, b, c)`, lane by lane.
    Math3 {
        f: Intrinsic,
        dst: FReg,
        a: FReg,
        b: FReg,
        c: FReg,
    },
    /// `dst = noise3(x, y, z)` over the whole batch at once.
    Noise3 {
        dst: FReg,
        x: FReg,
        y: FReg,
        z: FReg,
    },
    /// `dst = turbulence3(x, y, z, octaves)` over the whole batch at once.
    Turbulence3 {
        dst: FReg,
        x: FReg,
        y: FReg,
        z: FReg,
        octaves: u32,
    },
    /// `dst = turbulence3_band(x, y, z, footprint, max_octaves)`, batch-wide.
    Turbulence3Band {
        dst: FReg,
        x: FReg,
        y: FReg,
        z: FReg,
        footprint: FReg,
        max_octaves: u32,
    },
    /// `dst = f(args[first..first + count])`, lane by lane: any intrinsic
    /// (4D noise, splines, ...), its arguments listed in `Code::arguments`.
    CallN {
        f: Intrinsic,
        dst: FReg,
        first: u32,
        count: u32,
    },
    /// `dst = f(t, knots[first..first + count])`, `f` a spline
    /// (`Spline` or `SplineLinear`) whose knots are all constants: they are
    /// stored once in `Code::knots` (converted to the lane type once per
    /// scratch), so a batch runs one tight loop over lanes with no per-lane
    /// argument staging. Same arithmetic as `CallN` on the same knots.
    SplineConst {
        f: Intrinsic,
        dst: FReg,
        t: FReg,
        first: u32,
        count: u32,
    },
    /// `dst = float_table[first + gather_index(index, count)]`: a lane of a
    /// constant array read at an int index, clamped into the table
    /// (`ir::gather_index`); the table is stored once in `Code::float_table`
    /// (converted to the lane type once per scratch).
    GatherF {
        dst: FReg,
        index: IReg,
        first: u32,
        count: u32,
    },
    /// `dst = int_table[first + gather_index(index, count)]` (ints).
    GatherI {
        dst: IReg,
        index: IReg,
        first: u32,
        count: u32,
    },
    /// `dst = f(args[first..first + count])` over the whole batch at once,
    /// `f` a basis-noise intrinsic (`Intrinsic::is_basis_noise`, from the
    /// noise quality pass) or a cellular one (`Intrinsic::is_pattern`):
    /// one call of the noise library's batch form,
    /// arguments listed in `Code::arguments`.
    NoiseBatch {
        f: Intrinsic,
        dst: FReg,
        first: u32,
        count: u32,
    },
    /// `dst = f(origin + args[first..first + count])` over the whole batch,
    /// `f` a noise intrinsic: its coordinates are the lanes' offsets from
    /// the batch's origin in slot `origin` (`Code::split_rows`), and the
    /// noise library's split form takes the lattice cell from that exact
    /// origin (`ir::split`, `noise::split`). Only in the code for batches
    /// with a non-zero origin.
    SplitNoise {
        f: Intrinsic,
        dst: FReg,
        first: u32,
        count: u32,
        origin: u32,
    },
    /// `value = f(args)`, `partials[k] = ∂f/∂args[k]` for
    /// `f = kernel.intrinsic()`, the arguments listed in `Code::arguments`:
    /// one pass of `noise::analytic_gradient` per lane fills all of them
    /// (the emitter fuses a value call and the `Partial` calls that
    /// automatic differentiation placed right after it). Slots equal to
    /// [`NO_REGISTER`] are not written.
    ValueAndPartials {
        kernel: GradientKernel,
        value: FReg,
        partials: [FReg; 4],
        first: u32,
        count: u32,
    },
    /// `pc = target`
    Jump { target: u32 },
    /// `if !any(mask) { pc = target }`: skip a body no lane takes.
    BranchIfNone { mask: BReg, target: u32 },
    /// Runtime error (with this instruction's span) if any lane of `mask`
    /// has `end - start > MAX_LOOP_TRIPS`, or goes over the per-sample work
    /// budget once charged `(end - start) × weight` (`check::size`).
    LoopGuard {
        start: IReg,
        end: IReg,
        mask: BReg,
        weight: u32,
    },
}

impl Inst {
    /// The float register this instruction writes, if any (for tracing).
    pub fn float_dst(&self) -> Option<FReg> {
        use Inst::*;
        match *self {
            AddF { dst, .. }
            | SubF { dst, .. }
            | MulF { dst, .. }
            | DivF { dst, .. }
            | NegF { dst, .. }
            | IntToFloat { dst, .. }
            | SelectF { dst, .. }
            | MovF { dst, .. }
            | MovFMasked { dst, .. }
            | Math1 { dst, .. }
            | Math2 { dst, .. }
            | Math3 { dst, .. }
            | Noise3 { dst, .. }
            | Turbulence3 { dst, .. }
            | Turbulence3Band { dst, .. }
            | CallN { dst, .. }
            | SplineConst { dst, .. }
            | GatherF { dst, .. }
            | NoiseBatch { dst, .. }
            | SplitNoise { dst, .. } => Some(dst),
            ValueAndPartials {
                value, partials, ..
            } => [value, partials[0], partials[1], partials[2], partials[3]]
                .into_iter()
                .find(|&r| r != NO_REGISTER),
            _ => None,
        }
    }
}
