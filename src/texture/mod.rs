//! (module texture: not yet built)
