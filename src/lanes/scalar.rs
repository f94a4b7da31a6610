//! One lane of a value in the scalar evaluators (the IR interpreter and the
//! reference evaluator): a float, an int or a bool.

use super::real::Real;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scalar<R> {
    F(R),
    I(i32),
    B(bool),
}

impl<R: Real> Scalar<R> {
    /// The lane as a float output: ints convert, bools are 0 or 1.
    pub fn as_real(self) -> R {
        match self {
            Scalar::F(x) => x,
            Scalar::I(i) => R::from_i32(i),
            Scalar::B(b) => {
                if b {
                    R::ONE
                } else {
                    R::ZERO
                }
            }
        }
    }

    /// The float of a lane the checker typed `float`.
    pub fn as_float(self) -> R {
        match self {
            Scalar::F(x) => x,
            other => panic!("ill-typed lane: expected a float, found {other:?}"),
        }
    }

    /// The int of a lane the checker typed `int`.
    pub fn as_int(self) -> i32 {
        match self {
            Scalar::I(i) => i,
            other => panic!("ill-typed lane: expected an int, found {other:?}"),
        }
    }
}
