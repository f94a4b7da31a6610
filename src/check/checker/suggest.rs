//! "Did you mean" hints: the closest known name, and how to convert one
//! type into another.

use crate::check::typed::*;
use crate::types::Type;

use super::Checker;
use super::scope::BodyContext;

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
pub(super) fn closest_name<'n>(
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
pub(super) fn conversion_hint(expected: Type, found: Type) -> Option<String> {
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

impl<'a> Checker<'a> {
    pub(super) fn unknown_name(&mut self, context: &BodyContext, name: &str, span: Span) {
        let mut candidates: Vec<String> = context.visible_names();
        candidates.extend(Global::ALL.iter().map(|g| g.name().to_string()));
        let suggestion =
            closest_name(name, candidates.iter().map(String::as_str)).map(str::to_string);
        let diagnostic = self.error(context.file, span, format!("unknown name `{name}`"));
        diagnostic.label = Some("not found in this scope".to_string());
        diagnostic.hint = foreign_name_hint(name)
            .map(str::to_string)
            .or_else(|| suggestion.map(|s| format!("did you mean `{s}`?")));
    }
}

/// What to write in texl for a constant of C, GLSL or OSL.
fn foreign_name_hint(name: &str) -> Option<&'static str> {
    Some(match name {
        "M_PI" => "texl's π is `PI`",
        "M_2PI" | "M_TWO_PI" | "M_TAU" => "texl's 2π is `TAU`",
        "M_E" => "texl's e is `E`",
        _ => return None,
    })
}
