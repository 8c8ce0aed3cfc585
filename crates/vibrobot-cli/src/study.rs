//! `vibrobot steady`, `vibrobot sweep` (and `sweep merge`), `vibrobot bifurcation`.

use std::fs;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use vibrobot_scenario::number::fixed;
use vibrobot_scenario::outdir::OutDir;
use vibrobot_scenario::scenario::read_table;
use vibrobot_study::bifurcation::{self, BifurcationOptions};
use vibrobot_study::figure::{bifurcation_figure, sweep_figure, Drawn};
use vibrobot_study::output;
use vibrobot_study::shard::{self, Manifest, Shard};
use vibrobot_study::table::{self, Table};
use vibrobot_study::{Grid, Source, Study, StudyOptions};

use crate::flags::{flagged, setting};
use crate::out_path::default_out;

/// Steady-state settings shared by `steady` and `sweep`.
#[derive(Args, Debug, Clone)]
pub struct SteadyArgs {
    /// Relative tolerance on the per-period mean speed.
    #[arg(long, default_value_t = StudyOptions::default().tol)]
    pub tol: f64,
    /// Consecutive periods K the steady-state tests must hold for.
    #[arg(long, default_value_t = StudyOptions::default().periods)]
    pub periods: usize,
    /// Relative tolerance on the stroboscopic state (periodicity test).
    #[arg(long, default_value_t = StudyOptions::default().state_tol)]
    pub state_tol: f64,
    /// Largest period multiple n looked for.
    #[arg(long, default_value_t = StudyOptions::default().max_multiple)]
    pub max_multiple: usize,
    /// Run to the time limit (simulation.t_end_s) even once the motion is classified.
    #[arg(long)]
    pub full: bool,
}

impl SteadyArgs {
    pub(crate) fn options(&self) -> Result<StudyOptions> {
        StudyOptions::new(self.tol, self.periods, self.state_tol, self.max_multiple, !self.full)
            .map_err(setting)
    }
}

/// `vibrobot steady`.
pub fn steady(path: &Path, sets: &[String], args: &SteadyArgs, out: Option<PathBuf>) -> Result<()> {
    let options = args.options()?;
    let (s, model) = crate::files::load_lumped(path, sets)?;
    let st = model.steady(None, &s.options(), &options.steady(&s), true).context("simulation failed")?;
    let target = out.unwrap_or_else(|| default_out(path, Some("steady"), sets));
    let dir = OutDir::create(&target).with_context(|| format!("creating {}", target.display()))?;
    fs::write(dir.path("strobe.csv"), output::strobe_csv(&model, &st))?;
    let json = output::steady_json(&model, &s, &options, &st);
    fs::write(dir.path("steady.json"), serde_json::to_string_pretty(&json)? + "\n")?;
    let written = dir.commit()?;
    println!(
        "{}: {} after a transient of {:.4} s; steady mean speed {} m/s (speed {} .. {} m/s)",
        model.kind(),
        st.periodicity.label(),
        st.transient_s,
        fixed(st.steady_mean_speed_m_s, 6),
        fixed(st.min_speed_m_s, 6),
        fixed(st.max_speed_m_s, 6)
    );
    if !st.converged {
        println!(
            "  not steady within simulation.t_end_s = {} s; the speed is the mean over the last half",
            s.t_end()
        );
    }
    println!("  simulated {:.3} s; wrote {}", st.t_end_s, written.display());
    Ok(())
}

/// Arguments of `vibrobot sweep`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    /// Scenario file (TOML); `simulation.t_end_s` is each point's time limit.
    pub scenario: Option<PathBuf>,
    /// A varied key: KEY=START:STOP:N, KEY=START:STOP:N:log, or KEY=V1,V2,... (repeatable: a grid).
    #[arg(long = "vary", value_name = "KEY=SPEC")]
    pub vary: Vec<String>,
    /// Space every START:STOP:N range logarithmically.
    #[arg(long)]
    pub log: bool,
    /// Override a scenario value for every point (repeatable).
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    pub set: Vec<String>,
    /// Output directory [default: out/<scenario>-sweep, with +KEY=VALUE appended for each --set]. With --shard: the shared directory
    /// that receives this shard's part file.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Run only shard I of N of the grid (points whose index is I mod N), e.g. 3/10.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Worker threads [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
    #[command(flatten)]
    pub steady: SteadyArgs,
}

/// A progress bar on stderr over `n` points (hidden when stderr is not a terminal).
pub(crate) fn progress(n: usize) -> ProgressBar {
    progress_of(n, "{bar:40} {pos}/{len} points  {per_sec}  eta {eta}")
}

/// A progress bar over `n` steps drawn by `template` (hidden when stderr is not a terminal).
pub(crate) fn progress_of(n: usize, template: &str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(n as u64);
    bar.set_style(ProgressStyle::with_template(template).expect("valid progress template"));
    bar
}

pub(crate) fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        if n == 0 {
            bail!("--threads 0: must be at least 1");
        }
        b = b.num_threads(n);
    }
    Ok(b.build()?)
}

fn study(path: &Path, vary: &[String], log: bool, sets: &[String], options: StudyOptions) -> Result<Study> {
    let grid = Grid::parse(vary, log).map_err(flagged)?;
    let source = Source { table: read_table(path)?, origin: path.display().to_string(), sets: sets.to_vec() };
    Ok(Study::new(source, grid, options)?)
}

/// Writes `text` to `path` through a temporary file in the same directory.
fn write_atomic(path: &Path, text: &str) -> Result<()> {
    let tmp = path.with_extension(format!("tmp-{}", std::process::id()));
    fs::write(&tmp, text).with_context(|| format!("writing {}", tmp.display()))?;
    fs::rename(&tmp, path).with_context(|| format!("moving {} into place", path.display()))
}

/// `vibrobot sweep`.
pub fn sweep(a: &SweepArgs) -> Result<()> {
    let Some(scenario) = &a.scenario else {
        bail!("vibrobot sweep needs a scenario file (or `vibrobot sweep merge`; see --help)");
    };
    if a.vary.is_empty() {
        bail!("vibrobot sweep needs at least one --vary KEY=SPEC");
    }
    let options = a.steady.options()?;
    let shard = a.shard.as_deref().map(Shard::parse).transpose().map_err(flagged)?;
    let study = study(scenario, &a.vary, a.log, &a.set, options)?;
    let total = study.grid.len();
    let indices = match shard {
        Some(s) => s.indices(total),
        None => (0..total).collect(),
    };
    let target = a.out.clone().unwrap_or_else(|| default_out(scenario, Some("sweep"), &a.set));
    let cancel = crate::interrupt::first_signal_cancels();
    let bar = progress(indices.len());
    let started = Instant::now();
    let rows = pool(a.threads)?.install(|| study.run(&indices, cancel, &|| bar.inc(1)));
    bar.finish_and_clear();
    let interrupted = rows.len() < indices.len();
    let failed = rows.iter().filter(|r| r.outcome.is_err()).count();
    let results = table::table(&study.grid, &rows);
    let text = results.to_csv();
    let manifest = Manifest::new(&study, shard, rows.len(), interrupted);
    let written = match shard {
        Some(s) => {
            fs::create_dir_all(&target).with_context(|| format!("creating {}", target.display()))?;
            write_atomic(&target.join(format!("{}.csv", s.stem())), &text)?;
            write_atomic(&target.join(format!("{}.json", s.stem())), &manifest.to_json())?;
            target.join(format!("{}.csv", s.stem()))
        }
        None => write_table(&target, &manifest, &results)?,
    };
    println!(
        "{} of {} points in {:.2} s ({} failed); wrote {}",
        rows.len(),
        indices.len(),
        started.elapsed().as_secs_f64(),
        failed,
        written.display()
    );
    if interrupted {
        bail!(
            "interrupted after {} of {} points; the finished rows are in {}",
            rows.len(),
            indices.len(),
            written.display()
        );
    }
    Ok(())
}

/// `vibrobot sweep merge`.
pub fn merge(parts: &[PathBuf], out: &Path) -> Result<()> {
    let files = shard::part_files(parts)?;
    let (manifest, text) = shard::merge(&files)?;
    let written = write_table(out, &manifest, &Table::parse(&text))?;
    println!("merged {} parts, {} points; wrote {}", files.len(), manifest.rows, written.display());
    Ok(())
}

/// Writes `sweep.csv`, `manifest.json` and the figure into a new directory `target`.
fn write_table(target: &Path, manifest: &Manifest, results: &Table) -> Result<PathBuf> {
    let dir = OutDir::create(target).with_context(|| format!("creating {}", target.display()))?;
    fs::write(dir.path("sweep.csv"), results.to_csv())?;
    fs::write(dir.path("manifest.json"), manifest.to_json())?;
    if let Drawn::None(n) = sweep_figure(&dir.path("sweep"), &manifest.grid, results)? {
        eprintln!("note: no figure for a grid of {n} keys");
    }
    Ok(dir.commit()?)
}

/// Arguments of `vibrobot bifurcation`.
#[derive(Args, Debug)]
pub struct BifurcationArgs {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// The varied key: KEY=START:STOP:N (or :log, or a list).
    #[arg(long = "vary", value_name = "KEY=SPEC")]
    pub vary: String,
    /// Space the range logarithmically.
    #[arg(long)]
    pub log: bool,
    /// Override a scenario value (repeatable).
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    pub set: Vec<String>,
    /// Start each value from the previous value's final state (continuation) instead of rest.
    #[arg(long = "continue")]
    pub continuation: bool,
    /// Excitation periods discarded as transient at each value.
    #[arg(long, default_value_t = 200)]
    pub skip: usize,
    /// Stroboscopic samples kept at each value.
    #[arg(long, default_value_t = 40)]
    pub samples: usize,
    /// Output directory [default: out/<scenario>-bifurcation, with +KEY=VALUE appended for each --set].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// `vibrobot bifurcation`.
pub fn bifurcation_cmd(a: &BifurcationArgs) -> Result<()> {
    if a.samples == 0 {
        bail!("--samples 0: must be at least 1");
    }
    let study = study(&a.scenario, std::slice::from_ref(&a.vary), a.log, &a.set, StudyOptions::default())?;
    let names = bifurcation::component_names(&study).map_err(anyhow::Error::msg)?;
    let opts = BifurcationOptions { skip: a.skip, samples: a.samples, continuation: a.continuation };
    let started = Instant::now();
    let cols = bifurcation::bifurcation(&study, &opts);
    let key = &study.grid.axes[0].key;
    let target = a.out.clone().unwrap_or_else(|| default_out(&a.scenario, Some("bifurcation"), &a.set));
    let dir = OutDir::create(&target).with_context(|| format!("creating {}", target.display()))?;
    fs::write(dir.path("bifurcation.csv"), bifurcation::render(key, names, &cols))?;
    bifurcation_figure(&dir.path("bifurcation"), key, names, &cols, a.continuation)?;
    let failed = cols.iter().filter(|c| c.outcome.is_err()).count();
    let written = dir.commit()?;
    println!(
        "{} values x {} samples in {:.2} s ({} failed); wrote {}",
        cols.len(),
        a.samples,
        started.elapsed().as_secs_f64(),
        failed,
        written.display()
    );
    Ok(())
}
