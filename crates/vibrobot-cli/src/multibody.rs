//! The multibody model from the command line: `vibrobot run` with `robot.model = "multibody"`,
//! and `vibrobot compare` (the study [`vibrobot_study::compare`]) with its progress bar.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use indicatif::ProgressBar;
use vibrobot_multibody::scenario::params;
use vibrobot_multibody::simulate;
use vibrobot_scenario::number::fixed;
use vibrobot_scenario::outdir::OutDir;
use vibrobot_scenario::Scenario;
use vibrobot_study::compare::{self, frame_rate, run_title, write_run, Observer};

use crate::study::progress_of;

/// `vibrobot run` of a multibody scenario.
pub fn run(s: &Scenario, target: &Path) -> Result<()> {
    let (p, notes) = params(s)?;
    for n in notes {
        eprintln!("note: {n}");
    }
    let started = Instant::now();
    let mb = simulate(&p, s.t_end(), s.sample_hz(), frame_rate(&p)).context("multibody simulation failed")?;
    let compute = started.elapsed();
    let dir =
        OutDir::create(target).with_context(|| format!("creating output directory {}", target.display()))?;
    write_run(dir.root(), s, &p, &mb, &run_title(s))?;
    let written = dir.commit()?;
    let sm = &mb.run.summary;
    println!(
        "{} robot (multibody), {} s: x1 = {} m, mean speed {} m/s, steady {} m/s",
        s.kind(),
        sm.t_end_s,
        fixed(sm.final_displacement_m, 6),
        fixed(sm.mean_speed_m_s, 6),
        fixed(sm.steady_mean_speed_m_s, 6)
    );
    println!(
        "  speed {} .. {} m/s, airborne {:.2} % of the time, largest clutch slip {:.1e} rad",
        fixed(sm.min_speed_m_s, 6),
        fixed(sm.max_speed_m_s, 6),
        100.0 * mb.airborne_fraction,
        mb.max_backward_slip_rad
    );
    println!(
        "  {} steps of {} s, {:.3} s; wrote {}",
        mb.steps,
        p.time_step_s,
        compute.as_secs_f64(),
        written.display()
    );
    Ok(())
}

/// The progress of `vibrobot compare` on stderr (hidden when it is not a terminal), the cases'
/// summaries on stdout.
struct Progress(ProgressBar);

impl Observer for Progress {
    fn planned(&self, steps: usize) {
        self.0.set_length(steps as u64);
    }
    fn begin(&self, what: &str) {
        self.0.set_message(what.to_string());
    }
    fn end(&self) {
        self.0.inc(1);
    }
    fn case(&self, summary: &str) {
        self.0.suspend(|| println!("{summary}"));
    }
    fn note(&self, note: &str) {
        self.0.suspend(|| eprintln!("note: {note}"));
    }
}

/// `vibrobot compare [SCENARIO]`: the paper's cases, or one scenario file.
pub fn compare(scenario: Option<&Path>, sets: &[String], out: &Path) -> Result<()> {
    let progress = Progress(progress_of(0, "{bar:40} {pos}/{len} runs  {msg}  eta {eta}"));
    let written: PathBuf = compare::compare(scenario, sets, out, &progress)?;
    progress.0.finish_and_clear();
    println!("wrote {} (compare.md, overlaid figures, animations)", written.display());
    Ok(())
}
