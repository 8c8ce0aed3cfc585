//! `vibrobot`: simulate vibration-driven robots from scenario files.

mod continuation;
mod examples;
mod files;
mod fit;
mod flags;
mod interrupt;
#[cfg(feature = "multibody")]
mod multibody;
mod optimize;
mod orbit;
mod out_path;
mod reproduce;
mod run;
mod serve;
mod study;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "vibrobot",
    version,
    about = "Hybrid event-driven simulator of vibration-driven robots with overrunning clutches",
    after_help = examples::OVERVIEW
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one scenario file; write timeseries.csv, events.csv, summary.json and a figure.
    #[command(after_help = examples::RUN)]
    Run {
        /// Scenario file (TOML); see `vibrobot keys` for its keys.
        scenario: PathBuf,
        /// Override a scenario value, e.g. `--set excitation.frequency_hz=9` (repeatable).
        #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
        set: Vec<String>,
        /// Output directory [default: out/<scenario file name>, with +KEY=VALUE appended for each
        /// --set]. Written whole or not at all.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
    /// Run the paper's scenarios (Figs. 5-8); write their figures and report.md.
    #[command(after_help = examples::REPRODUCE)]
    Reproduce {
        /// Output directory. Written whole or not at all.
        #[arg(long, value_name = "DIR", default_value = "out/reproduce")]
        out: PathBuf,
    },
    /// The periodic orbit of the stroboscopic map near the attractor: Newton with the exact
    /// Jacobian (sensitivities through every event), Floquet multipliers, stability.
    #[command(after_help = examples::ORBIT)]
    Orbit {
        /// Scenario file (TOML); `simulation.t_end_s` limits the run to the attractor.
        scenario: PathBuf,
        /// Override a scenario value (repeatable).
        #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
        set: Vec<String>,
        /// Period multiple n of the orbit [default: the period the simulation finds].
        #[arg(long)]
        multiple: Option<usize>,
        /// Newton tolerance on |P(r) - r| / (1 + |r|) (multiple shooting: on max |P(r_i) - r_(i+1)| / (1 + max |r_i|)).
        #[arg(long, default_value_t = 1e-10)]
        tol: f64,
        /// `single`: Newton on the n-period map from one section state; `multiple`: on the
        /// orbit's n section states joined by the one-period map (unstable or long periods).
        #[arg(long, value_name = "HOW", default_value = "single")]
        shooting: String,
        /// Where Newton starts: `attractor`, where the run from the scenario's start ends;
        /// `initial`, the scenario's `initial.*` state itself (no run; period 1 unless --multiple).
        #[arg(long, value_name = "FROM", default_value = "attractor")]
        guess: String,
        /// Output directory [default: out/<scenario>-orbit, with +KEY=VALUE appended for each --set].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
    /// Follow a periodic orbit in one parameter (pseudo-arclength continuation); label folds,
    /// period doublings, torus bifurcations and changes of the event sequence.
    #[command(after_help = examples::CONTINUE)]
    Continue {
        /// Scenario file (TOML); the orbit starts from the attractor at START.
        scenario: PathBuf,
        /// The parameter and its range: KEY=START:STOP; twice, with `--follow period-doubling`,
        /// the plane of two parameters.
        #[arg(long, value_name = "KEY=START:STOP", required = true)]
        vary: Vec<String>,
        /// In the plane of the two --vary ranges, follow the curves of the period doublings the
        /// continuation in the first finds at the second's scenario value: `period-doubling`.
        #[arg(long, value_name = "WHAT")]
        follow: Option<String>,
        /// Override a scenario value (repeatable).
        #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
        set: Vec<String>,
        /// Period multiple n of the orbit [default: the period the simulation finds at START].
        #[arg(long)]
        multiple: Option<usize>,
        /// Largest arclength step, as a fraction of the range [default: 0.005; along a curve of
        /// --follow, 0.02 of the box's sides].
        #[arg(long)]
        max_step: Option<f64>,
        /// Doublings the branch switching follows: 1 switches at the primary branch's period
        /// doublings only, 3 follows the cascade to period 8n.
        #[arg(long, default_value_t = 3, value_name = "N")]
        depth: usize,
        /// Points of the brute-force sweep (attractors from rest) drawn under the branches in
        /// branch.png; 0: none [default: 60; with --follow, an N x N period map under curves.png, 30].
        #[arg(long, value_name = "N")]
        underlay: Option<usize>,
        /// Output directory [default: out/<scenario>-continue, with +KEY=VALUE appended for each --set].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
    /// Run until the motion is steady: transient length, steady mean speed, periodicity.
    #[command(after_help = examples::STEADY)]
    Steady {
        /// Scenario file (TOML); `simulation.t_end_s` is the time limit.
        scenario: PathBuf,
        /// Override a scenario value (repeatable).
        #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
        set: Vec<String>,
        #[command(flatten)]
        steady: study::SteadyArgs,
        /// Output directory [default: out/<scenario>-steady, with +KEY=VALUE appended for each --set].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
    /// Steady-state runs over a grid of scenario values: a table, a curve or a design map.
    #[command(after_help = examples::SWEEP, args_conflicts_with_subcommands = true)]
    Sweep {
        #[command(subcommand)]
        merge: Option<SweepCommand>,
        #[command(flatten)]
        args: study::SweepArgs,
    },
    /// Stroboscopic samples against a parameter: the bifurcation diagram.
    #[command(after_help = examples::BIFURCATION)]
    Bifurcation(study::BifurcationArgs),
    /// Lumped against multibody: one scenario, or the paper's cases (3, 6, 9 Hz centrifugal; 6 Hz solenoid).
    #[cfg(feature = "multibody")]
    #[command(after_help = examples::COMPARE)]
    Compare {
        /// Scenario file (TOML) to compare; without it, the paper's cases.
        scenario: Option<PathBuf>,
        /// Override a scenario value (repeatable), e.g. `excitation.frequency_hz=12`.
        #[arg(long = "set", value_name = "KEY.PATH=VALUE", requires = "scenario")]
        sets: Vec<String>,
        /// Output directory [default: out/compare; for a scenario file out/<scenario>-compare, with
        /// +KEY=VALUE appended for each --set]. Written whole or not at all.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
    /// The design within bounds that maximises or minimises a steady-state field (CMA-ES).
    #[command(after_help = examples::OPTIMIZE)]
    Optimize(optimize::OptimizeArgs),
    /// The scenario values that best explain a measured trace (least squares, Levenberg-Marquardt).
    #[command(after_help = examples::FIT)]
    Fit(fit::FitArgs),
    /// List every scenario key with its unit, default, valid range and meaning.
    Keys,
    /// Serve the interactive page (sliders, live plots, the robot animated) in the browser.
    #[command(after_help = examples::SERVE)]
    Serve {
        /// TCP port; 0 picks a free one.
        #[arg(long, default_value_t = 8080)]
        port: u16,
        /// Address to listen on. Anything but loopback lets every machine that reaches this one
        /// run simulations on it (bounded in length and size, but unauthenticated).
        #[arg(long, default_value = "127.0.0.1")]
        bind: std::net::IpAddr,
        /// Open the page in the default browser (`xdg-open`).
        #[arg(long)]
        open: bool,
        /// Wall-clock budget of one request's run or sweep, s; a run that needs longer is
        /// stopped and refused.
        #[arg(long, default_value_t = vibrobot_serve::Limits::default().max_request_s)]
        max_request_s: f64,
    },
}

#[derive(Subcommand)]
enum SweepCommand {
    /// Check the manifests of shard part files and join them into one table.
    Merge {
        /// Part files (part-*.csv, each with its .json manifest) or directories holding them.
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// Output directory of the merged table.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
}

/// Output piped into a reader that stops early (`vibrobot continue ... | head`) ends the program
/// as it ends `cat` or `grep`, by SIGPIPE, instead of a panic in `println!` (the Rust runtime
/// ignores SIGPIPE, so that a write to a closed pipe returns an error).
fn die_on_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: called first thing in `main`, before any other thread exists; `SIG_DFL` is a valid
    // disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> ExitCode {
    die_on_closed_pipe();
    let cli = Cli::parse();
    interrupt::install();
    let result = match cli.command {
        Command::Run { scenario, set, out } => run::run(&scenario, &set, out),
        Command::Reproduce { out } => reproduce::reproduce(&out),
        Command::Steady { scenario, set, steady, out } => study::steady(&scenario, &set, &steady, out),
        Command::Orbit { scenario, set, multiple, tol, shooting, guess, out } => {
            orbit::orbit(&scenario, &set, &orbit::Flags { multiple, tol, shooting, guess }, out)
        }
        Command::Continue { scenario, vary, follow, set, multiple, max_step, depth, underlay, out } => {
            let settings = continuation::Settings { multiple, max_step, depth, underlay };
            continuation::run(&scenario, &vary, follow.as_deref(), &set, &settings, out)
        }
        Command::Sweep { merge: Some(SweepCommand::Merge { parts, out }), .. } => study::merge(&parts, &out),
        Command::Sweep { args, .. } => study::sweep(&args),
        Command::Bifurcation(args) => study::bifurcation_cmd(&args),
        #[cfg(feature = "multibody")]
        Command::Compare { scenario, sets, out } => {
            let out = out.unwrap_or_else(|| match &scenario {
                Some(path) => out_path::default_out(path, Some("compare"), &sets),
                None => PathBuf::from("out/compare"),
            });
            multibody::compare(scenario.as_deref(), &sets, &out)
        }
        Command::Optimize(args) => optimize::optimize(&args),
        Command::Fit(args) => fit::fit(&args),
        Command::Serve { port, bind, open, max_request_s } => {
            serve::serve(std::net::SocketAddr::new(bind, port), open, max_request_s)
        }
        Command::Keys => {
            print!("{}", vibrobot_scenario::keys::table());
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
