//! The parameter document of a script, the body of `GET /api/params`:
//!
//! ```json
//! {"file": "examples/marble.texl",
//!  "textures": [{"name": "marble",
//!                "outputs": [{"name": "value", "type": "color"}],
//!                "globals": ["P", "time"],
//!                "parameters": [{"name": "scale", "type": "float", "default": 2.5,
//!                                "range": null}]}]}
//! ```
//!
//! `type` is the texl type name; vector and colour defaults are arrays;
//! `range` is the declared `[lo, hi]` or `null` (the page then picks one
//! around the default); a record texture lists each field as an output.

use serde_json::{Value, json};
use texl::ir::{Constant, GlobalLane};
use texl::render::shading::globals_read;
use texl::vm::CompiledTexture;

/// The document for `file`'s textures, in declaration order.
pub fn params_document(file: &str, textures: &[(&str, &CompiledTexture)]) -> Value {
    let textures: Vec<Value> = textures
        .iter()
        .map(|(name, texture)| texture_entry(name, texture))
        .collect();
    json!({ "file": file, "textures": textures })
}

fn texture_entry(name: &str, texture: &CompiledTexture) -> Value {
    let outputs: Vec<Value> = texture
        .outputs()
        .iter()
        .map(|output| {
            // A texture returning one value has no field name.
            let name = if output.name.is_empty() {
                "value"
            } else {
                output.name.as_str()
            };
            json!({ "name": name, "type": output.type_name })
        })
        .collect();
    let code = texture.unspecialised();
    let code = code.code();
    let mut lanes_read = [false; GlobalLane::COUNT];
    for lane in GlobalLane::ALL {
        lanes_read[lane.index()] = code.globals[lane.index()].is_some();
    }
    let parameters: Vec<Value> = texture
        .params()
        .iter()
        .map(|param| {
            let lanes: Vec<Value> = param.default.iter().map(|&c| constant_json(c)).collect();
            let default = if lanes.len() == 1 && !param.type_name.starts_with("vec") {
                lanes.into_iter().next().unwrap_or(Value::Null)
            } else {
                Value::Array(lanes)
            };
            json!({
                "name": param.name,
                "type": param.type_name,
                "default": default,
                // The language has no range syntax yet.
                "range": Value::Null,
            })
        })
        .collect();
    json!({
        "name": name,
        "outputs": outputs,
        "globals": globals_read(&lanes_read),
        "parameters": parameters,
    })
}

fn constant_json(constant: Constant) -> Value {
    match constant {
        Constant::Float(value) => json!(value),
        Constant::Int(value) => json!(value),
        Constant::Bool(value) => json!(value),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use texl::check::MemoryLoader;

    fn compiled(source: &str, name: &str) -> CompiledTexture {
        texl::vm::compile_source("t.texl", source, &MemoryLoader::new(), Some(name))
            .unwrap()
            .texture
    }

    #[test]
    fn the_document_has_the_schema_the_page_reads() {
        let source = "texture marble(scale: float = 2.5, n: int = 3, on: bool = true, \
                      tint: color = rgb(1.0, 0.5, 0.25), offset: vec3 = vec3(0.0, 1.0, 2.0)) -> color {\n\
                      tint * noise(P * scale + vec3(time, 0.0, 0.0)) }\n";
        let texture = compiled(source, "marble");
        let document = params_document("t.texl", &[("marble", &texture)]);
        assert_eq!(document["file"], "t.texl");
        let entry = &document["textures"][0];
        assert_eq!(entry["name"], "marble");
        assert_eq!(
            entry["outputs"],
            json!([{ "name": "value", "type": "color" }])
        );
        assert_eq!(entry["globals"], json!(["P", "time"]));
        assert_eq!(
            entry["parameters"],
            json!([
                { "name": "scale", "type": "float", "default": 2.5, "range": null },
                { "name": "n", "type": "int", "default": 3, "range": null },
                { "name": "on", "type": "bool", "default": true, "range": null },
                { "name": "tint", "type": "color", "default": [1.0, 0.5, 0.25], "range": null },
                { "name": "offset", "type": "vec3", "default": [0.0, 1.0, 2.0], "range": null },
            ])
        );
    }

    #[test]
    fn a_record_texture_lists_each_field() {
        let source = "texture stone() -> { albedo: color, height: float } {\n\
                      { albedo: rgb(0.5, 0.5, 0.5), height: noise(P) } }\n";
        let texture = compiled(source, "stone");
        let document = params_document("t.texl", &[("stone", &texture)]);
        assert_eq!(
            document["textures"][0]["outputs"],
            json!([{ "name": "albedo", "type": "color" }, { "name": "height", "type": "float" }])
        );
        assert_eq!(document["textures"][0]["parameters"], json!([]));
    }
}
