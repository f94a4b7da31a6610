//! The pixel probe (`texl render … --probe X,Y`, `render::probe_pixel`):
//! what the camera samples of one pixel hit and what the texture computed
//! there, checked against the texture evaluated on its own at the reported
//! point.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;

use glam::DVec3;
use texl::render::scene::default_scene::{DefaultObject, default_scene};
use texl::render::shading::ShadingSample;
use texl::render::texturing::texl::VmTexture;
use texl::render::{
    ProbeError, RenderOptions, ShadingBatch, SurfaceTexture, TextureOutputs, probe_pixel,
};

fn marble() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/marble.texl")
}

fn options(size: u32, spp: u32) -> RenderOptions {
    RenderOptions {
        width: Some(size),
        height: Some(size),
        samples_per_pixel: Some(spp),
        ..RenderOptions::default()
    }
}

#[test]
fn probe_reports_the_texture_outputs_the_texture_computes_at_that_point() {
    let texture: Arc<dyn SurfaceTexture> =
        Arc::new(VmTexture::compile_file(&marble(), None, []).unwrap());
    let scene = default_scene(texture.clone(), DefaultObject::default());
    let report = probe_pixel(&scene, &options(48, 3), 24, 24).expect("probe");
    assert_eq!(report.pixel, [24, 24]);
    assert_eq!(report.samples.len(), 3);
    for sample in &report.samples {
        assert!((24.0..25.0).contains(&sample.film[0]), "{:?}", sample.film);
        let hit = sample
            .hit
            .as_ref()
            .expect("the centre pixel hits the object");
        assert!(hit.footprint > 0.0, "a camera ray has a footprint");
        assert_eq!(hit.outputs.len(), 1);
        // The same texture at the reported point and footprint, alone.
        let mut batch = ShadingBatch::with_capacity(1);
        batch.push(&ShadingSample {
            p_object: DVec3::from_array(hit.p_texture).as_vec3(),
            footprint: hit.footprint,
            ..ShadingSample::default()
        });
        let mut out = TextureOutputs::new(texture.outputs(), 1);
        texture.evaluate(&batch, &mut out);
        assert_eq!(
            hit.outputs[0].value,
            out.color_at(0, 0).to_array().to_vec(),
            "{}",
            hit.outputs[0].name
        );
    }
    // marble makes one band-limited call, `turbulence(p)` with p = P * 2.5,
    // whose footprint is 2.5 times the sample's.
    let source = std::fs::read_to_string(marble()).unwrap();
    let (line_index, line) = source
        .lines()
        .enumerate()
        .find(|(_, line)| line.contains("turbulence(p)"))
        .unwrap();
    let column = line.find("turbulence(p)").unwrap() + 1;
    for sample in &report.samples {
        let hit = sample.hit.as_ref().unwrap();
        let [call] = hit.band_limited_calls.as_slice() else {
            panic!("{:?}", hit.band_limited_calls)
        };
        assert_eq!(call.function, "turbulence");
        assert!(
            call.location
                .ends_with(&format!("marble.texl:{}:{column}", line_index + 1)),
            "{}",
            call.location
        );
        let expected = 2.5 * f64::from(hit.footprint);
        assert!(
            (call.footprint - expected).abs() <= 1e-6 * expected,
            "{call:?}"
        );
        assert!(
            call.octaves_kept > 0.0 && call.octaves_kept < f64::from(call.max_octaves),
            "a pixel's footprint drops some octaves: {call:?}"
        );
    }
    let json = serde_json::to_value(&report).unwrap();
    assert!(json["samples"][0]["hit"]["outputs"][0]["value"].is_array());
}

#[test]
fn probe_of_the_background_and_outside_the_image() {
    let texture: Arc<dyn SurfaceTexture> =
        Arc::new(VmTexture::compile_file(&marble(), None, []).unwrap());
    let scene = default_scene(texture, DefaultObject::default());
    let corner = probe_pixel(&scene, &options(32, 1), 0, 0).unwrap();
    assert!(corner.samples.iter().all(|s| s.hit.is_none()));
    let outside = probe_pixel(&scene, &options(32, 1), 32, 0).unwrap_err();
    assert!(
        matches!(outside, ProbeError::OutsideImage { .. }),
        "{outside}"
    );
}

#[test]
fn render_probe_prints_the_sample_and_writes_no_image() {
    let output = std::env::temp_dir().join(format!("texl-probe-{}.png", std::process::id()));
    let run = |pixel: &str| {
        Command::new(env!("CARGO_BIN_EXE_texl"))
            .arg("render")
            .arg(marble())
            .args(["--size", "40x40", "--spp", "1", "--probe", pixel, "-o"])
            .arg(&output)
            .output()
            .expect("run texl")
    };
    let result = run("20,20");
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    assert!(
        stdout.starts_with("pixel 20,20 of 40x40: 1 camera sample(s)"),
        "{stdout}"
    );
    for field in [
        "object 0",
        "P texture",
        "footprint",
        "output color = (",
        "octaves kept",
    ] {
        assert!(stdout.contains(field), "{field} in {stdout}");
    }
    assert!(!output.exists(), "--probe writes no image");
    let outside = run("40,3");
    assert_eq!(outside.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&outside.stderr).contains("outside the 40x40 image"));
    let bad = run("1.5,2");
    assert_eq!(
        bad.status.code(),
        Some(2),
        "a malformed pixel is a usage error"
    );
}
