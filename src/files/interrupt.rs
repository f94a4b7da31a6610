//! Temporaries still being written, deleted when the process is interrupted.
//!
//! A temporary is registered from its creation until it is renamed into
//! place or dropped. The CLI calls [`remove_temporaries_on_interrupt`] once:
//! SIGINT or SIGTERM then deletes every registered temporary and exits with
//! the shell's code for that signal (128 + signal: 130, 143).

use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum TemporaryKind {
    File,
    Directory,
}

static PENDING: Mutex<Vec<(PathBuf, TemporaryKind)>> = Mutex::new(Vec::new());

fn pending() -> std::sync::MutexGuard<'static, Vec<(PathBuf, TemporaryKind)>> {
    PENDING
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

pub(super) fn register(path: &Path, kind: TemporaryKind) {
    pending().push((path.to_path_buf(), kind));
}

pub(super) fn unregister(path: &Path) {
    pending().retain(|(pending_path, _)| pending_path != path);
}

/// Deletes every registered temporary. The lock stays held, so no
/// temporary is registered or renamed into place while the process exits.
fn remove_all_and_exit(signal: i32) -> ! {
    let pending = pending();
    for (path, kind) in pending.iter() {
        let _ = match kind {
            TemporaryKind::File => std::fs::remove_file(path),
            TemporaryKind::Directory => std::fs::remove_dir_all(path),
        };
    }
    std::process::exit(128 + signal)
}

/// Installs the SIGINT/SIGTERM handling described in the module doc (once;
/// later calls do nothing). The signals are received on a thread of their
/// own, so deleting files and taking the lock are safe there.
pub fn remove_temporaries_on_interrupt() -> std::io::Result<()> {
    static INSTALLED: OnceLock<()> = OnceLock::new();
    if INSTALLED.get().is_some() {
        return Ok(());
    }
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])?;
        std::thread::Builder::new()
            .name("texl-interrupt".to_string())
            .spawn(move || {
                if let Some(signal) = signals.forever().next() {
                    remove_all_and_exit(signal);
                }
            })?;
    }
    let _ = INSTALLED.set(());
    Ok(())
}
