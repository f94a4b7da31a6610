//! The intermediate representation between the typed AST and the bytecode.
//!
//! # Shape
//!
//! A texture lowers to one [`Function`]: a tree of structured statements
//! ([`Stmt`]) over **scalar lanes**. Every vector (`vec2`, `vec3`, `color`)
//! is lowered to one value per component, because the VM stores registers as
//! structure-of-arrays batches (`[R; LANES]` per register) and a scalar-lane
//! IR maps onto that directly: `p * 4.0` on a `vec3` is three `MulF`
//! instructions each running over the whole batch, with no shuffles.
//!
//! Values ([`ValueId`]) are typed ([`ScalarType`]) and come in two kinds:
//!
//! - **SSA temporaries**: defined exactly once, visible only inside the
//!   region (statement list) that defines them and the regions nested in it.
//!   All passes may fold, merge and delete them freely.
//! - **Mutable variables** (`ValueInfo::mutable`): `let mut` locals, the
//!   results of `if` expressions and loop counters. They may be assigned in
//!   several places, including inside `if` and `for` bodies; the VM writes
//!   them under the current lane mask. Passes treat them conservatively
//!   (see [`promote`] for how straight-line ones become SSA again).
//!
//! User functions are inlined by the lowering, so a `Function` has no calls
//! other than [`Intrinsic`](crate::lanes::Intrinsic)s.
//!
//! # Control flow
//!
//! `if`/`else` and `for` stay structured ([`StmtKind::If`], [`StmtKind::For`])
//! so the emitter can compute lane masks statically. A `for` loop whose bounds
//! are constants and whose trip count is at most `MAX_UNROLL_TRIPS` (and
//! whose unrolled size stays under `MAX_UNROLLED_STATEMENTS`, both in
//! [`unroll`]) is unrolled; every other loop is kept, and a loop whose trip
//! count for any active lane exceeds [`MAX_LOOP_TRIPS`] stops evaluation
//! with a runtime error carrying the loop's span.
//!
//! # Passes (each its own module, each tested on its own)
//!
//! [`fold`] (constant folding, builtins of constant arguments included),
//! [`unroll`] (constant `if` and small constant loops), [`promote`]
//! (straight-line mutable variables back to SSA), [`cse`], [`dce`],
//! [`specialise`] (bind constant parameters and the used outputs, then run
//! the pipeline) and [`footprint`] (footprint lanes for band-limited noise);
//! [`optimise`] is the standard sequence of the first five.
//!
//! # Files
//!
//! `function.rs` holds the IR's types and `builder.rs` the [`Builder`], both
//! re-exported here; this file holds nothing else, so every pass can import
//! the IR from `super` without a loop back to it.

pub mod autodiff;
mod builder;
pub mod cse;
pub mod dce;
pub mod fold;
pub mod footprint;
mod function;
pub mod interp;
pub mod lower;
pub mod optimise;
pub mod print;
pub mod promote;
pub mod quality;
pub mod specialise;
pub mod split;
pub mod unroll;
pub mod validate;

pub use builder::Builder;
pub use function::{
    BinaryOp, Constant, Function, GlobalLane, MAX_LOOP_TRIPS, Op, OutputInfo, ParamInfo,
    ScalarType, ScreenAxis, SourceSpan, Stmt, StmtKind, UnaryOp, ValueId, ValueInfo, const_lanes,
    gather_index, lane_types,
};
