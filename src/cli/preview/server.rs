//! The preview's HTTP side (tiny_http): the routes, the Host check and the
//! event streams. Every route is a fixed name; no part of a request ever
//! becomes a file-system path (saved images get a checked file name in the
//! script's directory).

use super::probe::probe;
use super::save::{checked_stem, command_line, command_line_caveat, generated_stem, save_frame};
use super::session::json_parameter;
use super::state::{Controls, RenderRequest, Shared};
use serde_json::json;
use std::io::{Read, Write};
use std::net::IpAddr;
use std::sync::Arc;
use std::time::Duration;
use texl::render::scene::default_scene::DefaultObject;

const INDEX_HTML: &str = include_str!("page/index.html");
const APP_JS: &str = include_str!("page/app.js");
const STYLE_CSS: &str = include_str!("page/style.css");

/// Largest request body read (controls and save requests are small).
const MAX_BODY_BYTES: u64 = 64 * 1024;
/// Most parameters a control request may set.
const MAX_PARAMETERS: usize = 256;
/// Threads answering requests; event streams get a thread of their own.
const REQUEST_THREADS: usize = 4;
/// An idle event stream gets a comment this often, so a closed page is
/// noticed and its thread ends.
const KEEP_ALIVE: Duration = Duration::from_secs(10);

/// What a request gets.
#[derive(Debug, PartialEq)]
pub enum Reply {
    Body {
        status: u16,
        content_type: &'static str,
        body: Vec<u8>,
    },
    /// `GET /events`: the page's server-sent event stream.
    EventStream,
}

impl Reply {
    fn json(status: u16, value: serde_json::Value) -> Reply {
        Reply::Body {
            status,
            content_type: "application/json",
            body: value.to_string().into_bytes(),
        }
    }

    fn error(status: u16, message: impl Into<String>) -> Reply {
        Reply::json(status, json!({ "error": message.into() }))
    }

    fn text(content_type: &'static str, text: &str) -> Reply {
        Reply::Body {
            status: 200,
            content_type,
            body: text.as_bytes().to_vec(),
        }
    }
}

/// Whether a request with this Host header may be answered: only loopback
/// names and addresses (and the `--listen` address), so a page on another
/// site cannot reach the preview through a rebound DNS name.
pub fn host_is_allowed(host: Option<&str>, extra_hosts: &[String]) -> bool {
    let Some(host) = host else { return false };
    let host = host.trim().to_ascii_lowercase();
    let name = if let Some(rest) = host.strip_prefix('[') {
        match rest.split_once(']') {
            Some((address, port)) if port.is_empty() || port.starts_with(':') => address,
            _ => return false,
        }
    } else {
        match host.rsplit_once(':') {
            Some((name, port)) if port.chars().all(|c| c.is_ascii_digit()) => name,
            Some(_) => return false,
            None => host.as_str(),
        }
    };
    if name == "localhost" || extra_hosts.iter().any(|extra| extra == name) {
        return true;
    }
    name.parse::<IpAddr>().is_ok_and(|ip| ip.is_loopback())
}

/// The reply to one request (`body` read already, at most
/// [`MAX_BODY_BYTES`]).
pub fn route(method: &str, url: &str, host: Option<&str>, body: &[u8], shared: &Shared) -> Reply {
    if !host_is_allowed(host, &shared.extra_hosts) {
        return Reply::error(403, "this preview answers only to localhost");
    }
    let (path, query) = url.split_once('?').unwrap_or((url, ""));
    match (method, path) {
        ("GET", "/") | ("GET", "/index.html") => {
            Reply::text("text/html; charset=utf-8", INDEX_HTML)
        }
        ("GET", "/app.js") => Reply::text("text/javascript; charset=utf-8", APP_JS),
        ("GET", "/style.css") => Reply::text("text/css; charset=utf-8", STYLE_CSS),
        ("GET", "/events") => Reply::EventStream,
        ("GET", "/api/params") => match shared.params_json.lock().ok().and_then(|p| p.clone()) {
            Some(document) => Reply::Body {
                status: 200,
                content_type: "application/json",
                body: document.into_bytes(),
            },
            None => Reply::error(503, "the script has not compiled yet"),
        },
        ("GET", "/api/controls") => match shared.controls.lock() {
            Ok(controls) => Reply::json(200, json!(*controls)),
            Err(_) => Reply::error(500, "internal error"),
        },
        ("POST", "/api/controls") => set_controls(body, shared),
        ("POST", "/api/save") => save(body, shared),
        ("GET", "/api/probe") => {
            let coordinate = |name: &str| {
                query
                    .split('&')
                    .filter_map(|pair| pair.split_once('='))
                    .find(|(key, _)| *key == name)
                    .and_then(|(_, value)| value.parse::<u32>().ok())
            };
            match (coordinate("x"), coordinate("y")) {
                (Some(x), Some(y)) if x < shared.size.0 && y < shared.size.1 => {
                    let (status, body) = probe(shared, x, y);
                    Reply::json(status, body)
                }
                _ => Reply::error(
                    400,
                    format!(
                        "give x and y inside the {}x{} image",
                        shared.size.0, shared.size.1
                    ),
                ),
            }
        }
        (_, "/" | "/index.html" | "/app.js" | "/style.css" | "/events" | "/api/params")
        | (_, "/api/controls" | "/api/save" | "/api/probe") => {
            Reply::error(405, format!("{method} is not allowed on {path}"))
        }
        _ => Reply::error(404, format!("no such page: {path}")),
    }
}

fn set_controls(body: &[u8], shared: &Shared) -> Reply {
    let controls: Controls = match serde_json::from_slice(body) {
        Ok(controls) => controls,
        Err(error) => return Reply::error(400, format!("bad controls: {error}")),
    };
    if DefaultObject::from_name(&controls.object).is_none() {
        return Reply::error(400, format!("no object `{}`", controls.object));
    }
    if !["draft", "good", "best"].contains(&controls.quality.as_str()) {
        return Reply::error(400, format!("no quality preset `{}`", controls.quality));
    }
    if !controls.time.is_finite() {
        return Reply::error(400, "time must be a finite number");
    }
    if let Some(texture) = &controls.texture {
        let known = shared
            .texture_names
            .lock()
            .map(|n| n.clone())
            .unwrap_or_default();
        if !known.contains(texture) {
            return Reply::error(400, format!("the script has no texture `{texture}`"));
        }
    }
    if controls.parameters.len() > MAX_PARAMETERS {
        return Reply::error(400, "too many parameters");
    }
    if let Some((name, _)) = controls
        .parameters
        .iter()
        .find(|(_, value)| json_parameter(value).is_none())
    {
        return Reply::error(
            400,
            format!("parameter `{name}`: not a finite number, boolean or vector"),
        );
    }
    match shared.controls.lock() {
        Ok(mut current) => *current = controls,
        Err(_) => return Reply::error(500, "internal error"),
    }
    shared.requests.send(RenderRequest::ControlsChanged);
    Reply::json(200, json!({ "ok": true }))
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct SaveRequest {
    /// A file name (no directory); empty or absent: a generated one.
    name: Option<String>,
}

fn save(body: &[u8], shared: &Shared) -> Reply {
    let request: SaveRequest = match serde_json::from_slice(body) {
        Ok(request) => request,
        Err(error) => return Reply::error(400, format!("bad save request: {error}")),
    };
    let Some(frame) = shared.last_frame.lock().ok().and_then(|f| f.clone()) else {
        return Reply::error(409, "nothing rendered yet");
    };
    let directory = &shared.script_directory;
    let stem = match request.name.as_deref().map(str::trim) {
        None | Some("") => generated_stem(&shared.script, directory),
        Some(name) => match checked_stem(name) {
            Ok(stem) => stem,
            Err(message) => return Reply::error(400, message),
        },
    };
    match save_frame(&frame, directory, &stem) {
        Ok([png, exr]) => Reply::json(
            200,
            json!({
                "png": png.display().to_string(),
                "exr": exr.display().to_string(),
                "refined": frame.refined,
                "spp": frame.samples_per_pixel,
                "command": command_line(&shared.script, shared.scene.as_deref(), shared.size, &frame.controls, &png),
                "caveat": command_line_caveat(shared.scene.as_deref(), &frame.controls),
            }),
        ),
        Err(message) => Reply::error(500, format!("cannot save: {message}")),
    }
}

/// Answers requests on `server` until it closes (blocks).
pub fn serve(server: Arc<tiny_http::Server>, shared: Arc<Shared>) {
    let workers: Vec<_> = (0..REQUEST_THREADS)
        .map(|_| {
            let server = Arc::clone(&server);
            let shared = Arc::clone(&shared);
            std::thread::spawn(move || {
                while let Ok(request) = server.recv() {
                    handle(request, &shared);
                }
            })
        })
        .collect();
    for worker in workers {
        let _ = worker.join();
    }
}

fn handle(mut request: tiny_http::Request, shared: &Arc<Shared>) {
    let host = request
        .headers()
        .iter()
        .find(|header| header.field.equiv("Host"))
        .map(|header| header.value.as_str().to_string());
    let method = request.method().as_str().to_string();
    let url = request.url().to_string();
    let mut body = Vec::new();
    if method == "POST" {
        let _ = request
            .as_reader()
            .take(MAX_BODY_BYTES + 1)
            .read_to_end(&mut body);
        if body.len() as u64 > MAX_BODY_BYTES {
            let _ = request.respond(response(Reply::error(413, "request body too large")));
            return;
        }
    }
    match route(&method, &url, host.as_deref(), &body, shared) {
        Reply::EventStream => stream_events(request, shared),
        reply => {
            let _ = request.respond(response(reply));
        }
    }
}

fn response(reply: Reply) -> tiny_http::Response<std::io::Cursor<Vec<u8>>> {
    let Reply::Body {
        status,
        content_type,
        body,
    } = reply
    else {
        return tiny_http::Response::from_data(Vec::new()).with_status_code(500);
    };
    let header = |name: &str, value: &str| {
        tiny_http::Header::from_bytes(name.as_bytes(), value.as_bytes())
            .expect("static header names and values are valid")
    };
    tiny_http::Response::from_data(body)
        .with_status_code(status)
        .with_header(header("Content-Type", content_type))
        .with_header(header("Cache-Control", "no-store"))
        .with_header(header("X-Content-Type-Options", "nosniff"))
}

/// Writes the page's events as they come, on a thread of its own, until
/// the page goes away.
fn stream_events(request: tiny_http::Request, shared: &Arc<Shared>) {
    let Some(events) = shared.events.subscribe() else {
        let _ = request.respond(response(Reply::error(503, "too many pages open")));
        return;
    };
    let mut writer = request.into_writer();
    std::thread::spawn(move || {
        let head = "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n";
        if writer
            .write_all(head.as_bytes())
            .and_then(|_| writer.flush())
            .is_err()
        {
            return;
        }
        loop {
            let event = match events.recv_timeout(KEEP_ALIVE) {
                Ok(event) => event,
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => Arc::from(": keep-alive\n\n"),
                Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => return,
            };
            if writer
                .write_all(event.as_bytes())
                .and_then(|_| writer.flush())
                .is_err()
            {
                return;
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::preview::state::{Controls, PageEvents, RenderRequests, View};
    use std::collections::BTreeMap;
    use std::path::PathBuf;
    use std::sync::Mutex;

    fn shared() -> (Shared, std::sync::mpsc::Receiver<RenderRequest>) {
        let (requests, receiver) = RenderRequests::new();
        let directory = std::env::temp_dir().join(format!("texl-server-{}", std::process::id()));
        std::fs::create_dir_all(&directory).unwrap();
        let shared = Shared {
            script: directory.join("a.texl"),
            script_directory: directory,
            scene: None,
            size: (64, 48),
            extra_hosts: Vec::new(),
            controls: Mutex::new(Controls {
                texture: None,
                object: "sphere".into(),
                view: View::Lit,
                quality: "draft".into(),
                time: 0.0,
                parameters: BTreeMap::new(),
            }),
            params_json: Mutex::new(None),
            texture_names: Mutex::new(vec!["a".into()]),
            last_frame: Mutex::new(None),
            probe_target: Mutex::new(None),
            events: PageEvents::default(),
            requests,
        };
        (shared, receiver)
    }

    fn status(reply: &Reply) -> u16 {
        match reply {
            Reply::Body { status, .. } => *status,
            Reply::EventStream => 200,
        }
    }

    fn body(reply: &Reply) -> String {
        match reply {
            Reply::Body { body, .. } => String::from_utf8_lossy(body).into_owned(),
            Reply::EventStream => String::new(),
        }
    }

    const LOCAL: Option<&str> = Some("127.0.0.1:8808");

    #[test]
    fn the_page_and_its_assets_are_served() {
        let (shared, _requests) = shared();
        for (url, kind) in [
            ("/", "text/html"),
            ("/app.js", "text/javascript"),
            ("/style.css", "text/css"),
        ] {
            match route("GET", url, LOCAL, b"", &shared) {
                Reply::Body {
                    status,
                    content_type,
                    ..
                } => {
                    assert_eq!(status, 200, "{url}");
                    assert!(content_type.starts_with(kind), "{url}: {content_type}");
                }
                Reply::EventStream => panic!("{url} is not a stream"),
            }
        }
        assert_eq!(
            route("GET", "/events", LOCAL, b"", &shared),
            Reply::EventStream
        );
    }

    #[test]
    fn only_loopback_hosts_are_answered() {
        for host in [
            "localhost",
            "localhost:8808",
            "127.0.0.1:8808",
            "127.1.2.3",
            "[::1]:8808",
            "[::1]",
            "LOCALHOST:1",
        ] {
            assert!(host_is_allowed(Some(host), &[]), "{host}");
        }
        for host in [
            "evil.example:8808",
            "example.com",
            "192.168.1.5:8808",
            "localhost.evil.example",
            "127.0.0.1.nip.io",
            "[::1]x",
            "localhost:80x",
            "",
        ] {
            assert!(!host_is_allowed(Some(host), &[]), "{host}");
        }
        assert!(!host_is_allowed(None, &[]));
        assert!(host_is_allowed(
            Some("192.168.1.5:8808"),
            &["192.168.1.5".into()]
        ));
        let (shared, _requests) = shared();
        let reply = route("GET", "/", Some("rebound.example:8808"), b"", &shared);
        assert_eq!(status(&reply), 403);
        assert_eq!(status(&route("GET", "/", None, b"", &shared)), 403);
    }

    #[test]
    fn unknown_paths_are_404_and_never_reach_the_file_system() {
        let (shared, _requests) = shared();
        std::fs::write(shared.script_directory.join("secret.txt"), "secret").unwrap();
        for url in [
            "/secret.txt",
            "/../secret.txt",
            "/%2e%2e/secret.txt",
            "/etc/passwd",
            "/a.texl",
            "/page/index.html",
            "//",
        ] {
            let reply = route("GET", url, LOCAL, b"", &shared);
            assert_eq!(status(&reply), 404, "{url}");
            assert!(!body(&reply).contains("secret\""), "{url}");
        }
        assert_eq!(status(&route("DELETE", "/", LOCAL, b"", &shared)), 405);
        assert_eq!(status(&route("GET", "/api/save", LOCAL, b"", &shared)), 405);
    }

    #[test]
    fn params_before_the_first_compile_are_503() {
        let (shared, _requests) = shared();
        assert_eq!(
            status(&route("GET", "/api/params", LOCAL, b"", &shared)),
            503
        );
        *shared.params_json.lock().unwrap() = Some("{\"file\":\"a.texl\",\"textures\":[]}".into());
        let reply = route("GET", "/api/params", LOCAL, b"", &shared);
        assert_eq!(status(&reply), 200);
        assert_eq!(body(&reply), "{\"file\":\"a.texl\",\"textures\":[]}");
    }

    #[test]
    fn controls_are_checked_then_queue_a_render() {
        let (shared, requests) = shared();
        let good = r#"{"texture":null,"object":"cube","view":"slice","quality":"good","time":0.5,"parameters":{"scale":3.0,"tint":[1,0,0],"on":true}}"#;
        let reply = route("POST", "/api/controls", LOCAL, good.as_bytes(), &shared);
        assert_eq!(status(&reply), 200, "{}", body(&reply));
        assert_eq!(requests.try_recv(), Ok(RenderRequest::ControlsChanged));
        assert_eq!(shared.controls.lock().unwrap().object, "cube");
        for bad in [
            r#"{"texture":null,"object":"moon","view":"lit","quality":"good","time":0,"parameters":{}}"#,
            r#"{"texture":null,"object":"cube","view":"lit","quality":"ultra","time":0,"parameters":{}}"#,
            r#"{"texture":"nope","object":"cube","view":"lit","quality":"good","time":0,"parameters":{}}"#,
            // (A string is a mode's choice, checked when the texture binds it.)
            r#"{"texture":null,"object":"cube","view":"lit","quality":"good","time":0,"parameters":{"s":{"x":1}}}"#,
            r#"{"texture":null,"object":"cube","view":"lit","quality":"good","time":0,"parameters":{},"path":"/etc"}"#,
            "not json",
        ] {
            let reply = route("POST", "/api/controls", LOCAL, bad.as_bytes(), &shared);
            assert_eq!(status(&reply), 400, "{bad}");
        }
        assert!(
            requests.try_recv().is_err(),
            "a refused request queued a render"
        );
    }

    #[test]
    fn probe_before_a_lit_frame_is_409_with_a_message_and_checks_its_pixel() {
        let (shared, _requests) = shared();
        let reply = route("GET", "/api/probe?x=3&y=4", LOCAL, b"", &shared);
        assert_eq!(status(&reply), 409);
        let value: serde_json::Value = serde_json::from_str(&body(&reply)).unwrap();
        assert!(value["error"].as_str().unwrap().contains("probe"));
        for url in ["/api/probe", "/api/probe?x=64&y=0", "/api/probe?x=-1&y=2"] {
            assert_eq!(
                status(&route("GET", url, LOCAL, b"", &shared)),
                400,
                "{url}"
            );
        }
    }

    #[test]
    fn save_writes_next_to_the_script_and_refuses_paths() {
        let (shared, _requests) = shared();
        let reply = route("POST", "/api/save", LOCAL, b"{}", &shared);
        assert_eq!(status(&reply), 409);
        *shared.last_frame.lock().unwrap() = Some(crate::cli::preview::state::Frame {
            image: texl::render::Image {
                width: 2,
                height: 1,
                pixels: vec![glam::Vec3::ONE, glam::Vec3::ZERO],
            },
            controls: shared.controls.lock().unwrap().clone(),
            samples_per_pixel: 4,
            refined: true,
        });
        let reply = route(
            "POST",
            "/api/save",
            LOCAL,
            br#"{"name":"../escape"}"#,
            &shared,
        );
        assert_eq!(status(&reply), 400);
        assert!(!shared.script_directory.join("../escape.png").exists());
        let reply = route("POST", "/api/save", LOCAL, br#"{"name":"shot"}"#, &shared);
        assert_eq!(status(&reply), 200, "{}", body(&reply));
        let value: serde_json::Value = serde_json::from_str(&body(&reply)).unwrap();
        let png = PathBuf::from(value["png"].as_str().unwrap());
        assert_eq!(png, shared.script_directory.join("shot.png"));
        assert!(png.is_file() && shared.script_directory.join("shot.exr").is_file());
        assert!(
            value["command"]
                .as_str()
                .unwrap()
                .starts_with("texl render ")
        );
    }
}
