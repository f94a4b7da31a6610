//! (module vm: not yet built)
