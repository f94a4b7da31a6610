//! The bump stage (Watt §8.4) by finite differences vs automatic
//! differentiation in the VM: time per shading sample and error against an
//! analytic normal, plus the fused value-and-gradient noise kernel against
//! computing the value and three partials separately.
//!
//! `cargo bench --bench bump -- --warm-up-time 1 --measurement-time 3`
//!
//! Groups (criterion time per iteration; the throughput line gives
//! samples/s):
//! - `bump_stage_fbm5_64_lanes/{fd,ad}`: `bump_batch_normals` on a
//!   64-lane batch of a sphere with the bumpy sphere's height
//!   `0.06·fbm(5P, 5)` as a `.texl` texture (the stage only: the texture's
//!   base evaluation is done once outside, as the renderer does).
//! - `noise3_value_and_gradient_1024/{separate,fused}`: improved noise and
//!   its three partials over 1024 points, as four calls (value + one
//!   `Partial` each) or one fused kernel (`Inst::ValueAndPartials`).
//!
//! Before the groups run, the error of both methods against the analytic
//! normal of `B = a·sin(kx)·sin(kz)` on the plane y = 0 is printed (mean
//! and max angle, for two footprints).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{Affine3A, Vec2, Vec3};
use std::hint::black_box;
use texl::ir::specialise::Specialisation;
use texl::lanes::noise_calls::value_and_partials;
use texl::lanes::{GradientKernel, Intrinsic, eval_intrinsic};
use texl::render::geometry::shape::{SceneObject, Shape};
use texl::render::shading::{ShadingBatch, ShadingSample, SurfaceTexture, TextureOutputs};
use texl::render::texturing::bump::{
    BumpMethod, BumpScratch, BumpSettings, BumpStats, bump_batch_normals,
};
use texl::render::texturing::texl::VmTexture;
use texl::syntax::source::FileSystemLoader;

const BUMPY: &str = "texture bumpy() -> { color: color, height: float } {
    { color: rgb(0.75, 0.2, 0.15), height: 0.06 * fbm(P * 5.0, 5) }
}";

const WAVES: &str =
    "texture waves(a: float = 0.05, k: float = 12.0) -> { color: color, height: float } {
    { color: rgb(1.0, 1.0, 1.0), height: a * sin(k * P.x) * sin(k * P.z) }
}";

fn texture(source: &str) -> VmTexture {
    let compiled = texl::vm::compile_source("bench.texl", source, &FileSystemLoader, None)
        .unwrap_or_else(|error| panic!("{error}"))
        .texture;
    VmTexture::from_compiled(compiled, Specialisation::default()).unwrap()
}

/// Deterministic points in [-1, 1)³.
fn points(count: usize) -> Vec<Vec3> {
    let mut state = 12345u64;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) as f32 * 2.0 - 1.0
    };
    (0..count)
        .map(|_| Vec3::new(next(), next(), next()))
        .collect()
}

/// 64 lanes on the unit sphere, away from the poles, with a sphere frame.
fn sphere_batch() -> ShadingBatch {
    let mut batch = ShadingBatch::with_capacity(64);
    for p in points(64) {
        let p = Vec3::new(p.x, 0.8 * p.y, p.z).normalize_or(Vec3::Z);
        let dpdu = Vec3::new(-p.z, 0.0, p.x).normalize_or(Vec3::X);
        let dpdv = p.cross(dpdu);
        let footprint = 0.004;
        batch.push(&ShadingSample {
            p_object: p,
            p_world: p,
            n_world: p,
            n_object: p,
            ng_world: p,
            incident: -p,
            dpdu,
            dpdv,
            dpdx_object: dpdu * footprint,
            dpdy_object: dpdv * footprint,
            duvdx: Vec2::new(footprint, 0.0),
            duvdy: Vec2::new(0.0, footprint),
            footprint,
            ..ShadingSample::default()
        });
    }
    batch
}

/// 64 lanes on the plane y = 0 (P_u = x, P_v = −z) with a footprint.
fn plane_batch(footprint: f32) -> ShadingBatch {
    let mut batch = ShadingBatch::with_capacity(64);
    for p in points(64) {
        let p = Vec3::new(p.x, 0.0, p.z);
        batch.push(&ShadingSample {
            p_object: p,
            p_world: p,
            n_world: Vec3::Y,
            n_object: Vec3::Y,
            ng_world: Vec3::Y,
            incident: Vec3::new(0.2, -1.0, 0.1).normalize(),
            uv: Vec2::new(p.x, -p.z),
            dpdu: Vec3::X,
            dpdv: Vec3::NEG_Z,
            dpdx_object: Vec3::X * footprint,
            dpdy_object: Vec3::NEG_Z * footprint,
            duvdx: Vec2::new(footprint, 0.0),
            duvdy: Vec2::new(0.0, footprint),
            footprint,
            ..ShadingSample::default()
        });
    }
    batch
}

struct Stage {
    objects: Vec<SceneObject>,
    outputs: TextureOutputs,
    scratch: BumpScratch,
    normals: Vec<Vec3>,
    stats: BumpStats,
}

impl Stage {
    fn new(shape: Shape, texture: &VmTexture, batch: &ShadingBatch) -> Self {
        let mut outputs = TextureOutputs::new(texture.outputs(), batch.len());
        texture.evaluate(batch, &mut outputs);
        Stage {
            objects: vec![SceneObject::new(shape, 0, Affine3A::IDENTITY)],
            outputs,
            scratch: BumpScratch::default(),
            normals: Vec::new(),
            stats: BumpStats::default(),
        }
    }

    fn run(&mut self, texture: &VmTexture, batch: &ShadingBatch, method: BumpMethod) {
        bump_batch_normals(
            &self.objects,
            &BumpSettings { scale: 1.0, method },
            1,
            texture,
            batch,
            &self.outputs,
            &mut self.scratch,
            &mut self.normals,
            &mut self.stats,
        );
    }
}

/// Mean and max angle (radians) between the bumped normals of `B = a
/// sin(kx) sin(kz)` and the analytic `normalize(−B_x, 1, −B_z)`.
fn analytic_error(method: BumpMethod, footprint: f32) -> (f64, f64) {
    let (a, k) = (0.05f32, 12.0f32);
    let waves = texture(WAVES);
    let batch = plane_batch(footprint);
    let mut stage = Stage::new(Shape::Plane, &waves, &batch);
    stage.run(&waves, &batch, method);
    assert_eq!(stage.stats.ad_fallback_batches, 0);
    let mut total = 0.0f64;
    let mut worst = 0.0f64;
    for (p, n) in batch.p_object.iter().zip(&stage.normals) {
        let b_x = a * k * (k * p.x).cos() * (k * p.z).sin();
        let b_z = a * k * (k * p.x).sin() * (k * p.z).cos();
        let exact = Vec3::new(-b_x, 1.0, -b_z).normalize();
        // atan2(|a × b|, a · b): accurate near 0, unlike acos of the dot.
        let angle = f64::from(exact.cross(*n).length().atan2(exact.dot(*n)));
        total += angle;
        worst = worst.max(angle);
    }
    (total / batch.len() as f64, worst)
}

fn bump_stage(criterion: &mut Criterion) {
    for footprint in [0.001f32, 0.01] {
        for method in [
            BumpMethod::FiniteDifference,
            BumpMethod::AutomaticDifferentiation,
        ] {
            let (mean, max) = analytic_error(method, footprint);
            eprintln!(
                "analytic normal error, B = 0.05 sin(12x) sin(12z), footprint {footprint}: \
                 {method:?} mean {mean:.2e} rad, max {max:.2e} rad"
            );
        }
    }
    let bumpy = texture(BUMPY);
    let batch = sphere_batch();
    let mut group = criterion.benchmark_group("bump_stage_fbm5_64_lanes");
    group.throughput(Throughput::Elements(batch.len() as u64));
    for (name, method) in [
        ("fd", BumpMethod::FiniteDifference),
        ("ad", BumpMethod::AutomaticDifferentiation),
    ] {
        let mut stage = Stage::new(Shape::Sphere { radius: 1.0 }, &bumpy, &batch);
        group.bench_function(name, |bencher| {
            bencher.iter(|| stage.run(&bumpy, black_box(&batch), method));
        });
        assert_eq!(stage.stats.ad_fallback_batches, 0, "{name}");
    }
    group.finish();
}

fn noise_gradient(criterion: &mut Criterion) {
    let pts: Vec<[f32; 3]> = points(1024)
        .into_iter()
        .map(|p| [p.x * 8.0, p.y * 8.0, p.z * 8.0])
        .collect();
    let mut out = vec![[0.0f32; 4]; pts.len()];
    let mut group = criterion.benchmark_group("noise3_value_and_gradient_1024");
    group.throughput(Throughput::Elements(pts.len() as u64));
    group.bench_function("separate", |bencher| {
        bencher.iter(|| {
            for (p, o) in black_box(&pts).iter().zip(out.iter_mut()) {
                o[0] = eval_intrinsic(Intrinsic::Noise3, p);
                for axis in 0..3 {
                    o[axis + 1] = eval_intrinsic(
                        Intrinsic::Partial {
                            of: GradientKernel::Noise3,
                            axis: axis as u32,
                        },
                        p,
                    );
                }
            }
        });
    });
    group.bench_function("fused", |bencher| {
        bencher.iter(|| {
            for (p, o) in black_box(&pts).iter().zip(out.iter_mut()) {
                let (value, g) = value_and_partials(GradientKernel::Noise3, p);
                *o = [value, g[0], g[1], g[2]];
            }
        });
    });
    group.finish();
}

criterion_group!(benches, bump_stage, noise_gradient);
criterion_main!(benches);
