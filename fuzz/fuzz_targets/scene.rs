//! The scene loader never panics on any bytes (read as TOML, lossily),
//! and every error renders. The scene is anchored in `examples/`, so the
//! seeds' relative `.texl`, `.obj` and image paths resolve and the loader
//! reaches the texture compiler and the mesh and image loaders too.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use texl::render::parse_scene;
use texl::render::texturing::texl::VmTextureFactory;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/fuzz.toml"));
    if let Err(error) = parse_scene(&text, path, &VmTextureFactory::default()) {
        let _ = error.to_string();
    }
});
