//! (module render: not yet built)
