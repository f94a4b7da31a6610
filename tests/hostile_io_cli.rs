//! Hostile files through the CLI: special and oversized inputs refused,
//! images decoded (and refused) at scene load, outputs checked before any
//! rendering and never written over an input, a link or a foreign
//! directory.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const SCENE_HEAD: &str = r#"
[render]
size = [16, 12]
spp = 1
[camera]
look_from = [0, 1, 4]
look_at = [0, 0.5, 0]
fov = 40
[[lights]]
type = "point"
position = [2, 4, 3]
intensity = [20, 20, 20]
"#;

const SPHERE: &str = r#"
[[objects]]
shape = { type = "sphere", radius = 0.5 }
material = "m"
translate = [0, 0.5, 0]
"#;

const SCRIPT: &str = "texture t() -> float { noise(P) }\n";

struct Workspace {
    directory: PathBuf,
}

impl Workspace {
    fn new(name: &str) -> Self {
        let directory =
            std::env::temp_dir().join(format!("texl-hostile-io-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&directory);
        std::fs::create_dir_all(&directory).unwrap();
        Self { directory }
    }

    fn path(&self, name: &str) -> PathBuf {
        self.directory.join(name)
    }

    fn write(&self, name: &str, bytes: impl AsRef<[u8]>) -> PathBuf {
        let path = self.path(name);
        std::fs::write(&path, bytes).unwrap();
        path
    }

    /// A scene with one material `m` given by `material` (TOML keys) on a
    /// sphere, plus `extra` top-level TOML.
    fn scene(&self, material: &str, extra: &str) -> PathBuf {
        self.write(
            "scene.toml",
            format!("{extra}{SCENE_HEAD}[materials.m]\n{material}\n{SPHERE}"),
        )
    }

    fn hidden_leftovers(&self) -> Vec<String> {
        std::fs::read_dir(&self.directory)
            .unwrap()
            .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|name| name.starts_with('.'))
            .collect()
    }
}

impl Drop for Workspace {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.directory);
    }
}

/// Runs texl, killing it after `limit` (a hang guard: a run that has not
/// finished by then is reported as a failure, not waited for).
fn texl_within(limit: Duration, args: &[&str]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_texl"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("texl {args:?} still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn texl(args: &[&str]) -> Output {
    texl_within(Duration::from_secs(300), args)
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn text(path: &Path) -> &str {
    path.to_str().unwrap()
}

const SENTINEL: &[u8] = b"a good image that must survive a failed run";

/// `texl render --scene SCENE -o out.png` over a sentinel output: returns
/// (exit code, stderr) after checking the sentinel survived.
fn render_scene_expecting_failure(workspace: &Workspace, scene: &Path) -> (i32, String) {
    let output = workspace.write("out.png", SENTINEL);
    let result = texl(&[
        "render",
        "--scene",
        text(scene),
        "--threads",
        "1",
        "-o",
        text(&output),
    ]);
    assert_eq!(
        std::fs::read(&output).unwrap(),
        SENTINEL,
        "output clobbered"
    );
    assert!(
        workspace.hidden_leftovers().is_empty(),
        "{:?}",
        workspace.hidden_leftovers()
    );
    (result.status.code().unwrap_or(-1), stderr(&result))
}

fn write_png(path: &Path, width: u32, height: u32) {
    let image = image::RgbImage::from_fn(width, height, |x, y| {
        image::Rgb([
            (x * 37 % 256) as u8,
            (y * 91 % 256) as u8,
            ((x ^ y) % 256) as u8,
        ])
    });
    image.save(path).unwrap();
}

// ---- inputs -------------------------------------------------------------

#[test]
fn import_of_dev_zero_is_refused() {
    let workspace = Workspace::new("dev-zero");
    // Imports must be named `.texl`; a link of that name reaches the device.
    let zero = workspace.path("zero.texl");
    std::os::unix::fs::symlink("/dev/zero", &zero).unwrap();
    let script = workspace.write("main.texl", format!("import \"zero.texl\";\n{SCRIPT}"));
    let output = texl_within(Duration::from_secs(60), &["check", text(&script)]);
    assert_eq!(output.status.code(), Some(1), "{}", stderr(&output));
    let message = stderr(&output);
    assert!(
        message.contains("zero.texl") && message.contains("character device"),
        "{message}"
    );
    assert!(message.contains("main.texl:1:8"), "{message}");
}

#[test]
fn fifo_import_and_fifo_script_are_refused_without_blocking() {
    let workspace = Workspace::new("fifo");
    let fifo = workspace.path("pipe.texl");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let script = workspace.write("main.texl", format!("import \"pipe.texl\";\n{SCRIPT}"));
    let imported = texl_within(Duration::from_secs(60), &["check", text(&script)]);
    assert_eq!(imported.status.code(), Some(1), "{}", stderr(&imported));
    assert!(stderr(&imported).contains("FIFO"), "{}", stderr(&imported));
    let direct = texl_within(Duration::from_secs(60), &["check", text(&fifo)]);
    assert_eq!(direct.status.code(), Some(2), "{}", stderr(&direct));
    assert!(stderr(&direct).contains("FIFO"), "{}", stderr(&direct));
}

#[test]
fn obj_at_dev_zero_is_refused() {
    let workspace = Workspace::new("obj-dev-zero");
    let scene = workspace.write(
        "scene.toml",
        format!(
            "{SCENE_HEAD}[materials.m]\ndiffuse = [0.5, 0.5, 0.5]\n[[objects]]\nshape = {{ type = \"mesh\", file = \"/dev/zero\" }}\nmaterial = \"m\"\n"
        ),
    );
    let (code, message) = render_scene_expecting_failure(&workspace, &scene);
    assert_eq!(code, 1, "{message}");
    assert!(message.contains("character device"), "{message}");
}

#[test]
fn obj_errors_name_the_obj_line() {
    let workspace = Workspace::new("obj-line");
    workspace.write(
        "bad.obj",
        "# a triangle\nv 0 0 0\nv 1 0 0\nv 0 one 0\nf 1 2 3\n",
    );
    workspace.write("far.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n");
    for (file, line, fragment) in [("bad.obj", 4, "v 0 one 0"), ("far.obj", 5, "f 1 2 9")] {
        let scene = workspace.write(
            "scene.toml",
            format!(
                "{SCENE_HEAD}[materials.m]\ndiffuse = [0.5, 0.5, 0.5]\n[[objects]]\nshape = {{ type = \"mesh\", file = \"{file}\" }}\nmaterial = \"m\"\n"
            ),
        );
        let (code, message) = render_scene_expecting_failure(&workspace, &scene);
        assert_eq!(code, 1, "{message}");
        assert!(
            message.contains(&format!("{file}:{line}: cannot load OBJ"))
                && message.contains(fragment),
            "{message}"
        );
        // And still the scene's own line:col of the `file` key.
        assert!(message.contains("scene.toml:"), "{message}");
    }
}

#[test]
fn texture_file_that_is_a_directory_is_reported_as_such() {
    let workspace = Workspace::new("texture-directory");
    std::fs::create_dir_all(workspace.path("textures.texl")).unwrap();
    let scene = workspace.scene("texture = { file = \"textures.texl\" }", "");
    let (code, message) = render_scene_expecting_failure(&workspace, &scene);
    assert_eq!(code, 1, "{message}");
    assert!(
        message.contains("is a directory") && !message.contains("not found"),
        "{message}"
    );
}

#[test]
fn points_csv_with_a_bom_and_quoted_headers_is_accepted() {
    let workspace = Workspace::new("csv");
    let script = workspace.write("noise.texl", SCRIPT);
    let plain = workspace.write("plain.csv", "x,y,z\n0.25,0.5,0.75\n1.5,2.5,3.5\n");
    let spreadsheet = workspace.write(
        "spreadsheet.csv",
        "\u{feff}\"x\",\"y\",\"z\"\r\n0.25,0.5,0.75\r\n\"1.5\",2.5,3.5\r\n",
    );
    let run = |points: &Path| {
        let output = texl(&["eval", text(&script), "--points", text(points)]);
        assert!(output.status.success(), "{}", stderr(&output));
        String::from_utf8_lossy(&output.stdout).into_owned()
    };
    let expected = run(&plain);
    assert!(expected.lines().count() >= 3, "{expected}");
    assert_eq!(run(&spreadsheet), expected);
}

// ---- images ---------------------------------------------------------------

/// A 12000 × 12000 grey PNG of zeros: a few hundred KB that would decode
/// to 144 M pixels (2.3 GiB as RGBA f32, 3 GiB with its pyramid).
fn write_png_bomb(path: &Path) {
    use image::ImageEncoder;
    let side = 12000u32;
    let zeros = vec![0u8; (side * side) as usize];
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    image::codecs::png::PngEncoder::new_with_quality(
        file,
        image::codecs::png::CompressionType::Fast,
        image::codecs::png::FilterType::NoFilter,
    )
    .write_image(&zeros, side, side, image::ExtendedColorType::L8)
    .unwrap();
}

#[test]
fn png_decompression_bomb_is_refused_at_load() {
    let workspace = Workspace::new("bomb");
    write_png_bomb(&workspace.path("bomb.png"));
    assert!(std::fs::metadata(workspace.path("bomb.png")).unwrap().len() < 64 << 20);
    for (material, extra) in [
        ("texture = { image = \"bomb.png\" }", ""),
        (
            "diffuse = [0.5, 0.5, 0.5]",
            "environment = { latlong = \"bomb.png\" }\n",
        ),
    ] {
        let scene = workspace.scene(material, extra);
        let (code, message) = render_scene_expecting_failure(&workspace, &scene);
        assert_eq!(code, 1, "{message}");
        assert!(
            message.contains("bomb.png")
                && message.contains("12000×12000 is too large")
                && message.contains("67108864 pixels"),
            "{message}"
        );
        assert!(message.contains("scene.toml:"), "{message}");
    }
}

/// The byte offset of the first IDAT chunk's data in a PNG.
fn idat_data_offset(bytes: &[u8]) -> usize {
    bytes.windows(4).position(|w| w == b"IDAT").unwrap() + 4
}

#[test]
fn truncated_or_corrupt_image_is_an_error_at_load_not_magenta() {
    let workspace = Workspace::new("corrupt");
    write_png(&workspace.path("good.png"), 64, 64);
    let good = std::fs::read(workspace.path("good.png")).unwrap();
    let data = idat_data_offset(&good);
    let truncated = good[..data + 40].to_vec();
    // Data intact, the IDAT chunk's checksum (just before IEND) wrong.
    let mut bad_crc = good.clone();
    let iend = good.windows(4).position(|w| w == b"IEND").unwrap();
    bad_crc[iend - 8] ^= 0x01;
    // The header says 64 × 64 but the data holds far fewer rows.
    let mut short = image::RgbImage::new(64, 4);
    short.fill(200);
    let mut short_bytes = Vec::new();
    short
        .write_to(
            &mut std::io::Cursor::new(&mut short_bytes),
            image::ImageFormat::Png,
        )
        .unwrap();
    let ihdr = short_bytes.windows(4).position(|w| w == b"IHDR").unwrap() + 4;
    short_bytes[ihdr + 4..ihdr + 8].copy_from_slice(&64u32.to_be_bytes());
    // Recompute the IHDR CRC, so only the data is short.
    let crc = crc32(&short_bytes[ihdr - 4..ihdr + 13]);
    short_bytes[ihdr + 13..ihdr + 17].copy_from_slice(&crc.to_be_bytes());
    for (name, bytes) in [
        ("truncated.png", truncated),
        ("bad_crc.png", bad_crc),
        ("short.png", short_bytes),
    ] {
        workspace.write(name, &bytes);
        let scene = workspace.scene(&format!("texture = {{ image = \"{name}\" }}"), "");
        let (code, message) = render_scene_expecting_failure(&workspace, &scene);
        assert_eq!(code, 1, "{name}: {message}");
        assert!(
            message.contains(name)
                && message.contains("scene.toml:")
                && !message.contains("magenta"),
            "{name}: {message}"
        );
    }
}

/// CRC-32 as PNG chunks use it (ISO 3309).
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = 0xffff_ffffu32;
    for &byte in bytes {
        crc ^= u32::from(byte);
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xedb8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

#[test]
fn nan_texels_in_an_exr_are_reported() {
    let workspace = Workspace::new("nan-exr");
    let mut sky = image::Rgb32FImage::from_pixel(32, 16, image::Rgb([0.5, 0.6, 0.9]));
    sky.put_pixel(5, 3, image::Rgb([f32::NAN, 0.0, 0.0]));
    sky.put_pixel(6, 3, image::Rgb([f32::INFINITY, 0.0, 0.0]));
    sky.save(workspace.path("sky.exr")).unwrap();
    for (material, extra) in [
        (
            "diffuse = [0.5, 0.5, 0.5]",
            "environment = { latlong = \"sky.exr\" }\n",
        ),
        ("texture = { image = \"sky.exr\" }", ""),
    ] {
        let scene = workspace.scene(material, extra);
        let (code, message) = render_scene_expecting_failure(&workspace, &scene);
        assert_eq!(code, 1, "{message}");
        assert!(
            message.contains("sky.exr")
                && message.contains("2 texels are NaN or infinite")
                && message.contains("x = 5, y = 3"),
            "{message}"
        );
    }
}

#[test]
fn environment_map_of_an_unusable_aspect_ratio_is_refused() {
    let workspace = Workspace::new("aspect");
    write_png(&workspace.path("wide.png"), 100, 10);
    write_png(&workspace.path("tall.png"), 10, 100);
    write_png(&workspace.path("oblong.png"), 16, 8);
    write_png(&workspace.path("latlong.png"), 64, 32);
    for (key, file, fragment) in [
        ("latlong", "wide.png", "twice as wide"),
        ("latlong", "tall.png", "twice as wide"),
        ("sphere", "oblong.png", "must be square"),
    ] {
        let scene = workspace.scene(
            "diffuse = [0.5, 0.5, 0.5]",
            &format!("environment = {{ {key} = \"{file}\" }}\n"),
        );
        let (code, message) = render_scene_expecting_failure(&workspace, &scene);
        assert_eq!(code, 1, "{message}");
        assert!(
            message.contains(file)
                && message.contains(fragment)
                && message.contains("scene.toml:1:"),
            "{message}"
        );
    }
    let scene = workspace.scene(
        "diffuse = [0.5, 0.5, 0.5]",
        "environment = { latlong = \"latlong.png\" }\n",
    );
    let output = workspace.path("ok.png");
    let result = texl(&["render", "--scene", text(&scene), "-o", text(&output)]);
    assert!(result.status.success(), "{}", stderr(&result));
}

// ---- outputs --------------------------------------------------------------

#[test]
fn output_equal_to_the_script_is_refused() {
    let workspace = Workspace::new("script-output");
    let script = workspace.write("tex.png", SCRIPT);
    for command in ["render", "slice"] {
        let output = texl(&[
            command,
            text(&script),
            "--size",
            "16x12",
            "-o",
            text(&script),
        ]);
        assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
        assert!(
            stderr(&output).contains("is an input"),
            "{}",
            stderr(&output)
        );
        assert_eq!(std::fs::read_to_string(&script).unwrap(), SCRIPT);
    }
    // An import is an input too, whatever name reaches it (a hard link
    // with an image's name is the same file).
    let library = workspace.write("lib.texl", "fn grey() -> float { 0.5 }\n");
    let alias = workspace.path("lib.png");
    std::fs::hard_link(&library, &alias).unwrap();
    let main = workspace.write(
        "main.texl",
        "import \"lib.texl\";\ntexture t() -> float { grey() }\n",
    );
    let output = texl(&["slice", text(&main), "--size", "8x8", "-o", text(&alias)]);
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
    assert!(
        std::fs::read_to_string(&library)
            .unwrap()
            .starts_with("fn grey")
    );
}

#[test]
fn output_equal_to_a_scene_image_is_refused() {
    let workspace = Workspace::new("image-output");
    write_png(&workspace.path("picture.png"), 8, 8);
    let before = std::fs::read(workspace.path("picture.png")).unwrap();
    let scene = workspace.scene("texture = { image = \"picture.png\" }", "");
    let output = texl(&[
        "render",
        "--scene",
        text(&scene),
        "-o",
        text(&workspace.path("picture.png")),
    ]);
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
    assert!(
        stderr(&output).contains("is an input"),
        "{}",
        stderr(&output)
    );
    assert_eq!(
        std::fs::read(workspace.path("picture.png")).unwrap(),
        before
    );
}

#[test]
fn missing_output_directory_fails_before_rendering() {
    let workspace = Workspace::new("missing-directory");
    let script = workspace.write("t.texl", SCRIPT);
    let target = workspace.path("no_such_dir/x.png");
    // Minutes of rendering at this size: the guard fails the test if the
    // render runs before the output is checked.
    let output = texl_within(
        Duration::from_secs(120),
        &[
            "render",
            text(&script),
            "--size",
            "4096x4096",
            "--spp",
            "256",
            "-o",
            text(&target),
        ],
    );
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
    let message = stderr(&output);
    assert!(
        message.contains(text(&target))
            && message.contains("does not exist")
            && !message.contains(".tmp"),
        "{message}"
    );
}

#[test]
fn sequence_frames_and_gif_are_checked_before_rendering() {
    let workspace = Workspace::new("animate-output");
    let script = workspace.write("t.texl", SCRIPT);
    for target in ["gone/a.gif", "gone/f_%04d.png"] {
        let target = workspace.path(target);
        let output = texl_within(
            Duration::from_secs(120),
            &[
                "animate",
                text(&script),
                "--frames",
                "500",
                "--size",
                "2048x2048",
                "-o",
                text(&target),
            ],
        );
        assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
        assert!(
            stderr(&output).contains("does not exist"),
            "{}",
            stderr(&output)
        );
    }
}

#[test]
fn png_sequence_accepts_any_frame_number_pattern() {
    let workspace = Workspace::new("sequence");
    let script = workspace.write("t.texl", SCRIPT);
    for (pattern, first, second) in [
        ("a_%d.png", "a_0.png", "a_1.png"),
        ("b_%06d.png", "b_000000.png", "b_000001.png"),
        ("c_%04d.png", "c_0000.png", "c_0001.png"),
    ] {
        let output = texl(&[
            "animate",
            text(&script),
            "--frames",
            "2",
            "--size",
            "8x8",
            "--spp",
            "1",
            "-o",
            text(&workspace.path(pattern)),
        ]);
        assert!(output.status.success(), "{pattern}: {}", stderr(&output));
        assert!(
            workspace.path(first).is_file() && workspace.path(second).is_file(),
            "{pattern}"
        );
    }
    let two = texl(&[
        "animate",
        text(&script),
        "--frames",
        "2",
        "-o",
        text(&workspace.path("d_%04d_%04d.png")),
    ]);
    assert_eq!(two.status.code(), Some(2), "{}", stderr(&two));
    assert!(
        stderr(&two).contains("exactly one frame number"),
        "{}",
        stderr(&two)
    );
}

const TRADEOFF_QUICK: [&str; 10] = [
    "--knobs",
    "spp",
    "--size",
    "16x12",
    "--reference-spp",
    "2",
    "--baseline-spp",
    "1",
    "--threads",
    "1",
];

fn tradeoff(script: &Path, output: &Path) -> Output {
    let mut args = vec!["tradeoff", text(script)];
    args.extend(TRADEOFF_QUICK);
    args.extend(["-o", text(output)]);
    texl(&args)
}

#[test]
fn tradeoff_output_never_deletes_a_foreign_directory() {
    let workspace = Workspace::new("tradeoff-foreign");
    let script = workspace.write("t.texl", SCRIPT);
    let precious = workspace.path("precious_dir");
    std::fs::create_dir_all(precious.join("sub")).unwrap();
    std::fs::write(precious.join("thesis.txt"), "thesis").unwrap();
    std::fs::write(precious.join("sub/data.bin"), "d").unwrap();
    let output = tradeoff(&script, &precious);
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
    assert!(
        stderr(&output).contains("not a texl report"),
        "{}",
        stderr(&output)
    );
    assert_eq!(
        std::fs::read_to_string(precious.join("thesis.txt")).unwrap(),
        "thesis"
    );
    assert_eq!(
        std::fs::read_to_string(precious.join("sub/data.bin")).unwrap(),
        "d"
    );
    assert!(
        workspace.hidden_leftovers().is_empty(),
        "{:?}",
        workspace.hidden_leftovers()
    );
}

#[test]
fn tradeoff_output_onto_a_file_is_refused_and_the_file_kept() {
    let workspace = Workspace::new("tradeoff-file");
    let script = workspace.write("t.texl", SCRIPT);
    let keep = workspace.write("keep.png", SENTINEL);
    let output = tradeoff(&script, &keep);
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
    assert_eq!(std::fs::read(&keep).unwrap(), SENTINEL);
    assert!(
        workspace.hidden_leftovers().is_empty(),
        "{:?}",
        workspace.hidden_leftovers()
    );
}

#[test]
fn tradeoff_replaces_its_own_previous_report() {
    let workspace = Workspace::new("tradeoff-replace");
    let script = workspace.write("t.texl", SCRIPT);
    let report = workspace.path("nested/report");
    for _ in 0..2 {
        let output = tradeoff(&script, &report);
        assert!(output.status.success(), "{}", stderr(&output));
        assert!(report.join("report.md").is_file());
        assert!(
            report
                .join(texl::render::studies::tradeoff::REPORT_MARKER)
                .is_file()
        );
    }
    let siblings: Vec<_> = std::fs::read_dir(workspace.path("nested"))
        .unwrap()
        .map(|entry| entry.unwrap().file_name())
        .collect();
    assert_eq!(siblings, vec![std::ffi::OsString::from("report")]);
}
