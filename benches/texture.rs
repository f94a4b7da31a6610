//! Texture library speed: two-part mapping, mip-mapped lookups by filter
//! (with the receding-checkerboard error printed beside the time),
//! environment lookups and bump normals. Each benchmark times a batch of
//! 4096 samples; divide by 4096 for the time per sample. `slice/*` times
//! `texl slice`'s compute on marble (65,536 samples an iteration).
//!
//! Run: `cargo bench --bench texture -- --warm-up-time 1 --measurement-time 3`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{Vec2, Vec3, Vec4};
use std::hint::black_box;
use std::sync::Arc;
use texl::texture::procedural::{RecedingPlaneView, checkerboard_mipmap};
use texl::texture::{
    CylinderSurface, FilterMode, Frame, IntermediateSurface, LatLongEnvironmentMap,
    LatLongProjection, MappingDifferentials, MappingInput, MipMap, OMapping, SamplerSettings,
    SphereSurface, WrapMode, blinn_bump_normal, gradient_bump_normal, two_part_map,
    two_part_map_with_derivatives,
};

const N_SAMPLES: usize = 4096;

/// Deterministic scattered unit vectors (a Fibonacci sphere).
fn directions() -> Vec<Vec3> {
    (0..N_SAMPLES)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f32 + 0.5) / N_SAMPLES as f32;
            let phi = k as f32 * 2.399_963;
            let ring = (1.0 - z * z).sqrt();
            Vec3::new(ring * phi.cos(), ring * phi.sin(), z)
        })
        .collect()
}

fn bench_mapping(c: &mut Criterion) {
    let cylinder = IntermediateSurface::Cylinder(CylinderSurface {
        frame: Frame::default(),
        radius: 2.0,
        c: 2.0,
        d: 1.0,
        theta0: 0.0,
        h0: 0.0,
    });
    let sphere = IntermediateSurface::Sphere(SphereSurface {
        frame: Frame::default(),
        radius: 10.0,
    });
    let inputs: Vec<MappingInput> = directions()
        .into_iter()
        .map(|d| MappingInput {
            position: 0.5 * d,
            normal: d,
            view_direction: Vec3::new(0.2, 0.3, 1.0),
            centroid: Vec3::ZERO,
        })
        .collect();
    let mut group = c.benchmark_group("two_part_map");
    group.throughput(Throughput::Elements(N_SAMPLES as u64));
    for (name, surface, mapping) in [
        ("cylinder_centroid", &cylinder, OMapping::Centroid),
        (
            "cylinder_intermediate_normal",
            &cylinder,
            OMapping::IntermediateNormal,
        ),
        ("sphere_reflected_ray", &sphere, OMapping::ReflectedRay),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut sum = Vec2::ZERO;
                for input in &inputs {
                    sum += two_part_map(surface, mapping, black_box(input)).uv;
                }
                sum
            })
        });
    }
    let differentials = MappingDifferentials {
        dposition_dx: Vec3::new(0.001, 0.0, 0.0),
        dposition_dy: Vec3::new(0.0, 0.001, 0.0),
        ..Default::default()
    };
    group.bench_function("cylinder_centroid_with_derivatives", |b| {
        b.iter(|| {
            let mut sum = Vec2::ZERO;
            for input in &inputs {
                let mapped = two_part_map_with_derivatives(
                    &cylinder,
                    OMapping::Centroid,
                    black_box(input),
                    &differentials,
                );
                sum += mapped.duv_dx;
            }
            sum
        })
    });
    group.finish();
}

/// The receding checkerboard's pixels as (uv, ∂uv/∂x, ∂uv/∂y).
fn receding_samples(view: &RecedingPlaneView) -> Vec<(Vec2, Vec2, Vec2)> {
    (0..view.height)
        .flat_map(|y| (0..view.width).map(move |x| (x, y)))
        .filter_map(|(x, y)| view.uv_and_derivatives(x, y))
        .collect()
}

/// RMS error of one lookup per pixel against 12 × 12 point samples per pixel.
fn receding_error(mipmap: &MipMap, view: &RecedingPlaneView, filter: FilterMode) -> f32 {
    let settings = SamplerSettings {
        wrap_u: WrapMode::Repeat,
        wrap_v: WrapMode::Repeat,
        filter,
    };
    let point = SamplerSettings {
        filter: FilterMode::Point,
        ..settings
    };
    let n = 12;
    let (mut squared, mut count) = (0.0f64, 0u32);
    for y in 0..view.height {
        for x in 0..view.width {
            let Some((uv, dx, dy)) = view.uv_and_derivatives(x, y) else {
                continue;
            };
            let mut reference = Vec4::ZERO;
            let mut n_reference = 0;
            for j in 0..n {
                for i in 0..n {
                    let sub = view.uv_at(
                        x as f32 + (i as f32 + 0.5) / n as f32,
                        y as f32 + (j as f32 + 0.5) / n as f32,
                    );
                    if let Some(sub) = sub {
                        reference += mipmap.sample(sub, Vec2::ZERO, Vec2::ZERO, &point);
                        n_reference += 1;
                    }
                }
            }
            let reference = reference / n_reference as f32;
            squared += ((mipmap.sample(uv, dx, dy, &settings).x - reference.x) as f64).powi(2);
            count += 1;
        }
    }
    (squared / count.max(1) as f64).sqrt() as f32
}

fn bench_mipmap(c: &mut Criterion) {
    let mipmap = checkerboard_mipmap(512, 16, [230, 230, 230], [20, 20, 20]).unwrap();
    let view = RecedingPlaneView {
        width: 128,
        height: 80,
        ..RecedingPlaneView::default()
    };
    let samples = receding_samples(&view);
    let mut group = c.benchmark_group("mipmap_receding_checkerboard");
    group.throughput(Throughput::Elements(samples.len() as u64));
    for (name, filter) in [
        ("point", FilterMode::Point),
        ("bilinear", FilterMode::Bilinear),
        ("trilinear", FilterMode::Trilinear),
    ] {
        eprintln!(
            "receding checkerboard {}x{} ({} plane pixels), {name}: RMS error vs 144-sample reference = {:.4}",
            view.width,
            view.height,
            samples.len(),
            receding_error(&mipmap, &view, filter)
        );
        let settings = SamplerSettings {
            wrap_u: WrapMode::Repeat,
            wrap_v: WrapMode::Repeat,
            filter,
        };
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut sum = Vec4::ZERO;
                for (uv, dx, dy) in &samples {
                    sum += mipmap.sample(black_box(*uv), *dx, *dy, &settings);
                }
                sum
            })
        });
    }
    group.finish();
    c.bench_function("mipmap_build_512x512", |b| {
        let texels = vec![Vec4::splat(0.5); 512 * 512];
        b.iter(|| MipMap::from_linear_rgba(512, 512, black_box(texels.clone())).unwrap())
    });
}

fn bench_environment(c: &mut Criterion) {
    let mipmap = Arc::new(checkerboard_mipmap(512, 32, [255, 255, 255], [0, 0, 0]).unwrap());
    let map = LatLongEnvironmentMap::new(mipmap, LatLongProjection::Equirectangular);
    let directions = directions();
    let mut group = c.benchmark_group("environment_lat_long");
    group.throughput(Throughput::Elements(N_SAMPLES as u64));
    for (name, cone) in [("sharp", 0.0f32), ("cone_0.05", 0.05)] {
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut sum = Vec4::ZERO;
                for d in &directions {
                    sum += map.lookup(black_box(*d), cone);
                }
                sum
            })
        });
    }
    group.finish();
}

fn bench_bump(c: &mut Criterion) {
    let directions = directions();
    let mut group = c.benchmark_group("bump");
    group.throughput(Throughput::Elements(N_SAMPLES as u64));
    group.bench_function("blinn", |b| {
        b.iter(|| {
            let mut sum = Vec3::ZERO;
            for (k, d) in directions.iter().enumerate() {
                let n = Vec3::Z;
                sum +=
                    blinn_bump_normal(n, n, Vec3::X, Vec3::Y, black_box(d.x), d.y, k as f32 * 1e-3);
            }
            sum
        })
    });
    group.bench_function("gradient", |b| {
        b.iter(|| {
            let mut sum = Vec3::ZERO;
            for d in &directions {
                sum += gradient_bump_normal(Vec3::Z, Vec3::Z, black_box(*d), 0.5);
            }
            sum
        })
    });
    group.finish();
}

/// `texl slice` of `examples/marble.texl` (8 band-limited octaves of
/// turbulence through a colour spline) at 1024 pixels a row, one thread:
/// the compute of `render_slice` without the PNG write. 64 rows (65,536
/// samples) per iteration: divide by 65,536 for the time per sample (each
/// row's footprint and samples are those of the 1024² slice).
fn bench_slice(c: &mut Criterion) {
    use texl::ir::specialise::Specialisation;
    use texl::render::studies::slice::{SliceOutput, SliceSettings, render_slice};
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/marble.texl");
    let source = std::fs::read_to_string(path).unwrap();
    let compiled =
        texl::vm::compile_source(path, &source, &texl::syntax::source::FileSystemLoader, None)
            .unwrap();
    let program = compiled
        .texture
        .specialise(&Specialisation::default())
        .unwrap();
    let (_, output) = SliceOutput::choose(&program, None).unwrap();
    // 64 rows of the 1024 × 1024 slice: the same footprint per sample.
    let settings = SliceSettings {
        width: 1024,
        height: 64,
        ..SliceSettings::default()
    };
    let mut group = c.benchmark_group("slice");
    group.throughput(Throughput::Elements(1024 * 64));
    group.sample_size(10);
    group.bench_function("marble_1024_wide_64_rows_1_thread", |b| {
        b.iter(|| render_slice(&program, output, black_box(&settings), Some(1)).unwrap())
    });
    group.finish();
}

criterion_group!(
    benches,
    bench_mapping,
    bench_mipmap,
    bench_environment,
    bench_bump,
    bench_slice
);
criterion_main!(benches);
