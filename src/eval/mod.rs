//! (module eval: not yet built)
