//! `texl tradeoff`: what each quality knob buys and costs, measured.
//!
//! A scene is rendered once at a high-quality **reference** (256 spp by
//! default, f64 texture evaluation, every octave, AD bump, trilinear
//! mip-mapping, the ray tracer), then once per setting of each **knob**,
//! changing one knob at a time from a **baseline** (16 spp and the default
//! [`RenderQuality`](crate::render::studies::quality::RenderQuality)). Every render is timed in the same run, and its error
//! against the reference measured ([`super::metrics`]: RMSE and PSNR in
//! linear colour, SSIM on the displayed luma).
//!
//! The knobs are one table, [`KNOBS`](knobs::KNOBS): each names the scene feature it
//! needs (a knob that cannot change the picture, such as mip-mapping in a
//! scene without image textures, is skipped and the report says why) and
//! its settings, each a function applying it to a [`RenderSetup`](knobs::RenderSetup). One loop
//! renders them all (`run`); `features` finds what the scene has that a
//! knob needs.
//!
//! One knob, `adaptive`, renders to a target PSNR (adaptive sampling)
//! instead of a sample count, so it is measured beside fixed spp.
//!
//! [`frontier`] reads across the knobs: the time each needs to reach a
//! PSNR level, and the Pareto front of time against PSNR. [`report`]
//! turns a [`TradeoffRun`](run::TradeoffRun) into the report directory: the
//! Markdown tables, the time-vs-PSNR plot ([`figures`]), every setting's
//! image and a labelled contact sheet.

pub mod features;
mod figures;
pub mod frontier;
pub mod knobs;
pub mod report;
pub mod run;

pub use report::{REPORT_MARKER, WriteReportError, check_report_directory, write_report};
