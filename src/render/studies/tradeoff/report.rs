//! The report directory of a study:
//!
//! ```text
//! report.md            the time to reach each PSNR level per knob, the
//!                      Pareto front, one Markdown table per knob, the
//!                      command, the machine
//! tradeoff.svg / .png  time vs PSNR, log time, one curve per knob, the
//!                      Pareto front marked
//! contact_sheet.png    every image, labelled, one row per knob
//! images/              reference.png, baseline.png, <knob>-<setting>.png
//! ```
//!
//! The whole directory is written beside its final place and renamed into
//! it when complete, so a failed or interrupted run never leaves a
//! half-written report (an older report is replaced only at that moment,
//! and only a directory holding [`REPORT_MARKER`] counts as one).

use super::figures;
use super::frontier::{TimeToLevel, run_front, run_time_to_levels};
use super::knobs::RenderSetup;
use super::run::{KnobOutcome, MeasuredRender, TradeoffRun};
use crate::noise::NoiseBasis;
use crate::render::film::{Image, write_image};
use crate::render::integrate::options::RenderMode;
use crate::render::studies::metrics::format_psnr;
use crate::render::texturing::bump::BumpMethod;
use crate::render::texturing::texl::Precision;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Why the report could not be written.
#[derive(Debug)]
pub struct WriteReportError {
    pub path: PathBuf,
    pub message: String,
}

impl std::fmt::Display for WriteReportError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.message)
    }
}

impl std::error::Error for WriteReportError {}

/// The file name of a setting's image: `spp-4.png`.
pub fn image_file_name(render: &MeasuredRender) -> String {
    format!("{}-{}.png", render.knob, render.label)
}

/// The file every report directory holds, so `texl tradeoff -o DIR` can
/// tell a previous report (replaced) from any other directory (refused).
pub const REPORT_MARKER: &str = ".texl-tradeoff";

/// Checks, before the study runs, that `directory` can receive a report:
/// absent (its parents are created), or a previous report.
pub fn check_report_directory(directory: &Path) -> Result<(), WriteReportError> {
    // Missing parents are created at write time: check the topmost missing
    // one can be made.
    let topmost_missing = directory
        .ancestors()
        .filter(|ancestor| !ancestor.as_os_str().is_empty())
        .take_while(|ancestor| !ancestor.exists())
        .last()
        .unwrap_or(directory);
    crate::files::check_output_directory_path(topmost_missing, REPORT_MARKER).map_err(|error| {
        WriteReportError {
            path: directory.to_path_buf(),
            message: without_path_prefix(&error, topmost_missing),
        }
    })
}

/// An output error's text without its leading `PATH: ` (the report error
/// adds the path itself).
fn without_path_prefix(error: &crate::files::OutputError, path: &Path) -> String {
    let text = error.to_string();
    let prefix = format!("{}: ", path.display());
    text.strip_prefix(&prefix).unwrap_or(&text).to_string()
}

/// Writes the report for `run` into `directory`; `command_line` is quoted
/// at its top so the figures can be regenerated.
///
/// The report is written into a fresh directory of random name beside
/// `directory` (`files::OutputDirectory`) and put in place when complete;
/// an existing `directory` is replaced only when it is a previous report
/// (it holds [`REPORT_MARKER`]), never any other directory or file.
pub fn write_report(
    run: &TradeoffRun,
    directory: &Path,
    command_line: &str,
) -> Result<(), WriteReportError> {
    let fail = |path: &Path, message: String| WriteReportError {
        path: path.to_path_buf(),
        message,
    };
    if directory.file_name().is_none() {
        return Err(fail(directory, "not a directory name".to_string()));
    }
    if let Some(parent) = directory.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|error| fail(parent, error.to_string()))?;
    }
    let output = crate::files::OutputDirectory::create(directory, REPORT_MARKER)
        .map_err(|error| fail(directory, without_path_prefix(&error, directory)))?;
    write_contents(run, output.contents(), command_line)?;
    output
        .commit()
        .map_err(|error| fail(directory, without_path_prefix(&error, directory)))
}

fn write_contents(
    run: &TradeoffRun,
    directory: &Path,
    command_line: &str,
) -> Result<(), WriteReportError> {
    let fail = |path: &Path, message: String| WriteReportError {
        path: path.to_path_buf(),
        message,
    };
    let images = directory.join("images");
    std::fs::create_dir_all(&images).map_err(|error| fail(&images, error.to_string()))?;
    let save = |image: &Image, file_name: &str| {
        let path = images.join(file_name);
        write_image(image, &path).map_err(|error| fail(&path, error.to_string()))
    };
    save(&run.reference_image, "reference.png")?;
    let mut baseline_saved = false;
    for result in &run.knobs {
        if let KnobOutcome::Measured(renders) = &result.outcome {
            for render in renders {
                if render.is_baseline && !baseline_saved {
                    save(&render.image, "baseline.png")?;
                    baseline_saved = true;
                }
                save(&render.image, &image_file_name(render))?;
            }
        }
    }
    for (file_name, write) in [
        (
            "tradeoff.svg",
            figures::write_plot_svg as fn(&TradeoffRun, &Path) -> Result<(), String>,
        ),
        ("tradeoff.png", figures::write_plot_png),
        ("contact_sheet.png", figures::write_contact_sheet),
    ] {
        let path = directory.join(file_name);
        write(run, &path).map_err(|message| fail(&path, message))?;
    }
    let path = directory.join("report.md");
    std::fs::write(&path, markdown(run, command_line))
        .map_err(|error| fail(&path, error.to_string()))
}

/// A setup in words, for the report's header.
pub fn describe_setup(setup: &RenderSetup) -> String {
    let texture = &setup.quality.texture;
    let noise_basis = match texture.noise_basis {
        NoiseBasis::ValueLinear => "value-linear",
        NoiseBasis::ValueCubic => "value-cubic",
        NoiseBasis::GradientCubicFade => "gradient-cubic",
        NoiseBasis::GradientQuintic => "gradient-quintic",
    };
    let precision = match texture.precision {
        Precision::F32 => "f32",
        Precision::F64 => "f64",
    };
    format!(
        "{} spp, {}, {noise_basis} noise, band-limiting {}, octave cap {}, {precision} textures, bump {}, mip-mapping {}",
        setup.samples_per_pixel,
        match setup.mode {
            RenderMode::Trace => "traced",
            RenderMode::Raster => "rasterized",
        },
        if texture.band_limit { "on" } else { "off" },
        texture
            .octave_cap
            .map_or("none".to_string(), |cap| cap.to_string()),
        match setup.quality.bump_method {
            None => "as the scene says",
            Some(BumpMethod::FiniteDifference) => "FD",
            Some(BumpMethod::AutomaticDifferentiation) => "AD",
        },
        if setup.quality.mip_mapping {
            "on"
        } else {
            "off"
        },
    )
}

/// Today's date (UTC) as YYYY-MM-DD, from the system clock (Howard
/// Hinnant's days-to-civil algorithm; no calendar crate needed for this).
fn utc_date_today() -> String {
    let seconds = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |elapsed| elapsed.as_secs());
    utc_date_of_unix_seconds(seconds)
}

fn utc_date_of_unix_seconds(seconds: u64) -> String {
    let days = (seconds / 86_400) as i64 + 719_468;
    let era = days.div_euclid(146_097);
    let day_of_era = days.rem_euclid(146_097);
    let year_of_era =
        (day_of_era - day_of_era / 1460 + day_of_era / 36_524 - day_of_era / 146_096) / 365;
    let day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
    let month_index = (5 * day_of_year + 2) / 153;
    let day = day_of_year - (153 * month_index + 2) / 5 + 1;
    let month = if month_index < 10 {
        month_index + 3
    } else {
        month_index - 9
    };
    let year = year_of_era + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02}")
}

/// One cell of the time-to-level table: seconds, and the setting that
/// reaches the level (or the two it is interpolated between).
fn time_to_level_cell(time: &TimeToLevel, renders: &[&MeasuredRender]) -> String {
    match *time {
        TimeToLevel::Measured { seconds, setting } => {
            format!("{seconds:.3} ({})", renders[setting].label)
        }
        TimeToLevel::Interpolated { seconds, from, to } => format!(
            "≈{seconds:.3} ({}→{})",
            renders[from].label, renders[to].label
        ),
        TimeToLevel::NotReached => "not reached".to_string(),
    }
}

/// The time-to-level section: per measured knob, the least time at which
/// it reaches each of the study's PSNR levels, and adaptive against fixed
/// spp where both were measured.
pub fn time_to_level_markdown(run: &TradeoffRun) -> String {
    let (levels, rows) = run_time_to_levels(run);
    let mut text = String::new();
    if levels.is_empty() {
        return text;
    }
    let _ = writeln!(
        text,
        "## Time to reach a PSNR\n\nThe least render time (s) at which each knob's settings reach the \
         PSNR, with the setting that does; ≈ marks a time interpolated between two consecutive \
         settings (PSNR linear in log time). Levels: five multiples of 5 dB up to the best that \
         fixed spp reaches.\n"
    );
    let _ = write!(text, "| knob |");
    for level in &levels {
        let _ = write!(text, " {level:.0} dB |");
    }
    let _ = writeln!(text, "\n|---|{}", "--:|".repeat(levels.len()));
    let series = super::frontier::run_series(run);
    for ((name, times), (_, renders)) in rows.iter().zip(&series) {
        let renders: Vec<&MeasuredRender> = renders.iter().collect();
        let _ = write!(text, "| {name} |");
        for time in times {
            let _ = write!(text, " {} |", time_to_level_cell(time, &renders));
        }
        text.push('\n');
    }
    let row = |knob: &str| rows.iter().find(|(name, _)| *name == knob);
    if let (Some((_, fixed)), Some((_, adaptive))) = (row("spp"), row("adaptive")) {
        let ratios: Vec<String> = levels
            .iter()
            .zip(fixed.iter().zip(adaptive))
            .filter_map(|(level, (fixed, adaptive))| {
                Some(format!(
                    "{level:.0} dB {:.2}×",
                    adaptive.seconds()? / fixed.seconds()?.max(1e-12)
                ))
            })
            .collect();
        let _ = writeln!(
            text,
            "\nAdaptive against fixed spp, time to the same PSNR (adaptive / fixed; above 1 \
             adaptive is slower): {}.",
            if ratios.is_empty() {
                "no level both reach".to_string()
            } else {
                ratios.join(", ")
            }
        );
    }
    text.push('\n');
    text
}

/// The Pareto front section: the renders no other beats on both time and
/// PSNR, over every knob, by time.
pub fn pareto_front_markdown(run: &TradeoffRun) -> String {
    let mut text = String::new();
    let front = run_front(run);
    if front.is_empty() {
        return text;
    }
    let _ = writeln!(
        text,
        "## Pareto front\n\nThe renders no other render of the study beats on both time and PSNR \
         (over every knob; squares on the plot), fastest first.\n\n\
         | render | time (s) | PSNR (dB) |\n|---|--:|--:|"
    );
    for render in front {
        let name = if render.is_baseline {
            "baseline".to_string()
        } else {
            format!("{}={}", render.knob, render.label)
        };
        let _ = writeln!(
            text,
            "| {name} | {:.3} | {} |",
            render.time.as_secs_f64(),
            format_psnr(render.error.psnr_db)
        );
    }
    text.push('\n');
    text
}

/// The report's Markdown.
pub fn markdown(run: &TradeoffRun, command_line: &str) -> String {
    let mut text = String::new();
    let baseline_seconds = run.baseline_time.as_secs_f64();
    let _ = writeln!(text, "# texl tradeoff: {}\n", run.scene_name);
    let _ = writeln!(text, "Produced by:\n\n```sh\n{command_line}\n```\n");
    let _ = writeln!(
        text,
        "Machine: {} worker thread(s), {} (UTC); each time is the fastest of {} render(s) \
         (the reference: one), texture compilation excluded. Image {}x{}.\n",
        run.threads,
        utc_date_today(),
        run.repeats,
        run.width,
        run.height
    );
    let _ = writeln!(
        text,
        "- **Reference** ({:.2} s): {}.",
        run.reference_time.as_secs_f64(),
        describe_setup(&run.reference_setup)
    );
    let _ = writeln!(
        text,
        "- **Baseline** ({baseline_seconds:.3} s): {}. Each knob below changes one thing from it; \
         its row marked *(baseline)* is the baseline render itself.",
        describe_setup(&run.baseline_setup)
    );
    let _ = writeln!(
        text,
        "- Errors are against the reference: RMSE and PSNR (peak 1.0) in linear colour, SSIM \
         (Wang et al. 2004, 11×11 Gaussian window) on the displayed luma. Speed-up is baseline \
         time / time.\n"
    );
    let _ = writeln!(
        text,
        "![render time vs PSNR, one curve per knob, the Pareto front marked](tradeoff.svg)\n"
    );
    text.push_str(&time_to_level_markdown(run));
    text.push_str(&pareto_front_markdown(run));
    let mut skipped = Vec::new();
    for result in &run.knobs {
        match &result.outcome {
            KnobOutcome::Skipped(reason) => skipped.push((result.knob.name, *reason)),
            KnobOutcome::Measured(renders) => {
                // Renders to a target have a sample count of their own.
                let adaptive = renders.iter().any(|render| render.mean_spp.is_some());
                let _ = writeln!(
                    text,
                    "## {} (`{}`)\n\n| setting | time (s) | speed-up | RMSE | PSNR (dB) | SSIM |{}\n|---|--:|--:|--:|--:|--:|{}",
                    result.knob.title,
                    result.knob.name,
                    if adaptive { " mean spp |" } else { "" },
                    if adaptive { "--:|" } else { "" },
                );
                let mut notes = Vec::new();
                for render in renders {
                    let seconds = render.time.as_secs_f64();
                    let _ = writeln!(
                        text,
                        "| {}{} | {:.3} | {:.2}× | {:.5} | {} | {:.4} |{}",
                        render.label,
                        if render.is_baseline {
                            " *(baseline)*"
                        } else {
                            ""
                        },
                        seconds,
                        baseline_seconds / seconds.max(1e-9),
                        render.error.rmse,
                        format_psnr(render.error.psnr_db),
                        render.error.ssim,
                        match (adaptive, render.mean_spp) {
                            (false, _) => String::new(),
                            (true, Some(spp)) => format!(" {spp:.1} |"),
                            (true, None) => format!(" {} |", render.setup.samples_per_pixel),
                        }
                    );
                    if render.bad_samples > 0 {
                        notes.push(format!(
                            "`{}`: {} NaN or infinite samples were replaced by black.",
                            render.label, render.bad_samples
                        ));
                    }
                    if render.ad_fallback_batches > 0 {
                        notes.push(format!(
                            "`{}`: {} shading batches asked for AD bump and fell back to finite \
                             differences (the texture has no gradient).",
                            render.label, render.ad_fallback_batches
                        ));
                    }
                }
                let _ = writeln!(text, "\n{}\n", result.knob.note);
                for note in notes {
                    let _ = writeln!(text, "- {note}");
                }
                if text.ends_with(".\n") {
                    text.push('\n');
                }
            }
        }
    }
    if !skipped.is_empty() {
        let _ = writeln!(text, "## Knobs not varied\n");
        for (name, reason) in skipped {
            let _ = writeln!(text, "- `{name}`: {reason}.");
        }
        text.push('\n');
    }
    let _ = writeln!(
        text,
        "## Images\n\n![every setting, one row per knob](contact_sheet.png)\n\n\
         Each setting's image is `images/<knob>-<setting>.png`; the reference is \
         `images/reference.png`, the baseline `images/baseline.png`."
    );
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_dates_match_known_days() {
        // Checked with `date -u -d @SECONDS +%F`.
        assert_eq!(utc_date_of_unix_seconds(0), "1970-01-01");
        assert_eq!(utc_date_of_unix_seconds(951_782_400), "2000-02-29");
        assert_eq!(utc_date_of_unix_seconds(1_700_000_000), "2023-11-14");
        assert_eq!(utc_date_of_unix_seconds(4_107_542_399), "2100-02-28");
    }
}
