//! Features built on top of the renderer, which nothing below imports: the
//! quality knobs and presets (`quality`), what a render computed
//! (`stats`, behind `--stats`), image error metrics (`metrics`), the frame
//! loop of `texl animate` (`animate`) and the joining of frames rendered
//! apart (`assemble`), the unlit slice of a texture
//! (`slice`), the measured study of every knob (`tradeoff`), and the
//! shard files of a render cut across machines (`shard`, behind `texl
//! render --shard` and `texl merge`).

pub mod animate;
pub mod assemble;
pub mod metrics;
pub mod quality;
pub mod shard;
pub mod slice;
pub mod stats;
pub mod tradeoff;
