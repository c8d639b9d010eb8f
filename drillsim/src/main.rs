//! `drillsim`: scenario file → FMUs (and, later, co-simulation results).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod export;
mod scenario;

use scenario::Scenario;

/// The scenario used when none is given: the thesis's horizontal well.
const DEFAULT_SCENARIO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/septimus-horizontal.toml");

#[derive(Parser)]
#[command(name = "drillsim", version, about = "Drill-string vibration in deviated wells, as FMI 2.0 Co-Simulation units")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Build the FMU binaries (release) and write one .fmu per unit.
    Build {
        /// Scenario file (default: scenarios/septimus-horizontal.toml).
        scenario: Option<PathBuf>,
        /// Output directory for the .fmu files.
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// Read and check a scenario file; print what it describes.
    Check {
        scenario: Option<PathBuf>,
    },
}

fn load(path: Option<PathBuf>) -> Result<Scenario, String> {
    Scenario::load(&path.unwrap_or_else(|| PathBuf::from(DEFAULT_SCENARIO)))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Build { scenario, out } => load(scenario).and_then(|s| export::build(&s, &out)),
        Command::Check { scenario } => load(scenario).map(|s| {
            println!(
                "{}: {} string sections ({} segments), {} BHA components ({} bodies), bit at {:.1} m MD",
                s.meta.name,
                s.string.section.len(),
                s.string.section.iter().map(|x| x.segments).sum::<u32>(),
                s.bha.component.len(),
                s.bha.component.iter().map(|x| x.bodies).sum::<u32>(),
                s.bit_depth()
            );
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("drillsim: {message}");
            ExitCode::FAILURE
        }
    }
}
