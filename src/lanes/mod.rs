//! The bottom layer of the language's evaluators: what constant folding,
//! the VM, the IR interpreter and the reference evaluator share, so that
//! they agree bit for bit.
//!
//! [`real`] is the lane float type (`f32`, `f64`), [`intrinsic`] the
//! lane-level builtins, [`semantics`] what each computes
//! ([`eval_intrinsic`], the one definition of every lane builtin),
//! [`noise_calls`] the language's binding of the noise library
//! ([`pattern_calls`] of its cellular family), and
//! [`scalar`] one lane of a value in the scalar evaluators.
//!
//! **Invariant:** `lanes/` depends only on `noise/`; it knows nothing of
//! the syntax, the checker, the IR or the VM.

pub mod intrinsic;
pub mod noise_calls;
pub mod pattern_calls;
pub mod real;
pub mod scalar;
pub mod semantics;

pub use intrinsic::{GradientKernel, Intrinsic};
pub use real::Real;
pub use scalar::Scalar;
pub use semantics::{
    div_int, eval_intrinsic, gather_index, rem_int, safe_div, shift_left, shift_right,
};
