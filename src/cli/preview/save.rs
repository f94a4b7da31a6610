//! The save button: the shown frame as PNG and EXR in the script's
//! directory, and the `texl` command line that renders the same image.
//!
//! The request names the file, never the path: a name is a single
//! component of letters, digits, `-`, `_` and `.` (no separators, no
//! leading dot), so a request cannot reach outside the script's directory.

use super::state::{Controls, Frame, View};
use std::path::{Path, PathBuf};

/// Longest file name stem accepted.
const MAX_NAME_CHARS: usize = 64;

/// The stem a request asks for, checked: `Err` says why it is refused.
pub fn checked_stem(requested: &str) -> Result<String, String> {
    let stem = requested
        .trim()
        .trim_end_matches(".png")
        .trim_end_matches(".exr");
    let valid = !stem.is_empty()
        && stem.chars().count() <= MAX_NAME_CHARS
        && !stem.starts_with('.')
        && stem
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
    if valid {
        Ok(stem.to_string())
    } else {
        Err(format!(
            "`{requested}` is not a file name: use up to {MAX_NAME_CHARS} letters, digits, `-`, `_` or `.`, \
             not starting with `.` (images are saved next to the script)"
        ))
    }
}

/// `SCRIPT-preview-N`, the first N whose PNG and EXR do not exist yet.
pub fn generated_stem(script: &Path, directory: &Path) -> String {
    let base = script
        .file_stem()
        .map(|stem| stem.to_string_lossy().into_owned())
        .unwrap_or_else(|| "texl".into());
    let base: String = base
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    (1..)
        .map(|index| format!("{base}-preview-{index}"))
        .find(|stem| {
            !directory.join(format!("{stem}.png")).exists()
                && !directory.join(format!("{stem}.exr")).exists()
        })
        .unwrap_or(base)
}

/// Writes `frame` as `STEM.png` and `STEM.exr` in `directory`.
pub fn save_frame(frame: &Frame, directory: &Path, stem: &str) -> Result<[PathBuf; 2], String> {
    let png = directory.join(format!("{stem}.png"));
    let exr = directory.join(format!("{stem}.exr"));
    for path in [&png, &exr] {
        texl::render::write_image(&frame.image, path).map_err(|error| error.to_string())?;
    }
    Ok([png, exr])
}

/// The command line that renders what `controls` show, writing `output`.
pub fn command_line(
    script: &Path,
    scene: Option<&Path>,
    size: (u32, u32),
    controls: &Controls,
    output: &Path,
) -> String {
    let mut words = vec!["texl".to_string()];
    let sets = controls.parameters.iter().map(|(name, value)| {
        let value = match value {
            serde_json::Value::Array(components) => components
                .iter()
                .map(|c| c.to_string())
                .collect::<Vec<_>>()
                .join(","),
            // A mode's choice is an identifier: no quotes needed.
            serde_json::Value::String(choice) => choice.clone(),
            other => other.to_string(),
        };
        format!("--set {name}={value}")
    });
    match (controls.view, scene) {
        (View::Slice, _) => {
            words.extend(["slice".into(), quoted(script)]);
            if let Some(texture) = &controls.texture {
                words.push(format!("--texture {}", quoted(Path::new(texture))));
            }
            words.push(format!("--size {}x{}", size.0, size.1));
            if controls.time != 0.0 {
                words.push(format!("--time {}", controls.time));
            }
            words.extend(sets);
        }
        (View::Lit, Some(scene)) => {
            words.extend(["render".into(), format!("--scene {}", quoted(scene))]);
            words.push(format!("--size {}x{}", size.0, size.1));
            words.push(format!("--quality {}", controls.quality));
        }
        (View::Lit, None) => {
            words.extend(["render".into(), quoted(script)]);
            words.push(format!("--object {}", controls.object));
            words.push(format!("--size {}x{}", size.0, size.1));
            words.push(format!("--quality {}", controls.quality));
            words.extend(sets);
        }
    }
    words.push(format!("-o {}", quoted(output)));
    words.join(" ")
}

/// What the command line cannot say about `controls` (empty when nothing).
pub fn command_line_caveat(scene: Option<&Path>, controls: &Controls) -> String {
    let mut caveats = Vec::new();
    if controls.view == View::Lit {
        if controls.time != 0.0 {
            caveats.push(format!(
                "texl render renders time 0; this frame is at time {} (texl animate renders others)",
                controls.time
            ));
        }
        if controls.texture.is_some() && scene.is_none() {
            caveats.push("texl render shows the file's last texture".to_string());
        }
        if scene.is_some() && !controls.parameters.is_empty() {
            caveats.push(
                "texl render --scene takes the scene's parameter values; copy these into the scene file"
                    .to_string(),
            );
        }
    }
    caveats.join("; ")
}

/// `path` as one shell word.
fn quoted(path: &Path) -> String {
    let text = path.to_string_lossy();
    if !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "/._-+,:=".contains(c))
    {
        text.into_owned()
    } else {
        format!("'{}'", text.replace('\'', "'\\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    #[test]
    fn a_name_with_a_path_in_it_is_refused() {
        for bad in [
            "../escape",
            "/etc/passwd",
            "a/b",
            "a\\b",
            ".hidden",
            "",
            "..",
            "name with space",
        ] {
            assert!(checked_stem(bad).is_err(), "{bad:?} was accepted");
        }
        assert_eq!(checked_stem("marble-v2.png").unwrap(), "marble-v2");
        assert_eq!(checked_stem("my_render").unwrap(), "my_render");
    }

    #[test]
    fn generated_names_do_not_overwrite() {
        let dir = std::env::temp_dir().join(format!("texl-save-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let script = dir.join("marble.texl");
        assert_eq!(generated_stem(&script, &dir), "marble-preview-1");
        std::fs::write(dir.join("marble-preview-1.exr"), "x").unwrap();
        assert_eq!(generated_stem(&script, &dir), "marble-preview-2");
    }

    #[test]
    fn the_command_line_sets_the_controls() {
        let controls = Controls {
            texture: None,
            object: "cube".into(),
            view: View::Lit,
            quality: "good".into(),
            time: 0.0,
            parameters: BTreeMap::from([
                ("scale".to_string(), serde_json::json!(3.5)),
                ("tint".to_string(), serde_json::json!([1.0, 0.5, 0.0])),
            ]),
        };
        let line = command_line(
            Path::new("examples/marble.texl"),
            None,
            (512, 384),
            &controls,
            Path::new("examples/marble-preview-1.png"),
        );
        assert_eq!(
            line,
            "texl render examples/marble.texl --object cube --size 512x384 --quality good \
             --set scale=3.5 --set tint=1.0,0.5,0.0 -o examples/marble-preview-1.png"
        );
        assert_eq!(command_line_caveat(None, &controls), "");
    }
}
