//! The built-in textures a scene names with `texture = { native = "..." }`:
//! [`ConstantTexture`], [`CheckerTexture`] and the height fields of
//! [`HeightTexture`] (analytic test cases for the bump stage). Each builds
//! itself from the scene's parameters (`create`, after pbrt's
//! `Texture::Create(params)`), so adding one touches this file and the
//! name table of [`create_native`].

use super::factory::ParameterValue;
use crate::noise::{FractalParams, fbm3};
use crate::render::shading::{
    OutputDesc, OutputKind, ShadingBatch, SurfaceTexture, TextureOutputs,
};
use glam::{DVec3, Vec2, Vec3};
use std::collections::BTreeMap;
use std::sync::Arc;

/// The native texture called `name`, built from its scene parameters.
/// Errors are human-readable; the scene loader positions them at the
/// `native` key.
pub fn create_native(
    name: &str,
    parameters: &BTreeMap<String, ParameterValue>,
) -> Result<Arc<dyn SurfaceTexture>, String> {
    match name {
        "constant" => Ok(Arc::new(ConstantTexture::create(parameters)?)),
        "checker" => Ok(Arc::new(CheckerTexture::create(parameters)?)),
        "ramp_height" | "fbm_height" => Ok(Arc::new(HeightTexture::create(name, parameters)?)),
        other => Err(format!(
            "unknown native texture `{other}` (known: constant, checker, ramp_height, fbm_height)"
        )),
    }
}

/// Rejects a parameter `texture` does not take, naming the ones it does.
fn check_parameter_names(
    texture: &str,
    parameters: &BTreeMap<String, ParameterValue>,
    allowed: &[&str],
) -> Result<(), String> {
    match parameters
        .keys()
        .find(|key| !allowed.contains(&key.as_str()))
    {
        Some(key) => Err(format!(
            "native texture `{texture}` has no parameter `{key}` (it takes: {})",
            allowed.join(", ")
        )),
        None => Ok(()),
    }
}

/// The colour parameter `key`: a grey number or [r, g, b], `default` when absent.
fn colour_parameter(
    parameters: &BTreeMap<String, ParameterValue>,
    key: &str,
    default: Vec3,
) -> Result<Vec3, String> {
    match parameters.get(key) {
        None => Ok(default),
        Some(ParameterValue::Vector(vector)) if vector.len() == 3 => Ok(Vec3::new(
            vector[0] as f32,
            vector[1] as f32,
            vector[2] as f32,
        )),
        Some(other) => match other.number() {
            Some(grey) => Ok(Vec3::splat(grey as f32)),
            None => Err(format!(
                "parameter `{key}` must be a colour [r, g, b], not {other}"
            )),
        },
    }
}

/// A texture with one colour output, `color`, the same everywhere.
#[derive(Clone, Debug)]
pub struct ConstantTexture {
    color: Vec3,
    outputs: Vec<OutputDesc>,
}

impl ConstantTexture {
    pub fn new(color: Vec3) -> Self {
        Self {
            color,
            outputs: vec![OutputDesc::new("color", OutputKind::Color)],
        }
    }

    /// `native = "constant"`: parameter `color` (default grey 0.8).
    pub fn create(parameters: &BTreeMap<String, ParameterValue>) -> Result<Self, String> {
        check_parameter_names("constant", parameters, &["color"])?;
        Ok(Self::new(colour_parameter(
            parameters,
            "color",
            Vec3::splat(0.8),
        )?))
    }
}

impl SurfaceTexture for ConstantTexture {
    fn outputs(&self) -> &[OutputDesc] {
        &self.outputs
    }

    fn evaluate(&self, batch: &ShadingBatch, out: &mut TextureOutputs) {
        out.color_mut(0)[..batch.len()].fill(self.color);
    }
}

/// Where a [`CheckerTexture`] reads its coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CheckerSpace {
    /// Squares in (u, v): `floor(s u) + floor(s v)` parity.
    Uv,
    /// Cubes in object space: `floor(s x) + floor(s y) + floor(s z)` parity.
    Object,
}

/// A two-colour checkerboard with outputs `color` and `mask` (0 or 1, the
/// parity, so a scene can bind it to e.g. roughness).
#[derive(Clone, Debug)]
pub struct CheckerTexture {
    pub color_even: Vec3,
    pub color_odd: Vec3,
    pub frequency: f32,
    pub space: CheckerSpace,
    outputs: Vec<OutputDesc>,
}

impl CheckerTexture {
    pub fn new(color_even: Vec3, color_odd: Vec3, frequency: f32, space: CheckerSpace) -> Self {
        Self {
            color_even,
            color_odd,
            frequency,
            space,
            outputs: vec![
                OutputDesc::new("color", OutputKind::Color),
                OutputDesc::new("mask", OutputKind::Float),
            ],
        }
    }

    /// `native = "checker"`: `color_a`, `color_b`, `frequency` (default
    /// 4) and `space` = "uv" (default) | "object".
    pub fn create(parameters: &BTreeMap<String, ParameterValue>) -> Result<Self, String> {
        check_parameter_names(
            "checker",
            parameters,
            &["color_a", "color_b", "frequency", "space"],
        )?;
        let frequency = match parameters.get("frequency") {
            None => 4.0,
            Some(other) => match other.number() {
                Some(frequency) => frequency as f32,
                None => {
                    return Err(format!(
                        "parameter `frequency` must be a number, not {other}"
                    ));
                }
            },
        };
        let space = match parameters.get("space") {
            None => CheckerSpace::Uv,
            Some(ParameterValue::Text(space)) if space == "uv" => CheckerSpace::Uv,
            Some(ParameterValue::Text(space)) if space == "object" => CheckerSpace::Object,
            Some(other) => {
                return Err(format!(
                    "parameter `space` must be \"uv\" or \"object\", not {other}"
                ));
            }
        };
        Ok(Self::new(
            colour_parameter(parameters, "color_a", Vec3::splat(0.9))?,
            colour_parameter(parameters, "color_b", Vec3::splat(0.1))?,
            frequency,
            space,
        ))
    }

    /// 1.0 on odd cells, 0.0 on even ones. `floor` (not truncation) so the
    /// pattern continues across zero instead of doubling a row there.
    pub fn parity(&self, p_object: Vec3, uv: Vec2) -> f32 {
        self.parity_from(DVec3::ZERO, p_object, uv)
    }

    /// [`Self::parity`] at the point `origin + p_object`: with a zero
    /// origin in f32 (as ever), otherwise exactly in f64, so cells far from
    /// the origin (a world-space checker in a frame near the camera) are
    /// as sharp as near it.
    pub fn parity_from(&self, origin: DVec3, p_object: Vec3, uv: Vec2) -> f32 {
        let cell_sum = match self.space {
            CheckerSpace::Uv => {
                (uv.x * self.frequency).floor() as i64 + (uv.y * self.frequency).floor() as i64
            }
            CheckerSpace::Object if origin == DVec3::ZERO => {
                let q = p_object * self.frequency;
                q.x.floor() as i64 + q.y.floor() as i64 + q.z.floor() as i64
            }
            CheckerSpace::Object => {
                let q = (origin + p_object.as_dvec3()) * f64::from(self.frequency);
                q.x.floor() as i64 + q.y.floor() as i64 + q.z.floor() as i64
            }
        };
        cell_sum.rem_euclid(2) as f32
    }
}

impl SurfaceTexture for CheckerTexture {
    fn outputs(&self) -> &[OutputDesc] {
        &self.outputs
    }

    fn evaluate(&self, batch: &ShadingBatch, out: &mut TextureOutputs) {
        for lane in 0..batch.len() {
            let parity =
                self.parity_from(batch.p_object_origin, batch.p_object[lane], batch.uv[lane]);
            out.float_mut(1)[lane] = parity;
            out.color_mut(0)[lane] = if parity > 0.5 {
                self.color_odd
            } else {
                self.color_even
            };
        }
    }
}

/// Where a native height texture reads its coordinate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HeightSpace {
    Object,
    Uv,
}

/// Which native height field.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum HeightField {
    /// `B = a·x` (object x, or u in uv space): the analytic test case.
    Ramp { slope: f32 },
    /// `B = amplitude · fbm3(frequency · P)` (object space), for bumpy
    /// plastic; `octaves` of fBm with lacunarity 2 and gain ½.
    Fbm {
        frequency: f32,
        amplitude: f32,
        octaves: u32,
    },
}

/// A native texture with one float output, `height`, and a `color` output
/// (constant) so it can also serve as the diffuse texture.
#[derive(Clone, Debug)]
pub struct HeightTexture {
    pub field: HeightField,
    pub space: HeightSpace,
    pub color: Vec3,
    outputs: Vec<OutputDesc>,
    fractal: FractalParams,
}

impl HeightTexture {
    pub fn new(field: HeightField, space: HeightSpace, color: Vec3) -> Self {
        let octaves = match field {
            HeightField::Fbm { octaves, .. } => octaves.max(1),
            HeightField::Ramp { .. } => 1,
        };
        Self {
            field,
            space,
            color,
            outputs: vec![
                OutputDesc::new("color", OutputKind::Color),
                OutputDesc::new("height", OutputKind::Float),
            ],
            fractal: FractalParams {
                max_octaves: octaves,
                ..FractalParams::default()
            },
        }
    }

    /// `native = "ramp_height"` (`slope`, default 1) or `"fbm_height"`
    /// (`frequency` 4, `amplitude` 0.05, `octaves` 4 clamped to 1–16), both
    /// with `space` = "object" (default) | "uv" and a constant `color`
    /// (default white).
    pub fn create(
        name: &str,
        parameters: &BTreeMap<String, ParameterValue>,
    ) -> Result<Self, String> {
        let number = |key: &str, default: f32| -> Result<f32, String> {
            match parameters.get(key) {
                None => Ok(default),
                Some(other) => match other.number() {
                    Some(value) if value.is_finite() => Ok(value as f32),
                    _ => Err(format!(
                        "parameter `{key}` must be a finite number, not {other}"
                    )),
                },
            }
        };
        let space = match parameters.get("space") {
            None => HeightSpace::Object,
            Some(ParameterValue::Text(space)) if space == "object" => HeightSpace::Object,
            Some(ParameterValue::Text(space)) if space == "uv" => HeightSpace::Uv,
            Some(other) => {
                return Err(format!(
                    "parameter `space` must be \"uv\" or \"object\", not {other}"
                ));
            }
        };
        let field = if name == "ramp_height" {
            check_parameter_names(name, parameters, &["slope", "space", "color"])?;
            HeightField::Ramp {
                slope: number("slope", 1.0)?,
            }
        } else {
            check_parameter_names(
                name,
                parameters,
                &["frequency", "amplitude", "octaves", "space", "color"],
            )?;
            HeightField::Fbm {
                frequency: number("frequency", 4.0)?,
                amplitude: number("amplitude", 0.05)?,
                octaves: number("octaves", 4.0)?.clamp(1.0, 16.0) as u32,
            }
        };
        Ok(Self::new(
            field,
            space,
            colour_parameter(parameters, "color", Vec3::ONE)?,
        ))
    }

    /// B at one point.
    pub fn height(&self, p_object: Vec3, uv: Vec2) -> f32 {
        let coordinate = match self.space {
            HeightSpace::Object => p_object,
            HeightSpace::Uv => Vec3::new(uv.x, uv.y, 0.0),
        };
        match self.field {
            HeightField::Ramp { slope } => slope * coordinate.x,
            HeightField::Fbm {
                frequency,
                amplitude,
                ..
            } => {
                let q = coordinate * frequency;
                amplitude * fbm3([q.x, q.y, q.z], &self.fractal)
            }
        }
    }
}

impl SurfaceTexture for HeightTexture {
    fn outputs(&self) -> &[OutputDesc] {
        &self.outputs
    }

    fn evaluate(&self, batch: &ShadingBatch, out: &mut TextureOutputs) {
        out.color_mut(0)[..batch.len()].fill(self.color);
        for lane in 0..batch.len() {
            // The height field is f32: its point is the exact one, rounded.
            let p_object = batch.p_object_rounded(lane);
            out.float_mut(1)[lane] = self.height(p_object, batch.uv[lane]);
        }
    }

    /// The ramp's gradient is exact (object space: (a, 0, 0)); the fBm has
    /// no analytic gradient here, so it answers `false` (FD fallback).
    fn height_gradient(&self, output: usize, batch: &ShadingBatch, gradients: &mut [Vec3]) -> bool {
        match (output, self.field, self.space) {
            (1, HeightField::Ramp { slope }, HeightSpace::Object) => {
                gradients[..batch.len()].fill(Vec3::new(slope, 0.0, 0.0));
                true
            }
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::shading::ShadingSample;

    #[test]
    fn checker_parity_continues_across_zero() {
        let checker = CheckerTexture::new(Vec3::ZERO, Vec3::ONE, 1.0, CheckerSpace::Uv);
        assert_eq!(checker.parity(Vec3::ZERO, Vec2::new(0.5, 0.5)), 0.0);
        assert_eq!(checker.parity(Vec3::ZERO, Vec2::new(-0.5, 0.5)), 1.0);
        assert_eq!(checker.parity(Vec3::ZERO, Vec2::new(-0.5, -0.5)), 0.0);
        assert_eq!(checker.parity(Vec3::ZERO, Vec2::new(1.5, 0.5)), 1.0);
    }

    #[test]
    fn checker_fills_both_outputs() {
        let checker = CheckerTexture::new(
            Vec3::splat(0.2),
            Vec3::splat(0.8),
            2.0,
            CheckerSpace::Object,
        );
        let mut batch = ShadingBatch::with_capacity(2);
        batch.push(&ShadingSample {
            p_object: Vec3::new(0.1, 0.1, 0.1),
            ..Default::default()
        });
        batch.push(&ShadingSample {
            p_object: Vec3::new(0.6, 0.1, 0.1),
            ..Default::default()
        });
        let mut out = TextureOutputs::new(checker.outputs(), batch.len());
        checker.evaluate(&batch, &mut out);
        assert_eq!(out.color_at(0, 0), Vec3::splat(0.2));
        assert_eq!(out.color_at(0, 1), Vec3::splat(0.8));
        assert_eq!(out.float_at(1, 1), 1.0);
    }
}
