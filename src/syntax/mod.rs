//! (module syntax: not yet built)
