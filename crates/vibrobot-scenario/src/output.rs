//! The data files of a run, in SI units.
//!
//! - `timeseries.csv`: `t,x1,v1,a1` (plus `x2,v2` for the solenoid robot), uniform samples of
//!   the dense output; numbers in shortest round-trip form; written row by row as the run
//!   produces them ([`RunFiles`]), so memory does not grow with the run length;
//! - `events.csv`: `t,kind,guard,` then the state after the event;
//! - `summary.json`: the figures of [`vibrobot_core::Summary`], event counts, integrator
//!   statistics and the resolved parameters;
//! - [`Decimator`]: the min/max-per-interval thinning of the samples that figures draw.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::ops::ControlFlow;
use std::path::Path;

use serde_json::{json, Value};
use vibrobot_core::analysis::Sink;
use vibrobot_core::energy::EnergySummary;
use vibrobot_core::initial::Start;
use vibrobot_core::{Event, Options, Run, Trajectory};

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

/// Writes `timeseries.csv` row by row: `t,x1,v1,a1`, then the other state components.
pub struct TimeseriesWriter<W: Write> {
    w: W,
}

impl<W: Write> TimeseriesWriter<W> {
    /// Writes the header of a run whose state components are `names`.
    pub fn new(mut w: W, names: &[&str]) -> io::Result<Self> {
        write!(w, "t,x1,v1,a1")?;
        for n in names.iter().skip(2) {
            write!(w, ",{n}")?;
        }
        writeln!(w)?;
        Ok(TimeseriesWriter { w })
    }

    /// One sample: time, state, body acceleration.
    pub fn row(&mut self, t: f64, y: &[f64], a1: f64) -> io::Result<()> {
        write!(self.w, "{},{},{},{}", Num(t), Num(y[0]), Num(y[1]), Num(a1))?;
        for v in &y[2..] {
            write!(self.w, ",{}", Num(*v))?;
        }
        writeln!(self.w)
    }

    /// Flushes and returns the writer.
    pub fn finish(mut self) -> io::Result<W> {
        self.w.flush()?;
        Ok(self.w)
    }
}

/// Writes `events.csv` row by row: `t,kind,guard`, then the state after the event.
pub struct EventsWriter<W: Write> {
    w: W,
}

impl<W: Write> EventsWriter<W> {
    /// Writes the header of a run whose state components are `names`.
    pub fn new(mut w: W, names: &[&str]) -> io::Result<Self> {
        write!(w, "t,kind,guard")?;
        for n in names {
            write!(w, ",{n}")?;
        }
        writeln!(w)?;
        Ok(EventsWriter { w })
    }

    /// Writes one event's row: time, kind, guard, then the state after its jump.
    pub fn event(&mut self, e: &Event) -> io::Result<()> {
        write!(self.w, "{},{},{}", Num(e.t), e.kind, e.guard)?;
        for v in &e.y {
            write!(self.w, ",{}", Num(*v))?;
        }
        writeln!(self.w)
    }

    /// Flushes and returns the writer.
    pub fn finish(mut self) -> io::Result<W> {
        self.w.flush()?;
        Ok(self.w)
    }
}

fn create(path: &Path) -> io::Result<BufWriter<File>> {
    File::create(path).map(BufWriter::new)
}

/// Writes `timeseries.csv` of a run that kept its samples.
pub fn write_timeseries(path: &Path, run: &Run) -> io::Result<()> {
    let tr = &run.trajectory;
    let mut w = TimeseriesWriter::new(create(path)?, &tr.names)?;
    let mut y = vec![0.0; tr.names.len()];
    for k in 0..tr.len() {
        for (yi, col) in y.iter_mut().zip(&tr.y) {
            *yi = col[k];
        }
        w.row(tr.t[k], &y, tr.a1[k])?;
    }
    w.finish().map(drop)
}

/// Writes `events.csv` of a run that kept its events.
pub fn write_events(path: &Path, run: &Run) -> io::Result<()> {
    let mut w = EventsWriter::new(create(path)?, &run.trajectory.names)?;
    for e in &run.events {
        w.event(e)?;
    }
    w.finish().map(drop)
}

/// The plotted quantities of a run (time, body displacement, speed, acceleration), thinned
/// for a figure by [`Decimator`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Decimated {
    /// Time, s.
    pub t: Vec<f64>,
    /// Body displacement `x1`, m.
    pub x: Vec<f64>,
    /// Body speed `v1`, m/s.
    pub v: Vec<f64>,
    /// Body acceleration `a1`, m/s^2.
    pub a: Vec<f64>,
    /// Whether samples were left out (false: the whole series).
    pub thinned: bool,
}

impl Decimated {
    /// The series as steps: each point held until the next one's time (a point `(t[k+1],
    /// values[k])` before each point `k + 1`). A decimated series zigzags between the extremes
    /// of neighbouring intervals; drawn as steps its every join is a right angle or a
    /// reversal, which plotters' thick-line rasteriser renders without the miter spikes that
    /// near-reversing slanted joins give. At two intervals per pixel column the steps do not
    /// show.
    pub fn steps(&self) -> Decimated {
        let mut out = Decimated { thinned: self.thinned, ..Decimated::default() };
        for k in 0..self.t.len() {
            if k > 0 {
                out.t.push(self.t[k]);
                out.x.push(self.x[k - 1]);
                out.v.push(self.v[k - 1]);
                out.a.push(self.a[k - 1]);
            }
            out.t.push(self.t[k]);
            out.x.push(self.x[k]);
            out.v.push(self.v[k]);
            out.a.push(self.a[k]);
        }
        out
    }
}

/// Min/max decimation for figures, fed one sample at a time.
///
/// The time span is cut into `buckets` equal intervals; of the samples in each interval it
/// keeps those where `x`, `v` or `a` is smallest or largest (at most six, in time order), so
/// the drawn line reaches every peak of each quantity. A series of at most `6 * buckets`
/// samples is kept whole: decimation would not shorten it.
pub struct Decimator {
    t0: f64,
    width: f64,
    buckets: usize,
    whole: bool,
    bucket: usize,
    /// Sample number and row `[t, x, v, a]` of the minimum and maximum of `x`, `v`, `a`.
    picks: Vec<(u64, [f64; 4])>,
    count: u64,
    out: Decimated,
}

impl Decimator {
    /// A decimator for about `len` samples over `[t0, t1]`, into `buckets` intervals.
    pub fn new(t0: f64, t1: f64, len: usize, buckets: usize) -> Self {
        let buckets = buckets.max(1);
        let width = (t1 - t0) / buckets as f64;
        Decimator {
            t0,
            width,
            buckets,
            whole: len <= 6 * buckets || width.is_nan() || width <= 0.0,
            bucket: 0,
            picks: Vec::with_capacity(6),
            count: 0,
            out: Decimated::default(),
        }
    }

    /// Takes one uniform sample in (kept or not by the thinning).
    pub fn push(&mut self, t: f64, x: f64, v: f64, a: f64) {
        let row = [t, x, v, a];
        self.count += 1;
        if self.whole {
            self.emit(row);
            return;
        }
        let bucket = (((t - self.t0) / self.width).floor().max(0.0) as usize).min(self.buckets - 1);
        if bucket != self.bucket || self.picks.is_empty() {
            self.flush();
            self.bucket = bucket;
            self.picks.extend(std::iter::repeat_n((self.count, row), 6));
            return;
        }
        for q in 1..4 {
            if row[q] < self.picks[2 * (q - 1)].1[q] {
                self.picks[2 * (q - 1)] = (self.count, row);
            }
            if row[q] > self.picks[2 * (q - 1) + 1].1[q] {
                self.picks[2 * (q - 1) + 1] = (self.count, row);
            }
        }
    }

    fn flush(&mut self) {
        let mut picks = std::mem::take(&mut self.picks);
        picks.sort_by_key(|p| p.0);
        picks.dedup_by_key(|p| p.0);
        for (_, row) in picks.drain(..) {
            self.emit(row);
        }
        self.picks = picks;
    }

    fn emit(&mut self, [t, x, v, a]: [f64; 4]) {
        self.out.t.push(t);
        self.out.x.push(x);
        self.out.v.push(v);
        self.out.a.push(a);
    }

    /// The decimated series.
    pub fn finish(mut self) -> Decimated {
        self.flush();
        self.out.thinned = (self.out.t.len() as u64) < self.count;
        self.out
    }
}

/// [`Decimator`] over a run that kept its samples.
pub fn decimate(tr: &Trajectory, buckets: usize) -> Decimated {
    let (t0, t1) = (tr.t.first().copied().unwrap_or(0.0), tr.t.last().copied().unwrap_or(0.0));
    let mut d = Decimator::new(t0, t1, tr.len(), buckets);
    for k in 0..tr.len() {
        d.push(tr.t[k], tr.y[0][k], tr.y[1][k], tr.a1[k]);
    }
    d.finish()
}

/// The files of a run written while it is computed, as a [`Sink`]: `timeseries.csv` and
/// `events.csv` row by row, and the decimated series of its figure. Memory stays flat
/// whatever the run length.
pub struct RunFiles {
    timeseries: TimeseriesWriter<BufWriter<File>>,
    events: EventsWriter<BufWriter<File>>,
    figure: Decimator,
    error: Option<io::Error>,
}

impl RunFiles {
    /// Creates `timeseries.csv` and `events.csv` in `dir` for a run with state `names`.
    pub fn create(dir: &Path, names: &[&str], figure: Decimator) -> io::Result<RunFiles> {
        let open = |file: &str| create(&dir.join(file)).map_err(|e| in_file(file, e));
        let timeseries = TimeseriesWriter::new(open("timeseries.csv")?, names)
            .map_err(|e| in_file("timeseries.csv", e))?;
        let events = EventsWriter::new(open("events.csv")?, names).map_err(|e| in_file("events.csv", e))?;
        Ok(RunFiles { timeseries, events, figure, error: None })
    }

    /// Flushes the files; returns the first write error, or the figure's series.
    pub fn finish(self) -> io::Result<Decimated> {
        if let Some(e) = self.error {
            return Err(e);
        }
        self.timeseries.finish().map_err(|e| in_file("timeseries.csv", e))?;
        self.events.finish().map_err(|e| in_file("events.csv", e))?;
        Ok(self.figure.finish())
    }
}

/// An I/O error that names the file it happened in.
fn in_file(file: &str, e: io::Error) -> io::Error {
    io::Error::new(e.kind(), format!("writing {file}: {e}"))
}

impl Sink for RunFiles {
    fn sample(&mut self, t: f64, y: &[f64], a1: f64) -> ControlFlow<()> {
        if let Err(e) = self.timeseries.row(t, y, a1) {
            self.error.get_or_insert(in_file("timeseries.csv", e));
        }
        self.figure.push(t, y[0], y[1], a1);
        if self.error.is_some() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }

    fn event(&mut self, event: &Event) {
        if let Err(e) = self.events.event(event) {
            self.error.get_or_insert(in_file("events.csv", e));
        }
    }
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
        "events": s.stats.events_by_name(),
    });
    match v {
        Value::Object(m) => m,
        _ => unreachable!("a JSON object literal"),
    }
}

/// The content of `summary.json` of a lumped run; `final_state_keys` holds its final time and
/// state as `initial.*` keys, the overrides that continue it.
pub fn summary_json(model: &Model, opts: &Options, run: &Run) -> Value {
    let s = &run.summary;
    let mut m = motion_json(run);
    let end = Start { t: model.start().t + s.t_end_s, y: s.final_state.clone() };
    let keys: serde_json::Map<String, Value> =
        end.keys(&run.trajectory.names).into_iter().map(|(k, v)| (k.to_string(), json!(v))).collect();
    m.insert("final_state_keys".into(), Value::Object(keys));
    m.insert("robot".into(), json!(model.kind()));
    m.insert("model".into(), json!("lumped"));
    m.insert("parameters".into(), model.parameters_json());
    if let Some(g) = &s.ground {
        m.insert("min_normal_load_n".into(), json!(g.min_normal_load_n));
        m.insert("first_lift_off_s".into(), json!(g.first_lift_off_s));
        m.insert("airborne_fraction".into(), json!(g.airborne_fraction));
    }
    if let Some(e) = &s.energy {
        m.insert("energy".into(), energy_json(e));
    }
    m.insert(
        "integrator".into(),
        json!({
            "method": s.stats.method.name(),
            "requested_method": opts.method.name(),
            "rtol": opts.rtol,
            "atol": opts.atol,
            "accepted_steps": s.stats.accepted_steps,
            "rejected_steps": s.stats.rejected_steps,
            "rhs_evals": s.stats.rhs_evals,
        }),
    );
    Value::Object(m)
}

/// The `energy` object of `summary.json`: input work, each loss, each stored-energy change,
/// the balance residual, mean input power and cost of transport.
pub fn energy_json(e: &EnergySummary) -> Value {
    let losses: serde_json::Map<String, Value> =
        e.losses.iter().map(|(k, v)| ((*k).into(), json!(v))).collect();
    let d = &e.stored_change;
    json!({
        "input_work_j": e.input_work_j,
        "losses": losses,
        "total_loss_j": e.losses.iter().map(|(_, v)| v).sum::<f64>(),
        "stored_change": {
            "kinetic_j": d.kinetic,
            "elastic_j": d.elastic,
            "magnetic_j": d.magnetic,
            "gravitational_j": d.gravitational,
        },
        "residual_j": e.residual_j,
        "relative_residual": e.relative_residual,
        "mean_input_power_w": e.mean_input_power_w,
        "cost_of_transport": e.cost_of_transport,
    })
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
    use super::*;
    use crate::{Model, Scenario};

    fn decimated(t: &[f64], x: &[f64], v: &[f64], a: &[f64], buckets: usize) -> Decimated {
        let mut d = Decimator::new(t[0], *t.last().unwrap(), t.len(), buckets);
        for k in 0..t.len() {
            d.push(t[k], x[k], v[k], a[k]);
        }
        d.finish()
    }

    #[test]
    fn decimation_keeps_every_peak_in_time_order() {
        // 100 000 samples of a fast oscillation with isolated one-sample spikes.
        let n = 100_000;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3).collect();
        let x: Vec<f64> = t.iter().map(|t| 0.01 * t).collect();
        let mut v: Vec<f64> = t.iter().map(|t| (40.0 * t).sin()).collect();
        let mut a: Vec<f64> = t.iter().map(|t| (37.0 * t).cos()).collect();
        for k in [17, 31_415, 77_777, n - 1] {
            v[k] = 5.0 + k as f64 * 1e-6;
            a[k] = -5.0 - k as f64 * 1e-6;
        }
        let buckets = 500;
        let d = decimated(&t, &x, &v, &a, buckets);
        assert!(d.t.len() <= 6 * buckets && d.t.len() >= 2 * buckets, "{} points", d.t.len());
        assert!(d.thinned);
        assert!(d.t.windows(2).all(|w| w[0] < w[1]), "time order");
        for k in [17, 31_415, 77_777, n - 1] {
            let i = d.t.iter().position(|&tk| tk == t[k]).expect("spike kept");
            assert_eq!((d.x[i], d.v[i], d.a[i]), (x[k], v[k], a[k]), "a kept point is a whole sample");
        }
        // Every interval keeps the minimum and maximum of each quantity.
        let width = t[n - 1] / buckets as f64;
        let bucket = |t: f64| ((t / width).floor() as usize).min(buckets - 1);
        for (col, kept) in [(&x, &d.x), (&v, &d.v), (&a, &d.a)] {
            let mut lo = vec![f64::INFINITY; buckets];
            let mut hi = vec![f64::NEG_INFINITY; buckets];
            for k in 0..n {
                let b = bucket(t[k]);
                (lo[b], hi[b]) = (lo[b].min(col[k]), hi[b].max(col[k]));
            }
            let mut klo = vec![f64::INFINITY; buckets];
            let mut khi = vec![f64::NEG_INFINITY; buckets];
            for (i, &ti) in d.t.iter().enumerate() {
                let b = bucket(ti);
                (klo[b], khi[b]) = (klo[b].min(kept[i]), khi[b].max(kept[i]));
            }
            assert_eq!((lo, hi), (klo, khi));
        }
    }

    #[test]
    fn decimation_leaves_a_short_series_unchanged() {
        let t: Vec<f64> = (0..600).map(|k| k as f64 * 0.01).collect();
        let x: Vec<f64> = t.iter().map(|t| t * t).collect();
        let v: Vec<f64> = t.iter().map(|t| (9.0 * t).sin()).collect();
        let a: Vec<f64> = t.iter().map(|t| (9.0 * t).cos()).collect();
        let d = decimated(&t, &x, &v, &a, 100);
        assert_eq!(d, Decimated { t: t.clone(), x, v, a, thinned: false });
        assert!(decimated(&t, &t, &t, &t, 99).t.len() < t.len(), "one sample more than 6 per interval thins");
    }

    #[test]
    fn steps_hold_each_point_until_the_next() {
        let d = Decimated {
            t: vec![0.0, 1.0, 3.0],
            x: vec![1.0, 2.0, 0.0],
            v: vec![4.0, 5.0, 6.0],
            a: vec![7.0; 3],
            thinned: true,
        };
        let s = d.steps();
        assert_eq!(s.t, [0.0, 1.0, 1.0, 3.0, 3.0]);
        assert_eq!(s.x, [1.0, 1.0, 2.0, 2.0, 0.0]);
        assert_eq!(s.v, [4.0, 4.0, 5.0, 5.0, 6.0]);
        assert!(s.thinned);
    }

    /// `vibrobot run`'s streamed files are those of a run that kept its samples and events.
    #[test]
    fn streamed_files_equal_those_of_a_kept_run() {
        for name in ["fig7_solenoid_6hz_3s", "fig8_centrifugal_6hz_3s"] {
            let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../scenarios/{name}.toml"));
            let s = Scenario::load(&path, &[]).unwrap();
            let (model, _) = Model::from_scenario(&s).unwrap();
            let dir = tempfile::tempdir().unwrap();
            let kept = model.run_scenario(&s).unwrap();
            write_timeseries(&dir.path().join("kept.csv"), &kept).unwrap();
            write_events(&dir.path().join("kept_events.csv"), &kept).unwrap();
            let decimator = Decimator::new(0.0, s.t_end(), kept.trajectory.len(), 2000);
            let mut files = RunFiles::create(dir.path(), model.state_names(), decimator).unwrap();
            let streamed = model.run_scenario_into(&s, &mut files).unwrap();
            let figure = files.finish().unwrap();
            let read = |f: &str| std::fs::read_to_string(dir.path().join(f)).unwrap();
            assert_eq!(read("timeseries.csv"), read("kept.csv"), "{name}");
            assert_eq!(read("events.csv"), read("kept_events.csv"), "{name}");
            assert_eq!(streamed.summary, kept.summary, "{name}");
            assert_eq!(figure, decimate(&kept.trajectory, 2000), "{name}");
            assert!(streamed.trajectory.is_empty() && streamed.events.is_empty());
            assert_eq!(read("timeseries.csv").lines().count() as u64, s.timeseries_rows() + 1);
        }
    }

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
