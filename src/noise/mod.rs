//! (module noise: not yet built)
