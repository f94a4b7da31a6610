//! The one bounded reader for user-named input files.

use std::fs::{File, Metadata};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

const MIB: u64 = 1024 * 1024;

/// What an input file is, which sets how large it may be (README "Limits").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputKind {
    /// A `.texl` script or an import.
    Script,
    /// A scene file (TOML).
    Scene,
    /// A Wavefront OBJ mesh.
    Mesh,
    /// A CSV file of points for `texl eval --points`.
    Points,
    /// An image texture or environment map (PNG, JPEG, EXR, HDR, GIF).
    Image,
    /// A shard of a render (`texl render --shard`, read by `texl merge`).
    Shard,
}

impl InputKind {
    /// The largest file of this kind texl reads, in bytes.
    pub const fn max_bytes(self) -> u64 {
        match self {
            // The language's source limit (SPEC.md §1).
            InputKind::Script => 16 * MIB,
            // Hand-written scenes are kilobytes; 16 MiB leaves room for
            // generated ones with thousands of objects.
            InputKind::Scene => 16 * MIB,
            // About 10 million triangles of text; tobj's own structures cost
            // a small multiple of the file.
            InputKind::Mesh => 512 * MIB,
            // About 10 million rows of x,y,z.
            InputKind::Points => 256 * MIB,
            // The decoded size is bounded separately (the image pixel cap);
            // this bounds only the encoded bytes held while decoding.
            InputKind::Image => 256 * MIB,
            // The film of the largest image (MAX_IMAGE_PIXELS × 16 bytes ×
            // 1.5 for the rows bands share), so one shard can hold it all.
            InputKind::Shard => 1536 * MIB,
        }
    }

    /// The kind in words, for messages.
    pub const fn noun(self) -> &'static str {
        match self {
            InputKind::Script => "script",
            InputKind::Scene => "scene file",
            InputKind::Mesh => "OBJ mesh",
            InputKind::Points => "points file",
            InputKind::Image => "image",
            InputKind::Shard => "shard file",
        }
    }
}

/// Why an input file could not be read: the path as the user gave it, and
/// the reason.
#[derive(Debug)]
pub struct ReadError {
    pub path: PathBuf,
    pub kind: InputKind,
    pub failure: ReadFailure,
}

#[derive(Debug)]
pub enum ReadFailure {
    /// The operating system's reason (not found, permission denied, ...).
    Io(std::io::Error),
    Directory,
    /// A FIFO, device or socket: "a FIFO", "a character device", ...
    NotRegular(&'static str),
    TooLarge {
        bytes: u64,
    },
    NotUtf8 {
        offset: usize,
    },
    /// A `.toml` file where a script was expected: the commonest slip is
    /// `texl render scene.toml`, and lexing TOML as texl gives a screenful
    /// of errors that never say so.
    SceneGivenAsScript,
}

impl ReadError {
    /// The reason alone, without the path (for messages that name the file
    /// elsewhere, such as a diagnostic at an `import`).
    pub fn reason(&self) -> String {
        let noun = self.kind.noun();
        match &self.failure {
            ReadFailure::Io(error) => error.to_string(),
            ReadFailure::Directory => format!("it is a directory, not a {noun}"),
            ReadFailure::NotRegular(what) => {
                format!(
                    "it is {what}, not a regular file (texl reads a {noun} only from a regular file)"
                )
            }
            ReadFailure::TooLarge { bytes } => format!(
                "it is too large for a {noun} ({bytes} bytes; the limit is {})",
                describe_bytes(self.kind.max_bytes())
            ),
            ReadFailure::NotUtf8 { offset } => {
                format!("it is not valid UTF-8 (first bad byte at offset {offset})")
            }
            ReadFailure::SceneGivenAsScript => format!(
                "it is a scene file (.toml), not a {noun}: give scenes with `--scene {}`",
                self.path.display()
            ),
        }
    }

    /// True when the file does not exist (callers that search several places
    /// tell "not found" from "found but unusable").
    pub fn is_not_found(&self) -> bool {
        matches!(&self.failure, ReadFailure::Io(error) if error.kind() == std::io::ErrorKind::NotFound)
    }
}

impl std::fmt::Display for ReadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.reason())
    }
}

impl std::error::Error for ReadError {}

/// `16 MiB`, or the exact byte count when it is not a whole number of MiB.
fn describe_bytes(bytes: u64) -> String {
    if bytes % MIB == 0 {
        format!("{} MiB", bytes / MIB)
    } else {
        format!("{bytes} bytes")
    }
}

/// Reads the whole of `path`, a regular file of at most `kind.max_bytes()`.
///
/// The file type is checked before opening (so a FIFO is never opened) and
/// again on the opened file; the file is opened non-blocking, and read
/// through `take(limit + 1)`, so neither a file that grows nor one swapped
/// for a device after the check is read past the limit.
pub fn read_bounded(path: &Path, kind: InputKind) -> Result<Vec<u8>, ReadError> {
    let fail = |failure| ReadError {
        path: path.to_path_buf(),
        kind,
        failure,
    };
    let limit = kind.max_bytes();
    let metadata = std::fs::metadata(path).map_err(|error| fail(ReadFailure::Io(error)))?;
    check_regular(&metadata, limit).map_err(fail)?;
    if kind == InputKind::Script
        && path
            .extension()
            .is_some_and(|extension| extension == "toml")
    {
        return Err(fail(ReadFailure::SceneGivenAsScript));
    }
    let file = open_without_blocking(path).map_err(|error| fail(ReadFailure::Io(error)))?;
    let opened = file
        .metadata()
        .map_err(|error| fail(ReadFailure::Io(error)))?;
    check_regular(&opened, limit).map_err(fail)?;
    let mut bytes = Vec::with_capacity(opened.len().min(limit) as usize + 1);
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|error| fail(ReadFailure::Io(error)))?;
    if bytes.len() as u64 > limit {
        return Err(fail(ReadFailure::TooLarge {
            bytes: opened.len().max(bytes.len() as u64),
        }));
    }
    remember_input(path, &opened, content_hash(&bytes));
    Ok(bytes)
}

/// Checks, without opening it, that `path` is a regular file within
/// `kind`'s limit (for files another component reads later).
pub fn check_input(path: &Path, kind: InputKind) -> Result<(), ReadError> {
    let fail = |failure| ReadError {
        path: path.to_path_buf(),
        kind,
        failure,
    };
    let metadata = std::fs::metadata(path).map_err(|error| fail(ReadFailure::Io(error)))?;
    check_regular(&metadata, kind.max_bytes()).map_err(fail)
}

/// [`read_bounded`], as UTF-8 text.
pub fn read_text_bounded(path: &Path, kind: InputKind) -> Result<String, ReadError> {
    let bytes = read_bounded(path, kind)?;
    String::from_utf8(bytes).map_err(|error| ReadError {
        path: path.to_path_buf(),
        kind,
        failure: ReadFailure::NotUtf8 {
            offset: error.utf8_error().valid_up_to(),
        },
    })
}

fn check_regular(metadata: &Metadata, limit: u64) -> Result<(), ReadFailure> {
    let file_type = metadata.file_type();
    if file_type.is_dir() {
        return Err(ReadFailure::Directory);
    }
    if !file_type.is_file() {
        return Err(ReadFailure::NotRegular(special_file_name(&file_type)));
    }
    if metadata.len() > limit {
        return Err(ReadFailure::TooLarge {
            bytes: metadata.len(),
        });
    }
    Ok(())
}

/// What a non-regular, non-directory file is, in words.
pub(super) fn special_file_name(file_type: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if file_type.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if file_type.is_char_device() {
            return "a character device";
        }
        if file_type.is_block_device() {
            return "a block device";
        }
        if file_type.is_socket() {
            return "a socket";
        }
    }
    if file_type.is_symlink() {
        return "a symbolic link";
    }
    "not a regular file"
}

fn open_without_blocking(path: &Path) -> std::io::Result<File> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        // Opening a FIFO for reading blocks until a writer appears; with
        // O_NONBLOCK it returns at once (and the file type check refuses it).
        options.custom_flags(libc::O_NONBLOCK);
    }
    options.open(path)
}

/// A file's identity: device and inode where the platform has them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct FileIdentity {
    device: u64,
    inode: u64,
}

impl FileIdentity {
    #[cfg(unix)]
    pub(super) fn of(metadata: &Metadata) -> Option<FileIdentity> {
        use std::os::unix::fs::MetadataExt;
        Some(FileIdentity {
            device: metadata.dev(),
            inode: metadata.ino(),
        })
    }

    #[cfg(not(unix))]
    pub(super) fn of(_metadata: &Metadata) -> Option<FileIdentity> {
        None
    }
}

/// A file this process read through [`read_bounded`].
struct InputRead {
    identity: Option<FileIdentity>,
    canonical: PathBuf,
    /// The path it was read by, for messages.
    given: PathBuf,
    /// [`content_hash`] of the bytes last read.
    hash: u64,
}

/// A file this process read through [`read_bounded`], as [`inputs_read`]
/// lists it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InputRecord {
    /// The path it was first read by.
    pub path: PathBuf,
    /// [`content_hash`] of its bytes when last read.
    pub hash: u64,
}

/// Every file this process has read through [`read_bounded`], in the order
/// first read, with the hash of its contents: what a render depends on
/// besides its settings (a shard's manifest records them).
pub fn inputs_read() -> Vec<InputRecord> {
    INPUTS_READ
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
        .iter()
        .map(|input| InputRecord {
            path: input.given.clone(),
            hash: input.hash,
        })
        .collect()
}

/// A 64-bit fingerprint of bytes, eight at a time (multiply-rotate, then
/// the SplitMix64 finaliser over the length): it tells apart two versions
/// of an input or a damaged file, fast enough to run on every read; it is
/// no defence against a forged collision.
pub fn content_hash(bytes: &[u8]) -> u64 {
    let mut hash = 0xcbf2_9ce4_8422_2325u64;
    let mut words = bytes.chunks_exact(8);
    for word in &mut words {
        let word = u64::from_le_bytes(word.try_into().expect("eight bytes"));
        hash = (hash ^ word)
            .wrapping_mul(0x9e37_79b9_7f4a_7c15)
            .rotate_left(29);
    }
    let mut tail = [0u8; 8];
    tail[..words.remainder().len()].copy_from_slice(words.remainder());
    hash = (hash ^ u64::from_le_bytes(tail)).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    let mut z = hash ^ (bytes.len() as u64).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

static INPUTS_READ: Mutex<Vec<InputRead>> = Mutex::new(Vec::new());

fn remember_input(path: &Path, metadata: &Metadata, hash: u64) {
    let identity = FileIdentity::of(metadata);
    let canonical = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
    let mut inputs = INPUTS_READ
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    match inputs
        .iter_mut()
        .find(|input| input.identity == identity && input.canonical == canonical)
    {
        Some(known) => known.hash = hash,
        None => inputs.push(InputRead {
            identity,
            canonical,
            given: path.to_path_buf(),
            hash,
        }),
    }
}

/// The input this process read that is the same file as `existing` (an
/// existing output path), if any: same device and inode, else the same
/// canonical path.
pub(super) fn input_that_is(existing: &Path, metadata: &Metadata) -> Option<PathBuf> {
    let identity = FileIdentity::of(metadata);
    let canonical = std::fs::canonicalize(existing).ok();
    let inputs = INPUTS_READ
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    inputs
        .iter()
        .find(|input| match (input.identity, identity) {
            // The record must still be that path's file: a script saved by
            // rename-replace since it was read (`texl watch` reads it again
            // each time) freed its inode, which a new output may reuse.
            (Some(known), Some(identity)) => {
                known == identity
                    && std::fs::metadata(&input.given)
                        .ok()
                        .and_then(|now| FileIdentity::of(&now))
                        == Some(known)
            }
            _ => canonical.as_deref() == Some(input.canonical.as_path()),
        })
        .map(|input| input.given.clone())
}
