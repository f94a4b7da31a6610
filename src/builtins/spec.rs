//! SPEC.md §7, generated: the builtin table as Markdown.

use super::info::Footprint;
use super::table::BUILTINS;

/// The builtin table as Markdown rows, for `lang/SPEC.md` §7 (a test keeps
/// the two identical).
pub fn markdown_table() -> String {
    let mut out =
        String::from("| signature | ✓ | description | domain | range |\n|---|---|---|---|---|\n");
    for info in BUILTINS {
        let band_limited = match info.footprint {
            Footprint::BandLimitedByPoint => " Band-limited by the footprint of `p`.",
            Footprint::FootprintOfArgument => "",
            Footprint::Ignored => "",
        };
        let row = format!(
            "| `{}` | {} | {}{} | {} | {} |\n",
            info.signature(),
            if info.componentwise { "✓" } else { "" },
            info.doc,
            band_limited,
            info.domain,
            info.range
        );
        out.push_str(&row.replace("||", "\\|\\|"));
    }
    out
}
