//! The bind stage: `.texl` textures compiled to the VM and called by the
//! renderer through `SurfaceTexture` (src/render/texturing/texl.rs).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use glam::{Vec2, Vec3};
use texl::eval::{Sample, evaluate};
use texl::render::scene::default_scene::{DefaultObject, default_scene};
use texl::render::shading::ShadingSample;
use texl::render::texturing::texl::VmTexture;
use texl::render::{
    OutputKind, ParameterValue, RenderOptions, ShadingBatch, SurfaceTexture, TextureOutputs,
    render_scene,
};
use texl::syntax::source::FileSystemLoader;

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

/// Deterministic pseudo-random points in [-2, 2]³ (a 64-bit LCG).
fn points(count: usize) -> Vec<Vec3> {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((state >> 40) as f32 / (1u64 << 24) as f32) * 4.0 - 2.0
    };
    (0..count)
        .map(|_| Vec3::new(next(), next(), next()))
        .collect()
}

fn batch_at(ps: &[Vec3]) -> ShadingBatch {
    let mut batch = ShadingBatch::with_capacity(ps.len());
    for &p in ps {
        batch.push(&ShadingSample {
            p_object: p,
            p_world: p,
            n_object: Vec3::Z,
            n_world: Vec3::Z,
            ng_world: Vec3::Z,
            incident: -Vec3::Z,
            uv: Vec2::new(p.x, p.y),
            ..ShadingSample::default()
        });
    }
    batch
}

#[test]
fn vm_texture_agrees_with_the_reference_evaluator() {
    let path = example("marble.texl");
    let texture = VmTexture::compile_file(&path, None, []).unwrap();
    assert_eq!(texture.outputs().len(), 1);
    assert_eq!(texture.outputs()[0].kind, OutputKind::Color);

    // 100 samples: one full 64-lane shading batch and a partial one.
    let ps = points(100);
    let batch = batch_at(&ps);
    let mut out = TextureOutputs::new(texture.outputs(), batch.len());
    texture.evaluate(&batch, &mut out);

    let source = std::fs::read_to_string(&path).unwrap();
    let program =
        texl::check::check_source(&path.to_string_lossy(), &source, &FileSystemLoader).unwrap();
    let marble = program.texture("marble").unwrap();
    let mut worst = 0.0f64;
    for (lane, p) in ps.iter().enumerate() {
        let sample = Sample {
            p: [f64::from(p.x), f64::from(p.y), f64::from(p.z)],
            n: [0.0, 0.0, 1.0],
            i: [0.0, 0.0, -1.0],
            uv: [f64::from(p.x), f64::from(p.y)],
            time: 0.0,
            footprint: 0.0,
            ..Sample::default()
        };
        let reference = evaluate(&program, marble, &[], sample).unwrap();
        let got = out.color_at(0, lane);
        for (channel, &want) in reference.iter().enumerate() {
            worst = worst.max((f64::from(got[channel]) - want).abs());
        }
    }
    // f32 VM against the f64 evaluator: 8 octaves of noise and a sine of a
    // value up to ~10 lose a few ulps of f32 each.
    assert!(worst < 2e-4, "largest difference {worst}");
}

#[test]
fn scene_parameters_specialise_the_texture_and_unknown_ones_are_refused() {
    let path = example("marble.texl");
    let ps = points(8);
    let batch = batch_at(&ps);
    let evaluate_with = |veins: f64| {
        let parameters = BTreeMap::from([("veins".to_string(), ParameterValue::Float(veins))]);
        let texture =
            VmTexture::compile_file(&path, None, parameters.iter().map(|(k, v)| (k.as_str(), v)))
                .unwrap();
        let mut out = TextureOutputs::new(texture.outputs(), batch.len());
        texture.evaluate(&batch, &mut out);
        (0..batch.len())
            .map(|lane| out.color_at(0, lane))
            .collect::<Vec<_>>()
    };
    assert_ne!(evaluate_with(0.0), evaluate_with(1.2));

    let parameters = BTreeMap::from([("vein".to_string(), ParameterValue::Float(1.0))]);
    let error =
        VmTexture::compile_file(&path, None, parameters.iter().map(|(k, v)| (k.as_str(), v)))
            .err()
            .expect("unknown parameter is an error");
    assert!(
        error.contains("`vein`") && error.contains("veins") && error.contains("stripes"),
        "{error}"
    );
}

#[test]
fn default_scene_marble_sphere_renders_veins_without_nans() {
    let texture = VmTexture::compile_file(&example("marble.texl"), None, []).unwrap();
    let scene = default_scene(std::sync::Arc::new(texture), DefaultObject::Sphere);
    let output = render_scene(
        &scene,
        &RenderOptions {
            width: Some(96),
            height: Some(96),
            samples_per_pixel: Some(1),
            threads: Some(1),
            ..RenderOptions::default()
        },
    )
    .unwrap();
    assert_eq!(output.stats.nan_samples + output.stats.infinite_samples, 0);
    assert!(output.stats.texture_batches > 0);
    // The sphere fills the middle of the frame: its pixels vary (veins),
    // unlike a flat-coloured sphere whose variation is shading alone.
    let image = &output.image;
    let centre: Vec<f32> = (40..56)
        .flat_map(|y| (40..56).map(move |x| (x, y)))
        .map(|(x, y)| image.pixel(x, y).x)
        .collect();
    let mean = centre.iter().sum::<f32>() / centre.len() as f32;
    let variance = centre.iter().map(|v| (v - mean).powi(2)).sum::<f32>() / centre.len() as f32;
    assert!(variance.sqrt() > 0.02, "centre std-dev {}", variance.sqrt());
}

#[test]
fn cli_renders_a_texl_file_on_the_default_scene() {
    let dir = std::env::temp_dir().join(format!("texl-render-texl-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("marble.png");
    let status = Command::new(env!("CARGO_BIN_EXE_texl"))
        .args([
            "render",
            &example("marble.texl").to_string_lossy(),
            "--size",
            "64x48",
            "--spp",
            "1",
            "-o",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let image = image::open(&out).unwrap();
    assert_eq!((image.width(), image.height()), (64, 48));

    let bad = Command::new(env!("CARGO_BIN_EXE_texl"))
        .args([
            "render",
            &example("marble.texl").to_string_lossy(),
            "--set",
            "vein=2",
            "-o",
        ])
        .arg(dir.join("never.png"))
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert!(stderr.contains("veins"), "{stderr}");
    assert!(!dir.join("never.png").exists());
    std::fs::remove_dir_all(&dir).ok();
}
