//! `vibrobot continue`: a periodic orbit followed in one parameter, or its period doublings
//! followed in two (`--follow period-doubling`).

use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use std::sync::atomic::AtomicBool;
use vibrobot_scenario::keys;
use vibrobot_scenario::number::significant;
use vibrobot_scenario::outdir::OutDir;
use vibrobot_scenario::Scenario;
use vibrobot_study::continuation::two_parameter::{
    curves_csv, curves_figure, doubling_curves, period_map, CurveOptions,
};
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
    /// Largest step (the default of each mode where not given).
    pub max_step: Option<f64>,
    pub depth: usize,
    /// Points of the figure's brute-force underlay (per side of the map with --follow).
    pub underlay: Option<usize>,
}

pub fn run(
    path: &Path,
    vary: &[String],
    follow: Option<&str>,
    sets: &[String],
    settings: &Settings,
    out: Option<PathBuf>,
) -> Result<()> {
    let vary = match (vary, follow) {
        ([one], None) => one,
        (_, None) => bail!("--vary: {} ranges given; one, or two with --follow period-doubling", vary.len()),
        ([a, b], Some("period-doubling")) => return curves(path, [a, b], sets, settings, out),
        (_, Some("period-doubling")) => {
            bail!("--follow period-doubling: needs two --vary ranges (the plane), {} given", vary.len())
        }
        (_, Some(other)) => bail!("--follow {other}: expected period-doubling"),
    };
    let (key, start, stop) = range(vary)?;
    let Settings { multiple, max_step, depth, underlay } = *settings;
    let max_step = max_step.unwrap_or(ContinuationOptions::new(&key, start, stop).max_step);
    let underlay = underlay.unwrap_or(60);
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

/// `vibrobot continue --follow period-doubling`: the period-doubling curves in the plane of the
/// two ranges, `curves.csv` and `curves.png/.svg` over the brute-force period map.
fn curves(
    path: &Path,
    vary: [&String; 2],
    sets: &[String],
    settings: &Settings,
    out: Option<PathBuf>,
) -> Result<()> {
    let (k1, a1, b1) = range(vary[0])?;
    let (k2, a2, b2) = range(vary[1])?;
    if k1 == k2 {
        bail!("--vary {}: the two ranges vary the same key", vary[1]);
    }
    for (spec, a, b) in [(vary[0], a1, b1), (vary[1], a2, b2)] {
        if a == b {
            bail!("--vary {spec}: the range is empty");
        }
    }
    let defaults = CurveOptions::new(&k1, (a1, b1), &k2, (a2, b2));
    let opts = CurveOptions {
        first: ContinuationOptions { multiple: settings.multiple, ..defaults.first.clone() },
        max_step: settings.max_step.unwrap_or(defaults.max_step),
        ..defaults
    }
    .checked()
    .map_err(crate::flags::setting)?;
    let (s, model) = crate::files::load_lumped(path, sets)?;
    let started = Instant::now();
    let found = match doubling_curves(&s, &opts) {
        Err(ContinuationError::NoPeriod { key, value, what }) => {
            bail!("continuation failed: the motion from rest at {key} = {value} is {what}: give --multiple n")
        }
        found => found.context("continuation failed")?,
    };
    let elapsed = started.elapsed();
    let n = settings.underlay.unwrap_or(30);
    let map = if n == 0 { None } else { Some(period_map(&s, [&k1, &k2], [(a1, b1), (a2, b2)], n)?) };
    let stem = path.file_stem().map_or("run".into(), |x| x.to_string_lossy().into_owned());
    let target = out.unwrap_or_else(|| default_out(path, Some("continue"), sets));
    let dir = OutDir::create(&target).with_context(|| format!("creating {}", target.display()))?;
    fs::write(dir.path("curves.csv"), curves_csv(&found.curves, [&k1, &k2], model.relative_names()))?;
    let title = format!("Period-doubling curves ({stem})");
    curves_figure(&dir.path("curves"), &title, [&k1, &k2], &found.curves, map.as_ref())?;
    let written = dir.commit()?;
    let points: usize = found.curves.iter().map(|c| c.points.len()).sum();
    let periods: f64 =
        found.branch.periods_simulated + found.curves.iter().map(|c| c.periods_simulated).sum::<f64>();
    println!(
        "{} period-doubling curve(s) from the {} branch in {k1} = {a1}..{b1} at {k2} = {}: {points} points in \
         {:.2} s ({periods:.0} periods simulated)",
        found.curves.len(),
        found.branch.name,
        short(found.second_start),
        elapsed.as_secs_f64(),
    );
    let at = |p: [f64; 2]| format!("{k1} = {}, {k2} = {}", short(p[0]), short(p[1]));
    for c in &found.curves {
        println!("{}: {} points ({:.0} periods)", c.name, c.points.len(), c.periods_simulated);
        for p in c.points.iter().filter(|p| !p.labels.is_empty()) {
            let labels: Vec<&str> = p.labels.iter().map(|l| l.name()).collect();
            println!("  {}: {}", at(p.parameters), labels.join(", "));
        }
        for end in &c.ends {
            println!("  ends at {}: {}", at(end.parameters), end.reason);
        }
    }
    for why in &found.failures {
        println!("  {why}");
    }
    if let Some(map) = &map {
        println!(
            "  period map under the curves: {n} x {n} runs from rest ({} periodic)",
            map.periods.iter().flatten().count()
        );
    }
    println!("  wrote {}", written.display());
    Ok(())
}

/// `v` to 6 significant digits without trailing zeros (`0.009`, `5.83065`).
fn short(v: f64) -> String {
    let s = significant(v, 6);
    if s.contains('.') && !s.contains('e') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}
