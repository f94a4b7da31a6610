//! The data constructs of the language (SPEC §3 "Arrays", §4 records and
//! mode parameters) at the compiler's level: what each costs after
//! optimisation, and how a mode is bound by name.

use texl::check::MemoryLoader;
use texl::ir::Constant;
use texl::ir::specialise::Specialisation;
use texl::render::ParameterValue;
use texl::render::texturing::texl::bind_parameters;
use texl::vm::compile_source;

/// The last texture of `source`, specialised (on `bindings`) and optimised:
/// its disassembly and instruction count.
fn compiled(source: &str, bindings: Vec<(String, Vec<Constant>)>) -> (String, usize) {
    let compiled = compile_source("data.texl", source, &MemoryLoader::default(), None)
        .unwrap_or_else(|e| panic!("{source}: {e}"));
    let program = compiled
        .texture
        .specialise(&Specialisation {
            bindings,
            used_outputs: None,
        })
        .unwrap();
    (program.disassemble(), program.counts().instructions)
}

/// A helper's record, taken apart, compiles to exactly the code of the same
/// arithmetic written inline: inlining leaves no copies behind.
#[test]
fn a_record_from_a_helper_costs_nothing() {
    let with_record = "
        fn polar(p: vec2) -> { radius: float, angle: float } {
            { angle: atan2(p.y, p.x), radius: length(p) }
        }
        texture t() -> float {
            let { radius, angle } = polar(P.xy);
            radius * sin(angle)
        }";
    let inline = "
        texture t() -> float {
            let p = P.xy;
            length(p) * sin(atan2(p.y, p.x))
        }";
    let (record_code, record_count) = compiled(with_record, Vec::new());
    let (inline_code, inline_count) = compiled(inline, Vec::new());
    assert_eq!(
        record_count, inline_count,
        "{record_code}\n---\n{inline_code}"
    );
    // The same instructions on the same registers; only the source spans
    // after `;` differ.
    let without_spans = |code: &str| -> Vec<String> {
        code.lines()
            .map(|line| {
                line.split(" ; ")
                    .next()
                    .unwrap_or(line)
                    .trim_end()
                    .to_string()
            })
            .collect()
    };
    assert_eq!(without_spans(&record_code), without_spans(&inline_code));
}

/// A computed index is one table read per lane of the element (three for a
/// colour); a constant index folds to the element, leaving no read.
#[test]
fn a_computed_index_gathers_and_a_constant_one_folds() {
    let source = "
        const PALETTE: [color; 3] = [rgb(1.0, 0.5, 0.0), rgb(0.0, 1.0, 0.0), #0000ff];
        const PERM: [int; 4] = [3, 0, 2, 1];
        texture t() -> color {
            let i = PERM[int(floor(P.x * 4.0))];
            PALETTE[i] + PALETTE[2] * (PERM[1] + 1)
        }";
    let (code, _) = compiled(source, Vec::new());
    assert_eq!(code.matches("gatherf").count(), 3, "{code}");
    assert_eq!(code.matches("gatheri").count(), 1, "{code}");
    let folded = "
        const RAMP: [float; 3] = [0.25, 0.5, 0.75];
        texture t() -> float { RAMP[1] + RAMP[2] }";
    let (code, count) = compiled(folded, Vec::new());
    assert!(!code.contains("gather"), "{code}");
    let (constant, constant_count) = compiled("texture t() -> float { 1.25 }", Vec::new());
    assert_eq!(count, constant_count, "{code}\n---\n{constant}");
}

const WAVES: &str = "
    texture t(profile: mode(sine, saw, tri) = sine) -> float {
        if profile == sine {
            sin(P.x)
        } else if profile == saw {
            fract(P.x)
        } else {
            abs(2.0 * fract(P.x) - 1.0)
        }
    }";

/// A mode bound by name is the index of its choice, and specialisation
/// deletes the branches not taken: each choice compiles to its own branch
/// alone.
#[test]
fn a_mode_is_bound_by_name_and_folded() {
    let compiled_texture = compile_source("waves.texl", WAVES, &MemoryLoader::default(), None)
        .unwrap()
        .texture;
    let params = compiled_texture.params();
    assert_eq!(
        params[0].choices.as_deref(),
        Some(&["sine".to_string(), "saw".to_string(), "tri".to_string()][..])
    );
    let saw = ParameterValue::Text("saw".to_string());
    let bindings = bind_parameters("t", params, [("profile", &saw)]).unwrap();
    assert_eq!(
        bindings,
        vec![("profile".to_string(), vec![Constant::Int(1)])]
    );
    let (code, _) = compiled(WAVES, bindings);
    assert!(code.contains("fract") && !code.contains("sin"), "{code}");
    let (unbound, _) = compiled(WAVES, Vec::new());
    assert!(unbound.contains("sin"), "{unbound}");
    for wrong in [
        ParameterValue::Text("square".to_string()),
        ParameterValue::Int(1),
    ] {
        let error = bind_parameters("t", params, [("profile", &wrong)]).unwrap_err();
        assert!(
            error.contains("not one of its choices: sine, saw, tri"),
            "{error}"
        );
    }
}

/// A table is stored once however many reads it has: neither the typed
/// program, the IR nor the VM code copies it per use (a long table read
/// in a loop of many sites must not multiply its length by its uses).
#[test]
fn a_table_is_stored_once_for_all_its_reads() {
    let elements: Vec<String> = (0..4096).map(|k| format!("{k}.5")).collect();
    let reads: Vec<String> = (0..200).map(|k| format!("BIG[int(P.x * {k}.0)]")).collect();
    let source = format!(
        "const BIG: [float; 4096] = [{}];\ntexture t() -> float {{ {} }}",
        elements.join(", "),
        reads.join(" + ")
    );
    let compiled = compile_source("big.texl", &source, &MemoryLoader::default(), None).unwrap();
    let program = compiled
        .texture
        .specialise(&Specialisation::default())
        .unwrap();
    assert_eq!(program.code().float_table.len(), 4096);
    let text = program.disassemble();
    assert!(
        text.matches("gatherf").count() >= 199,
        "the reads were merged"
    );
}
