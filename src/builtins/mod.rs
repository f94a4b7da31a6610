//! The ONE table of builtin functions, shared by the checker, the VM and the
//! reference evaluator.
//!
//! Every overload has its own [`BuiltinId`] variant, so the checker resolves a
//! call to exactly one id. The signature data (name, parameters, result,
//! doc, domain, range) and, for the overloads that are one intrinsic per
//! lane, that intrinsic live in [`BUILTINS`] (`table.rs`), indexed by
//! `BuiltinId as usize`; the lowering and the evaluator implement the other
//! ids each with a `match id { ... }` in their own files. `lang/SPEC.md`
//! is tested against the table ([`markdown_table`], `spec.rs`) so the
//! reference cannot drift.

pub mod cellular;
mod info;
pub mod periodic;
pub mod scalar;
mod spec;
mod table;

pub use info::{
    BAND_LIMITED_MAX_OCTAVES, BuiltinId, BuiltinInfo, BuiltinParam, Footprint,
    MAX_EXPLICIT_OCTAVES, ParamType, param_type_name,
};
pub use spec::markdown_table;
pub use table::BUILTINS;

impl BuiltinId {
    /// Every builtin id, in table order.
    pub fn all() -> impl Iterator<Item = BuiltinId> {
        BUILTINS.iter().map(|info| info.id)
    }

    /// The signature and documentation of this overload.
    pub fn info(self) -> &'static BuiltinInfo {
        &BUILTINS[self as usize]
    }

    pub fn name(self) -> &'static str {
        self.info().name
    }

    /// For an unsigned noise (`unoise`, in [0, 1]), the signed overload it
    /// rescales: `unoise(p) = 0.5 + 0.5 * noise(p)`.
    pub fn signed_noise(self) -> Option<BuiltinId> {
        use BuiltinId::*;
        match self {
            UnsignedNoise1 => Some(Noise1),
            UnsignedNoise2 => Some(Noise2),
            UnsignedNoise3 => Some(Noise3),
            UnsignedNoise4 => Some(Noise4),
            _ => None,
        }
    }

    /// Perlin's signed gradient noise, any dimension: what an author used to
    /// OSL's or RenderMan's unsigned `noise` may mistake for [0, 1].
    pub fn is_signed_noise(self) -> bool {
        use BuiltinId::*;
        matches!(self, Noise1 | Noise2 | Noise3 | Noise4)
    }
}

/// All overloads of a name, in table order (empty when the name is unknown).
pub fn overloads(name: &str) -> impl Iterator<Item = &'static BuiltinInfo> + '_ {
    BUILTINS.iter().filter(move |info| info.name == name)
}

/// The distinct builtin names, in table order.
pub fn names() -> Vec<&'static str> {
    let mut seen: Vec<&'static str> = Vec::new();
    for info in BUILTINS {
        if !seen.contains(&info.name) {
            seen.push(info.name);
        }
    }
    seen
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_indexed_by_id() {
        for (index, info) in BUILTINS.iter().enumerate() {
            assert_eq!(info.id as usize, index, "{:?} is out of place", info.id);
        }
        assert_eq!(BUILTINS.len(), BuiltinId::PeriodicFbm4Octaves as usize + 1);
    }

    #[test]
    fn overloads_of_one_name_differ_in_parameter_types() {
        for (i, a) in BUILTINS.iter().enumerate() {
            for b in &BUILTINS[i + 1..] {
                if a.name == b.name {
                    let a_types: Vec<ParamType> = a.params.iter().map(|p| p.ty).collect();
                    let b_types: Vec<ParamType> = b.params.iter().map(|p| p.ty).collect();
                    assert_ne!(a_types, b_types, "{:?} and {:?} clash", a.id, b.id);
                }
            }
        }
    }

    /// A lane intrinsic takes one float per parameter, and the overload's
    /// parameters and result are floats or float vectors.
    #[test]
    fn lane_intrinsics_match_their_signatures() {
        use crate::types::Type;
        for info in BUILTINS {
            let Some(intrinsic) = info.lane_intrinsic else {
                continue;
            };
            assert_eq!(intrinsic.arity(), info.params.len(), "{:?}", info.id);
            let float_like = |ty: Type| ty == Type::Float || ty.is_vector_like();
            assert!(float_like(info.result), "{:?}", info.id);
            for param in info.params {
                assert!(
                    matches!(param.ty, ParamType::Value(ty) if float_like(ty)),
                    "{:?}",
                    info.id
                );
            }
        }
    }

    /// SPEC.md states the explicit-octave bound in the domain column.
    #[test]
    fn octave_overloads_document_the_clamp() {
        let bound = format!("clamped to [0, {MAX_EXPLICIT_OCTAVES}]");
        for info in BUILTINS {
            let counts_octaves = info.params.iter().any(|p| p.name == "n_octaves");
            assert_eq!(
                counts_octaves,
                info.domain.contains(&bound),
                "{:?}",
                info.id
            );
        }
    }
}
