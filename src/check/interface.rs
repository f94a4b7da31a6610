//! A script's interface as tools see it: every texture's parameters (name,
//! type, default, range), its outputs and the globals it reads. It is what
//! `texl params` prints and what a UI builds its controls from (OSL's
//! `oslquery` is the model); it needs the checked program only, never a
//! render.

use std::collections::HashSet;

use serde::Serialize;

use crate::check::typed::{Block, Expr, ExprKind, FunctionId, Global, Output, Program, StmtKind};
use crate::types::ConstValue;

/// Every texture of the checked file, in source order.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScriptInterface {
    /// The script's name as given to the checker.
    pub file: String,
    pub textures: Vec<TextureInterface>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TextureInterface {
    pub name: String,
    /// A record texture's fields in declaration order; a texture with one
    /// unnamed result has one output named `value`.
    pub outputs: Vec<OutputInterface>,
    /// The globals the texture's code names, directly or in a function it
    /// calls, in the order of [`Global::ALL`] (`P`, `N`, `I`, `uv`, `time`,
    /// `footprint`, `dPdx`, `dPdy`). A band-limited noise call also reads the footprint
    /// without naming it; that is not listed.
    pub globals: Vec<String>,
    pub parameters: Vec<ParameterInterface>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OutputInterface {
    pub name: String,
    /// The texl type name (`float`, `color`, …).
    #[serde(rename = "type")]
    pub ty: String,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ParameterInterface {
    pub name: String,
    /// The texl type name.
    #[serde(rename = "type")]
    pub ty: String,
    pub default: ParameterValue,
    /// The declared `in low..high`, both ends included; `None` without one
    /// (and for a mode).
    pub range: Option<[ParameterValue; 2]>,
    /// A mode parameter's choices in declaration order (its type is then
    /// `mode` and its default one of them, by name); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub choices: Option<Vec<String>>,
}

/// A constant as JSON shows it: a number, a bool, or an array of the
/// components of a `vec2`, `vec3` or `color`.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ParameterValue {
    Bool(bool),
    Int(i64),
    Float(f64),
    Components(Vec<f64>),
    /// A mode parameter's value: the name of a choice.
    Choice(String),
}

impl From<ConstValue> for ParameterValue {
    fn from(value: ConstValue) -> Self {
        match value {
            ConstValue::Bool(b) => ParameterValue::Bool(b),
            ConstValue::Int(i) => ParameterValue::Int(i),
            ConstValue::Float(x) => ParameterValue::Float(x),
            ConstValue::Vec2(v) => ParameterValue::Components(v.to_vec()),
            ConstValue::Vec3(v) | ConstValue::Color(v) => ParameterValue::Components(v.to_vec()),
        }
    }
}

impl std::fmt::Display for ParameterValue {
    /// As texl writes the value (`2.5`, `4`, `true`, `(1.0, 0.5, 0.0)`).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParameterValue::Bool(b) => write!(f, "{b}"),
            ParameterValue::Int(i) => write!(f, "{i}"),
            ParameterValue::Float(x) => write!(f, "{x:?}"),
            ParameterValue::Choice(name) => write!(f, "{name}"),
            ParameterValue::Components(xs) => {
                let parts: Vec<String> = xs.iter().map(|x| format!("{x:?}")).collect();
                write!(f, "({})", parts.join(", "))
            }
        }
    }
}

/// The interface of every texture `program` declares in its checked file.
pub fn script_interface(file: &str, program: &Program) -> ScriptInterface {
    ScriptInterface {
        file: file.to_string(),
        textures: program
            .textures
            .iter()
            .map(|&id| texture_interface(program, id))
            .collect(),
    }
}

fn texture_interface(program: &Program, id: FunctionId) -> TextureInterface {
    let texture = program.function(id);
    let outputs = match &texture.output {
        Output::Single(ty) => vec![OutputInterface {
            name: "value".to_string(),
            ty: ty.name(),
        }],
        Output::Record(fields) => fields
            .iter()
            .map(|field| OutputInterface {
                name: field.name.clone(),
                ty: field.ty.name(),
            })
            .collect(),
    };
    let read = globals_read(program, id);
    let parameters = texture
        .params
        .iter()
        .map(|param| match &param.choices {
            Some(choices) => {
                let default = match param.default {
                    Some(ConstValue::Int(i)) => choices.get(i as usize),
                    _ => None,
                };
                ParameterInterface {
                    name: param.name.clone(),
                    ty: "mode".to_string(),
                    default: ParameterValue::Choice(default.unwrap_or(&choices[0]).clone()),
                    range: None,
                    choices: Some(choices.clone()),
                }
            }
            None => ParameterInterface {
                name: param.name.clone(),
                ty: param.ty.name(),
                // The checker gives every texture parameter a default.
                default: param
                    .default
                    .map(ParameterValue::from)
                    .unwrap_or(ParameterValue::Components(Vec::new())),
                range: param.range.map(|(low, high)| [low.into(), high.into()]),
                choices: None,
            },
        })
        .collect();
    TextureInterface {
        name: texture.name.clone(),
        outputs,
        globals: Global::ALL
            .into_iter()
            .filter(|global| read.contains(global))
            .map(|global| global.name().to_string())
            .collect(),
        parameters,
    }
}

/// The globals named in `root` and every function it calls (the call graph
/// is acyclic; each function is visited once). Walks with an explicit
/// stack, as the tree may be deep.
fn globals_read(program: &Program, root: FunctionId) -> HashSet<Global> {
    let mut read = HashSet::new();
    let mut visited = HashSet::from([root]);
    let mut functions = vec![root];
    while let Some(id) = functions.pop() {
        let mut exprs: Vec<&Expr> = Vec::new();
        push_block(&program.function(id).body, &mut exprs);
        while let Some(expr) = exprs.pop() {
            match &expr.kind {
                ExprKind::Const(_) | ExprKind::Local(_) | ExprKind::Array(_) => {}
                ExprKind::Global(global) => {
                    read.insert(*global);
                }
                ExprKind::Unary(_, operand)
                | ExprKind::Convert(_, operand)
                | ExprKind::Index { index: operand, .. } => exprs.push(operand),
                ExprKind::Swizzle { base, .. } => exprs.push(base),
                ExprKind::Binary(_, a, b) => {
                    exprs.push(a);
                    exprs.push(b);
                }
                ExprKind::Call { function, args } => {
                    exprs.extend(args);
                    if visited.insert(*function) {
                        functions.push(*function);
                    }
                }
                ExprKind::Builtin { args, .. } | ExprKind::Record(args) => exprs.extend(args),
                ExprKind::If {
                    cond,
                    then_branch,
                    else_branch,
                } => {
                    exprs.push(cond);
                    push_block(then_branch, &mut exprs);
                    if let Some(else_branch) = else_branch {
                        push_block(else_branch, &mut exprs);
                    }
                }
                ExprKind::Block(block) => push_block(block, &mut exprs),
            }
        }
    }
    read
}

fn push_block<'a>(block: &'a Block, exprs: &mut Vec<&'a Expr>) {
    for stmt in &block.stmts {
        match &stmt.kind {
            StmtKind::Let { value, .. }
            | StmtKind::LetRecord { value, .. }
            | StmtKind::Assign { value, .. }
            | StmtKind::Return(value)
            | StmtKind::Expr(value) => exprs.push(value),
            StmtKind::Break | StmtKind::Continue => {}
            StmtKind::For {
                start, end, body, ..
            } => {
                exprs.push(start);
                exprs.push(end);
                push_block(body, exprs);
            }
        }
    }
    if let Some(tail) = &block.tail {
        exprs.push(tail);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::{MemoryLoader, check_source};

    fn interface(source: &str) -> ScriptInterface {
        let program = check_source("t.texl", source, &MemoryLoader::new()).expect("checks");
        script_interface("t.texl", &program)
    }

    #[test]
    fn globals_are_found_through_called_functions() {
        let found = interface(
            "fn wobble() -> float { sin(time) }\n\
             texture t(k: float = 1.0) -> float { wobble() + uv.x * k }",
        );
        assert_eq!(found.textures[0].globals, ["uv", "time"]);
    }

    #[test]
    fn record_outputs_keep_declaration_order_and_a_single_output_is_value() {
        let found = interface(
            "texture r() -> { height: float, albedo: color } { { albedo: rgb(1.0, 0.0, 0.0), height: 0.5 } }\n\
             texture s() -> vec3 { N }",
        );
        let names: Vec<&str> = found.textures[0]
            .outputs
            .iter()
            .map(|o| o.name.as_str())
            .collect();
        assert_eq!(names, ["height", "albedo"]);
        assert_eq!(
            found.textures[1].outputs,
            [OutputInterface {
                name: "value".into(),
                ty: "vec3".into()
            }]
        );
    }
}
