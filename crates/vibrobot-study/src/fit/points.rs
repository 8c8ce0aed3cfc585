//! Reported points: single numbers a run is fitted to, as a paper reports them ("about
//! 0.056 m in 1 s", "speed between 0.086 and 0.17 m/s"), each with a tolerance.
//!
//! A points file is TOML (an array `[[point]]`) or CSV (one row a point) with the keys
//!
//! | key | meaning |
//! |---|---|
//! | `quantity` | `x1`, `v1`, `a1`, `x2` at `t_s`; `x1_min` … `x2_max` over `from_s` … `to_s`; `steady_mean_speed` |
//! | `t_s` | time of an instantaneous quantity, s |
//! | `from_s`, `to_s` | window of a minimum or maximum, s (`from_s < to_s`) |
//! | `frequency_hz` | excitation frequency of the run (optional; default the scenario's) |
//! | `value` | the reported number, SI units |
//! | `tolerance` | its tolerance (> 0): the residual is `(model − value) / tolerance` |
//! | `source` | where it is reported (optional text) |
//!
//! Only `quantity`, `value` and `tolerance` are required of every point; a key a quantity
//! does not use is refused, as is an unknown key. Each point's run starts from rest; points
//! at one frequency share one run to their latest time, and `steady_mean_speed` comes from
//! the steady-state search (`vibrobot steady`, time limit [`STEADY_T_MAX`]; a motion not
//! periodic by then gives the mean over the last half, as `vibrobot steady` does).

use std::collections::BTreeMap;

use super::FitError;

/// Time limit of the steady-state search behind `steady_mean_speed`, s: the centrifugal
/// robot is periodic after a period; the solenoid robot near the paper's figures is not
/// periodic even in 100 s, and 20 s keep a fit's hundreds of evaluations quick.
pub const STEADY_T_MAX: f64 = 20.0;

/// The columns a point can read.
const STATES: [&str; 4] = ["x1", "v1", "a1", "x2"];
/// The unit of a state column (`x1`, `v1`, `a1`, `x2`), as figures and reports write it.
pub fn column_unit(column: &str) -> &'static str {
    match column {
        "v1" | "v2" => "m/s",
        "a1" => "m/s²",
        _ => "m",
    }
}

/// Every key of a point.
const KEYS: [&str; 8] = ["quantity", "t_s", "from_s", "to_s", "frequency_hz", "value", "tolerance", "source"];
/// The keys every point has.
const REQUIRED: [&str; 3] = ["quantity", "value", "tolerance"];

/// What of a run a point is compared with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Measure {
    /// A state (or `a1`) at a time, interpolated linearly between the run's samples.
    At {
        /// `x1`, `v1`, `a1` or `x2`.
        column: &'static str,
        /// Time from rest, s (`>= 0`).
        t: f64,
    },
    /// The least sample of a column in a window.
    Min {
        /// `x1`, `v1`, `a1` or `x2`.
        column: &'static str,
        /// Window start, s (`>= 0`).
        from: f64,
        /// Window end, s (`> from`).
        to: f64,
    },
    /// The greatest sample of a column in a window.
    Max {
        /// `x1`, `v1`, `a1` or `x2`.
        column: &'static str,
        /// Window start, s (`>= 0`).
        from: f64,
        /// Window end, s (`> from`).
        to: f64,
    },
    /// The steady mean speed.
    SteadyMeanSpeed,
}

impl Measure {
    /// The column it reads (`None`: the steady state).
    pub fn column(&self) -> Option<&'static str> {
        match self {
            Measure::At { column, .. } | Measure::Min { column, .. } | Measure::Max { column, .. } => {
                Some(column)
            }
            Measure::SteadyMeanSpeed => None,
        }
    }

    /// The latest time of the run it needs (`None`: the steady state).
    pub fn t_end(&self) -> Option<f64> {
        match self {
            Measure::At { t, .. } => Some(*t),
            Measure::Min { to, .. } | Measure::Max { to, .. } => Some(*to),
            Measure::SteadyMeanSpeed => None,
        }
    }

    /// The unit of the value (`m`, `m/s`, `m/s²`).
    pub fn unit(&self) -> &'static str {
        self.column().map_or("m/s", column_unit)
    }

    /// "x1 at 1 s", "v1 max over 0.5–1 s", "steady mean speed".
    pub fn describe(&self) -> String {
        match self {
            Measure::At { column, t } => format!("{column} at {t} s"),
            Measure::Min { column, from, to } => format!("{column} min over {from}–{to} s"),
            Measure::Max { column, from, to } => format!("{column} max over {from}–{to} s"),
            Measure::SteadyMeanSpeed => "steady mean speed".into(),
        }
    }
}

/// A reported point.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// The quantity and its time or window.
    pub measure: Measure,
    /// Frequency of its run (`None`: the scenario's).
    pub frequency_hz: Option<f64>,
    /// The reported number, in the measure's unit ([`Measure::unit`]).
    pub value: f64,
    /// Its tolerance, same unit, `> 0`: the residual is `(model − value) / tolerance`.
    pub tolerance: f64,
    /// Where it is reported (free text; empty if not given).
    pub source: String,
}

impl Point {
    /// "x1 at 1 s, 3 Hz".
    pub fn describe(&self) -> String {
        match self.frequency_hz {
            Some(f) => format!("{}, {f} Hz", self.measure.describe()),
            None => self.measure.describe(),
        }
    }
}

/// The quantity names a file may use.
pub fn quantities() -> Vec<String> {
    let mut names: Vec<String> = STATES.iter().map(|s| s.to_string()).collect();
    for suffix in ["min", "max"] {
        names.extend(STATES.iter().map(|s| format!("{s}_{suffix}")));
    }
    names.push("steady_mean_speed".into());
    names
}

/// The points of a file; `origin` names it in messages. The format follows the file's
/// extension (`.toml` or `.csv`).
pub fn parse(text: &str, origin: &str) -> Result<Vec<Point>, FitError> {
    let rows = if origin.ends_with(".toml") {
        toml_rows(text, origin)?
    } else if origin.ends_with(".csv") {
        csv_rows(text, origin)?
    } else {
        return Err(FitError::PointsFormat { origin: origin.into() });
    };
    if rows.is_empty() {
        return Err(FitError::NoPoints { origin: origin.into() });
    }
    rows.iter().map(|(place, cells)| point(origin, place, cells)).collect()
}

/// A row's cells by key, as text, and the row's place in messages.
type Row = (String, BTreeMap<String, String>);

fn toml_rows(text: &str, origin: &str) -> Result<Vec<Row>, FitError> {
    let table: toml::Table =
        toml::from_str(text).map_err(|e| FitError::Toml { origin: origin.into(), message: e.to_string() })?;
    let mut rows = Vec::new();
    for (key, value) in &table {
        let points = match (key.as_str(), value) {
            ("point", toml::Value::Array(points)) => points,
            _ => {
                return Err(FitError::UnknownKey {
                    origin: origin.into(),
                    place: "top level".into(),
                    key: key.clone(),
                })
            }
        };
        for (k, p) in points.iter().enumerate() {
            let place = format!("[[point]] {}", k + 1);
            let Some(p) = p.as_table() else {
                return Err(FitError::Toml {
                    origin: origin.into(),
                    message: format!("{place} is not a table"),
                });
            };
            let cells = p
                .iter()
                .map(|(k, v)| {
                    let text = match v {
                        toml::Value::String(s) => s.clone(),
                        other => other.to_string(),
                    };
                    (k.clone(), text)
                })
                .collect();
            rows.push((place, cells));
        }
    }
    Ok(rows)
}

fn csv_rows(text: &str, origin: &str) -> Result<Vec<Row>, FitError> {
    let csv_err = |e: csv::Error| FitError::Csv { origin: origin.into(), message: e.to_string() };
    let mut reader =
        csv::ReaderBuilder::new().trim(csv::Trim::All).comment(Some(b'#')).from_reader(text.as_bytes());
    let header: Vec<String> = reader.headers().map_err(csv_err)?.iter().map(str::to_string).collect();
    if let Some(column) = REQUIRED.iter().find(|c| !header.iter().any(|h| h == *c)) {
        return Err(FitError::MissingColumn { origin: origin.into(), column: column.to_string() });
    }
    let mut rows = Vec::new();
    for (k, record) in reader.records().enumerate() {
        let record = record.map_err(csv_err)?;
        let cells = header
            .iter()
            .zip(record.iter())
            .filter(|(_, v)| !v.is_empty())
            .map(|(h, v)| (h.clone(), v.to_string()))
            .collect();
        rows.push((format!("row {}", k + 1), cells));
    }
    Ok(rows)
}

/// One point from its cells, every key checked.
fn point(origin: &str, place: &str, cells: &BTreeMap<String, String>) -> Result<Point, FitError> {
    if let Some(key) = cells.keys().find(|k| !KEYS.contains(&k.as_str())) {
        return Err(FitError::UnknownKey { origin: origin.into(), place: place.into(), key: key.clone() });
    }
    let Some(quantity) = cells.get("quantity").cloned() else {
        return Err(FitError::NoQuantity { origin: origin.into(), place: place.into() });
    };
    let missing = |key: &str| FitError::MissingKey {
        origin: origin.into(),
        place: place.into(),
        key: key.into(),
        quantity: quantity.clone(),
    };
    let number = |key: &str| -> Result<Option<f64>, FitError> {
        cells
            .get(key)
            .map(|s| {
                s.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| FitError::PointNotFinite {
                    origin: origin.into(),
                    place: place.into(),
                    key: key.into(),
                    value: s.clone(),
                })
            })
            .transpose()
    };
    for key in REQUIRED {
        if !cells.contains_key(key) {
            return Err(missing(key));
        }
    }
    let state = |name: &str| STATES.iter().copied().find(|s| *s == name);
    let (measure, uses): (Measure, &[&str]) = if quantity == "steady_mean_speed" {
        (Measure::SteadyMeanSpeed, &[])
    } else if let Some(column) = state(&quantity) {
        (Measure::At { column, t: number("t_s")?.ok_or_else(|| missing("t_s"))? }, &["t_s"])
    } else if let Some((column, kind)) = quantity
        .rsplit_once('_')
        .and_then(|(c, k)| state(c).map(|c| (c, k)))
        .filter(|(_, k)| *k == "min" || *k == "max")
    {
        let from = number("from_s")?.ok_or_else(|| missing("from_s"))?;
        let to = number("to_s")?.ok_or_else(|| missing("to_s"))?;
        if !(from >= 0.0 && to > from) {
            return Err(FitError::Window { origin: origin.into(), place: place.into(), from, to });
        }
        let m =
            if kind == "min" { Measure::Min { column, from, to } } else { Measure::Max { column, from, to } };
        (m, &["from_s", "to_s"])
    } else {
        return Err(FitError::UnknownQuantity {
            origin: origin.into(),
            place: place.into(),
            value: quantity.clone(),
            known: quantities().join(", "),
        });
    };
    for key in ["t_s", "from_s", "to_s"] {
        if cells.contains_key(key) && !uses.contains(&key) {
            return Err(FitError::UnusedKey {
                origin: origin.into(),
                place: place.into(),
                key: key.into(),
                quantity: quantity.clone(),
            });
        }
    }
    if let Measure::At { t, .. } = measure {
        if t < 0.0 {
            return Err(FitError::PointOutOfRange {
                origin: origin.into(),
                place: place.into(),
                key: "t_s",
                value: t,
                expected: ">= 0",
            });
        }
    }
    let frequency_hz = number("frequency_hz")?;
    if let Some(f) = frequency_hz.filter(|f| *f <= 0.0) {
        return Err(FitError::PointOutOfRange {
            origin: origin.into(),
            place: place.into(),
            key: "frequency_hz",
            value: f,
            expected: "> 0",
        });
    }
    let value = number("value")?.expect("required");
    let tolerance = number("tolerance")?.expect("required");
    if tolerance <= 0.0 {
        return Err(FitError::PointOutOfRange {
            origin: origin.into(),
            place: place.into(),
            key: "tolerance",
            value: tolerance,
            expected: "> 0",
        });
    }
    let source = cells.get("source").cloned().unwrap_or_default();
    Ok(Point { measure, frequency_hz, value, tolerance, source })
}
