//! The command line against bad or surprising arguments: `--set` is never
//! silently ignored and keeps integers exact, a file of several textures
//! needs `--texture`, bounds are checked before any work, negative numbers
//! reach the options' own checks, and every command reports a file that is
//! not UTF-8 the same way.

mod common;

use common::cli::{path, scratch_dir, stderr, texl};

/// The scratch directories' prefix.
const SUITE: &str = "cli-inputs";

/// White where the int parameter `a` is exactly 16777217 (which f32 cannot
/// hold), black elsewhere; `n` takes 2e9 (over f32's exact integers).
const EXACT_INTS: &str = "\
texture t(a: int = 0, n: int = 0, s: float = 1.0) -> color {
    let mut v = 0.0;
    if a == 16777217 && n == 2000000000 { v = 1.0; }
    rgb(v * s, v * s, v * s)
}
";

const TWO_TEXTURES: &str = "\
texture red() -> color { rgb(1.0, 0.0, 0.0) }
texture green() -> color { rgb(0.0, 1.0, 0.0) }
";

#[test]
fn set_with_scene_is_not_ignored() {
    let dir = scratch_dir(SUITE, "set_scene");
    let scene = dir.join("scene.toml");
    std::fs::write(
        &scene,
        "[camera]\nlook_from = [0, 0, 5]\nlook_at = [0, 0, 0]\nfov = 40\n",
    )
    .unwrap();
    let image = dir.join("x.png");
    let output = texl(&[
        "render",
        "--scene",
        path(&scene),
        "--set",
        "scale=abc",
        "-o",
        path(&image),
    ]);
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
    assert!(stderr(&output).contains("--set"), "{}", stderr(&output));
    assert!(!image.exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn set_keeps_int_parameters_exact() {
    let dir = scratch_dir(SUITE, "set_exact");
    let script = dir.join("exact.texl");
    std::fs::write(&script, EXACT_INTS).unwrap();
    // eval and render read the same values the same way.
    let output = texl(&[
        "eval",
        path(&script),
        "--at",
        "0,0,0",
        "--set",
        "a=16777217",
        "--set",
        "n=2000000000",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert_eq!(
        String::from_utf8_lossy(&output.stdout),
        "r = 1\ng = 1\nb = 1\n"
    );
    let brightness = |a: &str| {
        let image = dir.join(format!("{a}.png"));
        let output = texl(&[
            "render",
            path(&script),
            "--set",
            &format!("a={a}"),
            "--set",
            "n=2000000000",
            "--size",
            "16x12",
            "--spp",
            "1",
            "-o",
            path(&image),
        ]);
        assert!(output.status.success(), "{}", stderr(&output));
        let pixels = image::open(&image).unwrap().to_rgb8();
        pixels.pixels().map(|p| u64::from(p.0[0])).sum::<u64>()
    };
    // Through f32 both would be 16777216 and render alike.
    assert!(brightness("16777217") > brightness("16777216"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn set_errors_name_the_parameters_and_types_without_debug_text() {
    let dir = scratch_dir(SUITE, "set_errors");
    let script = dir.join("exact.texl");
    std::fs::write(&script, EXACT_INTS).unwrap();
    let image = dir.join("x.png");
    let render = |set: &str| {
        let output = texl(&[
            "render",
            path(&script),
            "--set",
            set,
            "--size",
            "4x4",
            "-o",
            path(&image),
        ]);
        assert_eq!(output.status.code(), Some(1), "{}", stderr(&output));
        stderr(&output)
    };
    let unknown = render("bogus=3");
    assert!(
        unknown.contains("unknown parameter `bogus`") && unknown.contains("a, n, s"),
        "{unknown}"
    );
    let text = render("a=abc");
    assert!(text.contains("`a` is an int; \"abc\" is text"), "{text}");
    let fraction = render("a=1.5");
    assert!(
        fraction.contains("`a` is an int; 1.5 is not a whole number"),
        "{fraction}"
    );
    let range = render("a=3000000000");
    assert!(range.contains("out of its range"), "{range}");
    let flag = render("s=true");
    assert!(flag.contains("`s` is a float; true is a bool"), "{flag}");
    for message in [&unknown, &text, &fraction, &range, &flag] {
        for debug in ["Float(", "Text(", "Bool(", "Int(", "a int"] {
            assert!(!message.contains(debug), "{message}");
        }
    }
    assert!(!image.exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn two_textures_without_texture_flag_is_an_error() {
    let dir = scratch_dir(SUITE, "two_textures");
    let script = dir.join("two.texl");
    std::fs::write(&script, TWO_TEXTURES).unwrap();
    let image = dir.join("x.png");
    let report = dir.join("report");
    let commands: [Vec<&str>; 5] = [
        vec!["render", path(&script), "--size", "4x4", "-o", path(&image)],
        vec!["slice", path(&script), "--size", "4x4", "-o", path(&image)],
        vec!["eval", path(&script), "--at", "0,0,0"],
        vec!["disasm", path(&script)],
        vec![
            "tradeoff",
            path(&script),
            "--knobs",
            "spp",
            "--size",
            "8x6",
            "--reference-spp",
            "2",
            "--baseline-spp",
            "1",
            "-o",
            path(&report),
        ],
    ];
    for args in &commands {
        let output = texl(args);
        let message = stderr(&output);
        assert_eq!(output.status.code(), Some(1), "{args:?}: {message}");
        assert!(
            message.contains("2 textures (red, green)") && message.contains("--texture"),
            "{args:?}: {message}"
        );
        // With --texture each takes the one named.
        let mut chosen = args.clone();
        chosen.extend(["--texture", "red"]);
        let output = texl(&chosen);
        assert!(output.status.success(), "{chosen:?}: {}", stderr(&output));
    }
    assert!(image.exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_file_without_textures_mentions_no_option() {
    let dir = scratch_dir(SUITE, "no_texture");
    let script = dir.join("helpers.texl");
    std::fs::write(&script, "fn f() -> float { 1.0 }\n").unwrap();
    let image = dir.join("x.png");
    for args in [
        vec!["render", path(&script), "-o", path(&image)],
        vec!["eval", path(&script), "--at", "0,0,0"],
    ] {
        let output = texl(&args);
        let message = stderr(&output);
        assert_eq!(output.status.code(), Some(1), "{message}");
        assert!(message.contains("declares no texture"), "{message}");
        assert!(!message.contains("--"), "{message}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn threads_over_the_maximum_are_refused_before_any_work() {
    let dir = scratch_dir(SUITE, "threads");
    let script = dir.join("flat.texl");
    std::fs::write(&script, "texture t() -> float { 0.5 }\n").unwrap();
    let image = dir.join("x.png");
    for args in [
        vec![
            "render",
            path(&script),
            "--threads",
            "100000000",
            "-o",
            path(&image),
        ],
        vec![
            "slice",
            path(&script),
            "--threads",
            "100000000",
            "-o",
            path(&image),
        ],
    ] {
        let started = std::time::Instant::now();
        let output = texl(&args);
        assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
        assert!(
            stderr(&output).contains("at most 1024"),
            "{}",
            stderr(&output)
        );
        assert!(started.elapsed().as_secs() < 20);
    }
    assert!(!image.exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn slice_too_large_says_too_large() {
    let dir = scratch_dir(SUITE, "slice_size");
    let script = dir.join("flat.texl");
    std::fs::write(&script, "texture t() -> float { 0.5 }\n").unwrap();
    let output = texl(&[
        "slice",
        path(&script),
        "--size",
        "99999x99999",
        "-o",
        path(&dir.join("x.png")),
    ]);
    let message = stderr(&output);
    assert_eq!(output.status.code(), Some(1), "{message}");
    assert!(message.contains("too large"), "{message}");
    assert!(!message.contains("no pixels"), "{message}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn noise_octaves_beyond_the_language_maximum_are_clamped_with_a_note() {
    let run = |octaves: &str| {
        let output = texl(&[
            "noise",
            "--at",
            "0.1,0.2,0.3",
            "--kind",
            "turbulence",
            "--octaves",
            octaves,
        ]);
        assert!(output.status.success(), "{}", stderr(&output));
        (
            String::from_utf8_lossy(&output.stdout).into_owned(),
            stderr(&output),
        )
    };
    let (huge, note) = run("1000000");
    let (most, quiet) = run("32");
    assert_eq!(huge, most);
    assert!(huge.trim().parse::<f64>().unwrap().is_finite(), "{huge}");
    assert!(note.contains("clamped to 32"), "{note}");
    assert!(quiet.is_empty(), "{quiet}");
}

#[test]
fn negative_numbers_reach_the_options_own_checks() {
    let dir = scratch_dir(SUITE, "negative");
    let script = dir.join("flat.texl");
    std::fs::write(&script, "texture t() -> float { 0.5 }\n").unwrap();
    let image = dir.join("x.png");
    let cases: [(Vec<&str>, &str); 5] = [
        (
            vec!["eval", path(&script), "--at", "0,0,0", "--footprint", "-1"],
            "--footprint must be",
        ),
        (
            vec!["slice", path(&script), "--scale", "-1", "-o", path(&image)],
            "--scale must be a positive number",
        ),
        (
            vec!["animate", path(&script), "--frames", "-1", "-o", "x.gif"],
            "--frames must be at least 1",
        ),
        (
            vec!["noise", "--at", "0,0,0", "--kind", "fbm", "--octaves", "-1"],
            "clamped to 0",
        ),
        (
            vec![
                "noise",
                "--at",
                "0,0,0",
                "--kind",
                "fbm",
                "--footprint",
                "-1",
            ],
            "--footprint must be",
        ),
    ];
    for (args, expected) in cases {
        let output = texl(&args);
        let message = stderr(&output);
        assert!(message.contains(expected), "{args:?}: {message}");
        assert!(!message.contains("unexpected argument"), "{message}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn invalid_utf8_gives_the_same_diagnostic_in_check_render_and_eval() {
    let dir = scratch_dir(SUITE, "utf8");
    let script = dir.join("bad.texl");
    std::fs::write(&script, b"texture t() -> float { 1.0 }\n// \xff\xfe\n").unwrap();
    let expected = format!(
        "error: cannot read {}: it is not valid UTF-8 (first bad byte at offset 32)\n",
        path(&script)
    );
    for args in [
        vec!["check", path(&script)],
        vec!["render", path(&script), "-o", path(&dir.join("x.png"))],
        vec!["eval", path(&script), "--at", "0,0,0"],
    ] {
        let output = texl(&args);
        assert_eq!(output.status.code(), Some(2), "{args:?}");
        assert_eq!(stderr(&output), expected, "{args:?}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn script_errors_in_render_are_not_prefixed_twice() {
    let dir = scratch_dir(SUITE, "prefix");
    let script = dir.join("broken.texl");
    std::fs::write(&script, "texture t() -> float { nope }\n").unwrap();
    let output = texl(&["render", path(&script), "-o", path(&dir.join("x.png"))]);
    let message = stderr(&output);
    assert_eq!(output.status.code(), Some(1), "{message}");
    assert!(message.contains("broken.texl:1:"), "{message}");
    assert!(!message.contains("error: Error"), "{message}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn render_summary_counts_the_compile_time() {
    let dir = scratch_dir(SUITE, "summary");
    let script = dir.join("flat.texl");
    std::fs::write(&script, "texture t() -> float { 0.5 }\n").unwrap();
    let output = texl(&[
        "render",
        path(&script),
        "--size",
        "4x4",
        "--spp",
        "1",
        "-o",
        path(&dir.join("x.png")),
    ]);
    let message = stderr(&output);
    assert!(output.status.success(), "{message}");
    // `…, 1 spp, TOTAL s (LOAD s loading and compiling, RENDER s rendering), …`
    let summary = message.lines().last().unwrap();
    let number_before = |text: &str, marker: &str| -> f64 {
        let (before, _) = text
            .split_once(marker)
            .unwrap_or_else(|| panic!("{summary}"));
        let start = before.rfind([' ', '(']).map_or(0, |i| i + 1);
        before[start..]
            .parse()
            .unwrap_or_else(|_| panic!("{summary}"))
    };
    let total = number_before(summary, " s (");
    let loading = number_before(summary, " s loading and compiling");
    let rendering = number_before(summary, " s rendering");
    assert!(total + 0.011 >= loading + rendering, "{summary}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A scene file given where a script belongs (`texl render scene.toml`)
/// is named as a scene, with the `--scene` spelling, by every command that
/// reads a script, instead of being lexed as texl.
#[test]
fn scene_file_given_as_a_script_says_use_scene() {
    let dir = scratch_dir(SUITE, "scene_as_script");
    let scene = dir.join("scene.toml");
    std::fs::write(
        &scene,
        "# a scene\n[camera]\nlook_from = [0, 0, 5]\nlook_at = [0, 0, 0]\nfov = 40\n",
    )
    .unwrap();
    let image = dir.join("x.png");
    for command in [
        vec!["render", path(&scene), "-o", path(&image)],
        vec!["check", path(&scene)],
        vec!["disasm", path(&scene)],
        vec!["params", path(&scene)],
    ] {
        let output = texl(&command);
        let text = stderr(&output);
        assert!(!output.status.success(), "{command:?}: {text}");
        assert!(
            text.contains("is a scene file (.toml)") && text.contains("--scene"),
            "{command:?}: {text}"
        );
        assert!(
            !text.contains("invalid colour literal"),
            "{command:?}: {text}"
        );
    }
    assert!(!image.exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// `texl tradeoff --set` binds the parameter in every render of the study:
/// the reference with `v=1` (a white sphere) is not the default's (black).
#[test]
fn tradeoff_binds_set_parameters() {
    let dir = scratch_dir(SUITE, "tradeoff_set");
    let script = dir.join("v.texl");
    std::fs::write(
        &script,
        "texture t(v: float = 0.0) -> color { rgb(v, v, v) }\n",
    )
    .unwrap();
    let reference = |name: &str, set: &[&str]| {
        let report = dir.join(name);
        let mut args = vec![
            "tradeoff",
            path(&script),
            "--knobs",
            "spp",
            "--size",
            "8x6",
            "--reference-spp",
            "2",
            "--baseline-spp",
            "1",
            "-o",
            path(&report),
        ];
        args.extend(set);
        let output = texl(&args);
        assert!(output.status.success(), "{args:?}: {}", stderr(&output));
        image::open(report.join("images/reference.png"))
            .unwrap()
            .to_rgb8()
    };
    let default = reference("default", &[]);
    let white = reference("white", &["--set", "v=1"]);
    let brightness =
        |image: &image::RgbImage| image.as_raw().iter().map(|&b| b as u64).sum::<u64>();
    assert!(
        brightness(&white) > brightness(&default),
        "--set v=1 was not bound"
    );
    let output = texl(&["tradeoff", path(&script), "--set", "nope=1", "--quick"]);
    assert_eq!(output.status.code(), Some(1), "{}", stderr(&output));
    assert!(
        stderr(&output).contains("unknown parameter `nope`"),
        "{}",
        stderr(&output)
    );
    std::fs::remove_dir_all(&dir).ok();
}
