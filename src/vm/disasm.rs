//! The disassembler: bytecode as text, one instruction a line, with the
//! source span beside it, and a summary of instruction counts.

use std::fmt::Write;

use super::bytecode::Inst;
use super::emit::{Code, Reg};
use crate::ir::Constant;

fn reg(r: Reg) -> String {
    match r {
        Reg::F(r) => format!("f{r}"),
        Reg::I(r) => format!("i{r}"),
        Reg::B(r) => format!("b{r}"),
    }
}

/// One instruction as text (no pc, no span).
pub fn instruction_text(code: &Code, pc: usize) -> String {
    use Inst::*;
    let inst = code.instructions[pc];
    let f = |r: u32| format!("f{r}");
    let i = |r: u32| format!("i{r}");
    let b = |r: u32| format!("b{r}");
    match inst {
        AddF { dst, a, b: c } => format!("addf   {}, {}, {}", f(dst), f(a), f(c)),
        SubF { dst, a, b: c } => format!("subf   {}, {}, {}", f(dst), f(a), f(c)),
        MulF { dst, a, b: c } => format!("mulf   {}, {}, {}", f(dst), f(a), f(c)),
        DivF { dst, a, b: c } => format!("divf   {}, {}, {}", f(dst), f(a), f(c)),
        NegF { dst, a } => format!("negf   {}, {}", f(dst), f(a)),
        AddI { dst, a, b: c } => format!("addi   {}, {}, {}", i(dst), i(a), i(c)),
        SubI { dst, a, b: c } => format!("subi   {}, {}, {}", i(dst), i(a), i(c)),
        MulI { dst, a, b: c } => format!("muli   {}, {}, {}", i(dst), i(a), i(c)),
        DivI { dst, a, b: c } => format!("divi   {}, {}, {}", i(dst), i(a), i(c)),
        RemI { dst, a, b: c } => format!("remi   {}, {}, {}", i(dst), i(a), i(c)),
        NegI { dst, a } => format!("negi   {}, {}", i(dst), i(a)),
        AndI { dst, a, b: c } => format!("andi   {}, {}, {}", i(dst), i(a), i(c)),
        OrI { dst, a, b: c } => format!("ori    {}, {}, {}", i(dst), i(a), i(c)),
        XorI { dst, a, b: c } => format!("xori   {}, {}, {}", i(dst), i(a), i(c)),
        ShlI { dst, a, b: c } => format!("shli   {}, {}, {}", i(dst), i(a), i(c)),
        ShrI { dst, a, b: c } => format!("shri   {}, {}, {}", i(dst), i(a), i(c)),
        NotI { dst, a } => format!("noti   {}, {}", i(dst), i(a)),
        LtF { dst, a, b: c } => format!("ltf    {}, {}, {}", b(dst), f(a), f(c)),
        LeF { dst, a, b: c } => format!("lef    {}, {}, {}", b(dst), f(a), f(c)),
        EqF { dst, a, b: c } => format!("eqf    {}, {}, {}", b(dst), f(a), f(c)),
        NeF { dst, a, b: c } => format!("nef    {}, {}, {}", b(dst), f(a), f(c)),
        LtI { dst, a, b: c } => format!("lti    {}, {}, {}", b(dst), i(a), i(c)),
        LeI { dst, a, b: c } => format!("lei    {}, {}, {}", b(dst), i(a), i(c)),
        EqI { dst, a, b: c } => format!("eqi    {}, {}, {}", b(dst), i(a), i(c)),
        NeI { dst, a, b: c } => format!("nei    {}, {}, {}", b(dst), i(a), i(c)),
        AndB { dst, a, b: c } => format!("and    {}, {}, {}", b(dst), b(a), b(c)),
        AndNotB { dst, a, b: c } => format!("andnot {}, {}, {}", b(dst), b(a), b(c)),
        OrB { dst, a, b: c } => format!("or     {}, {}, {}", b(dst), b(a), b(c)),
        EqB { dst, a, b: c } => format!("eqb    {}, {}, {}", b(dst), b(a), b(c)),
        NeB { dst, a, b: c } => format!("neb    {}, {}, {}", b(dst), b(a), b(c)),
        NotB { dst, a } => format!("not    {}, {}", b(dst), b(a)),
        IntToFloat { dst, a } => format!("itof   {}, {}", f(dst), i(a)),
        FloatToInt { dst, a } => format!("ftoi   {}, {}", i(dst), f(a)),
        SelectF { dst, cond, a, b: c } => {
            format!("self   {}, {}, {}, {}", f(dst), b(cond), f(a), f(c))
        }
        SelectI { dst, cond, a, b: c } => {
            format!("seli   {}, {}, {}, {}", i(dst), b(cond), i(a), i(c))
        }
        SelectB { dst, cond, a, b: c } => {
            format!("selb   {}, {}, {}, {}", b(dst), b(cond), b(a), b(c))
        }
        MovF { dst, src } => format!("movf   {}, {}", f(dst), f(src)),
        MovI { dst, src } => format!("movi   {}, {}", i(dst), i(src)),
        MovB { dst, src } => format!("movb   {}, {}", b(dst), b(src)),
        MovFMasked { dst, src, mask } => format!("movf   {}, {} if {}", f(dst), f(src), b(mask)),
        MovIMasked { dst, src, mask } => format!("movi   {}, {} if {}", i(dst), i(src), b(mask)),
        MovBMasked { dst, src, mask } => format!("movb   {}, {} if {}", b(dst), b(src), b(mask)),
        Math1 { f: func, dst, a } => format!("{:<6} {}, {}", func.lowercase_name(), f(dst), f(a)),
        Math2 {
            f: func,
            dst,
            a,
            b: c,
        } => {
            format!(
                "{:<6} {}, {}, {}",
                func.lowercase_name(),
                f(dst),
                f(a),
                f(c)
            )
        }
        Math3 {
            f: func,
            dst,
            a,
            b: c,
            c: d,
        } => format!(
            "{:<6} {}, {}, {}, {}",
            func.lowercase_name(),
            f(dst),
            f(a),
            f(c),
            f(d)
        ),
        Noise3 { dst, x, y, z } => format!("noise3 {}, {}, {}, {}", f(dst), f(x), f(y), f(z)),
        Turbulence3 {
            dst,
            x,
            y,
            z,
            octaves,
        } => format!(
            "turb3  {}, {}, {}, {}, octaves={octaves}",
            f(dst),
            f(x),
            f(y),
            f(z)
        ),
        Turbulence3Band {
            dst,
            x,
            y,
            z,
            footprint,
            max_octaves,
        } => format!(
            "turb3b {}, {}, {}, {}, fp={}, max_octaves={max_octaves}",
            f(dst),
            f(x),
            f(y),
            f(z),
            f(footprint)
        ),
        CallN {
            f: func,
            dst,
            first,
            count,
        } => {
            let args: Vec<String> = code.arguments[first as usize..(first + count) as usize]
                .iter()
                .map(|&r| f(r))
                .collect();
            format!(
                "call   {}, {}({})",
                f(dst),
                func.lowercase_name(),
                args.join(", ")
            )
        }
        SplineConst {
            f: func,
            dst,
            t,
            first,
            count,
        } => {
            let knots: Vec<String> = code.knots[first as usize..(first + count) as usize]
                .iter()
                .map(|k| format!("{k:?}"))
                .collect();
            format!(
                "splinek {}, {}({}; [{}])",
                f(dst),
                func.lowercase_name(),
                f(t),
                knots.join(", ")
            )
        }
        GatherF {
            dst,
            index,
            first,
            count,
        } => {
            let table: Vec<String> = code.float_table[first as usize..(first + count) as usize]
                .iter()
                .map(|k| format!("{k:?}"))
                .collect();
            format!("gatherf {}, [{}][{}]", f(dst), table.join(", "), i(index))
        }
        GatherI {
            dst,
            index,
            first,
            count,
        } => {
            let table: Vec<String> = code.int_table[first as usize..(first + count) as usize]
                .iter()
                .map(|k| k.to_string())
                .collect();
            format!("gatheri {}, [{}][{}]", i(dst), table.join(", "), i(index))
        }
        NoiseBatch {
            f: func,
            dst,
            first,
            count,
        } => {
            let args: Vec<String> = code.arguments[first as usize..(first + count) as usize]
                .iter()
                .map(|&r| f(r))
                .collect();
            let octaves = match func {
                crate::lanes::Intrinsic::BasisFractal { octaves, .. } => {
                    format!(", octaves={octaves}")
                }
                _ => String::new(),
            };
            format!(
                "noiseb {}, {}({}){octaves}",
                f(dst),
                func.lowercase_name(),
                args.join(", ")
            )
        }
        SplitNoise {
            f: func,
            dst,
            first,
            count,
            origin,
        } => {
            let args: Vec<String> = code.arguments[first as usize..(first + count) as usize]
                .iter()
                .map(|&r| f(r))
                .collect();
            format!(
                "noises {}, {}(origin#{origin} + ({}))",
                f(dst),
                func.lowercase_name(),
                args.join(", ")
            )
        }
        ValueAndPartials {
            kernel,
            value,
            partials,
            first,
            count,
        } => {
            let slot = |r: u32| {
                if r == super::bytecode::NO_REGISTER {
                    "_".to_string()
                } else {
                    f(r)
                }
            };
            let args: Vec<String> = code.arguments[first as usize..(first + count) as usize]
                .iter()
                .map(|&r| f(r))
                .collect();
            let partials: Vec<String> = partials.iter().map(|&r| slot(r)).collect();
            format!(
                "grad   {}, [{}], {}({})",
                slot(value),
                partials.join(", "),
                kernel.intrinsic().lowercase_name(),
                args.join(", ")
            )
        }
        Jump { target } => format!("jump   @{target}"),
        BranchIfNone { mask, target } => format!("skipif none {} -> @{target}", b(mask)),
        LoopGuard {
            start, end, mask, ..
        } => {
            format!("guard  {}..{} if {}", i(start), i(end), b(mask))
        }
    }
}

/// The whole program: registers filled once (constants, globals), the
/// instructions with their spans, and the outputs.
pub fn disassemble(code: &Code) -> String {
    let mut out = String::new();
    for &(r, constant) in &code.constants {
        let value = match constant {
            Constant::Float(x) => format!("{x:?}"),
            Constant::Int(x) => format!("{x}"),
            Constant::Bool(x) => format!("{x}"),
        };
        let _ = writeln!(out, "const  {} = {value}", reg(r));
    }
    for lane in crate::ir::GlobalLane::ALL {
        if let Some(r) = code.globals[lane.index()] {
            let _ = writeln!(out, "global f{r} = {}", lane.name());
        }
    }
    for pc in 0..code.instructions.len() {
        let span = code.spans[pc];
        let _ = writeln!(
            out,
            "{pc:4}  {:<56} ; {}..{}",
            instruction_text(code, pc),
            span.start,
            span.end
        );
    }
    for output in &code.outputs {
        let lanes: Vec<String> = output.lanes.iter().map(|&r| reg(r)).collect();
        let name = if output.name.is_empty() {
            "value"
        } else {
            &output.name
        };
        let _ = writeln!(
            out,
            "output {name}: {} = {}",
            output.type_name,
            lanes.join(", ")
        );
    }
    let _ = writeln!(
        out,
        "; {} instructions, {} float / {} int / {} bool registers",
        code.instructions.len(),
        code.float_registers,
        code.int_registers,
        code.bool_registers
    );
    out
}
