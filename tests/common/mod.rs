//! Helpers shared by the test files, and by the studies under `benches/`,
//! which include this folder by path. Each binary uses only a part of it.
#![allow(dead_code)]

pub mod band_limit;
pub mod cli;
pub mod noise_statistics;
pub mod psnr;
pub mod render;
pub mod rng;
