//! Every scene in `examples/` renders, matches its golden image, and gives
//! the same bytes on 1 and 2 threads.
//!
//! Golden images live in `tests/golden_images/<scene>.png` (small renders,
//! 8-bit sRGB). To accept new output after a deliberate change, run
//! `TEXL_UPDATE_GOLDEN=1 cargo test --release --test render_examples` and
//! review the PNGs in the diff.

mod common;

use common::psnr::psnr_srgb8_bytes;
use std::path::{Path, PathBuf};
use texl::render::{
    Image, RenderOptions, load_scene, render_scene, texturing::texl::VmTextureFactory, write_image,
};

const GOLDEN_WIDTH: u32 = 160;
const GOLDEN_HEIGHT: u32 = 120;
const GOLDEN_SPP: u32 = 4;
/// Below this PSNR (dB, 8-bit sRGB) an example counts as changed. Identical
/// code gives identical bytes (∞ dB); 40 dB tolerates last-bit differences
/// of libm across platforms.
const MIN_PSNR_DB: f64 = 40.0;

fn example_scenes() -> Vec<PathBuf> {
    let mut scenes: Vec<PathBuf> =
        std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples"))
            .unwrap()
            .map(|entry| entry.unwrap().path())
            .filter(|path| {
                path.extension()
                    .is_some_and(|extension| extension == "toml")
            })
            .collect();
    scenes.sort();
    scenes
}

fn render_small(path: &Path, threads: usize) -> Image {
    let scene =
        load_scene(path, &VmTextureFactory::default()).unwrap_or_else(|error| panic!("{error}"));
    let output = render_scene(
        &scene,
        &RenderOptions {
            width: Some(GOLDEN_WIDTH),
            height: Some(GOLDEN_HEIGHT),
            samples_per_pixel: Some(GOLDEN_SPP),
            threads: Some(threads),
            ..RenderOptions::default()
        },
    )
    .unwrap();
    assert_eq!(
        output.stats.nan_samples + output.stats.infinite_samples,
        0,
        "{}",
        path.display()
    );
    output.image
}

#[test]
fn there_are_at_least_three_example_scenes() {
    assert!(example_scenes().len() >= 3, "{:?}", example_scenes());
}

#[test]
fn examples_match_golden_images() {
    let golden_directory = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden_images");
    let update = std::env::var_os("TEXL_UPDATE_GOLDEN").is_some();
    let mut failures = Vec::new();
    for scene_path in example_scenes() {
        let image = render_small(&scene_path, 2);
        let name = scene_path
            .file_stem()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        let golden_path = golden_directory.join(format!("{name}.png"));
        if update {
            std::fs::create_dir_all(&golden_directory).unwrap();
            write_image(&image, &golden_path).unwrap();
            continue;
        }
        let golden = image::open(&golden_path)
            .unwrap_or_else(|error| {
                panic!(
                    "{}: {error} (run with TEXL_UPDATE_GOLDEN=1 to create it)",
                    golden_path.display()
                )
            })
            .to_rgb8();
        assert_eq!(
            (golden.width(), golden.height()),
            (GOLDEN_WIDTH, GOLDEN_HEIGHT)
        );
        let psnr = psnr_srgb8_bytes(golden.as_raw(), &image.to_srgb8());
        if psnr < MIN_PSNR_DB {
            failures.push(format!("{name}: {psnr:.1} dB"));
        }
    }
    assert!(failures.is_empty(), "changed examples: {failures:?}");
}

#[test]
fn one_and_two_threads_give_identical_bytes() {
    for scene_path in example_scenes() {
        let one = render_small(&scene_path, 1);
        let two = render_small(&scene_path, 2);
        let bits = |image: &Image| -> Vec<u32> {
            image
                .pixels
                .iter()
                .flat_map(|p| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()])
                .collect()
        };
        assert!(bits(&one) == bits(&two), "{}", scene_path.display());
    }
}
