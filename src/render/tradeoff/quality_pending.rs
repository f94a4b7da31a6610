//! TEMPORARY: the quality-knob contract of `src/render/quality.rs` (branch
//! `quality`), mirrored with the same names so the tradeoff code compiles
//! before that branch lands. Replaced by `use super::super::quality::*`
//! once it does; nothing outside `tradeoff` uses these types.

use crate::noise::NoiseBasis;
use crate::render::bump::BumpMethod;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Precision {
    #[default]
    F32,
    F64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TextureQuality {
    pub noise_basis: NoiseBasis,
    pub band_limit: bool,
    pub octave_cap: Option<u32>,
    pub precision: Precision,
}

impl Default for TextureQuality {
    fn default() -> Self {
        Self {
            noise_basis: NoiseBasis::GradientQuintic,
            band_limit: true,
            octave_cap: None,
            precision: Precision::F32,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderQuality {
    pub texture: TextureQuality,
    pub bump_method: Option<BumpMethod>,
    pub mip_mapping: bool,
}

impl Default for RenderQuality {
    fn default() -> Self {
        Self {
            texture: TextureQuality::default(),
            bump_method: None,
            mip_mapping: true,
        }
    }
}
