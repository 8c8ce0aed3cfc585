//! `vibrobot fit`: the scenario values that best explain a measured trace, or reported points.

use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use vibrobot_scenario::number::{signed, significant, with_error};
use vibrobot_scenario::outdir::OutDir;
use vibrobot_scenario::Scenario;
use vibrobot_study::fit::{self, points, Data, Fit, FitProblem, Trace};
use vibrobot_study::optimize::parse_bounds;

use crate::flags::flagged;
use crate::optimize::unit_suffix;
use crate::out_path::default_out;

/// Arguments of `vibrobot fit`.
#[derive(Args, Debug)]
pub struct FitArgs {
    /// Scenario file (TOML): the model and every value not fitted.
    pub scenario: PathBuf,
    /// The measured trace: CSV with `t` and any of x1, v1, a1, x2 (optional weights w_x1, ...).
    #[arg(long, value_name = "TRACE.csv", required_unless_present = "points", conflicts_with = "points")]
    pub data: Option<PathBuf>,
    /// Reported points instead of a trace: TOML ([[point]]) or CSV of quantity, t_s or
    /// from_s/to_s, frequency_hz, value, tolerance, source.
    #[arg(long, value_name = "POINTS.toml|csv")]
    pub points: Option<PathBuf>,
    /// A fitted key and its bounds, KEY=LO:HI (repeatable).
    #[arg(long = "vary", value_name = "KEY=LO:HI", required = true)]
    pub vary: Vec<String>,
    /// Override a scenario value (repeatable).
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    pub set: Vec<String>,
    /// Starts of the fit: the scenario's own values, then points drawn in the bounds.
    #[arg(long, default_value_t = 4)]
    pub starts: usize,
    /// Seed of the drawn starts.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output directory [default: out/<scenario>-fit, with +KEY=VALUE appended for each --set].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// `vibrobot fit`.
pub fn fit(a: &FitArgs) -> Result<()> {
    let bounds = parse_bounds(&a.vary).map_err(flagged)?;
    let path = a.data.as_ref().or(a.points.as_ref()).expect("clap requires one");
    let origin = path.display().to_string();
    let text = fs::read_to_string(path).with_context(|| format!("reading {origin}"))?;
    let base = Scenario::load(&a.scenario, &a.set)?;
    let problem = if a.data.is_some() {
        FitProblem::new(base, bounds, Trace::parse(&text, &origin)?, &origin)?
    } else {
        FitProblem::points(base, bounds, points::parse(&text, &origin)?, &origin)?
    };
    let started = Instant::now();
    let f = fit::fit(&problem, a.starts, a.seed)?;
    let elapsed = started.elapsed().as_secs_f64();
    let target = a.out.clone().unwrap_or_else(|| default_out(&a.scenario, Some("fit"), &a.set));
    let dir = OutDir::create(&target).with_context(|| format!("creating {}", target.display()))?;
    write(dir.root(), &problem, &f)?;
    if let Data::Points(points) = &problem.data {
        for (p, r) in points.iter().zip(&f.residuals) {
            // Two significant digits of the tolerance, and as many decimals for the values.
            let (value, tolerance) = with_error(p.value, p.tolerance, 4);
            let (model, _) = with_error(p.value + r * p.tolerance, p.tolerance, 4);
            let unit = p.measure.unit();
            println!(
                "{}: reported {value} ± {tolerance} {unit}, model {model} {unit} ({} tolerances)",
                p.describe(),
                signed(*r, 2)
            );
        }
    }
    let written = dir.commit()?;
    for ((b, x), se) in problem.bounds.iter().zip(&f.x).zip(&f.standard_errors) {
        let unit = unit_suffix(b.key.unit);
        if b.at_bound(*x) {
            println!(
                "{} = {}{unit}, at its bound ({} .. {}{unit}): no standard error",
                b.key.path,
                significant(*x, 6),
                b.lo,
                b.hi
            );
        } else {
            let (x, se) = with_error(*x, *se, 6);
            println!("{} = {x} ± {se}{unit}", b.key.path);
        }
    }
    println!(
        "residual norm {} over {} values ({} dof), {} starts in {elapsed:.2} s; wrote {}",
        significant(f.residual_norm, 4),
        problem.len(),
        f.dof,
        f.starts,
        written.display()
    );
    Ok(())
}

/// Writes `fit.json`, `fitted.toml` and the figure `fit.png` (`.svg`) of the fit `f` into `folder`.
pub fn write(folder: &Path, problem: &FitProblem, f: &Fit) -> Result<()> {
    let json = serde_json::to_string_pretty(&fit::fit_json(problem, f))? + "\n";
    fs::write(folder.join("fit.json"), json)?;
    fs::write(folder.join("fitted.toml"), problem.scenario(&f.x)?.to_toml())?;
    let stem = folder.join("fit");
    match &problem.data {
        Data::Trace(trace) => {
            let model = problem.predict_trace(trace, &f.x)?;
            fit::figure::trace(&stem, &format!("Fit to {}", problem.origin), trace, &model)?;
        }
        Data::Points(points) => {
            let keys = match problem.bounds.as_slice() {
                [b] => b.key.path.to_string(),
                bounds => format!("{} keys", bounds.len()),
            };
            let title = format!("{keys} fitted to the {} points of {}", points.len(), problem.origin);
            fit::figure::points(&stem, &title, points, &f.residuals)?;
        }
    }
    Ok(())
}
