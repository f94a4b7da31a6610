//! How a scene asks for a `.texl` texture: the [`TextureFactory`] hook the
//! VM plugs into, the [`TextureRequest`] it is given, the
//! [`ParameterValue`]s a scene sets, and [`SceneKeyError`], the positioned
//! error of a texture's or environment's own scene keys.
//!
//! The renderer knows `.texl` files only through this hook: the scene
//! loader resolves the file and hands it over; what compiles it (the VM,
//! a test's recorder, nothing at all) is the caller's choice.

use crate::noise::NoiseLattice;
use crate::render::shading::SurfaceTexture;
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::Path;
use std::sync::Arc;

/// A parameter value given to a texture from a scene or `--set`. Numbers
/// keep the precision they were written with (an integer stays an exact
/// integer, a float is an f64) until the texture converts them to its
/// parameter's type.
#[derive(Clone, Debug, PartialEq)]
pub enum ParameterValue {
    /// A number written with a fraction or an exponent.
    Float(f64),
    /// A number written as an integer.
    Int(i64),
    Bool(bool),
    /// A 2-, 3- or 4-vector (colours are 3-vectors).
    Vector(Vec<f64>),
    Text(String),
}

impl ParameterValue {
    /// The value as a number, when it is one (an integer converted).
    pub fn number(&self) -> Option<f64> {
        match self {
            ParameterValue::Float(value) => Some(*value),
            ParameterValue::Int(value) => Some(*value as f64),
            _ => None,
        }
    }

    /// What kind of value this is, for messages: "a number", "a vector", ….
    pub fn kind(&self) -> &'static str {
        match self {
            ParameterValue::Float(_) | ParameterValue::Int(_) => "a number",
            ParameterValue::Bool(_) => "a bool",
            ParameterValue::Vector(_) => "a vector",
            ParameterValue::Text(_) => "text",
        }
    }
}

/// As the user wrote it: `1.5`, `7`, `true`, `[1, 0.5, 0]`, `"abc"`.
impl std::fmt::Display for ParameterValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParameterValue::Float(value) => write!(f, "{value}"),
            ParameterValue::Int(value) => write!(f, "{value}"),
            ParameterValue::Bool(flag) => write!(f, "{flag}"),
            ParameterValue::Vector(values) => {
                let parts: Vec<String> = values.iter().map(f64::to_string).collect();
                write!(f, "[{}]", parts.join(", "))
            }
            ParameterValue::Text(text) => write!(f, "{text:?}"),
        }
    }
}

/// What a scene asks a texture factory for.
#[derive(Clone, Debug)]
pub struct TextureRequest<'a> {
    /// The `.texl` file, already resolved against the scene's directory.
    pub source_path: &'a Path,
    /// Which texture of the file; `None` means the file's only texture.
    pub texture_name: Option<&'a str>,
    pub parameters: &'a BTreeMap<String, ParameterValue>,
    /// The noise lattice the scene names for this texture (`lattice =
    /// "long"`), over the factory's own; `None` keeps the factory's.
    pub lattice: Option<NoiseLattice>,
}

/// The hook through which scenes load `.texl` textures: the VM plugs in
/// here (`texturing::texl::VmTextureFactory`). An `Err` is a
/// human-readable diagnostic (possibly many lines).
pub trait TextureFactory: Send + Sync {
    fn compile(&self, request: &TextureRequest) -> Result<Arc<dyn SurfaceTexture>, String>;

    /// The mip-mapping quality knob (`studies::quality`): false makes image
    /// textures whose filter is trilinear sample level 0 bilinearly.
    fn image_mip_mapping(&self) -> bool {
        true
    }
}

/// A factory with no `.texl` compiler behind it: it refuses `.texl` files
/// (the scene loader has checked they exist), so only native and image
/// textures load. Scene tests that need no VM use it.
pub struct NoTextureFactory;

impl TextureFactory for NoTextureFactory {
    fn compile(&self, request: &TextureRequest) -> Result<Arc<dyn SurfaceTexture>, String> {
        Err(format!(
            "cannot compile {}: this build has no .texl compiler attached (use a native texture)",
            request.source_path.display()
        ))
    }
}

/// An error in a texture's or environment's scene keys: where (a byte span
/// of the scene file, when known) and what. The scene loader turns the
/// span into a line and column.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneKeyError {
    pub span: Option<Range<usize>>,
    pub message: String,
}

impl SceneKeyError {
    pub fn new(span: Option<Range<usize>>, message: String) -> Self {
        Self { span, message }
    }
}
