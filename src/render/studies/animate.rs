//! Frame sequences of time-varying textures (Watt §8.7.3: "render
//! successive slices of noise which are perpendicular to the time axis and
//! equispaced by an amount corresponding to the frame interval"), written
//! as an animated GIF or a numbered PNG sequence. Behind `texl animate`.
//!
//! Frame `i` is rendered at time `start + i / fps` through
//! [`render_scene`]; frames are rendered one after another, each one
//! threaded by the renderer, so a frame's bytes depend only on its time.
//! With `AnimationSettings::adaptive` each frame is rendered to a target
//! error instead (`integrate::adaptive::render_progressive`).

use crate::files::{OutputError, OutputFile, check_output_path};
use crate::render::film::{Image, ImageWriteError, check_image_output, write_image};
use crate::render::geometry::camera::CameraDesc;
use crate::render::geometry::mesh::TriangleMesh;
use crate::render::geometry::shape::{MeshShape, SceneObject, Shape};
use crate::render::integrate::adaptive::{
    AdaptiveError, AdaptiveOptions, ErrorSummary, render_progressive,
};
use crate::render::integrate::options::{RenderError, RenderOptions, RenderStats};
use crate::render::integrate::render_scene;
use crate::render::scene::description::{RenderSettings, Scene};
use crate::render::scene::material::Material;
use crate::render::shading::SurfaceTexture;
use glam::{Affine3A, Mat4, Vec3};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Which frames to render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnimationSettings {
    pub frames: u32,
    /// Frames per second: the time step between frames is 1 / fps.
    pub fps: f32,
    /// The time of frame 0.
    pub start: f32,
    /// Render each frame to a target error (`integrate::adaptive`) instead
    /// of at the options' fixed spp.
    pub adaptive: Option<AdaptiveOptions>,
}

impl Default for AnimationSettings {
    fn default() -> Self {
        AnimationSettings {
            frames: 24,
            fps: 12.0,
            start: 0.0,
            adaptive: None,
        }
    }
}

impl AnimationSettings {
    /// The time of frame `index`: start + index / fps.
    pub fn frame_time(&self, index: u32) -> f32 {
        (self.start as f64 + index as f64 / self.fps as f64) as f32
    }

    pub fn validate(&self) -> Result<(), AnimateError> {
        if self.frames == 0 {
            return Err(AnimateError::Settings(
                "--frames must be at least 1".to_string(),
            ));
        }
        if self.frames > MAX_FRAMES {
            return Err(AnimateError::Settings(format!(
                "{} frames is too many (at most {MAX_FRAMES})",
                self.frames
            )));
        }
        if !(self.fps.is_finite() && self.fps > 0.0) {
            return Err(AnimateError::Settings(format!(
                "--fps must be a positive number, got {}",
                self.fps
            )));
        }
        if !self.start.is_finite() {
            return Err(AnimateError::Settings(format!(
                "--start must be finite, got {}",
                self.start
            )));
        }
        if let Some(adaptive) = &self.adaptive {
            adaptive
                .validate()
                .map_err(|error| AnimateError::Adaptive(AdaptiveError::Settings(error)))?;
        }
        Ok(())
    }
}

/// A sanity limit: an hour at 24 fps.
pub const MAX_FRAMES: u32 = 86_400;

/// Where the frames go.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum AnimationTarget {
    /// One animated GIF.
    Gif(PathBuf),
    /// One PNG per frame; the pattern contains one frame-number
    /// placeholder ([`FramePlaceholder`]).
    PngSequence(String),
}

/// The printf-style frame number in a PNG-sequence path: `%d`, or `%0Nd`
/// for a number zero-padded to N digits (`%04d` → `0007`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FramePlaceholder {
    /// Byte range of the placeholder in the pattern.
    start: usize,
    end: usize,
    /// Minimum digits (0 for `%d`).
    width: usize,
}

impl FramePlaceholder {
    /// Every placeholder in `pattern`, in order.
    fn find_all(pattern: &str) -> Vec<FramePlaceholder> {
        let bytes = pattern.as_bytes();
        let mut found = Vec::new();
        let mut index = 0;
        while index < bytes.len() {
            if bytes[index] != b'%' {
                index += 1;
                continue;
            }
            let digits_start = index + 1;
            let mut cursor = digits_start;
            while cursor < bytes.len() && bytes[cursor].is_ascii_digit() {
                cursor += 1;
            }
            let digits = &pattern[digits_start..cursor];
            let padded = digits.is_empty() || digits.starts_with('0');
            if cursor < bytes.len() && bytes[cursor] == b'd' && padded {
                found.push(FramePlaceholder {
                    start: index,
                    end: cursor + 1,
                    width: digits.parse().unwrap_or(0),
                });
                index = cursor + 1;
            } else {
                index += 1;
            }
        }
        found
    }

    /// The one placeholder of a PNG-sequence pattern (`None` when there is
    /// none).
    fn of(pattern: &str) -> Result<Option<FramePlaceholder>, AnimateError> {
        match FramePlaceholder::find_all(pattern).as_slice() {
            [] => Ok(None),
            [one] => Ok(Some(*one)),
            _ => Err(AnimateError::Settings(format!(
                "{pattern}: a frame sequence needs exactly one frame number (%d or %0Nd such as %04d)"
            ))),
        }
    }
}

/// The placeholder the help and messages suggest.
pub const FRAME_NUMBER_PLACEHOLDER: &str = "%04d";

impl AnimationTarget {
    /// A path with one frame number (`%d`, `%04d`, ...) is a PNG sequence;
    /// otherwise it must end in `.gif`.
    pub fn from_path(path: &str) -> Result<AnimationTarget, AnimateError> {
        if FramePlaceholder::of(path)?.is_some() {
            let extension_ok = Path::new(path)
                .extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| e.eq_ignore_ascii_case("png"));
            if !extension_ok {
                return Err(AnimateError::Settings(format!(
                    "{path}: a frame sequence must be PNG (e.g. frames/flame_%04d.png)"
                )));
            }
            return Ok(AnimationTarget::PngSequence(path.to_string()));
        }
        let is_gif = Path::new(path)
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("gif"));
        if is_gif {
            Ok(AnimationTarget::Gif(PathBuf::from(path)))
        } else {
            Err(AnimateError::Settings(format!(
                "{path}: write an animated .gif, or a PNG sequence whose name contains a frame number such as {FRAME_NUMBER_PLACEHOLDER}"
            )))
        }
    }

    /// Checks, before rendering, that every output can be written: the GIF,
    /// or each frame of a `frames`-long sequence (`files::check_output_path`).
    pub fn check_writable(&self, frames: u32) -> Result<(), AnimateError> {
        self.check_frames_writable(0..frames)
    }

    /// [`AnimationTarget::check_writable`] of the frames numbered `frames`.
    pub fn check_frames_writable(&self, frames: std::ops::Range<u32>) -> Result<(), AnimateError> {
        match self {
            AnimationTarget::Gif(path) => check_output_path(path).map_err(AnimateError::Output),
            AnimationTarget::PngSequence(pattern) => frames.into_iter().try_for_each(|index| {
                check_image_output(&frame_path(pattern, index)).map_err(AnimateError::Write)
            }),
        }
    }
}

/// The path of frame `index` of a PNG-sequence pattern (a pattern without a
/// placeholder names every frame alike).
pub fn frame_path(pattern: &str, index: u32) -> PathBuf {
    match FramePlaceholder::find_all(pattern).first() {
        Some(placeholder) => PathBuf::from(format!(
            "{}{index:0width$}{}",
            &pattern[..placeholder.start],
            &pattern[placeholder.end..],
            width = placeholder.width
        )),
        None => PathBuf::from(pattern),
    }
}

#[derive(Debug)]
pub enum AnimateError {
    Settings(String),
    Render(RenderError),
    Adaptive(AdaptiveError),
    Write(ImageWriteError),
    Output(OutputError),
    Encode(PathBuf, image::ImageError),
}

impl std::fmt::Display for AnimateError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            AnimateError::Settings(message) => write!(f, "{message}"),
            AnimateError::Render(error) => write!(f, "{error}"),
            AnimateError::Adaptive(error) => write!(f, "{error}"),
            AnimateError::Write(error) => write!(f, "{error}"),
            AnimateError::Output(error) => write!(f, "{error}"),
            AnimateError::Encode(path, error) => write!(f, "{}: {error}", path.display()),
        }
    }
}

impl std::error::Error for AnimateError {}

/// Totals over all frames.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AnimationStats {
    pub frames: u32,
    pub width: u32,
    pub height: u32,
    pub samples_per_pixel: u32,
    pub camera_samples: u64,
    pub nan_samples: u64,
    pub infinite_samples: u64,
    /// Adaptive frames: the lowest estimated PSNR of a frame, and the
    /// mean samples per pixel over all frames.
    pub estimated_psnr_min: Option<f64>,
    pub mean_spp: Option<f64>,
    /// Rendering time alone, without encoding.
    pub render_time: Duration,
    /// Wall time including encoding and writing.
    pub elapsed: Duration,
}

/// Renders frame `index` of `scene`: `options` with its time set to the
/// frame's (to `settings.adaptive`'s target if set; its estimate then too).
pub fn render_frame(
    scene: &Scene,
    options: &RenderOptions,
    settings: &AnimationSettings,
    index: u32,
) -> Result<(Image, RenderStats, Option<ErrorSummary>), AnimateError> {
    let options = RenderOptions {
        time: Some(settings.frame_time(index)),
        ..options.clone()
    };
    if let Some(adaptive) = &settings.adaptive {
        let output = render_progressive(scene, &options, adaptive, &mut |_| {
            std::ops::ControlFlow::Continue(())
        })
        .map_err(AnimateError::Adaptive)?;
        return Ok((output.image, output.stats, Some(output.estimate)));
    }
    let output = render_scene(scene, &options).map_err(AnimateError::Render)?;
    Ok((output.image, output.stats, None))
}

/// Renders every frame and writes them to `target`. `on_frame(index)` is
/// called after each frame is written (for progress reports).
pub fn render_animation(
    scene: &Scene,
    options: &RenderOptions,
    settings: &AnimationSettings,
    target: &AnimationTarget,
    on_frame: impl FnMut(u32),
) -> Result<AnimationStats, AnimateError> {
    render_frames(
        scene,
        options,
        settings,
        target,
        0..settings.frames,
        on_frame,
    )
}

/// [`render_animation`] of some frames only (`texl animate --frames A..B`,
/// a render farm's task): frame `i` is still at `settings.frame_time(i)`
/// and written under its own number, so tasks that render parts of the
/// range write the same files as one that renders it all.
pub fn render_frames(
    scene: &Scene,
    options: &RenderOptions,
    settings: &AnimationSettings,
    target: &AnimationTarget,
    frames: std::ops::Range<u32>,
    mut on_frame: impl FnMut(u32),
) -> Result<AnimationStats, AnimateError> {
    settings.validate()?;
    let start = Instant::now();
    let mut stats = AnimationStats::default();
    let mut gif = match target {
        AnimationTarget::Gif(path) => Some(GifWriter::create(path, settings.fps)?),
        AnimationTarget::PngSequence(_) => None,
    };
    for index in frames {
        let (image, frame_stats, estimate) = render_frame(scene, options, settings, index)?;
        if let Some(estimate) = estimate {
            let lowest = stats.estimated_psnr_min.unwrap_or(f64::INFINITY);
            stats.estimated_psnr_min = Some(lowest.min(estimate.psnr));
            let frames_before = stats.frames as f64;
            let mean = stats.mean_spp.unwrap_or(0.0);
            stats.mean_spp =
                Some((mean * frames_before + estimate.mean_spp) / (frames_before + 1.0));
        }
        stats.frames += 1;
        stats.width = frame_stats.width;
        stats.height = frame_stats.height;
        stats.samples_per_pixel = stats.samples_per_pixel.max(frame_stats.samples_per_pixel);
        stats.camera_samples += frame_stats.camera_samples;
        stats.nan_samples += frame_stats.nan_samples;
        stats.infinite_samples += frame_stats.infinite_samples;
        stats.render_time += frame_stats.elapsed;
        match (&mut gif, target) {
            (Some(gif), _) => gif.add_frame(&image)?,
            (None, AnimationTarget::PngSequence(pattern)) => {
                write_image(&image, &frame_path(pattern, index)).map_err(AnimateError::Write)?
            }
            (None, AnimationTarget::Gif(_)) => unreachable!("the GIF writer was created above"),
        }
        on_frame(index);
    }
    if let Some(gif) = gif {
        gif.finish()?;
    }
    stats.elapsed = start.elapsed();
    Ok(stats)
}

/// An animated GIF built frame by frame in memory and written by
/// [`GifWriter::finish`] to a temporary file beside the target, renamed
/// over it once complete, so a failed render never leaves a truncated GIF
/// under the real name.
///
/// Each frame gets its own 256-colour palette, chosen by NeuQuant (the
/// `gif` crate's quantiser): a flame is mostly reds, oranges and yellows,
/// and a per-frame palette spends its entries on exactly the colours of
/// that frame, where one global palette would band the gradients.
pub struct GifWriter {
    encoder: image::codecs::gif::GifEncoder<SharedBytes>,
    bytes: SharedBytes,
    path: PathBuf,
    delay: image::Delay,
}

/// The GIF's bytes, shared with the encoder (which keeps its writer until
/// dropped, and writes the GIF trailer then).
#[derive(Clone, Default)]
pub struct SharedBytes(Arc<std::sync::Mutex<Vec<u8>>>);

impl std::io::Write for SharedBytes {
    fn write(&mut self, data: &[u8]) -> std::io::Result<usize> {
        self.0
            .lock()
            .map_err(|_| std::io::Error::other("GIF buffer lock poisoned"))?
            .extend_from_slice(data);
        Ok(data.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// NeuQuant sampling speed, 1 (best) to 30 (fastest). 5 keeps gradients
/// smooth at a small fraction of a frame's render time.
const GIF_QUANTISER_SPEED: i32 = 5;

impl GifWriter {
    pub fn create(path: &Path, fps: f32) -> Result<GifWriter, AnimateError> {
        let bytes = SharedBytes::default();
        let mut encoder =
            image::codecs::gif::GifEncoder::new_with_speed(bytes.clone(), GIF_QUANTISER_SPEED);
        encoder
            .set_repeat(image::codecs::gif::Repeat::Infinite)
            .map_err(|error| AnimateError::Encode(path.into(), error))?;
        // GIF delays are whole centiseconds; the encoder rounds 1/fps to them.
        let delay = image::Delay::from_saturating_duration(Duration::from_secs_f64(
            1.0 / f64::from(fps.max(1e-3)),
        ));
        Ok(GifWriter {
            encoder,
            bytes,
            path: path.into(),
            delay,
        })
    }

    /// Appends one frame (linear RGB, encoded to sRGB like the PNGs).
    pub fn add_frame(&mut self, image: &Image) -> Result<(), AnimateError> {
        self.add_srgb8_frame(image.width, image.height, &image.to_srgb8())
    }

    /// Appends one frame of 8-bit sRGB bytes, RGB interleaved (a PNG
    /// frame read back: the same bytes [`GifWriter::add_frame`] encodes).
    pub fn add_srgb8_frame(
        &mut self,
        width: u32,
        height: u32,
        rgb: &[u8],
    ) -> Result<(), AnimateError> {
        let rgba: Vec<u8> = rgb
            .chunks_exact(3)
            .flat_map(|rgb| [rgb[0], rgb[1], rgb[2], 255])
            .collect();
        let buffer =
            image::RgbaImage::from_raw(width, height, rgba).expect("buffer size matches the image");
        self.encoder
            .encode_frame(image::Frame::from_parts(buffer, 0, 0, self.delay))
            .map_err(|error| AnimateError::Encode(self.path.clone(), error))
    }

    /// Finishes the GIF and writes it: temporary file, then rename.
    pub fn finish(self) -> Result<(), AnimateError> {
        let GifWriter {
            encoder,
            bytes,
            path,
            ..
        } = self;
        // Dropping the encoder writes the GIF trailer into `bytes`.
        drop(encoder);
        let bytes = std::mem::take(
            &mut *bytes
                .0
                .lock()
                .map_err(|_| AnimateError::Settings("GIF buffer lock poisoned".into()))?,
        );
        let mut output = OutputFile::create(&path).map_err(AnimateError::Output)?;
        use std::io::Write;
        output
            .file()
            .write_all(&bytes)
            .map_err(|error| AnimateError::Output(output.error(error)))?;
        output.commit().map_err(AnimateError::Output)
    }
}

/// The rectangle a billboard texture (a flame) is drawn on, in the
/// texture's own coordinates: x in [−half_width, half_width], y in
/// [0, height], z = 0 (Watt §8.7.3: the flame region (−b, 0)–(b, h)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BillboardRectangle {
    pub half_width: f32,
    pub height: f32,
}

impl Default for BillboardRectangle {
    fn default() -> Self {
        BillboardRectangle {
            half_width: 1.0,
            height: 2.0,
        }
    }
}

/// The scene `texl animate FILE.texl` uses for a texture with an `opacity`
/// output (a flame, a cloud layer): the rectangle facing the camera, its
/// colour self-luminous and its opacity textured, over `background`.
///
/// Self-luminous without an emission term: there are no lights and the
/// ambient intensity is 1, so the local radiance is the ambient term
/// `I_a k_d` = the texture's colour (Watt's ambient term, §6.2), and the
/// tracer's see-through ray composites it over the background with the
/// textured opacity: `α C + (1 − α) background`.
///
/// The rectangle is a two-triangle mesh whose object-space coordinates are
/// the texture's (x, y, 0), so `P` on it is the flame's own x.
pub fn billboard_scene(
    texture: Arc<dyn SurfaceTexture>,
    rectangle: BillboardRectangle,
    background: Vec3,
) -> Scene {
    let material =
        Material::matte("billboard", Vec3::ONE).with_texture_by_convention(texture.clone());
    let BillboardRectangle { half_width, height } = rectangle;
    let mut mesh = TriangleMesh::quad(1, 1);
    // [0, 1]² → [−b, b] × [0, h].
    mesh.transform(
        &(Mat4::from_translation(Vec3::new(-half_width, 0.0, 0.0))
            * Mat4::from_scale(Vec3::new(2.0 * half_width, height, 1.0))),
    );
    let object = SceneObject::new(
        Shape::Mesh(Arc::new(MeshShape::new(mesh))),
        0,
        Affine3A::IDENTITY,
    );
    // Frame the rectangle with 10% margin top and bottom: the camera on +z
    // at distance d sees a vertical extent 2 d tan(fov / 2) = 1.2 h.
    let vertical_fov_degrees: f32 = 35.0;
    let frame_height = 1.2 * height.max(2.0 * half_width / BILLBOARD_ASPECT);
    let distance = 0.5 * frame_height / (0.5 * vertical_fov_degrees.to_radians()).tan();
    let centre = Vec3::new(0.0, 0.5 * height, 0.0);
    let width_pixels = 256;
    let height_pixels = (width_pixels as f32 / BILLBOARD_ASPECT).round() as u32;
    Scene {
        camera: CameraDesc {
            look_from: (centre + Vec3::new(0.0, 0.0, distance)).as_dvec3(),
            look_at: centre.as_dvec3(),
            up: Vec3::Y,
            vertical_fov_degrees,
        },
        lights: Vec::new(),
        materials: vec![material],
        objects: vec![object],
        environment: None,
        settings: RenderSettings {
            width: width_pixels,
            height: height_pixels,
            samples_per_pixel: 4,
            background,
            ambient: Vec3::ONE,
            ..RenderSettings::default()
        },
    }
}

/// Width / height of the billboard scene's default image (2:3, portrait,
/// for an upright flame).
pub const BILLBOARD_ASPECT: f32 = 2.0 / 3.0;

/// A near-black, slightly blue night background for billboards.
pub const BILLBOARD_BACKGROUND: Vec3 = Vec3::new(0.002, 0.002, 0.004);
