//! The result table: CSV with one row per grid point, in grid order.
//!
//! Columns: `point` (grid index), the varied keys, then `steady_mean_speed_m_s`,
//! `reference_mean_speed_m_s` (closed form, where there is one), `min_speed_m_s`,
//! `max_speed_m_s`, `min_accel_m_s2`, `max_accel_m_s2` (over the steady window),
//! `periodicity`, `period_multiple`, `converged`, `transient_s`, `t_end_s`,
//! `locks_per_period`, `grazes_per_period`, `impacts_per_period`, `accepted_steps`,
//! `rejected_steps`, `rhs_evals`, and `error` (empty unless the point failed).

use vibrobot_scenario::output::Num;

use crate::grid::Grid;
use crate::sweep::{periodicity_columns, Row};

const RESULT_COLUMNS: [&str; 18] = [
    "steady_mean_speed_m_s",
    "reference_mean_speed_m_s",
    "min_speed_m_s",
    "max_speed_m_s",
    "min_accel_m_s2",
    "max_accel_m_s2",
    "periodicity",
    "period_multiple",
    "converged",
    "transient_s",
    "t_end_s",
    "locks_per_period",
    "grazes_per_period",
    "impacts_per_period",
    "accepted_steps",
    "rejected_steps",
    "rhs_evals",
    "error",
];

/// Header line of the table of `grid`.
pub fn header(grid: &Grid) -> String {
    let mut cols = vec!["point".to_string()];
    cols.extend(grid.axes.iter().map(|a| a.key.clone()));
    cols.extend(RESULT_COLUMNS.iter().map(|c| c.to_string()));
    cols.join(",")
}

/// A CSV field, quoted when it needs to be.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// One table line (no newline).
pub fn line(row: &Row) -> String {
    let mut f: Vec<String> = vec![row.index.to_string()];
    f.extend(row.values.iter().map(|v| Num(*v).to_string()));
    match &row.outcome {
        Ok(p) => {
            let s = &p.steady;
            let (label, n) = periodicity_columns(&s.periodicity);
            let num = |v: f64| Num(v).to_string();
            let per = |k: &str| num(s.events_per_period.get(k).copied().unwrap_or(0.0));
            f.extend([
                num(s.steady_mean_speed_m_s),
                p.reference_mean_speed.map_or(String::new(), num),
                num(s.min_speed_m_s),
                num(s.max_speed_m_s),
                num(s.min_accel_m_s2),
                num(s.max_accel_m_s2),
                label,
                n.map_or(String::new(), |n| n.to_string()),
                s.converged.to_string(),
                num(s.transient_s),
                num(s.t_end_s),
                per("clutch_lock"),
                per("clutch_graze"),
                per("contact_close"),
                s.stats.accepted_steps.to_string(),
                s.stats.rejected_steps.to_string(),
                s.stats.rhs_evals.to_string(),
                String::new(),
            ]);
        }
        Err(e) => {
            f.extend(std::iter::repeat_n(String::new(), RESULT_COLUMNS.len() - 1));
            f.push(field(e));
        }
    }
    f.join(",")
}

/// The whole table as text.
pub fn render(grid: &Grid, rows: &[Row]) -> String {
    let mut out = header(grid);
    out.push('\n');
    for r in rows {
        out += &line(r);
        out.push('\n');
    }
    out
}

/// A parsed table: header names and the text fields of each row.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

/// Splits one CSV line into fields (quotes as written by this module).
fn split(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

impl Table {
    pub fn parse(text: &str) -> Table {
        let mut lines = text.lines();
        let header = lines.next().map(split).unwrap_or_default();
        Table { header, rows: lines.filter(|l| !l.is_empty()).map(split).collect() }
    }

    /// Numeric column `name` (`None` for empty or missing values).
    pub fn column(&self, name: &str) -> Option<Vec<Option<f64>>> {
        let i = self.header.iter().position(|h| h == name)?;
        Some(self.rows.iter().map(|r| r.get(i).and_then(|v| v.parse().ok())).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoted_fields_round_trip() {
        let l = format!("1,2,{}", field("robot.m1 = -1: must be \"positive\", finite"));
        assert_eq!(split(&l), vec!["1", "2", "robot.m1 = -1: must be \"positive\", finite"]);
    }
}
