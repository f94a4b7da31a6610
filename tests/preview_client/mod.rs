//! A `texl preview` process for the preview tests and the latency harness,
//! and a minimal HTTP/1.1 client for it (plain requests and the
//! server-sent event stream), over std's TcpStream.
#![allow(dead_code)]

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// How long a test waits for a frame or a file before failing.
pub const WAIT: Duration = Duration::from_secs(120);

/// The test texture both preview suites edit: as first written, edited,
/// and broken at line 3.
pub const STRIPES: &str = "// a test texture\n\
texture stripes(frequency: float = 2.0, tint: color = rgb(1.0, 0.5, 0.2)) -> color {\n\
    tint * (0.5 + 0.5 * sin(frequency * P.x * 6.0))\n\
}\n";

pub const STRIPES_EDITED: &str = "// a test texture, edited\n\
texture stripes(frequency: float = 2.0, tint: color = rgb(1.0, 0.5, 0.2)) -> color {\n\
    tint * (0.5 + 0.5 * cos(frequency * P.y * 9.0))\n\
}\n";

/// Line 3 calls an unknown function.
pub const STRIPES_BROKEN: &str = "// a test texture, broken\n\
texture stripes(frequency: float = 2.0, tint: color = rgb(1.0, 0.5, 0.2)) -> color {\n\
    tint * (0.5 + 0.5 * sine(frequency * P.y * 9.0))\n\
}\n";

pub struct Preview {
    child: Child,
    /// `127.0.0.1:PORT`
    pub address: String,
}

impl Preview {
    /// Starts `texl preview SCRIPT --port 0 EXTRA…` in `directory` and
    /// waits for the URL it prints.
    pub fn start(directory: &Path, script: &str, extra: &[&str]) -> Preview {
        let mut child = Command::new(env!("CARGO_BIN_EXE_texl"))
            .current_dir(directory)
            .args(["preview", script, "--port", "0"])
            .args(extra)
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("texl preview starts");
        let stdout = child.stdout.take().expect("stdout is piped");
        let mut line = String::new();
        BufReader::new(stdout)
            .read_line(&mut line)
            .expect("texl preview prints its URL");
        let address = line
            .split("http://")
            .nth(1)
            .and_then(|rest| rest.split('/').next())
            .unwrap_or_else(|| panic!("no URL in {line:?}"))
            .to_string();
        Preview { child, address }
    }

    pub fn url(&self) -> String {
        format!("http://{}/", self.address)
    }

    /// `(status, body)` of a request with `Host: localhost`.
    pub fn request(&self, method: &str, path: &str, body: &str) -> (u16, String) {
        self.request_with_host(method, path, body, "localhost")
    }

    pub fn request_with_host(
        &self,
        method: &str,
        path: &str,
        body: &str,
        host: &str,
    ) -> (u16, String) {
        let mut stream = TcpStream::connect(&self.address).expect("the preview accepts");
        stream
            .set_read_timeout(Some(Duration::from_secs(30)))
            .unwrap();
        write!(
            stream,
            "{method} {path} HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\n\
             Content-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
            body.len()
        )
        .unwrap();
        let mut response = Vec::new();
        let _ = stream.read_to_end(&mut response);
        let text = String::from_utf8_lossy(&response).into_owned();
        let status = text
            .split(' ')
            .nth(1)
            .and_then(|code| code.parse().ok())
            .unwrap_or_else(|| panic!("no status in {text:?}"));
        let body = text
            .split_once("\r\n\r\n")
            .map(|(_, body)| body.to_string())
            .unwrap_or_default();
        (status, body)
    }

    /// The page's event stream.
    pub fn events(&self) -> EventStream {
        let stream = TcpStream::connect(&self.address).expect("the preview accepts");
        let mut writer = stream.try_clone().unwrap();
        write!(
            writer,
            "GET /events HTTP/1.1\r\nHost: localhost\r\nAccept: text/event-stream\r\n\r\n"
        )
        .unwrap();
        let mut reader = BufReader::new(stream);
        let mut line = String::new();
        reader.read_line(&mut line).unwrap();
        assert!(line.contains(" 200 "), "event stream answered {line:?}");
        loop {
            line.clear();
            reader.read_line(&mut line).unwrap();
            if line.trim().is_empty() {
                break;
            }
        }
        EventStream { reader }
    }
}

impl Drop for Preview {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

pub struct EventStream {
    reader: BufReader<TcpStream>,
}

/// One server-sent event.
#[derive(Debug, Clone)]
pub struct Event {
    pub name: String,
    pub data: serde_json::Value,
}

impl EventStream {
    /// The next event (keep-alive comments skipped), or `None` after
    /// `timeout`.
    pub fn next(&mut self, timeout: Duration) -> Option<Event> {
        let deadline = Instant::now() + timeout;
        let mut name = String::new();
        let mut data = String::new();
        let mut line = String::new();
        loop {
            let left = deadline.checked_duration_since(Instant::now())?;
            self.reader
                .get_ref()
                .set_read_timeout(Some(left.max(Duration::from_millis(1))))
                .unwrap();
            line.clear();
            match self.reader.read_line(&mut line) {
                Ok(0) => return None,
                Ok(_) => {}
                Err(_) => return None,
            }
            let text = line.trim_end_matches(['\r', '\n']);
            if let Some(value) = text.strip_prefix("event: ") {
                name = value.to_string();
            } else if let Some(value) = text.strip_prefix("data: ") {
                data.push_str(value);
            } else if text.is_empty() && !name.is_empty() {
                let data = serde_json::from_str(&data).expect("event data is JSON");
                return Some(Event { name, data });
            }
        }
    }

    /// The next event named `name`, skipping others.
    pub fn next_named(&mut self, name: &str, timeout: Duration) -> Option<Event> {
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.checked_duration_since(Instant::now())?;
            let event = self.next(left)?;
            if event.name == name {
                return Some(event);
            }
        }
    }

    /// The next refined (last-pass) frame.
    pub fn next_refined_frame(&mut self, timeout: Duration) -> Option<Event> {
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.checked_duration_since(Instant::now())?;
            let event = self.next_named("frame", left)?;
            if event.data["refined"] == true {
                return Some(event);
            }
        }
    }
}

/// A fresh directory under the target directory for one test.
pub fn scratch_directory(name: &str) -> PathBuf {
    let directory = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("preview-{name}"));
    let _ = std::fs::remove_dir_all(&directory);
    std::fs::create_dir_all(&directory).unwrap();
    directory
}

/// Replaces `path`'s contents the way many editors save: a temporary file
/// renamed over it.
pub fn save_by_rename(path: &Path, text: &str) {
    let temporary = path.with_extension("texl.tmp");
    std::fs::write(&temporary, text).unwrap();
    std::fs::rename(&temporary, path).unwrap();
}
