//! Camera samples per second of the trace mode on a sphere-on-plane scene,
//! 512×512 at 16 spp, 1 and 2 threads, with a cheap native texture (a
//! checker on the ground) until the VM is wired in.
//!
//! `cargo bench --bench render -- --warm-up-time 1 --measurement-time 3`
//! (each iteration is a whole frame; criterion reports time per frame, and
//! the throughput line gives samples/s).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::sync::Arc;
use texl::render::default_scene::{DefaultObject, default_scene};
use texl::render::shading::{CheckerSpace, CheckerTexture};
use texl::render::{RenderOptions, render_scene};

const SIZE: u32 = 512;
const SPP: u32 = 16;

fn sphere_on_plane(criterion: &mut Criterion) {
    let texture = Arc::new(CheckerTexture::new(
        glam::Vec3::new(0.9, 0.9, 0.85),
        glam::Vec3::new(0.2, 0.25, 0.3),
        8.0,
        CheckerSpace::Uv,
    ));
    let scene = default_scene(texture, DefaultObject::Sphere);
    let mut group = criterion.benchmark_group("trace_sphere_on_plane_512x512x16");
    group.sample_size(10);
    group.throughput(Throughput::Elements((SIZE * SIZE * SPP) as u64));
    for threads in [1usize, 2] {
        group.bench_function(format!("{threads}_threads"), |bencher| {
            bencher.iter(|| {
                render_scene(
                    &scene,
                    &RenderOptions {
                        width: Some(SIZE),
                        height: Some(SIZE),
                        samples_per_pixel: Some(SPP),
                        threads: Some(threads),
                        ..RenderOptions::default()
                    },
                )
                .unwrap()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, sphere_on_plane);

/// The same frame in `--mode raster` (shadow Z-buffers instead of shadow
/// rays), 2 threads, to compare samples/s with the trace group above.
fn raster_sphere_on_plane(criterion: &mut Criterion) {
    let texture = Arc::new(CheckerTexture::new(
        glam::Vec3::new(0.9, 0.9, 0.85),
        glam::Vec3::new(0.2, 0.25, 0.3),
        8.0,
        CheckerSpace::Uv,
    ));
    let mut group = criterion.benchmark_group("raster_512x512x16");
    group.sample_size(10);
    group.throughput(Throughput::Elements((SIZE * SIZE * SPP) as u64));
    for object in [DefaultObject::Sphere, DefaultObject::Teapot] {
        let scene = default_scene(texture.clone(), object);
        for mode in [
            texl::render::RenderMode::Trace,
            texl::render::RenderMode::Raster,
        ] {
            group.bench_function(format!("{object:?}_{mode:?}_2_threads"), |bencher| {
                bencher.iter(|| {
                    render_scene(
                        &scene,
                        &RenderOptions {
                            width: Some(SIZE),
                            height: Some(SIZE),
                            samples_per_pixel: Some(SPP),
                            threads: Some(2),
                            mode,
                            ..RenderOptions::default()
                        },
                    )
                    .unwrap()
                })
            });
        }
    }
    group.finish();
}

criterion_group!(raster_benches, raster_sphere_on_plane);
criterion_main!(benches, raster_benches);
