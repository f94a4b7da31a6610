//! The one process-wide mip-map cache: image textures and environment
//! maps share it, so an image used by several materials (or scenes in one
//! process) is decoded once.

use crate::texture::MipMapCache;
use std::sync::OnceLock;

/// The cache every scene's image textures and environment maps share.
pub fn shared_mipmap_cache() -> &'static MipMapCache {
    static CACHE: OnceLock<MipMapCache> = OnceLock::new();
    CACHE.get_or_init(MipMapCache::new)
}
