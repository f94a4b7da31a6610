//! The bounded reader and the atomic writers (`texl::files`): special files
//! refused without blocking, nothing read past a limit, temporaries never
//! opened through a planted link, foreign directories never deleted, and
//! temporaries removed on SIGINT.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use texl::files::{
    InputKind, OutputDirectory, OutputFailure, OutputFile, ReadFailure, check_output_path,
    read_bounded, read_text_bounded,
};

struct Workspace {
    directory: PathBuf,
}

impl Workspace {
    fn new(name: &str) -> Self {
        let directory =
            std::env::temp_dir().join(format!("texl-files-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&directory);
        std::fs::create_dir_all(&directory).unwrap();
        Self { directory }
    }

    fn path(&self, name: &str) -> PathBuf {
        self.directory.join(name)
    }

    fn write(&self, name: &str, bytes: &[u8]) -> PathBuf {
        let path = self.path(name);
        std::fs::write(&path, bytes).unwrap();
        path
    }

    /// Every name in the directory, sorted.
    fn names(&self) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(&self.directory)
            .unwrap()
            .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }
}

impl Drop for Workspace {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.directory);
    }
}

fn make_fifo(path: &Path) {
    let status = Command::new("mkfifo").arg(path).status().unwrap();
    assert!(status.success(), "mkfifo failed");
}

#[test]
fn fifo_input_is_refused_without_blocking() {
    let workspace = Workspace::new("fifo");
    let fifo = workspace.path("pipe.texl");
    make_fifo(&fifo);
    let start = Instant::now();
    let error = read_bounded(&fifo, InputKind::Script).unwrap_err();
    assert!(
        start.elapsed() < Duration::from_secs(5),
        "blocked on the FIFO"
    );
    assert!(
        matches!(error.failure, ReadFailure::NotRegular(_)),
        "{error}"
    );
    let message = error.to_string();
    assert!(
        message.contains("pipe.texl") && message.contains("FIFO"),
        "{message}"
    );
}

#[test]
fn devices_and_directories_are_refused_before_reading() {
    let start = Instant::now();
    let device = read_bounded(Path::new("/dev/zero"), InputKind::Mesh).unwrap_err();
    assert!(start.elapsed() < Duration::from_secs(5));
    assert!(
        device.to_string().contains("/dev/zero") && device.to_string().contains("character device"),
        "{device}"
    );
    let workspace = Workspace::new("directory");
    let directory = read_bounded(&workspace.directory, InputKind::Scene).unwrap_err();
    assert!(matches!(directory.failure, ReadFailure::Directory));
    assert!(
        directory.to_string().contains("is a directory"),
        "{directory}"
    );
    let missing = read_bounded(&workspace.path("missing.obj"), InputKind::Mesh).unwrap_err();
    assert!(missing.is_not_found());
    // The operating system's reason, not a vague "open failed".
    assert!(
        missing.to_string().contains("No such file or directory"),
        "{missing}"
    );
}

#[test]
fn a_file_over_its_limit_is_refused_by_size() {
    let workspace = Workspace::new("limit");
    let limit = InputKind::Script.max_bytes() as usize;
    let at_limit = workspace.write("at_limit.texl", &vec![b' '; limit]);
    assert_eq!(
        read_bounded(&at_limit, InputKind::Script).unwrap().len(),
        limit
    );
    let over = workspace.write("over.texl", &vec![b' '; limit + 1]);
    let error = read_bounded(&over, InputKind::Script).unwrap_err();
    assert!(
        matches!(error.failure, ReadFailure::TooLarge { bytes } if bytes == limit as u64 + 1),
        "{error}"
    );
    assert!(error.to_string().contains("the limit is 16 MiB"), "{error}");
}

#[test]
fn invalid_utf8_names_the_offset() {
    let workspace = Workspace::new("utf8");
    let path = workspace.write("bad.texl", b"abc\xffdef");
    let error = read_text_bounded(&path, InputKind::Script).unwrap_err();
    assert!(
        matches!(error.failure, ReadFailure::NotUtf8 { offset: 3 }),
        "{error}"
    );
}

#[test]
fn planted_symlink_is_not_followed() {
    let workspace = Workspace::new("symlink");
    let victim = workspace.write("victim.txt", b"VICTIM");
    let output = workspace.path("image.png");
    // Plant links under every name the old scheme (`.NAME.PID.tmp`) and any
    // simple variant would use.
    for name in [
        format!(".image.png.{}.tmp", std::process::id()),
        ".image.png.tmp".to_string(),
        "image.png.tmp".to_string(),
    ] {
        std::os::unix::fs::symlink(&victim, workspace.path(&name)).unwrap();
    }
    let mut file = OutputFile::create(&output).unwrap();
    file.file().write_all(b"NEW IMAGE").unwrap();
    file.commit().unwrap();
    assert_eq!(std::fs::read(&victim).unwrap(), b"VICTIM");
    assert_eq!(std::fs::read(&output).unwrap(), b"NEW IMAGE");
    assert!(
        !std::fs::symlink_metadata(&output)
            .unwrap()
            .file_type()
            .is_symlink()
    );
}

#[test]
fn output_onto_an_existing_symlink_is_refused() {
    let workspace = Workspace::new("output-link");
    let victim = workspace.write("victim.txt", b"VICTIM");
    let link = workspace.path("out.png");
    std::os::unix::fs::symlink(&victim, &link).unwrap();
    let error = check_output_path(&link).unwrap_err();
    assert!(
        matches!(error.failure, OutputFailure::IsSymbolicLink),
        "{error}"
    );
    assert!(OutputFile::create(&link).is_err());
    assert_eq!(std::fs::read(&victim).unwrap(), b"VICTIM");
}

#[test]
fn an_uncommitted_output_leaves_no_temporary_and_the_old_file() {
    let workspace = Workspace::new("uncommitted");
    let output = workspace.write("out.png", b"GOOD");
    {
        let mut file = OutputFile::create(&output).unwrap();
        file.file().write_all(b"HALF").unwrap();
        // Dropped: a failed write.
    }
    assert_eq!(std::fs::read(&output).unwrap(), b"GOOD");
    assert_eq!(workspace.names(), vec!["out.png".to_string()]);
}

#[test]
fn output_equal_to_an_input_is_refused_whatever_path_reaches_it() {
    let workspace = Workspace::new("input");
    let input = workspace.write("scene.png", b"INPUT");
    read_bounded(&input, InputKind::Image).unwrap();
    let hard_link = workspace.path("other-name.png");
    std::fs::hard_link(&input, &hard_link).unwrap();
    let dotted = workspace.directory.join(".").join("scene.png");
    for path in [&input, &hard_link, &dotted] {
        let error = check_output_path(path).unwrap_err();
        assert!(
            matches!(error.failure, OutputFailure::IsAnInput(_)),
            "{path:?}: {error}"
        );
    }
}

#[test]
fn missing_or_unwritable_output_directory_is_refused() {
    let workspace = Workspace::new("missing-directory");
    let error = check_output_path(&workspace.path("no/such/dir/x.png")).unwrap_err();
    assert!(
        matches!(error.failure, OutputFailure::MissingDirectory(_)),
        "{error}"
    );
    assert!(error.to_string().contains("does not exist"), "{error}");
    let directory = check_output_path(&workspace.directory).unwrap_err();
    assert!(matches!(directory.failure, OutputFailure::IsDirectory));
}

#[test]
fn output_directory_never_replaces_a_foreign_directory() {
    let workspace = Workspace::new("foreign");
    let precious = workspace.path("precious");
    std::fs::create_dir_all(precious.join("sub")).unwrap();
    std::fs::write(precious.join("thesis.txt"), b"thesis").unwrap();
    let error = OutputDirectory::create(&precious, ".marker").err().unwrap();
    assert!(
        matches!(error.failure, OutputFailure::ForeignDirectory { .. }),
        "{error}"
    );
    assert_eq!(
        std::fs::read(precious.join("thesis.txt")).unwrap(),
        b"thesis"
    );
    let file = workspace.write("file.png", b"IMAGE");
    let error = OutputDirectory::create(&file, ".marker").err().unwrap();
    assert!(matches!(error.failure, OutputFailure::IsAFile), "{error}");
    assert_eq!(std::fs::read(&file).unwrap(), b"IMAGE");
    // Nothing hidden left beside them.
    assert_eq!(workspace.names(), vec!["file.png", "precious"]);
}

#[test]
fn output_directory_replaces_its_own_previous_output() {
    let workspace = Workspace::new("replace");
    let report = workspace.path("report");
    for round in ["first", "second"] {
        let output = OutputDirectory::create(&report, ".marker").unwrap();
        std::fs::write(output.contents().join("report.md"), round).unwrap();
        if round == "first" {
            std::fs::write(output.contents().join("only-first.md"), round).unwrap();
        }
        output.commit().unwrap();
        assert_eq!(
            std::fs::read_to_string(report.join("report.md")).unwrap(),
            round
        );
    }
    assert!(!report.join("only-first.md").exists());
    assert!(report.join(".marker").is_file());
    assert_eq!(workspace.names(), vec!["report"]);
}

/// The child half of `sigint_removes_the_temporary`: creates a pending
/// output, says where its temporary is, and waits to be interrupted.
#[test]
fn interrupted_child_holds_a_temporary() {
    let Ok(directory) = std::env::var("TEXL_FILES_INTERRUPT_CHILD") else {
        return; // Only meaningful when run by the test below.
    };
    texl::files::remove_temporaries_on_interrupt().unwrap();
    let mut file = OutputFile::create(&Path::new(&directory).join("image.png")).unwrap();
    file.file().write_all(b"PARTIAL").unwrap();
    println!("ready");
    std::io::stdout().flush().unwrap();
    std::thread::sleep(Duration::from_secs(60));
    panic!("not interrupted");
}

#[test]
fn sigint_removes_the_temporary() {
    use std::io::BufRead;
    for (signal, expected_code) in [("-INT", 130), ("-TERM", 143)] {
        let workspace = Workspace::new(&format!("interrupt{signal}"));
        let mut child = Command::new(std::env::current_exe().unwrap())
            .args([
                "--exact",
                "interrupted_child_holds_a_temporary",
                "--nocapture",
                "--test-threads=1",
            ])
            .env("TEXL_FILES_INTERRUPT_CHILD", &workspace.directory)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let stdout = child.stdout.take().unwrap();
        let mut lines = std::io::BufReader::new(stdout).lines();
        let ready = lines.find(|line| line.as_ref().is_ok_and(|l| l.contains("ready")));
        assert!(ready.is_some(), "the child never became ready");
        let pending: Vec<String> = workspace.names();
        assert_eq!(pending.len(), 1, "{pending:?}");
        assert!(pending[0].starts_with(".image.png."), "{pending:?}");
        let status = Command::new("kill")
            .args([signal, &child.id().to_string()])
            .status()
            .unwrap();
        assert!(status.success());
        let exit = child.wait().unwrap();
        assert_eq!(exit.code(), Some(expected_code), "{signal}: {exit:?}");
        assert!(
            workspace.names().is_empty(),
            "{signal} left {:?}",
            workspace.names()
        );
    }
}

/// `texl watch` reads its script again after every save: an input replaced
/// by rename since it was read no longer holds its old inode, so an output
/// that now has that inode (reused by the file system, or here a link
/// made before the save) is not that input.
#[test]
fn an_input_replaced_by_rename_no_longer_refuses_its_old_inode() {
    let workspace = Workspace::new("replaced-input");
    let script = workspace.write("watched.texl", b"texture t() -> float { 1.0 }\n");
    read_bounded(&script, InputKind::Script).unwrap();
    let old_inode = workspace.path("old.png");
    std::fs::hard_link(&script, &old_inode).unwrap();
    assert!(check_output_path(&old_inode).is_err(), "still the input");
    let saved = workspace.write("watched.texl.new", b"texture t() -> float { 2.0 }\n");
    std::fs::rename(&saved, &script).unwrap();
    check_output_path(&old_inode).unwrap();
}
