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
        out.push_str(&format!(
            "| `{}` | {} | {}{} | {} | {} |\n",
            cell(&info.signature()),
            if info.componentwise { "✓" } else { "" },
            cell(info.doc),
            band_limited,
            cell(info.domain),
            cell(info.range)
        ));
    }
    out
}

/// A table cell's text with every `|` escaped (`|noise(p)|`, `a || b`):
/// unescaped, Markdown would end the cell there.
fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

#[cfg(test)]
mod tests {
    /// Every row has exactly the header's five cells once escaped `|`s
    /// are skipped (a doc such as `|noise(p)|` once split its row).
    #[test]
    fn every_row_has_five_cells() {
        for row in super::markdown_table().lines() {
            let unescaped = row
                .char_indices()
                .filter(|&(i, c)| c == '|' && (i == 0 || row.as_bytes()[i - 1] != b'\\'))
                .count();
            assert_eq!(unescaped, 6, "{row}");
        }
    }
}
