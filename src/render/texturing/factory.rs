//! How a scene asks for a `.texl` texture: the [`TextureFactory`] hook the
//! VM plugs into, the [`TextureRequest`] it is given, the
//! [`ParameterValue`]s a scene sets, and [`SceneKeyError`], the positioned
//! error of a texture's or environment's own scene keys.
//!
//! The renderer knows `.texl` files only through this hook: the scene
//! loader resolves the file and hands it over; what compiles it (the VM,
//! a test's recorder, nothing at all) is the caller's choice.

use crate::render::shading::SurfaceTexture;
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::Path;
use std::sync::Arc;

/// A parameter value given to a texture from a scene.
#[derive(Clone, Debug, PartialEq)]
pub enum ParameterValue {
    Float(f32),
    Bool(bool),
    /// A 2-, 3- or 4-vector (colours are 3-vectors).
    Vector(Vec<f32>),
    Text(String),
}

/// What a scene asks a texture factory for.
#[derive(Clone, Debug)]
pub struct TextureRequest<'a> {
    /// The `.texl` file, already resolved against the scene's directory.
    pub source_path: &'a Path,
    /// Which texture of the file; `None` means the file's only texture.
    pub texture_name: Option<&'a str>,
    pub parameters: &'a BTreeMap<String, ParameterValue>,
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
