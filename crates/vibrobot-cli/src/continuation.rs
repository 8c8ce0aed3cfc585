//! `vibrobot continue`: a periodic orbit followed in one parameter.

use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use std::sync::atomic::AtomicBool;
use vibrobot_scenario::keys;
use vibrobot_scenario::number::significant;
use vibrobot_scenario::outdir::OutDir;
use vibrobot_scenario::Scenario;
use vibrobot_study::continuation::{
    branch_csv, branch_figure, continue_orbit, ContinuationError, ContinuationOptions,
};
use vibrobot_study::grid::Grid;
use vibrobot_study::sweep::{Study, StudyOptions};

use crate::out_path::default_out;

/// Parses `KEY=START:STOP`.
fn range(spec: &str) -> Result<(String, f64, f64)> {
    let err = || anyhow::anyhow!("--vary {spec}: expected KEY=START:STOP");
    let (key, rest) = spec.split_once('=').ok_or_else(err)?;
    let (a, b) = rest.split_once(':').ok_or_else(err)?;
    let num = |t: &str| -> Result<f64> {
        let v: f64 =
            t.trim().parse().map_err(|_| anyhow::anyhow!("--vary {spec}: `{}` is not a number", t.trim()))?;
        if !v.is_finite() {
            bail!("--vary {spec}: `{}` is not a finite number", t.trim());
        }
        Ok(v)
    };
    let key = key.trim();
    if keys::find(key).is_none() {
        bail!("--vary {spec}: no such key `{key}` (see `vibrobot keys`)");
    }
    Ok((key.to_string(), num(a)?, num(b)?))
}

/// The mean speed of the attractor from rest at `n` points of `key = start..stop` (a sweep of
/// the study crate; points that find no steady state are left out), for the figure's
/// underlay.
fn attractors(s: &Scenario, key: &str, start: f64, stop: f64, n: usize) -> Result<Vec<(f64, f64)>> {
    if n == 0 {
        return Ok(Vec::new());
    }
    let grid = Grid::parse(&[format!("{key}={start}:{stop}:{n}")], false)?;
    let study = Study::of_scenario(s.clone(), "the continued scenario", grid, StudyOptions::default())?;
    let indices: Vec<usize> = (0..study.grid.len()).collect();
    let rows = study.run(&indices, &AtomicBool::new(false), &|| {});
    Ok(rows
        .into_iter()
        .filter_map(|row| row.outcome.ok().map(|p| (row.values[0], p.steady.steady_mean_speed_m_s)))
        .collect())
}

/// The settings of `vibrobot continue` besides the scenario and the range.
pub struct Settings {
    pub multiple: Option<usize>,
    pub max_step: f64,
    pub depth: usize,
    /// Points of the figure's brute-force underlay.
    pub underlay: usize,
}

pub fn run(
    path: &Path,
    vary: &str,
    sets: &[String],
    settings: &Settings,
    out: Option<PathBuf>,
) -> Result<()> {
    let (key, start, stop) = range(vary)?;
    let Settings { multiple, max_step, depth, underlay } = *settings;
    let opts =
        ContinuationOptions { multiple, max_step, depth, ..ContinuationOptions::new(&key, start, stop) }
            .checked()
            .map_err(|e| {
                anyhow::anyhow!("--{} {}: must be {}", e.name.replace('_', "-"), e.value, e.expected)
            })?;
    let (s, model) = crate::files::load_lumped(path, sets)?;
    let started = Instant::now();
    let branches = match continue_orbit(&s, &opts) {
        Err(ContinuationError::NoPeriod { key, value, what }) => {
            bail!("continuation failed: the motion from rest at {key} = {value} is {what}: give --multiple n")
        }
        found => found.context("continuation failed")?,
    };
    let elapsed = started.elapsed();
    let attractors = attractors(&s, &key, start, stop, underlay)?;
    let stem = path.file_stem().map_or("run".into(), |x| x.to_string_lossy().into_owned());
    let target = out.unwrap_or_else(|| default_out(path, Some("continue"), sets));
    let dir = OutDir::create(&target).with_context(|| format!("creating {}", target.display()))?;
    fs::write(dir.path("branch.csv"), branch_csv(&branches, &key, model.relative_names()))?;
    let against = vibrobot_study::figure::key_label(&key);
    let title = format!("Periodic orbits against {} ({stem})", vibrobot_study::figure::label_name(&against));
    branch_figure(&dir.path("branch"), &title, &key, &branches, &attractors)?;
    let written = dir.commit()?;
    let points: usize = branches.iter().map(|b| b.points.len()).sum();
    let periods: f64 = branches.iter().map(|b| b.periods_simulated).sum();
    println!(
        "{} branch(es): {points} points over {key} = {start}..{stop} in {:.2} s ({periods:.0} periods simulated)",
        branches.len(),
        elapsed.as_secs_f64(),
    );
    let unit = keys::find(&key).map_or(String::new(), |k| crate::optimize::unit_suffix(k.unit));
    for b in &branches {
        println!("{}: {} points ({:.0} periods)", b.name, b.points.len(), b.periods_simulated);
        for p in b.points.iter().filter(|p| !p.labels.is_empty()) {
            let labels: Vec<&str> = p.labels.iter().map(|l| l.name()).collect();
            println!("  {key} = {:.6}: {}", p.parameter, labels.join(", "));
        }
        if let Some(end) = &b.stopped {
            println!("  branch ends at {key} = {}{unit}: {}", significant(end.parameter, 5), end.reason);
        }
        for why in &b.switch_failures {
            println!("  {why}");
        }
    }
    println!("  wrote {}", written.display());
    Ok(())
}
