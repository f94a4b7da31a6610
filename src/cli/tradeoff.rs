//! `texl tradeoff`: render a scene along each quality knob, measure time and
//! error against a high-quality reference, write the report directory.

use clap::Args;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use texl::render::scene::default_scene::DefaultObject;
use texl::render::studies::tradeoff::knobs::{knob_by_name, knob_names};
use texl::render::studies::tradeoff::report::{pareto_front_markdown, time_to_level_markdown};
use texl::render::studies::tradeoff::run::{
    KnobOutcome, ProgressEvent, SceneSource, TradeoffError, TradeoffOptions, run_tradeoff,
};
use texl::render::studies::tradeoff::{check_report_directory, write_report};

#[derive(Args, Debug)]
pub struct TradeoffArgs {
    /// A .texl script, studied on the built-in scene.
    #[arg(conflicts_with = "scene")]
    pub texture_file: Option<PathBuf>,
    /// A scene file (TOML) instead of the built-in scene.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// The object of the built-in scene (with FILE.texl).
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(DefaultObject::NAMES), conflicts_with = "scene")]
    pub object: Option<String>,
    /// The texture to study when the file declares several (required then).
    #[arg(long, conflicts_with = "scene")]
    pub texture: Option<String>,
    /// A texture parameter, name=value (a number, true/false, or x,y,z),
    /// bound in every render of the study. Only with a FILE.texl: a scene
    /// sets its textures' parameters in their material tables.
    #[arg(
        long = "set",
        value_name = "NAME=VALUE",
        allow_hyphen_values = true,
        conflicts_with = "scene"
    )]
    pub set: Vec<String>,
    /// Report directory [default: tradeoff/<scene stem>/]. An existing one
    /// is replaced only if it is a previous report (it holds .texl-tradeoff).
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
    /// Samples per pixel of the reference [default: 256, or 64 with --quick].
    #[arg(long)]
    pub reference_spp: Option<u32>,
    /// Samples per pixel of the baseline the knobs vary from [default: 16,
    /// or 4 with --quick].
    #[arg(long)]
    pub baseline_spp: Option<u32>,
    /// Image size as WIDTHxHEIGHT [default: the scene's, or 64 pixels wide
    /// with --quick].
    #[arg(long, value_parser = super::args::parse_size)]
    pub size: Option<(u32, u32)>,
    /// The knobs to vary, comma-separated, in report order [default: all]:
    /// spp, adaptive (render to target PSNRs), band-limit, octaves, noise,
    /// bump, mip, precision, mode, preset.
    #[arg(long, value_delimiter = ',')]
    pub knobs: Option<Vec<String>>,
    /// A fast study for tests and CI: 64 pixels wide, 64-spp reference,
    /// 4-spp baseline, fewer settings per knob.
    #[arg(long)]
    pub quick: bool,
    /// Worker threads (default: one per core; at most 1024).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Renders per setting; the fastest time is reported.
    #[arg(long, default_value_t = 1)]
    pub repeats: u32,
}

/// `--quick` renders this many pixels across, keeping the scene's aspect.
const QUICK_WIDTH: u32 = 64;

pub fn run(args: TradeoffArgs) -> ExitCode {
    let source = match (&args.scene, &args.texture_file) {
        (Some(scene), _) => SceneSource::SceneFile(scene.clone()),
        (None, Some(texture)) => SceneSource::Texture {
            path: texture.clone(),
            object: args
                .object
                .as_deref()
                .and_then(DefaultObject::from_name)
                .unwrap_or_default(),
            texture_name: args.texture.clone(),
            parameters: match super::args::parse_parameters(&args.set) {
                Ok(parameters) => parameters,
                Err(message) => {
                    eprintln!("error: {message}");
                    return ExitCode::from(2);
                }
            },
        },
        (None, None) => {
            eprintln!("error: give a FILE.texl or --scene SCENE.toml");
            return ExitCode::from(2);
        }
    };
    if let Some(names) = &args.knobs {
        if let Some(unknown) = names
            .iter()
            .find(|name| knob_by_name(name.trim()).is_none())
        {
            eprintln!(
                "error: --knobs: unknown knob `{unknown}`; the knobs are: {}",
                knob_names()
            );
            return ExitCode::from(2);
        }
    }
    if let Some(threads) = args.threads
        && let Err(error) = texl::render::integrate::options::validate_threads(threads)
    {
        eprintln!("error: --threads: {error}");
        return ExitCode::from(2);
    }
    if args.repeats == 0 {
        eprintln!("error: --repeats must be at least 1");
        return ExitCode::from(2);
    }

    let mut options = TradeoffOptions::new(source.clone(), args.quick);
    if let Some(spp) = args.reference_spp {
        options.reference_spp = spp;
    }
    if let Some(spp) = args.baseline_spp {
        options.baseline_spp = spp;
    }
    options.knobs = args.knobs.clone();
    options.threads = args.threads;
    options.repeats = args.repeats;
    options.size = match (args.size, args.quick) {
        (Some(size), _) => Some(size),
        (None, true) => match quick_size(&source) {
            Ok(size) => Some(size),
            Err(error) => return report_error(&error),
        },
        (None, false) => None,
    };

    let output = args
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from("tradeoff").join(source.stem()));
    // Before any render: the report replaces only a previous report.
    if let Err(error) = check_report_directory(&output) {
        eprintln!("error: {error}");
        return ExitCode::from(2);
    }
    let bar = if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(1);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{bar:30} {msg}, {elapsed} (eta {eta})")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar
    } else {
        indicatif::ProgressBar::hidden()
    };
    let progress = |event: &ProgressEvent| {
        // The bar counts estimated work (samples per pixel), the message
        // which render of how many.
        bar.set_length(event.work_total.max(1));
        bar.set_position(event.work_done);
        bar.set_message(format!(
            "render {}/{}: {}",
            event.render_index + 1,
            event.render_count,
            event.label
        ));
    };
    let run = match run_tradeoff(&options, &progress) {
        Ok(run) => run,
        Err(error) => {
            bar.finish_and_clear();
            return report_error(&error);
        }
    };
    bar.finish_and_clear();

    let command_line = command_line();
    if let Err(error) = write_report(&run, &output, &command_line) {
        eprintln!("error: {error}");
        return ExitCode::from(2);
    }
    let measured = run
        .knobs
        .iter()
        .filter(|result| matches!(result.outcome, KnobOutcome::Measured(_)))
        .count();
    eprintln!(
        "{}: {measured} of {} knob(s) measured in {} renders (report.md, tradeoff.svg, tradeoff.png, contact_sheet.png, images/)",
        output.display(),
        run.knobs.len(),
        run.render_count,
    );
    // The summary across knobs, as in report.md.
    eprint!(
        "\n{}{}",
        time_to_level_markdown(&run),
        pareto_front_markdown(&run)
    );
    ExitCode::SUCCESS
}

/// The `--quick` size: [`QUICK_WIDTH`] across, the scene's aspect ratio.
fn quick_size(source: &SceneSource) -> Result<(u32, u32), TradeoffError> {
    let (scene, _) = texl::render::studies::tradeoff::run::load_scene_for_setup(
        source,
        &texl::render::studies::tradeoff::knobs::RenderSetup::baseline(1),
    )?;
    let (width, height) = (scene.settings.width.max(1), scene.settings.height.max(1));
    let quick_height = (u64::from(QUICK_WIDTH) * u64::from(height) / u64::from(width)).max(1);
    Ok((
        QUICK_WIDTH,
        quick_height.min(4 * u64::from(QUICK_WIDTH)) as u32,
    ))
}

/// Exit 1 for a problem in the user's input, 2 for usage.
fn report_error(error: &TradeoffError) -> ExitCode {
    eprintln!("error: {error}");
    match error {
        TradeoffError::UnknownKnob(_) => ExitCode::from(2),
        _ => ExitCode::from(1),
    }
}

/// The command as typed, `texl` first, arguments quoted when they need it.
fn command_line() -> String {
    let mut words = vec!["texl".to_string()];
    for argument in std::env::args().skip(1) {
        let plain = argument
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=,:+".contains(c));
        words.push(if plain && !argument.is_empty() {
            argument
        } else {
            format!("'{}'", argument.replace('\'', r"'\''"))
        });
    }
    words.join(" ")
}
