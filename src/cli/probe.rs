//! `texl render … --probe X,Y`: the pixel probe's report as text.

use std::process::ExitCode;

use texl::render::RenderOptions;
use texl::render::integrate::probe::{ProbeReport, probe_pixel};
use texl::render::scene::description::Scene;

/// `X,Y` as two pixel coordinates.
pub fn parse_pixel(text: &str) -> Result<(u32, u32), String> {
    let parsed = text
        .split_once(',')
        .and_then(|(x, y)| Some((x.trim().parse().ok()?, y.trim().parse().ok()?)));
    parsed.ok_or_else(|| format!("expected X,Y (two whole pixel coordinates), got `{text}`"))
}

pub fn run(scene: &Scene, options: &RenderOptions, x: u32, y: u32) -> ExitCode {
    match probe_pixel(scene, options, x, y) {
        Ok(report) => {
            print!("{}", report_text(&report));
            ExitCode::SUCCESS
        }
        Err(error) => {
            eprintln!("error: {error}");
            ExitCode::from(1)
        }
    }
}

fn vector<T: std::fmt::Display>(values: &[T]) -> String {
    let parts: Vec<String> = values.iter().map(|v| format!("{v}")).collect();
    format!("({})", parts.join(", "))
}

fn report_text(report: &ProbeReport) -> String {
    let [x, y] = report.pixel;
    let mut out = format!(
        "pixel {x},{y} of {}x{}: {} camera sample(s)\n",
        report.width,
        report.height,
        report.samples.len()
    );
    for (index, sample) in report.samples.iter().enumerate() {
        out.push_str(&format!(
            "sample {index} at film {}:\n",
            vector(&sample.film)
        ));
        let Some(hit) = &sample.hit else {
            out.push_str("  no object hit (the background)\n");
            continue;
        };
        out.push_str(&format!(
            "  object {} (material {})\n",
            hit.object, hit.material
        ));
        out.push_str(&format!("  P world    {}\n", vector(&hit.p_world)));
        out.push_str(&format!("  P object   {}\n", vector(&hit.p_object)));
        out.push_str(&format!("  P texture  {}\n", vector(&hit.p_texture)));
        out.push_str(&format!("  footprint  {}\n", hit.footprint));
        out.push_str(&format!("  N world    {}\n", vector(&hit.n_world)));
        out.push_str(&format!("  uv         {}\n", vector(&hit.uv)));
        out.push_str(&format!("  time       {}\n", hit.time));
        if hit.outputs.is_empty() {
            out.push_str("  (the material has no texture)\n");
        }
        for output in &hit.outputs {
            let value = match output.value.as_slice() {
                [single] => format!("{single}"),
                many => vector(many),
            };
            out.push_str(&format!("  output {} = {value}\n", output.name));
        }
        for call in &hit.band_limited_calls {
            out.push_str(&format!(
                "  {} at {}: {:.3} of {} octaves kept (footprint {})\n",
                call.function, call.location, call.octaves_kept, call.max_octaves, call.footprint
            ));
        }
    }
    out
}
