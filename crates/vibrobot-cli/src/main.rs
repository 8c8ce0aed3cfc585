//! `vibrobot`: simulate vibration-driven robots from scenario files.

mod files;
mod report;
mod reproduce;
mod run;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

const EXAMPLES: &str = "\
Examples:
  vibrobot reproduce                                   # the paper's Figs. 5-8 and report.md in out/reproduce
  vibrobot run scenarios/fig6_centrifugal_6hz_1s.toml  # one scenario into out/fig6_centrifugal_6hz_1s
  vibrobot run scenarios/fig8_centrifugal_6hz_3s.toml --set excitation.frequency_hz=9 --out out/nine
  vibrobot run scenarios/fig7_solenoid_6hz_3s.toml --set robot.body_inertia=physical
  vibrobot keys                                        # every scenario key with unit, default and range";

#[derive(Parser)]
#[command(
    name = "vibrobot",
    version,
    about = "Hybrid event-driven simulator of vibration-driven robots with overrunning clutches",
    after_help = EXAMPLES
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one scenario file; write timeseries.csv, events.csv, summary.json and a figure.
    #[command(after_help = EXAMPLES)]
    Run {
        /// Scenario file (TOML); see `vibrobot keys` for its keys.
        scenario: PathBuf,
        /// Override a scenario value, e.g. `--set excitation.frequency_hz=9` (repeatable).
        #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
        set: Vec<String>,
        /// Output directory [default: out/<scenario file name>]. Written whole or not at all.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
    /// Run the paper's scenarios (Figs. 5-8); write their figures and report.md.
    #[command(after_help = EXAMPLES)]
    Reproduce {
        /// Output directory. Written whole or not at all.
        #[arg(long, value_name = "DIR", default_value = "out/reproduce")]
        out: PathBuf,
    },
    /// List every scenario key with its unit, default, valid range and meaning.
    Keys,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run { scenario, set, out } => run::run(&scenario, &set, out),
        Command::Reproduce { out } => reproduce::reproduce(&out),
        Command::Keys => {
            print!("{}", files::keys_table());
            Ok(())
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
