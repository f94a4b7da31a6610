//! (module builtins: not yet built)
