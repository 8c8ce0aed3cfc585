//! The result columns of a steady-state point, in one list: `sweep.csv` ([`crate::table`]),
//! the optimiser's fields ([`crate::optimize::Field`]) and the Python package's sweep table
//! all read [`COLUMNS`], so a new result is one line here.
//!
//! Units are in the names. The speed and acceleration extrema are taken over the steady
//! window; the energy columns over one steady period continued from it
//! ([`vibrobot_core::steady`]); `reference_mean_speed_m_s` is the closed form, where the
//! model has one; the counts are the integrator's for the whole point.

use vibrobot_core::events::EventClass;

use crate::sweep::{periodicity_columns, PointResult};

/// How a column's value is read from a point.
#[derive(Debug, Clone, Copy)]
pub enum Getter {
    /// A number, or none (an empty field; NaN in Python).
    Real(fn(&PointResult) -> Option<f64>),
    /// A count, or none (an empty field; 0 in Python).
    Count(fn(&PointResult) -> Option<u64>),
    /// A flag.
    Flag(fn(&PointResult) -> bool),
    /// A word.
    Text(fn(&PointResult) -> String),
}

impl Getter {
    /// The column's value as a number, for the numeric kinds (`None` for a flag or a word,
    /// and where the point has no value).
    pub fn number(&self, p: &PointResult) -> Option<f64> {
        match self {
            Getter::Real(f) => f(p),
            Getter::Count(f) => f(p).map(|n| n as f64),
            Getter::Flag(_) | Getter::Text(_) => None,
        }
    }
}

/// A result column: its name in `sweep.csv`, its label in figures and how its value is read.
#[derive(Debug, Clone, Copy)]
pub struct Column {
    /// The column's name in `sweep.csv`, with its unit (`steady_mean_speed_m_s`).
    pub name: &'static str,
    /// The axis label of figures, with the unit as the figures write it.
    pub label: &'static str,
    /// How the column's value is read from a point's result.
    pub get: Getter,
}

const fn real(name: &'static str, label: &'static str, get: fn(&PointResult) -> Option<f64>) -> Column {
    Column { name, label, get: Getter::Real(get) }
}

const fn count(name: &'static str, label: &'static str, get: fn(&PointResult) -> Option<u64>) -> Column {
    Column { name, label, get: Getter::Count(get) }
}

/// The result columns of a point, in the order of `sweep.csv` (after `point` and the varied
/// keys; the `error` column follows them).
pub const COLUMNS: [Column; 20] = [
    real("steady_mean_speed_m_s", "steady mean speed, m/s", |p| Some(p.steady.steady_mean_speed_m_s)),
    real("reference_mean_speed_m_s", "closed-form mean speed, m/s", |p| p.reference_mean_speed),
    real("min_speed_m_s", "least speed, m/s", |p| Some(p.steady.min_speed_m_s)),
    real("max_speed_m_s", "greatest speed, m/s", |p| Some(p.steady.max_speed_m_s)),
    real("min_accel_m_s2", "least acceleration, m/s²", |p| Some(p.steady.min_accel_m_s2)),
    real("max_accel_m_s2", "greatest acceleration, m/s²", |p| Some(p.steady.max_accel_m_s2)),
    Column { name: "periodicity", label: "periodicity", get: Getter::Text(|p| p.steady.periodicity.label()) },
    count("period_multiple", "period multiple n", |p| {
        periodicity_columns(&p.steady.periodicity).1.map(|n| n as u64)
    }),
    Column { name: "converged", label: "steady", get: Getter::Flag(|p| p.steady.converged) },
    real("transient_s", "transient, s", |p| Some(p.steady.transient_s)),
    real("t_end_s", "simulated time, s", |p| Some(p.steady.t_end_s)),
    real("locks_per_period", "clutch locks per period", |p| Some(p.steady.per_period(EventClass::Lock))),
    real("grazes_per_period", "clutch grazes per period", |p| Some(p.steady.per_period(EventClass::Graze))),
    real("impacts_per_period", "impacts per period", |p| Some(p.steady.per_period(EventClass::Impact))),
    real("steady_mean_input_power_w", "mean input power, W", |p| Some(p.steady.steady_mean_input_power_w)),
    real("steady_cost_of_transport", "cost of transport", |p| p.steady.steady_cost_of_transport),
    real("steady_speed_per_power_m_per_j", "speed per power, m/J", |p| p.steady.speed_per_power_m_per_j()),
    count("accepted_steps", "accepted steps", |p| Some(p.steady.stats.accepted_steps)),
    count("rejected_steps", "rejected steps", |p| Some(p.steady.stats.rejected_steps)),
    count("rhs_evals", "right-hand-side evaluations", |p| Some(p.steady.stats.rhs_evals)),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique() {
        for (i, a) in COLUMNS.iter().enumerate() {
            assert!(COLUMNS[i + 1..].iter().all(|b| b.name != a.name), "{} twice", a.name);
        }
    }

    #[test]
    fn labels_carry_the_unit_of_the_name() {
        let units = [("_m_s2", "m/s²"), ("_m_s", "m/s"), ("_m_per_j", "m/J"), ("_w", "W"), ("_s", "s")];
        for c in &COLUMNS {
            if let Some((_, unit)) = units.iter().find(|(suffix, _)| c.name.ends_with(suffix)) {
                assert!(c.label.ends_with(&format!(", {unit}")), "{}: {}", c.name, c.label);
            }
        }
    }
}
