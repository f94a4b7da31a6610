//! The compile budget: a texture whose inlined size
//! ([`crate::check::size`]) exceeds [`MAX_INLINED_SIZE`] is rejected here,
//! at the call that blew it, before lowering would try to build it (a
//! helper calling another twice, 40 levels deep, inlines 2^40 calls).

use super::Checker;
use crate::check::size::{MAX_INLINED_SIZE, visit_block};
use crate::check::typed::{ExprKind, Function, FunctionId, Span};
use crate::syntax::diagnostic::Diagnostic;

impl Checker<'_> {
    pub(super) fn check_inlined_size(
        &mut self,
        functions: &[Function],
        sizes: &[u64],
        textures: &[FunctionId],
    ) {
        for &texture in textures {
            if sizes[texture.0 as usize] <= MAX_INLINED_SIZE {
                continue;
            }
            let (function, span, message) = blame(functions, sizes, texture);
            let name = &functions[texture.0 as usize].name;
            let diagnostic = Diagnostic::error(
                functions[function.0 as usize].file,
                span,
                format!(
                    "the texture `{name}` would inline to {} operations, more than the \
                     compile budget of {MAX_INLINED_SIZE}",
                    display_size(sizes[texture.0 as usize])
                ),
            )
            .with_label(message)
            .with_hint(
                "every call of a helper function is inlined, so a function that calls another \
                 twice doubles at each level; compute a value once with `let` and reuse it",
            );
            self.diagnostics.push(diagnostic);
        }
    }
}

/// Where to report an over-budget `texture`: follow calls into callees that
/// are themselves over budget; in the last such function, the call at which
/// its running total passes the budget (or the function itself when its
/// own code is the bulk). Returns the function, the span and a label.
fn blame(functions: &[Function], sizes: &[u64], texture: FunctionId) -> (FunctionId, Span, String) {
    let mut current = texture;
    loop {
        let function = &functions[current.0 as usize];
        let mut calls: Vec<(FunctionId, Span)> = Vec::new();
        visit_block(&function.body, &mut |expr| {
            if let ExprKind::Call { function, .. } = &expr.kind {
                calls.push((*function, expr.span));
            }
        });
        let over = calls
            .iter()
            .find(|(callee, _)| sizes[callee.0 as usize] > MAX_INLINED_SIZE);
        if let Some(&(callee, _)) = over {
            current = callee;
            continue;
        }
        let mut total = 0u64;
        for &(callee, span) in &calls {
            total = total.saturating_add(sizes[callee.0 as usize]);
            if total > MAX_INLINED_SIZE {
                let callee_name = &functions[callee.0 as usize].name;
                return (
                    current,
                    span,
                    format!(
                        "this call of `{callee_name}` ({} operations) takes `{}` over the budget",
                        display_size(sizes[callee.0 as usize]),
                        function.name
                    ),
                );
            }
        }
        return (
            current,
            function.span,
            format!(
                "`{}` is {} operations on its own",
                function.name,
                display_size(sizes[current.0 as usize])
            ),
        );
    }
}

/// A size, or "more than 2^64" when it saturated.
fn display_size(size: u64) -> String {
    if size == u64::MAX {
        "more than 2^64".to_string()
    } else {
        size.to_string()
    }
}
