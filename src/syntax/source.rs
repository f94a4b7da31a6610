//! Source files and how imports find them.

use std::path::{Component, Path, PathBuf};

/// Index of a source file in the list the checker builds (and
/// [`crate::check::typed::Program::files`]). `FileId(0)` is the prelude.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FileId(pub u32);

/// A source file: the name diagnostics print, and its text.
#[derive(Clone, Debug, PartialEq)]
pub struct SourceFile {
    pub name: String,
    pub text: String,
}

/// The name under which the embedded prelude appears in diagnostics.
pub const PRELUDE_NAME: &str = "<prelude>";

/// The standard prelude, written in texl (`lang/prelude.texl`).
pub const PRELUDE_SOURCE: &str = include_str!("../../lang/prelude.texl");

/// Finds the text of imported files. The CLI reads the file system; tests
/// use [`MemoryLoader`].
pub trait SourceLoader: Sync {
    /// Load `name` (already resolved relative to the importer by
    /// [`resolve_import`]). `Err` carries a message such as "file not found".
    fn load(&self, name: &str) -> Result<String, String>;
}

/// Reads imports from the file system.
pub struct FileSystemLoader;

impl SourceLoader for FileSystemLoader {
    fn load(&self, name: &str) -> Result<String, String> {
        // A directory, device or FIFO is refused before it is opened (a
        // FIFO would block, a device never end).
        let metadata = std::fs::metadata(name).map_err(|error| error.to_string())?;
        if !metadata.is_file() {
            return Err("not a regular file".to_string());
        }
        let bytes = std::fs::read(name).map_err(|error| error.to_string())?;
        String::from_utf8(bytes).map_err(|_| "the file is not valid UTF-8".to_string())
    }
}

/// Serves imports from a list of (name, text) pairs.
#[derive(Default)]
pub struct MemoryLoader {
    pub files: Vec<(String, String)>,
}

impl MemoryLoader {
    pub fn new() -> MemoryLoader {
        MemoryLoader::default()
    }

    pub fn with(mut self, name: &str, text: &str) -> MemoryLoader {
        self.files.push((name.to_string(), text.to_string()));
        self
    }
}

impl SourceLoader for MemoryLoader {
    fn load(&self, name: &str) -> Result<String, String> {
        self.files
            .iter()
            .find(|(file_name, _)| file_name == name)
            .map(|(_, text)| text.clone())
            .ok_or_else(|| "file not found".to_string())
    }
}

/// The name of `import "path"` written in `importer`: relative to the
/// importer's directory, with `.` and `..` folded lexically, so the same file
/// reached two ways is loaded once.
pub fn resolve_import(importer: &str, path: &str) -> String {
    let joined: PathBuf = if Path::new(path).is_absolute() {
        PathBuf::from(path)
    } else {
        Path::new(importer)
            .parent()
            .unwrap_or(Path::new(""))
            .join(path)
    };
    let mut parts: Vec<Component> = Vec::new();
    for component in joined.components() {
        match component {
            Component::CurDir => {}
            Component::ParentDir => match parts.last() {
                Some(Component::Normal(_)) => {
                    parts.pop();
                }
                _ => parts.push(component),
            },
            other => parts.push(other),
        }
    }
    let folded: PathBuf = parts.iter().collect();
    folded.to_string_lossy().into_owned()
}

#[cfg(test)]
mod tests {
    use super::resolve_import;

    #[test]
    fn imports_resolve_relative_to_the_importer() {
        assert_eq!(resolve_import("a/b/main.texl", "lib.texl"), "a/b/lib.texl");
        assert_eq!(resolve_import("a/b/main.texl", "../lib.texl"), "a/lib.texl");
        assert_eq!(resolve_import("main.texl", "./x/lib.texl"), "x/lib.texl");
        assert_eq!(resolve_import("main.texl", "../lib.texl"), "../lib.texl");
    }
}
