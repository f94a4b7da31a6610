//! `texl preview` and `texl watch` end to end: the real binary, its HTTP
//! server and event stream, and files rewritten on disk.

mod preview_client;

use preview_client::{
    Preview, STRIPES, STRIPES_BROKEN, STRIPES_EDITED, WAIT, save_by_rename, scratch_directory,
};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn small() -> [&'static str; 4] {
    ["--size", "64x48", "--quality", "draft"]
}

#[test]
fn preview_renders_follows_saves_keeps_the_image_on_errors_and_follows_controls() {
    let directory = scratch_directory("cli");
    std::fs::write(directory.join("stripes.texl"), STRIPES).unwrap();
    let preview = Preview::start(&directory, "stripes.texl", &small());
    let mut events = preview.events();

    let first = events.next_refined_frame(WAIT).expect("a first frame");
    assert_eq!(first.data["generation"], 1);
    let first_png = first.data["png"].as_str().unwrap().to_string();

    // The parameter document is served.
    let (status, body) = preview.request("GET", "/api/params", "");
    assert_eq!(status, 200);
    let document: serde_json::Value = serde_json::from_str(&body).unwrap();
    assert_eq!(document["textures"][0]["name"], "stripes");
    assert_eq!(
        document["textures"][0]["parameters"][0]["name"],
        "frequency"
    );

    // A save by rename re-renders.
    save_by_rename(&directory.join("stripes.texl"), STRIPES_EDITED);
    let edited = events
        .next_refined_frame(WAIT)
        .expect("a frame after the save");
    assert_eq!(edited.data["generation"], 2);
    let edited_png = edited.data["png"].as_str().unwrap().to_string();
    assert_ne!(edited_png, first_png);

    // An error: the diagnostics of `texl check`, at their line.
    std::fs::write(directory.join("stripes.texl"), STRIPES_BROKEN).unwrap();
    let diagnostics = events.next_named("diagnostics", WAIT).expect("diagnostics");
    let text = diagnostics.data["text"].as_str().unwrap();
    let check = Command::new(env!("CARGO_BIN_EXE_texl"))
        .current_dir(&directory)
        .args(["check", "stripes.texl"])
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let check_text = String::from_utf8_lossy(&check.stderr);
    assert!(text.contains("stripes.texl:3:"), "{text}");
    assert!(text.contains("sine(frequency"), "{text}");
    assert!(
        check_text.starts_with(text.trim_end()),
        "preview:\n{text}\ncheck:\n{check_text}"
    );
    // A control change while broken renders nothing and keeps the error.
    let (status, _) = preview.request(
        "POST",
        "/api/controls",
        r#"{"texture":null,"object":"cube","view":"lit","quality":"draft","time":0,"parameters":{}}"#,
    );
    assert_eq!(status, 200);
    let still = events.next(Duration::from_secs(3));
    assert!(
        still
            .as_ref()
            .is_none_or(|event| event.name == "diagnostics"),
        "{still:?}"
    );

    // Fixed: the image comes back.
    std::fs::write(directory.join("stripes.texl"), STRIPES_EDITED).unwrap();
    let fixed = events
        .next_refined_frame(WAIT)
        .expect("a frame after the fix");
    assert!(fixed.data["generation"].as_u64().unwrap() > 2);

    // A parameter: specialised and rendered again.
    let (status, body) = preview.request(
        "POST",
        "/api/controls",
        r#"{"texture":null,"object":"cube","view":"lit","quality":"draft","time":0,"parameters":{"frequency":7.0}}"#,
    );
    assert_eq!(status, 200, "{body}");
    let moved = events
        .next_refined_frame(WAIT)
        .expect("a frame after the control");
    assert_eq!(moved.data["generation"], fixed.data["generation"]);
    assert_ne!(moved.data["png"], fixed.data["png"]);

    // The unlit slice.
    let (status, _) = preview.request(
        "POST",
        "/api/controls",
        r#"{"texture":null,"object":"cube","view":"slice","quality":"draft","time":0,"parameters":{"frequency":7.0}}"#,
    );
    assert_eq!(status, 200);
    let slice = events.next_refined_frame(WAIT).expect("a slice frame");
    assert_eq!(slice.data["width"], 64);

    // Save next to the script, with the command line.
    let (status, body) = preview.request("POST", "/api/save", r#"{"name":"saved"}"#);
    assert_eq!(status, 200, "{body}");
    assert!(directory.join("saved.png").is_file());
    assert!(directory.join("saved.exr").is_file());
    let saved: serde_json::Value = serde_json::from_str(&body).unwrap();
    assert!(
        saved["command"]
            .as_str()
            .unwrap()
            .contains("--set frequency=7.0"),
        "{body}"
    );
}

#[test]
fn preview_refuses_foreign_hosts_and_unknown_paths_and_probes_a_pixel() {
    let directory = scratch_directory("http");
    std::fs::write(directory.join("stripes.texl"), STRIPES).unwrap();
    std::fs::write(directory.join("secret.txt"), "secret").unwrap();
    let preview = Preview::start(&directory, "stripes.texl", &small());
    let (status, body) = preview.request("GET", "/", "");
    assert_eq!(status, 200);
    assert!(body.contains("<title>texl preview</title>"));
    let (status, _) = preview.request_with_host("GET", "/", "", "rebound.example:8808");
    assert_eq!(status, 403);
    for path in [
        "/secret.txt",
        "/../secret.txt",
        "/stripes.texl",
        "/%2e%2e/secret.txt",
    ] {
        let (status, body) = preview.request("GET", path, "");
        assert_eq!(status, 404, "{path}");
        assert!(!body.contains("secret\n"), "{path}");
    }
    // The probe traces the last finished lit frame: the middle pixel of
    // the built-in scene hits the object, and its texture's output is there.
    preview
        .events()
        .next_refined_frame(WAIT)
        .expect("a first frame");
    let (status, body) = preview.request("GET", "/api/probe?x=32&y=24", "");
    assert_eq!(status, 200, "{body}");
    let report: serde_json::Value = serde_json::from_str(&body).unwrap();
    assert_eq!(report["pixel"], serde_json::json!([32, 24]));
    let hit = &report["samples"][0]["hit"];
    assert!(hit["p_texture"].is_array(), "{body}");
    assert!(hit["footprint"].as_f64().unwrap() > 0.0, "{body}");
    assert_eq!(hit["outputs"].as_array().unwrap().len(), 1, "{body}");
    let (status, _) = preview.request("GET", "/api/probe?x=64&y=0", "");
    assert_eq!(status, 400);
}

#[test]
fn preview_binds_loopback_only_by_default() {
    let directory = scratch_directory("bind");
    std::fs::write(directory.join("stripes.texl"), STRIPES).unwrap();
    let preview = Preview::start(&directory, "stripes.texl", &small());
    assert!(
        preview.address.starts_with("127.0.0.1:"),
        "{}",
        preview.address
    );
}

/// Waits until `path`'s bytes differ from `before` (or it appears).
fn wait_for_new_contents(path: &Path, before: Option<&[u8]>) -> Vec<u8> {
    let deadline = Instant::now() + WAIT;
    loop {
        if let Ok(bytes) = std::fs::read(path)
            && Some(bytes.as_slice()) != before
            && !bytes.is_empty()
        {
            return bytes;
        }
        assert!(
            Instant::now() < deadline,
            "{} never changed",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn watch_re_renders_on_save_and_keeps_a_good_output_when_the_script_breaks() {
    let directory = scratch_directory("watch");
    let script = directory.join("stripes.texl");
    std::fs::write(&script, STRIPES).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_texl"))
        .current_dir(&directory)
        .args([
            "watch",
            "stripes.texl",
            "-o",
            "out.png",
            "--size",
            "48x32",
            "--spp",
            "1",
        ])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let output = directory.join("out.png");
    let first = wait_for_new_contents(&output, None);
    save_by_rename(&script, STRIPES_EDITED);
    let second = wait_for_new_contents(&output, Some(&first));
    std::fs::write(&script, STRIPES_BROKEN).unwrap();
    std::thread::sleep(Duration::from_secs(3));
    assert_eq!(
        std::fs::read(&output).unwrap(),
        second,
        "a failed render replaced out.png"
    );
    std::fs::write(&script, STRIPES).unwrap();
    let third = wait_for_new_contents(&output, Some(&second));
    assert_eq!(third, first, "the same script renders the same bytes");
    let _ = child.kill();
    let _ = child.wait();
}

/// Line 4's loop runs past the trip limit (2^20) wherever P.x > 0, so
/// about half the samples hit a runtime error.
const LOOPING: &str = "// a texture whose loop is too long on one side\n\
texture looping() -> color {\n\
    let mut s = 0.0;\n\
    for i in 0..int(step(0.0, P.x) * 2.0e6) { s = s + 1.0; }\n\
    rgb(0.5, 0.5, 0.5 + 1.0e-9 * s)\n\
}\n";

#[test]
fn preview_shows_a_runtime_error_with_its_source_line_over_the_frame() {
    let directory = scratch_directory("runtime");
    std::fs::write(directory.join("looping.texl"), LOOPING).unwrap();
    let preview = Preview::start(&directory, "looping.texl", &small());
    let mut events = preview.events();
    let frame = events.next_refined_frame(WAIT).expect("a frame");
    let problems = frame.data["problems"].as_str().unwrap();
    assert!(problems.contains("hit a runtime error"), "{problems}");
    assert!(problems.contains("more than the maximum"), "{problems}");
    assert!(problems.contains("NaN"), "{problems}");
    assert!(problems.contains("looping.texl:4:"), "{problems}");
    assert!(
        problems.contains("for i in 0..int(step(0.0, P.x)"),
        "{problems}"
    );
}

const SCENE: &str = "[render]\nsize = [64, 48]\nspp = 1\n\n\
[camera]\nlook_from = [0, 2.0, 5.5]\nlook_at = [0, 0.9, 0]\nfov = 38\n\n\
[[lights]]\ntype = \"directional\"\ndirection = [0.3, -0.5, -1.0]\nradiance = [1, 1, 1]\n\n\
[materials.striped]\nmodel = \"phong\"\n\
texture = { file = \"stripes.texl\", parameters = { frequency = 3.0 } }\n\
bind = { diffuse = \"color\" }\n\n\
[[objects]]\nshape = { type = \"sphere\", radius = 1 }\nmaterial = \"striped\"\ntranslate = [0, 1, 0]\n";

#[test]
fn preview_of_a_scene_follows_the_scene_file_and_the_controls() {
    let directory = scratch_directory("scene");
    std::fs::write(directory.join("stripes.texl"), STRIPES).unwrap();
    std::fs::write(directory.join("scene.toml"), SCENE).unwrap();
    let preview = Preview::start(
        &directory,
        "stripes.texl",
        &[
            "--scene",
            "scene.toml",
            "--size",
            "64x48",
            "--quality",
            "draft",
        ],
    );
    let mut events = preview.events();
    let first = events.next_refined_frame(WAIT).expect("a frame");
    // The controls override the scene's value of the script's parameter.
    let (status, _) = preview.request(
        "POST",
        "/api/controls",
        r#"{"texture":null,"object":"sphere","view":"lit","quality":"draft","time":0,"parameters":{"frequency":9.0}}"#,
    );
    assert_eq!(status, 200);
    let moved = events
        .next_refined_frame(WAIT)
        .expect("a frame after the control");
    assert_ne!(moved.data["png"], first.data["png"]);
    // The scene file is watched: a brighter light is a new frame.
    std::fs::write(
        directory.join("scene.toml"),
        SCENE.replace("radiance = [1, 1, 1]", "radiance = [3, 3, 3]"),
    )
    .unwrap();
    let relit = events
        .next_refined_frame(WAIT)
        .expect("a frame after the scene changed");
    assert_ne!(relit.data["png"], moved.data["png"]);
    // A scene error is shown with the scene file's line.
    std::fs::write(
        directory.join("scene.toml"),
        SCENE.replace("fov = 38", "fov = \"wide\""),
    )
    .unwrap();
    let diagnostics = events.next_named("diagnostics", WAIT).expect("diagnostics");
    assert!(
        diagnostics.data["text"]
            .as_str()
            .unwrap()
            .contains("scene.toml"),
        "{}",
        diagnostics.data
    );
}

#[test]
fn preview_watches_an_import_once_it_is_added_and_not_after_it_is_removed() {
    let directory = scratch_directory("imports");
    std::fs::create_dir_all(directory.join("lib")).unwrap();
    let library = directory.join("lib/shade.texl");
    std::fs::write(
        &library,
        "fn shade(x: float) -> float { 0.5 + 0.5 * sin(x) }\n",
    )
    .unwrap();
    std::fs::write(directory.join("stripes.texl"), STRIPES).unwrap();
    let preview = Preview::start(&directory, "stripes.texl", &small());
    let mut events = preview.events();
    events.next_refined_frame(WAIT).expect("a frame");
    let importing = "import \"lib/shade.texl\";\n\
        texture stripes(frequency: float = 2.0) -> color {\n\
            rgb(1.0, 0.5, 0.2) * shade(frequency * P.x * 6.0)\n\
        }\n";
    std::fs::write(directory.join("stripes.texl"), importing).unwrap();
    let with_import = events
        .next_refined_frame(WAIT)
        .expect("a frame with the import");
    // Saving the import now re-renders.
    save_by_rename(
        &library,
        "fn shade(x: float) -> float { 0.5 + 0.5 * cos(x) }\n",
    );
    let edited = events
        .next_refined_frame(WAIT)
        .expect("a frame after the import changed");
    assert!(edited.data["generation"].as_u64() > with_import.data["generation"].as_u64());
    assert_ne!(edited.data["png"], with_import.data["png"]);
    // Removed: saving it no longer does.
    std::fs::write(directory.join("stripes.texl"), STRIPES).unwrap();
    events
        .next_refined_frame(WAIT)
        .expect("a frame without the import");
    std::fs::write(&library, "fn shade(x: float) -> float { x }\n").unwrap();
    assert!(
        events.next_named("frame", Duration::from_secs(2)).is_none(),
        "a removed import still re-renders"
    );
}

/// A mode parameter: `/api/params` lists its choices, the page builds a
/// `<select>` menu from them, and choosing one renders that branch.
#[test]
fn preview_offers_a_mode_parameter_as_a_menu_and_renders_the_choice() {
    let directory = scratch_directory("mode");
    std::fs::write(
        directory.join("waves.texl"),
        "texture waves(profile: mode(sine, saw, tri) = sine) -> color {\n\
         \x20   let x = if profile == saw { fract(P.x * 4.0) } else { 0.5 + 0.5 * sin(P.x * 9.0) };\n\
         \x20   rgb(x, x, x)\n\
         }\n",
    )
    .unwrap();
    let preview = Preview::start(&directory, "waves.texl", &small());
    let mut events = preview.events();
    let first = events.next_refined_frame(WAIT).expect("a first frame");

    let (status, body) = preview.request("GET", "/api/params", "");
    assert_eq!(status, 200);
    let document: serde_json::Value = serde_json::from_str(&body).unwrap();
    let parameter = &document["textures"][0]["parameters"][0];
    assert_eq!(parameter["type"], "mode", "{body}");
    assert_eq!(parameter["default"], "sine", "{body}");
    assert_eq!(
        parameter["choices"],
        serde_json::json!(["sine", "saw", "tri"]),
        "{body}"
    );

    let (status, page) = preview.request("GET", "/app.js", "");
    assert_eq!(status, 200);
    assert!(
        page.contains("case \"mode\""),
        "the page has no mode control"
    );
    assert!(page.contains("createElement(\"select\")"), "no menu");
    assert!(
        page.contains("parameter.choices"),
        "the menu ignores the choices"
    );

    let (status, body) = preview.request(
        "POST",
        "/api/controls",
        r#"{"texture":null,"object":"cube","view":"lit","quality":"draft","time":0,"parameters":{"profile":"saw"}}"#,
    );
    assert_eq!(status, 200, "{body}");
    let chosen = events
        .next_refined_frame(WAIT)
        .expect("a frame after choosing");
    assert_ne!(chosen.data["png"], first.data["png"]);
    let (status, body) = preview.request("POST", "/api/save", r#"{"name":"saw"}"#);
    assert_eq!(status, 200, "{body}");
    assert!(body.contains("--set profile=saw"), "{body}");
}
