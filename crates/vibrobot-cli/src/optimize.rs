//! `vibrobot optimize`: the best design within bounds, from the study library's CMA-ES.

use std::fs;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::Args;
use vibrobot_scenario::number::significant;
use vibrobot_scenario::outdir::OutDir;
use vibrobot_scenario::Scenario;
use vibrobot_study::optimize::polish::{Polish, Status};
use vibrobot_study::optimize::{
    self, figure, landscape, parse_bounds, Constraint, Objective, Problem, Settings, Stop,
};

use crate::flags::{flagged, setting};
use crate::out_path::default_out;
use crate::study::{pool, progress, SteadyArgs};

/// Arguments of `vibrobot optimize`.
#[derive(Args, Debug)]
pub struct OptimizeArgs {
    /// Scenario file (TOML); `simulation.t_end_s` is each point's time limit.
    pub scenario: PathBuf,
    /// A varied key and its bounds, KEY=LO:HI (repeatable).
    #[arg(long = "vary", value_name = "KEY=LO:HI", required = true)]
    pub vary: Vec<String>,
    /// What to optimise: max:FIELD or min:FIELD, FIELD a numeric steady-state field
    /// (steady_mean_speed_m_s, max_accel_m_s2, ...).
    #[arg(long, value_name = "max:FIELD|min:FIELD")]
    pub objective: String,
    /// A limit on a field, FIELD<=V or FIELD>=V (repeatable).
    #[arg(long = "constraint", value_name = "FIELD<=V")]
    pub constraint: Vec<String>,
    /// Override a scenario value for every point (repeatable).
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    pub set: Vec<String>,
    /// Seed of the search (the result depends on it only, not on the threads).
    #[arg(long, default_value_t = Settings::default().seed)]
    pub seed: u64,
    /// Evaluation budget of the search.
    #[arg(long, default_value_t = Settings::default().evaluations)]
    pub evaluations: usize,
    /// Iterations of the gradient polish after the search (objective steady_mean_speed_m_s
    /// over real keys; 0: none).
    #[arg(long, value_name = "N", default_value_t = Settings::default().polish)]
    pub polish: usize,
    /// Points per varied key of the coarse sweep drawn under the path (1 or 2 keys; 0: none).
    #[arg(long, default_value_t = 41)]
    pub landscape: usize,
    /// Output directory [default: out/<scenario>-optimize, with +KEY=VALUE appended for each --set].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Worker threads [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
    #[command(flatten)]
    pub steady: SteadyArgs,
}

/// `vibrobot optimize`.
pub fn optimize(a: &OptimizeArgs) -> Result<()> {
    let bounds = parse_bounds(&a.vary).map_err(flagged)?;
    let objective = Objective::parse(&a.objective).map_err(flagged)?;
    let constraints =
        a.constraint.iter().map(|c| Constraint::parse(c)).collect::<Result<Vec<_>, _>>().map_err(flagged)?;
    let settings =
        Settings { seed: a.seed, evaluations: a.evaluations, polish: a.polish, ..Settings::default() };
    settings.check(bounds.len()).map_err(setting)?;
    let base = Scenario::load(&a.scenario, &a.set)?;
    let problem = Problem::new(base, bounds, objective, constraints, a.steady.options()?).map_err(flagged)?;
    let target = a.out.clone().unwrap_or_else(|| default_out(&a.scenario, Some("optimize"), &a.set));
    let cancel = crate::interrupt::first_signal_cancels();
    let pool = pool(a.threads)?;
    let bar = progress(settings.evaluations);
    let started = Instant::now();
    let outcome = pool.install(|| optimize::optimize(&problem, &settings, cancel, &|| bar.inc(1)));
    bar.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    let land = (outcome.stop == Stop::Budget && a.landscape > 0 && problem.bounds.len() <= 2)
        .then(|| pool.install(|| landscape(&problem, a.landscape, cancel)));

    let dir = OutDir::create(&target).with_context(|| format!("creating {}", target.display()))?;
    let json = optimize::optimum_json(&problem, &settings, &outcome);
    fs::write(dir.path("optimum.json"), serde_json::to_string_pretty(&json)? + "\n")?;
    fs::write(dir.path("history.csv"), optimize::history_csv(&problem, &outcome))?;
    figure::convergence_figure(&dir.path("convergence"), &problem, &outcome)?;
    figure::gap_figure(&dir.path("convergence-gap"), &problem, &outcome)?;
    if let Some(land) = &land {
        figure::landscape_figure(&dir.path("landscape"), &problem, &outcome, land)?;
    }
    let written = dir.commit()?;
    let field = problem.objective.field.name;
    match outcome.best() {
        Some(best) => {
            let point: Vec<String> = problem
                .bounds
                .iter()
                .zip(&best.values)
                .map(|(b, v)| format!("{} = {}{}", b.key.path, significant(*v, 6), unit_suffix(b.key.unit)))
                .collect();
            println!(
                "{} = {}{} at {} ({} evaluations in {elapsed:.2} s; polish: {}); wrote {}",
                field,
                significant(best.objective.expect("a feasible point has an objective"), 6),
                problem.objective.field.unit(),
                point.join(", "),
                outcome.history.len(),
                polish_summary(&outcome.polish),
                written.display()
            );
        }
        None => println!(
            "no feasible point in {} evaluations; wrote {}",
            outcome.history.len(),
            written.display()
        ),
    }
    if outcome.stop == Stop::Interrupted {
        bail!(
            "interrupted after {} evaluations; the best so far is in {}",
            outcome.history.len(),
            written.display()
        );
    }
    if outcome.best.is_none() {
        bail!("no evaluated point met every constraint (see {})", written.join("history.csv").display());
    }
    Ok(())
}

/// ` UNIT` of a key, nothing for a dimensionless one.
pub(crate) fn unit_suffix(unit: &str) -> String {
    match unit {
        "-" | "" => String::new(),
        unit => format!(" {unit}"),
    }
}

/// What the polish did, in a few words.
fn polish_summary(p: &Polish) -> String {
    match (&p.status, p.before, p.after) {
        (Status::Skipped(why), ..) => format!("skipped, {why}"),
        (status, Some(before), Some(after)) => format!(
            "{}, {} steps, {} evaluations, {:+.3e} relative",
            status.name(),
            p.iterations,
            p.evaluations,
            (after - before) / before.abs().max(f64::MIN_POSITIVE)
        ),
        (status, ..) => status.name().into(),
    }
}
