//! Frames rendered by separate tasks (`texl animate --frames A..B` on a
//! render farm, each frame a PNG under its own number) found in one
//! directory, checked complete and all of one size, and joined into the
//! animated GIF (`texl animate --assemble DIR -o out.gif`): the PNGs hold
//! exactly the sRGB bytes the GIF encoder takes, so the GIF is the one a
//! single `texl animate -o out.gif` writes, byte for byte.

use crate::files::{InputKind, ReadError, read_bounded};
use crate::render::studies::animate::{AnimateError, GifWriter};
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Why frames cannot be assembled; each names the directory or file.
#[derive(Debug)]
pub enum AssembleError {
    Directory(PathBuf, std::io::Error),
    NoFrames(PathBuf),
    /// Numbered PNGs with different names before the number.
    SeveralSequences(PathBuf, Vec<String>),
    Missing {
        directory: PathBuf,
        missing: Vec<u32>,
        expected: Range<u32>,
    },
    Read(ReadError),
    Decode(PathBuf, String),
    Size {
        path: PathBuf,
        size: (u32, u32),
        first: PathBuf,
        first_size: (u32, u32),
    },
    Write(AnimateError),
}

/// `3, 5-9, 12`: a sorted list of frame numbers, runs joined.
pub fn frame_list(frames: &[u32]) -> String {
    let mut parts = Vec::new();
    let mut index = 0;
    while index < frames.len() {
        let mut end = index;
        while end + 1 < frames.len() && frames[end + 1] == frames[end] + 1 {
            end += 1;
        }
        parts.push(if end == index {
            frames[index].to_string()
        } else {
            format!("{}-{}", frames[index], frames[end])
        });
        index = end + 1;
    }
    parts.join(", ")
}

impl std::fmt::Display for AssembleError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            AssembleError::Directory(path, error) => {
                write!(f, "cannot list {}: {error}", path.display())
            }
            AssembleError::NoFrames(path) => write!(
                f,
                "{}: no numbered PNG frames (such as flame_0007.png)",
                path.display()
            ),
            AssembleError::SeveralSequences(path, names) => write!(
                f,
                "{}: several frame sequences ({}); give a directory holding one",
                path.display(),
                names.join(", ")
            ),
            AssembleError::Missing {
                directory,
                missing,
                expected,
            } => write!(
                f,
                "{}: missing frame{} {} of {}..{} (render {} again)",
                directory.display(),
                if missing.len() == 1 { "" } else { "s" },
                frame_list(missing),
                expected.start,
                expected.end.saturating_sub(1),
                if missing.len() == 1 { "it" } else { "them" },
            ),
            AssembleError::Read(error) => write!(f, "cannot read {error}"),
            AssembleError::Decode(path, message) => write!(f, "{}: {message}", path.display()),
            AssembleError::Size {
                path,
                size,
                first,
                first_size,
            } => write!(
                f,
                "{}: {}x{}, but {} is {}x{}",
                path.display(),
                size.0,
                size.1,
                first.display(),
                first_size.0,
                first_size.1
            ),
            AssembleError::Write(error) => write!(f, "{error}"),
        }
    }
}

impl std::error::Error for AssembleError {}

/// The numbered PNG frames in `directory`: every `NAME<digits>.png` with
/// one NAME, by frame number.
pub fn find_frames(directory: &Path) -> Result<BTreeMap<u32, PathBuf>, AssembleError> {
    let entries = std::fs::read_dir(directory)
        .map_err(|error| AssembleError::Directory(directory.into(), error))?;
    let mut sequences: BTreeMap<String, BTreeMap<u32, PathBuf>> = BTreeMap::new();
    for entry in entries {
        let entry = entry.map_err(|error| AssembleError::Directory(directory.into(), error))?;
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        let Some(stem) = name
            .strip_suffix(".png")
            .or_else(|| name.strip_suffix(".PNG"))
        else {
            continue;
        };
        let prefix = stem.trim_end_matches(|c: char| c.is_ascii_digit());
        let digits = &stem[prefix.len()..];
        // A temporary of a frame being written starts with a dot and ends
        // in .tmp, so it is never taken for a frame.
        let Ok(number) = digits.parse::<u32>() else {
            continue;
        };
        sequences
            .entry(prefix.to_string())
            .or_default()
            .insert(number, entry.path());
    }
    match sequences.len() {
        0 => Err(AssembleError::NoFrames(directory.into())),
        1 => Ok(sequences.into_values().next().expect("one sequence")),
        _ => Err(AssembleError::SeveralSequences(
            directory.into(),
            sequences
                .keys()
                .map(|name| format!("{name}N.png"))
                .collect(),
        )),
    }
}

/// What [`assemble_gif`] wrote.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Assembled {
    pub frames: Range<u32>,
    pub width: u32,
    pub height: u32,
}

/// Joins the frames of `directory` numbered `expected` (every frame from
/// the lowest to the highest number found, when `None`) into the GIF
/// `output` at `fps`; fails naming every missing frame.
pub fn assemble_gif(
    directory: &Path,
    expected: Option<Range<u32>>,
    fps: f32,
    output: &Path,
) -> Result<Assembled, AssembleError> {
    let found = find_frames(directory)?;
    let expected = expected.unwrap_or_else(|| {
        let first = *found.keys().next().expect("find_frames found one");
        let last = *found.keys().next_back().expect("find_frames found one");
        first..last + 1
    });
    if expected.is_empty() {
        return Err(AssembleError::NoFrames(directory.into()));
    }
    let missing: Vec<u32> = expected
        .clone()
        .filter(|frame| !found.contains_key(frame))
        .collect();
    if !missing.is_empty() {
        return Err(AssembleError::Missing {
            directory: directory.into(),
            missing,
            expected,
        });
    }
    let mut gif = GifWriter::create(output, fps).map_err(AssembleError::Write)?;
    let mut first: Option<(PathBuf, (u32, u32))> = None;
    for frame in expected.clone() {
        let path = &found[&frame];
        let bytes = read_bounded(path, InputKind::Image).map_err(AssembleError::Read)?;
        let decoded = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
            .map_err(|error| AssembleError::Decode(path.clone(), error.to_string()))?
            .into_rgb8();
        let size = decoded.dimensions();
        match &first {
            None => first = Some((path.clone(), size)),
            Some((first_path, first_size)) if *first_size != size => {
                return Err(AssembleError::Size {
                    path: path.clone(),
                    size,
                    first: first_path.clone(),
                    first_size: *first_size,
                });
            }
            Some(_) => {}
        }
        gif.add_srgb8_frame(size.0, size.1, decoded.as_raw())
            .map_err(AssembleError::Write)?;
    }
    gif.finish().map_err(AssembleError::Write)?;
    let (_, (width, height)) = first.expect("at least one frame");
    Ok(Assembled {
        frames: expected,
        width,
        height,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_lists_join_runs() {
        assert_eq!(frame_list(&[3, 5, 6, 7, 8, 9, 12]), "3, 5-9, 12");
        assert_eq!(frame_list(&[0]), "0");
        assert_eq!(frame_list(&[]), "");
    }
}
