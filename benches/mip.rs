//! The time side of "filter the texture instead of taking more samples"
//! (the error side is `tests/band_limit.rs`): whole renders, 1 spp, one
//! thread, of
//!
//! * the receding checkerboard of Watt Fig. 8.3, point-sampled
//!   (`examples/checkerboard_point.toml`) vs mip-mapped
//!   (`checkerboard_mip.toml`, trilinear) — and the point-sampled board at
//!   16 spp, what it costs to get the error down by supersampling instead;
//! * the horizon marble with band-limited (`examples/horizon.toml`) vs
//!   unfiltered 8-octave turbulence (`horizon_unfiltered.toml`).
//!
//! The per-lookup cost of each filter is `benches/texture.rs`,
//! `mipmap_receding_checkerboard/*`.
//!
//! Run: `cargo bench --bench mip -- --warm-up-time 1 --measurement-time 3`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::path::Path;
use texl::render::{RenderOptions, load_scene, render_scene, texturing::texl::VmTextureFactory};

const WIDTH: u32 = 320;
const HEIGHT: u32 = 240;

fn bench_scene(criterion: &mut Criterion, group_name: &str, cases: &[(&str, &str, u32)]) {
    let mut group = criterion.benchmark_group(group_name);
    group.sample_size(10);
    for &(label, file, spp) in cases {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples")
            .join(file);
        let scene =
            load_scene(&path, &VmTextureFactory::default()).unwrap_or_else(|e| panic!("{e}"));
        let options = RenderOptions {
            width: Some(WIDTH),
            height: Some(HEIGHT),
            samples_per_pixel: Some(spp),
            threads: Some(1),
            ..RenderOptions::default()
        };
        group.throughput(Throughput::Elements((WIDTH * HEIGHT * spp) as u64));
        group.bench_function(label, |bencher| {
            bencher.iter(|| render_scene(&scene, &options).unwrap())
        });
    }
    group.finish();
}

fn checkerboard(criterion: &mut Criterion) {
    bench_scene(
        criterion,
        "checkerboard_320x240_1_thread",
        &[
            ("point_1spp", "checkerboard_point.toml", 1),
            ("trilinear_1spp", "checkerboard_mip.toml", 1),
            ("point_16spp", "checkerboard_point.toml", 16),
        ],
    );
}

fn horizon(criterion: &mut Criterion) {
    bench_scene(
        criterion,
        "horizon_320x240_1_thread",
        &[
            ("band_limited_1spp", "horizon.toml", 1),
            ("unfiltered_1spp", "horizon_unfiltered.toml", 1),
        ],
    );
}

criterion_group!(benches, checkerboard, horizon);
criterion_main!(benches);
