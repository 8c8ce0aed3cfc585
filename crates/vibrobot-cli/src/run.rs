//! `vibrobot run`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use vibrobot_scenario::number::fixed;
use vibrobot_scenario::outdir::OutDir;
use vibrobot_scenario::output::RunFiles;
use vibrobot_scenario::{Model, Scenario};

use crate::files;
use crate::out_path::default_out;

pub fn run(path: &Path, sets: &[String], out: Option<PathBuf>) -> Result<()> {
    let scenario = Scenario::load(path, sets)?;
    let target = out.clone().unwrap_or_else(|| default_out(path, None, sets));
    if scenario.is_multibody() {
        #[cfg(feature = "multibody")]
        return crate::multibody::run(&scenario, &target);
        #[cfg(not(feature = "multibody"))]
        anyhow::bail!("robot.model = multibody: this vibrobot was built without the `multibody` feature");
    }
    let (model, notes) = Model::from_scenario(&scenario)?;
    for n in notes {
        eprintln!("note: {n}");
    }
    scenario.check_output_size(model.state_names().len() + 2)?;
    let dir =
        OutDir::create(&target).with_context(|| format!("creating output directory {}", target.display()))?;
    let started = Instant::now();
    // The data files are written while the run is computed: nothing of it is kept in memory.
    let mut sink = RunFiles::create(dir.root(), model.state_names(), files::figure_decimator(&scenario))?;
    let run = model.run_scenario_into(&scenario, &mut sink);
    let figure = sink.finish()?;
    let run = run.context("simulation failed")?;
    let compute = started.elapsed();
    let name = path.file_stem().map_or("run".into(), |s| s.to_string_lossy().into_owned());
    files::finish_run(dir.root(), &name, &scenario, &model, &run, &figure)?;
    let written = dir.commit().with_context(|| format!("moving output into {}", target.display()))?;
    let s = &run.summary;
    if let Some(g) = s.ground.as_ref().filter(|g| g.airborne_fraction.is_none()) {
        if let Some(t) = g.first_lift_off_s {
            eprintln!(
                "note: the normal load falls to {:.4} N: the robot would leave the floor first at t = {t:.6} s \
                 (kept on it, as the paper's model; ground.flight = true lets it fly)",
                g.min_normal_load_n
            );
        }
    }
    println!(
        "{} robot, {} s: x1 = {} m, mean speed {} m/s, steady {} m/s",
        model.kind(),
        s.t_end_s,
        fixed(s.final_displacement_m, 6),
        fixed(s.mean_speed_m_s, 6),
        fixed(s.steady_mean_speed_m_s, 6)
    );
    println!(
        "  speed {} .. {} m/s, acceleration {} .. {} m/s^2",
        fixed(s.min_speed_m_s, 6),
        fixed(s.max_speed_m_s, 6),
        fixed(s.min_accel_m_s2, 4),
        fixed(s.max_accel_m_s2, 4)
    );
    println!(
        "  {} steps ({} rejected), {} RHS evaluations, events {:?}, {:.3} ms (with timeseries.csv)",
        s.stats.accepted_steps,
        s.stats.rejected_steps,
        s.stats.rhs_evals,
        s.stats.events_by_name(),
        compute.as_secs_f64() * 1e3
    );
    println!("  wrote {}", written.display());
    Ok(())
}
