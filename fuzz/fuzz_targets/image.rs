//! Image-texture loading (decode and pyramid) never panics on any bytes.
//! The first byte picks the file extension (the decoder follows it, as for
//! a scene's `file`), the rest is the file.
#![no_main]

use libfuzzer_sys::fuzz_target;
use texl::texture::mipmap::{ColourSpace, MipMap};

const EXTENSIONS: [&str; 5] = ["png", "jpg", "exr", "gif", "hdr"];

fuzz_target!(|data: &[u8]| {
    let Some((&selector, bytes)) = data.split_first() else {
        return;
    };
    let extension = EXTENSIONS[selector as usize % EXTENSIONS.len()];
    let path = std::env::temp_dir().join(format!(
        "texl-fuzz-image-{}.{extension}",
        std::process::id()
    ));
    std::fs::write(&path, bytes).expect("write the fuzz input");
    if let Ok(map) = MipMap::load(&path, ColourSpace::Auto) {
        assert!(map.width() > 0 && map.height() > 0);
        assert!(map.mean().is_finite() || extension == "exr" || extension == "hdr");
    }
});
