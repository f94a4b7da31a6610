//! `texl disasm FILE.texl [--texture NAME] [--set name=value]... [--ir]`: the
//! bytecode, with instruction counts before and after specialisation.

use std::path::PathBuf;
use std::process::ExitCode;

use texl::ir::specialise::Specialisation;

#[derive(clap::Args, Debug)]
pub struct DisasmArgs {
    /// The texture script.
    pub file: PathBuf,
    /// The texture when the file declares several.
    #[arg(long)]
    pub texture: Option<String>,
    /// Bind a parameter (`name=value`); repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub set: Vec<String>,
    /// Keep only these outputs (record field names); repeatable.
    #[arg(long = "output")]
    pub outputs: Vec<String>,
    /// Also print the optimised IR.
    #[arg(long)]
    pub ir: bool,
    #[command(flatten)]
    pub noise_quality: super::quality_args::NoiseQualityArgs,
}

pub fn run(args: DisasmArgs) -> ExitCode {
    let quality = args.noise_quality.noise_quality();
    let compiled =
        match super::eval::load_with_quality(&args.file, args.texture.as_deref(), &quality) {
            Ok(compiled) => compiled,
            Err(code) => return code,
        };
    let bindings = match super::eval::parse_sets(&args.set, &compiled.texture) {
        Ok(bindings) => bindings,
        Err(message) => {
            eprintln!("error: {message}");
            return ExitCode::from(1);
        }
    };
    let unspecialised = compiled.texture.unspecialised();
    let spec = Specialisation {
        bindings,
        used_outputs: if args.outputs.is_empty() {
            None
        } else {
            Some(args.outputs.clone())
        },
    };
    let program = match compiled.texture.specialise(&spec) {
        Ok(program) => program,
        Err(error) => {
            eprintln!("error: {error}");
            return ExitCode::from(1);
        }
    };
    if args.ir {
        print!("{}", texl::ir::print::print_function(compiled.texture.ir()));
    }
    print!("{}", program.disassemble());
    let counts = program.counts();
    println!(
        "; IR definitions: {} lowered, {} optimised, {} specialised",
        counts.ir_lowered, counts.ir_optimised, counts.ir_specialised
    );
    println!(
        "; instructions: {} before specialisation, {} after",
        unspecialised.counts().instructions,
        counts.instructions
    );
    ExitCode::SUCCESS
}
