//! Sample points as CSV text (`texl eval --points`): a header naming the
//! columns (x, y, z required; t or time, footprint, nx, ny, nz, u, v and
//! the screen differentials dPdx.x … dPdy.z optional, others kept and
//! echoed) and one row of numbers per sample.
//! The columns are laid out in [`INPUTS`] order, ready for
//! [`GlobalSlices`](super::GlobalSlices).

/// Column order in [`Points::columns`].
pub const INPUTS: [&str; INPUT_COUNT] = [
    "x",
    "y",
    "z",
    "t",
    "footprint",
    "nx",
    "ny",
    "nz",
    "u",
    "v",
    "time",
    "dPdx.x",
    "dPdx.y",
    "dPdx.z",
    "dPdy.x",
    "dPdy.y",
    "dPdy.z",
];

/// How many input columns a point has.
pub const INPUT_COUNT: usize = 17;

/// The rows of a CSV of sample points.
#[derive(Clone, Debug, PartialEq)]
pub struct Points {
    /// The header's cells, trimmed.
    pub header: Vec<String>,
    /// Every data row's cells, trimmed (echoed beside the outputs).
    pub rows: Vec<Vec<String>>,
    /// One column per name of [`INPUTS`], 0 where the header lacks it.
    pub columns: [Vec<f64>; INPUT_COUNT],
}

impl Points {
    /// Reads CSV text; blank lines are skipped. Errors name the row
    /// (1-based, the header is row 1).
    pub fn parse_csv(text: &str) -> Result<Points, String> {
        // Spreadsheets start UTF-8 CSV files with a byte order mark.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let header: Vec<String> = lines
            .next()
            .ok_or("the CSV is empty")?
            .split(',')
            .map(csv_cell)
            .collect();
        for required in ["x", "y", "z"] {
            if !header.iter().any(|h| h == required) {
                return Err(format!(
                    "the CSV header needs x,y,z; it has {}",
                    header.join(",")
                ));
            }
        }
        let mut rows = Vec::new();
        let mut columns: [Vec<f64>; INPUT_COUNT] = Default::default();
        for (row_index, line) in lines.enumerate() {
            let cells: Vec<String> = line.split(',').map(csv_cell).collect();
            if cells.len() != header.len() {
                return Err(format!(
                    "row {} has {} cells, the header {}",
                    row_index + 2,
                    cells.len(),
                    header.len()
                ));
            }
            for (slot, name) in INPUTS.iter().enumerate() {
                let value = match header.iter().position(|h| h == name) {
                    Some(c) => cells[c].parse::<f64>().map_err(|_| {
                        format!("row {}: `{}` is not a number", row_index + 2, cells[c])
                    })?,
                    None => 0.0,
                };
                columns[slot].push(value);
            }
            rows.push(cells);
        }
        Ok(Points {
            header,
            rows,
            columns,
        })
    }
}

/// One CSV cell: trimmed, and unquoted when written as `"x"` (spreadsheets
/// quote header cells).
fn csv_cell(cell: &str) -> String {
    let cell = cell.trim();
    cell.strip_prefix('"')
        .and_then(|inner| inner.strip_suffix('"'))
        .unwrap_or(cell)
        .trim()
        .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_follow_the_inputs_order_and_missing_ones_are_zero() {
        let points = Points::parse_csv("z, x ,y,label\n\n3,1,2,a\n-1,0.5,1e9,b\n").unwrap();
        assert_eq!(points.header, ["z", "x", "y", "label"]);
        assert_eq!(points.rows[1], ["-1", "0.5", "1e9", "b"]);
        assert_eq!(points.columns[0], [1.0, 0.5]);
        assert_eq!(points.columns[1], [2.0, 1e9]);
        assert_eq!(points.columns[2], [3.0, -1.0]);
        assert_eq!(points.columns[4], [0.0, 0.0]);
    }

    #[test]
    fn bad_rows_are_named() {
        let error = |text| Points::parse_csv(text).unwrap_err();
        assert!(error("").contains("empty"));
        assert!(error("x,y\n1,2\n").contains("needs x,y,z"));
        assert!(error("x,y,z\n1,2\n").contains("row 2 has 2 cells"));
        assert!(error("x,y,z\n1,2,3\n1,two,3\n").contains("row 3: `two`"));
    }
}
