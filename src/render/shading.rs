//! The interface between the renderer and textures: a structure-of-arrays
//! batch of shading samples in, named outputs out.
//!
//! The renderer never knows what a texture is made of. A `.texl` script
//! compiled for the VM and the native test textures below both implement
//! [`SurfaceTexture`]; the renderer fills a [`ShadingBatch`] of up to
//! [`SHADING_BATCH_SIZE`] samples and asks for all of them at once, so a
//! batched VM can run each instruction across the whole batch.
//!
//! What a texture reports of itself for `texl render --stats`
//! ([`TextureStats`]) is part of the interface too, so that the statistics
//! (a study on top of the renderer) depend on textures, not the reverse.

use glam::{DVec3, Vec2, Vec3, Vec3A};
use std::path::PathBuf;

/// How many shading samples the renderer gathers before calling a texture.
/// 64 keeps a batch's registers inside L1 for a VM with a few dozen
/// registers, and is large enough to amortise per-call dispatch.
pub const SHADING_BATCH_SIZE: usize = 64;

/// The type of one texture output.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputKind {
    Float,
    Color,
}

/// A named output of a texture (`color`, `height`, ...) and its type.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OutputDesc {
    pub name: String,
    pub kind: OutputKind,
}

impl OutputDesc {
    pub fn new(name: impl Into<String>, kind: OutputKind) -> Self {
        Self {
            name: name.into(),
            kind,
        }
    }
}

/// A batch of shading samples, one entry per lane in every array.
///
/// Spaces: `p_object`, `n_object`, `dpdx_object`, `dpdy_object`,
/// `centroid_object` and `footprint` are in the object space of the surface
/// that was hit (solid textures are carved from the object, Watt §8.7);
/// every other vector is in world space. `incident` points from the eye
/// (or the previous bounce) towards the surface. The differentials are
/// per *sample spacing*: the camera's pixel differentials scaled by
/// 1/sqrt(spp) as in pbrt's `ScaleDifferentials`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ShadingBatch {
    pub p_object: Vec<Vec3>,
    pub p_world: Vec<Vec3>,
    /// Shading normal, world space, unit length, facing the incident ray.
    pub n_world: Vec<Vec3>,
    /// Shading normal in object space, unit length (same side as `n_world`).
    pub n_object: Vec<Vec3>,
    /// Geometric normal, world space, unit length, facing the incident ray.
    pub ng_world: Vec<Vec3>,
    pub incident: Vec<Vec3>,
    pub uv: Vec<Vec2>,
    /// World-space partial derivatives of P with respect to u and v, with
    /// `dpdu × dpdv` on the outward side of the surface.
    pub dpdu: Vec<Vec3>,
    pub dpdv: Vec<Vec3>,
    /// Object-space change of P to the neighbouring sample in x and y.
    pub dpdx_object: Vec<Vec3>,
    pub dpdy_object: Vec<Vec3>,
    /// Change of uv to the neighbouring sample in x and y (for mip-mapping).
    pub duvdx: Vec<Vec2>,
    pub duvdy: Vec<Vec2>,
    pub time: Vec<f32>,
    /// Filter width in object space, [`footprint_of_differentials`] of
    /// `dpdx_object` and `dpdy_object`: what band-limited noise is limited
    /// by (Watt §8.7.2). Zero when unknown.
    pub footprint: Vec<f32>,
    pub centroid_object: Vec<Vec3>,
    /// Index of the scene object that was hit, for textures that care.
    pub object_index: Vec<u32>,
    /// The exact (f64) world point `p_world` is measured from: lane i's
    /// world position is `p_world_origin + p_world[i]`, so a renderer that
    /// works relative to the camera keeps f32 offsets small however far the
    /// scene is from the world origin. Zero when positions are absolute.
    pub p_world_origin: DVec3,
    /// The exact (f64) point `p_object` and `centroid_object` are measured
    /// from, in the same space as they are (object space, or texture space
    /// once `TextureSpace` has rewritten the batch). Zero when absolute.
    pub p_object_origin: DVec3,
}

impl ShadingBatch {
    pub fn with_capacity(capacity: usize) -> Self {
        let mut batch = Self::default();
        batch.reserve(capacity);
        batch
    }

    fn reserve(&mut self, capacity: usize) {
        self.p_object.reserve(capacity);
        self.p_world.reserve(capacity);
        self.n_world.reserve(capacity);
        self.n_object.reserve(capacity);
        self.ng_world.reserve(capacity);
        self.incident.reserve(capacity);
        self.uv.reserve(capacity);
        self.dpdu.reserve(capacity);
        self.dpdv.reserve(capacity);
        self.dpdx_object.reserve(capacity);
        self.dpdy_object.reserve(capacity);
        self.duvdx.reserve(capacity);
        self.duvdy.reserve(capacity);
        self.time.reserve(capacity);
        self.footprint.reserve(capacity);
        self.centroid_object.reserve(capacity);
        self.object_index.reserve(capacity);
    }

    pub fn len(&self) -> usize {
        self.p_object.len()
    }

    /// Lane `lane`'s exact object-space (or texture-space) point:
    /// `p_object_origin + p_object[lane]`.
    pub fn p_object_absolute(&self, lane: usize) -> DVec3 {
        self.p_object_origin + self.p_object[lane].as_dvec3()
    }

    /// Lane `lane`'s exact world point: `p_world_origin + p_world[lane]`.
    pub fn p_world_absolute(&self, lane: usize) -> DVec3 {
        self.p_world_origin + self.p_world[lane].as_dvec3()
    }

    /// [`Self::p_object_absolute`] rounded to f32, for code that works on
    /// absolute f32 points: with a zero origin the lane itself, bit for bit
    /// (signed zeros included).
    pub fn p_object_rounded(&self, lane: usize) -> Vec3 {
        if self.p_object_origin == DVec3::ZERO {
            self.p_object[lane]
        } else {
            self.p_object_absolute(lane).as_vec3()
        }
    }

    /// [`Self::p_world_absolute`] rounded to f32, as `p_object_rounded`.
    pub fn p_world_rounded(&self, lane: usize) -> Vec3 {
        if self.p_world_origin == DVec3::ZERO {
            self.p_world[lane]
        } else {
            self.p_world_absolute(lane).as_vec3()
        }
    }

    pub fn is_empty(&self) -> bool {
        self.p_object.is_empty()
    }

    pub fn clear(&mut self) {
        self.p_object.clear();
        self.p_world.clear();
        self.n_world.clear();
        self.n_object.clear();
        self.ng_world.clear();
        self.incident.clear();
        self.uv.clear();
        self.dpdu.clear();
        self.dpdv.clear();
        self.dpdx_object.clear();
        self.dpdy_object.clear();
        self.duvdx.clear();
        self.duvdy.clear();
        self.time.clear();
        self.footprint.clear();
        self.centroid_object.clear();
        self.object_index.clear();
        self.p_world_origin = DVec3::ZERO;
        self.p_object_origin = DVec3::ZERO;
    }

    /// Appends one sample; every array grows by one.
    pub fn push(&mut self, sample: &ShadingSample) {
        self.p_object.push(sample.p_object);
        self.p_world.push(sample.p_world);
        self.n_world.push(sample.n_world);
        self.n_object.push(sample.n_object);
        self.ng_world.push(sample.ng_world);
        self.incident.push(sample.incident);
        self.uv.push(sample.uv);
        self.dpdu.push(sample.dpdu);
        self.dpdv.push(sample.dpdv);
        self.dpdx_object.push(sample.dpdx_object);
        self.dpdy_object.push(sample.dpdy_object);
        self.duvdx.push(sample.duvdx);
        self.duvdy.push(sample.duvdy);
        self.time.push(sample.time);
        self.footprint.push(sample.footprint);
        self.centroid_object.push(sample.centroid_object);
        self.object_index.push(sample.object_index);
    }

    /// Sets every array to `len` lanes (new lanes zeroed) and returns them
    /// for writing in place, lane by lane: a batch filled this way is the
    /// batch pushing the same samples in order builds, without `push`'s
    /// capacity check per array per sample.
    pub fn lanes_mut(&mut self, len: usize) -> ShadingBatchLanes<'_> {
        self.p_object.resize(len, Vec3::ZERO);
        self.p_world.resize(len, Vec3::ZERO);
        self.n_world.resize(len, Vec3::ZERO);
        self.n_object.resize(len, Vec3::ZERO);
        self.ng_world.resize(len, Vec3::ZERO);
        self.incident.resize(len, Vec3::ZERO);
        self.uv.resize(len, Vec2::ZERO);
        self.dpdu.resize(len, Vec3::ZERO);
        self.dpdv.resize(len, Vec3::ZERO);
        self.dpdx_object.resize(len, Vec3::ZERO);
        self.dpdy_object.resize(len, Vec3::ZERO);
        self.duvdx.resize(len, Vec2::ZERO);
        self.duvdy.resize(len, Vec2::ZERO);
        self.time.resize(len, 0.0);
        self.footprint.resize(len, 0.0);
        self.centroid_object.resize(len, Vec3::ZERO);
        self.object_index.resize(len, 0);
        ShadingBatchLanes {
            p_object: &mut self.p_object,
            p_world: &mut self.p_world,
            n_world: &mut self.n_world,
            n_object: &mut self.n_object,
            ng_world: &mut self.ng_world,
            incident: &mut self.incident,
            uv: &mut self.uv,
            dpdu: &mut self.dpdu,
            dpdv: &mut self.dpdv,
            dpdx_object: &mut self.dpdx_object,
            dpdy_object: &mut self.dpdy_object,
            duvdx: &mut self.duvdx,
            duvdy: &mut self.duvdy,
            time: &mut self.time,
            footprint: &mut self.footprint,
            centroid_object: &mut self.centroid_object,
            object_index: &mut self.object_index,
        }
    }
}

/// A [`ShadingBatch`]'s arrays, all of one length, for writing lanes in
/// place ([`ShadingBatch::lanes_mut`]).
pub struct ShadingBatchLanes<'a> {
    p_object: &'a mut [Vec3],
    p_world: &'a mut [Vec3],
    n_world: &'a mut [Vec3],
    n_object: &'a mut [Vec3],
    ng_world: &'a mut [Vec3],
    incident: &'a mut [Vec3],
    uv: &'a mut [Vec2],
    dpdu: &'a mut [Vec3],
    dpdv: &'a mut [Vec3],
    dpdx_object: &'a mut [Vec3],
    dpdy_object: &'a mut [Vec3],
    duvdx: &'a mut [Vec2],
    duvdy: &'a mut [Vec2],
    time: &'a mut [f32],
    footprint: &'a mut [f32],
    centroid_object: &'a mut [Vec3],
    object_index: &'a mut [u32],
}

impl ShadingBatchLanes<'_> {
    /// Overwrites lane `lane` of every array with `sample`. Always
    /// inlined, so a sample built where it is stored never goes through
    /// memory.
    #[inline(always)]
    pub fn set(&mut self, lane: usize, sample: &ShadingSample) {
        self.p_object[lane] = sample.p_object;
        self.p_world[lane] = sample.p_world;
        self.n_world[lane] = sample.n_world;
        self.n_object[lane] = sample.n_object;
        self.ng_world[lane] = sample.ng_world;
        self.incident[lane] = sample.incident;
        self.uv[lane] = sample.uv;
        self.dpdu[lane] = sample.dpdu;
        self.dpdv[lane] = sample.dpdv;
        self.dpdx_object[lane] = sample.dpdx_object;
        self.dpdy_object[lane] = sample.dpdy_object;
        self.duvdx[lane] = sample.duvdx;
        self.duvdy[lane] = sample.duvdy;
        self.time[lane] = sample.time;
        self.footprint[lane] = sample.footprint;
        self.centroid_object[lane] = sample.centroid_object;
        self.object_index[lane] = sample.object_index;
    }
}

/// A sample's scalar footprint from its differentials to the neighbouring
/// samples in x and y: the mean of their lengths. pbrt takes the larger;
/// on a surface seen at a grazing angle that is the long axis of a thin
/// footprint, along which alone the pixel averages, and band-limiting by it
/// drops octaves the short axis still resolves (`tests/band_limit.rs`
/// measures both; the rule itself is in `noise::fractal`).
pub fn footprint_of_differentials(dpdx: Vec3A, dpdy: Vec3A) -> f32 {
    0.5 * (dpdx.length() + dpdy.length())
}

/// One lane of a [`ShadingBatch`], as the integrators build it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ShadingSample {
    pub p_object: Vec3,
    pub p_world: Vec3,
    pub n_world: Vec3,
    pub n_object: Vec3,
    pub ng_world: Vec3,
    pub incident: Vec3,
    pub uv: Vec2,
    pub dpdu: Vec3,
    pub dpdv: Vec3,
    pub dpdx_object: Vec3,
    pub dpdy_object: Vec3,
    pub duvdx: Vec2,
    pub duvdy: Vec2,
    pub time: f32,
    pub footprint: f32,
    pub centroid_object: Vec3,
    pub object_index: u32,
}

/// One band-limited noise call as a texture made it at one sample.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BandLimitedCall {
    /// `file:line:col` of the call in the script.
    pub location: String,
    /// The builtin (`turbulence`, `fbm`).
    pub function: String,
    /// The footprint of the call's point argument.
    pub footprint: f64,
    /// The octaves the call sums at a zero footprint.
    pub max_octaves: u32,
    /// The (continuous) octave count band-limiting kept: octave k is summed
    /// in full below it and faded in the fraction above.
    pub octaves_kept: f64,
}

/// One output channel of a texture for a whole batch.
#[derive(Clone, Debug, PartialEq)]
pub enum OutputChannel {
    Float(Vec<f32>),
    Color(Vec<Vec3>),
}

/// The outputs of one texture evaluation, channel `i` matching
/// `outputs()[i]` of the texture, each `len` lanes long.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureOutputs {
    channels: Vec<OutputChannel>,
    len: usize,
}

impl TextureOutputs {
    /// Zero-filled outputs of the given shape.
    pub fn new(descs: &[OutputDesc], len: usize) -> Self {
        let channels = descs
            .iter()
            .map(|desc| match desc.kind {
                OutputKind::Float => OutputChannel::Float(vec![0.0; len]),
                OutputKind::Color => OutputChannel::Color(vec![Vec3::ZERO; len]),
            })
            .collect();
        Self { channels, len }
    }

    /// Re-sizes every channel to `len` lanes (contents unspecified but finite).
    pub fn resize(&mut self, len: usize) {
        for channel in &mut self.channels {
            match channel {
                OutputChannel::Float(values) => values.resize(len, 0.0),
                OutputChannel::Color(values) => values.resize(len, Vec3::ZERO),
            }
        }
        self.len = len;
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn channel(&self, index: usize) -> &OutputChannel {
        &self.channels[index]
    }

    pub fn channel_count(&self) -> usize {
        self.channels.len()
    }

    /// The float channel `index`. Panics if it is a colour: the texture's
    /// `outputs()` said what it is, so a mismatch is a bug in the texture.
    pub fn float_mut(&mut self, index: usize) -> &mut [f32] {
        match &mut self.channels[index] {
            OutputChannel::Float(values) => values,
            OutputChannel::Color(_) => panic!("texture output {index} is a colour, not a float"),
        }
    }

    pub fn color_mut(&mut self, index: usize) -> &mut [Vec3] {
        match &mut self.channels[index] {
            OutputChannel::Color(values) => values,
            OutputChannel::Float(_) => panic!("texture output {index} is a float, not a colour"),
        }
    }

    /// Lane `lane` of channel `index` as a colour (a float is broadcast to grey).
    pub fn color_at(&self, index: usize, lane: usize) -> Vec3 {
        match &self.channels[index] {
            OutputChannel::Float(values) => Vec3::splat(values[lane]),
            OutputChannel::Color(values) => values[lane],
        }
    }

    /// Lane `lane` of channel `index` as a float (a colour gives its luminance,
    /// Rec. 709 weights, so a colour bound to roughness still means something).
    pub fn float_at(&self, index: usize, lane: usize) -> f32 {
        match &self.channels[index] {
            OutputChannel::Float(values) => values[lane],
            OutputChannel::Color(values) => values[lane].dot(crate::texture::REC709_LUMA_F32),
        }
    }
}

/// A texture as the renderer sees it: named outputs, evaluated batch-wide.
pub trait SurfaceTexture: Send + Sync {
    /// The outputs, in the order `evaluate` fills them. Must not change.
    fn outputs(&self) -> &[OutputDesc];

    /// Fills `out` (already shaped by `outputs()` and `batch.len()` lanes
    /// long) for every lane of `batch`.
    fn evaluate(&self, batch: &ShadingBatch, out: &mut TextureOutputs);

    /// The gradient of float output `output` with respect to `p_object`
    /// for every lane (automatic differentiation, for `bump_method =
    /// "ad"`), written into `gradients[..batch.len()]`. Returns `false`
    /// when the texture cannot differentiate; the renderer then falls back
    /// to finite differences and counts the fallback.
    fn height_gradient(
        &self,
        _output: usize,
        _batch: &ShadingBatch,
        _gradients: &mut [Vec3],
    ) -> bool {
        false
    }

    /// This texture computing only the outputs named in `used` (the ones a
    /// material binds), so that whatever only the other outputs needed is
    /// dead code. `None` when the texture cannot drop outputs (a native
    /// texture computes them all anyway) or already computes exactly
    /// `used`; the bind stage then keeps it as it is. Errors are
    /// human-readable diagnostics.
    fn with_only_outputs(
        &self,
        _used: &[&str],
    ) -> Option<Result<std::sync::Arc<dyn SurfaceTexture>, String>> {
        None
    }

    /// What the texture is and costs, for `texl render --stats`.
    fn stats(&self) -> TextureStats {
        TextureStats::Native {
            outputs: self.outputs().len(),
        }
    }

    /// The runtime errors `evaluate` hit so far (a `.texl` loop over its
    /// trip limit), whose samples it filled with NaN. `None` when there
    /// were none, or the texture cannot fail.
    fn runtime_error(&self) -> Option<RuntimeErrorReport> {
        None
    }

    /// For the pixel probe: each band-limited `turbulence`/`fbm` call the
    /// texture makes at lane 0 of `batch`, with the octaves band-limiting
    /// kept. Empty for a texture without such calls (the default).
    fn band_limited_calls(&self, batch: &ShadingBatch) -> Vec<BandLimitedCall> {
        let _ = batch;
        Vec::new()
    }
}

/// The runtime errors a texture hit while rendering: how many samples had
/// one, and the first, rendered for the user (`--> file:line:col` and the
/// source line).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RuntimeErrorReport {
    pub samples: u64,
    pub first: String,
}

impl RuntimeErrorReport {
    /// How many samples hit a runtime error, then the first one as
    /// rendered (`file:line:col` and the source line).
    pub fn describe(&self) -> String {
        let plural = if self.samples == 1 { "" } else { "s" };
        format!(
            "{} sample{plural} hit a runtime error; the first:\n{}",
            self.samples,
            self.first.trim_end()
        )
    }
}

/// What a `.texl` program costs after the bind stage, and what it was before.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ProgramStats {
    /// The texture's name in its script.
    pub texture_name: String,
    /// The script the texture came from.
    pub source: PathBuf,
    /// Bytecode instructions with parameters left as run-time registers and
    /// every output kept (`texl disasm`'s "before specialisation").
    pub instructions_unspecialised: usize,
    /// Instructions with the material's parameters (and defaults) folded in,
    /// every output still kept.
    pub instructions_parameters_folded: usize,
    /// Instructions of the program that runs: parameters folded and the
    /// outputs no material input binds removed as dead code.
    pub instructions: usize,
    /// The outputs the program computes (display names, as materials bind them).
    pub outputs_kept: Vec<String>,
    /// The script's outputs that no input binds, removed by specialisation.
    pub outputs_dropped: Vec<String>,
    /// The shading globals the specialised program reads, by their language
    /// names: a subset of `P`, `N`, `I`, `uv`, `time`, `footprint`, in that order.
    pub globals_read: Vec<&'static str>,
    /// Whether the program reads the sample footprint: the footprint slice
    /// `ir::footprint` builds for band-limited noise (or a direct read of
    /// the `footprint` global). Absent means no derivative lanes at all.
    pub footprint_slice: bool,
    /// Whether any 4D (`noise(p, t)`-style) noise survived specialisation.
    pub uses_4d_noise: bool,
    /// Instructions of the gradient program for an AD bump, when the texture
    /// has one (`None`: no gradient program; AD requests fall back to FD).
    pub gradient_instructions: Option<usize>,
    /// How a batch with a non-zero texture-space origin is evaluated:
    /// `split: N noise calls` (exact lattice cell from the f64 origin, f32
    /// fraction), `f64: <why> at file:line:col` (P promoted to f64) or
    /// `unaffected` (P reaches no noise or output).
    pub far_origin: String,
    /// Batches evaluated so far with a non-zero origin: split, in f64.
    pub far_batches: [u64; 2],
}

/// A loaded image pyramid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PyramidStats {
    pub width: u32,
    pub height: u32,
    pub levels: usize,
}

/// What a texture is, for the statistics.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TextureStats {
    /// A built-in Rust texture (constant, checker, height fields, tests).
    Native { outputs: usize },
    /// An image texture; `pyramid` is `None` while nothing has been shaded
    /// with it (images load on first lookup).
    Image {
        path: PathBuf,
        pyramid: Option<PyramidStats>,
    },
    /// A `.texl` texture compiled to bytecode.
    Program(ProgramStats),
}

/// The language names of the globals a program reads, from its per-lane
/// global registers (`vm::Code::globals`, indexed by `ir::GlobalLane`).
pub fn globals_read(lanes_read: &[bool; crate::ir::GlobalLane::COUNT]) -> Vec<&'static str> {
    use crate::ir::GlobalLane as G;
    let groups: [(&'static str, &[G]); 9] = [
        ("P", &[G::Px, G::Py, G::Pz]),
        ("N", &[G::Nx, G::Ny, G::Nz]),
        ("I", &[G::Ix, G::Iy, G::Iz]),
        ("uv", &[G::U, G::V]),
        ("time", &[G::Time]),
        ("footprint", &[G::Footprint]),
        ("dPdx", &[G::DPdxX, G::DPdxY, G::DPdxZ]),
        ("dPdy", &[G::DPdyX, G::DPdyY, G::DPdyZ]),
        // Read by `Dx`/`Dy` of a value that depends on uv.
        ("duv", &[G::DuDx, G::DvDx, G::DuDy, G::DvDy]),
    ];
    groups
        .iter()
        .filter(|(_, lanes)| lanes.iter().any(|lane| lanes_read[lane.index()]))
        .map(|(name, _)| *name)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Writing lanes in place builds the batch `push` builds, every array
    /// in step, whatever the batch held before (longer or shorter).
    #[test]
    fn lanes_written_in_place_match_pushing_in_order() {
        let sample = |i: u32| {
            let f = i as f32;
            let v = |k: f32| Vec3::new(f + k, f * 2.0 + k, f * 3.0 + k);
            ShadingSample {
                p_object: v(0.1),
                p_world: v(0.2),
                n_world: v(0.3),
                n_object: v(0.4),
                ng_world: v(0.5),
                incident: v(0.6),
                uv: Vec2::new(f, -f),
                dpdu: v(0.7),
                dpdv: v(0.8),
                dpdx_object: v(0.9),
                dpdy_object: v(1.0),
                duvdx: Vec2::new(f + 0.5, f),
                duvdy: Vec2::new(f, f + 0.5),
                time: f * 0.25,
                footprint: f * 0.125,
                centroid_object: v(1.1),
                object_index: i,
            }
        };
        let samples: Vec<ShadingSample> = (1..6).map(sample).collect();
        let mut pushed = ShadingBatch::with_capacity(2);
        for s in &samples {
            pushed.push(s);
        }
        for earlier_lanes in [0, 3, 9] {
            let mut in_place = ShadingBatch::with_capacity(2);
            for i in 0..earlier_lanes {
                in_place.push(&sample(100 + i));
            }
            let mut lanes = in_place.lanes_mut(samples.len());
            for (lane, s) in samples.iter().enumerate() {
                lanes.set(lane, s);
            }
            assert_eq!(in_place.len(), samples.len());
            assert_eq!(in_place, pushed, "after {earlier_lanes} lanes");
        }
    }
}
