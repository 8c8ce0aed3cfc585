//! The files of one run inside an output directory.

use std::fs;
use std::path::Path;

use anyhow::{Context, Result};
use vibrobot_core::Run;
use vibrobot_plot::{kinematics, Series};
use vibrobot_scenario::output::{write_events, write_summary, write_timeseries};
use vibrobot_scenario::scenario::KEYS;
use vibrobot_scenario::{Model, Scenario};

/// Default figure title of a scenario.
pub fn title(s: &Scenario, model: &Model) -> String {
    s.output.title.clone().unwrap_or_else(|| {
        let f = s.frequency_hz();
        match model {
            Model::Centrifugal(_) => format!("Centrifugal robot, f = {f} Hz"),
            Model::Solenoid(m) => format!("Solenoid robot, f = {f} Hz, {} force", m.params.waveform.name()),
        }
    })
}

/// The plotted series of a run.
pub fn series<'a>(label: String, run: &'a Run) -> Series<'a> {
    let tr = &run.trajectory;
    Series { label, t: &tr.t, a: &tr.a1, v: &tr.y[1], x: &tr.y[0] }
}

/// Writes the data files, the resolved scenario and the figure of one run into `dir`.
pub fn write_run(dir: &Path, s: &Scenario, model: &Model, run: &Run) -> Result<()> {
    fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let ctx = |f: &str| format!("writing {}", dir.join(f).display());
    write_timeseries(&dir.join("timeseries.csv"), run).with_context(|| ctx("timeseries.csv"))?;
    write_events(&dir.join("events.csv"), run).with_context(|| ctx("events.csv"))?;
    write_summary(&dir.join("summary.json"), model, &s.options(), run)
        .with_context(|| ctx("summary.json"))?;
    fs::write(dir.join("scenario.toml"), s.to_toml()).with_context(|| ctx("scenario.toml"))?;
    kinematics(&dir.join("figure"), &title(s, model), &[series(title(s, model), run)])?;
    Ok(())
}

/// `vibrobot keys`: the scenario reference as a Markdown table.
pub fn keys_table() -> String {
    let mut out = String::from("| key | unit | default | valid range | meaning |\n|---|---|---|---|---|\n");
    for k in KEYS {
        out += &format!("| `{}` | {} | {} | {} | {} |\n", k.path, k.unit, k.default, k.range, k.meaning);
    }
    out
}
