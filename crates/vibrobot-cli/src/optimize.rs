//! `vibrobot optimize`: the best design within bounds, from the study library's CMA-ES.

use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::Args;
use vibrobot_plot::{heatmap_with_path, xy, Curve, Map, Scale, Style};
use vibrobot_scenario::number::significant;
use vibrobot_scenario::outdir::OutDir;
use vibrobot_scenario::Scenario;
use vibrobot_study::figure::{capitalised, key_label, label_name};
use vibrobot_study::optimize::polish::{Polish, Status};
use vibrobot_study::optimize::{
    self, landscape, parse_bounds, Constraint, Objective, Outcome, Problem, Settings, Stage, Stop,
};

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
    let bounds = parse_bounds(&a.vary)?;
    let objective = Objective::parse(&a.objective)?;
    let constraints = a.constraint.iter().map(|c| Constraint::parse(c)).collect::<Result<Vec<_>, _>>()?;
    let settings =
        Settings { seed: a.seed, evaluations: a.evaluations, polish: a.polish, ..Settings::default() };
    settings.check(bounds.len())?;
    let base = Scenario::load(&a.scenario, &a.set)?;
    let problem = Problem::new(base, bounds, objective, constraints, a.steady.options()?)?;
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
    convergence_figure(&dir.path("convergence"), &problem, &outcome)?;
    gap_figure(&dir.path("convergence-gap"), &problem, &outcome)?;
    if let Some(land) = &land {
        landscape_figure(&dir.path("landscape"), &problem, &outcome, land)?;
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

/// The best feasible objective against the evaluation count, over every feasible evaluation
/// (the search's and the polish's apart).
fn convergence_figure(stem: &Path, p: &Problem, o: &Outcome) -> Result<()> {
    let nan = |v: Option<f64>| v.unwrap_or(f64::NAN);
    let feasible = |stage: Stage| -> (Vec<f64>, Vec<f64>) {
        o.history
            .iter()
            .enumerate()
            .filter(|(_, r)| r.stage == stage && r.evaluation.feasible())
            .map(|(i, r)| ((i + 1) as f64, nan(r.evaluation.objective)))
            .unzip()
    };
    let n: Vec<f64> = (1..=o.history.len()).map(|i| i as f64).collect();
    let best: Vec<f64> = o.best_so_far(p).into_iter().map(nan).collect();
    let (search, polish) = (feasible(Stage::Search), feasible(Stage::Polish));
    let mut curves = vec![
        Curve { label: "each feasible evaluation".into(), x: &search.0, y: &search.1, style: Style::Markers },
        Curve { label: "best so far".into(), x: &n, y: &best, style: Style::Line },
    ];
    if !polish.0.is_empty() {
        curves.insert(
            1,
            Curve { label: "gradient polish".into(), x: &polish.0, y: &polish.1, style: Style::Markers },
        );
    }
    xy(
        stem,
        &format!("Convergence of {}", p.objective.spec()),
        "evaluation",
        p.objective.field.label,
        &curves,
        Scale::default(),
    )?;
    Ok(())
}

/// The best so far's relative gap to the final best, on a log axis, the search's part and the
/// polish's apart (none when fewer than two distinct values are above zero gap).
fn gap_figure(stem: &Path, p: &Problem, o: &Outcome) -> Result<()> {
    let Some(last) = o.best().and_then(|b| b.objective) else {
        return Ok(());
    };
    let gap = |stage: Stage| -> (Vec<f64>, Vec<f64>) {
        o.history
            .iter()
            .zip(o.best_so_far(p))
            .enumerate()
            .filter(|(_, (r, b))| r.stage == stage && b.is_some())
            .map(|(i, (_, b))| {
                ((i + 1) as f64, (b.unwrap() - last).abs() / last.abs().max(f64::MIN_POSITIVE))
            })
            .filter(|(_, g)| *g > 0.0)
            .unzip()
    };
    let (search, polish) = (gap(Stage::Search), gap(Stage::Polish));
    let distinct = search.1.iter().chain(&polish.1).any(|g| *g != search.1.first().copied().unwrap_or(0.0));
    if !distinct {
        return Ok(());
    }
    let curves = [
        Curve { label: "CMA-ES search".into(), x: &search.0, y: &search.1, style: Style::Line },
        Curve { label: "gradient polish".into(), x: &polish.0, y: &polish.1, style: Style::Line },
    ];
    xy(
        stem,
        &format!("Convergence of {}: gap to the final best", p.objective.spec()),
        "evaluation",
        "|best so far - final best| / |final best|",
        &curves,
        Scale { log_y: true, ..Scale::default() },
    )?;
    Ok(())
}

/// A note for a landscape drawn at its feasible points only.
fn feasible_only(p: &Problem) -> &'static str {
    if p.constraints.is_empty() {
        ""
    } else {
        " (feasible points only)"
    }
}

/// The coarse landscape with the path of improvements drawn on it: a curve over one key, a
/// map over two.
fn landscape_figure(stem: &Path, p: &Problem, o: &Outcome, land: &optimize::Landscape) -> Result<()> {
    let mut path: Vec<&[f64]> = Vec::new();
    let mut last = None;
    for (r, b) in o.history.iter().zip(o.best_so_far(p)) {
        if b.is_some() && b != last && r.evaluation.objective == b {
            path.push(&r.evaluation.values);
            last = b;
        }
    }
    match land.grid.axes.as_slice() {
        [ax] => {
            let y: Vec<f64> = land.objective.iter().map(|v| v.unwrap_or(f64::NAN)).collect();
            let (px, py): (Vec<f64>, Vec<f64>) = o
                .history
                .iter()
                .filter(|r| r.evaluation.feasible())
                .map(|r| (r.evaluation.values[0], r.evaluation.objective.unwrap_or(f64::NAN)))
                .unzip();
            let curves = [
                Curve {
                    label: format!("sweep, {} points", ax.values.len()),
                    x: &ax.values,
                    y: &y,
                    style: Style::Line,
                },
                Curve { label: "optimiser's evaluations".into(), x: &px, y: &py, style: Style::Markers },
            ];
            let x_label = key_label(&ax.key);
            let title = format!(
                "{} against {}{}",
                capitalised(label_name(p.objective.field.label)),
                label_name(&x_label),
                feasible_only(p)
            );
            xy(stem, &title, &x_label, p.objective.field.label, &curves, Scale::default())?;
        }
        [ax, ay] => {
            // Grid order has the first key slowest; the map wants rows of constant y.
            let (nx, ny) = (ax.values.len(), ay.values.len());
            let mut values = vec![None; nx * ny];
            for (k, v) in land.objective.iter().enumerate() {
                values[(k % ny) * nx + k / ny] = *v;
            }
            let (x_label, y_label) = (key_label(&ax.key), key_label(&ay.key));
            let missing = if p.constraints.is_empty() {
                "the run failed"
            } else {
                "infeasible: a constraint fails (or the run failed)"
            };
            let map = Map {
                x_label: &x_label,
                y_label: &y_label,
                value_label: p.objective.field.label,
                missing,
                xs: &ax.values,
                ys: &ay.values,
                values: &values,
            };
            let points: Vec<(f64, f64)> = path.iter().map(|v| (v[0], v[1])).collect();
            let title = format!(
                "{}: the optimiser's improvements over a {nx} × {ny} sweep",
                capitalised(label_name(p.objective.field.label))
            );
            heatmap_with_path(stem, &title, &map, &points)?;
        }
        _ => unreachable!("a landscape has one or two keys"),
    }
    Ok(())
}
