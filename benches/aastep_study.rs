//! The antialiased-edges study (SPEC.md "Antialiasing"): a hand-written
//! checkerboard whose edge is `aastep`, rendered at 1 spp on the receding
//! plane of `examples/checker_horizon.toml`, against the same board with
//! `step` at 1, 4 and 16 spp, and the prelude's filtered `checker` at 1
//! spp; each as RMSE against a 256-spp render of the unfiltered board (the
//! pixel's true average), over the whole image and the ground's distant,
//! middle and near thirds, and the time per render. It prints a table and
//! asserts nothing, so it is a program, not a test (docs/ANTIALIASING.md
//! quotes it):
//!
//! ```sh
//! cargo bench --bench aastep_study
//! ```

#[path = "../tests/common/mod.rs"]
mod common;

use common::band_limit::{Bands, REFERENCE_SPP, render, replace_exact, rms_error};
use std::time::Instant;
use texl::render::texturing::texl::VmTextureFactory;

const SCENE: &str = "checker_horizon.toml";
const SEEDS: [u64; 8] = [1, 2, 3, 4, 5, 6, 7, 8];

/// The scene with its texture replaced by `texture` of the same file.
fn with_texture(texture: &'static str) -> impl Fn(String) -> String {
    move |text| {
        replace_exact(
            &text,
            "name = \"checker_filtered\"",
            &format!("name = \"{texture}\""),
        )
    }
}

fn main() {
    let factory = VmTextureFactory::default();
    let reference = render(
        SCENE,
        REFERENCE_SPP,
        None,
        &factory,
        &with_texture("checker_unfiltered"),
    );
    let bands = Bands::of(&reference);
    println!(
        "checkerboard on the receding plane ({SCENE}), {}x{} px, RMSE (8-bit sRGB, in [0, 1]) \
         vs {REFERENCE_SPP} spp of the unfiltered board; mean of {} seeds",
        common::band_limit::WIDTH,
        common::band_limit::HEIGHT,
        SEEDS.len()
    );
    println!();
    println!("| board | spp | whole | distant | middle | near | ms / render |");
    println!("|---|---|---|---|---|---|---|");
    let rows: [(&str, &'static str, u32); 5] = [
        ("`step` (unfiltered)", "checker_unfiltered", 1),
        ("`step` (unfiltered)", "checker_unfiltered", 4),
        ("`step` (unfiltered)", "checker_unfiltered", 16),
        ("`aastep`, hand-written", "checker_aastep", 1),
        ("prelude `checker`", "checker_filtered", 1),
    ];
    for (label, texture, spp) in rows {
        let mut errors = [0.0f64; 4];
        let mut seconds = Vec::new();
        for seed in SEEDS {
            let start = Instant::now();
            let image = render(SCENE, spp, Some(seed), &factory, &with_texture(texture));
            seconds.push(start.elapsed().as_secs_f64());
            for (error, rows) in errors.iter_mut().zip([
                bands.whole.clone(),
                bands.distant.clone(),
                bands.middle.clone(),
                bands.near.clone(),
            ]) {
                *error += rms_error(&image, &reference, rows) / SEEDS.len() as f64;
            }
        }
        seconds.sort_by(f64::total_cmp);
        let median_ms = 1e3 * seconds[seconds.len() / 2];
        println!(
            "| {label} | {spp} | {:.4} | {:.4} | {:.4} | {:.4} | {median_ms:.1} |",
            errors[0], errors[1], errors[2], errors[3]
        );
    }
}
