//! `texl params FILE.texl [--json]`: the JSON shape tools (the preview page)
//! rely on, checked on every example against what the compiler itself says
//! about each texture, and the readable table.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;
use texl::check::FileSystemLoader;

fn examples() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut scripts: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("examples/")
        .map(|entry| entry.expect("entry").path())
        .filter(|path| path.extension().is_some_and(|e| e == "texl"))
        .collect();
    scripts.sort();
    assert!(
        scripts.len() >= 5,
        "expected the example scripts in {}",
        dir.display()
    );
    scripts
}

fn params(args: &[&str], file: &Path) -> (i32, String, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_texl"))
        .arg("params")
        .arg(file)
        .args(args)
        .output()
        .expect("run texl");
    (
        output.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&output.stdout).into_owned(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

/// An object's keys, sorted.
fn keys_of(value: &Value) -> Vec<&str> {
    let mut keys: Vec<&str> = value
        .as_object()
        .expect("an object")
        .keys()
        .map(String::as_str)
        .collect();
    keys.sort_unstable();
    keys
}

fn components(ty: &str) -> Option<usize> {
    match ty {
        "float" | "int" | "bool" => None,
        "vec2" => Some(2),
        "vec3" | "color" => Some(3),
        other => panic!("unknown type {other}"),
    }
}

#[test]
fn params_json_of_every_example_has_the_documented_shape() {
    for script in examples() {
        let (code, stdout, stderr) = params(&["--json"], &script);
        assert_eq!(code, 0, "{}: {stderr}", script.display());
        let json: Value = serde_json::from_str(&stdout).expect("valid JSON");
        assert_eq!(keys_of(&json), ["file", "textures"], "{}", script.display());
        assert_eq!(json["file"], script.to_string_lossy().as_ref());
        let textures = json["textures"].as_array().expect("textures array");
        assert!(!textures.is_empty(), "{}", script.display());
        for texture in textures {
            let name = texture["name"].as_str().expect("name");
            // What the compiler says about the same texture.
            let source = std::fs::read_to_string(&script).unwrap();
            let compiled = texl::vm::compile_source(
                &script.to_string_lossy(),
                &source,
                &FileSystemLoader,
                Some(name),
            )
            .expect("compiles");
            assert_eq!(
                keys_of(texture),
                ["globals", "name", "outputs", "parameters"],
                "{name}"
            );
            let outputs = texture["outputs"].as_array().expect("outputs");
            let compiled_outputs = compiled.texture.outputs();
            assert_eq!(outputs.len(), compiled_outputs.len(), "{name}");
            for (json_output, output) in outputs.iter().zip(compiled_outputs) {
                let expected_name = if output.name.is_empty() {
                    "value"
                } else {
                    &output.name
                };
                assert_eq!(json_output["name"], expected_name, "{name}");
                assert_eq!(json_output["type"], output.type_name.as_str(), "{name}");
            }
            for global in texture["globals"].as_array().expect("globals") {
                let global = global.as_str().expect("a global's name");
                assert!(
                    texl::check::typed::Global::from_name(global).is_some(),
                    "{name}: {global}"
                );
            }
            let parameters = texture["parameters"].as_array().expect("parameters");
            let compiled_params = compiled.texture.params();
            assert_eq!(parameters.len(), compiled_params.len(), "{name}");
            for (parameter, info) in parameters.iter().zip(compiled_params) {
                assert_eq!(
                    keys_of(parameter),
                    ["default", "name", "range", "type"],
                    "{name}"
                );
                assert_eq!(parameter["name"], info.name.as_str());
                let ty = parameter["type"].as_str().expect("type");
                assert_eq!(ty, info.type_name);
                let default = &parameter["default"];
                match components(ty) {
                    Some(n) => assert_eq!(default.as_array().map(Vec::len), Some(n), "{name}"),
                    None if ty == "bool" => assert!(default.is_boolean(), "{name}"),
                    None if ty == "int" => assert!(default.is_i64(), "{name}"),
                    None => assert!(default.is_f64(), "{name}"),
                }
                let range = &parameter["range"];
                if !range.is_null() {
                    let ends = range.as_array().expect("range [low, high]");
                    assert_eq!(ends.len(), 2);
                    let (low, high) = (ends[0].as_f64().unwrap(), ends[1].as_f64().unwrap());
                    assert!(low < high, "{name}");
                    let value = default.as_f64().expect("a ranged default is a number");
                    assert!((low..=high).contains(&value), "{name}");
                }
            }
        }
    }
}

#[test]
fn marble_lists_its_ranges_and_reads_only_p() {
    let marble = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/marble.texl");
    let (code, stdout, stderr) = params(&["--json"], &marble);
    assert_eq!(code, 0, "{stderr}");
    let json: Value = serde_json::from_str(&stdout).unwrap();
    let texture = &json["textures"][0];
    assert_eq!(texture["name"], "marble");
    assert_eq!(texture["globals"], serde_json::json!(["P"]));
    assert_eq!(
        texture["outputs"],
        serde_json::json!([{"name": "value", "type": "color"}])
    );
    assert_eq!(
        texture["parameters"][0],
        serde_json::json!({"name": "scale", "type": "float", "default": 2.5, "range": [0.1, 10.0]})
    );
}

#[test]
fn params_table_and_errors() {
    let stone = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/stone.texl");
    let (code, stdout, _) = params(&[], &stone);
    assert_eq!(code, 0);
    assert!(stdout.starts_with("texture stone\n"), "{stdout}");
    assert!(
        stdout.contains("outputs:  color: color, height: float"),
        "{stdout}"
    );
    assert!(stdout.contains("globals:  P, time"), "{stdout}");
    assert!(
        stdout
            .lines()
            .any(|line| line.split_whitespace().collect::<Vec<_>>()
                == ["scale", "float", "3.0", "-"]),
        "{stdout}"
    );

    let dir = std::env::temp_dir().join(format!("texl-params-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.texl");
    std::fs::write(&bad, "texture t() -> float { P }\n").unwrap();
    let (code, stdout, stderr) = params(&["--json"], &bad);
    assert_eq!(code, 1);
    assert!(stdout.is_empty());
    assert!(stderr.contains("bad.texl:1:"), "{stderr}");
    let (code, _, _) = params(&[], &dir.join("missing.texl"));
    assert_eq!(code, 2);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A mode parameter: `texl params --json` gives its type `mode`, its
/// default by name and its choices, the table lists them; `texl eval --set`
/// and a scene file choose one by name, and an unknown name is an error
/// listing the choices.
#[test]
fn a_mode_parameter_is_listed_with_its_choices_and_set_by_name() {
    let directory = std::env::temp_dir().join(format!("texl-params-mode-{}", std::process::id()));
    std::fs::create_dir_all(&directory).unwrap();
    let script = directory.join("waves.texl");
    std::fs::write(
        &script,
        "texture waves(profile: mode(sine, saw, tri) = tri) -> float {\n\
         \x20   if profile == sine { 1.0 } else if profile == saw { 2.0 } else { 3.0 }\n\
         }\n",
    )
    .unwrap();
    let (code, json, stderr) = params(&["--json"], &script);
    assert_eq!(code, 0, "{stderr}");
    let document: Value = serde_json::from_str(&json).unwrap();
    let parameter = &document["textures"][0]["parameters"][0];
    assert_eq!(parameter["type"], "mode", "{json}");
    assert_eq!(parameter["default"], "tri", "{json}");
    assert_eq!(
        parameter["choices"],
        serde_json::json!(["sine", "saw", "tri"])
    );
    assert_eq!(parameter["range"], Value::Null, "{json}");
    let (code, table, _) = params(&[], &script);
    assert_eq!(code, 0);
    assert!(table.contains("sine | saw | tri"), "{table}");

    let eval = |set: &str| {
        Command::new(env!("CARGO_BIN_EXE_texl"))
            .arg("eval")
            .arg(&script)
            .args(["--at", "0,0,0", "--set", set])
            .output()
            .expect("run texl")
    };
    let saw = eval("profile=saw");
    assert!(
        saw.status.success(),
        "{}",
        String::from_utf8_lossy(&saw.stderr)
    );
    assert!(String::from_utf8_lossy(&saw.stdout).contains('2'));
    let wrong = eval("profile=square");
    assert_eq!(wrong.status.code(), Some(1));
    let message = String::from_utf8_lossy(&wrong.stderr);
    assert!(
        message.contains("not one of its choices: sine, saw, tri"),
        "{message}"
    );

    // A scene's material table names the choice.
    let render = |choice: &str| {
        let scene = directory.join(format!("{choice}.toml"));
        std::fs::write(
            &scene,
            format!(
                "[render]\nsize = [8, 8]\nspp = 1\n\n[camera]\nlook_from = [0, 0, 3]\n\
                 look_at = [0, 0, 0]\nfov = 40\n\n[[lights]]\ntype = \"directional\"\n\
                 direction = [0, 0, -1]\nradiance = [1, 1, 1]\n\n[materials.m]\n\
                 texture = {{ file = \"waves.texl\", parameters = {{ profile = \"{choice}\" }} }}\n\n\
                 [[objects]]\nshape = {{ type = \"sphere\", radius = 1.0 }}\nmaterial = \"m\"\n"
            ),
        )
        .unwrap();
        Command::new(env!("CARGO_BIN_EXE_texl"))
            .args(["render", "--scene"])
            .arg(&scene)
            .arg("-o")
            .arg(directory.join(format!("{choice}.png")))
            .output()
            .expect("run texl")
    };
    let saw = render("saw");
    assert!(
        saw.status.success(),
        "{}",
        String::from_utf8_lossy(&saw.stderr)
    );
    let wrong = render("square");
    assert_eq!(
        wrong.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&wrong.stderr)
    );
    let message = String::from_utf8_lossy(&wrong.stderr);
    assert!(
        message.contains("not one of its choices: sine, saw, tri"),
        "{message}"
    );
}
