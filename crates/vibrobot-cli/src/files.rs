//! The files of one run inside an output directory.

use std::fs;
use std::path::Path;

use anyhow::{Context, Result};
use vibrobot_core::energy::{EnergySample, JumpLoss, Loss};
use vibrobot_core::Run;
use vibrobot_plot::{energy, kinematics, Account, Series};
use vibrobot_scenario::output::{
    decimate, write_events, write_summary, write_timeseries, Decimated, Decimator,
};
use vibrobot_scenario::{Model, Scenario};
pub use vibrobot_study::figure::series;

/// Loads a scenario and builds its lumped model; prints the notes on keys it does not use.
pub fn load_lumped(path: &Path, sets: &[String]) -> Result<(Scenario, Model)> {
    let s = Scenario::load(path, sets)?;
    let (model, notes) = Model::from_scenario(&s)?;
    for n in notes {
        eprintln!("note: {n}");
    }
    Ok((s, model))
}

/// Figure title of a scenario: `output.title`, else the model's.
pub fn title(s: &Scenario, model: &Model) -> String {
    s.title().map_or_else(|| model.title(), str::to_owned)
}

/// Title of a run's figures: the scenario's title, the duration and the scenario's `name`,
/// so that runs of one robot at other durations or from other files tell themselves apart.
pub fn run_title(s: &Scenario, model: &Model, name: &str) -> String {
    format!("{}, {} s ({name})", title(s, model), s.t_end())
}

/// Intervals of the min/max decimation of a run's figure: the figure is 1100 px wide, so
/// this is about two per pixel column of its plots.
pub const FIGURE_BUCKETS: usize = 2000;

/// The decimator of a run's figure, for the scenario's samples.
pub fn figure_decimator(s: &Scenario) -> Decimator {
    Decimator::new(0.0, s.t_end(), s.timeseries_rows() as usize, FIGURE_BUCKETS)
}

/// Writes the data files, the resolved scenario and the figure of a run of the scenario `name`
/// that kept its samples and events into `dir`.
pub fn write_run(dir: &Path, name: &str, s: &Scenario, model: &Model, run: &Run) -> Result<()> {
    fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let ctx = |f: &str| format!("writing {}", dir.join(f).display());
    write_timeseries(&dir.join("timeseries.csv"), run).with_context(|| ctx("timeseries.csv"))?;
    write_events(&dir.join("events.csv"), run).with_context(|| ctx("events.csv"))?;
    finish_run(dir, name, s, model, run, &decimate(&run.trajectory, FIGURE_BUCKETS))
}

/// Writes `summary.json`, the resolved scenario and the figure (from `figure`) of a run of the
/// scenario `name` into `dir`, whose data files are already written.
pub fn finish_run(
    dir: &Path,
    name: &str,
    s: &Scenario,
    model: &Model,
    run: &Run,
    figure: &Decimated,
) -> Result<()> {
    let ctx = |f: &str| format!("writing {}", dir.join(f).display());
    write_summary(&dir.join("summary.json"), model, &s.options(), run)
        .with_context(|| ctx("summary.json"))?;
    fs::write(dir.join("scenario.toml"), s.to_toml()).with_context(|| ctx("scenario.toml"))?;
    let title = run_title(s, model, name);
    let steps;
    let figure = if figure.thinned {
        steps = figure.steps();
        &steps
    } else {
        figure
    };
    let series = Series { label: title.clone(), t: &figure.t, a: &figure.a, v: &figure.v, x: &figure.x };
    kinematics(&dir.join("figure"), &title, &[series])?;
    if !run.energy.is_empty() {
        energy_figure(&dir.join("energy"), &title, &run.energy)?;
    }
    Ok(())
}

/// `energy.png`/`.svg`: the run's cumulative energy account.
fn energy_figure(stem: &Path, title: &str, samples: &[EnergySample]) -> Result<()> {
    let column = |f: &dyn Fn(&EnergySample) -> f64| samples.iter().map(f).collect::<Vec<f64>>();
    let names = Loss::ALL.iter().map(|l| l.name()).chain(JumpLoss::ALL.iter().map(|l| l.name()));
    let losses: Vec<(&str, Vec<f64>)> = names
        .enumerate()
        .map(|(k, name)| (name.trim_end_matches("_j"), column(&|s| s.losses_j[k])))
        .collect();
    let account = Account {
        t: &column(&|s| s.t),
        input: &column(&|s| s.input_j),
        losses: &losses,
        stored: &column(&|s| s.stored_j),
        residual: &column(&|s| s.residual_j()),
    };
    energy(stem, &format!("{title}: energy"), &account)?;
    Ok(())
}
