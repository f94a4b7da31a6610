//! The `Checker`: resolves names, types every expression, picks builtin
//! overloads and turns the AST of every loaded file into one typed
//! [`Program`]. Errors are collected (many per run) as [`Diagnostic`]s.

use crate::builtins::{self, BuiltinId, BuiltinInfo, ParamType};
use crate::check::typed::{self, *};
use crate::syntax::ast;
use crate::syntax::diagnostic::Diagnostic;
use crate::types::{ArrayElement, ConstValue, Type};
use std::collections::HashMap;

/// A user function's signature, known before any body is checked.
struct Signature {
    name: String,
    kind: FunctionKind,
    file: FileId,
    name_span: Span,
    params: Vec<Param>,
    output: Output,
    /// The signature itself had errors: its body is not checked, so a
    /// wrong parameter type gives one diagnostic, not one per use.
    poisoned: bool,
}

/// One loaded, parsed file.
pub(crate) struct ParsedFile<'a> {
    pub id: FileId,
    pub module: &'a ast::Module,
}

pub(crate) struct Checker<'a> {
    files: Vec<ParsedFile<'a>>,
    /// The file whose textures become [`Program::textures`].
    main_file: FileId,
    pub diagnostics: Vec<Diagnostic>,
    signatures: Vec<Signature>,
    declarations: Vec<&'a ast::FunctionDecl>,
    function_names: HashMap<String, FunctionId>,
    /// Call sites per function (caller → [(callee, span)]), for the recursion check.
    calls: Vec<Vec<(FunctionId, Span)>>,
}

/// The state of checking one function body.
struct BodyContext {
    file: FileId,
    function: FunctionId,
    output: Output,
    locals: Vec<Local>,
    scopes: Vec<HashMap<String, LocalId>>,
    /// Params are read-only: remembered to give a precise error.
    n_params: usize,
    /// Locals whose `let` failed to check: uses of them are not reported
    /// again (the first error explains them).
    poisoned: std::collections::HashSet<LocalId>,
}

impl BodyContext {
    fn lookup(&self, name: &str) -> Option<LocalId> {
        self.scopes
            .iter()
            .rev()
            .find_map(|scope| scope.get(name).copied())
    }

    fn declare(&mut self, name: &str, ty: Type, mutable: bool, span: Span) -> LocalId {
        let id = LocalId(self.locals.len() as u32);
        self.locals.push(Local {
            name: name.to_string(),
            ty,
            mutable,
            span,
        });
        if let Some(scope) = self.scopes.last_mut() {
            scope.insert(name.to_string(), id);
        }
        id
    }

    fn visible_names(&self) -> Vec<String> {
        self.scopes
            .iter()
            .flat_map(|scope| scope.keys().cloned())
            .collect()
    }
}

/// The cost of converting an argument to a parameter type in overload
/// resolution: exact matches win over int→float, which wins over broadcast.
fn conversion_cost(from: Type, to: Type, allow_broadcast: bool) -> Option<u32> {
    if from == to {
        return Some(0);
    }
    match (from, to) {
        (Type::Int, Type::Float) => Some(1),
        (Type::Float, t) if allow_broadcast && t.is_vector_like() => Some(2),
        (Type::Int, t) if allow_broadcast && t.is_vector_like() => Some(3),
        _ => None,
    }
}

/// Optimal-string-alignment edit distance (insertions, deletions,
/// substitutions and adjacent transpositions each cost 1), for "did you
/// mean" hints: `flaot` is one step from `float`.
fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let width = b.len() + 1;
    let mut d = vec![0usize; (a.len() + 1) * width];
    for i in 0..=a.len() {
        d[i * width] = i;
    }
    for (j, cell) in d.iter_mut().enumerate().take(width) {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut best = (d[(i - 1) * width + j] + 1)
                .min(d[i * width + j - 1] + 1)
                .min(d[(i - 1) * width + j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                best = best.min(d[(i - 2) * width + j - 2] + 1);
            }
            d[i * width + j] = best;
        }
    }
    d[a.len() * width + b.len()]
}

/// The closest candidate within a distance that scales with the name length.
pub(crate) fn closest_name<'n>(
    name: &str,
    candidates: impl IntoIterator<Item = &'n str>,
) -> Option<&'n str> {
    let length = name.chars().count();
    if length < 3 {
        // Any one- or two-letter name is "close" to every other: no hint.
        return None;
    }
    let limit = (length / 3).clamp(1, 3);
    candidates
        .into_iter()
        .filter(|c| *c != name)
        .map(|c| (edit_distance(name, c), c))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, c)| (*d, *c))
        .map(|(_, c)| c)
}

/// A hint for "expected A, found B".
fn conversion_hint(expected: Type, found: Type) -> Option<String> {
    let hint = match (expected, found) {
        (Type::Float, Type::Vec2 | Type::Vec3) => "use a component such as `.x`, or `length(...)`",
        (Type::Float, Type::Color) => "use a channel such as `.r`, or `luminance(...)`",
        (Type::Color, Type::Vec3) => "convert explicitly with `rgb(v)`",
        (Type::Vec3, Type::Color) => "convert explicitly with `vec3(c)`",
        (Type::Color, Type::Float) => "make a grey with `rgb(x, x, x)`",
        (Type::Vec3, Type::Float) => "make a vector with `vec3(x, x, x)`",
        (Type::Vec2, Type::Float) => "make a vector with `vec2(x, x)`",
        (Type::Int, Type::Float) => "truncate with `int(x)`",
        (Type::Vec2, Type::Vec3) => "take two components with `.xy`",
        (Type::Bool, Type::Int | Type::Float) => "compare it, e.g. `x > 0.0`",
        _ => return None,
    };
    Some(hint.to_string())
}

fn type_from_name(name: &str) -> Option<Type> {
    Some(match name {
        "float" => Type::Float,
        "int" => Type::Int,
        "bool" => Type::Bool,
        "vec2" => Type::Vec2,
        "vec3" => Type::Vec3,
        "color" => Type::Color,
        _ => return None,
    })
}

const TYPE_NAMES: [&str; 6] = ["float", "int", "bool", "vec2", "vec3", "color"];

fn convert_binary_op(op: ast::BinaryOp) -> BinaryOp {
    match op {
        ast::BinaryOp::Add => BinaryOp::Add,
        ast::BinaryOp::Sub => BinaryOp::Sub,
        ast::BinaryOp::Mul => BinaryOp::Mul,
        ast::BinaryOp::Div => BinaryOp::Div,
        ast::BinaryOp::Rem => BinaryOp::Rem,
        ast::BinaryOp::Eq => BinaryOp::Eq,
        ast::BinaryOp::Ne => BinaryOp::Ne,
        ast::BinaryOp::Lt => BinaryOp::Lt,
        ast::BinaryOp::Le => BinaryOp::Le,
        ast::BinaryOp::Gt => BinaryOp::Gt,
        ast::BinaryOp::Ge => BinaryOp::Ge,
        ast::BinaryOp::And => BinaryOp::And,
        ast::BinaryOp::Or => BinaryOp::Or,
    }
}

/// Marker for "an error was already reported for this expression": the
/// caller stops checking the enclosing construct, so one mistake gives one
/// diagnostic rather than a cascade.
#[derive(Debug)]
struct Reported;

type Checked<T> = Result<T, Reported>;

/// Does control never reach the end of this block (every path returns)?
fn block_diverges(block: &Block) -> bool {
    block.stmts.iter().any(|stmt| match &stmt.kind {
        StmtKind::Return(_) => true,
        StmtKind::Expr(e) | StmtKind::Let { value: e, .. } | StmtKind::Assign { value: e, .. } => {
            expr_diverges(e)
        }
        StmtKind::For { .. } => false,
    }) || block.tail.as_deref().is_some_and(expr_diverges)
}

fn expr_diverges(expr: &Expr) -> bool {
    match &expr.kind {
        ExprKind::If {
            then_branch,
            else_branch: Some(else_branch),
            ..
        } => block_diverges(then_branch) && block_diverges(else_branch),
        ExprKind::Block(block) => block_diverges(block),
        _ => false,
    }
}

/// Evaluate a typed expression at compile time, if it is constant
/// (literals, conversions, arithmetic and constructors of constants).
pub(crate) fn const_eval(expr: &Expr) -> Option<ConstValue> {
    fn components(value: ConstValue) -> Option<Vec<f64>> {
        match value {
            ConstValue::Float(x) => Some(vec![x]),
            ConstValue::Vec2(v) => Some(v.to_vec()),
            ConstValue::Vec3(v) | ConstValue::Color(v) => Some(v.to_vec()),
            _ => None,
        }
    }
    fn rebuild(ty: Type, c: &[f64]) -> Option<ConstValue> {
        Some(match ty {
            Type::Float => ConstValue::Float(c[0]),
            Type::Vec2 => ConstValue::Vec2([c[0], c[1]]),
            Type::Vec3 => ConstValue::Vec3([c[0], c[1], c[2]]),
            Type::Color => ConstValue::Color([c[0], c[1], c[2]]),
            _ => return None,
        })
    }
    match &expr.kind {
        ExprKind::Const(value) => Some(*value),
        ExprKind::Convert(Conversion::IntToFloat, inner) => match const_eval(inner)? {
            ConstValue::Int(i) => Some(ConstValue::Float(i as f64)),
            _ => None,
        },
        ExprKind::Convert(Conversion::Broadcast, inner) => match const_eval(inner)? {
            ConstValue::Float(x) => rebuild(expr.ty, &[x, x, x]),
            _ => None,
        },
        ExprKind::Unary(UnaryOp::Neg, inner) => match const_eval(inner)? {
            ConstValue::Int(i) => Some(ConstValue::Int(i.wrapping_neg())),
            value => {
                let c: Vec<f64> = components(value)?.iter().map(|x| -x).collect();
                rebuild(expr.ty, &c)
            }
        },
        ExprKind::Unary(UnaryOp::Not, inner) => match const_eval(inner)? {
            ConstValue::Bool(b) => Some(ConstValue::Bool(!b)),
            _ => None,
        },
        ExprKind::Binary(op, a, b) => {
            let (a, b) = (const_eval(a)?, const_eval(b)?);
            if let (ConstValue::Int(x), ConstValue::Int(y)) = (a, b) {
                // Integer semantics as the VM defines them: wrapping, x / 0 = 0.
                return Some(ConstValue::Int(match op {
                    BinaryOp::Add => x.wrapping_add(y),
                    BinaryOp::Sub => x.wrapping_sub(y),
                    BinaryOp::Mul => x.wrapping_mul(y),
                    BinaryOp::Div => x.checked_div(y).unwrap_or(0),
                    BinaryOp::Rem => x.checked_rem(y).unwrap_or(0),
                    _ => return None,
                }));
            }
            let (ca, cb) = (components(a)?, components(b)?);
            let c: Vec<f64> = ca
                .iter()
                .zip(&cb)
                .map(|(x, y)| match op {
                    BinaryOp::Add => Some(x + y),
                    BinaryOp::Sub => Some(x - y),
                    BinaryOp::Mul => Some(x * y),
                    BinaryOp::Div => Some(x / y),
                    _ => None,
                })
                .collect::<Option<Vec<f64>>>()?;
            rebuild(expr.ty, &c)
        }
        ExprKind::Builtin { builtin, args } => {
            let values: Vec<ConstValue> = args.iter().map(const_eval).collect::<Option<_>>()?;
            let floats: Vec<f64> = values
                .iter()
                .map(|v| components(*v))
                .collect::<Option<Vec<Vec<f64>>>>()?
                .concat();
            match builtin {
                BuiltinId::Vec2 => Some(ConstValue::Vec2([floats[0], floats[1]])),
                BuiltinId::Vec3 | BuiltinId::Vec3FromColor => {
                    Some(ConstValue::Vec3([floats[0], floats[1], floats[2]]))
                }
                BuiltinId::Rgb | BuiltinId::ColorFromVec3 => {
                    Some(ConstValue::Color([floats[0], floats[1], floats[2]]))
                }
                _ => None,
            }
        }
        _ => None,
    }
}

impl<'a> Checker<'a> {
    pub(crate) fn new(files: Vec<ParsedFile<'a>>, main_file: FileId) -> Checker<'a> {
        Checker {
            files,
            main_file,
            diagnostics: Vec::new(),
            signatures: Vec::new(),
            declarations: Vec::new(),
            function_names: HashMap::new(),
            calls: Vec::new(),
        }
    }

    fn error(&mut self, file: FileId, span: Span, message: impl Into<String>) -> &mut Diagnostic {
        self.diagnostics
            .push(Diagnostic::error(file, span, message));
        self.diagnostics.last_mut().expect("just pushed")
    }

    /// Check everything; `None` when any diagnostic was reported.
    pub(crate) fn check(mut self, sources: Vec<SourceFile>) -> (Option<Program>, Vec<Diagnostic>) {
        self.collect_signatures();
        let mut functions = Vec::with_capacity(self.declarations.len());
        for index in 0..self.declarations.len() {
            if let Some(function) = self.check_function(FunctionId(index as u32)) {
                functions.push(function);
            }
        }
        self.check_recursion();
        if !self.diagnostics.is_empty() {
            return (None, self.diagnostics);
        }
        let textures = self
            .signatures
            .iter()
            .enumerate()
            .filter(|(_, s)| s.kind == FunctionKind::Texture && s.file == self.main_file)
            .map(|(i, _)| FunctionId(i as u32))
            .collect();
        (
            Some(Program {
                files: sources,
                functions,
                textures,
            }),
            self.diagnostics,
        )
    }

    fn resolve_type(&mut self, file: FileId, ty: &ast::TypeExpr) -> Option<Type> {
        if let Some(t) = type_from_name(&ty.name) {
            return Some(t);
        }
        let suggestion = closest_name(&ty.name, TYPE_NAMES);
        let diagnostic = self.error(file, ty.span, format!("unknown type `{}`", ty.name));
        diagnostic.label = Some("not a type".to_string());
        diagnostic.hint = Some(match suggestion {
            Some(s) => {
                format!("did you mean `{s}`? The types are float, int, bool, vec2, vec3 and color")
            }
            None => "the types are float, int, bool, vec2, vec3 and color".to_string(),
        });
        None
    }

    /// Pass 1: every function's name, parameters and output, so bodies can
    /// call functions declared later or in other files.
    fn collect_signatures(&mut self) {
        let files: Vec<(FileId, &'a ast::Module)> =
            self.files.iter().map(|f| (f.id, f.module)).collect();
        // The prelude (file 0) is collected last so user functions of the
        // same name take precedence over it.
        let order = files
            .iter()
            .filter(|(id, _)| id.0 != 0)
            .chain(files.iter().filter(|(id, _)| id.0 == 0));
        let mut pending: Vec<(FileId, &'a ast::FunctionDecl)> = Vec::new();
        for (file, module) in order {
            for item in &module.items {
                if let ast::ItemKind::Function(decl) = &item.kind {
                    pending.push((*file, decl));
                }
            }
        }
        for (file, decl) in pending {
            let name = decl.name.name.clone();
            if builtins::overloads(&name).next().is_some() {
                self.error(
                    file,
                    decl.name.span,
                    format!("`{name}` is a builtin function and cannot be redefined"),
                )
                .hint = Some("choose another name".to_string());
                continue;
            }
            if let Some(&existing) = self.function_names.get(&name) {
                let previous = &self.signatures[existing.0 as usize];
                if file.0 == 0 && previous.file.0 != 0 {
                    // A user function hides the prelude function of that name.
                    continue;
                }
                let (previous_file, previous_span) = (previous.file, previous.name_span);
                self.error(
                    file,
                    decl.name.span,
                    format!("the function `{name}` is defined twice"),
                )
                .notes
                .push((
                    previous_file,
                    previous_span,
                    "first defined here".to_string(),
                ));
                continue;
            }
            let errors_before = self.diagnostics.len();
            let mut signature = self.check_signature(file, decl);
            signature.poisoned = self.diagnostics.len() > errors_before;
            let id = FunctionId(self.signatures.len() as u32);
            self.function_names.insert(name, id);
            self.signatures.push(signature);
            self.declarations.push(decl);
            self.calls.push(Vec::new());
        }
    }

    fn check_signature(&mut self, file: FileId, decl: &ast::FunctionDecl) -> Signature {
        let mut params = Vec::new();
        let mut seen: HashMap<&str, Span> = HashMap::new();
        for (index, param) in decl.params.iter().enumerate() {
            if let Some(&first) = seen.get(param.name.name.as_str()) {
                self.error(
                    file,
                    param.name.span,
                    format!("duplicate parameter `{}`", param.name.name),
                )
                .notes
                .push((file, first, "first declared here".to_string()));
            }
            seen.insert(&param.name.name, param.name.span);
            let ty = self.resolve_type(file, &param.ty).unwrap_or(Type::Float);
            let default = match (&param.default, decl.kind) {
                (Some(default), _) => self.check_default(file, default, ty),
                (None, FunctionKind::Texture) => {
                    self.error(
                        file,
                        param.span,
                        format!(
                            "texture parameter `{}` needs a default value",
                            param.name.name
                        ),
                    )
                    .hint = Some(format!(
                        "write `{}: {} = ...`; a renderer calls a texture without arguments unless a scene sets them",
                        param.name.name, ty
                    ));
                    None
                }
                (None, FunctionKind::Helper) => None,
            };
            params.push(Param {
                local: LocalId(index as u32),
                name: param.name.name.clone(),
                ty,
                default,
                span: param.span,
            });
        }
        let output = match &decl.result {
            ast::ResultType::Single(ty) => {
                Output::Single(self.resolve_type(file, ty).unwrap_or(Type::Float))
            }
            ast::ResultType::Record(fields, span) => {
                if decl.kind == FunctionKind::Helper {
                    self.error(
                        file,
                        *span,
                        "only a `texture` can return a record of outputs",
                    )
                    .hint = Some("return one value from a helper `fn`".to_string());
                }
                if fields.is_empty() {
                    self.error(file, *span, "a record of outputs needs at least one field");
                }
                let mut out = Vec::new();
                let mut seen: HashMap<&str, Span> = HashMap::new();
                for (name, ty) in fields {
                    if let Some(&first) = seen.get(name.name.as_str()) {
                        self.error(file, name.span, format!("duplicate output `{}`", name.name))
                            .notes
                            .push((file, first, "first declared here".to_string()));
                    }
                    seen.insert(&name.name, name.span);
                    out.push(OutputField {
                        name: name.name.clone(),
                        ty: self.resolve_type(file, ty).unwrap_or(Type::Float),
                        span: name.span,
                    });
                }
                Output::Record(out)
            }
        };
        Signature {
            name: decl.name.name.clone(),
            kind: decl.kind,
            file,
            name_span: decl.name.span,
            params,
            output,
            poisoned: false,
        }
    }

    /// A parameter default: a constant expression of the parameter's type.
    fn check_default(&mut self, file: FileId, default: &ast::Expr, ty: Type) -> Option<ConstValue> {
        let mut context = BodyContext {
            file,
            function: FunctionId(u32::MAX),
            output: Output::Single(ty),
            locals: Vec::new(),
            scopes: vec![HashMap::new()],
            n_params: 0,
            poisoned: Default::default(),
        };
        let typed = self.check_expr(&mut context, default, Some(ty)).ok()?;
        let typed = self.coerce(file, typed, ty, false).ok()?;
        match const_eval(&typed) {
            Some(value) => Some(value),
            None => {
                self.error(file, default.span, "a parameter default must be a constant")
                    .hint = Some(
                    "use literals, arithmetic on literals, or vec2/vec3/rgb of literals"
                        .to_string(),
                );
                None
            }
        }
    }

    fn check_function(&mut self, id: FunctionId) -> Option<Function> {
        let decl = self.declarations[id.0 as usize];
        let signature = &self.signatures[id.0 as usize];
        if signature.poisoned {
            return None;
        }
        let file = signature.file;
        let output = signature.output.clone();
        let params = signature.params.clone();
        let name = signature.name.clone();
        let kind = signature.kind;
        let mut context = BodyContext {
            file,
            function: id,
            output: output.clone(),
            locals: Vec::new(),
            scopes: vec![HashMap::new()],
            n_params: params.len(),
            poisoned: Default::default(),
        };
        for param in &params {
            context.declare(&param.name, param.ty, false, param.span);
        }
        let expected = output.value_type();
        let body = self
            .check_block(&mut context, &decl.body, Some(expected))
            .ok()?;
        let body = self.finish_body(&context, body, expected, &name)?;
        Some(Function {
            id,
            name,
            kind,
            file,
            span: decl.body.span.to(decl.name.span),
            params,
            output,
            locals: context.locals,
            body,
        })
    }

    /// The body's value must have the declared type unless every path returns.
    fn finish_body(
        &mut self,
        context: &BodyContext,
        mut body: Block,
        expected: Type,
        name: &str,
    ) -> Option<Block> {
        if block_diverges(&body) {
            return Some(body);
        }
        match body.tail.take() {
            Some(tail) => {
                let tail = self.coerce(context.file, *tail, expected, false).ok()?;
                body.ty = tail.ty;
                body.tail = Some(Box::new(tail));
                Some(body)
            }
            None => {
                let end = Span::new(body.span.end.saturating_sub(1), body.span.end);
                let diagnostic = self.error(
                    context.file,
                    end,
                    format!("`{name}` must return a value of type `{expected}`, but its body ends without one"),
                );
                diagnostic.label = Some("the body ends here without a value".to_string());
                diagnostic.hint = Some(
                    "end the body with an expression (no `;` after it), or `return` a value"
                        .to_string(),
                );
                None
            }
        }
    }

    /// Convert `expr` to `target` if allowed (int→float; broadcast when
    /// `allow_broadcast`), else report "expected X, found Y".
    fn coerce(
        &mut self,
        file: FileId,
        expr: Expr,
        target: Type,
        allow_broadcast: bool,
    ) -> Checked<Expr> {
        if expr.ty == target {
            return Ok(expr);
        }
        let span = expr.span;
        match (expr.ty, target) {
            (Type::Int, Type::Float) => Ok(Expr {
                kind: ExprKind::Convert(Conversion::IntToFloat, Box::new(expr)),
                ty: Type::Float,
                span,
            }),
            (Type::Float, t) if allow_broadcast && t.is_vector_like() => Ok(Expr {
                kind: ExprKind::Convert(Conversion::Broadcast, Box::new(expr)),
                ty: t,
                span,
            }),
            (Type::Int, t) if allow_broadcast && t.is_vector_like() => {
                let float = self.coerce(file, expr, Type::Float, false)?;
                self.coerce(file, float, t, true)
            }
            (found, expected) => {
                let message = format!("expected `{expected}`, found `{found}`");
                let diagnostic = self.error(file, span, message);
                diagnostic.label = Some(format!("this is `{found}`"));
                diagnostic.hint = conversion_hint(expected, found);
                Err(Reported)
            }
        }
    }

    fn check_block(
        &mut self,
        context: &mut BodyContext,
        block: &ast::Block,
        expected: Option<Type>,
    ) -> Checked<Block> {
        context.scopes.push(HashMap::new());
        let result = self.check_block_inner(context, block, expected);
        context.scopes.pop();
        result
    }

    fn check_block_inner(
        &mut self,
        context: &mut BodyContext,
        block: &ast::Block,
        expected: Option<Type>,
    ) -> Checked<Block> {
        let mut stmts = Vec::with_capacity(block.stmts.len());
        let mut failed = false;
        for stmt in &block.stmts {
            match self.check_stmt(context, stmt) {
                Ok(Some(stmt)) => stmts.push(stmt),
                Ok(None) => {}
                Err(Reported) => failed = true,
            }
        }
        let tail = match &block.tail {
            Some(tail) => match self.check_expr(context, tail, expected) {
                Ok(tail) => Some(Box::new(tail)),
                Err(Reported) => return Err(Reported),
            },
            None => None,
        };
        if failed {
            return Err(Reported);
        }
        let ty = tail.as_ref().map_or(Type::Unit, |t| t.ty);
        Ok(Block {
            stmts,
            tail,
            ty,
            span: block.span,
        })
    }

    fn check_stmt(&mut self, context: &mut BodyContext, stmt: &ast::Stmt) -> Checked<Option<Stmt>> {
        let file = context.file;
        let kind = match &stmt.kind {
            ast::StmtKind::Let {
                mutable,
                name,
                ty,
                value,
            } => {
                let annotated = match ty {
                    Some(ty) => match self.resolve_type(file, ty) {
                        Some(t) => Some(t),
                        None => {
                            let id = context.declare(&name.name, Type::Unit, *mutable, name.span);
                            context.poisoned.insert(id);
                            return Err(Reported);
                        }
                    },
                    None => None,
                };
                let checked = self
                    .check_expr(context, value, annotated)
                    .and_then(|value| match annotated {
                        Some(target) => self.coerce(file, value, target, false),
                        None => Ok(value),
                    });
                let value = match checked {
                    Ok(value) => value,
                    Err(Reported) => {
                        let id = context.declare(
                            &name.name,
                            annotated.unwrap_or(Type::Unit),
                            *mutable,
                            name.span,
                        );
                        context.poisoned.insert(id);
                        return Err(Reported);
                    }
                };
                if matches!(value.ty, Type::Unit | Type::Record | Type::Array(..)) {
                    let message = match value.ty {
                        Type::Unit => "this expression has no value to bind".to_string(),
                        Type::Record => {
                            "a record of outputs cannot be bound to a variable".to_string()
                        }
                        _ => "an array can only be passed straight to `spline`".to_string(),
                    };
                    self.error(file, value.span, message);
                    return Err(Reported);
                }
                let local = context.declare(&name.name, value.ty, *mutable, name.span);
                StmtKind::Let { local, value }
            }
            ast::StmtKind::Assign { target, op, value } => {
                let Some(local) = context.lookup(&target.name) else {
                    if Global::from_name(&target.name).is_some() {
                        self.error(
                            file,
                            target.span,
                            format!("cannot assign to the global `{}`", target.name),
                        )
                        .hint = Some(format!("copy it first: `let mut p = {};`", target.name));
                    } else {
                        self.unknown_name(context, &target.name, target.span);
                    }
                    return Err(Reported);
                };
                if context.poisoned.contains(&local) {
                    return Err(Reported);
                }
                let info = context.locals[local.0 as usize].clone();
                if !info.mutable {
                    let is_param = (local.0 as usize) < context.n_params;
                    let diagnostic = self.error(
                        file,
                        target.span,
                        format!(
                            "cannot assign to `{}`: it is {}",
                            target.name,
                            if is_param {
                                "a parameter"
                            } else {
                                "not mutable"
                            }
                        ),
                    );
                    diagnostic.hint = Some(if is_param {
                        format!("copy it into a variable: `let mut {0} = {0};`", target.name)
                    } else {
                        format!("declare it with `let mut {}`", target.name)
                    });
                    diagnostic
                        .notes
                        .push((file, info.span, "declared here".to_string()));
                    return Err(Reported);
                }
                let value = match op {
                    ast::AssignOp::Set => self.check_expr(context, value, Some(info.ty))?,
                    compound => {
                        let binary_op = match compound {
                            ast::AssignOp::Add => ast::BinaryOp::Add,
                            ast::AssignOp::Sub => ast::BinaryOp::Sub,
                            ast::AssignOp::Mul => ast::BinaryOp::Mul,
                            _ => ast::BinaryOp::Div,
                        };
                        let current = Expr {
                            kind: ExprKind::Local(local),
                            ty: info.ty,
                            span: target.span,
                        };
                        let rhs = self.check_expr(context, value, None)?;
                        self.binary(file, binary_op, current, rhs, stmt.span)?
                    }
                };
                let value = self.coerce(file, value, info.ty, false)?;
                StmtKind::Assign { local, value }
            }
            ast::StmtKind::For {
                var,
                start,
                end,
                body,
            } => {
                let start = self.check_loop_bound(context, start)?;
                let end = self.check_loop_bound(context, end)?;
                context.scopes.push(HashMap::new());
                let var_id = context.declare(&var.name, Type::Int, false, var.span);
                let body = self.check_block(context, body, None);
                context.scopes.pop();
                StmtKind::For {
                    var: var_id,
                    start,
                    end,
                    body: body?,
                }
            }
            ast::StmtKind::Return(value) => {
                let expected = context.output.value_type();
                let Some(value) = value else {
                    self.error(
                        file,
                        stmt.span,
                        format!("`return` needs a value of type `{expected}`"),
                    );
                    return Err(Reported);
                };
                let value = self.check_expr(context, value, Some(expected))?;
                StmtKind::Return(self.coerce(file, value, expected, false)?)
            }
            ast::StmtKind::Expr(expr) => StmtKind::Expr(self.check_expr(context, expr, None)?),
            ast::StmtKind::Error => return Ok(None),
        };
        Ok(Some(Stmt {
            kind,
            span: stmt.span,
        }))
    }

    fn check_loop_bound(&mut self, context: &mut BodyContext, bound: &ast::Expr) -> Checked<Expr> {
        let typed = self.check_expr(context, bound, Some(Type::Int))?;
        if typed.ty != Type::Int {
            let diagnostic = self.error(
                context.file,
                typed.span,
                format!("loop bounds must be `int`, found `{}`", typed.ty),
            );
            diagnostic.hint =
                Some("truncate with `int(x)`, or write an integer literal such as `8`".to_string());
            return Err(Reported);
        }
        Ok(typed)
    }

    fn unknown_name(&mut self, context: &BodyContext, name: &str, span: Span) {
        let mut candidates: Vec<String> = context.visible_names();
        candidates.extend(Global::ALL.iter().map(|g| g.name().to_string()));
        let suggestion =
            closest_name(name, candidates.iter().map(String::as_str)).map(str::to_string);
        let diagnostic = self.error(context.file, span, format!("unknown name `{name}`"));
        diagnostic.label = Some("not found in this scope".to_string());
        diagnostic.hint = suggestion.map(|s| format!("did you mean `{s}`?"));
    }

    fn check_expr(
        &mut self,
        context: &mut BodyContext,
        expr: &ast::Expr,
        expected: Option<Type>,
    ) -> Checked<Expr> {
        let file = context.file;
        let span = expr.span;
        let (kind, ty) = match &expr.kind {
            ast::ExprKind::Float(x) => (ExprKind::Const(ConstValue::Float(*x)), Type::Float),
            ast::ExprKind::Int(i) => (ExprKind::Const(ConstValue::Int(*i)), Type::Int),
            ast::ExprKind::Bool(b) => (ExprKind::Const(ConstValue::Bool(*b)), Type::Bool),
            ast::ExprKind::Color(c) => (ExprKind::Const(ConstValue::Color(*c)), Type::Color),
            ast::ExprKind::Name(name) => {
                if let Some(local) = context.lookup(name) {
                    if context.poisoned.contains(&local) {
                        return Err(Reported);
                    }
                    (ExprKind::Local(local), context.locals[local.0 as usize].ty)
                } else if let Some(global) = Global::from_name(name) {
                    (ExprKind::Global(global), global.ty())
                } else {
                    if self.function_names.contains_key(name)
                        || builtins::overloads(name).next().is_some()
                    {
                        self.error(
                            file,
                            span,
                            format!("`{name}` is a function; call it with `{name}(...)`"),
                        );
                    } else {
                        self.unknown_name(context, name, span);
                    }
                    return Err(Reported);
                }
            }
            ast::ExprKind::Paren(inner) => return self.check_expr(context, inner, expected),
            ast::ExprKind::Unary(op, operand) => {
                let operand = self.check_expr(context, operand, None)?;
                match op {
                    ast::UnaryOp::Neg if operand.ty.is_numeric() => {
                        let ty = operand.ty;
                        (ExprKind::Unary(UnaryOp::Neg, Box::new(operand)), ty)
                    }
                    ast::UnaryOp::Not if operand.ty == Type::Bool => {
                        (ExprKind::Unary(UnaryOp::Not, Box::new(operand)), Type::Bool)
                    }
                    _ => {
                        let (symbol, wants) = match op {
                            ast::UnaryOp::Neg => ("-", "a number or vector"),
                            ast::UnaryOp::Not => ("!", "`bool`"),
                        };
                        self.error(
                            file,
                            operand.span,
                            format!("`{symbol}` needs {wants}, found `{}`", operand.ty),
                        );
                        return Err(Reported);
                    }
                }
            }
            ast::ExprKind::Binary(op, a, b) => {
                let a = self.check_expr(context, a, None);
                let b = self.check_expr(context, b, None);
                let (a, b) = (a?, b?);
                return self.binary(file, *op, a, b, span);
            }
            ast::ExprKind::Field { base, field } => {
                let base = self.check_expr(context, base, None)?;
                return self.swizzle(file, base, field, span);
            }
            ast::ExprKind::Call { callee, args } => {
                return self.call(context, callee, args, span);
            }
            ast::ExprKind::Array(items) => return self.array(context, items, span),
            ast::ExprKind::Record(fields) => return self.record(context, fields, expected, span),
            ast::ExprKind::If {
                cond,
                then_branch,
                else_branch,
            } => {
                return self.if_expr(
                    context,
                    cond,
                    then_branch,
                    else_branch.as_deref(),
                    expected,
                    span,
                );
            }
            ast::ExprKind::Block(block) => {
                let block = self.check_block(context, block, expected)?;
                let ty = block.ty;
                (ExprKind::Block(Box::new(block)), ty)
            }
            ast::ExprKind::Error => return Err(Reported),
        };
        Ok(Expr { kind, ty, span })
    }

    fn binary(
        &mut self,
        file: FileId,
        op: ast::BinaryOp,
        a: Expr,
        b: Expr,
        span: Span,
    ) -> Checked<Expr> {
        use ast::BinaryOp as B;
        let typed_op = convert_binary_op(op);
        let mismatch = |checker: &mut Self, a: &Expr, b: &Expr, hint: Option<String>| {
            let diagnostic = checker.error(
                file,
                span,
                format!("`{}` cannot combine `{}` and `{}`", op.symbol(), a.ty, b.ty),
            );
            diagnostic.label = Some(format!("`{}` {} `{}`", a.ty, op.symbol(), b.ty));
            diagnostic.hint = hint;
            Err(Reported)
        };
        match op {
            B::And | B::Or => {
                if a.ty != Type::Bool || b.ty != Type::Bool {
                    return mismatch(
                        self,
                        &a,
                        &b,
                        Some(format!("`{}` needs `bool` on both sides", op.symbol())),
                    );
                }
                Ok(Expr {
                    kind: ExprKind::Binary(typed_op, Box::new(a), Box::new(b)),
                    ty: Type::Bool,
                    span,
                })
            }
            B::Eq | B::Ne | B::Lt | B::Le | B::Gt | B::Ge => {
                let ordered = !matches!(op, B::Eq | B::Ne);
                let operand_ty = match (a.ty, b.ty) {
                    (Type::Bool, Type::Bool) if !ordered => Type::Bool,
                    (Type::Int, Type::Int) => Type::Int,
                    (Type::Int | Type::Float, Type::Int | Type::Float) => Type::Float,
                    _ => {
                        let hint = if a.ty.is_vector_like() || b.ty.is_vector_like() {
                            Some("compare components (`.x`) or lengths (`length(v)`)".to_string())
                        } else {
                            None
                        };
                        return mismatch(self, &a, &b, hint);
                    }
                };
                let a = self.coerce(file, a, operand_ty, false)?;
                let b = self.coerce(file, b, operand_ty, false)?;
                Ok(Expr {
                    kind: ExprKind::Binary(typed_op, Box::new(a), Box::new(b)),
                    ty: Type::Bool,
                    span,
                })
            }
            B::Rem => {
                if a.ty != Type::Int || b.ty != Type::Int {
                    return mismatch(
                        self,
                        &a,
                        &b,
                        Some(
                            "`%` is for `int`; use `mod(x, y)` for floats and vectors".to_string(),
                        ),
                    );
                }
                Ok(Expr {
                    kind: ExprKind::Binary(typed_op, Box::new(a), Box::new(b)),
                    ty: Type::Int,
                    span,
                })
            }
            B::Add | B::Sub | B::Mul | B::Div => {
                let result_ty = match (a.ty, b.ty) {
                    (x, y) if x == y && x.is_numeric() => x,
                    (Type::Int, Type::Float) | (Type::Float, Type::Int) => Type::Float,
                    (Type::Int | Type::Float, v) if v.is_vector_like() => v,
                    (v, Type::Int | Type::Float) if v.is_vector_like() => v,
                    (Type::Vec3, Type::Color) | (Type::Color, Type::Vec3) => {
                        return mismatch(self, &a, &b, Some("`color` and `vec3` do not mix implicitly; convert with `rgb(v)` or `vec3(c)`".to_string()));
                    }
                    _ => return mismatch(self, &a, &b, None),
                };
                let a = self.coerce(file, a, result_ty, true)?;
                let b = self.coerce(file, b, result_ty, true)?;
                Ok(Expr {
                    kind: ExprKind::Binary(typed_op, Box::new(a), Box::new(b)),
                    ty: result_ty,
                    span,
                })
            }
        }
    }

    fn swizzle(
        &mut self,
        file: FileId,
        base: Expr,
        field: &ast::Ident,
        span: Span,
    ) -> Checked<Expr> {
        let Some(n_components) = base
            .ty
            .float_components()
            .filter(|_| base.ty.is_vector_like())
        else {
            self.error(
                file,
                field.span,
                format!(
                    "`{}` has no components; `.{}` needs a vec2, vec3 or color",
                    base.ty, field.name
                ),
            );
            return Err(Reported);
        };
        let letters: Vec<char> = field.name.chars().collect();
        let index_of = |c: char| match c {
            'x' | 'r' => Some(0u8),
            'y' | 'g' => Some(1u8),
            'z' | 'b' => Some(2u8),
            _ => None,
        };
        let uses_xyz = letters.iter().all(|c| "xyz".contains(*c));
        let uses_rgb = letters.iter().all(|c| "rgb".contains(*c));
        let components: Option<Vec<u8>> = letters.iter().map(|c| index_of(*c)).collect();
        let valid_letters = (uses_xyz || uses_rgb) && (1..=3).contains(&letters.len());
        let components = match components {
            Some(components) if valid_letters => components,
            _ => {
                let diagnostic = self.error(
                    file,
                    field.span,
                    format!("`.{}` is not a swizzle", field.name),
                );
                diagnostic.hint = Some(
                    "a swizzle is 1 to 3 letters from `xyz` or from `rgb`, e.g. `.x`, `.xz`, `.rgb`".to_string(),
                );
                return Err(Reported);
            }
        };
        if let Some(&too_far) = components.iter().find(|&&c| usize::from(c) >= n_components) {
            let letter = letters[components.iter().position(|&c| c == too_far).unwrap_or(0)];
            self.error(
                file,
                field.span,
                format!(
                    "`{}` has {n_components} components; `.{letter}` is out of range",
                    base.ty
                ),
            );
            return Err(Reported);
        }
        let ty = match components.len() {
            1 => Type::Float,
            2 => Type::Vec2,
            _ if base.ty == Type::Color => Type::Color,
            _ => Type::Vec3,
        };
        Ok(Expr {
            kind: ExprKind::Swizzle {
                base: Box::new(base),
                components,
            },
            ty,
            span,
        })
    }

    fn array(
        &mut self,
        context: &mut BodyContext,
        items: &[ast::Expr],
        span: Span,
    ) -> Checked<Expr> {
        let file = context.file;
        let mut values = Vec::with_capacity(items.len());
        let mut element: Option<ArrayElement> = None;
        for item in items {
            let typed = self.check_expr(context, item, None)?;
            let Some(value) = const_eval(&typed) else {
                self.error(
                    file,
                    item.span,
                    "array elements (spline knots) must be constants",
                )
                .hint = Some("use literals, or rgb/vec3 of literals".to_string());
                return Err(Reported);
            };
            let (kind, value) = match value {
                ConstValue::Int(i) => (ArrayElement::Float, ConstValue::Float(i as f64)),
                ConstValue::Float(_) => (ArrayElement::Float, value),
                ConstValue::Color(_) => (ArrayElement::Color, value),
                other => {
                    self.error(
                        file,
                        item.span,
                        format!(
                            "array elements must be `float` or `color`, found `{}`",
                            other.ty()
                        ),
                    );
                    return Err(Reported);
                }
            };
            match element {
                Some(existing) if existing != kind => {
                    self.error(
                        file,
                        item.span,
                        "array elements must all be floats or all colours",
                    );
                    return Err(Reported);
                }
                _ => element = Some(kind),
            }
            values.push(value);
        }
        let Some(element) = element else {
            self.error(file, span, "an empty array has no knots");
            return Err(Reported);
        };
        let ty = Type::Array(element, values.len() as u32);
        Ok(Expr {
            kind: ExprKind::Array(values),
            ty,
            span,
        })
    }

    fn record(
        &mut self,
        context: &mut BodyContext,
        fields: &[(ast::Ident, ast::Expr)],
        expected: Option<Type>,
        span: Span,
    ) -> Checked<Expr> {
        let file = context.file;
        let Output::Record(outputs) = context.output.clone() else {
            self.error(
                file,
                span,
                "a record literal is only the result of a texture with named outputs",
            )
            .hint = Some("declare the texture as `-> { name: type, ... }`".to_string());
            return Err(Reported);
        };
        if expected != Some(Type::Record) {
            self.error(
                file,
                span,
                "a record literal can only be the texture's result",
            )
            .hint = Some("put it last in the body, or after `return`".to_string());
            return Err(Reported);
        }
        let mut given: Vec<Option<Expr>> = vec![None; outputs.len()];
        let mut failed = false;
        for (name, value) in fields {
            let Some(index) = outputs.iter().position(|o| o.name == name.name) else {
                let suggestion = closest_name(&name.name, outputs.iter().map(|o| o.name.as_str()));
                let declared: Vec<&str> = outputs.iter().map(|o| o.name.as_str()).collect();
                self.error(
                    file,
                    name.span,
                    format!("the texture has no output `{}`", name.name),
                )
                .hint = Some(match suggestion {
                    Some(s) => format!("did you mean `{s}`?"),
                    None => format!("the outputs are: {}", declared.join(", ")),
                });
                failed = true;
                continue;
            };
            if given[index].is_some() {
                self.error(
                    file,
                    name.span,
                    format!("output `{}` is given twice", name.name),
                );
                failed = true;
                continue;
            }
            let target = outputs[index].ty;
            match self
                .check_expr(context, value, Some(target))
                .and_then(|v| self.coerce(file, v, target, false))
            {
                Ok(v) => given[index] = Some(v),
                Err(Reported) => failed = true,
            }
        }
        if failed {
            return Err(Reported);
        }
        let missing: Vec<&str> = outputs
            .iter()
            .zip(&given)
            .filter(|(_, g)| g.is_none())
            .map(|(o, _)| o.name.as_str())
            .collect();
        if !missing.is_empty() {
            self.error(
                file,
                span,
                format!(
                    "missing output{} `{}`",
                    if missing.len() > 1 { "s" } else { "" },
                    missing.join("`, `")
                ),
            );
            return Err(Reported);
        }
        Ok(Expr {
            kind: ExprKind::Record(given.into_iter().flatten().collect()),
            ty: Type::Record,
            span,
        })
    }

    fn if_expr(
        &mut self,
        context: &mut BodyContext,
        cond: &ast::Expr,
        then_branch: &ast::Block,
        else_branch: Option<&ast::Expr>,
        expected: Option<Type>,
        span: Span,
    ) -> Checked<Expr> {
        let file = context.file;
        let cond = self
            .check_expr(context, cond, Some(Type::Bool))
            .and_then(|c| {
                if c.ty == Type::Bool {
                    Ok(c)
                } else {
                    let diagnostic = self.error(
                        file,
                        c.span,
                        format!("the condition must be `bool`, found `{}`", c.ty),
                    );
                    diagnostic.hint = conversion_hint(Type::Bool, c.ty);
                    Err(Reported)
                }
            });
        let then_block = self.check_block(context, then_branch, expected);
        let Some(else_expr) = else_branch else {
            let (cond, then_block) = (cond?, then_block?);
            if let Some(want) = expected.filter(|t| *t != Type::Unit) {
                if !block_diverges(&then_block) {
                    self.error(
                        file,
                        span,
                        format!(
                            "`if` without `else` has no value, but a `{want}` is expected here"
                        ),
                    )
                    .hint = Some("add an `else` branch".to_string());
                    return Err(Reported);
                }
            }
            return Ok(Expr {
                kind: ExprKind::If {
                    cond: Box::new(cond),
                    then_branch: Box::new(then_block),
                    else_branch: None,
                },
                ty: Type::Unit,
                span,
            });
        };
        let else_block = match &else_expr.kind {
            ast::ExprKind::Block(block) => self.check_block(context, block, expected),
            _ => self
                .check_expr(context, else_expr, expected)
                .map(|e| Block {
                    ty: e.ty,
                    span: e.span,
                    stmts: Vec::new(),
                    tail: Some(Box::new(e)),
                }),
        };
        let (cond, mut then_block, mut else_block) = (cond?, then_block?, else_block?);
        let then_diverges = block_diverges(&then_block);
        let else_diverges = block_diverges(&else_block);
        let ty = if then_diverges {
            else_block.ty
        } else if else_diverges || then_block.ty == else_block.ty {
            then_block.ty
        } else {
            match (then_block.ty, else_block.ty) {
                (Type::Int, Type::Float) | (Type::Float, Type::Int) => Type::Float,
                (a, b) => {
                    let diagnostic = self.error(
                        file,
                        span,
                        format!("the branches of `if` have different types: `{a}` and `{b}`"),
                    );
                    diagnostic.hint = conversion_hint(a, b);
                    return Err(Reported);
                }
            }
        };
        for block in [&mut then_block, &mut else_block] {
            if block.ty != ty && !block_diverges(block) {
                if let Some(tail) = block.tail.take() {
                    let converted = self.coerce(file, *tail, ty, false)?;
                    block.ty = converted.ty;
                    block.tail = Some(Box::new(converted));
                }
            }
        }
        Ok(Expr {
            kind: ExprKind::If {
                cond: Box::new(cond),
                then_branch: Box::new(then_block),
                else_branch: Some(Box::new(else_block)),
            },
            ty,
            span,
        })
    }

    fn call(
        &mut self,
        context: &mut BodyContext,
        callee: &ast::Ident,
        args: &[ast::Expr],
        span: Span,
    ) -> Checked<Expr> {
        let file = context.file;
        let name = callee.name.as_str();
        if context.lookup(name).is_some() || Global::from_name(name).is_some() {
            self.error(
                file,
                callee.span,
                format!("`{name}` is a variable, not a function"),
            );
            return Err(Reported);
        }
        let mut typed_args = Vec::with_capacity(args.len());
        let mut failed = false;
        for arg in args {
            match self.check_expr(context, arg, None) {
                Ok(a) => typed_args.push(a),
                Err(Reported) => failed = true,
            }
        }
        if failed {
            return Err(Reported);
        }
        if builtins::overloads(name).next().is_some() {
            return self.builtin_call(file, callee, typed_args, span);
        }
        let Some(&function) = self.function_names.get(name) else {
            let mut candidates: Vec<&str> = builtins::names();
            let user: Vec<String> = self.function_names.keys().cloned().collect();
            candidates.extend(user.iter().map(String::as_str));
            let suggestion = closest_name(name, candidates).map(str::to_string);
            let diagnostic = self.error(file, callee.span, format!("unknown function `{name}`"));
            diagnostic.label = Some("no builtin or function of this name".to_string());
            diagnostic.hint = suggestion.map(|s| format!("did you mean `{s}`?"));
            return Err(Reported);
        };
        let signature = &self.signatures[function.0 as usize];
        let params: Vec<(String, Type)> = signature
            .params
            .iter()
            .map(|p| (p.name.clone(), p.ty))
            .collect();
        let output = signature.output.clone();
        let (callee_file, callee_span) = (signature.file, signature.name_span);
        if let Output::Record(_) = output {
            self.error(
                file,
                callee.span,
                format!("`{name}` returns a record of outputs and cannot be called"),
            );
            return Err(Reported);
        }
        if params.len() != typed_args.len() {
            let diagnostic = self.error(
                file,
                span,
                format!(
                    "`{name}` takes {} argument{}, found {}",
                    params.len(),
                    if params.len() == 1 { "" } else { "s" },
                    typed_args.len()
                ),
            );
            diagnostic
                .notes
                .push((callee_file, callee_span, "defined here".to_string()));
            return Err(Reported);
        }
        let mut converted = Vec::with_capacity(typed_args.len());
        for (arg, (_, ty)) in typed_args.into_iter().zip(&params) {
            converted.push(self.coerce(file, arg, *ty, false)?);
        }
        if context.function.0 != u32::MAX {
            self.calls[context.function.0 as usize].push((function, callee.span));
        }
        Ok(Expr {
            kind: ExprKind::Call {
                function,
                args: converted,
            },
            ty: output.value_type(),
            span,
        })
    }

    fn builtin_call(
        &mut self,
        file: FileId,
        callee: &ast::Ident,
        args: Vec<Expr>,
        span: Span,
    ) -> Checked<Expr> {
        let name = callee.name.as_str();
        let overloads: Vec<&'static BuiltinInfo> = builtins::overloads(name).collect();
        let arg_types: Vec<Type> = args.iter().map(|a| a.ty).collect();
        let mut best: Vec<(&'static BuiltinInfo, u32)> = Vec::new();
        for info in &overloads {
            if info.params.len() != args.len() {
                continue;
            }
            let mut total = 0u32;
            let mut fits = true;
            for (param, &arg_ty) in info.params.iter().zip(&arg_types) {
                let cost = match (param.ty, arg_ty) {
                    (ParamType::Value(want), have) => {
                        conversion_cost(have, want, info.componentwise)
                    }
                    (ParamType::FloatArray { .. }, Type::Array(ArrayElement::Float, _)) => Some(0),
                    (ParamType::ColorArray { .. }, Type::Array(ArrayElement::Color, _)) => Some(0),
                    _ => None,
                };
                match cost {
                    Some(c) => total += c,
                    None => {
                        fits = false;
                        break;
                    }
                }
            }
            if fits {
                best.push((info, total));
            }
        }
        let Some(min_cost) = best.iter().map(|(_, c)| *c).min() else {
            let found: Vec<String> = arg_types.iter().map(|t| t.to_string()).collect();
            let signatures: Vec<String> = overloads.iter().map(|o| o.signature()).collect();
            let arities: Vec<usize> = overloads.iter().map(|o| o.params.len()).collect();
            let message = if !arities.contains(&args.len()) {
                let mut counts: Vec<String> = arities.iter().map(|n| n.to_string()).collect();
                counts.dedup();
                format!(
                    "`{name}` takes {} argument{}, found {}",
                    counts.join(" or "),
                    if arities == [1] { "" } else { "s" },
                    args.len()
                )
            } else {
                format!("no overload of `{name}` takes ({})", found.join(", "))
            };
            let diagnostic = self.error(file, span, message);
            diagnostic.hint = Some(format!("available: {}", signatures.join("; ")));
            return Err(Reported);
        };
        let winners: Vec<&'static BuiltinInfo> = best
            .iter()
            .filter(|(_, c)| *c == min_cost)
            .map(|(info, _)| *info)
            .collect();
        if winners.len() > 1 {
            let found: Vec<String> = arg_types.iter().map(|t| t.to_string()).collect();
            let signatures: Vec<String> = winners.iter().map(|o| o.signature()).collect();
            let diagnostic = self.error(
                file,
                span,
                format!("ambiguous call `{name}({})`", found.join(", ")),
            );
            diagnostic.hint = Some(format!(
                "it matches {} equally well; convert an argument explicitly",
                signatures.join(" and ")
            ));
            return Err(Reported);
        }
        let info = winners[0];
        let mut converted = Vec::with_capacity(args.len());
        for (param, arg) in info.params.iter().zip(args) {
            match param.ty {
                ParamType::Value(want) => {
                    converted.push(self.coerce(file, arg, want, info.componentwise)?)
                }
                ParamType::FloatArray { min_len } | ParamType::ColorArray { min_len } => {
                    if let Type::Array(_, len) = arg.ty {
                        if len < min_len {
                            self.error(
                                file,
                                arg.span,
                                format!("`{name}` needs at least {min_len} knots, found {len}"),
                            )
                            .hint = Some(
                                if info.id == BuiltinId::SplineFloat
                                    || info.id == BuiltinId::SplineColor
                                {
                                    "a Catmull-Rom spline uses its first and last knots as tangent controls; repeat the end knots, or use `linear_spline`".to_string()
                                } else {
                                    "give at least two knots".to_string()
                                },
                            );
                            return Err(Reported);
                        }
                    }
                    converted.push(arg);
                }
            }
        }
        Ok(Expr {
            kind: ExprKind::Builtin {
                builtin: info.id,
                args: converted,
            },
            ty: info.result,
            span,
        })
    }

    /// Report every call-graph cycle once: recursion is not allowed, so
    /// every script terminates.
    fn check_recursion(&mut self) {
        // Depth-first search with colours, iterative to keep the stack small.
        #[derive(Clone, Copy, PartialEq)]
        enum Colour {
            White,
            Grey,
            Black,
        }
        let n = self.calls.len();
        let mut colour = vec![Colour::White; n];
        let mut reported = vec![false; n];
        let mut cycles: Vec<(FunctionId, FunctionId, Span, Vec<FunctionId>)> = Vec::new();
        for root in 0..n {
            if colour[root] != Colour::White {
                continue;
            }
            let mut stack: Vec<(usize, usize)> = vec![(root, 0)];
            colour[root] = Colour::Grey;
            while let Some(&mut (node, ref mut next)) = stack.last_mut() {
                if *next < self.calls[node].len() {
                    let (callee, call_span) = self.calls[node][*next];
                    *next += 1;
                    let callee_index = callee.0 as usize;
                    match colour[callee_index] {
                        Colour::White => {
                            colour[callee_index] = Colour::Grey;
                            stack.push((callee_index, 0));
                        }
                        Colour::Grey => {
                            let path: Vec<FunctionId> = stack
                                .iter()
                                .map(|(f, _)| FunctionId(*f as u32))
                                .skip_while(|f| f.0 as usize != callee_index)
                                .collect();
                            if !reported[callee_index] {
                                reported[callee_index] = true;
                                cycles.push((FunctionId(node as u32), callee, call_span, path));
                            }
                        }
                        Colour::Black => {}
                    }
                } else {
                    colour[node] = Colour::Black;
                    stack.pop();
                }
            }
        }
        for (caller, callee, call_span, path) in cycles {
            let caller_sig = &self.signatures[caller.0 as usize];
            let file = caller_sig.file;
            let names: Vec<String> = path
                .iter()
                .map(|f| format!("`{}`", self.signatures[f.0 as usize].name))
                .collect();
            let callee_name = self.signatures[callee.0 as usize].name.clone();
            let message = if caller == callee {
                format!("recursion is not allowed: `{callee_name}` calls itself")
            } else {
                format!(
                    "recursion is not allowed: {} -> `{callee_name}` form a cycle",
                    names.join(" -> ")
                )
            };
            self.error(file, call_span, message).hint = Some(
                "texl has no recursion so every script terminates; use a `for` loop".to_string(),
            );
        }
    }
}

impl typed::Program {
    /// The names of every user and prelude function, for tools.
    pub fn function_names(&self) -> impl Iterator<Item = &str> {
        self.functions.iter().map(|f| f.name.as_str())
    }
}
