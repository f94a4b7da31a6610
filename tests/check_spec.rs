//! `lang/SPEC.md` §7 is the builtin table, generated: this test fails when
//! they differ. `TEXL_UPDATE_SNAPSHOTS=1` rewrites the section.

const BEGIN: &str = "<!-- builtins:begin -->\n";
const END: &str = "<!-- builtins:end -->";

#[test]
fn the_spec_lists_every_builtin_exactly_as_the_table() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("lang/SPEC.md");
    let spec = std::fs::read_to_string(&path).expect("lang/SPEC.md");
    let start = spec.find(BEGIN).expect("begin marker") + BEGIN.len();
    let end = spec.find(END).expect("end marker");
    let generated = texl::builtins::markdown_table();
    if std::env::var_os("TEXL_UPDATE_SNAPSHOTS").is_some() {
        let updated = format!("{}{}{}", &spec[..start], generated, &spec[end..]);
        std::fs::write(&path, updated).expect("write SPEC.md");
        return;
    }
    assert_eq!(
        &spec[start..end],
        generated,
        "lang/SPEC.md §7 is out of date: rerun with TEXL_UPDATE_SNAPSHOTS=1"
    );
    for info in texl::builtins::BUILTINS {
        assert!(
            spec.contains(&info.signature()),
            "{} missing",
            info.signature()
        );
    }
}

#[test]
fn the_spec_documents_every_global_and_keyword() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("lang/SPEC.md");
    let spec = std::fs::read_to_string(&path).expect("lang/SPEC.md");
    for global in texl::check::typed::Global::ALL {
        assert!(
            spec.contains(&format!("| `{}` | `{}` |", global.name(), global.ty())),
            "global {} undocumented",
            global.name()
        );
    }
    for keyword in [
        "texture", "fn", "import", "let", "mut", "if", "else", "for", "in", "return", "true",
        "false",
    ] {
        assert!(spec.contains(keyword), "keyword {keyword} undocumented");
    }
}

#[test]
fn the_editor_grammar_knows_every_keyword_type_and_global() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("lang/texl.tmLanguage.json");
    let grammar = std::fs::read_to_string(&path).expect("lang/texl.tmLanguage.json");
    for word in [
        "texture", "fn", "import", "let", "mut", "if", "else", "for", "in", "return", "true",
        "false", "float", "int", "bool", "vec2", "vec3", "color",
    ] {
        assert!(grammar.contains(word), "{word} missing from the grammar");
    }
    for global in texl::check::typed::Global::ALL {
        assert!(grammar.contains(global.name()), "{} missing", global.name());
    }
    assert!(
        grammar.contains("keyword.other.range.parameter.texl"),
        "the parameter range `in low..high` has no scope"
    );
    assert!(
        grammar.contains("storage.type.mode.texl"),
        "a mode parameter's `mode(...)` has no scope"
    );
    assert!(
        grammar.contains("meta.binding.record.texl"),
        "`let {{ a, b }} = f(...)` has no scope"
    );
}
