//! The recursion check: texl has no recursion, so every script terminates.

use crate::check::typed::*;

use super::Checker;

impl<'a> Checker<'a> {
    /// Report every call-graph cycle once: recursion is not allowed, so
    /// every script terminates.
    pub(super) fn check_recursion(&mut self) {
        // Depth-first search with colours, iterative to keep the stack small.
        #[derive(Clone, Copy, PartialEq)]
        enum Colour {
            White,
            Grey,
            Black,
        }
        let n = self.calls.len();
        let mut colour = vec![Colour::White; n];
        let mut reported = vec![false; n];
        let mut cycles: Vec<(FunctionId, FunctionId, Span, Vec<FunctionId>)> = Vec::new();
        for root in 0..n {
            if colour[root] != Colour::White {
                continue;
            }
            let mut stack: Vec<(usize, usize)> = vec![(root, 0)];
            colour[root] = Colour::Grey;
            while let Some(&mut (node, ref mut next)) = stack.last_mut() {
                if *next < self.calls[node].len() {
                    let (callee, call_span) = self.calls[node][*next];
                    *next += 1;
                    let callee_index = callee.0 as usize;
                    match colour[callee_index] {
                        Colour::White => {
                            colour[callee_index] = Colour::Grey;
                            stack.push((callee_index, 0));
                        }
                        Colour::Grey => {
                            let path: Vec<FunctionId> = stack
                                .iter()
                                .map(|(f, _)| FunctionId(*f as u32))
                                .skip_while(|f| f.0 as usize != callee_index)
                                .collect();
                            if !reported[callee_index] {
                                reported[callee_index] = true;
                                cycles.push((FunctionId(node as u32), callee, call_span, path));
                            }
                        }
                        Colour::Black => {}
                    }
                } else {
                    colour[node] = Colour::Black;
                    stack.pop();
                }
            }
        }
        for (caller, callee, call_span, path) in cycles {
            let caller_sig = &self.signatures[caller.0 as usize];
            let file = caller_sig.file;
            let names: Vec<String> = path
                .iter()
                .map(|f| format!("`{}`", self.signatures[f.0 as usize].name))
                .collect();
            let callee_name = self.signatures[callee.0 as usize].name.clone();
            let message = if caller == callee {
                format!("recursion is not allowed: `{callee_name}` calls itself")
            } else {
                format!(
                    "recursion is not allowed: {} -> `{callee_name}` form a cycle",
                    names.join(" -> ")
                )
            };
            self.error(file, call_span, message).hint = Some(
                "texl has no recursion so every script terminates; use a `for` loop".to_string(),
            );
        }
    }
}
