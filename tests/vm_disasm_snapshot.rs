//! A few disassembly snapshots (not one per instruction: behaviour is tested
//! elsewhere). Set `TEXL_UPDATE_SNAPSHOTS=1` to rewrite them, then review the
//! diff in git.

use texl::check::MemoryLoader;
use texl::ir::specialise::Specialisation;
use texl::vm::compile_source;

fn check(name: &str, source: &str, spec: Specialisation) {
    let compiled = compile_source(
        &format!("{name}.texl"),
        source,
        &MemoryLoader::default(),
        None,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let text = compiled.texture.specialise(&spec).unwrap().disassemble();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/snapshots/vm")
        .join(format!("{name}.disasm"));
    if std::env::var_os("TEXL_UPDATE_SNAPSHOTS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &text).unwrap();
    }
    let expected = std::fs::read_to_string(&path).unwrap_or_else(|_| {
        panic!(
            "missing snapshot {}; run with TEXL_UPDATE_SNAPSHOTS=1",
            path.display()
        )
    });
    assert_eq!(text, expected, "disassembly of {name} changed");
}

#[test]
fn marble_snapshot() {
    let source = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/marble.texl"),
    )
    .unwrap();
    check("marble", &source, Specialisation::default());
}

#[test]
fn divergent_loop_snapshot() {
    check(
        "divergent_loop",
        "texture t(gain: float = 0.5) -> float {\n  let mut s = 0.0;\n  for i in 0..int(P.x) {\n    if i % 2 == 0 { s = s + gain; } else { s = s - 1.0; }\n  }\n  s\n}\n",
        Specialisation::default(),
    );
}

#[test]
fn specialisation_drops_the_unused_height() {
    let source = "texture rough(amount: float = 0.05) -> { color: color, height: float } {\n    { color: rgb(0.7, 0.7, 0.7), height: amount * fbm(P * 8.0) }\n}\n";
    let spec = Specialisation {
        bindings: vec![],
        used_outputs: Some(vec!["color".into()]),
    };
    check("rough_color_only", source, spec);
}
