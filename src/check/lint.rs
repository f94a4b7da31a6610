//! Warnings: likely mistakes in a script that checks and runs.
//!
//! The one lint is signed noise used as unsigned. texl's `noise` is
//! Perlin's signed noise in [-1, 1], as pbrt's is; OSL's and RenderMan's
//! `noise` is unsigned, in [0, 1]. A shader ported from those recentres or
//! rescales it — `noise(p) - 0.5`, `2 * noise(p) - 1` — which in texl
//! shifts the pattern off centre or doubles its contrast, with no error.
//! Those two shapes are recognised on a signed `noise` call or on an
//! immutable local bound to one; the help names `unoise`, the unsigned
//! form, and the signed value the author meant.

use super::typed::{BinaryOp, Block, Conversion, Expr, ExprKind, Function, Program, StmtKind};
use crate::syntax::source::FileId;
use crate::syntax::{Diagnostic, Diagnostics};
use crate::types::ConstValue;
use std::collections::HashSet;

/// The warnings of a checked program, in the files the user wrote (the
/// prelude is not linted), in source order.
pub fn warnings(program: &Program) -> Diagnostics {
    let mut items = Vec::new();
    for function in &program.functions {
        if function.file == FileId(0) {
            continue;
        }
        let mut lint = SignedNoiseLint {
            function,
            noise_locals: HashSet::new(),
            out: &mut items,
        };
        lint.block(&function.body);
    }
    items.sort_by_key(|d: &Diagnostic| (d.file, d.span.start));
    Diagnostics {
        files: program.files.clone(),
        items,
    }
}

struct SignedNoiseLint<'a> {
    function: &'a Function,
    /// Immutable locals whose value is a signed noise call.
    noise_locals: HashSet<u32>,
    out: &'a mut Vec<Diagnostic>,
}

impl SignedNoiseLint<'_> {
    fn block(&mut self, block: &Block) {
        for stmt in &block.stmts {
            match &stmt.kind {
                StmtKind::Let { local, value } => {
                    self.expr(value);
                    if !self.function.local(*local).mutable && self.is_signed_noise(value) {
                        self.noise_locals.insert(local.0);
                    }
                }
                StmtKind::Assign { value, .. }
                | StmtKind::LetRecord { value, .. }
                | StmtKind::Return(value)
                | StmtKind::Expr(value) => self.expr(value),
                StmtKind::For {
                    start, end, body, ..
                } => {
                    self.expr(start);
                    self.expr(end);
                    self.block(body);
                }
                StmtKind::Break | StmtKind::Continue => {}
            }
        }
        if let Some(tail) = &block.tail {
            self.expr(tail);
        }
    }

    fn expr(&mut self, expr: &Expr) {
        if let ExprKind::Binary(BinaryOp::Sub, left, right) = &expr.kind {
            self.check_subtraction(expr, left, right);
        }
        match &expr.kind {
            ExprKind::Unary(_, a) | ExprKind::Convert(_, a) | ExprKind::Index { index: a, .. } => {
                self.expr(a)
            }
            ExprKind::Swizzle { base, .. } => self.expr(base),
            ExprKind::Binary(_, a, b) => {
                self.expr(a);
                self.expr(b);
            }
            ExprKind::Call { args, .. }
            | ExprKind::Builtin { args, .. }
            | ExprKind::Record(args) => {
                for arg in args {
                    self.expr(arg);
                }
            }
            ExprKind::If {
                cond,
                then_branch,
                else_branch,
            } => {
                self.expr(cond);
                self.block(then_branch);
                if let Some(else_branch) = else_branch {
                    self.block(else_branch);
                }
            }
            ExprKind::Block(block) => self.block(block),
            _ => {}
        }
    }

    /// `n - 0.5` and `2 n - 1` (either factor order) on signed noise `n`.
    fn check_subtraction(&mut self, whole: &Expr, left: &Expr, right: &Expr) {
        let file = self.function.file;
        let subtrahend = constant(right);
        if subtrahend == Some(0.5) && self.is_signed_noise(left) {
            self.out.push(
                Diagnostic::warning(
                    file,
                    whole.span,
                    "`noise` is signed, in [-1, 1]: subtracting 0.5 treats it as unsigned",
                )
                .with_label("signed noise recentred as if it were in [0, 1]")
                .with_hint(
                    "texl's `noise` is Perlin's signed noise (as pbrt's); OSL's and RenderMan's \
                     `noise` is unsigned. For their `noise(p) - 0.5` write `unoise(p) - 0.5`, \
                     or `0.5 * noise(p)` for the same centred value",
                ),
            );
        }
        if subtrahend == Some(1.0)
            && let ExprKind::Binary(BinaryOp::Mul, a, b) = &left.kind
            && ((constant(a) == Some(2.0) && self.is_signed_noise(b))
                || (constant(b) == Some(2.0) && self.is_signed_noise(a)))
        {
            self.out.push(
                Diagnostic::warning(
                    file,
                    whole.span,
                    "`noise` is already signed, in [-1, 1]: `2 * noise - 1` maps it to [-3, 1]",
                )
                .with_label("unsigned-to-signed rescaling of signed noise")
                .with_hint(
                    "texl's `noise` is Perlin's signed noise (OSL's `snoise`); OSL's and \
                     RenderMan's `2 * noise(p) - 1` is texl's `noise(p)` (or `2 * unoise(p) - 1`)",
                ),
            );
        }
    }

    /// A signed noise call, through conversions and immutable locals.
    fn is_signed_noise(&self, expr: &Expr) -> bool {
        match &expr.kind {
            ExprKind::Builtin { builtin, .. } => builtin.is_signed_noise(),
            ExprKind::Local(local) => self.noise_locals.contains(&local.0),
            ExprKind::Convert(Conversion::Broadcast, inner) => self.is_signed_noise(inner),
            _ => false,
        }
    }
}

/// A literal number, through an int → float conversion.
fn constant(expr: &Expr) -> Option<f64> {
    match &expr.kind {
        ExprKind::Const(ConstValue::Float(x)) => Some(*x),
        ExprKind::Const(ConstValue::Int(i)) => Some(*i as f64),
        ExprKind::Convert(Conversion::IntToFloat, inner) => constant(inner),
        _ => None,
    }
}
