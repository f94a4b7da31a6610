//! Features built on top of the renderer, which nothing below imports: the
//! quality knobs and presets (`quality`), what a render computed
//! (`stats`, behind `--stats`), image error metrics (`metrics`), the frame
//! loop of `texl animate` (`animate`), the unlit slice of a texture
//! (`slice`), and the measured study of every knob (`tradeoff`).

pub mod animate;
pub mod metrics;
pub mod quality;
pub mod slice;
pub mod stats;
pub mod tradeoff;
