//! Camera samples per second of the two integrators.
//!
//! `default_marble_512x512x16/{trace,raster}/{threads1,threads2}` is the
//! exact configuration of the renderer issue's speed goal: the default
//! scene of `texl render examples/marble.texl` (the marble `.texl` texture
//! compiled through the VM, on the sphere over a ground plane, the
//! spherical key light and the directional fill), 512×512 at 16 spp.
//! `checker_512x512x16` renders the same scene with a cheap native checker
//! texture (renderer cost without the VM), and the teapot in both modes.
//! `peer_marble_512x512x16` is `examples/peer_marble.toml`, the scene of the
//! cost model and the cross-renderer comparison.
//!
//! ```sh
//! cargo bench --bench render -- --warm-up-time 1 --measurement-time 5 default_marble
//! ```
//!
//! Each iteration is a whole frame; criterion reports time per frame, and
//! the throughput line gives camera samples/s.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::path::Path;
use std::sync::Arc;
use texl::render::scene::default_scene::{DefaultObject, default_scene};
use texl::render::texturing::native::{CheckerSpace, CheckerTexture};
use texl::render::texturing::texl::VmTexture;
use texl::render::{RenderMode, RenderOptions, Scene, render_scene};

const SIZE: u32 = 512;
const SPP: u32 = 16;

fn options(mode: RenderMode, threads: usize) -> RenderOptions {
    RenderOptions {
        width: Some(SIZE),
        height: Some(SIZE),
        samples_per_pixel: Some(SPP),
        threads: Some(threads),
        mode,
        ..RenderOptions::default()
    }
}

fn bench_modes(criterion: &mut Criterion, group_name: &str, scene: &Scene, threads: &[usize]) {
    let mut group = criterion.benchmark_group(group_name);
    group.sample_size(10);
    group.throughput(Throughput::Elements((SIZE * SIZE * SPP) as u64));
    for mode in [RenderMode::Trace, RenderMode::Raster] {
        let mode_name = match mode {
            RenderMode::Trace => "trace",
            RenderMode::Raster => "raster",
        };
        for &thread_count in threads {
            group.bench_function(format!("{mode_name}/threads{thread_count}"), |bencher| {
                bencher.iter(|| render_scene(scene, &options(mode, thread_count)).unwrap())
            });
        }
    }
    group.finish();
}

/// The issue's configuration: `texl render examples/marble.texl --spp 16`.
fn default_marble(criterion: &mut Criterion) {
    let marble = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/marble.texl");
    let texture = VmTexture::compile_file(&marble, None, std::iter::empty())
        .expect("examples/marble.texl compiles");
    let scene = default_scene(Arc::new(texture), DefaultObject::Sphere);
    bench_modes(criterion, "default_marble_512x512x16", &scene, &[1, 2]);
}

/// The same frame with a native checker texture, sphere and teapot, 2 threads.
fn checker(criterion: &mut Criterion) {
    let texture = Arc::new(CheckerTexture::new(
        glam::Vec3::new(0.9, 0.9, 0.85),
        glam::Vec3::new(0.2, 0.25, 0.3),
        8.0,
        CheckerSpace::Uv,
    ));
    for object in [DefaultObject::Sphere, DefaultObject::Teapot] {
        let scene = default_scene(texture.clone(), object);
        bench_modes(
            criterion,
            &format!("checker_512x512x16/{object:?}"),
            &scene,
            &[2],
        );
    }
}

/// The cross-renderer comparison scene of the cost model (benches/README.md,
/// "Cost per camera sample"): `examples/peer_marble.toml`, 512×512 at 16 spp.
fn peer_marble(criterion: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/peer_marble.toml");
    let scene = texl::render::load_scene(
        &path,
        &texl::render::texturing::texl::VmTextureFactory::default(),
    )
    .expect("examples/peer_marble.toml loads");
    bench_modes(criterion, "peer_marble_512x512x16", &scene, &[1, 2]);
}

criterion_group!(benches, default_marble, checker, peer_marble);
criterion_main!(benches);
