//! Parameter ranges (`scale: float = 2.5 in 0.1..10`): a value bound outside
//! the declared range is an error wherever values meet parameters — the
//! library's specialisation, a scene's or `--set`'s value in `texl render`,
//! and `texl eval --set`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use texl::check::MemoryLoader;
use texl::ir::Constant;
use texl::ir::specialise::{Specialisation, SpecialiseError};
use texl::render::texturing::factory::ParameterValue;
use texl::render::texturing::texl::VmTexture;

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

const RANGED: &str = "texture t(scale: float = 2.5 in 0.1..10, octaves: int = 4 in 1..8) -> float {\n    scale * octaves\n}\n";

fn bind(name: &str, value: Constant) -> Result<(), SpecialiseError> {
    let compiled =
        texl::vm::compile_source("ranged.texl", RANGED, &MemoryLoader::new(), None).unwrap();
    compiled
        .texture
        .specialise(&Specialisation {
            bindings: vec![(name.to_string(), vec![value])],
            used_outputs: None,
        })
        .map(|_| ())
}

#[test]
fn specialising_a_parameter_outside_its_range_is_an_error() {
    assert!(
        bind("scale", Constant::Float(0.1)).is_ok(),
        "the low end is included"
    );
    assert!(
        bind("scale", Constant::Float(10.0)).is_ok(),
        "the high end is included"
    );
    assert!(bind("octaves", Constant::Int(8)).is_ok());
    let error = bind("scale", Constant::Float(10.5)).expect_err("above the range");
    assert!(
        matches!(error, SpecialiseError::OutOfRange { ref name, .. } if name == "scale"),
        "{error:?}"
    );
    assert_eq!(
        error.to_string(),
        "parameter `scale` is declared `in 0.1..10.0`; 10.5 is outside that range"
    );
    assert!(
        bind("scale", Constant::Float(f64::NAN)).is_err(),
        "NaN is in no range"
    );
    // An int given for a float parameter is converted, then checked.
    assert!(bind("scale", Constant::Int(11)).is_err());
    assert!(bind("octaves", Constant::Int(0)).is_err());
}

#[test]
fn a_scene_value_outside_the_range_is_refused() {
    let parameters = BTreeMap::from([("scale".to_string(), ParameterValue::Float(20.0))]);
    let error = VmTexture::compile_file(
        &example("marble.texl"),
        None,
        parameters.iter().map(|(k, v)| (k.as_str(), v)),
    )
    .err()
    .expect("scale = 20 is outside 0.1..10");
    assert!(
        error.contains("`scale`") && error.contains("0.1..10.0"),
        "{error}"
    );
}

#[test]
fn render_set_outside_the_range_fails_before_rendering() {
    let output = std::env::temp_dir().join(format!("texl-range-{}.png", std::process::id()));
    let result = Command::new(env!("CARGO_BIN_EXE_texl"))
        .arg("render")
        .arg(example("marble.texl"))
        .args(["--size", "8x8", "--set", "veins=9", "-o"])
        .arg(&output)
        .output()
        .expect("run texl");
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("`veins`") && stderr.contains("in 0.0..4.0"),
        "{stderr}"
    );
    assert!(!output.exists(), "no image is written");
}

#[test]
fn eval_set_outside_the_range_is_an_error() {
    let result = Command::new(env!("CARGO_BIN_EXE_texl"))
        .arg("eval")
        .arg(example("marble.texl"))
        .args(["--at", "0,0,0", "--set", "scale=0.01"])
        .output()
        .expect("run texl");
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("0.01 is outside that range"), "{stderr}");
    let inside = Command::new(env!("CARGO_BIN_EXE_texl"))
        .arg("eval")
        .arg(example("marble.texl"))
        .args(["--at", "0,0,0", "--set", "scale=10"])
        .output()
        .expect("run texl");
    assert!(
        inside.status.success(),
        "{}",
        String::from_utf8_lossy(&inside.stderr)
    );
}
