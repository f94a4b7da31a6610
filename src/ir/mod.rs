//! (module ir: not yet built)
