//! `texl watch FILE.texl -o out.png [render flags]`: `texl render` again on
//! every save of the script, its imports or the scene, for the terminal and
//! for editors that show a PNG. Each run is exactly `texl render` with the
//! same flags, so it prints the same diagnostics or timing line, and a
//! failed render never touches the output file.

use super::render::RenderArgs;
use super::watcher::{SAVE_QUIET, SourceWatcher, scene_files, script_files};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args, Debug)]
pub struct WatchArgs {
    #[command(flatten)]
    pub render: RenderArgs,
}

pub fn run(args: WatchArgs) -> ExitCode {
    let args = args.render;
    let watcher = match SourceWatcher::new() {
        Ok(watcher) => watcher,
        Err(message) => {
            eprintln!("error: {message}");
            return ExitCode::from(2);
        }
    };
    if args.scene.is_none() && args.texture_file.is_none() {
        eprintln!("error: give a FILE.texl or --scene SCENE.toml");
        return ExitCode::from(2);
    }
    loop {
        // The files are found again on every run: an import added or
        // removed changes what is watched.
        let files: Vec<PathBuf> = match (&args.scene, &args.texture_file) {
            (Some(scene), _) => scene_files(scene),
            (None, Some(script)) => script_files(script),
            (None, None) => Vec::new(),
        };
        if let Err(message) = watcher.watch(files.iter().map(PathBuf::as_path)) {
            eprintln!("error: {message}");
            return ExitCode::from(2);
        }
        let _ = super::render::run(args.clone());
        eprintln!(
            "watching {} file{} for changes (Ctrl-C to stop)",
            files.len(),
            if files.len() == 1 { "" } else { "s" }
        );
        if watcher.next_change(SAVE_QUIET).is_none() {
            return ExitCode::SUCCESS;
        }
    }
}
