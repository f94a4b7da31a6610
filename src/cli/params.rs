//! `texl params FILE.texl [--json]`: every texture's parameters (name, type,
//! default, range), outputs and the globals it reads — a readable table, or
//! JSON for tools that build controls from it.
//!
//! Exit 0 with the interface on stdout; 1 with diagnostics for a script
//! that does not check; 2 for a file that cannot be read.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use texl::check::interface::{ScriptInterface, script_interface};
use texl::check::{FileSystemLoader, check_source};

#[derive(clap::Args, Debug)]
#[command(after_help = "JSON shape (--json):\n  \
{\"file\": \"examples/marble.texl\",\n   \
\"textures\": [{\"name\": \"marble\",\n                 \
\"outputs\": [{\"name\": \"value\", \"type\": \"color\"}],\n                 \
\"globals\": [\"P\"],\n                 \
\"parameters\": [{\"name\": \"scale\", \"type\": \"float\", \"default\": 2.5, \"range\": [0.1, 10.0]}]}]}\n\
A single unnamed output is `value`; vec2/vec3/color defaults are arrays; `range` is null without `in low..high`.\n\
A mode parameter (`profile: mode(sine, saw) = sine`) has type \"mode\", its default by name and \"choices\": [\"sine\", \"saw\"]; set it with `--set profile=saw`.")]
pub struct ParamsArgs {
    /// The texture script.
    pub file: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: ParamsArgs) -> ExitCode {
    let name = args.file.to_string_lossy().into_owned();
    let source = match texl::files::read_text_bounded(&args.file, texl::files::InputKind::Script) {
        Ok(source) => source,
        Err(error) => {
            eprintln!("error: cannot read {error}");
            return ExitCode::from(2);
        }
    };
    let program = match check_source(&name, &source, &FileSystemLoader) {
        Ok(program) => program,
        Err(diagnostics) => {
            eprint!("{}", diagnostics.render(std::io::stderr().is_terminal()));
            return ExitCode::from(1);
        }
    };
    let interface = script_interface(&name, &program);
    if args.json {
        match serde_json::to_string_pretty(&interface) {
            Ok(json) => println!("{json}"),
            Err(error) => {
                eprintln!("error: {error}");
                return ExitCode::from(2);
            }
        }
    } else {
        print!("{}", table(&interface));
    }
    ExitCode::SUCCESS
}

/// One block per texture: its outputs and globals on a line each, then the
/// parameters in aligned columns.
fn table(interface: &ScriptInterface) -> String {
    let mut out = String::new();
    for (index, texture) in interface.textures.iter().enumerate() {
        if index > 0 {
            out.push('\n');
        }
        let outputs: Vec<String> = texture
            .outputs
            .iter()
            .map(|o| format!("{}: {}", o.name, o.ty))
            .collect();
        out.push_str(&format!("texture {}\n", texture.name));
        out.push_str(&format!("  outputs:  {}\n", outputs.join(", ")));
        out.push_str(&format!(
            "  globals:  {}\n",
            if texture.globals.is_empty() {
                "(none)".to_string()
            } else {
                texture.globals.join(", ")
            }
        ));
        if texture.parameters.is_empty() {
            out.push_str("  parameters: (none)\n");
            continue;
        }
        let rows: Vec<[String; 4]> = texture
            .parameters
            .iter()
            .map(|p| {
                [
                    p.name.clone(),
                    p.ty.clone(),
                    p.default.to_string(),
                    match (&p.range, &p.choices) {
                        (_, Some(choices)) => choices.join(" | "),
                        (Some([low, high]), None) => format!("{low}..{high}"),
                        (None, None) => "-".to_string(),
                    },
                ]
            })
            .collect();
        let header = ["parameter", "type", "default", "range"];
        let widths: Vec<usize> = (0..4)
            .map(|column| {
                rows.iter()
                    .map(|row| row[column].chars().count())
                    .chain([header[column].len()])
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        for row in std::iter::once(header.map(str::to_string)).chain(rows) {
            let cells: Vec<String> = row
                .iter()
                .zip(&widths)
                .map(|(cell, &width)| format!("{cell:<width$}"))
                .collect();
            out.push_str(&format!("  {}\n", cells.join("  ").trim_end()));
        }
    }
    out
}
