//! The study's figures: the time-vs-PSNR plot (plotters, SVG and PNG, log
//! time, one curve per knob, the Pareto front over all of them marked and
//! joined) and the labelled contact sheet.
//!
//! Text is drawn with DejaVu Sans Mono, compiled into the binary
//! (`DejaVuSansMono.ttf`, Bitstream Vera licence beside it) and registered
//! with plotters' `ab_glyph` backend, so no system font or fontconfig is
//! needed and the figures are the same on every machine.

use super::frontier::run_front;
use super::run::{KnobOutcome, MeasuredRender, TradeoffRun};
use crate::render::film::{Image, linear_to_srgb};
use crate::render::studies::metrics::format_psnr;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

static FONT_BYTES: &[u8] = include_bytes!("DejaVuSansMono.ttf");

/// The family every figure's text uses, registered once per process.
const FONT_FAMILY: &str = "sans-serif";

fn register_font() -> Result<(), String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, FONT_BYTES)
                .map_err(|_| "the bundled plot font does not parse".to_string())
        })
        .clone()
}

/// Plot size in pixels (and SVG user units).
pub const PLOT_SIZE: (u32, u32) = (900, 600);

/// A knob's curve: its name and (seconds, PSNR, setting label, is the
/// baseline) points.
struct Curve {
    name: String,
    points: Vec<(f64, f64, String, bool)>,
}

/// The PSNR axis: the measured finite range, padded. An infinite PSNR (a
/// setting identical to the reference) has no place on it and is drawn on
/// its top edge; the report tables give the exact value.
struct PsnrAxis {
    range: std::ops::Range<f64>,
}

impl PsnrAxis {
    fn covering(values: impl Iterator<Item = f64>) -> Self {
        let (low, high) = values
            .filter(|psnr| psnr.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(low, high), psnr| {
                (low.min(psnr), high.max(psnr))
            });
        if !low.is_finite() {
            return PsnrAxis { range: 0.0..60.0 };
        }
        // Room above for the setting labels, and at least 10 dB shown.
        let (low, high) = (low - 2.0, (high + 3.0).max(low + 10.0));
        PsnrAxis { range: low..high }
    }

    fn place(&self, psnr_db: f64) -> f64 {
        psnr_db.clamp(self.range.start, self.range.end)
    }
}

fn render_point(render: &MeasuredRender) -> (f64, f64) {
    (render.time.as_secs_f64().max(1e-6), render.error.psnr_db)
}

fn curves(run: &TradeoffRun) -> Vec<Curve> {
    run.knobs
        .iter()
        .filter_map(|result| match &result.outcome {
            KnobOutcome::Measured(renders) => Some(Curve {
                name: result.knob.name.to_string(),
                points: renders
                    .iter()
                    .map(|render: &MeasuredRender| {
                        let (seconds, psnr_db) = render_point(render);
                        (
                            seconds,
                            psnr_db,
                            render.label.to_string(),
                            render.is_baseline,
                        )
                    })
                    .collect(),
            }),
            KnobOutcome::Skipped(_) => None,
        })
        .collect()
}

/// A colour per curve, in knob order (Tableau 10: distinct in print and
/// for common colour-vision deficiencies).
const CURVE_COLOURS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The range of a log axis covering `values`, padded by a factor each way.
fn log_range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (low, high) = values.fold((f64::INFINITY, 0.0f64), |(low, high), value| {
        (low.min(value), high.max(value))
    });
    if !low.is_finite() || high <= 0.0 {
        return 1e-3..1.0;
    }
    // Half a decade of padding keeps the end points and their labels inside.
    let (low, high) = (low / 1.8, high * 1.8);
    if high / low < 10.0 {
        let middle = (low * high).sqrt();
        return middle / 3.2..middle * 3.2;
    }
    low..high
}

fn draw_plot<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    run: &TradeoffRun,
) -> Result<(), String> {
    let error = |error: DrawingAreaErrorKind<DB::ErrorType>| error.to_string();
    register_font()?;
    let curves = curves(run);
    root.fill(&WHITE).map_err(error)?;
    let x_range = log_range(
        curves
            .iter()
            .flat_map(|curve| curve.points.iter().map(|point| point.0)),
    );
    let y_axis = PsnrAxis::covering(
        curves
            .iter()
            .flat_map(|curve| curve.points.iter().map(|point| point.1)),
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "{}: render time vs PSNR ({}x{}, reference {} spp)",
                run.scene_name, run.width, run.height, run.reference_setup.samples_per_pixel
            ),
            (FONT_FAMILY, 20),
        )
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(80)
        .build_cartesian_2d(x_range.log_scale(), y_axis.range.clone())
        .map_err(error)?;
    chart
        .configure_mesh()
        .x_desc("render time (s, log)")
        .y_desc("PSNR vs reference, linear colour (dB)")
        .label_style((FONT_FAMILY, 14))
        .axis_desc_style((FONT_FAMILY, 15))
        .x_label_formatter(&|seconds| format_axis_number(*seconds))
        .y_label_formatter(&|psnr| format!("{psnr:.0}"))
        .draw()
        .map_err(error)?;
    for (curve_index, curve) in curves.iter().enumerate() {
        let colour = CURVE_COLOURS[curve_index % CURVE_COLOURS.len()];
        let line: Vec<(f64, f64)> = curve
            .points
            .iter()
            .map(|p| (p.0, y_axis.place(p.1)))
            .collect();
        chart
            .draw_series(LineSeries::new(line, colour.stroke_width(2)))
            .map_err(error)?
            .label(curve.name.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
            });
        // Markers with their setting labels set off up-right of the point;
        // the baseline point, shared by every curve, is labelled once below.
        chart
            .draw_series(
                curve
                    .points
                    .iter()
                    .map(|(seconds, psnr_db, label, is_baseline)| {
                        let label = if *is_baseline {
                            String::new()
                        } else {
                            label.clone()
                        };
                        EmptyElement::at((*seconds, y_axis.place(*psnr_db)))
                            + Circle::new((0, 0), 4, colour.filled())
                            + Text::new(
                                label,
                                (6, -16),
                                (FONT_FAMILY, 13).into_font().color(&colour),
                            )
                    }),
            )
            .map_err(error)?;
    }
    // The front: the settings no other beats on both time and PSNR, joined
    // in time order, each ringed.
    let front: Vec<(f64, f64)> = run_front(run)
        .into_iter()
        .map(|render| {
            let (seconds, psnr_db) = render_point(render);
            (seconds, y_axis.place(psnr_db))
        })
        .collect();
    if !front.is_empty() {
        let style = BLACK.stroke_width(1);
        chart
            .draw_series(DashedLineSeries::new(front.clone(), 6, 4, style))
            .map_err(error)?
            .label("Pareto front")
            .legend(move |(x, y)| {
                Rectangle::new([(x + 8, y - 4), (x + 16, y + 4)], BLACK.stroke_width(2))
            });
        chart
            .draw_series(front.iter().map(|&point| {
                EmptyElement::at(point) + Rectangle::new([(-7, -7), (7, 7)], BLACK.stroke_width(2))
            }))
            .map_err(error)?;
    }
    let baseline_point = (
        run.baseline_time.as_secs_f64().max(1e-6),
        run.knobs.iter().find_map(|result| match &result.outcome {
            KnobOutcome::Measured(renders) => renders
                .iter()
                .find(|render| render.is_baseline)
                .map(|render| y_axis.place(render.error.psnr_db)),
            KnobOutcome::Skipped(_) => None,
        }),
    );
    if let (seconds, Some(psnr_db)) = baseline_point {
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((seconds, psnr_db))
                    + Circle::new((0, 0), 8, BLACK.stroke_width(2))
                    + Text::new(
                        "baseline".to_string(),
                        (8, 6),
                        (FONT_FAMILY, 13).into_font().color(&BLACK),
                    ),
            ))
            .map_err(error)?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .label_font((FONT_FAMILY, 14))
        .border_style(BLACK)
        .background_style(WHITE.mix(0.85))
        .draw()
        .map_err(error)?;
    root.present().map_err(error)?;
    Ok(())
}

/// `0.001`, `0.5`, `20`, `1e-5`: short labels for log-axis ticks.
fn format_axis_number(value: f64) -> String {
    if value == 0.0 {
        "0".to_string()
    } else if !(1e-3..1e4).contains(&value.abs()) {
        format!("{value:.0e}")
    } else {
        let text = format!("{value:.4}");
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// Writes the plot as SVG to `path`.
pub fn write_plot_svg(run: &TradeoffRun, path: &Path) -> Result<(), String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, PLOT_SIZE).into_drawing_area();
        draw_plot(root, run)?;
    }
    std::fs::write(path, svg).map_err(|error| format!("{}: {error}", path.display()))
}

/// Writes the plot as PNG to `path` (drawn into a buffer, encoded by `image`).
pub fn write_plot_png(run: &TradeoffRun, path: &Path) -> Result<(), String> {
    let (width, height) = PLOT_SIZE;
    let mut buffer = vec![255u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, PLOT_SIZE).into_drawing_area();
        draw_plot(root, run)?;
    }
    save_rgb_png(buffer, width, height, path)
}

fn save_rgb_png(buffer: Vec<u8>, width: u32, height: u32, path: &Path) -> Result<(), String> {
    let image = image::RgbImage::from_raw(width, height, buffer)
        .ok_or_else(|| "figure buffer has the wrong size".to_string())?;
    image
        .save_with_format(path, image::ImageFormat::Png)
        .map_err(|error| format!("{}: {error}", path.display()))
}

/// A cell of the contact sheet: an image and its two label lines.
struct SheetCell<'a> {
    image: &'a Image,
    title: String,
    subtitle: String,
}

/// Thumbnails are at most this wide; larger renders are box-downsampled.
const THUMBNAIL_MAX_WIDTH: u32 = 192;
const CELL_PADDING: u32 = 8;
const LABEL_HEIGHT: u32 = 34;
const ROW_HEADER_WIDTH: u32 = 104;

/// Writes the contact sheet: the reference and baseline on the first row,
/// then one row per measured knob, settings left to right, each labelled
/// with its setting, PSNR and SSIM.
pub fn write_contact_sheet(run: &TradeoffRun, path: &Path) -> Result<(), String> {
    register_font()?;
    let mut rows: Vec<(String, Vec<SheetCell>)> = vec![(
        "".to_string(),
        vec![SheetCell {
            image: &run.reference_image,
            title: "reference".to_string(),
            subtitle: format!("{:.2} s", run.reference_time.as_secs_f64()),
        }],
    )];
    for result in &run.knobs {
        if let KnobOutcome::Measured(renders) = &result.outcome {
            let cells = renders
                .iter()
                .map(|render| SheetCell {
                    image: &render.image,
                    title: format!(
                        "{}{}",
                        render.label,
                        if render.is_baseline { " (base)" } else { "" }
                    ),
                    subtitle: format!(
                        "{} dB {:.3}",
                        format_psnr(render.error.psnr_db),
                        render.error.ssim
                    ),
                })
                .collect();
            rows.push((result.knob.name.to_string(), cells));
        }
    }

    let step = run.width.div_ceil(THUMBNAIL_MAX_WIDTH).max(1);
    let thumb_width = run.width.div_ceil(step);
    let thumb_height = run.height.div_ceil(step);
    let columns = rows.iter().map(|(_, cells)| cells.len()).max().unwrap_or(1) as u32;
    let cell_width = thumb_width.max(120) + CELL_PADDING;
    let cell_height = thumb_height + LABEL_HEIGHT + CELL_PADDING;
    let sheet_width = ROW_HEADER_WIDTH + columns * cell_width + CELL_PADDING;
    let sheet_height = rows.len() as u32 * cell_height + CELL_PADDING;
    let mut buffer = vec![255u8; (sheet_width * sheet_height * 3) as usize];

    // The thumbnails, placed by hand into the RGB buffer.
    for (row_index, (_, cells)) in rows.iter().enumerate() {
        for (column_index, cell) in cells.iter().enumerate() {
            let left = ROW_HEADER_WIDTH + column_index as u32 * cell_width + CELL_PADDING;
            let top = row_index as u32 * cell_height + CELL_PADDING;
            let thumbnail = downsample_srgb(cell.image, step);
            for y in 0..thumb_height {
                for x in 0..thumb_width {
                    let source = ((y * thumb_width + x) * 3) as usize;
                    let target = (((top + y) * sheet_width + left + x) * 3) as usize;
                    buffer[target..target + 3].copy_from_slice(&thumbnail[source..source + 3]);
                }
            }
        }
    }
    // The labels, drawn over the buffer by plotters.
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (sheet_width, sheet_height))
            .into_drawing_area();
        let text_error = |error: DrawingAreaErrorKind<_>| format!("contact sheet: {error}");
        let title_style = (FONT_FAMILY, 13).into_font().color(&BLACK);
        let subtitle_style = (FONT_FAMILY, 12).into_font().color(&RGBColor(70, 70, 70));
        for (row_index, (row_name, cells)) in rows.iter().enumerate() {
            let top = (row_index as u32 * cell_height + CELL_PADDING) as i32;
            root.draw(&Text::new(
                row_name.clone(),
                (CELL_PADDING as i32, top + thumb_height as i32 / 2),
                (FONT_FAMILY, 15).into_font().color(&BLACK),
            ))
            .map_err(text_error)?;
            for (column_index, cell) in cells.iter().enumerate() {
                let left =
                    (ROW_HEADER_WIDTH + column_index as u32 * cell_width + CELL_PADDING) as i32;
                let label_top = top + thumb_height as i32 + 3;
                root.draw(&Text::new(
                    cell.title.clone(),
                    (left, label_top),
                    title_style.clone(),
                ))
                .map_err(text_error)?;
                root.draw(&Text::new(
                    cell.subtitle.clone(),
                    (left, label_top + 15),
                    subtitle_style.clone(),
                ))
                .map_err(text_error)?;
            }
        }
        root.present().map_err(text_error)?;
    }
    save_rgb_png(buffer, sheet_width, sheet_height, path)
}

/// The image as 8-bit sRGB, box-averaged over `step × step` blocks (in
/// linear colour, so the thumbnail keeps the render's mean brightness).
fn downsample_srgb(image: &Image, step: u32) -> Vec<u8> {
    let thumb_width = image.width.div_ceil(step);
    let thumb_height = image.height.div_ceil(step);
    let mut bytes = Vec::with_capacity((thumb_width * thumb_height * 3) as usize);
    for thumb_y in 0..thumb_height {
        for thumb_x in 0..thumb_width {
            let mut sum = glam::Vec3::ZERO;
            let mut count = 0.0f32;
            for y in thumb_y * step..((thumb_y + 1) * step).min(image.height) {
                for x in thumb_x * step..((thumb_x + 1) * step).min(image.width) {
                    sum += image.pixel(x, y);
                    count += 1.0;
                }
            }
            let mean = sum / count.max(1.0);
            for channel in [mean.x, mean.y, mean.z] {
                let encoded = linear_to_srgb(channel);
                bytes.push((encoded * 255.0 + 0.5).clamp(0.0, 255.0) as u8);
            }
        }
    }
    bytes
}
