//! The emitter: IR [`Function`] → bytecode [`Code`].
//!
//! Register allocation is one register per IR value (the programs are small:
//! a few hundred values, so a batch of registers stays in L1/L2). Constants
//! and parameters live in registers filled once per scratch, globals in
//! registers filled once per batch, so neither costs an instruction per
//! batch. SSA copies are register aliases.
//!
//! Masks are static: the emitter knows at every point which mask register
//! guards the current region (the `valid` lanes at the top level, then
//! `parent && cond` in a then-body, `parent && !cond` in an else-body, and
//! the shrinking loop mask in a loop body), so writes to mutable variables
//! become `Mov*Masked` with that register and no mask stack exists at run
//! time.

use std::collections::HashMap;
use std::sync::Arc;

use super::bytecode::{BReg, FReg, IReg, Inst};
use crate::ir::{
    BinaryOp, Constant, Function, GlobalLane, Op, ScalarType, SourceSpan, Stmt, StmtKind, UnaryOp,
    ValueId,
};
use crate::lanes::{GradientKernel, Intrinsic};

/// A typed register.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Reg {
    F(FReg),
    I(IReg),
    B(BReg),
}

/// One output of the program and the registers holding its lanes.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputLayout {
    pub name: String,
    pub type_name: String,
    pub lanes: Vec<Reg>,
}

/// Emitted bytecode and everything the VM needs to run it.
#[derive(Clone, Debug, PartialEq)]
pub struct Code {
    pub instructions: Vec<Inst>,
    /// `spans[pc]` is the source span of `instructions[pc]`.
    pub spans: Vec<SourceSpan>,
    /// Argument registers of `CallN` instructions.
    pub arguments: Vec<FReg>,
    /// Constant knot values of `SplineConst` instructions (f64, converted
    /// to the lane type once per scratch like every other constant).
    pub knots: Vec<f64>,
    /// The tables of `GatherF` (f64, converted to the lane type once per
    /// scratch) and `GatherI` instructions.
    pub float_table: Vec<f64>,
    pub int_table: Vec<i32>,
    pub float_registers: u32,
    pub int_registers: u32,
    pub bool_registers: u32,
    /// Registers filled once per scratch with a constant (parameter values
    /// included, after binding).
    pub constants: Vec<(Reg, Constant)>,
    /// `globals[lane]` is the float register holding that global, if read.
    pub globals: [Option<FReg>; GlobalLane::COUNT],
    /// The mask register of lanes that hold real samples (the batch tail
    /// beyond the sample count is false).
    pub valid_mask: BReg,
    pub outputs: Vec<OutputLayout>,
    /// Per [`Inst::SplitNoise`] origin slot, the rows (coefficients on P)
    /// of its coordinates x, y, z, t (`ir::split`): the slot's origin is
    /// `row · O` for the batch's origin O. Empty in plain code.
    pub split_rows: Vec<[[f64; 3]; 4]>,
}

struct Emitter<'a> {
    function: &'a Function,
    code: Code,
    registers: HashMap<ValueId, Reg>,
    /// `(parameter, lane)` → register, for parameters not bound as constants.
    param_values: Vec<Vec<Constant>>,
    /// Float registers holding a literal constant (`Op::Const`) and never
    /// written: what `SplineConst` may fold into its knot table.
    float_constants: HashMap<FReg, f64>,
    span: SourceSpan,
    /// The calls to emit as [`Inst::SplitNoise`], with their origin slot.
    split_calls: HashMap<ValueId, u32>,
    /// The value whose definition is being emitted.
    defining: Option<ValueId>,
    /// Where each gathered table (by the address of its shared list) starts
    /// in `Code::float_table` or `Code::int_table`: stored once however
    /// many reads it has.
    tables: HashMap<usize, u32>,
}

/// Emit `function`. Unbound parameters (`Op::Param`) take the values in
/// `param_values` (one list of lanes per parameter, normally the defaults),
/// filled into their registers once per scratch.
pub fn emit(function: &Function, param_values: &[Vec<Constant>]) -> Code {
    emit_with_split_calls(function, param_values, &[])
}

/// [`emit`], with the noise calls of `split_calls` (`ir::split`) emitted as
/// [`Inst::SplitNoise`]: the code a batch with a non-zero origin runs.
pub fn emit_with_split_calls(
    function: &Function,
    param_values: &[Vec<Constant>],
    split_calls: &[crate::ir::split::SplitCall],
) -> Code {
    let mut emitter = Emitter {
        function,
        code: Code {
            instructions: Vec::new(),
            spans: Vec::new(),
            arguments: Vec::new(),
            knots: Vec::new(),
            float_table: Vec::new(),
            int_table: Vec::new(),
            float_registers: 0,
            int_registers: 0,
            bool_registers: 0,
            constants: Vec::new(),
            globals: [None; GlobalLane::COUNT],
            valid_mask: 0,
            outputs: Vec::new(),
            split_rows: split_calls.iter().map(|call| call.rows).collect(),
        },
        registers: HashMap::new(),
        param_values: param_values.to_vec(),
        float_constants: HashMap::new(),
        span: SourceSpan::default(),
        split_calls: split_calls
            .iter()
            .enumerate()
            .map(|(slot, call)| (call.call, slot as u32))
            .collect(),
        defining: None,
        tables: HashMap::new(),
    };
    emitter.code.valid_mask = emitter.new_b();
    let valid = emitter.code.valid_mask;
    emitter.region(&function.body, valid, true);
    for output in &function.outputs {
        let lanes = output
            .lanes
            .iter()
            .map(|&lane| emitter.register_of(lane))
            .collect();
        emitter.code.outputs.push(OutputLayout {
            name: output.name.clone(),
            type_name: output.type_name.clone(),
            lanes,
        });
    }
    emitter.code
}

impl Emitter<'_> {
    fn new_f(&mut self) -> FReg {
        self.code.float_registers += 1;
        self.code.float_registers - 1
    }
    fn new_i(&mut self) -> IReg {
        self.code.int_registers += 1;
        self.code.int_registers - 1
    }
    fn new_b(&mut self) -> BReg {
        self.code.bool_registers += 1;
        self.code.bool_registers - 1
    }
    fn new_reg(&mut self, ty: ScalarType) -> Reg {
        match ty {
            ScalarType::Float => Reg::F(self.new_f()),
            ScalarType::Int => Reg::I(self.new_i()),
            ScalarType::Bool => Reg::B(self.new_b()),
        }
    }

    fn push(&mut self, inst: Inst) -> usize {
        self.code.instructions.push(inst);
        self.code.spans.push(self.span);
        self.code.instructions.len() - 1
    }

    fn constant_register(&mut self, constant: Constant) -> Reg {
        let reg = self.new_reg(constant.ty());
        self.code.constants.push((reg, constant));
        reg
    }

    /// The register of a value, allocating one for a mutable variable seen
    /// for the first time (an unassigned variable reads as 0 / false).
    fn register_of(&mut self, value: ValueId) -> Reg {
        if let Some(&reg) = self.registers.get(&value) {
            return reg;
        }
        let ty = self.function.ty(value);
        let reg = if self.function.is_mutable(value) {
            let zero = match ty {
                ScalarType::Float => Constant::Float(0.0),
                ScalarType::Int => Constant::Int(0),
                ScalarType::Bool => Constant::Bool(false),
            };
            self.constant_register(zero)
        } else {
            // An SSA value read before it was emitted: only possible for
            // outputs of values DCE kept but are defined in a branch, which
            // validation rules out. Give it a zero register defensively.
            self.new_reg(ty)
        };
        self.registers.insert(value, reg);
        reg
    }

    fn float_reg(&mut self, value: ValueId) -> FReg {
        match self.register_of(value) {
            Reg::F(r) => r,
            other => panic!("ill-typed IR: {value:?} is {other:?}, expected float"),
        }
    }
    fn int_reg(&mut self, value: ValueId) -> IReg {
        match self.register_of(value) {
            Reg::I(r) => r,
            other => panic!("ill-typed IR: {value:?} is {other:?}, expected int"),
        }
    }
    fn bool_reg(&mut self, value: ValueId) -> BReg {
        match self.register_of(value) {
            Reg::B(r) => r,
            other => panic!("ill-typed IR: {value:?} is {other:?}, expected bool"),
        }
    }

    fn mov(&mut self, dst: Reg, src: Reg, mask: Option<BReg>) {
        let inst = match (dst, src, mask) {
            (Reg::F(dst), Reg::F(src), None) => Inst::MovF { dst, src },
            (Reg::I(dst), Reg::I(src), None) => Inst::MovI { dst, src },
            (Reg::B(dst), Reg::B(src), None) => Inst::MovB { dst, src },
            (Reg::F(dst), Reg::F(src), Some(mask)) => Inst::MovFMasked { dst, src, mask },
            (Reg::I(dst), Reg::I(src), Some(mask)) => Inst::MovIMasked { dst, src, mask },
            (Reg::B(dst), Reg::B(src), Some(mask)) => Inst::MovBMasked { dst, src, mask },
            _ => panic!("ill-typed move {dst:?} <- {src:?}"),
        };
        self.push(inst);
    }

    /// A register already holding the value of `op` without an instruction
    /// (constants, globals, parameters, copies), if there is one.
    fn existing_register(&mut self, op: &Op) -> Option<Reg> {
        match op {
            Op::Const(constant) => {
                let reg = self.constant_register(*constant);
                if let (Reg::F(r), Constant::Float(x)) = (reg, *constant) {
                    self.float_constants.insert(r, x);
                }
                Some(reg)
            }
            Op::Global(lane) => {
                let slot = lane.index();
                let reg = match self.code.globals[slot] {
                    Some(reg) => reg,
                    None => {
                        let reg = self.new_f();
                        self.code.globals[slot] = Some(reg);
                        reg
                    }
                };
                Some(Reg::F(reg))
            }
            Op::Param { param, lane } => {
                let constant = self
                    .param_values
                    .get(*param as usize)
                    .and_then(|lanes| lanes.get(*lane as usize))
                    .copied()
                    .unwrap_or(Constant::Float(0.0));
                Some(self.constant_register(constant))
            }
            Op::Copy(src) => Some(self.register_of(*src)),
            _ => None,
        }
    }

    fn region(&mut self, body: &[Stmt], mask: BReg, top_level: bool) {
        let mut index = 0;
        while index < body.len() {
            let stmt = &body[index];
            index += 1;
            self.span = stmt.span;
            if let Some(consumed) = self.fused_value_and_partials(&body[index - 1..]) {
                index += consumed - 1;
                continue;
            }
            match &stmt.kind {
                StmtKind::Def { dst, op } => self.def(*dst, op, mask, top_level),
                StmtKind::If {
                    cond,
                    then_body,
                    else_body,
                } => {
                    let cond = self.bool_reg(*cond);
                    // Both masks before either body runs: a body may assign
                    // the variable the condition was read from.
                    let then_mask = self.new_b();
                    self.push(Inst::AndB {
                        dst: then_mask,
                        a: mask,
                        b: cond,
                    });
                    let else_mask = self.new_b();
                    if !else_body.is_empty() {
                        self.push(Inst::AndNotB {
                            dst: else_mask,
                            a: mask,
                            b: cond,
                        });
                    }
                    let skip_then = self.push(Inst::BranchIfNone {
                        mask: then_mask,
                        target: 0,
                    });
                    self.region(then_body, then_mask, false);
                    self.patch(skip_then);
                    if !else_body.is_empty() {
                        self.span = stmt.span;
                        let skip_else = self.push(Inst::BranchIfNone {
                            mask: else_mask,
                            target: 0,
                        });
                        self.region(else_body, else_mask, false);
                        self.patch(skip_else);
                    }
                }
                StmtKind::For {
                    counter,
                    start,
                    end,
                    weight,
                    body,
                } => {
                    let counter = self.int_reg(*counter);
                    let start = self.int_reg(*start);
                    let end = self.int_reg(*end);
                    self.push(Inst::LoopGuard {
                        start,
                        end,
                        mask,
                        // The compile budget keeps a body's size far below u32::MAX.
                        weight: u32::try_from(*weight).unwrap_or(u32::MAX),
                    });
                    self.push(Inst::MovIMasked {
                        dst: counter,
                        src: start,
                        mask,
                    });
                    let loop_mask = self.new_b();
                    self.push(Inst::MovB {
                        dst: loop_mask,
                        src: mask,
                    });
                    let in_range = self.new_b();
                    let head = self.code.instructions.len() as u32;
                    self.push(Inst::LtI {
                        dst: in_range,
                        a: counter,
                        b: end,
                    });
                    self.push(Inst::AndB {
                        dst: loop_mask,
                        a: loop_mask,
                        b: in_range,
                    });
                    let exit = self.push(Inst::BranchIfNone {
                        mask: loop_mask,
                        target: 0,
                    });
                    self.region(body, loop_mask, false);
                    self.span = stmt.span;
                    let Reg::I(one) = self.constant_register(Constant::Int(1)) else {
                        unreachable!("int constant")
                    };
                    let next = self.new_i();
                    self.push(Inst::AddI {
                        dst: next,
                        a: counter,
                        b: one,
                    });
                    self.push(Inst::MovIMasked {
                        dst: counter,
                        src: next,
                        mask: loop_mask,
                    });
                    self.push(Inst::Jump { target: head });
                    self.patch(exit);
                }
            }
        }
    }

    /// Fuse a run of SSA definitions at the start of `stmts` — a value
    /// call `f(args)` with a gradient kernel and/or `Partial { of: f }`
    /// calls on the same arguments, as `ir::autodiff` emits them — into one
    /// [`Inst::ValueAndPartials`] (one lattice pass instead of one per
    /// partial). Returns how many statements it consumed, or `None` when
    /// the run holds no partial (a plain call is emitted as usual).
    fn fused_value_and_partials(&mut self, stmts: &[Stmt]) -> Option<usize> {
        let call_of = |stmt: &Stmt| match &stmt.kind {
            StmtKind::Def {
                dst,
                op: Op::Call(intrinsic, args),
            } if !self.function.is_mutable(*dst)
                && args.iter().all(|&a| !self.function.is_mutable(a)) =>
            {
                Some((*dst, *intrinsic, args.clone()))
            }
            _ => None,
        };
        let (_, first_intrinsic, args) = call_of(stmts.first()?)?;
        let kernel = match first_intrinsic {
            Intrinsic::Partial { of, .. } => of,
            other => GradientKernel::of(other)?,
        };
        let mut value = None;
        let mut partials: [Option<ValueId>; 4] = [None; 4];
        let mut consumed = 0;
        for stmt in stmts {
            let Some((dst, intrinsic, these_args)) = call_of(stmt) else {
                break;
            };
            if these_args != *args {
                break;
            }
            match intrinsic {
                Intrinsic::Partial { of, axis }
                    if of == kernel && (axis as usize) < 4 && partials[axis as usize].is_none() =>
                {
                    partials[axis as usize] = Some(dst);
                }
                f if f == kernel.intrinsic() && value.is_none() => value = Some(dst),
                _ => break,
            }
            consumed += 1;
        }
        if partials.iter().all(Option::is_none) {
            return None;
        }
        let regs: Vec<FReg> = args.iter().map(|&a| self.float_reg(a)).collect();
        let slot = |emitter: &mut Self, v: Option<ValueId>| match v {
            Some(v) => {
                let r = emitter.new_f();
                emitter.registers.insert(v, Reg::F(r));
                r
            }
            None => super::bytecode::NO_REGISTER,
        };
        let value = slot(self, value);
        let partials = partials.map(|p| slot(self, p));
        let first = self.code.arguments.len() as u32;
        self.code.arguments.extend_from_slice(&regs);
        self.push(Inst::ValueAndPartials {
            kernel,
            value,
            partials,
            first,
            count: regs.len() as u32,
        });
        Some(consumed)
    }

    /// Point the branch at `at` to the next instruction.
    fn patch(&mut self, at: usize) {
        let here = self.code.instructions.len() as u32;
        match &mut self.code.instructions[at] {
            Inst::BranchIfNone { target, .. } | Inst::Jump { target } => *target = here,
            other => panic!("patching a non-branch {other:?}"),
        }
    }

    fn def(&mut self, dst: ValueId, op: &Op, mask: BReg, top_level: bool) {
        self.defining = Some(dst);
        let mutable = self.function.is_mutable(dst);
        if !mutable {
            let reg = match self.existing_register(op) {
                Some(reg) if !matches!(op, Op::Copy(src) if self.function.is_mutable(*src)) => reg,
                _ => {
                    // A snapshot of a variable needs its own register.
                    let reg = self.new_reg(self.function.ty(dst));
                    self.compute(reg, op);
                    reg
                }
            };
            self.registers.insert(dst, reg);
            return;
        }
        let target = self.register_of(dst);
        let guard = if top_level { None } else { Some(mask) };
        if let Some(src) = self.existing_register(op) {
            self.mov(target, src, guard);
        } else if top_level {
            self.compute(target, op);
        } else {
            let temp = self.new_reg(self.function.ty(dst));
            self.compute(temp, op);
            self.mov(target, temp, guard);
        }
    }

    /// Emit the instructions computing `op` into `dst`.
    fn compute(&mut self, dst: Reg, op: &Op) {
        match (dst, op) {
            (_, Op::Const(_) | Op::Global(_) | Op::Param { .. } | Op::Copy(_)) => {
                let src = self.existing_register(op).expect("a register-valued op");
                self.mov(dst, src, None);
            }
            (Reg::F(dst), Op::Unary(UnaryOp::NegF, a)) => {
                let a = self.float_reg(*a);
                self.push(Inst::NegF { dst, a });
            }
            (Reg::I(dst), Op::Unary(UnaryOp::NegI, a)) => {
                let a = self.int_reg(*a);
                self.push(Inst::NegI { dst, a });
            }
            (Reg::I(dst), Op::Unary(UnaryOp::NotI, a)) => {
                let a = self.int_reg(*a);
                self.push(Inst::NotI { dst, a });
            }
            (Reg::B(dst), Op::Unary(UnaryOp::Not, a)) => {
                let a = self.bool_reg(*a);
                self.push(Inst::NotB { dst, a });
            }
            (Reg::F(dst), Op::Unary(UnaryOp::IntToFloat, a)) => {
                let a = self.int_reg(*a);
                self.push(Inst::IntToFloat { dst, a });
            }
            (Reg::I(dst), Op::Unary(UnaryOp::FloatToInt, a)) => {
                let a = self.float_reg(*a);
                self.push(Inst::FloatToInt { dst, a });
            }
            (_, Op::Binary(binary, a, b)) => self.binary(dst, *binary, *a, *b),
            (Reg::F(dst), Op::Select(c, a, b)) => {
                let (cond, a, b) = (self.bool_reg(*c), self.float_reg(*a), self.float_reg(*b));
                self.push(Inst::SelectF { dst, cond, a, b });
            }
            (Reg::I(dst), Op::Select(c, a, b)) => {
                let (cond, a, b) = (self.bool_reg(*c), self.int_reg(*a), self.int_reg(*b));
                self.push(Inst::SelectI { dst, cond, a, b });
            }
            (Reg::B(dst), Op::Select(c, a, b)) => {
                let (cond, a, b) = (self.bool_reg(*c), self.bool_reg(*a), self.bool_reg(*b));
                self.push(Inst::SelectB { dst, cond, a, b });
            }
            (Reg::F(dst), Op::Call(intrinsic, args)) => self.call(dst, *intrinsic, args),
            (dst, Op::Gather { table, index }) => self.gather(dst, table, *index),
            (_, Op::FootprintOf(_)) => {
                panic!("FootprintOf reached the emitter: run ir::footprint::propagate first")
            }
            (_, Op::ScreenDerivative(..)) => panic!(
                "ScreenDerivative reached the emitter: run ir::autodiff::screen_derivatives first"
            ),
            (dst, op) => panic!("ill-typed IR: {op:?} into {dst:?}"),
        }
    }

    fn binary(&mut self, dst: Reg, op: BinaryOp, a: ValueId, b: ValueId) {
        use BinaryOp::*;
        let dst_b = |dst: Reg| match dst {
            Reg::B(r) => r,
            _ => panic!("comparison into a non-bool register"),
        };
        let inst = match op {
            AddF | SubF | MulF | DivF => {
                let Reg::F(dst) = dst else {
                    panic!("float op into {dst:?}")
                };
                let (a, b) = (self.float_reg(a), self.float_reg(b));
                match op {
                    AddF => Inst::AddF { dst, a, b },
                    SubF => Inst::SubF { dst, a, b },
                    MulF => Inst::MulF { dst, a, b },
                    _ => Inst::DivF { dst, a, b },
                }
            }
            AddI | SubI | MulI | DivI | RemI | AndI | OrI | XorI | ShlI | ShrI => {
                let Reg::I(dst) = dst else {
                    panic!("int op into {dst:?}")
                };
                let (a, b) = (self.int_reg(a), self.int_reg(b));
                match op {
                    AddI => Inst::AddI { dst, a, b },
                    SubI => Inst::SubI { dst, a, b },
                    MulI => Inst::MulI { dst, a, b },
                    DivI => Inst::DivI { dst, a, b },
                    AndI => Inst::AndI { dst, a, b },
                    OrI => Inst::OrI { dst, a, b },
                    XorI => Inst::XorI { dst, a, b },
                    ShlI => Inst::ShlI { dst, a, b },
                    ShrI => Inst::ShrI { dst, a, b },
                    _ => Inst::RemI { dst, a, b },
                }
            }
            // `a > b` is `b < a` and `a >= b` is `b <= a`, NaN included.
            LtF | LeF | GtF | GeF | EqF | NeF => {
                let dst = dst_b(dst);
                let (a, b) = (self.float_reg(a), self.float_reg(b));
                match op {
                    LtF => Inst::LtF { dst, a, b },
                    LeF => Inst::LeF { dst, a, b },
                    GtF => Inst::LtF { dst, a: b, b: a },
                    GeF => Inst::LeF { dst, a: b, b: a },
                    EqF => Inst::EqF { dst, a, b },
                    _ => Inst::NeF { dst, a, b },
                }
            }
            LtI | LeI | GtI | GeI | EqI | NeI => {
                let dst = dst_b(dst);
                let (a, b) = (self.int_reg(a), self.int_reg(b));
                match op {
                    LtI => Inst::LtI { dst, a, b },
                    LeI => Inst::LeI { dst, a, b },
                    GtI => Inst::LtI { dst, a: b, b: a },
                    GeI => Inst::LeI { dst, a: b, b: a },
                    EqI => Inst::EqI { dst, a, b },
                    _ => Inst::NeI { dst, a, b },
                }
            }
            And | Or | EqB | NeB => {
                let dst = dst_b(dst);
                let (a, b) = (self.bool_reg(a), self.bool_reg(b));
                match op {
                    And => Inst::AndB { dst, a, b },
                    Or => Inst::OrB { dst, a, b },
                    EqB => Inst::EqB { dst, a, b },
                    _ => Inst::NeB { dst, a, b },
                }
            }
        };
        self.push(inst);
    }

    /// A table read: the table appended once to the code's float or int
    /// table (the one of its element type), then shared by every read.
    fn gather(&mut self, dst: Reg, table: &Arc<[Constant]>, index: ValueId) {
        let index = self.int_reg(index);
        let count = table.len() as u32;
        let key = Arc::as_ptr(table) as *const Constant as usize;
        let first = match self.tables.get(&key) {
            Some(&first) => first,
            None => {
                let first = match dst {
                    Reg::F(_) => {
                        let first = self.code.float_table.len() as u32;
                        self.code.float_table.extend(table.iter().map(|c| match c {
                            Constant::Float(x) => *x,
                            other => panic!("ill-typed IR: {other:?} in a float table"),
                        }));
                        first
                    }
                    Reg::I(_) => {
                        let first = self.code.int_table.len() as u32;
                        self.code.int_table.extend(table.iter().map(|c| match c {
                            Constant::Int(i) => *i,
                            other => panic!("ill-typed IR: {other:?} in an int table"),
                        }));
                        first
                    }
                    Reg::B(_) => panic!("ill-typed IR: a bool table"),
                };
                self.tables.insert(key, first);
                first
            }
        };
        self.push(match dst {
            Reg::F(dst) => Inst::GatherF {
                dst,
                index,
                first,
                count,
            },
            Reg::I(dst) => Inst::GatherI {
                dst,
                index,
                first,
                count,
            },
            Reg::B(_) => unreachable!("refused above"),
        });
    }

    fn call(&mut self, dst: FReg, intrinsic: Intrinsic, args: &[ValueId]) {
        let regs: Vec<FReg> = args.iter().map(|&a| self.float_reg(a)).collect();
        if let Some(&origin) = self.defining.and_then(|v| self.split_calls.get(&v)) {
            let first = self.code.arguments.len() as u32;
            self.code.arguments.extend_from_slice(&regs);
            self.push(Inst::SplitNoise {
                f: intrinsic,
                dst,
                first,
                count: regs.len() as u32,
                origin,
            });
            return;
        }
        let inst = match (intrinsic, regs.as_slice()) {
            (Intrinsic::Noise3, &[x, y, z]) => Inst::Noise3 { dst, x, y, z },
            (Intrinsic::Turbulence3 { octaves }, &[x, y, z]) => Inst::Turbulence3 {
                dst,
                x,
                y,
                z,
                octaves,
            },
            (Intrinsic::Turbulence3Band { max_octaves }, &[x, y, z, footprint]) => {
                Inst::Turbulence3Band {
                    dst,
                    x,
                    y,
                    z,
                    footprint,
                    max_octaves,
                }
            }
            (Intrinsic::Spline { .. } | Intrinsic::SplineLinear { .. }, &[t, ref knots @ ..])
                if knots.iter().all(|k| self.float_constants.contains_key(k)) =>
            {
                let first = self.code.knots.len() as u32;
                let values: Vec<f64> = knots.iter().map(|k| self.float_constants[k]).collect();
                self.code.knots.extend_from_slice(&values);
                Inst::SplineConst {
                    f: intrinsic,
                    dst,
                    t,
                    first,
                    count: knots.len() as u32,
                }
            }
            (f, regs) if f.is_basis_noise() || f.is_pattern() => {
                let first = self.code.arguments.len() as u32;
                self.code.arguments.extend_from_slice(regs);
                Inst::NoiseBatch {
                    f,
                    dst,
                    first,
                    count: regs.len() as u32,
                }
            }
            (f, &[a]) if !f.is_noise() => Inst::Math1 { f, dst, a },
            (f, &[a, b]) if !f.is_noise() => Inst::Math2 { f, dst, a, b },
            (f, &[a, b, c]) if !f.is_noise() => Inst::Math3 { f, dst, a, b, c },
            (f, regs) => {
                let first = self.code.arguments.len() as u32;
                self.code.arguments.extend_from_slice(regs);
                Inst::CallN {
                    f,
                    dst,
                    first,
                    count: regs.len() as u32,
                }
            }
        };
        self.push(inst);
    }
}
