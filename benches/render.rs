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
criterion_main!(benches);
