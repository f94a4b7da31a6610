//! A readable text form of the IR, for `texl disasm --ir` and test failures.

use std::fmt::Write;

use super::{Constant, Function, Op, Stmt, StmtKind, ValueId};

fn name(function: &Function, v: ValueId) -> String {
    match &function.values[v.index()].name {
        Some(n) if function.is_mutable(v) => format!("${n}"),
        _ if function.is_mutable(v) => format!("$v{}", v.0),
        _ => format!("%{}", v.0),
    }
}

pub fn print_op(function: &Function, op: &Op) -> String {
    let n = |v: &ValueId| name(function, *v);
    match op {
        Op::Const(Constant::Float(x)) => format!("{x:?}"),
        Op::Const(Constant::Int(x)) => format!("{x}i"),
        Op::Const(Constant::Bool(x)) => format!("{x}"),
        Op::Global(g) => g.name().to_string(),
        Op::Param { param, lane } => {
            format!("param {}.{lane}", function.params[*param as usize].name)
        }
        Op::Copy(a) => n(a),
        Op::Unary(u, a) => format!("{u:?} {}", n(a)),
        Op::Binary(b, x, y) => format!("{b:?} {}, {}", n(x), n(y)),
        Op::Select(c, a, b) => format!("select {}, {}, {}", n(c), n(a), n(b)),
        Op::Call(i, args) => format!(
            "{}({})",
            i.lowercase_name(),
            args.iter().map(n).collect::<Vec<_>>().join(", ")
        ),
        Op::FootprintOf(a) => format!("footprint_of {}", n(a)),
        Op::Gather { table, index } => {
            let lane = |c: &Constant| print_op(function, &Op::Const(*c));
            let table: Vec<String> = table.iter().map(lane).collect();
            format!("gather [{}][{}]", table.join(", "), n(index))
        }
        Op::ScreenDerivative(axis, a) => format!("screen_derivative {axis:?} {}", n(a)),
    }
}

pub fn print_function(function: &Function) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "texture {}:", function.name);
    print_body(function, &function.body, 1, &mut out);
    for output in &function.outputs {
        let lanes: Vec<String> = output.lanes.iter().map(|&v| name(function, v)).collect();
        let _ = writeln!(out, "  output {:?}: {}", output.name, lanes.join(", "));
    }
    out
}

fn print_body(function: &Function, body: &[Stmt], depth: usize, out: &mut String) {
    let indent = "  ".repeat(depth);
    for stmt in body {
        match &stmt.kind {
            StmtKind::Def { dst, op } => {
                let _ = writeln!(
                    out,
                    "{indent}{} = {}",
                    name(function, *dst),
                    print_op(function, op)
                );
            }
            StmtKind::If {
                cond,
                then_body,
                else_body,
            } => {
                let _ = writeln!(out, "{indent}if {} {{", name(function, *cond));
                print_body(function, then_body, depth + 1, out);
                let _ = writeln!(out, "{indent}}} else {{");
                print_body(function, else_body, depth + 1, out);
                let _ = writeln!(out, "{indent}}}");
            }
            StmtKind::For {
                counter,
                start,
                end,
                weight: _,
                body,
            } => {
                let _ = writeln!(
                    out,
                    "{indent}for {} in {}..{} {{",
                    name(function, *counter),
                    name(function, *start),
                    name(function, *end)
                );
                print_body(function, body, depth + 1, out);
                let _ = writeln!(out, "{indent}}}");
            }
        }
    }
}
