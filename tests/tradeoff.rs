//! `texl tradeoff`, run as a user runs it: the report directory's rows,
//! the ordering of the measured errors, the figures, and bad input; and
//! the time-to-level and Pareto-front arithmetic on synthetic series.

mod common;

use common::rng::SplitMix64;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use texl::render::studies::tradeoff::frontier::{
    Point, TimeToLevel, pareto_front, psnr_levels, time_to_level,
};

fn texl() -> Command {
    Command::new(env!("CARGO_BIN_EXE_texl"))
}

fn scratch_directory(name: &str) -> PathBuf {
    let directory = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&directory);
    std::fs::create_dir_all(&directory).unwrap();
    directory
}

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

fn run(command: &mut Command) -> Output {
    let output = command.output().expect("texl runs");
    eprintln!("{}", String::from_utf8_lossy(&output.stderr));
    output
}

/// A small marble sphere on a plane: a `.texl` texture with band-limited
/// turbulence, a soft shadow, 48×36 pixels.
fn tiny_marble_scene(directory: &Path) -> PathBuf {
    let scene = directory.join("tiny_marble.toml");
    let texture = example("marble.texl");
    std::fs::write(
        &scene,
        format!(
            r#"[render]
size = [48, 36]
spp = 4

[camera]
look_from = [0, 1.6, 4.0]
look_at = [0, 0.8, 0]
fov = 40

[[lights]]
type = "sphere"
position = [3, 5, 3]
radius = 0.5
intensity = [50, 50, 50]
samples = 4

[materials.ground]
diffuse = [0.6, 0.6, 0.6]

[materials.marble]
model = "blinn_phong"
texture = {{ file = "{}" }}
bind = {{ diffuse = "color" }}

[[objects]]
shape = {{ type = "plane" }}
material = "ground"

[[objects]]
shape = {{ type = "sphere", radius = 0.8 }}
material = "marble"
translate = [0, 0.8, 0]
"#,
            texture.display().to_string().replace('\\', "/")
        ),
    )
    .unwrap();
    scene
}

/// One row of a knob's table: setting, seconds, speed-up, RMSE, PSNR, SSIM,
/// and for renders to a target, mean spp.
#[derive(Debug)]
struct Row {
    setting: String,
    seconds: f64,
    rmse: f64,
    psnr_db: f64,
    ssim: f64,
    mean_spp: Option<f64>,
}

/// The rows of the table headed `## ... (`knob`)`, or `None` if absent.
fn knob_rows(report: &str, knob: &str) -> Option<Vec<Row>> {
    let heading = format!("(`{knob}`)");
    let start = report
        .lines()
        .position(|line| line.starts_with("## ") && line.ends_with(&heading))?;
    let rows = report
        .lines()
        .skip(start + 1)
        .skip_while(|line| !line.starts_with('|'))
        .take_while(|line| line.starts_with('|'))
        .skip(2) // header and alignment rows
        .map(|line| {
            let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
            assert!(matches!(cells.len(), 6 | 7), "row `{line}`");
            let number = |cell: &str| -> f64 {
                let cell = cell.trim_end_matches('×');
                if cell == "inf" {
                    f64::INFINITY
                } else {
                    cell.parse()
                        .unwrap_or_else(|_| panic!("`{cell}` in `{line}`"))
                }
            };
            Row {
                setting: cells[0].to_string(),
                seconds: number(cells[1]),
                rmse: number(cells[3]),
                psnr_db: number(cells[4]),
                ssim: number(cells[5]),
                mean_spp: cells.get(6).map(|cell| number(cell)),
            }
        })
        .collect();
    Some(rows)
}

/// Runs `texl tradeoff --quick` on `scene` at `size` along `knobs`,
/// writing the report to `report_directory`.
fn quick_study(scene: &Path, size: &str, knobs: &str, report_directory: &Path) -> Output {
    run(texl()
        .arg("tradeoff")
        .arg("--scene")
        .arg(scene)
        .args(["--quick", "--size", size, "--knobs", knobs])
        .arg("-o")
        .arg(report_directory))
}

#[test]
fn quick_study_writes_the_tables_figures_and_images() {
    let directory = scratch_directory("tradeoff_quick");
    let scene = tiny_marble_scene(&directory);
    let report_directory = directory.join("report");
    let output = quick_study(&scene, "48x36", "spp,noise,bump,mode", &report_directory);
    assert!(output.status.success(), "exit {:?}", output.status);

    let report = std::fs::read_to_string(report_directory.join("report.md")).unwrap();
    assert!(
        report.contains("texl tradeoff --scene"),
        "command line:\n{report}"
    );
    assert!(
        report.contains("worker thread(s)"),
        "machine note:\n{report}"
    );

    // Samples per pixel: the quick settings, the baseline marked, and the
    // error falling as samples rise (PSNR up, within 0.5 dB of slack for
    // the reference's own noise).
    let spp = knob_rows(&report, "spp").expect("spp table");
    let settings: Vec<&str> = spp.iter().map(|row| row.setting.as_str()).collect();
    assert_eq!(settings, ["1", "4 *(baseline)*", "16"], "{report}");
    for pair in spp.windows(2) {
        assert!(
            pair[1].psnr_db > pair[0].psnr_db - 0.5,
            "PSNR must rise with spp: {spp:?}"
        );
        assert!(pair[1].rmse < pair[0].rmse * 1.06, "{spp:?}");
    }
    assert!(
        spp[2].psnr_db > spp[0].psnr_db + 3.0,
        "16 spp must be clearly better than 1 spp: {spp:?}"
    );
    for row in &spp {
        assert!(
            row.seconds > 0.0 && row.ssim > 0.0 && row.ssim <= 1.0,
            "{row:?}"
        );
        assert!(row.psnr_db.is_finite(), "{row:?}");
    }

    // Value noise is a different texture from Perlin's gradient noise: the
    // quality plumbing must reach the VM, so its error is far above the
    // baseline's.
    let noise = knob_rows(&report, "noise").expect("noise table");
    let bases: Vec<&str> = noise.iter().map(|row| row.setting.as_str()).collect();
    assert_eq!(
        bases,
        ["value-linear", "gradient-quintic *(baseline)*"],
        "{report}"
    );
    assert!(noise[0].rmse > 1.5 * noise[1].rmse, "{noise:?}");

    // The integrator knob has both settings; the scene has no bump, so the
    // bump knob is listed as skipped with its reason, not as a table.
    let mode = knob_rows(&report, "mode").expect("mode table");
    let modes: Vec<&str> = mode.iter().map(|row| row.setting.as_str()).collect();
    assert_eq!(modes, ["trace *(baseline)*", "raster"], "{report}");
    assert!(knob_rows(&report, "bump").is_none(), "{report}");
    assert!(
        report.contains("- `bump`: no material has a bump."),
        "{report}"
    );

    // The figures decode, and the SVG is a whole document with text.
    for (name, minimum_width) in [("tradeoff.png", 400), ("contact_sheet.png", 100)] {
        let image = image::open(report_directory.join(name))
            .unwrap_or_else(|error| panic!("{name}: {error}"));
        assert!(
            image.width() >= minimum_width,
            "{name} is {}",
            image.width()
        );
    }
    let svg = std::fs::read_to_string(report_directory.join("tradeoff.svg")).unwrap();
    assert!(
        svg.trim_start().starts_with("<svg"),
        "{}",
        &svg[..80.min(svg.len())]
    );
    assert!(svg.trim_end().ends_with("</svg>"));
    assert!(
        svg.contains("<text") && svg.contains("spp"),
        "legend text in the SVG"
    );

    // Every setting's image, at the study's size.
    for name in ["reference", "baseline", "spp-1", "spp-16", "mode-raster"] {
        let image = image::open(report_directory.join("images").join(format!("{name}.png")))
            .unwrap_or_else(|error| panic!("{name}: {error}"));
        assert_eq!((image.width(), image.height()), (48, 36), "{name}");
    }
    // Nothing half-written is left beside the report.
    let leftovers: Vec<String> = std::fs::read_dir(&directory)
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

/// Runs a quick study of `knob` on an example scene; returns its rows.
fn quick_knob_rows(scene: &str, knob: &str, size: &str) -> Vec<Row> {
    let directory = scratch_directory(&format!("tradeoff_{knob}"));
    let report_directory = directory.join("report");
    let output = quick_study(&example(scene), size, knob, &report_directory);
    assert!(output.status.success());
    let report = std::fs::read_to_string(report_directory.join("report.md")).unwrap();
    knob_rows(&report, knob).unwrap_or_else(|| panic!("no {knob} table:\n{report}"))
}

#[test]
fn bump_knob_is_measured_on_a_bumped_scene() {
    let bump = quick_knob_rows("bumpy_sphere.toml", "bump", "32x32");
    let settings: Vec<&str> = bump.iter().map(|row| row.setting.as_str()).collect();
    assert_eq!(settings, ["fd", "ad"], "{bump:?}");
}

#[test]
fn mip_knob_is_measured_on_an_image_texture_scene_and_changes_the_image() {
    let mip = quick_knob_rows("checkerboard_mip.toml", "mip", "64x48");
    let settings: Vec<&str> = mip.iter().map(|row| row.setting.as_str()).collect();
    assert_eq!(settings, ["on *(baseline)*", "off"], "{mip:?}");
    assert_ne!(mip[0].rmse, mip[1].rmse, "{mip:?}");
}

#[test]
fn a_second_run_replaces_the_report_whole() {
    let directory = scratch_directory("tradeoff_replace");
    let scene = tiny_marble_scene(&directory);
    let report_directory = directory.join("report");
    let run_study = || {
        run(texl()
            .arg("tradeoff")
            .arg("--scene")
            .arg(&scene)
            .arg("--quick")
            .arg("--size")
            .arg("16x12")
            .arg("--knobs")
            .arg("spp")
            .arg("-o")
            .arg(&report_directory))
    };
    let first = run_study();
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    // A file only the earlier report has must not survive the second run.
    std::fs::write(report_directory.join("stale.txt"), "from an earlier run").unwrap();
    let second = run_study();
    assert!(
        second.status.success(),
        "{}",
        String::from_utf8_lossy(&second.stderr)
    );
    assert!(report_directory.join("report.md").is_file());
    assert!(!report_directory.join("stale.txt").exists());
}

#[test]
fn a_missing_scene_is_an_input_error() {
    let directory = scratch_directory("tradeoff_missing");
    let output = run(texl()
        .arg("tradeoff")
        .arg("--scene")
        .arg(directory.join("no_such_scene.toml"))
        .arg("--quick")
        .arg("-o")
        .arg(directory.join("report")));
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("no_such_scene.toml") && stderr.contains("no such file"),
        "{stderr}"
    );
    assert!(!directory.join("report").exists());
}

#[test]
fn an_unknown_knob_is_a_usage_error_listing_the_knobs() {
    let directory = scratch_directory("tradeoff_bad_knob");
    let scene = tiny_marble_scene(&directory);
    let output = run(texl()
        .arg("tradeoff")
        .arg("--scene")
        .arg(&scene)
        .arg("--knobs")
        .arg("spp,sharpness")
        .arg("-o")
        .arg(directory.join("report")));
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("`sharpness`"), "{stderr}");
    assert!(
        stderr.contains("spp, adaptive, band-limit, octaves"),
        "{stderr}"
    );
    assert!(!directory.join("report").exists());
}

#[test]
fn a_texture_with_errors_is_an_input_error() {
    let directory = scratch_directory("tradeoff_bad_texture");
    let texture = directory.join("broken.texl");
    std::fs::write(&texture, "texture broken() -> color { rgb(1.0, 2.0) + }\n").unwrap();
    let output = run(texl()
        .arg("tradeoff")
        .arg(&texture)
        .arg("--quick")
        .arg("-o")
        .arg(directory.join("report")));
    assert_eq!(output.status.code(), Some(1));
    assert!(!directory.join("report").exists());
}

/// Issue #7: `texl tradeoff` runs on every example scene. Each quick study
/// must exit 0 and write a report whose spp table has a finite-PSNR row for
/// every spp setting (so a scene the tool cannot render, or renders as
/// NaN, fails here).
#[test]
fn a_quick_study_runs_on_every_example_scene() {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(&examples)
        .unwrap()
        .map(|entry| entry.unwrap().path())
        .filter(|path| path.extension().is_some_and(|e| e == "toml"))
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 10, "found only {} scenes", scenes.len());
    let directory = scratch_directory("tradeoff_every_example");
    for scene in &scenes {
        let stem = scene.file_stem().unwrap().to_string_lossy().into_owned();
        let out = directory.join(&stem);
        let output = run(texl()
            .arg("tradeoff")
            .arg("--scene")
            .arg(scene)
            .args(["--quick", "--knobs", "spp,mode", "--size", "48x36"])
            .arg("-o")
            .arg(&out));
        assert!(output.status.success(), "{stem}: tradeoff failed");
        let report = std::fs::read_to_string(out.join("report.md")).unwrap();
        let rows = knob_rows(&report, "spp").unwrap_or_else(|| panic!("{stem}: no spp table"));
        assert!(rows.len() >= 2, "{stem}: {} spp rows", rows.len());
        for row in &rows {
            assert!(
                row.psnr_db.is_finite() && row.psnr_db > 5.0 && row.rmse.is_finite(),
                "{stem}: spp {} PSNR {}",
                row.setting,
                row.psnr_db
            );
        }
    }
}

fn point(seconds: f64, psnr_db: f64) -> Point {
    Point { seconds, psnr_db }
}

fn assert_close(actual: Option<f64>, expected: f64) {
    let actual = actual.expect("reached");
    assert!(
        (actual - expected).abs() <= 1e-12 * expected,
        "{actual} against {expected}"
    );
}

#[test]
fn time_to_level_interpolates_psnr_against_log_time_between_settings() {
    // Three settings, each 4× the time of the one before and 6 dB better.
    let series = [point(0.1, 30.0), point(0.4, 36.0), point(1.6, 42.0)];
    // A measured setting that reaches the level exactly counts as itself.
    assert_eq!(
        time_to_level(&series, 36.0),
        TimeToLevel::Measured {
            seconds: 0.4,
            setting: 1
        }
    );
    // Below every setting: the cheapest one.
    assert_eq!(
        time_to_level(&series, 25.0),
        TimeToLevel::Measured {
            seconds: 0.1,
            setting: 0
        }
    );
    // Between settings: the fraction of the way in PSNR is the fraction of
    // the way in log time.
    let at_33 = time_to_level(&series, 33.0);
    assert!(
        matches!(at_33, TimeToLevel::Interpolated { from: 0, to: 1, .. }),
        "{at_33:?}"
    );
    let fraction = (33.0 - 30.0) / (36.0 - 30.0);
    assert_close(at_33.seconds(), 0.1 * (0.4f64 / 0.1).powf(fraction));
    let fraction = (40.5 - 36.0) / (42.0 - 36.0);
    assert_close(
        time_to_level(&series, 40.5).seconds(),
        0.4 * (1.6f64 / 0.4).powf(fraction),
    );
    // Beyond the best setting.
    assert_eq!(time_to_level(&series, 42.5), TimeToLevel::NotReached);
    assert_eq!(time_to_level(&[], 30.0), TimeToLevel::NotReached);
}

#[test]
fn time_to_level_is_the_least_time_along_a_series_that_is_not_monotone() {
    // Settings in knob order whose time does not rise with PSNR: every
    // crossing of the level counts, the cheapest wins.
    let series = [point(0.3, 38.0), point(0.1, 28.0), point(0.2, 33.0)];
    let first_crossing = 0.3 * (0.1f64 / 0.3).powf((30.0 - 38.0) / (28.0 - 38.0));
    let second_crossing = 0.1 * (0.2f64 / 0.1).powf((30.0 - 28.0) / (33.0 - 28.0));
    assert!(first_crossing < second_crossing && first_crossing < 0.2);
    let time = time_to_level(&series, 30.0);
    assert!(
        matches!(time, TimeToLevel::Interpolated { from: 0, to: 1, .. }),
        "{time:?}"
    );
    assert_close(time.seconds(), first_crossing);
    // A render identical to the reference (infinite PSNR) is not
    // interpolated towards: it reaches every level at its own time.
    let series = [point(0.1, 30.0), point(0.2, f64::INFINITY)];
    assert_eq!(
        time_to_level(&series, 40.0),
        TimeToLevel::Measured {
            seconds: 0.2,
            setting: 1
        }
    );
}

#[test]
fn psnr_levels_are_five_multiples_of_five_up_to_the_best_finite_psnr() {
    let levels = psnr_levels([31.2, 52.7, f64::INFINITY, 18.0].into_iter());
    assert_eq!(levels, [30.0, 35.0, 40.0, 45.0, 50.0]);
    assert_eq!(psnr_levels([12.0].into_iter()), [5.0, 10.0]);
    assert!(psnr_levels([f64::INFINITY].into_iter()).is_empty());
}

#[test]
fn pareto_front_excludes_dominated_points_and_keeps_ties() {
    let points = [
        point(1.0, 30.0),     // 0: the fastest
        point(2.0, 35.0),     // 1
        point(2.0, 33.0),     // 2: as fast as 1, worse
        point(3.0, 35.0),     // 3: as good as 1, slower
        point(4.0, 40.0),     // 4
        point(4.0, 40.0),     // 5: equal to 4: neither dominates
        point(5.0, 39.0),     // 6: slower and worse than 4
        point(0.5, f64::NAN), // 7: no PSNR
        point(6.0, 45.0),     // 8: the most accurate
        point(0.9, 29.0),     // 9: faster than 0, worse: on the front
        point(7.0, 44.0),     // 10: dominated by 8
    ];
    assert_eq!(pareto_front(&points), [9, 0, 1, 4, 5, 8]);
    assert!(pareto_front(&[]).is_empty());

    // On random sets: no front point is dominated by any point, and every
    // other point is dominated by one on the front.
    let mut rng = SplitMix64(7);
    let dominates = |p: &Point, q: &Point| {
        p.seconds <= q.seconds
            && p.psnr_db >= q.psnr_db
            && (p.seconds < q.seconds || p.psnr_db > q.psnr_db)
    };
    for _ in 0..50 {
        // Coarse values, so ties in time or PSNR happen.
        let points: Vec<Point> = (0..30)
            .map(|_| {
                let seconds = (rng.unit() * 8.0).round() / 4.0;
                point(seconds, (rng.unit() * 12.0).round() + 20.0)
            })
            .collect();
        let front = pareto_front(&points);
        for (index, candidate) in points.iter().enumerate() {
            let dominated = points.iter().any(|other| dominates(other, candidate));
            assert_eq!(front.contains(&index), !dominated, "{candidate:?}");
        }
        for pair in front.windows(2) {
            assert!(points[pair[0]].seconds <= points[pair[1]].seconds);
        }
    }
}

/// The cells of the table under the heading `## TITLE`, header row first.
fn section_table(report: &str, title: &str) -> Vec<Vec<String>> {
    let heading = format!("## {title}");
    report
        .lines()
        .skip_while(|line| *line != heading)
        .skip(1)
        .skip_while(|line| !line.starts_with('|'))
        .take_while(|line| line.starts_with('|'))
        .enumerate()
        .filter(|(index, _)| *index != 1) // the alignment row
        .map(|(_, line)| {
            line.trim_matches('|')
                .split('|')
                .map(|cell| cell.trim().to_string())
                .collect()
        })
        .collect()
}

#[test]
fn a_quick_study_measures_adaptive_beside_fixed_spp_with_its_front() {
    let directory = scratch_directory("tradeoff_adaptive");
    let scene = tiny_marble_scene(&directory);
    let report_directory = directory.join("report");
    let output = quick_study(&scene, "32x24", "spp,adaptive", &report_directory);
    assert!(output.status.success(), "exit {:?}", output.status);
    let report = std::fs::read_to_string(report_directory.join("report.md")).unwrap();

    // The adaptive series: its quick targets, each with a mean sample
    // count, more samples for the higher target, a finite PSNR.
    let adaptive = knob_rows(&report, "adaptive").expect("adaptive table");
    let targets: Vec<&str> = adaptive.iter().map(|row| row.setting.as_str()).collect();
    assert_eq!(targets, ["35dB", "45dB"], "{report}");
    let spp: Vec<f64> = adaptive
        .iter()
        .map(|row| row.mean_spp.expect("mean spp column"))
        .collect();
    assert!(
        spp[0] >= 2.0 && spp[0] <= spp[1] && spp[1] <= 1024.0,
        "{adaptive:?}"
    );
    for row in &adaptive {
        assert!(row.psnr_db.is_finite() && row.seconds > 0.0, "{row:?}");
    }
    assert!(
        knob_rows(&report, "spp")
            .unwrap()
            .iter()
            .all(|row| row.mean_spp.is_none()),
        "{report}"
    );

    // The time-to-level table has both series, and a level of its own
    // that the best render reaches; the comparison line follows it.
    let table = section_table(&report, "Time to reach a PSNR");
    assert_eq!(table[0][0], "knob", "{report}");
    let knobs: Vec<&str> = table[1..].iter().map(|row| row[0].as_str()).collect();
    assert_eq!(knobs, ["spp", "adaptive"], "{report}");
    let last = table[0].len() - 1;
    assert!(
        table[1..].iter().any(|row| row[last] != "not reached"),
        "{report}"
    );
    assert!(
        report.contains("Adaptive against fixed spp, time to the same PSNR"),
        "{report}"
    );
    // The time printed for a level a setting reaches itself is that
    // setting's time in its table.
    let spp_rows = knob_rows(&report, "spp").unwrap();
    for cell in &table[1][1..] {
        if let Some(setting) = cell.strip_suffix(')').filter(|_| !cell.starts_with('≈')) {
            let (seconds, label) = setting.split_once(" (").expect(cell);
            let row = spp_rows
                .iter()
                .find(|row| row.setting.trim_end_matches(" *(baseline)*") == label)
                .expect(cell);
            assert_eq!(seconds.parse::<f64>().unwrap(), row.seconds, "{cell}");
        }
    }

    // The front: renders of the study, none beaten on both time and PSNR
    // by any row of the tables.
    let front = section_table(&report, "Pareto front");
    assert_eq!(front[0], ["render", "time (s)", "PSNR (dB)"], "{report}");
    assert!(front.len() >= 2, "{report}");
    let rows: Vec<Row> = ["spp", "adaptive"]
        .into_iter()
        .flat_map(|knob| knob_rows(&report, knob).unwrap())
        .collect();
    for entry in &front[1..] {
        let (seconds, psnr_db): (f64, f64) = (entry[1].parse().unwrap(), entry[2].parse().unwrap());
        for row in &rows {
            assert!(
                !(row.seconds < seconds && row.psnr_db > psnr_db),
                "{row:?} beats front entry {entry:?}"
            );
        }
    }

    // The plot is still written, the front in its legend.
    let image = image::open(report_directory.join("tradeoff.png")).unwrap();
    assert!(image.width() >= 400);
    let svg = std::fs::read_to_string(report_directory.join("tradeoff.svg")).unwrap();
    assert!(
        svg.contains("Pareto front") && svg.contains("adaptive"),
        "legend"
    );
    assert!(
        report_directory
            .join("images")
            .join("adaptive-45dB.png")
            .is_file()
    );
    // The CLI summary prints the same tables.
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("## Time to reach a PSNR") && stderr.contains("## Pareto front"),
        "{stderr}"
    );
}
