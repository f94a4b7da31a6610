//! The typed AST the checker produces: names resolved, overloads picked,
//! conversions explicit, records in declaration order.

use texl::builtins::BuiltinId;
use texl::check::typed::*;
use texl::check::{MemoryLoader, check_source};
use texl::types::{ConstValue, Type};

fn check(source: &str) -> Program {
    match check_source("test.texl", source, &MemoryLoader::new()) {
        Ok(program) => program,
        Err(diagnostics) => panic!("{}", diagnostics.render(false)),
    }
}

fn texture<'p>(program: &'p Program, name: &str) -> &'p Function {
    program.texture(name).expect("texture exists")
}

fn tail(function: &Function) -> &Expr {
    function.body.tail.as_deref().expect("body has a tail")
}

#[test]
fn int_to_float_and_broadcast_are_explicit_nodes() {
    let program = check("texture t() -> vec3 { P * 2 }");
    let body = tail(texture(&program, "t"));
    assert_eq!(body.ty, Type::Vec3);
    let ExprKind::Binary(BinaryOp::Mul, left, right) = &body.kind else {
        panic!("expected a multiplication, got {body:?}");
    };
    assert_eq!(left.kind, ExprKind::Global(Global::P));
    // 2 → 2.0 → (2.0, 2.0, 2.0)
    let ExprKind::Convert(Conversion::Broadcast, inner) = &right.kind else {
        panic!("expected a broadcast, got {right:?}");
    };
    assert_eq!(right.ty, Type::Vec3);
    let ExprKind::Convert(Conversion::IntToFloat, literal) = &inner.kind else {
        panic!("expected int→float, got {inner:?}");
    };
    assert_eq!(inner.ty, Type::Float);
    assert_eq!(literal.kind, ExprKind::Const(ConstValue::Int(2)));
}

#[test]
fn overloads_resolve_to_one_builtin_id_each() {
    let cases = [
        ("noise(P)", BuiltinId::Noise3),
        ("noise(P, time)", BuiltinId::Noise4),
        ("noise(uv)", BuiltinId::Noise2),
        ("turbulence(P)", BuiltinId::Turbulence3),
        ("turbulence(P, 3)", BuiltinId::Turbulence3Octaves),
        ("turbulence(P, 3.0)", BuiltinId::Turbulence4),
        ("turbulence(P, time, 3)", BuiltinId::Turbulence4Octaves),
        ("fbm(P, 8)", BuiltinId::Fbm3Octaves),
        ("abs(-1.5)", BuiltinId::AbsF),
        ("spline(0.5, [0.0, 0.2, 0.8, 1.0])", BuiltinId::SplineFloat),
        (
            "linear_spline(0.5, [0.0, 1.0])",
            BuiltinId::LinearSplineFloat,
        ),
    ];
    for (call, expected) in cases {
        let program = check(&format!("texture t() -> float {{ {call} }}"));
        let body = tail(texture(&program, "t"));
        let ExprKind::Builtin { builtin, .. } = &body.kind else {
            panic!("{call}: expected a builtin call, got {body:?}");
        };
        assert_eq!(*builtin, expected, "{call}");
    }
    let program = check("texture t() -> int { abs(-3) }");
    let ExprKind::Builtin { builtin, .. } = &tail(texture(&program, "t")).kind else {
        panic!("expected a builtin");
    };
    assert_eq!(*builtin, BuiltinId::AbsI);
}

#[test]
fn componentwise_builtins_broadcast_scalar_arguments() {
    let program = check("texture t() -> vec3 { clamp(P, 0.0, 1) }");
    let ExprKind::Builtin { builtin, args } = &tail(texture(&program, "t")).kind else {
        panic!("expected a builtin");
    };
    assert_eq!(*builtin, BuiltinId::ClampV3);
    assert!(args.iter().all(|a| a.ty == Type::Vec3));
    assert!(matches!(
        args[1].kind,
        ExprKind::Convert(Conversion::Broadcast, _)
    ));
}

#[test]
fn locals_get_fresh_ids_and_parameters_come_first() {
    let program =
        check("texture t(a: float = 1.0, b: float = 2.0) -> float { let x = a; let x = x + b; x }");
    let function = texture(&program, "t");
    let names: Vec<&str> = function.locals.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names, ["a", "b", "x", "x"]);
    assert_eq!(function.params[1].local, LocalId(1));
    // The tail refers to the second `x`, the shadowing one.
    assert_eq!(tail(function).kind, ExprKind::Local(LocalId(3)));
    assert_eq!(function.params[0].default, Some(ConstValue::Float(1.0)));
}

#[test]
fn record_fields_are_in_declaration_order() {
    let program = check(
        "texture t() -> { color: color, height: float } { { height: 1, color: rgb(0.1, 0.2, 0.3) } }",
    );
    let function = texture(&program, "t");
    let Output::Record(fields) = &function.output else {
        panic!("expected a record output");
    };
    let names: Vec<&str> = fields.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["color", "height"]);
    let ExprKind::Record(values) = &tail(function).kind else {
        panic!("expected a record literal");
    };
    assert_eq!(values[0].ty, Type::Color);
    // `height: 1` is converted to the field's float type.
    assert_eq!(values[1].ty, Type::Float);
    assert!(matches!(
        values[1].kind,
        ExprKind::Convert(Conversion::IntToFloat, _)
    ));
}

#[test]
fn swizzles_are_component_index_lists() {
    let program = check("texture t() -> color { rgb(0.1, 0.2, 0.3).bgr * P.zx.y }");
    let ExprKind::Binary(_, left, right) = &tail(texture(&program, "t")).kind else {
        panic!("expected a product");
    };
    let ExprKind::Swizzle { components, .. } = &left.kind else {
        panic!("expected a swizzle");
    };
    assert_eq!(components, &[2, 1, 0]);
    assert_eq!(left.ty, Type::Color);
    let ExprKind::Convert(Conversion::Broadcast, swizzle) = &right.kind else {
        panic!("expected the float to broadcast over the colour");
    };
    let ExprKind::Swizzle { base, components } = &swizzle.kind else {
        panic!("expected a swizzle");
    };
    assert_eq!(components, &[1]);
    let ExprKind::Swizzle { components, .. } = &base.kind else {
        panic!("expected the inner swizzle");
    };
    assert_eq!(components, &[2, 0]);
}

#[test]
fn calls_to_user_and_prelude_functions_resolve_to_function_ids() {
    let program = check(
        "fn half(x: float) -> float { x * 0.5 }\ntexture t() -> color { marble_colour(half(P.x)) }",
    );
    let function = texture(&program, "t");
    let ExprKind::Call {
        function: callee,
        args,
    } = &tail(function).kind
    else {
        panic!("expected a call");
    };
    assert_eq!(program.function(*callee).name, "marble_colour");
    assert_eq!(program.function(*callee).file, FileId(0));
    let ExprKind::Call {
        function: inner, ..
    } = &args[0].kind
    else {
        panic!("expected a call");
    };
    assert_eq!(program.function(*inner).name, "half");
    assert_eq!(
        program.textures.len(),
        1,
        "prelude functions are not textures"
    );
    // Every function id indexes its own function.
    for (index, f) in program.functions.iter().enumerate() {
        assert_eq!(f.id, FunctionId(index as u32));
    }
}

#[test]
fn for_loops_and_compound_assignment() {
    let program = check("texture t() -> float { let mut s = 0.0; for i in 0..4 { s += i; } s }");
    let function = texture(&program, "t");
    let StmtKind::For {
        var,
        start,
        end,
        body,
    } = &function.body.stmts[1].kind
    else {
        panic!("expected a loop");
    };
    assert_eq!(function.local(*var).ty, Type::Int);
    assert_eq!((start.ty, end.ty), (Type::Int, Type::Int));
    let StmtKind::Assign { local, value } = &body.stmts[0].kind else {
        panic!("expected an assignment");
    };
    assert_eq!(*local, LocalId(0));
    // s += i  ⇒  s = s + float(i)
    let ExprKind::Binary(BinaryOp::Add, a, b) = &value.kind else {
        panic!("expected s + i");
    };
    assert_eq!(a.kind, ExprKind::Local(LocalId(0)));
    assert!(matches!(
        b.kind,
        ExprKind::Convert(Conversion::IntToFloat, _)
    ));
}

#[test]
fn imports_resolve_through_the_loader_relative_to_the_importer() {
    let loader = MemoryLoader::new()
        .with(
            "scripts/lib/util.texl",
            "import \"more.texl\";\nfn twice(x: float) -> float { more(x) * 2.0 }",
        )
        .with(
            "scripts/lib/more.texl",
            "fn more(x: float) -> float { x + 1.0 }",
        );
    let program = check_source(
        "scripts/main.texl",
        "import \"lib/util.texl\";\ntexture t() -> float { twice(P.x) }",
        &loader,
    )
    .unwrap_or_else(|d| panic!("{}", d.render(false)));
    let names: Vec<&str> = program.files.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "<prelude>",
            "scripts/main.texl",
            "scripts/lib/util.texl",
            "scripts/lib/more.texl"
        ]
    );
}

#[test]
fn every_example_checks() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).expect("examples/") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|e| e == "texl") {
            let source = std::fs::read_to_string(&path).expect("UTF-8");
            let name = path.to_string_lossy();
            if let Err(d) = check_source(&name, &source, &texl::check::FileSystemLoader) {
                panic!("{}", d.render(false));
            }
            count += 1;
        }
    }
    assert!(count >= 2);
}
