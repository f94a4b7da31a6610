//! BVH build time and closest-hit traversal speed on the Utah teapot, binned
//! SAH against a median split.
//!
//! Run: `cargo bench --bench bvh -- --warm-up-time 1 --measurement-time 3`.
//! Rays per second = RAY_COUNT / (reported time per iteration).

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec3;
use texl::render::geometry::mesh::{Bvh, BvhBuildStrategy, TriangleMesh};

const RAY_COUNT: usize = 10_000;

/// A deterministic xorshift generator, so every run traces the same rays.
struct XorShift(u64);

impl XorShift {
    fn next_f32(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// Rays from random points on a sphere around the teapot towards random
/// points inside its bounding box: most hit, some graze or miss, like camera
/// and shadow rays of a framed object.
fn teapot_rays(mesh: &TriangleMesh) -> Vec<(Vec3, Vec3)> {
    let bounds = mesh.bounds();
    let centre = bounds.centre();
    let radius = bounds.extent().length();
    let mut random = XorShift(0x9e37_79b9_7f4a_7c15);
    (0..RAY_COUNT)
        .map(|_| {
            let direction_to_origin = loop {
                let d =
                    Vec3::new(random.next_f32(), random.next_f32(), random.next_f32()) * 2.0 - 1.0;
                if d.length_squared() > 1e-4 && d.length_squared() <= 1.0 {
                    break d.normalize();
                }
            };
            let origin = centre + direction_to_origin * radius;
            let target = bounds.min
                + Vec3::new(random.next_f32(), random.next_f32(), random.next_f32())
                    * bounds.extent();
            (origin, (target - origin).normalize())
        })
        .collect()
}

fn bench_bvh(c: &mut Criterion) {
    let teapot = TriangleMesh::teapot(16);
    let rays = teapot_rays(&teapot);
    let mut group = c.benchmark_group("teapot16");
    for (name, strategy) in [
        ("sah", BvhBuildStrategy::BinnedSah),
        ("median", BvhBuildStrategy::MedianSplit),
    ] {
        group.throughput(Throughput::Elements(teapot.triangle_count() as u64));
        group.bench_function(format!("build_{name}"), |b| {
            b.iter(|| Bvh::build_with(black_box(&teapot), strategy))
        });
        let bvh = Bvh::build_with(&teapot, strategy);
        group.throughput(Throughput::Elements(RAY_COUNT as u64));
        group.bench_function(format!("closest_hit_{name}"), |b| {
            b.iter(|| {
                let mut hits = 0usize;
                for &(origin, dir) in &rays {
                    hits += bvh
                        .intersect(&teapot, origin, dir, 0.0, f32::INFINITY)
                        .is_some() as usize;
                }
                hits
            })
        });
        group.bench_function(format!("occluded_{name}"), |b| {
            b.iter(|| {
                let mut blocked = 0usize;
                for &(origin, dir) in &rays {
                    blocked += bvh.occluded(&teapot, origin, dir, 0.0, f32::INFINITY) as usize;
                }
                blocked
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_bvh);
criterion_main!(benches);
