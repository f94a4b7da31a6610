//! Runtime errors as the user meets them on the command line: `texl eval`
//! shows the error at `file:line:col` with the source line, in the file the
//! failing code was written in (an imported function's own file);
//! `texl render`, `animate`, `slice` and `tradeoff` fail on one (exit 1, the
//! existing output untouched) unless `--keep-going`, which writes the image
//! with those samples black and says how many samples hit one and the
//! first; and `texl eval --trace` prints the VM's instructions.

mod common;

use common::cli::{path, scratch_dir, texl};
use std::path::Path;

/// The scratch directories' prefix.
const SUITE: &str = "runtime-error";

/// A loop whose bound is over the trip limit (2^20) for every sample, so it
/// fails at run time without running any iteration.
const LOCAL_LOOP: &str = "\
texture t(n: float = 2000000.0) -> float {
    let mut s = 0.0;
    for i in 0..int(n + P.x) { s = s + 1.0; }
    s
}
";

/// The same loop in a function of an imported file.
const LIBRARY: &str = "\
// A helper whose loop bound comes from its argument.
fn count(n: float) -> float {
    let mut s = 0.0;
    for i in 0..int(n) { s = s + 1.0; }
    s
}
";

const IMPORTING: &str = "\
import \"library.texl\";

texture t(n: float = 2000000.0) -> float {
    count(n + P.x)
}
";

/// A texture a render can show, over the trip limit at every sample.
const COLOUR_LOOP: &str = "\
texture t() -> color {
    let mut s = 0.0;
    for i in 0..int(2000000.0 + P.x) { s = s + 1.0; }
    rgb(s, s, s)
}
";

#[test]
fn eval_shows_a_runtime_error_at_its_line() {
    let dir = scratch_dir(SUITE, "eval");
    let script = dir.join("loop.texl");
    std::fs::write(&script, LOCAL_LOOP).unwrap();
    let output = texl(&["eval", path(&script), "--at", "0,0,0"]);
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("more than the maximum of 1048576"),
        "{stderr}"
    );
    assert!(
        stderr.contains(&format!("{}:3:5", path(&script))),
        "{stderr}"
    );
    assert!(stderr.contains("for i in 0..int(n + P.x)"), "{stderr}");
    assert!(!stderr.contains("bytes"), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_runtime_error_in_an_imported_function_points_at_its_file() {
    let dir = scratch_dir(SUITE, "import");
    std::fs::write(dir.join("library.texl"), LIBRARY).unwrap();
    let script = dir.join("main.texl");
    std::fs::write(&script, IMPORTING).unwrap();
    let output = texl(&["eval", path(&script), "--at", "0,0,0"]);
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    let library = path(&dir.join("library.texl")).to_string();
    assert!(stderr.contains(&format!("{library}:4:5")), "{stderr}");
    assert!(stderr.contains("for i in 0..int(n)"), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn eval_trace_prints_the_instructions_it_runs() {
    let dir = scratch_dir(SUITE, "trace");
    let script = dir.join("trace.texl");
    std::fs::write(&script, "texture t() -> float { P.x * 2.0 + P.y }\n").unwrap();
    let output = texl(&["eval", path(&script), "--at", "1,2,3", "--trace"]);
    assert!(output.status.success(), "{output:?}");
    assert_eq!(String::from_utf8_lossy(&output.stdout), "value = 4\n");
    let stderr = String::from_utf8_lossy(&output.stderr);
    let trace: Vec<&str> = stderr.lines().filter(|l| l.starts_with("trace")).collect();
    assert!(trace.len() >= 2, "{stderr}");
    assert!(trace.iter().any(|l| l.contains("mulf")), "{stderr}");

    // Without --trace the VM is silent.
    let quiet = texl(&["eval", path(&script), "--at", "1,2,3"]);
    assert!(quiet.stderr.is_empty(), "{quiet:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn render_reports_how_many_samples_hit_a_runtime_error_and_the_first() {
    let dir = scratch_dir(SUITE, "render");
    let script = dir.join("colour.texl");
    std::fs::write(&script, COLOUR_LOOP).unwrap();
    let image = dir.join("out.png");
    let output = texl(&[
        "render",
        path(&script),
        "--size",
        "8x8",
        "--spp",
        "1",
        "--keep-going",
        "-o",
        path(&image),
    ]);
    // With --keep-going, reported, not fatal.
    assert!(output.status.success(), "{output:?}");
    let stderr = String::from_utf8_lossy(&output.stderr);
    let warning = stderr
        .lines()
        .find(|l| l.contains("hit a runtime error"))
        .unwrap_or_else(|| panic!("{stderr}"));
    assert!(warning.starts_with("warning: "), "{stderr}");
    assert!(warning.ends_with("samples hit a runtime error; the first:"));
    let samples: u64 = warning["warning: ".len()..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(samples > 0, "{stderr}");
    assert_eq!(stderr.matches("hit a runtime error").count(), 1, "{stderr}");
    assert!(
        stderr.contains(&format!("{}:3:5", path(&script))),
        "{stderr}"
    );
    assert!(
        stderr.contains("for i in 0..int(2000000.0 + P.x)"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A good PNG at `path`, to check that a failing run leaves it alone.
fn sentinel_image(path: &Path) -> Vec<u8> {
    image::RgbImage::from_pixel(3, 2, image::Rgb([10, 200, 30]))
        .save(path)
        .unwrap();
    std::fs::read(path).unwrap()
}

/// Runs `texl` and checks the run failed with the loop's runtime error
/// shown once at its line, and no byte offsets.
fn assert_fails_with_the_loop_error(args: &[&str], script: &Path, line_col: &str) -> String {
    let output = texl(args);
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains(&format!("{}:{line_col}", path(script))),
        "{stderr}"
    );
    assert!(
        stderr.contains("more than the maximum of 1048576"),
        "{stderr}"
    );
    assert_eq!(stderr.matches("hit a runtime error").count(), 1, "{stderr}");
    assert!(!stderr.contains("bytes"), "{stderr}");
    stderr
}

#[test]
fn loop_limit_error_fails_the_render_and_keeps_the_old_image() {
    let dir = scratch_dir(SUITE, "render_fails");
    let script = dir.join("colour.texl");
    std::fs::write(&script, COLOUR_LOOP).unwrap();
    let image = dir.join("keep.png");
    let before = sentinel_image(&image);
    let args = [
        "render",
        path(&script),
        "--size",
        "8x8",
        "--spp",
        "1",
        "-o",
        path(&image),
    ];
    let stderr = assert_fails_with_the_loop_error(&args, &script, "3:5");
    assert!(stderr.contains("--keep-going"), "{stderr}");
    assert_eq!(std::fs::read(&image).unwrap(), before, "the image changed");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn keep_going_writes_black_samples() {
    let dir = scratch_dir(SUITE, "keep_going");
    let script = dir.join("colour.texl");
    std::fs::write(&script, COLOUR_LOOP).unwrap();
    let image_path = dir.join("out.png");
    sentinel_image(&image_path);
    let output = texl(&[
        "render",
        path(&script),
        "--size",
        "16x12",
        "--spp",
        "1",
        "--keep-going",
        "-o",
        path(&image_path),
    ]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(stderr.contains("those samples are black"), "{stderr}");
    let black_pixels = |path: &Path| {
        let image = image::open(path).unwrap().to_rgb8();
        assert_eq!(image.dimensions(), (16, 12));
        image.pixels().filter(|p| p.0 == [0, 0, 0]).count()
    };
    // The textured sphere's samples all failed: its pixels are black. The
    // same scene with a texture that works has no black pixel at all.
    let failed = black_pixels(&image_path);
    let working = dir.join("working.texl");
    std::fs::write(&working, "texture t() -> color { rgb(0.5, 0.5, 0.5) }\n").unwrap();
    let output = texl(&[
        "render",
        path(&working),
        "--size",
        "16x12",
        "--spp",
        "1",
        "-o",
        path(&image_path),
    ]);
    assert!(output.status.success(), "{output:?}");
    assert_eq!(black_pixels(&image_path), 0);
    assert!(failed >= 8, "{failed} black pixels; {stderr}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_scene_material_runtime_error_fails_the_render() {
    let dir = scratch_dir(SUITE, "scene");
    std::fs::write(dir.join("colour.texl"), COLOUR_LOOP).unwrap();
    let scene = dir.join("scene.toml");
    std::fs::write(
        &scene,
        r#"[render]
size = [8, 6]
spp = 1

[camera]
look_from = [0, 0, 5]
look_at = [0, 0, 0]
fov = 40

[materials.looped]
texture = { file = "colour.texl" }

[[objects]]
shape = { type = "sphere", radius = 1 }
material = "looped"
"#,
    )
    .unwrap();
    let image = dir.join("keep.png");
    let before = sentinel_image(&image);
    let args = ["render", "--scene", path(&scene), "-o", path(&image)];
    assert_fails_with_the_loop_error(&args, &dir.join("colour.texl"), "3:5");
    assert_eq!(std::fs::read(&image).unwrap(), before);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_parameter_set_over_the_loop_limit_fails_the_render() {
    let dir = scratch_dir(SUITE, "set");
    let script = dir.join("count.texl");
    std::fs::write(
        &script,
        "texture t(n: int = 10) -> color {\n    let mut s = 0.0;\n    for i in 0..n { s = s + 0.000001; }\n    rgb(s, s, s)\n}\n",
    )
    .unwrap();
    let image = dir.join("keep.png");
    let before = sentinel_image(&image);
    let args = [
        "render",
        path(&script),
        "--set",
        "n=1048577",
        "--size",
        "8x8",
        "--spp",
        "1",
        "-o",
        path(&image),
    ];
    assert_fails_with_the_loop_error(&args, &script, "3:5");
    assert_eq!(std::fs::read(&image).unwrap(), before);
    // One under the limit renders.
    let output = texl(&[
        "render",
        path(&script),
        "--set",
        "n=3",
        "--size",
        "8x8",
        "--spp",
        "1",
        "-o",
        path(&image),
    ]);
    assert!(output.status.success(), "{output:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn loop_limit_error_fails_the_animation_and_keeps_the_old_gif() {
    let dir = scratch_dir(SUITE, "animate");
    let script = dir.join("colour.texl");
    std::fs::write(&script, COLOUR_LOOP).unwrap();
    let gif = dir.join("keep.gif");
    std::fs::write(&gif, b"GIF89a sentinel").unwrap();
    let args = [
        "animate",
        path(&script),
        "--frames",
        "2",
        "--size",
        "8x6",
        "--spp",
        "1",
        "-o",
        path(&gif),
    ];
    assert_fails_with_the_loop_error(&args, &script, "3:5");
    assert_eq!(std::fs::read(&gif).unwrap(), b"GIF89a sentinel");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn loop_limit_error_fails_the_tradeoff_study() {
    let dir = scratch_dir(SUITE, "tradeoff");
    let script = dir.join("colour.texl");
    std::fs::write(&script, COLOUR_LOOP).unwrap();
    let report = dir.join("report");
    let output = texl(&[
        "tradeoff",
        path(&script),
        "--quick",
        "--size",
        "8x6",
        "--knobs",
        "spp",
        "-o",
        path(&report),
    ]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains(&format!("{}:3:5", path(&script))),
        "{stderr}"
    );
    assert!(!report.exists(), "a report was written");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn slice_shows_a_runtime_error_at_its_line_and_keeps_the_old_image() {
    let dir = scratch_dir(SUITE, "slice");
    let script = dir.join("loop.texl");
    std::fs::write(&script, LOCAL_LOOP).unwrap();
    let image = dir.join("keep.png");
    let before = sentinel_image(&image);
    let output = texl(&["slice", path(&script), "--size", "8x8", "-o", path(&image)]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains(&format!("{}:3:5", path(&script))),
        "{stderr}"
    );
    assert!(!stderr.contains("bytes"), "{stderr}");
    assert_eq!(std::fs::read(&image).unwrap(), before);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn slice_counts_nan_samples_and_writes_no_nan_to_exr() {
    let dir = scratch_dir(SUITE, "slice_nan");
    let script = dir.join("nan.texl");
    // NaN where x < 0.5 (the left half of the slice), finite elsewhere.
    std::fs::write(
        &script,
        "texture t() -> float { if P.x < 0.5 { sqrt(-1.0 - P.y) } else { 0.25 } }\n",
    )
    .unwrap();
    let exr = dir.join("slice.exr");
    let output = texl(&["slice", path(&script), "--size", "8x4", "-o", path(&exr)]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(
        stderr.contains("warning: 16 NaN and 0 infinite samples were replaced by black"),
        "{stderr}"
    );
    let image = image::open(&exr).unwrap().to_rgb32f();
    assert!(image.pixels().all(|p| p.0.iter().all(|c| c.is_finite())));
    assert_eq!(image.get_pixel(0, 0).0, [0.0, 0.0, 0.0]);
    assert_eq!(image.get_pixel(7, 0).0, [0.25, 0.25, 0.25]);
    std::fs::remove_dir_all(&dir).ok();
}
