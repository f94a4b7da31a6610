//! Watching a script, its imports and a scene file for saves, shared by
//! `texl watch` and `texl preview`.
//!
//! Each file's *directory* is watched, not the file: editors that save by
//! writing a temporary file and renaming it over the original (vim, most
//! IDEs) replace the inode, and a watch on the old inode would go quiet.
//! Events are kept when they name one of the watched files, and a burst of
//! them (one save is often several events) is debounced into one change.

use notify::{RecommendedWatcher, RecursiveMode, Watcher};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// How long the files must be quiet after an event before a change is
/// reported: a save's events (truncate, write, rename, attribute change)
/// arrive within a few milliseconds, and the preview's first frame should
/// follow the save well inside its 150 ms goal.
pub const SAVE_QUIET: Duration = Duration::from_millis(15);

/// The watched files, as absolute paths (event paths are absolute).
#[derive(Default)]
struct WatchSet {
    files: BTreeSet<PathBuf>,
    directories: BTreeSet<PathBuf>,
}

/// Watches a changing set of files; [`SourceWatcher::next_change`] blocks
/// until one of them is saved.
pub struct SourceWatcher {
    watcher: Mutex<RecommendedWatcher>,
    set: Arc<Mutex<WatchSet>>,
    events: Mutex<Receiver<PathBuf>>,
}

impl SourceWatcher {
    pub fn new() -> Result<Self, String> {
        let set = Arc::new(Mutex::new(WatchSet::default()));
        let (sender, events): (Sender<PathBuf>, _) = std::sync::mpsc::channel();
        let filter_set = Arc::clone(&set);
        let watcher = notify::recommended_watcher(move |event: notify::Result<notify::Event>| {
            let Ok(event) = event else { return };
            if event.kind.is_access() {
                return;
            }
            let Ok(set) = filter_set.lock() else { return };
            for path in event.paths {
                if set.files.contains(&path) {
                    let _ = sender.send(path);
                }
            }
        })
        .map_err(|error| format!("cannot watch files: {error}"))?;
        Ok(Self {
            watcher: Mutex::new(watcher),
            set,
            events: Mutex::new(events),
        })
    }

    /// Watch exactly `files` from now on (the script and whatever it
    /// imports today, the scene): directories no longer needed are
    /// unwatched, new ones watched.
    pub fn watch<'a>(&self, files: impl IntoIterator<Item = &'a Path>) -> Result<(), String> {
        let files: BTreeSet<PathBuf> = files.into_iter().filter_map(absolute).collect();
        let directories: BTreeSet<PathBuf> = files
            .iter()
            .filter_map(|file| file.parent().map(Path::to_path_buf))
            .collect();
        let mut watcher = self
            .watcher
            .lock()
            .map_err(|_| "the file watcher failed".to_string())?;
        let mut set = self
            .set
            .lock()
            .map_err(|_| "the file watcher failed".to_string())?;
        for gone in set.directories.difference(&directories) {
            let _ = watcher.unwatch(gone);
        }
        let mut first_error = None;
        for added in directories.difference(&set.directories) {
            if let Err(error) = watcher.watch(added, RecursiveMode::NonRecursive) {
                first_error.get_or_insert(format!("cannot watch {}: {error}", added.display()));
            }
        }
        set.files = files;
        set.directories = directories;
        first_error.map_or(Ok(()), Err)
    }

    /// The watched files, absolute.
    #[cfg(test)]
    pub fn files(&self) -> Vec<PathBuf> {
        self.set
            .lock()
            .map(|set| set.files.iter().cloned().collect())
            .unwrap_or_default()
    }

    /// Blocks until a watched file changes and then stays quiet for
    /// `quiet`; the files that changed. `None` when the watcher is gone.
    pub fn next_change(&self, quiet: Duration) -> Option<BTreeSet<PathBuf>> {
        debounce(&*self.events.lock().ok()?, quiet, None)
    }

    /// [`Self::next_change`], giving up after `timeout` with no event.
    #[cfg(test)]
    pub fn next_change_within(
        &self,
        quiet: Duration,
        timeout: Duration,
    ) -> Option<BTreeSet<PathBuf>> {
        debounce(&*self.events.lock().ok()?, quiet, Some(timeout))
    }
}

/// The first event from `events` and every one that follows within `quiet`
/// of the last, as one set: a burst becomes one change. `None` when the
/// channel closes, or nothing arrives within `timeout`.
pub fn debounce<T: Ord>(
    events: &Receiver<T>,
    quiet: Duration,
    timeout: Option<Duration>,
) -> Option<BTreeSet<T>> {
    let first = match timeout {
        None => events.recv().ok()?,
        Some(timeout) => events.recv_timeout(timeout).ok()?,
    };
    let mut burst = BTreeSet::from([first]);
    loop {
        match events.recv_timeout(quiet) {
            Ok(event) => {
                burst.insert(event);
            }
            Err(RecvTimeoutError::Timeout) => return Some(burst),
            Err(RecvTimeoutError::Disconnected) => return Some(burst),
        }
    }
}

/// The files a script reads: itself and every file it imports, as the
/// checker found them (when it fails, those it had read by then). The
/// embedded prelude is not a file.
pub fn script_files(script: &Path) -> Vec<PathBuf> {
    let mut files = vec![script.to_path_buf()];
    let name = script.to_string_lossy().into_owned();
    let Ok(source) = texl::files::read_text_bounded(script, texl::files::InputKind::Script) else {
        return files;
    };
    let read = match texl::check::check_source(&name, &source, &texl::check::FileSystemLoader) {
        Ok(program) => program.files,
        Err(diagnostics) => diagnostics.files,
    };
    for file in read {
        let path = PathBuf::from(&file.name);
        if file.name != texl::syntax::source::PRELUDE_NAME && !files.contains(&path) {
            files.push(path);
        }
    }
    files
}

/// The files a scene reads: itself, and each `.texl` file its materials
/// name with that file's imports. Image and mesh files are not watched.
pub fn scene_files(scene: &Path) -> Vec<PathBuf> {
    let recorder = RecordingFactory::default();
    let _ = texl::render::scene::file::load_scene(scene, &recorder);
    let mut files = vec![scene.to_path_buf()];
    let scripts = recorder.sources.into_inner().unwrap_or_default();
    for script in scripts {
        for file in script_files(&script) {
            if !files.contains(&file) {
                files.push(file);
            }
        }
    }
    files
}

/// The VM's texture factory, noting which `.texl` files a scene asks for
/// (a texture that fails to compile stops the load, so the files after it
/// are found once it is fixed).
#[derive(Default)]
struct RecordingFactory {
    sources: Mutex<Vec<PathBuf>>,
}

impl texl::render::TextureFactory for RecordingFactory {
    fn compile(
        &self,
        request: &texl::render::TextureRequest,
    ) -> Result<Arc<dyn texl::render::shading::SurfaceTexture>, String> {
        if let Ok(mut sources) = self.sources.lock() {
            sources.push(request.source_path.to_path_buf());
        }
        texl::render::texturing::texl::VmTextureFactory::default().compile(request)
    }
}

/// `path` made absolute against the working directory, without resolving
/// symbolic links (so it matches the paths the watcher reports).
fn absolute(path: &Path) -> Option<PathBuf> {
    std::path::absolute(path).ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Instant;

    const LONG: Duration = Duration::from_secs(5);

    #[test]
    fn a_burst_of_events_is_one_change() {
        let (sender, events) = std::sync::mpsc::channel();
        let feeder = std::thread::spawn(move || {
            for index in 0..5 {
                sender.send(index % 2).unwrap();
                std::thread::sleep(Duration::from_millis(5));
            }
            std::thread::sleep(Duration::from_millis(300));
            sender.send(7).unwrap();
        });
        let first = debounce(&events, Duration::from_millis(60), Some(LONG)).unwrap();
        assert_eq!(first, BTreeSet::from([0, 1]));
        let second = debounce(&events, Duration::from_millis(60), Some(LONG)).unwrap();
        assert_eq!(second, BTreeSet::from([7]));
        feeder.join().unwrap();
    }

    #[test]
    fn debounce_waits_for_quiet_after_the_last_event() {
        let (sender, events) = std::sync::mpsc::channel();
        let start = Instant::now();
        let feeder = std::thread::spawn(move || {
            for _ in 0..4 {
                sender.send(()).unwrap();
                std::thread::sleep(Duration::from_millis(30));
            }
            // Still connected while the debounce waits out its quiet.
            std::thread::sleep(Duration::from_millis(300));
        });
        debounce(&events, Duration::from_millis(80), Some(LONG)).unwrap();
        // Four events 30 ms apart, then 80 ms of quiet.
        assert!(start.elapsed() >= Duration::from_millis(170));
        feeder.join().unwrap();
    }

    #[test]
    fn debounce_gives_up_after_its_timeout() {
        let (_sender, events) = std::sync::mpsc::channel::<()>();
        assert!(debounce(&events, SAVE_QUIET, Some(Duration::from_millis(50))).is_none());
    }

    fn temp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("texl-watcher-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// Waits for a change, skipping events left over from setting up.
    fn change_after(watcher: &SourceWatcher, action: impl FnOnce()) -> Option<BTreeSet<PathBuf>> {
        change_within(watcher, action, LONG)
    }

    fn change_within(
        watcher: &SourceWatcher,
        action: impl FnOnce(),
        timeout: Duration,
    ) -> Option<BTreeSet<PathBuf>> {
        while watcher
            .next_change_within(SAVE_QUIET, Duration::from_millis(100))
            .is_some()
        {}
        action();
        watcher.next_change_within(SAVE_QUIET, timeout)
    }

    #[test]
    fn a_save_in_place_is_a_change() {
        let dir = temp_dir("in-place");
        let script = dir.join("a.texl");
        std::fs::write(&script, "one").unwrap();
        let watcher = SourceWatcher::new().unwrap();
        watcher.watch([script.as_path()]).unwrap();
        let changed = change_after(&watcher, || std::fs::write(&script, "two").unwrap());
        assert_eq!(changed, Some(BTreeSet::from([absolute(&script).unwrap()])));
    }

    #[test]
    fn a_save_by_rename_replace_is_a_change_and_the_watch_survives_it() {
        let dir = temp_dir("rename");
        let script = dir.join("a.texl");
        std::fs::write(&script, "one").unwrap();
        let watcher = SourceWatcher::new().unwrap();
        watcher.watch([script.as_path()]).unwrap();
        for round in 0..2 {
            let changed = change_after(&watcher, || {
                let temporary = dir.join(".a.texl.swp");
                std::fs::write(&temporary, format!("round {round}")).unwrap();
                std::fs::rename(&temporary, &script).unwrap();
            });
            assert_eq!(
                changed,
                Some(BTreeSet::from([absolute(&script).unwrap()])),
                "round {round}"
            );
        }
    }

    #[test]
    fn other_files_in_the_directory_are_not_changes() {
        let dir = temp_dir("others");
        let script = dir.join("a.texl");
        std::fs::write(&script, "one").unwrap();
        let watcher = SourceWatcher::new().unwrap();
        watcher.watch([script.as_path()]).unwrap();
        while watcher
            .next_change_within(SAVE_QUIET, Duration::from_millis(100))
            .is_some()
        {}
        std::fs::write(dir.join("unrelated.png"), "x").unwrap();
        assert!(
            watcher
                .next_change_within(SAVE_QUIET, Duration::from_millis(300))
                .is_none()
        );
    }

    #[test]
    fn an_import_added_is_watched_and_one_removed_is_not() {
        let dir = temp_dir("imports");
        let lib_dir = dir.join("lib");
        std::fs::create_dir_all(&lib_dir).unwrap();
        let script = dir.join("a.texl");
        let import = lib_dir.join("b.texl");
        std::fs::write(&script, "one").unwrap();
        std::fs::write(&import, "one").unwrap();
        let watcher = SourceWatcher::new().unwrap();
        watcher.watch([script.as_path()]).unwrap();
        // Added: the import (in another directory) is now a change.
        watcher.watch([script.as_path(), import.as_path()]).unwrap();
        let changed = change_after(&watcher, || std::fs::write(&import, "two").unwrap());
        assert_eq!(changed, Some(BTreeSet::from([absolute(&import).unwrap()])));
        // Removed: saving it is no longer a change.
        watcher.watch([script.as_path()]).unwrap();
        let changed = change_within(
            &watcher,
            || std::fs::write(&import, "three").unwrap(),
            Duration::from_millis(400),
        );
        assert_eq!(changed, None);
        assert_eq!(watcher.files(), vec![absolute(&script).unwrap()]);
    }
}
