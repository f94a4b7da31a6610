//! The standard pass pipeline over a [`Function`].

use super::function::Function;
use super::{cse, dce, fold, promote, unroll};

/// The standard pass pipeline, run after lowering and again after
/// specialisation: constant folding, constant control flow and small-loop
/// unrolling, promotion of straight-line variables, folding again, CSE and
/// dead-code elimination, repeated until nothing changes (at most a few
/// rounds; each pass only shrinks or simplifies the function).
pub fn optimise(function: &mut Function) {
    for _round in 0..8 {
        let before = function.clone();
        fold::fold_constants(function);
        unroll::unroll(function);
        promote::promote_variables(function);
        fold::fold_constants(function);
        cse::eliminate_common_subexpressions(function);
        dce::eliminate_dead_code(function);
        if *function == before {
            break;
        }
    }
}
