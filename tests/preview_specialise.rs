//! `VmTexture::with_parameters`: a live preview follows a slider by
//! specialising the compiled texture again, not by recompiling the script.

use std::path::Path;
use texl::render::ParameterValue;
use texl::render::texturing::texl::{Precision, TextureQuality, VmTexture};

#[test]
fn with_parameters_is_the_texture_compiled_with_those_values() {
    let path = Path::new("examples/marble.texl");
    let scale = ParameterValue::Float(4.0);
    let veins = ParameterValue::Float(0.3);
    let values = [("scale", &scale), ("veins", &veins)];
    let compiled = VmTexture::compile_file(path, None, values).unwrap();
    let base = VmTexture::compile_file(path, None, std::iter::empty()).unwrap();
    let respecialised = base.with_parameters(values).unwrap();
    assert_eq!(
        respecialised.program().disassemble(),
        compiled.program().disassemble()
    );
    assert_ne!(
        base.program().disassemble(),
        compiled.program().disassemble()
    );
}

#[test]
fn with_parameters_keeps_the_precision_and_checks_the_values() {
    let quality = TextureQuality {
        precision: Precision::F64,
        ..TextureQuality::DEFAULT
    };
    let base = VmTexture::compile_file_with_quality(
        Path::new("examples/marble.texl"),
        None,
        std::iter::empty(),
        &quality,
    )
    .unwrap();
    let flag = ParameterValue::Bool(true);
    assert!(base.with_parameters([("nope", &flag)]).is_err());
    assert!(base.with_parameters([("scale", &flag)]).is_err());
    let scale = ParameterValue::Float(1.5);
    let texture = base.with_parameters([("scale", &scale)]).unwrap();
    assert_eq!(texture.precision(), Precision::F64);
}
