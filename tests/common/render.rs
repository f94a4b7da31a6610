//! Scenes from TOML text, renders in either integrator, and a texture that
//! records what it was asked to shade.

use glam::Vec3;
use std::path::Path;
use std::sync::{Arc, Mutex};
use texl::render::shading::{OutputKind, ShadingBatch, SurfaceTexture, TextureOutputs};
use texl::render::{
    Image, NoTextureFactory, OutputDesc, RenderMode, RenderOptions, Scene, parse_scene,
    render_scene,
};

/// Both integrators, for the tests whose answer does not depend on which.
pub const MODES: [RenderMode; 2] = [RenderMode::Trace, RenderMode::Raster];

/// A scene from TOML text with no `.texl` textures (materials are plain
/// colours unless a test installs a texture).
pub fn scene_from(text: &str) -> Scene {
    parse_scene(text, Path::new("test.toml"), &NoTextureFactory).expect("test scene parses")
}

/// Renders `scene` at its own size and sample count in `mode`; no sample
/// may have been NaN or ∞, and every pixel must be finite.
pub fn render(scene: &Scene, mode: RenderMode, threads: Option<usize>) -> Image {
    let output = render_scene(
        scene,
        &RenderOptions {
            mode,
            threads,
            ..RenderOptions::default()
        },
    )
    .unwrap();
    assert_eq!(output.stats.nan_samples + output.stats.infinite_samples, 0);
    assert!(output.image.pixels.iter().all(|p| p.is_finite()));
    output.image
}

/// What [`FootprintRecorder`] saw of one shaded sample.
#[derive(Clone, Copy, Debug)]
pub struct RecordedSample {
    pub footprint: f32,
    /// |duv/dx|.
    pub duvdx: f32,
    pub p_world: Vec3,
    /// The length of the batch the sample came in.
    pub batch_len: usize,
}

/// A white texture that records every sample it shades.
pub struct FootprintRecorder {
    outputs: Vec<OutputDesc>,
    pub samples: Mutex<Vec<RecordedSample>>,
}

impl FootprintRecorder {
    pub fn new() -> Arc<FootprintRecorder> {
        Arc::new(FootprintRecorder {
            outputs: vec![OutputDesc::new("color", OutputKind::Color)],
            samples: Mutex::new(Vec::new()),
        })
    }
}

impl SurfaceTexture for FootprintRecorder {
    fn outputs(&self) -> &[OutputDesc] {
        &self.outputs
    }
    fn evaluate(&self, batch: &ShadingBatch, out: &mut TextureOutputs) {
        let mut samples = self.samples.lock().unwrap();
        for lane in 0..batch.len() {
            samples.push(RecordedSample {
                footprint: batch.footprint[lane],
                duvdx: batch.duvdx[lane].length(),
                p_world: batch.p_world[lane],
                batch_len: batch.len(),
            });
            out.color_mut(0)[lane] = Vec3::ONE;
        }
    }
}
