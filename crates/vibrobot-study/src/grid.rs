//! The grid of a study: one axis per varied scenario key, points in row-major order (the
//! first axis varies slowest).

use serde::{Deserialize, Serialize};
use thiserror::Error;
use vibrobot_core::spec::{Domain, Key, Value};
use vibrobot_scenario::keys;

use crate::argument::{AboutArgument, Argument, ArgumentError, Flaw};

/// A grid that cannot be made: a range that cannot be read, none at all, or too many points.
#[derive(Debug, Error, PartialEq)]
pub enum GridError {
    /// A range that cannot be read, or a key given twice.
    #[error(transparent)]
    Range(#[from] ArgumentError),
    /// No range given.
    #[error("nothing to vary: a grid needs at least one range")]
    Empty,
    /// More points than [`MAX_POINTS`].
    #[error("the grid has {points} points; at most {max} are allowed")]
    TooLarge {
        /// Points of the grid asked for (the product of the axes' lengths).
        points: u128,
        /// [`MAX_POINTS`].
        max: usize,
    },
}

impl AboutArgument for GridError {
    fn argument(&self) -> Option<&ArgumentError> {
        match self {
            GridError::Range(e) => Some(e),
            _ => None,
        }
    }
}

/// The forms of a range.
const FORMS: &str = "key.path=START:STOP:N, key.path=START:STOP:N:log or key.path=v1,v2,...";

/// One varied key and its values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// The key's path, e.g. `excitation.frequency_hz`.
    pub key: String,
    /// Its values, in the key's unit, in the order given (a range: from START to STOP,
    /// evenly spaced, or geometrically with `log`; a single value of START if `N = 1`).
    pub values: Vec<f64>,
}

/// The error about the range `spec`.
fn flawed(spec: &str, flaw: Flaw) -> ArgumentError {
    ArgumentError::new(Argument::Range, spec, flaw)
}

fn number(spec: &str, s: &str) -> Result<f64, ArgumentError> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(flawed(spec, Flaw::NotANumber(s.trim().into()))),
    }
}

impl Axis {
    /// Parses `key=START:STOP:N`, `key=START:STOP:N:log` (or any range with `log`), or an
    /// explicit list `key=a,b,c`.
    pub fn parse(spec: &str, log: bool) -> Result<Axis, ArgumentError> {
        let syntax = || flawed(spec, Flaw::Syntax(FORMS));
        let (key, rest) = spec.split_once('=').ok_or_else(syntax)?;
        let key = key.trim();
        if keys::find(key).is_none() {
            return Err(flawed(spec, Flaw::UnknownKey(key.into())));
        }
        let parts: Vec<&str> = rest.split(':').collect();
        let values = match parts.as_slice() {
            [list] => list.split(',').map(|v| number(spec, v)).collect::<Result<Vec<_>, _>>()?,
            [start, stop, n] | [start, stop, n, _] => {
                let log = log || parts.get(3).is_some_and(|s| s.trim() == "log");
                if parts.len() == 4 && parts[3].trim() != "log" {
                    return Err(syntax());
                }
                let (a, b) = (number(spec, start)?, number(spec, stop)?);
                let count: usize = n
                    .trim()
                    .parse()
                    .ok()
                    .filter(|&c| c >= 1)
                    .ok_or_else(|| flawed(spec, Flaw::Count(n.trim().into())))?;
                if log && !(a > 0.0 && b > 0.0) {
                    return Err(flawed(spec, Flaw::LogRange { start: a, stop: b }));
                }
                (0..count)
                    .map(|i| {
                        let u = if count == 1 { 0.0 } else { i as f64 / (count - 1) as f64 };
                        if log {
                            (a.ln() + u * (b.ln() - a.ln())).exp()
                        } else {
                            a + u * (b - a)
                        }
                    })
                    .collect()
            }
            _ => return Err(syntax()),
        };
        Ok(Axis { key: key.to_string(), values })
    }
}

/// The full grid: the Cartesian product of its axes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    /// The varied keys, each once; the first varies slowest.
    pub axes: Vec<Axis>,
}

/// The largest grid accepted (its table must fit in memory).
pub const MAX_POINTS: usize = 50_000_000;

impl Grid {
    /// Parses every range (`log` applies to all of them); a key may appear once.
    pub fn parse(specs: &[String], log: bool) -> Result<Grid, GridError> {
        let mut axes: Vec<Axis> = Vec::new();
        for s in specs {
            let a = Axis::parse(s, log)?;
            if axes.iter().any(|b| b.key == a.key) {
                return Err(flawed(s, Flaw::Duplicate(a.key)).into());
            }
            axes.push(a);
        }
        if axes.is_empty() {
            return Err(GridError::Empty);
        }
        let points: u128 = axes.iter().map(|a| a.values.len() as u128).product();
        if points > MAX_POINTS as u128 {
            return Err(GridError::TooLarge { points, max: MAX_POINTS });
        }
        Ok(Grid { axes })
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// Whether the grid has no point (an axis has no value).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Values of point `index` (row-major: the last axis varies fastest).
    pub fn point(&self, index: usize) -> Vec<f64> {
        let mut rest = index;
        let mut out = vec![0.0; self.axes.len()];
        for (o, axis) in out.iter_mut().zip(&self.axes).rev() {
            let n = axis.values.len();
            *o = axis.values[rest % n];
            rest /= n;
        }
        out
    }
}

/// The typed value of a grid value for `key`: a whole number for a count key, else a real.
pub fn value_for(key: &Key, v: f64) -> Value {
    match key.domain {
        Domain::Count { .. } if v >= 0.0 && v.fract() == 0.0 && v < 9e15 => Value::Count(v as u64),
        _ => Value::Real(v),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_lists_and_logs() {
        let a = Axis::parse("excitation.frequency_hz=1:3:5", false).unwrap();
        assert_eq!(a.values, vec![1.0, 1.5, 2.0, 2.5, 3.0]);
        let l = Axis::parse("robot.k2=10:1000:3:log", false).unwrap();
        assert!((l.values[1] - 100.0).abs() < 1e-9 && (l.values[2] - 1000.0).abs() < 1e-9);
        let e = Axis::parse("robot.delta0=0.001, 0.002,0.005", false).unwrap();
        assert_eq!(e.values, vec![0.001, 0.002, 0.005]);
        let d = Axis::parse("excitation.frequency_hz=9:3:3", false).unwrap();
        assert_eq!(d.values, vec![9.0, 6.0, 3.0], "descending ranges are allowed");
    }

    #[test]
    fn row_major_points() {
        let g = Grid::parse(&["robot.m1=1,2".into(), "robot.m2=10,20,30".into()], false).unwrap();
        assert_eq!(g.len(), 6);
        assert_eq!(g.point(0), vec![1.0, 10.0]);
        assert_eq!(g.point(2), vec![1.0, 30.0]);
        assert_eq!(g.point(3), vec![2.0, 10.0]);
    }

    #[test]
    fn bad_specs_name_the_problem() {
        let e = |s: &str| Axis::parse(s, false).unwrap_err().to_string();
        assert_eq!(
            e("excitation.frequency_hz=1:2:0"),
            "range `excitation.frequency_hz=1:2:0`: N = 0 points; N must be a whole number of at least 1"
        );
        assert_eq!(
            e("excitation.frequency_hz=1:2:2.5"),
            "range `excitation.frequency_hz=1:2:2.5`: N = 2.5 points; N must be a whole number of at least 1"
        );
        assert_eq!(
            e("robot.mass=1:2:3"),
            "range `robot.mass=1:2:3`: no such key `robot.mass` (see `vibrobot keys`)"
        );
        assert_eq!(e("robot.m1=a:2:3"), "range `robot.m1=a:2:3`: `a` is not a number");
        assert_eq!(e("robot.m1=1,x"), "range `robot.m1=1,x`: `x` is not a number");
        assert_eq!(e("robot.m1=1,inf"), "range `robot.m1=1,inf`: `inf` is not a number");
        assert_eq!(e("robot.m1"), "range `robot.m1`: expected key.path=START:STOP:N, key.path=START:STOP:N:log or key.path=v1,v2,...");
        assert_eq!(
            Axis::parse("robot.m1=0:2:3", true).unwrap_err().to_string(),
            "range `robot.m1=0:2:3`: a log scale needs START and STOP > 0 (got 0 and 2)"
        );
        assert_eq!(
            Grid::parse(&["robot.m1=1,2".into(), "robot.m1=3".into()], false).unwrap_err().to_string(),
            "range `robot.m1=3`: `robot.m1` is varied twice"
        );
        assert_eq!(Grid::parse(&[], false), Err(GridError::Empty));
    }

    #[test]
    fn values_are_typed_for_their_keys() {
        let count = keys::find("simulation.guard_samples").unwrap();
        let real = keys::find("robot.m1").unwrap();
        assert_eq!(value_for(count, 8.0), Value::Count(8));
        assert_eq!(value_for(count, 8.5), Value::Real(8.5), "left for the key's check to refuse");
        assert_eq!(value_for(real, 2.0), Value::Real(2.0));
        assert_eq!(value_for(real, 1e-7), Value::Real(1e-7));
    }
}
