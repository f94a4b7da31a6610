//! Reading a Wavefront OBJ file: through the bounded reader, parsed by tobj
//! from memory (material libraries are not opened: the scene assigns
//! materials), with tobj's errors placed on the OBJ line they are about.
//! Face indices are checked here before tobj sees them: tobj turns an index
//! outside the file into an offset that overflows (a panic with overflow
//! checks, a wrong texture coordinate or normal without them).

use crate::files::{InputKind, read_bounded};
use std::path::Path;

/// Why an OBJ file could not be read: the reason, and the OBJ line it is
/// about when known (1-based).
pub(super) struct ObjReadError {
    pub line: Option<usize>,
    pub message: String,
}

/// The models of the OBJ file at `path`, triangulated with one index per
/// vertex.
pub(super) fn load_obj_models(path: &Path) -> Result<Vec<tobj::Model>, ObjReadError> {
    let bytes = read_bounded(path, InputKind::Mesh).map_err(|error| ObjReadError {
        line: None,
        message: error.reason(),
    })?;
    check_face_indices(&String::from_utf8_lossy(&bytes))?;
    let load_options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let no_materials = |_: &Path| -> tobj::MTLLoadResult { Err(tobj::LoadError::OpenFileFailed) };
    let (models, _materials) =
        tobj::load_obj_buf(&mut bytes.as_slice(), &load_options, no_materials).map_err(
            |error| {
                let text = String::from_utf8_lossy(&bytes);
                let line = line_of_error(&text, &error);
                ObjReadError {
                    message: match line {
                        Some(number) => format!(
                            "{error}: `{}`",
                            text.lines().nth(number - 1).unwrap_or("").trim()
                        ),
                        None => error.to_string(),
                    },
                    line,
                }
            },
        )?;
    Ok(models)
}

/// Every index of every `f` and `l` statement names an existing vertex,
/// texture coordinate or normal: a positive one within the whole file, a
/// negative (relative) one within those read before its line; 0 is never an
/// index. A corner tobj cannot parse is left for tobj to report.
fn check_face_indices(text: &str) -> Result<(), ObjReadError> {
    const KINDS: [(&str, &str); 3] = [
        ("v", "vertex"),
        ("vt", "texture-coordinate"),
        ("vn", "normal"),
    ];
    let statements = || {
        text.lines().enumerate().filter_map(|(index, line)| {
            let mut words = line.split_whitespace();
            words
                .next()
                .map(|keyword| (index + 1, line, keyword, words))
        })
    };
    let mut totals = [0usize; 3];
    for (_, _, keyword, _) in statements() {
        if let Some(slot) = KINDS.iter().position(|(name, _)| *name == keyword) {
            totals[slot] += 1;
        }
    }
    let mut so_far = [0usize; 3];
    for (number, line, keyword, words) in statements() {
        if let Some(slot) = KINDS.iter().position(|(name, _)| *name == keyword) {
            so_far[slot] += 1;
            continue;
        }
        if keyword != "f" && keyword != "l" {
            continue;
        }
        for corner in words {
            for (slot, part) in corner.split('/').take(KINDS.len()).enumerate() {
                let Ok(index) = part.parse::<i64>() else {
                    continue;
                };
                let (name, kind) = KINDS[slot];
                let problem = if index == 0 {
                    format!("{kind} index 0 (OBJ indices start at 1)")
                } else if index < 0 && index.unsigned_abs() > so_far[slot] as u64 {
                    format!(
                        "{kind} index {index} is out of range: {} `{name}` line(s) precede it",
                        so_far[slot]
                    )
                } else if index > 0 && index as u64 > totals[slot] as u64 {
                    format!(
                        "{kind} index {index} is out of range: the file has {} `{name}` line(s)",
                        totals[slot]
                    )
                } else {
                    continue;
                };
                return Err(ObjReadError {
                    line: Some(number),
                    message: format!("{problem}: `{}`", line.trim()),
                });
            }
        }
    }
    Ok(())
}

/// The first line (1-based) that tobj's `error` is about, found by tobj's
/// own rules for the statements it checks: `v` needs three numbers, `vt`
/// two, `vn` three; a face index is a non-zero integer within the vertices
/// (relative to those read so far when negative; absolute ones are checked
/// against the whole file, as tobj does).
fn line_of_error(text: &str, error: &tobj::LoadError) -> Option<usize> {
    use tobj::LoadError;
    let floats_ok = |words: &[&str], count: usize| {
        words.len() > count && words[1..=count].iter().all(|w| w.parse::<f32>().is_ok())
    };
    let statements = || {
        text.lines().enumerate().filter_map(|(index, line)| {
            let words: Vec<&str> = line.split_whitespace().collect();
            (!words.is_empty()).then_some((index + 1, words))
        })
    };
    let count = |keyword: &str| statements().filter(|(_, w)| w[0] == keyword).count();
    let (total_positions, total_uvs, total_normals) = (count("v"), count("vt"), count("vn"));
    let (mut positions, mut uvs, mut normals) = (0usize, 0usize, 0usize);
    for (number, words) in statements() {
        match words[0] {
            "v" => {
                positions += 1;
                if !floats_ok(&words, 3) && matches!(error, LoadError::PositionParseError) {
                    return Some(number);
                }
            }
            "vt" => {
                uvs += 1;
                if !floats_ok(&words, 2) && matches!(error, LoadError::TexcoordParseError) {
                    return Some(number);
                }
            }
            "vn" => {
                normals += 1;
                if !floats_ok(&words, 3) && matches!(error, LoadError::NormalParseError) {
                    return Some(number);
                }
            }
            "f" => {
                for corner in &words[1..] {
                    let mut parts = corner.split('/');
                    let checks = [
                        (parts.next(), positions, total_positions, 0),
                        (parts.next(), uvs, total_uvs, 1),
                        (parts.next(), normals, total_normals, 2),
                    ];
                    for (part, so_far, total, slot) in checks {
                        let Some(part) = part.filter(|p| !p.is_empty()) else {
                            continue;
                        };
                        let in_bounds = match part.parse::<i64>() {
                            Err(_) | Ok(0) => {
                                if matches!(error, LoadError::FaceParseError) {
                                    return Some(number);
                                }
                                continue;
                            }
                            Ok(index) if index < 0 => index.unsigned_abs() as usize <= so_far,
                            Ok(index) => index as usize <= total,
                        };
                        let this_error = match slot {
                            0 => LoadError::FaceVertexOutOfBounds,
                            1 => LoadError::FaceTexCoordOutOfBounds,
                            _ => LoadError::FaceNormalOutOfBounds,
                        };
                        if !in_bounds
                            && (*error == this_error || matches!(error, LoadError::FaceParseError))
                        {
                            return Some(number);
                        }
                    }
                }
            }
            _ => {}
        }
    }
    None
}
