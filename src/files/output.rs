//! Output paths checked before any work, and written atomically.
//!
//! A temporary is created with `O_CREAT | O_EXCL` under a random name in
//! the target's directory (the `tempfile` crate), so a symbolic link
//! planted under a guessable name is never followed, and renamed over the
//! target only when complete, so a failed or interrupted run never leaves a
//! half-written output under the real name.
//!
//! An existing output that is a symbolic link is refused rather than
//! followed or replaced: writing through it would change a file the user
//! did not name, and replacing it would silently drop the link.

use super::input::{input_that_is, special_file_name};
use super::interrupt::{self, TemporaryKind};
use std::fs::File;
use std::path::{Path, PathBuf};

/// Why an output path cannot be written: the path as the user gave it, and
/// the reason.
#[derive(Debug)]
pub struct OutputError {
    pub path: PathBuf,
    pub failure: OutputFailure,
}

#[derive(Debug)]
pub enum OutputFailure {
    /// The directory the output would go in does not exist.
    MissingDirectory(PathBuf),
    /// The output's parent exists but is not a directory.
    ParentNotADirectory(PathBuf),
    /// No file can be created in the output's directory.
    UnwritableDirectory(PathBuf, std::io::Error),
    /// The output path names an existing directory.
    IsDirectory,
    /// The output path is an existing symbolic link (see the module doc).
    IsSymbolicLink,
    /// The output path is an existing FIFO, device or socket.
    NotRegular(&'static str),
    /// The output path is one of this run's input files (named as read).
    IsAnInput(PathBuf),
    /// The output path is an existing directory that texl did not write.
    ForeignDirectory {
        marker: &'static str,
    },
    /// The output path is an existing file where a directory is written.
    IsAFile,
    Io(std::io::Error),
}

impl std::fmt::Display for OutputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let path = self.path.display();
        match &self.failure {
            OutputFailure::MissingDirectory(directory) => write!(
                f,
                "{path}: the output directory {} does not exist",
                directory.display()
            ),
            OutputFailure::ParentNotADirectory(parent) => {
                write!(f, "{path}: {} is not a directory", parent.display())
            }
            OutputFailure::UnwritableDirectory(directory, error) => write!(
                f,
                "{path}: cannot create a file in {}: {error}",
                directory.display()
            ),
            OutputFailure::IsDirectory => write!(f, "{path}: is a directory, not an output file"),
            OutputFailure::IsSymbolicLink => write!(
                f,
                "{path}: is a symbolic link; texl does not write through or replace links (remove it, or give its target)"
            ),
            OutputFailure::NotRegular(what) => {
                write!(f, "{path}: is {what}; texl replaces only regular files")
            }
            OutputFailure::IsAnInput(input) => write!(
                f,
                "{path}: is an input of this run ({}); writing it would destroy it",
                input.display()
            ),
            OutputFailure::ForeignDirectory { marker } => write!(
                f,
                "{path}: is an existing directory that is not a texl report (it has no {marker}); texl replaces only its own reports — remove it or choose another name"
            ),
            OutputFailure::IsAFile => write!(
                f,
                "{path}: is an existing file; a report is a directory — remove it or choose another name"
            ),
            OutputFailure::Io(error) => write!(f, "{path}: {error}"),
        }
    }
}

impl std::error::Error for OutputError {}

/// The directory an output goes in (`.` for a bare file name).
fn parent_directory(path: &Path) -> PathBuf {
    match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|name| name.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The existing parent directory of `path`, checked writable by creating
/// (and at once deleting) a temporary in it.
fn writable_parent(path: &Path) -> Result<PathBuf, OutputFailure> {
    let directory = parent_directory(path);
    match std::fs::metadata(&directory) {
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => {
            return Err(OutputFailure::MissingDirectory(directory));
        }
        Err(error) => return Err(OutputFailure::UnwritableDirectory(directory, error)),
        Ok(metadata) if !metadata.is_dir() => {
            return Err(OutputFailure::ParentNotADirectory(directory));
        }
        Ok(_) => {}
    }
    tempfile::Builder::new()
        .prefix(".texl-probe.")
        .tempfile_in(&directory)
        .map_err(|error| OutputFailure::UnwritableDirectory(directory.clone(), error))?;
    Ok(directory)
}

/// Checks, before any work, that `path` can become an output file: its
/// directory exists and is writable, and it is not a directory, a symbolic
/// link, a special file or one of the inputs read so far.
pub fn check_output_path(path: &Path) -> Result<(), OutputError> {
    check_output_file(path).map_err(|failure| OutputError {
        path: path.to_path_buf(),
        failure,
    })
}

fn check_output_file(path: &Path) -> Result<(), OutputFailure> {
    match std::fs::symlink_metadata(path) {
        Ok(metadata) => {
            let file_type = metadata.file_type();
            if file_type.is_dir() {
                return Err(OutputFailure::IsDirectory);
            }
            if file_type.is_symlink() {
                return Err(OutputFailure::IsSymbolicLink);
            }
            if !file_type.is_file() {
                return Err(OutputFailure::NotRegular(special_file_name(&file_type)));
            }
            if let Some(input) = input_that_is(path, &metadata) {
                return Err(OutputFailure::IsAnInput(input));
            }
        }
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => {}
        Err(error) => return Err(OutputFailure::Io(error)),
    }
    writable_parent(path).map(|_| ())
}

/// Checks, before any work, that `path` can become an output directory
/// owned by texl: absent, or a directory holding `marker` (a file texl
/// writes into every such directory).
pub fn check_output_directory_path(path: &Path, marker: &'static str) -> Result<(), OutputError> {
    check_output_directory(path, marker).map_err(|failure| OutputError {
        path: path.to_path_buf(),
        failure,
    })
}

fn check_output_directory(path: &Path, marker: &'static str) -> Result<(), OutputFailure> {
    match std::fs::symlink_metadata(path) {
        Ok(metadata) if metadata.file_type().is_symlink() => {
            return Err(OutputFailure::IsSymbolicLink);
        }
        Ok(metadata) if metadata.is_dir() => {
            if !is_owned_directory(path, marker) {
                return Err(OutputFailure::ForeignDirectory { marker });
            }
        }
        Ok(metadata) if metadata.is_file() => return Err(OutputFailure::IsAFile),
        Ok(metadata) => {
            return Err(OutputFailure::NotRegular(special_file_name(
                &metadata.file_type(),
            )));
        }
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => {}
        Err(error) => return Err(OutputFailure::Io(error)),
    }
    writable_parent(path).map(|_| ())
}

fn is_owned_directory(path: &Path, marker: &str) -> bool {
    std::fs::symlink_metadata(path.join(marker)).is_ok_and(|metadata| metadata.is_file())
}

/// A file being written: a temporary beside `path` until [`commit`]
/// renames it over `path`; dropped uncommitted, the temporary is deleted.
///
/// [`commit`]: OutputFile::commit
pub struct OutputFile {
    temporary: Option<tempfile::NamedTempFile>,
    path: PathBuf,
}

impl OutputFile {
    /// Checks `path` ([`check_output_path`]) and creates the temporary.
    pub fn create(path: &Path) -> Result<OutputFile, OutputError> {
        let fail = |failure| OutputError {
            path: path.to_path_buf(),
            failure,
        };
        check_output_file(path).map_err(fail)?;
        let prefix = format!(".{}.", file_name(path));
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(".tmp");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            // As `File::create` would make it: the umask decides.
            builder.permissions(std::fs::Permissions::from_mode(0o666));
        }
        let temporary = builder
            .tempfile_in(parent_directory(path))
            .map_err(|error| fail(OutputFailure::Io(error)))?;
        interrupt::register(temporary.path(), TemporaryKind::File);
        Ok(OutputFile {
            temporary: Some(temporary),
            path: path.to_path_buf(),
        })
    }

    /// The path the user gave (for messages; never the temporary's).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The temporary, to write into.
    pub fn file(&mut self) -> &mut File {
        self.temporary
            .as_mut()
            .expect("an uncommitted output has its temporary")
            .as_file_mut()
    }

    /// An I/O error while writing, named by the user's path.
    pub fn error(&self, error: std::io::Error) -> OutputError {
        OutputError {
            path: self.path.clone(),
            failure: OutputFailure::Io(error),
        }
    }

    /// Renames the finished temporary over the output (atomically: a reader
    /// sees the old file or the new one, never part of either).
    pub fn commit(mut self) -> Result<(), OutputError> {
        let temporary = self
            .temporary
            .take()
            .expect("an uncommitted output has its temporary");
        let temporary_path = temporary.path().to_path_buf();
        let result = check_output_file(&self.path)
            .and_then(|()| {
                temporary
                    .persist(&self.path)
                    .map(drop)
                    .map_err(|error| OutputFailure::Io(error.error))
            })
            .map_err(|failure| OutputError {
                path: self.path.clone(),
                failure,
            });
        interrupt::unregister(&temporary_path);
        result
    }
}

impl Drop for OutputFile {
    fn drop(&mut self) {
        if let Some(temporary) = self.temporary.take() {
            interrupt::unregister(temporary.path());
            // Dropping the NamedTempFile deletes it.
        }
    }
}

/// A directory being written: a fresh temporary directory beside `path`
/// until [`commit`] puts it in place; dropped uncommitted, it is deleted.
/// An existing `path` is replaced only when it holds the marker file.
///
/// [`commit`]: OutputDirectory::commit
pub struct OutputDirectory {
    temporary: Option<tempfile::TempDir>,
    path: PathBuf,
    marker: &'static str,
}

impl OutputDirectory {
    /// Checks `path` ([`check_output_directory_path`]) and creates the
    /// temporary directory, with the marker file already in it.
    pub fn create(path: &Path, marker: &'static str) -> Result<OutputDirectory, OutputError> {
        let fail = |failure| OutputError {
            path: path.to_path_buf(),
            failure,
        };
        check_output_directory(path, marker).map_err(fail)?;
        let temporary = temporary_directory_beside(path).map_err(fail)?;
        interrupt::register(temporary.path(), TemporaryKind::Directory);
        let directory = OutputDirectory {
            temporary: Some(temporary),
            path: path.to_path_buf(),
            marker,
        };
        std::fs::write(directory.contents().join(marker), b"")
            .map_err(|error| fail(OutputFailure::Io(error)))?;
        Ok(directory)
    }

    /// Where to write the contents (the temporary directory).
    pub fn contents(&self) -> &Path {
        self.temporary
            .as_ref()
            .expect("an uncommitted output has its temporary")
            .path()
    }

    /// The path the user gave.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Puts the finished directory at the output path. A previous report
    /// there is moved aside into an empty directory of random name, checked
    /// once more for the marker, and only then deleted.
    pub fn commit(mut self) -> Result<(), OutputError> {
        let fail = |failure| OutputError {
            path: self.path.clone(),
            failure,
        };
        check_output_directory(&self.path, self.marker).map_err(fail)?;
        let temporary = self
            .temporary
            .take()
            .expect("an uncommitted output has its temporary");
        let aside = if self.path.exists() {
            // A directory renames over an empty one; the empty one is made
            // with a random name, so nothing planted is in the way.
            let aside = temporary_directory_beside(&self.path).map_err(fail)?;
            std::fs::rename(&self.path, aside.path())
                .map_err(|error| fail(OutputFailure::Io(error)))?;
            if !is_owned_directory(aside.path(), self.marker) {
                // Swapped for something else since the check: put it back.
                let _ = std::fs::rename(aside.path(), &self.path);
                let _ = aside.keep();
                return Err(fail(OutputFailure::ForeignDirectory {
                    marker: self.marker,
                }));
            }
            Some(aside)
        } else {
            None
        };
        let temporary_path = temporary.path().to_path_buf();
        let placed = std::fs::rename(&temporary_path, &self.path);
        interrupt::unregister(&temporary_path);
        if let Err(error) = placed {
            if let Some(aside) = aside {
                let _ = std::fs::rename(aside.path(), &self.path);
                let _ = aside.keep();
            }
            return Err(fail(OutputFailure::Io(error)));
        }
        let _ = temporary.keep();
        if let Some(aside) = aside {
            // The previous report, checked above.
            let _ = aside.close();
        }
        Ok(())
    }
}

impl Drop for OutputDirectory {
    fn drop(&mut self) {
        if let Some(temporary) = self.temporary.take() {
            interrupt::unregister(temporary.path());
        }
    }
}

fn temporary_directory_beside(path: &Path) -> Result<tempfile::TempDir, OutputFailure> {
    let parent = parent_directory(path);
    let prefix = format!(".{}.", file_name(path));
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".partial");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o777));
    }
    builder.tempdir_in(&parent).map_err(|error| {
        if error.kind() == std::io::ErrorKind::NotFound {
            OutputFailure::MissingDirectory(parent)
        } else {
            OutputFailure::Io(error)
        }
    })
}
