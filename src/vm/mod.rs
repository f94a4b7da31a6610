//! The bytecode and the batched virtual machine.
pub mod noise_bridge;
