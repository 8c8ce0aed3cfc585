//! The data files of a run, in SI units.
//!
//! - `timeseries.csv`: `t,x1,v1,a1` (plus `x2,v2` for the solenoid robot), uniform samples of
//!   the dense output; numbers in shortest round-trip form;
//! - `events.csv`: `t,kind,guard,` then the state after the event;
//! - `summary.json`: the figures of [`vibrobot_core::Summary`], event counts, integrator
//!   statistics and the resolved parameters.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

use serde_json::{json, Value};
use vibrobot_core::{Options, Run};

use crate::registry::Model;

/// Writes `timeseries.csv`.
pub fn write_timeseries(path: &Path, run: &Run) -> io::Result<()> {
    let tr = &run.trajectory;
    let mut w = BufWriter::new(File::create(path)?);
    // Column order: t, x1, v1, a1, then the other state components.
    let extra: Vec<usize> = (2..tr.names.len()).collect();
    write!(w, "t,x1,v1,a1")?;
    for &i in &extra {
        write!(w, ",{}", tr.names[i])?;
    }
    writeln!(w)?;
    for k in 0..tr.len() {
        write!(w, "{},{},{},{}", tr.t[k], tr.y[0][k], tr.y[1][k], tr.a1[k])?;
        for &i in &extra {
            write!(w, ",{}", tr.y[i][k])?;
        }
        writeln!(w)?;
    }
    w.flush()
}

/// Writes `events.csv`.
pub fn write_events(path: &Path, run: &Run) -> io::Result<()> {
    let mut w = BufWriter::new(File::create(path)?);
    write!(w, "t,kind,guard")?;
    for n in &run.trajectory.names {
        write!(w, ",{n}")?;
    }
    writeln!(w)?;
    for e in &run.events {
        write!(w, "{},{},{}", e.t, e.kind, e.guard)?;
        for v in &e.y {
            write!(w, ",{v}")?;
        }
        writeln!(w)?;
    }
    w.flush()
}

/// The content of `summary.json`.
pub fn summary_json(model: &Model, opts: &Options, run: &Run) -> Value {
    let s = &run.summary;
    let final_state: serde_json::Map<String, Value> =
        run.trajectory.names.iter().zip(&s.final_state).map(|(n, v)| (n.to_string(), json!(v))).collect();
    json!({
        "robot": model.kind(),
        "parameters": model.parameters(),
        "t_end_s": s.t_end_s,
        "final_displacement_m": s.final_displacement_m,
        "mean_speed_m_s": s.mean_speed_m_s,
        "steady_mean_speed_m_s": s.steady_mean_speed_m_s,
        "steady_window_start_s": s.steady_window_start_s,
        "min_speed_m_s": s.min_speed_m_s,
        "max_speed_m_s": s.max_speed_m_s,
        "min_accel_m_s2": s.min_accel_m_s2,
        "max_accel_m_s2": s.max_accel_m_s2,
        "final_state": final_state,
        "events": s.stats.events,
        "integrator": {
            "method": opts.method.name(),
            "rtol": opts.rtol,
            "atol": opts.atol,
            "accepted_steps": s.stats.accepted_steps,
            "rejected_steps": s.stats.rejected_steps,
            "rhs_evals": s.stats.rhs_evals,
        },
    })
}

/// Writes `summary.json`.
pub fn write_summary(path: &Path, model: &Model, opts: &Options, run: &Run) -> io::Result<()> {
    let mut w = BufWriter::new(File::create(path)?);
    serde_json::to_writer_pretty(&mut w, &summary_json(model, opts, run))?;
    writeln!(w)?;
    w.flush()
}
