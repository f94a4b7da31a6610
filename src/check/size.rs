//! The size of typed code in *operations*: one per expression node and
//! statement, a call counting as the whole callee (helpers are inlined at
//! every call). Two budgets are counted in it, so the checker, the
//! lowering, the VM and the reference evaluator measure alike:
//!
//! - the **compile budget** [`MAX_INLINED_SIZE`]: the size of a texture with
//!   every call inlined (the checker rejects a texture over it at the call
//!   that blew it, before lowering would allocate it);
//! - the **work budget** [`MAX_SAMPLE_WORK`]: each time a loop starts, every
//!   lane that enters it is charged its trip count times [`loop_weight`]
//!   (before the loop runs, so the error comes at once); a sample charged
//!   more is a runtime error at that loop. Straight-line code is bounded by
//!   the compile budget, so it is not counted. The VM charges only loops
//!   the optimiser kept (an unrolled or dead loop costs nothing there), so
//!   its charge never exceeds the evaluator's: a budget error from the VM
//!   is one from the evaluator too.
//!
//! Sizes saturate at `u64::MAX` (exponential inlining overflows otherwise).

use super::typed::{Block, Expr, ExprKind, Function, StmtKind};
use crate::types::ConstValue;

/// The largest trip count a loop may run for one lane before the VM and
/// the evaluator stop with a runtime error (the checker refuses literal
/// bounds over it). 2^20 iterations is far more than any texture needs
/// (octave loops run ≤ 16 times) and still finishes in well under a second
/// for a batch, so a runaway bound is reported, not a hang.
pub const MAX_LOOP_TRIPS: i64 = 1 << 20;

/// The most operations a texture may inline to (2^21).
pub const MAX_INLINED_SIZE: u64 = 1 << 21;

/// The most operations (loop trips × [`loop_weight`]) one sample may be
/// charged (2^28).
pub const MAX_SAMPLE_WORK: u64 = 1 << 28;

/// The inlined size of every function, indexed by `FunctionId`. The call
/// graph must be acyclic (the checker guarantees it).
pub fn inlined_sizes(functions: &[Function]) -> Vec<u64> {
    // `u64::MAX` until measured: a cycle (impossible after checking) then
    // counts as saturated instead of recursing forever.
    let mut sizes = vec![u64::MAX; functions.len()];
    let mut measured = vec![false; functions.len()];
    for id in 0..functions.len() {
        measure(functions, id, &mut sizes, &mut measured);
    }
    sizes
}

/// Callees first, so each function is measured once.
fn measure(functions: &[Function], id: usize, sizes: &mut [u64], measured: &mut [bool]) {
    if measured[id] {
        return;
    }
    measured[id] = true;
    let mut callees = Vec::new();
    calls_in_block(&functions[id].body, &mut callees);
    for callee in callees {
        measure(functions, callee, sizes, measured);
    }
    sizes[id] = block_size(&functions[id].body, sizes);
}

fn calls_in_block(block: &Block, out: &mut Vec<usize>) {
    visit_block(block, &mut |expr| {
        if let ExprKind::Call { function, .. } = &expr.kind {
            out.push(function.0 as usize);
        }
    });
}

/// The size of `block`, calls counted as `sizes[callee]`.
pub fn block_size(block: &Block, sizes: &[u64]) -> u64 {
    measure_block(block, sizes, Loops::Once)
}

/// How a nested `for` counts in a measure.
#[derive(Clone, Copy, PartialEq)]
enum Loops {
    /// Its body once: the code there is (the compile budget).
    Once,
    /// Its body times its trips when both bounds are literals: the work one
    /// trip of the enclosing loop does, known before it starts.
    ConstantTrips,
}

fn measure_block(block: &Block, sizes: &[u64], loops: Loops) -> u64 {
    let mut size = 1u64;
    for stmt in &block.stmts {
        size = size.saturating_add(1);
        match &stmt.kind {
            StmtKind::Let { value, .. }
            | StmtKind::LetRecord { value, .. }
            | StmtKind::Assign { value, .. }
            | StmtKind::Return(value)
            | StmtKind::Expr(value) => {
                size = size.saturating_add(measure_expr(value, sizes, loops))
            }
            StmtKind::Break | StmtKind::Continue => {}
            StmtKind::For {
                start, end, body, ..
            } => {
                let trips = match (&start.kind, &end.kind, loops) {
                    (
                        ExprKind::Const(ConstValue::Int(s)),
                        ExprKind::Const(ConstValue::Int(e)),
                        Loops::ConstantTrips,
                    ) => e.saturating_sub(*s).max(0) as u64,
                    _ => 1,
                };
                size = size
                    .saturating_add(measure_expr(start, sizes, loops))
                    .saturating_add(measure_expr(end, sizes, loops))
                    .saturating_add(trips.saturating_mul(measure_block(body, sizes, loops)));
            }
        }
    }
    if let Some(tail) = &block.tail {
        size = size.saturating_add(measure_expr(tail, sizes, loops));
    }
    size
}

fn measure_expr(expr: &Expr, sizes: &[u64], loops: Loops) -> u64 {
    let own = match &expr.kind {
        ExprKind::Call { function, .. } => sizes[function.0 as usize],
        _ => 1,
    };
    let children = match &expr.kind {
        ExprKind::Const(_) | ExprKind::Local(_) | ExprKind::Global(_) => 0,
        // Each element is lowered to a constant where the array is an
        // argument (spline knots); a table read (`Index`) shares its table.
        ExprKind::Array(values) => values.len() as u64,
        ExprKind::Unary(_, a) | ExprKind::Convert(_, a) | ExprKind::Index { index: a, .. } => {
            measure_expr(a, sizes, loops)
        }
        ExprKind::Swizzle { base, .. } => measure_expr(base, sizes, loops),
        ExprKind::Binary(_, a, b) => {
            measure_expr(a, sizes, loops).saturating_add(measure_expr(b, sizes, loops))
        }
        ExprKind::Call { args, .. } | ExprKind::Builtin { args, .. } | ExprKind::Record(args) => {
            args.iter().fold(0u64, |sum, arg| {
                sum.saturating_add(measure_expr(arg, sizes, loops))
            })
        }
        ExprKind::If {
            cond,
            then_branch,
            else_branch,
        } => measure_expr(cond, sizes, loops)
            .saturating_add(measure_block(then_branch, sizes, loops))
            .saturating_add(
                else_branch
                    .as_deref()
                    .map_or(0, |b| measure_block(b, sizes, loops)),
            ),
        ExprKind::Block(block) => measure_block(block, sizes, loops),
    };
    own.saturating_add(children)
}

/// What one trip of a loop with this body is charged against
/// [`MAX_SAMPLE_WORK`]: its size, a nested loop with literal bounds counted
/// as its trips times its body (so two nested constant loops are refused
/// before the outer one starts), any other nested loop's body once. A
/// nested loop also charges its own trips when it starts: the budget is an
/// upper bound on the work, never an undercount.
pub fn loop_weight(body: &Block, sizes: &[u64]) -> u64 {
    measure_block(body, sizes, Loops::ConstantTrips)
}

/// Calls `f` on every expression of `block`, outermost first, in source order.
pub fn visit_block(block: &Block, f: &mut dyn FnMut(&Expr)) {
    for stmt in &block.stmts {
        match &stmt.kind {
            StmtKind::Let { value, .. }
            | StmtKind::LetRecord { value, .. }
            | StmtKind::Assign { value, .. }
            | StmtKind::Return(value)
            | StmtKind::Expr(value) => visit_expr(value, f),
            StmtKind::Break | StmtKind::Continue => {}
            StmtKind::For {
                start, end, body, ..
            } => {
                visit_expr(start, f);
                visit_expr(end, f);
                visit_block(body, f);
            }
        }
    }
    if let Some(tail) = &block.tail {
        visit_expr(tail, f);
    }
}

/// Calls `f` on `expr` and every expression inside it, outermost first.
pub fn visit_expr(expr: &Expr, f: &mut dyn FnMut(&Expr)) {
    f(expr);
    match &expr.kind {
        ExprKind::Const(_) | ExprKind::Local(_) | ExprKind::Global(_) | ExprKind::Array(_) => {}
        ExprKind::Unary(_, a) | ExprKind::Convert(_, a) | ExprKind::Index { index: a, .. } => {
            visit_expr(a, f)
        }
        ExprKind::Swizzle { base, .. } => visit_expr(base, f),
        ExprKind::Binary(_, a, b) => {
            visit_expr(a, f);
            visit_expr(b, f);
        }
        ExprKind::Call { args, .. } | ExprKind::Builtin { args, .. } | ExprKind::Record(args) => {
            for arg in args {
                visit_expr(arg, f);
            }
        }
        ExprKind::If {
            cond,
            then_branch,
            else_branch,
        } => {
            visit_expr(cond, f);
            visit_block(then_branch, f);
            if let Some(else_branch) = else_branch {
                visit_block(else_branch, f);
            }
        }
        ExprKind::Block(block) => visit_block(block, f),
    }
}

/// Adds `trips` × `weight` to a lane's `work` (saturating) and says whether
/// it is still within [`MAX_SAMPLE_WORK`]: the one rule the VM and the
/// evaluator charge loops by.
pub fn charge_loop(work: &mut u64, trips: i64, weight: u64) -> bool {
    let trips = trips.max(0) as u64;
    *work = work.saturating_add(trips.saturating_mul(weight));
    *work <= MAX_SAMPLE_WORK
}

/// The runtime error of a sample over [`MAX_SAMPLE_WORK`].
pub fn over_work_budget_message() -> String {
    format!(
        "this sample would execute more than {MAX_SAMPLE_WORK} operations \
         (each loop costs its trips times the size of its body)"
    )
}
