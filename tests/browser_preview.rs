//! `texl preview` in a real browser: Debian's headless `chromium`, driven
//! over the DevTools protocol. It runs only with `TEXL_BROWSER_TEST=1`
//! (`.ci/run` sets it after installing chromium) and then fails if
//! chromium is missing; screenshots go to `target/browser-test/`.

mod preview_client;

use base64::Engine;
use preview_client::{
    Preview, STRIPES, STRIPES_BROKEN, STRIPES_EDITED, WAIT, save_by_rename, scratch_directory,
};
use serde_json::{Value, json};
use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Headless chromium and one DevTools connection to its page.
struct Browser {
    _chromium: KillOnDrop,
    socket: tungstenite::WebSocket<TcpStream>,
    next_id: u64,
    _profile: PathBuf,
}

impl Browser {
    fn start() -> Browser {
        let profile = scratch_directory("browser-profile");
        // Killed on drop, also when starting fails below.
        let child = KillOnDrop(
            Command::new("chromium")
                .args([
                    "--headless=new",
                    "--no-sandbox",
                    "--disable-gpu",
                    "--no-first-run",
                    "--window-size=1280,900",
                    "--remote-debugging-port=0",
                ])
                .arg(format!("--user-data-dir={}", profile.display()))
                .arg("about:blank")
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .expect("TEXL_BROWSER_TEST=1 needs Debian's chromium (apt-get install chromium)"),
        );
        // Chromium writes its DevTools port here once it listens.
        let port_file = profile.join("DevToolsActivePort");
        let deadline = Instant::now() + WAIT;
        let port = loop {
            if let Ok(text) = std::fs::read_to_string(&port_file)
                && let Some(port) = text
                    .lines()
                    .next()
                    .and_then(|l| l.trim().parse::<u16>().ok())
            {
                break port;
            }
            assert!(Instant::now() < deadline, "chromium never opened DevTools");
            std::thread::sleep(Duration::from_millis(100));
        };
        let targets = loop {
            let list = http_get(port, "/json/list");
            let targets: Value = serde_json::from_str(&list).unwrap_or(Value::Null);
            if targets
                .as_array()
                .is_some_and(|t| t.iter().any(|t| t["type"] == "page"))
            {
                break targets;
            }
            assert!(Instant::now() < deadline, "chromium has no page: {list}");
            std::thread::sleep(Duration::from_millis(100));
        };
        let page = targets
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["type"] == "page")
            .unwrap();
        let url = page["webSocketDebuggerUrl"].as_str().unwrap();
        let stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
        let (socket, _) = tungstenite::client(url, stream).expect("DevTools WebSocket");
        Browser {
            _chromium: child,
            socket,
            next_id: 1,
            _profile: profile,
        }
    }

    /// One DevTools command; its result (events in between are skipped).
    fn call(&mut self, method: &str, params: Value) -> Value {
        let id = self.next_id;
        self.next_id += 1;
        let message = json!({ "id": id, "method": method, "params": params }).to_string();
        self.socket
            .send(tungstenite::Message::text(message))
            .unwrap();
        loop {
            let reply = self.socket.read().expect("DevTools answers");
            let Ok(text) = reply.to_text() else { continue };
            let value: Value = serde_json::from_str(text).unwrap_or(Value::Null);
            if value["id"] == id {
                assert!(value["error"].is_null(), "{method}: {value}");
                return value["result"].clone();
            }
        }
    }

    /// A JavaScript expression's value in the page.
    fn evaluate(&mut self, expression: &str) -> Value {
        let result = self.call(
            "Runtime.evaluate",
            json!({ "expression": expression, "returnByValue": true, "awaitPromise": true }),
        );
        assert!(
            result["exceptionDetails"].is_null(),
            "{expression}: {result}"
        );
        result["result"]["value"].clone()
    }

    /// Waits until `expression` is true in the page (an exception, as
    /// while the page is still loading, counts as not yet).
    fn wait_for(&mut self, what: &str, expression: &str) {
        let deadline = Instant::now() + WAIT;
        loop {
            let result = self.call(
                "Runtime.evaluate",
                json!({ "expression": expression, "returnByValue": true }),
            );
            if result["result"]["value"] == Value::Bool(true) {
                return;
            }
            assert!(Instant::now() < deadline, "timed out waiting for {what}");
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    fn screenshot(&mut self, name: &str) {
        let shot = self.call("Page.captureScreenshot", json!({ "format": "png" }));
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(shot["data"].as_str().unwrap())
            .unwrap();
        let directory = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/browser-test");
        std::fs::create_dir_all(&directory).unwrap();
        std::fs::write(directory.join(format!("{name}.png")), bytes).unwrap();
    }

    fn click(&mut self, x: f64, y: f64) {
        for kind in ["mousePressed", "mouseReleased"] {
            self.call(
                "Input.dispatchMouseEvent",
                json!({ "type": kind, "x": x, "y": y, "button": "left", "clickCount": 1 }),
            );
        }
    }
}

/// A child process killed when dropped.
struct KillOnDrop(Child);

impl Drop for KillOnDrop {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn http_get(port: u16, path: &str) -> String {
    let Ok(mut stream) = TcpStream::connect(("127.0.0.1", port)) else {
        return String::new();
    };
    let _ = stream.set_read_timeout(Some(Duration::from_secs(2)));
    let _ = write!(
        stream,
        "GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nConnection: close\r\n\r\n"
    );
    // read_to_end keeps what it read if the connection stays open.
    let mut response = Vec::new();
    let _ = stream.read_to_end(&mut response);
    String::from_utf8_lossy(&response)
        .split_once("\r\n\r\n")
        .map(|(_, body)| body.to_string())
        .unwrap_or_default()
}

const FRAMES: &str = "Number(document.getElementById('frame').dataset.frames || 0)";
const REFINED: &str = "document.getElementById('frame').dataset.refined === 'true'";
const SOURCE: &str = "document.getElementById('frame').src";
const DIAGNOSTICS_SHOWN: &str = "!document.getElementById('diagnostics').hidden";

#[test]
fn the_page_follows_saves_errors_sliders_and_the_probe() {
    if std::env::var("TEXL_BROWSER_TEST").as_deref() != Ok("1") {
        eprintln!("skipped: set TEXL_BROWSER_TEST=1 to run the browser test (needs chromium)");
        return;
    }
    let directory = scratch_directory("browser");
    let script = directory.join("stripes.texl");
    std::fs::write(&script, STRIPES).unwrap();
    let preview = Preview::start(&directory, "stripes.texl", &["--quality", "draft"]);
    let mut browser = Browser::start();
    browser.call("Page.enable", json!({}));
    browser.call("Page.navigate", json!({ "url": preview.url() }));

    // The first frame, refined, and the controls built from the parameters.
    browser.wait_for("the first frame", &format!("{FRAMES} > 0 && {REFINED}"));
    browser.wait_for(
        "the parameter controls",
        "document.querySelectorAll('#parameters .parameter').length === 2",
    );
    browser.screenshot("1-first-frame");
    let first = browser.evaluate(SOURCE);

    // A save by rename: a new image.
    save_by_rename(&script, STRIPES_EDITED);
    browser.wait_for(
        "the edited frame",
        &format!("{SOURCE} !== {first} && {REFINED}"),
    );
    browser.screenshot("2-edited");
    let edited = browser.evaluate(SOURCE);

    // An error: the diagnostic at its line over the last good image.
    std::fs::write(&script, STRIPES_BROKEN).unwrap();
    browser.wait_for("the diagnostics", DIAGNOSTICS_SHOWN);
    let text = browser.evaluate("document.getElementById('diagnostics').textContent");
    let text = text.as_str().unwrap();
    assert!(text.contains("stripes.texl:3:"), "{text}");
    assert!(text.contains("unknown function"), "{text}");
    assert_eq!(
        browser.evaluate(SOURCE),
        edited,
        "the last good image stays"
    );
    browser.screenshot("3-error-over-last-image");

    // Fixed: the diagnostics go, the image is live again.
    let frames = browser.evaluate(FRAMES).as_u64().unwrap();
    std::fs::write(&script, STRIPES_EDITED).unwrap();
    browser.wait_for(
        "the fixed frame",
        &format!("!({DIAGNOSTICS_SHOWN}) && {FRAMES} > {frames} && {REFINED}"),
    );
    let fixed = browser.evaluate(SOURCE);

    // A slider: the image changes without a save.
    browser.evaluate(
        "(() => { const input = document.querySelector('.parameter[data-name=frequency] input');\
         input.value = 6.5; input.dispatchEvent(new Event('input')); return true; })()",
    );
    browser.wait_for(
        "the frame after the slider",
        &format!("{SOURCE} !== {} && {REFINED}", json!(fixed)),
    );
    browser.screenshot("4-slider");

    // The probe: a click on the image shows what the VM computed there.
    let rect = browser.evaluate(
        "(() => { const r = document.getElementById('frame').getBoundingClientRect();\
         return [r.left + r.width / 2, r.top + r.height / 2]; })()",
    );
    browser.click(rect[0].as_f64().unwrap(), rect[1].as_f64().unwrap());
    browser.wait_for(
        "the probe's answer",
        "document.getElementById('probe').textContent.includes('p_texture')",
    );
    browser.screenshot("5-probe");
}
