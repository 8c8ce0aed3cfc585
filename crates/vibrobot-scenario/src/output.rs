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

/// A number in shortest round-trip form: plain between 1e-4 and 1e6, scientific elsewhere.
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let a = self.0.abs();
        if a == 0.0 || (1e-4..1e6).contains(&a) || !a.is_finite() {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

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
        write!(w, "{},{},{},{}", Num(tr.t[k]), Num(tr.y[0][k]), Num(tr.y[1][k]), Num(tr.a1[k]))?;
        for &i in &extra {
            write!(w, ",{}", Num(tr.y[i][k]))?;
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
        write!(w, "{},{},{}", Num(e.t), e.kind, e.guard)?;
        for v in &e.y {
            write!(w, ",{}", Num(*v))?;
        }
        writeln!(w)?;
    }
    w.flush()
}

/// The motion figures of `summary.json`, common to every model.
pub fn motion_json(run: &Run) -> serde_json::Map<String, Value> {
    let s = &run.summary;
    let final_state: serde_json::Map<String, Value> =
        run.trajectory.names.iter().zip(&s.final_state).map(|(n, v)| (n.to_string(), json!(v))).collect();
    let v = json!({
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
    });
    match v {
        Value::Object(m) => m,
        _ => unreachable!("a JSON object literal"),
    }
}

/// The content of `summary.json` of a lumped run.
pub fn summary_json(model: &Model, opts: &Options, run: &Run) -> Value {
    let s = &run.summary;
    let mut m = motion_json(run);
    m.insert("robot".into(), json!(model.kind()));
    m.insert("model".into(), json!("lumped"));
    m.insert("parameters".into(), model.parameters());
    m.insert(
        "integrator".into(),
        json!({
            "method": opts.method.name(),
            "rtol": opts.rtol,
            "atol": opts.atol,
            "accepted_steps": s.stats.accepted_steps,
            "rejected_steps": s.stats.rejected_steps,
            "rhs_evals": s.stats.rhs_evals,
        }),
    );
    Value::Object(m)
}

/// Writes `value` as pretty JSON.
pub fn write_json(path: &Path, value: &Value) -> io::Result<()> {
    let mut w = BufWriter::new(File::create(path)?);
    serde_json::to_writer_pretty(&mut w, value)?;
    writeln!(w)?;
    w.flush()
}

/// Writes `summary.json`.
pub fn write_summary(path: &Path, model: &Model, opts: &Options, run: &Run) -> io::Result<()> {
    write_json(path, &summary_json(model, opts, run))
}

#[cfg(test)]
mod tests {
    use super::Num;

    #[test]
    fn numbers_round_trip() {
        for v in [0.0, 1.0, -0.5, 4.3248503970491287e-7, 0.0005, 123456.789, 2.5e9, -1e-300, 0.1 + 0.2] {
            let s = Num(v).to_string();
            assert_eq!(s.parse::<f64>().unwrap(), v, "{s}");
        }
        assert_eq!(Num(4.3248503970491287e-7).to_string(), "4.3248503970491287e-7");
        assert_eq!(Num(0.0005).to_string(), "0.0005");
    }
}
