//! What the bind stage's specialisation saves (the renderer computes only
//! what the scene requires), per sample, on one thread:
//!
//! - `evaluate/*`: a texture's `SurfaceTexture::evaluate` over 4096 samples
//!   (64 batches of 64, the renderer's batch size) as the bind stage can
//!   leave it: parameters as run-time registers with every output
//!   (`unspecialised`), parameters folded with every output (`folded`), and
//!   parameters folded with only the outputs a material binds
//!   (`folded+outputs`), for `examples/stone.texl` (colour only, and colour
//!   and height as the default scene binds them) and
//!   `examples/veined_marble.texl` (colour only);
//! - `render/*`: the default scene with `examples/stone.texl`, 96×72 at 4
//!   spp, with the texture narrowed to its bound outputs (what `texl render`
//!   does) and with every output kept;
//! - `raster/*`: a raster render whose only light's shadow map is skipped
//!   (nothing can cast a shadow) against one that builds it.
//!
//! Run: `cargo bench --bench specialise -- --warm-up-time 1 --measurement-time 3`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{Vec2, Vec3};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use texl::render::scene::default_scene::{DefaultObject, default_scene};
use texl::render::shading::{SHADING_BATCH_SIZE, ShadingSample};
use texl::render::texturing::texl::VmTexture;
use texl::render::{
    OutputDesc, RenderOptions, ShadingBatch, SurfaceTexture, TextureOutputs, render_scene,
};
use texl::syntax::source::FileSystemLoader;

const BATCHES: usize = 64;

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

/// 64 batches of points in the unit cube with a small footprint, as a
/// camera ray's first hits would give.
fn batches() -> Vec<ShadingBatch> {
    (0..BATCHES)
        .map(|batch_index| {
            let mut batch = ShadingBatch::with_capacity(SHADING_BATCH_SIZE);
            for lane in 0..SHADING_BATCH_SIZE {
                let f = (batch_index * SHADING_BATCH_SIZE + lane) as f32;
                let p = Vec3::new(
                    (f * 0.618_034).fract() * 2.0 - 1.0,
                    (f * 0.414_214).fract() * 2.0 - 1.0,
                    (f * 0.732_051).fract() * 2.0 - 1.0,
                );
                batch.push(&ShadingSample {
                    p_object: p,
                    n_object: p.normalize_or(Vec3::Y),
                    incident: Vec3::NEG_Z,
                    uv: Vec2::new(p.x, p.y),
                    footprint: 2e-3,
                    ..Default::default()
                });
            }
            batch
        })
        .collect()
}

/// The three stages of the bind stage, for one script and one set of bound outputs.
fn variants(script: &str, bound: &[&str]) -> Vec<(String, Arc<dyn SurfaceTexture>)> {
    let path = example(script);
    let source = std::fs::read_to_string(&path).unwrap();
    let compiled =
        texl::vm::compile_source(&path.to_string_lossy(), &source, &FileSystemLoader, None)
            .unwrap_or_else(|error| panic!("{error}"));
    let unspecialised = VmTexture::from_program(compiled.texture.unspecialised()).unwrap();
    let folded = VmTexture::compile_file(&path, None, []).unwrap();
    let narrowed = folded
        .specialised_to_outputs(bound)
        .unwrap()
        .expect("the bound outputs are fewer than all");
    vec![
        ("unspecialised".into(), Arc::new(unspecialised)),
        ("folded".into(), Arc::new(folded)),
        ("folded+outputs".into(), Arc::new(narrowed)),
    ]
}

fn evaluate(criterion: &mut Criterion) {
    let batches = batches();
    for (script, bound, label) in [
        ("stone.texl", &["color"][..], "stone_color"),
        ("stone.texl", &["color", "height"][..], "stone_color_height"),
        ("veined_marble.texl", &["color"][..], "veined_marble_color"),
    ] {
        let mut group = criterion.benchmark_group(format!("evaluate/{label}"));
        group.throughput(Throughput::Elements((BATCHES * SHADING_BATCH_SIZE) as u64));
        for (name, texture) in variants(script, bound) {
            let mut outputs = TextureOutputs::new(texture.outputs(), SHADING_BATCH_SIZE);
            group.bench_function(&name, |bencher| {
                bencher.iter(|| {
                    for batch in &batches {
                        texture.evaluate(black_box(batch), &mut outputs);
                    }
                    black_box(&outputs);
                });
            });
        }
        group.finish();
    }
}

/// A texture that will not drop outputs: the bind stage keeps all of them.
struct EveryOutput(Arc<dyn SurfaceTexture>);

impl SurfaceTexture for EveryOutput {
    fn outputs(&self) -> &[OutputDesc] {
        self.0.outputs()
    }
    fn evaluate(&self, batch: &ShadingBatch, out: &mut TextureOutputs) {
        self.0.evaluate(batch, out);
    }
}

fn render(criterion: &mut Criterion) {
    let path = example("stone.texl");
    let narrowed = default_scene(
        Arc::new(VmTexture::compile_file(&path, None, []).unwrap()),
        DefaultObject::Sphere,
    );
    let every_output = default_scene(
        Arc::new(EveryOutput(Arc::new(
            VmTexture::compile_file(&path, None, []).unwrap(),
        ))),
        DefaultObject::Sphere,
    );
    let options = RenderOptions {
        width: Some(96),
        height: Some(72),
        samples_per_pixel: Some(4),
        threads: Some(1),
        ..RenderOptions::default()
    };
    let mut group = criterion.benchmark_group("render/stone_default_scene_96x72x4");
    group.sample_size(10);
    group.throughput(Throughput::Elements(96 * 72 * 4));
    for (name, scene) in [
        ("bound_outputs", &narrowed),
        ("every_output", &every_output),
    ] {
        group.bench_function(name, |bencher| {
            bencher.iter(|| black_box(render_scene(scene, &options).unwrap()));
        });
    }
    group.finish();
}

/// Raster mode on `examples/checkerboard_mip.toml` (a textured plane under
/// one sphere light: nothing can cast a shadow), with the light's shadow
/// Z-buffer (a cube of six 1024² depth maps) skipped and built.
fn shadow_maps(criterion: &mut Criterion) {
    let scene = texl::render::load_scene(
        &example("checkerboard_mip.toml"),
        &texl::render::texturing::texl::VmTextureFactory::default(),
    )
    .unwrap_or_else(|error| panic!("{error}"));
    let mut group = criterion.benchmark_group("raster/checkerboard_plane_160x120x4");
    group.sample_size(10);
    for (name, build_every_shadow_map) in [("skipped", false), ("built", true)] {
        let options = RenderOptions {
            width: Some(160),
            height: Some(120),
            samples_per_pixel: Some(4),
            threads: Some(1),
            mode: texl::render::RenderMode::Raster,
            build_every_shadow_map,
            ..RenderOptions::default()
        };
        group.bench_function(name, |bencher| {
            bencher.iter(|| black_box(render_scene(&scene, &options).unwrap()));
        });
    }
    group.finish();
}

criterion_group!(benches, evaluate, render, shadow_maps);
criterion_main!(benches);
