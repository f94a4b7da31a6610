//! (module check: not yet built)
