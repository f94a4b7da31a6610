//! `texl render` on bad input: a clear error, exit code 1, and the output
//! file left exactly as it was.

use std::path::{Path, PathBuf};
use std::process::Command;

const GOOD_SCENE: &str = r#"
[render]
size = [32, 24]
spp = 1
[camera]
look_from = [0, 1, 4]
look_at = [0, 0.5, 0]
fov = 40
[[lights]]
type = "point"
position = [2, 4, 3]
intensity = [20, 20, 20]
[materials.grey]
diffuse = [0.5, 0.5, 0.5]
[[objects]]
shape = { type = "sphere", radius = 0.5 }
material = "grey"
translate = [0, 0.5, 0]
"#;

struct Workspace {
    directory: PathBuf,
}

impl Workspace {
    fn new(name: &str) -> Self {
        let directory =
            std::env::temp_dir().join(format!("texl-render-cli-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&directory);
        std::fs::create_dir_all(&directory).unwrap();
        Self { directory }
    }

    fn write(&self, name: &str, text: &str) -> PathBuf {
        let path = self.directory.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }
}

impl Drop for Workspace {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.directory);
    }
}

const SENTINEL: &[u8] = b"a good image that must survive a failed render";

/// Runs `texl render` with `args` and an output file pre-filled with a
/// sentinel; returns (exit code, stderr) after checking the sentinel survived.
fn run_expecting_failure(workspace: &Workspace, args: &[&str]) -> (i32, String) {
    let output_path = workspace.directory.join("out.png");
    std::fs::write(&output_path, SENTINEL).unwrap();
    let result = Command::new(env!("CARGO_BIN_EXE_texl"))
        .arg("render")
        .args(args)
        .arg("-o")
        .arg(&output_path)
        .output()
        .unwrap();
    assert_eq!(
        std::fs::read(&output_path).unwrap(),
        SENTINEL,
        "output clobbered by {args:?}"
    );
    let leftovers: Vec<_> = std::fs::read_dir(&workspace.directory)
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    (
        result.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&result.stderr).into_owned(),
    )
}

fn scene_arg(path: &Path) -> String {
    path.to_string_lossy().into_owned()
}

#[test]
fn good_scene_renders_and_replaces_the_output() {
    let workspace = Workspace::new("good");
    let scene = workspace.write("scene.toml", GOOD_SCENE);
    let output_path = workspace.directory.join("out.png");
    std::fs::write(&output_path, SENTINEL).unwrap();
    let result = Command::new(env!("CARGO_BIN_EXE_texl"))
        .args([
            "render",
            "--scene",
            &scene_arg(&scene),
            "--threads",
            "2",
            "-o",
        ])
        .arg(&output_path)
        .output()
        .unwrap();
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let image = image::open(&output_path).unwrap();
    assert_eq!((image.width(), image.height()), (32, 24));
    // The one-line summary names size, spp and throughput.
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(
        stderr.contains("32x24") && stderr.contains("1 spp") && stderr.contains("samples/s"),
        "{stderr}"
    );
}

#[test]
fn exr_output_is_linear_float() {
    let workspace = Workspace::new("exr");
    let scene = workspace.write(
        "scene.toml",
        &GOOD_SCENE.replace("[camera]", "background = [2.5, 0.25, 0.0]\n[camera]"),
    );
    let output_path = workspace.directory.join("out.exr");
    let result = Command::new(env!("CARGO_BIN_EXE_texl"))
        .args(["render", "--scene", &scene_arg(&scene), "-o"])
        .arg(&output_path)
        .output()
        .unwrap();
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let image = image::open(&output_path).unwrap().to_rgb32f();
    // The corner sees only the background: linear, unclamped values.
    let corner = image.get_pixel(0, 0);
    assert!(
        (corner[0] - 2.5).abs() < 1e-4 && (corner[1] - 0.25).abs() < 1e-5,
        "{corner:?}"
    );
}

#[test]
fn unknown_key_is_reported_with_position() {
    let workspace = Workspace::new("unknown-key");
    let scene = workspace.write(
        "scene.toml",
        &GOOD_SCENE.replace("fov = 40", "fov = 40\nfocal = 3"),
    );
    let (code, stderr) = run_expecting_failure(&workspace, &["--scene", &scene_arg(&scene)]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("scene.toml:9:1") && stderr.contains("focal"),
        "{stderr}"
    );
}

#[test]
fn wrong_type_is_reported_with_position() {
    let workspace = Workspace::new("wrong-type");
    let scene = workspace.write(
        "scene.toml",
        &GOOD_SCENE.replace("radius = 0.5", "radius = \"big\""),
    );
    let (code, stderr) = run_expecting_failure(&workspace, &["--scene", &scene_arg(&scene)]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("scene.toml:16:37") && stderr.contains("invalid type"),
        "{stderr}"
    );
}

#[test]
fn missing_scene_file_is_an_error() {
    let workspace = Workspace::new("missing-scene");
    let missing = workspace.directory.join("nope.toml");
    let (code, stderr) = run_expecting_failure(&workspace, &["--scene", &scene_arg(&missing)]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("nope.toml") && stderr.contains("cannot read"),
        "{stderr}"
    );
}

#[test]
fn missing_texture_file_is_an_error() {
    let workspace = Workspace::new("missing-texture");
    let scene = workspace.write(
        "scene.toml",
        &GOOD_SCENE.replace(
            "diffuse = [0.5, 0.5, 0.5]",
            "texture = { file = \"textures/marble.texl\" }",
        ),
    );
    let (code, stderr) = run_expecting_failure(&workspace, &["--scene", &scene_arg(&scene)]);
    assert_eq!(code, 1, "{stderr}");
    // Resolved relative to the scene file, and positioned at the path.
    assert!(
        stderr.contains("textures/marble.texl")
            && stderr.contains("not found")
            && stderr.contains("scene.toml:14:20"),
        "{stderr}"
    );
}

#[test]
fn texture_that_fails_to_compile_is_an_error() {
    let workspace = Workspace::new("bad-texture");
    workspace.write("broken.texl", "texture broken( -> {\n");
    let scene = workspace.write(
        "scene.toml",
        &GOOD_SCENE.replace(
            "diffuse = [0.5, 0.5, 0.5]",
            "texture = { file = \"broken.texl\" }",
        ),
    );
    let (code, stderr) = run_expecting_failure(&workspace, &["--scene", &scene_arg(&scene)]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("failed to compile") && stderr.contains("broken.texl"),
        "{stderr}"
    );
}

#[test]
fn zero_spp_in_the_file_is_an_error() {
    let workspace = Workspace::new("spp0");
    let scene = workspace.write("scene.toml", &GOOD_SCENE.replace("spp = 1", "spp = 0"));
    let (code, stderr) = run_expecting_failure(&workspace, &["--scene", &scene_arg(&scene)]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("scene.toml:4:7") && stderr.contains("samples per pixel"),
        "{stderr}"
    );
}

#[test]
fn zero_spp_on_the_command_line_is_an_error() {
    let workspace = Workspace::new("spp0-cli");
    let scene = workspace.write("scene.toml", GOOD_SCENE);
    let (code, stderr) =
        run_expecting_failure(&workspace, &["--scene", &scene_arg(&scene), "--spp", "0"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("samples per pixel"), "{stderr}");
}

#[test]
fn zero_size_is_an_error() {
    let workspace = Workspace::new("zero-size");
    let scene = workspace.write(
        "scene.toml",
        &GOOD_SCENE.replace("size = [32, 24]", "size = [0, 24]"),
    );
    let (code, stderr) = run_expecting_failure(&workspace, &["--scene", &scene_arg(&scene)]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("scene.toml:3:8") && stderr.contains("no pixels"),
        "{stderr}"
    );
    let scene = workspace.write("good.toml", GOOD_SCENE);
    let (code, stderr) = run_expecting_failure(
        &workspace,
        &["--scene", &scene_arg(&scene), "--size", "0x0"],
    );
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("no pixels"), "{stderr}");
}

#[test]
fn huge_size_is_an_error_not_an_allocation() {
    let workspace = Workspace::new("huge");
    let scene = workspace.write("scene.toml", GOOD_SCENE);
    let (code, stderr) = run_expecting_failure(
        &workspace,
        &["--scene", &scene_arg(&scene), "--size", "100000x100000"],
    );
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("too large"), "{stderr}");
}

#[test]
fn unknown_material_is_an_error() {
    let workspace = Workspace::new("unknown-material");
    let scene = workspace.write(
        "scene.toml",
        &GOOD_SCENE.replace("material = \"grey\"", "material = \"gray\""),
    );
    let (code, stderr) = run_expecting_failure(&workspace, &["--scene", &scene_arg(&scene)]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("unknown material `gray`") && stderr.contains("grey"),
        "{stderr}"
    );
}
