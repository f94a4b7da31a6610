//! Specialisation (OSL's runtime specialisation is the model): given the
//! parameter values that are constant for a material and the outputs the
//! scene actually reads, fold the constants in and drop everything else.
//!
//! Binding replaces every `Param` lane of a bound parameter by its constant;
//! dropping an output removes it from [`Function::outputs`]; then the whole
//! [`super::optimise`] pipeline runs, so `if`s on bound flags disappear,
//! loops with bound counts unroll, and whatever only an unused output needed
//! (a `height` for bump mapping, a 4D-noise branch behind an `animated` flag)
//! is deleted by DCE.

use std::fmt;

use super::{Constant, Function, Op, Stmt, StmtKind};

/// What a material fixes about a texture.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Specialisation {
    /// `(parameter name, one constant per lane)`.
    pub bindings: Vec<(String, Vec<Constant>)>,
    /// The outputs to keep, by name (`""` is a single unnamed output); `None`
    /// keeps them all.
    pub used_outputs: Option<Vec<String>>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum SpecialiseError {
    UnknownParameter {
        name: String,
        known: Vec<String>,
    },
    WrongLaneCount {
        name: String,
        expected: usize,
        found: usize,
    },
    WrongType {
        name: String,
        expected: String,
    },
    UnknownOutput {
        name: String,
        known: Vec<String>,
    },
    /// A value outside the parameter's declared `in low..high`.
    OutOfRange {
        name: String,
        value: Constant,
        range: [Constant; 2],
    },
}

impl fmt::Display for SpecialiseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SpecialiseError::UnknownParameter { name, known } => write!(
                f,
                "unknown parameter `{name}`; the texture's parameters are: {}",
                if known.is_empty() {
                    "(none)".to_string()
                } else {
                    known.join(", ")
                }
            ),
            SpecialiseError::WrongLaneCount {
                name,
                expected,
                found,
            } => write!(
                f,
                "parameter `{name}` has {expected} component(s), the value has {found}"
            ),
            SpecialiseError::WrongType { name, expected } => {
                write!(f, "parameter `{name}` expects a value of type {expected}")
            }
            SpecialiseError::UnknownOutput { name, known } => write!(
                f,
                "unknown output `{name}`; the texture's outputs are: {}",
                known.join(", ")
            ),
            SpecialiseError::OutOfRange { name, value, range } => write!(
                f,
                "parameter `{name}` is declared `in {}..{}`; {} is outside that range",
                constant_text(range[0]),
                constant_text(range[1]),
                constant_text(*value)
            ),
        }
    }
}

fn constant_text(value: Constant) -> String {
    match value {
        Constant::Float(x) => format!("{x:?}"),
        Constant::Int(i) => i.to_string(),
        Constant::Bool(b) => b.to_string(),
    }
}

/// Whether `value` lies in `low..=high` (false for NaN).
fn in_range(value: Constant, [low, high]: [Constant; 2]) -> bool {
    let number = |c: Constant| match c {
        Constant::Float(x) => x,
        Constant::Int(i) => f64::from(i),
        Constant::Bool(_) => f64::NAN,
    };
    (number(low)..=number(high)).contains(&number(value))
}

impl std::error::Error for SpecialiseError {}

/// Specialise `function` in place and optimise it.
pub fn specialise(function: &mut Function, spec: &Specialisation) -> Result<(), SpecialiseError> {
    let mut bound: Vec<Option<Vec<Constant>>> = vec![None; function.params.len()];
    for (name, lanes) in &spec.bindings {
        let Some(index) = function.params.iter().position(|p| &p.name == name) else {
            return Err(SpecialiseError::UnknownParameter {
                name: name.clone(),
                known: function.params.iter().map(|p| p.name.clone()).collect(),
            });
        };
        let param = &function.params[index];
        if param.lane_types.len() != lanes.len() {
            return Err(SpecialiseError::WrongLaneCount {
                name: name.clone(),
                expected: param.lane_types.len(),
                found: lanes.len(),
            });
        }
        // An int given for a float lane is converted; anything else must match.
        let mut converted = Vec::with_capacity(lanes.len());
        for (&ty, &lane) in param.lane_types.iter().zip(lanes) {
            let lane = match (ty, lane) {
                (super::ScalarType::Float, Constant::Int(i)) => Constant::Float(i as f64),
                _ => lane,
            };
            if lane.ty() != ty {
                return Err(SpecialiseError::WrongType {
                    name: name.clone(),
                    expected: param.type_name.clone(),
                });
            }
            converted.push(lane);
        }
        if let Some(range) = param.range
            && let Some(&value) = converted.iter().find(|&&lane| !in_range(lane, range))
        {
            return Err(SpecialiseError::OutOfRange {
                name: name.clone(),
                value,
                range,
            });
        }
        bound[index] = Some(converted);
    }
    if let Some(used) = &spec.used_outputs {
        for name in used {
            if !function.outputs.iter().any(|o| &o.name == name) {
                return Err(SpecialiseError::UnknownOutput {
                    name: name.clone(),
                    known: function.outputs.iter().map(|o| o.name.clone()).collect(),
                });
            }
        }
        function.outputs.retain(|o| used.contains(&o.name));
    }
    bind_region(&mut function.body, &bound);
    super::optimise::optimise(function);
    Ok(())
}

fn bind_region(body: &mut [Stmt], bound: &[Option<Vec<Constant>>]) {
    for stmt in body {
        match &mut stmt.kind {
            StmtKind::Def { op, .. } => {
                if let Op::Param { param, lane } = *op
                    && let Some(lanes) = &bound[param as usize]
                {
                    *op = Op::Const(lanes[lane as usize]);
                }
            }
            StmtKind::If {
                then_body,
                else_body,
                ..
            } => {
                bind_region(then_body, bound);
                bind_region(else_body, bound);
            }
            StmtKind::For { body, .. } => bind_region(body, bound),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::{BinaryOp, Builder, GlobalLane, OutputInfo, ParamInfo, ScalarType, ValueId};
    use crate::lanes::Intrinsic;

    /// `texture t(animated: bool = true, amount: float = 1) -> { color: float, height: float }`
    /// with `color = animated ? noise(P, time) : noise(P)` and
    /// `height = amount * turbulence(P, 8)`.
    fn sample_texture() -> Function {
        let mut function = Function::new("t");
        function.params.push(ParamInfo {
            name: "animated".into(),
            type_name: "bool".into(),
            lane_types: vec![ScalarType::Bool],
            default: vec![Constant::Bool(true)],
            range: None,
            choices: None,
        });
        function.params.push(ParamInfo {
            name: "amount".into(),
            type_name: "float".into(),
            lane_types: vec![ScalarType::Float],
            default: vec![Constant::Float(1.0)],
            range: None,
            choices: None,
        });
        let colour = function.new_variable(ScalarType::Float, None);
        let mut b = Builder::new(&mut function);
        let animated = b.def(ScalarType::Bool, Op::Param { param: 0, lane: 0 });
        let amount = b.def(ScalarType::Float, Op::Param { param: 1, lane: 0 });
        let x = b.global(GlobalLane::Px);
        let y = b.global(GlobalLane::Py);
        let z = b.global(GlobalLane::Pz);
        b.begin_region();
        let t = b.global(GlobalLane::Time);
        let n4 = b.call(Intrinsic::Noise4, vec![x, y, z, t]);
        b.assign(colour, Op::Copy(n4));
        b.begin_region();
        let n3 = b.call(Intrinsic::Noise3, vec![x, y, z]);
        b.assign(colour, Op::Copy(n3));
        b.end_if(animated);
        let turbulence = b.call(Intrinsic::Turbulence3 { octaves: 8 }, vec![x, y, z]);
        let height = b.binary(BinaryOp::MulF, amount, turbulence);
        b.finish();
        let output = |name: &str, lane: ValueId| OutputInfo {
            name: name.into(),
            type_name: "float".into(),
            lanes: vec![lane],
        };
        function.outputs.push(output("color", colour));
        function.outputs.push(output("height", height));
        function
    }

    #[test]
    fn unused_outputs_and_untaken_branches_are_dropped() {
        let mut function = sample_texture();
        let before = function.count_defs();
        let spec = Specialisation {
            bindings: vec![("animated".into(), vec![Constant::Bool(false)])],
            used_outputs: Some(vec!["color".into()]),
        };
        specialise(&mut function, &spec).expect("valid specialisation");
        assert!(function.count_defs() < before);
        assert_eq!(function.count_calls(|i| i.is_4d()), 0, "no 4D noise left");
        assert_eq!(
            function.count_calls(|i| matches!(i, Intrinsic::Turbulence3 { .. })),
            0,
            "the unused height output's turbulence is gone"
        );
        assert_eq!(function.outputs.len(), 1);
        crate::ir::validate::validate(&function).expect("valid");
    }

    #[test]
    fn unknown_parameters_list_the_real_ones() {
        let mut function = sample_texture();
        let spec = Specialisation {
            bindings: vec![("amout".into(), vec![Constant::Float(2.0)])],
            used_outputs: None,
        };
        let error = specialise(&mut function, &spec).unwrap_err();
        assert_eq!(
            error.to_string(),
            "unknown parameter `amout`; the texture's parameters are: animated, amount"
        );
    }

    #[test]
    fn bound_values_must_match_the_parameter_type() {
        let mut function = sample_texture();
        let spec = Specialisation {
            bindings: vec![("animated".into(), vec![Constant::Float(1.0)])],
            used_outputs: None,
        };
        assert!(matches!(
            specialise(&mut function, &spec),
            Err(SpecialiseError::WrongType { .. })
        ));
    }
}
