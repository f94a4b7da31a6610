//! Text snapshots of the typed AST and the IR for a handful of programs (a
//! marble, a record-returning texture, loops, an import), so a change to
//! the checker, the lowering or the optimiser shows as a reviewable diff.
//! (Diagnostics: `check_snapshots.rs`; bytecode: `vm_disasm_snapshot.rs`.)
//!
//! `tests/snapshots/typed/NAME.txt` is the typed AST in the small tree form
//! [`print_program`] writes; `tests/snapshots/ir/NAME.txt` is the texture's
//! IR as lowered and after the optimiser (`texl::ir::print`). Set
//! `TEXL_UPDATE_SNAPSHOTS=1` to rewrite them, then review the diff in git.

use std::fmt::Write;
use std::path::Path;
use texl::check::typed::{Block, Expr, ExprKind, Function, Output, Program, StmtKind};
use texl::check::{FileSystemLoader, check_source};
use texl::ir::lower::lower_texture;
use texl::ir::print::print_function;
use texl::syntax::source::PRELUDE_NAME;
use texl::types::ConstValue;
use texl::vm::compile_source;

/// The programs, by snapshot name and path from the repository root.
const PROGRAMS: [(&str, &str); 4] = [
    ("marble", "examples/marble.texl"),
    ("rough_record", "examples/rough.texl"),
    ("control_flow_loops", "tests/lang/ok/control_flow.texl"),
    ("imports", "tests/lang/imports/main.texl"),
];

fn constant(value: &ConstValue) -> String {
    let list = |xs: &[f64]| {
        xs.iter()
            .map(|x| format!("{x:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    match value {
        ConstValue::Bool(b) => format!("{b}"),
        ConstValue::Int(i) => format!("{i}"),
        ConstValue::Float(x) => format!("{x:?}"),
        ConstValue::Vec2(xs) => format!("vec2({})", list(xs)),
        ConstValue::Vec3(xs) => format!("vec3({})", list(xs)),
        ConstValue::Color(xs) => format!("rgb({})", list(xs)),
    }
}

/// The typed AST as an indented tree, one node a line with its type:
/// locals are `name#id`, builtin calls name their resolved overload, and
/// spans are left out (the diagnostics snapshots cover them). The prelude's
/// functions are left out too, so that a prelude change touches no
/// snapshot.
fn print_program(program: &Program, root: &Path) -> String {
    let mut out = String::new();
    for file in &program.files {
        let name = Path::new(&file.name)
            .strip_prefix(root)
            .unwrap_or(Path::new(&file.name));
        let _ = writeln!(out, "file {}", name.display());
    }
    for function in &program.functions {
        if program.file(function.file).name != PRELUDE_NAME {
            Printer { program, function }.function(&mut out);
        }
    }
    out
}

struct Printer<'a> {
    program: &'a Program,
    function: &'a Function,
}

impl Printer<'_> {
    fn local(&self, id: texl::check::typed::LocalId) -> String {
        format!("{}#{}", self.function.local(id).name, id.0)
    }

    fn function(&self, out: &mut String) {
        let function = self.function;
        let _ = writeln!(
            out,
            "\n{:?} {} (function {}, file {})",
            function.kind, function.name, function.id.0, function.file.0
        );
        for param in &function.params {
            let default = param
                .default
                .as_ref()
                .map(|value| format!(" = {}", constant(value)))
                .unwrap_or_default();
            let range = param
                .range
                .as_ref()
                .map(|(low, high)| format!(" in {}..{}", constant(low), constant(high)))
                .unwrap_or_default();
            let _ = writeln!(
                out,
                "  param {}: {}{default}{range}",
                self.local(param.local),
                param.ty
            );
        }
        match &function.output {
            Output::Single(ty) => {
                let _ = writeln!(out, "  output {ty}");
            }
            Output::Record(fields) => {
                for field in fields {
                    let _ = writeln!(out, "  output {}: {}", field.name, field.ty);
                }
            }
        }
        self.block("body", &function.body, 1, out);
    }

    fn block(&self, label: &str, block: &Block, depth: usize, out: &mut String) {
        let indent = "  ".repeat(depth);
        let _ = writeln!(out, "{indent}{label}: {}", block.ty);
        for stmt in &block.stmts {
            let inner = "  ".repeat(depth + 1);
            match &stmt.kind {
                StmtKind::Let { local, value } => {
                    let _ = writeln!(out, "{inner}let {}", self.local(*local));
                    self.expr(value, depth + 2, out);
                }
                StmtKind::Assign { local, value } => {
                    let _ = writeln!(out, "{inner}assign {}", self.local(*local));
                    self.expr(value, depth + 2, out);
                }
                StmtKind::LetRecord { bindings, value } => {
                    let names: Vec<String> = bindings
                        .iter()
                        .map(|&(field, local)| format!("{field}: {}", self.local(local)))
                        .collect();
                    let _ = writeln!(out, "{inner}let {{ {} }}", names.join(", "));
                    self.expr(value, depth + 2, out);
                }
                StmtKind::For {
                    var,
                    start,
                    end,
                    body,
                } => {
                    let _ = writeln!(out, "{inner}for {}", self.local(*var));
                    self.expr(start, depth + 2, out);
                    self.expr(end, depth + 2, out);
                    self.block("loop body", body, depth + 2, out);
                }
                StmtKind::Return(value) => {
                    let _ = writeln!(out, "{inner}return");
                    self.expr(value, depth + 2, out);
                }
                StmtKind::Expr(value) => {
                    let _ = writeln!(out, "{inner}discard");
                    self.expr(value, depth + 2, out);
                }
                StmtKind::Break => {
                    let _ = writeln!(out, "{inner}break");
                }
                StmtKind::Continue => {
                    let _ = writeln!(out, "{inner}continue");
                }
            }
        }
        if let Some(tail) = &block.tail {
            let _ = writeln!(out, "{}tail", "  ".repeat(depth + 1));
            self.expr(tail, depth + 2, out);
        }
    }

    fn expr(&self, expr: &Expr, depth: usize, out: &mut String) {
        let indent = "  ".repeat(depth);
        let ty = expr.ty;
        let children: Vec<&Expr> = match &expr.kind {
            ExprKind::Const(value) => {
                let _ = writeln!(out, "{indent}const {}: {ty}", constant(value));
                vec![]
            }
            ExprKind::Local(id) => {
                let _ = writeln!(out, "{indent}local {}: {ty}", self.local(*id));
                vec![]
            }
            ExprKind::Global(global) => {
                let _ = writeln!(out, "{indent}global {}: {ty}", global.name());
                vec![]
            }
            ExprKind::Unary(op, operand) => {
                let _ = writeln!(out, "{indent}{op:?}: {ty}");
                vec![operand]
            }
            ExprKind::Binary(op, left, right) => {
                let _ = writeln!(out, "{indent}{op:?}: {ty}");
                vec![left, right]
            }
            ExprKind::Convert(conversion, operand) => {
                let _ = writeln!(out, "{indent}convert {conversion:?}: {ty}");
                vec![operand]
            }
            ExprKind::Swizzle { base, components } => {
                let letters: String = components
                    .iter()
                    .map(|&c| ['x', 'y', 'z'][c as usize])
                    .collect();
                let _ = writeln!(out, "{indent}swizzle .{letters}: {ty}");
                vec![base]
            }
            ExprKind::Call { function, args } => {
                let name = &self.program.function(*function).name;
                let _ = writeln!(out, "{indent}call {name} (function {}): {ty}", function.0);
                args.iter().collect()
            }
            ExprKind::Builtin { builtin, args } => {
                let _ = writeln!(
                    out,
                    "{indent}builtin {} [{builtin:?}]: {ty}",
                    builtin.name()
                );
                args.iter().collect()
            }
            ExprKind::Array(values) => {
                let _ = writeln!(out, "{indent}array: {ty}");
                for value in values.iter() {
                    let _ = writeln!(out, "{indent}  {}", constant(value));
                }
                vec![]
            }
            ExprKind::Record(fields) => {
                let _ = writeln!(out, "{indent}record: {ty}");
                fields.iter().collect()
            }
            ExprKind::Index { table, index } => {
                let values: Vec<String> = table.iter().map(constant).collect();
                let _ = writeln!(out, "{indent}index [{}]: {ty}", values.join(", "));
                vec![index]
            }
            ExprKind::If {
                cond,
                then_branch,
                else_branch,
            } => {
                let _ = writeln!(out, "{indent}if: {ty}");
                self.expr(cond, depth + 1, out);
                self.block("then", then_branch, depth + 1, out);
                if let Some(else_branch) = else_branch {
                    self.block("else", else_branch, depth + 1, out);
                }
                vec![]
            }
            ExprKind::Block(block) => {
                self.block("block", block, depth, out);
                vec![]
            }
        };
        for child in children {
            self.expr(child, depth + 1, out);
        }
    }
}

/// Compares `text` with the snapshot at `path` (or rewrites it in update
/// mode); returns a description of a difference.
fn compare_snapshot(path: &Path, text: &str) -> Option<String> {
    if std::env::var_os("TEXL_UPDATE_SNAPSHOTS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, text).unwrap();
        return None;
    }
    match std::fs::read_to_string(path) {
        Ok(expected) if expected == text => None,
        Ok(expected) => Some(format!(
            "{}:\n--- expected\n{expected}\n--- actual\n{text}",
            path.display()
        )),
        Err(_) => Some(format!(
            "missing snapshot {}; run with TEXL_UPDATE_SNAPSHOTS=1",
            path.display()
        )),
    }
}

#[test]
fn typed_ast_and_ir_are_as_in_the_snapshots() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let snapshots = root.join("tests/snapshots");
    let mut differences = Vec::new();
    for (name, file) in PROGRAMS {
        let path = root.join(file);
        let source = std::fs::read_to_string(&path).unwrap();
        // The real file system, so that imports resolve next to the file.
        let path_text = path.to_string_lossy();
        let program = check_source(&path_text, &source, &FileSystemLoader)
            .unwrap_or_else(|d| panic!("{file}: {}", d.render(false)));
        let typed = print_program(&program, root);
        differences.extend(compare_snapshot(
            &snapshots.join("typed").join(format!("{name}.txt")),
            &typed,
        ));
        let texture = program.function(*program.textures.last().unwrap());
        let lowered = lower_texture(&program, texture).unwrap();
        let compiled = compile_source(&path_text, &source, &FileSystemLoader, None).unwrap();
        let ir = format!(
            "# lowered\n{}\n# optimised\n{}",
            print_function(&lowered),
            print_function(compiled.texture.ir())
        );
        differences.extend(compare_snapshot(
            &snapshots.join("ir").join(format!("{name}.txt")),
            &ir,
        ));
    }
    assert!(
        differences.is_empty(),
        "snapshots differ (rerun with TEXL_UPDATE_SNAPSHOTS=1 and review the diff):\n{}",
        differences.join("\n")
    );
}
