//! The paper's catalogue: its cases (the shipped scenario files, compiled in, with their
//! frequency and duration), the parameters it prints, the cases `vibrobot compare` runs, and
//! the figures it reports (the user guide's `docs/src/studies/reproduce.md`), each tied to the
//! case and the measure of a run it is set beside. `vibrobot reproduce`, its `report.md` and
//! `vibrobot compare` read them from here.

use crate::scenario::{Scenario, ScenarioError};

/// One of the paper's cases: a scenario file of `scenarios/`.
#[derive(Debug)]
pub struct Case {
    /// File stem in `scenarios/`.
    pub name: &'static str,
    /// The paper's figure.
    pub figure: &'static str,
    /// Excitation frequency, Hz.
    pub frequency_hz: f64,
    /// Simulated time, s.
    pub t_end_s: f64,
    /// The scenario file's text.
    pub toml: &'static str,
}

impl Case {
    /// The case's scenario with `sets` overrides.
    pub fn scenario(&self, sets: &[String]) -> Result<Scenario, ScenarioError> {
        Scenario::parse(self.toml, &format!("scenarios/{}.toml (built in)", self.name), sets)
    }
}

macro_rules! case {
    ($name:literal, $figure:literal, $f:literal, $t:literal) => {
        Case {
            name: $name,
            figure: $figure,
            frequency_hz: $f,
            t_end_s: $t,
            toml: include_str!(concat!("../../../scenarios/", $name, ".toml")),
        }
    };
}

/// Fig. 5: the solenoid robot at 6 Hz over 1 s.
pub const FIG5: Case = case!("fig5_solenoid_6hz_1s", "5", 6.0, 1.0);
/// Fig. 6: the centrifugal robot at 3 Hz over 1 s.
pub const FIG6_3HZ: Case = case!("fig6_centrifugal_3hz_1s", "6", 3.0, 1.0);
/// Fig. 6: the centrifugal robot at 6 Hz over 1 s.
pub const FIG6_6HZ: Case = case!("fig6_centrifugal_6hz_1s", "6", 6.0, 1.0);
/// Fig. 6: the centrifugal robot at 9 Hz over 1 s.
pub const FIG6_9HZ: Case = case!("fig6_centrifugal_9hz_1s", "6", 9.0, 1.0);
/// SolidWorks Motion in the paper, at a frequency it does not state (6 Hz assumed).
pub const FIG7: Case = case!("fig7_solenoid_6hz_3s", "7", 6.0, 3.0);
/// SolidWorks Motion in the paper, at a frequency it does not state (6 Hz assumed).
pub const FIG8: Case = case!("fig8_centrifugal_6hz_3s", "8", 6.0, 3.0);

/// Every case, in the paper's order.
pub const CASES: [&Case; 6] = [&FIG5, &FIG6_3HZ, &FIG6_6HZ, &FIG6_9HZ, &FIG7, &FIG8];

/// The parameters the paper prints for the centrifugal robot (and the solenoid robot's body).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Printed {
    /// Body mass, kg.
    pub m1: f64,
    /// Rotor (or plunger) mass, kg.
    pub m2: f64,
    /// Rotor eccentricity, m.
    pub r: f64,
}

/// The masses and eccentricity the paper prints.
pub const PRINTED: Printed = Printed { m1: 1.05, m2: 0.1, r: 0.028 };

/// Variations of the solenoid case that the paper leaves open: label and `--set` overrides.
pub const SOLENOID_VARIANTS: [(&str, &[&str]); 4] = [
    ("physical inertia M_b = m1", &["robot.body_inertia=physical"]),
    ("square push-pull, duty 0.5", &["excitation.waveform=square", "excitation.duty=0.5"]),
    ("one-way pulses, duty 0.5", &["excitation.waveform=pulse", "excitation.duty=0.5"]),
    ("damped buffer c2 = 2 N s/m", &["robot.c2=2.0"]),
];

/// A calibration of `vibrobot reproduce`'s calibrated section: a robot's reported figures as
/// points (a file of `scenarios/`, compiled in), the case whose scenario the fit starts from,
/// and the keys fitted with their bounds (`KEY=LO:HI`, as `vibrobot fit --vary` takes them).
#[derive(Debug)]
pub struct Calibration {
    /// The robot, in words (`centrifugal`, `solenoid`).
    pub robot: &'static str,
    /// The case whose scenario (printed parameters) the fit starts from.
    pub case: &'static Case,
    /// Path of the points file under `scenarios/`, without `.toml`.
    pub points_path: &'static str,
    /// The points file's text.
    pub points: &'static str,
    /// The fitted keys with their bounds, `KEY=LO:HI`.
    pub vary: &'static [&'static str],
}

/// The calibrations: the centrifugal robot's unbalance (`r` at the printed `m2`) and rolling
/// resistance (viscous and Coulomb); the solenoid robot's force amplitude, rolling damping
/// and buffer stiffness (harmonic waveform, as the paper scenarios).
pub const CALIBRATIONS: [Calibration; 2] = [
    Calibration {
        robot: "centrifugal",
        case: &FIG6_6HZ,
        points_path: "points/paper_centrifugal",
        points: include_str!("../../../scenarios/points/paper_centrifugal.toml"),
        vary: &["robot.r=0.001:0.05", "robot.rolling_damping_n_s_m=0:20", "robot.rolling_resistance_n=0:1"],
    },
    Calibration {
        robot: "solenoid",
        case: &FIG5,
        points_path: "points/paper_solenoid",
        points: include_str!("../../../scenarios/points/paper_solenoid.toml"),
        vary: &["excitation.amplitude_n=0.5:6", "robot.rolling_damping_n_s_m=0:10", "robot.k2=100:5000"],
    },
];

/// A case of `vibrobot compare` (lumped against multibody): a paper case at a frequency.
#[derive(Debug)]
pub struct Comparison {
    /// Name of the comparison's output folder and its rows.
    pub name: &'static str,
    /// The paper case whose scenario both models run.
    pub case: &'static Case,
    /// The frequency it is run at, Hz.
    pub frequency_hz: f64,
}

/// The paper's cases lumped against multibody, 3 s each: centrifugal at 3, 6 and 9 Hz,
/// solenoid at 6 Hz.
pub const COMPARISONS: [Comparison; 4] = [
    Comparison { name: "centrifugal_3hz", case: &FIG8, frequency_hz: 3.0 },
    Comparison { name: "centrifugal_6hz", case: &FIG8, frequency_hz: 6.0 },
    Comparison { name: "centrifugal_9hz", case: &FIG8, frequency_hz: 9.0 },
    Comparison { name: "solenoid_6hz", case: &FIG7, frequency_hz: 6.0 },
];

/// What of a run a reported figure is set beside.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measure {
    /// Acceleration range; compared by its peak magnitude.
    Acceleration,
    /// Speed range over the whole run; compared by its maximum.
    SpeedRange,
    /// Speed range over the steady window; compared by its maximum.
    SteadySpeedRange,
    /// Final displacement.
    Displacement,
    /// Steady mean speed.
    SteadyMeanSpeed,
}

/// A figure the paper reports.
#[derive(Debug)]
pub struct Reported {
    /// Figure (and frequency), as the report's first column prints it.
    pub figure: &'static str,
    /// The quantity, in words.
    pub quantity: &'static str,
    /// The paper's words.
    pub paper: &'static str,
    /// The number compared, SI units.
    pub value: f64,
    /// The case and measure it is set beside.
    pub case: &'static Case,
    /// What of the run is set beside it.
    pub measure: Measure,
    /// The notes of `report.md` that explain a gap (letters).
    pub see: &'static str,
}

macro_rules! reported {
    ($figure:literal, $quantity:literal, $paper:literal, $value:literal, $case:expr, $measure:ident, $see:literal) => {
        Reported {
            figure: $figure,
            quantity: $quantity,
            paper: $paper,
            value: $value,
            case: &$case,
            measure: Measure::$measure,
            see: $see,
        }
    };
}

/// The paper's reported figures, in the order of `report.md`.
pub static REPORTED: [Reported; 18] = [
    reported!("5", "acceleration", "about ±2 m/s²", 2.0, FIG5, Acceleration, "S"),
    reported!("5", "speed range", "0 … 0.12 m/s", 0.12, FIG5, SpeedRange, "S"),
    reported!("5", "displacement", "about 0.06 m in 1 s", 0.06, FIG5, Displacement, "S"),
    reported!("6, 3 Hz", "speed range", "0 … 0.02 m/s", 0.02, FIG6_3HZ, SpeedRange, "A, F"),
    reported!("6, 3 Hz", "displacement", "about 0.014 m in 1 s", 0.014, FIG6_3HZ, Displacement, "F"),
    reported!("6, 6 Hz", "acceleration", "about ±0.68 m/s²", 0.68, FIG6_6HZ, Acceleration, "A"),
    reported!(
        "6, 6 Hz",
        "steady speed range",
        "0.04 … 0.075 m/s (printed 0.4 … 0.75)",
        0.075,
        FIG6_6HZ,
        SteadySpeedRange,
        "A, M"
    ),
    reported!("6, 6 Hz", "displacement", "about 0.056 m in 1 s", 0.056, FIG6_6HZ, Displacement, "F"),
    reported!("6, 9 Hz", "steady speed range", "0.086 … 0.17 m/s", 0.17, FIG6_9HZ, SteadySpeedRange, "A, M"),
    reported!("6, 9 Hz", "displacement", "about 0.126 m in 1 s", 0.126, FIG6_9HZ, Displacement, "F"),
    reported!("7", "acceleration", "about ±2000 mm/s² and more", 2.0, FIG7, Acceleration, "S, W"),
    reported!("7", "speed range", "0 … 117 mm/s", 0.117, FIG7, SpeedRange, "S, W"),
    reported!("7", "displacement", "about 175 mm in 3 s", 0.175, FIG7, Displacement, "S, W"),
    reported!("8", "acceleration", "about ±676 mm/s²", 0.676, FIG8, Acceleration, "A, W"),
    reported!("8", "steady speed range", "38 … 75 mm/s", 0.075, FIG8, SteadySpeedRange, "A, M, W"),
    reported!("8", "displacement", "about 169 mm in 3 s", 0.169, FIG8, Displacement, "F, W"),
    reported!("conclusions", "centrifugal mean speed", "about 56 mm/s", 0.056, FIG8, SteadyMeanSpeed, "A, W"),
    reported!("conclusions", "solenoid mean speed", "about 60 mm/s", 0.060, FIG7, SteadyMeanSpeed, "S, W"),
];

/// The reported figure set beside `measure` of `case`.
///
/// # Panics
/// If the paper reports none (a catalogue lookup that the tests of this module cover).
pub fn reported(case: &Case, measure: Measure) -> &'static Reported {
    REPORTED
        .iter()
        .find(|r| r.case.name == case.name && r.measure == measure)
        .unwrap_or_else(|| panic!("the paper reports no {measure:?} of {}", case.name))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The frequency and duration a case states are those of its scenario file.
    #[test]
    fn cases_state_their_files() {
        for case in CASES {
            let s = case.scenario(&[]).unwrap();
            assert_eq!(s.frequency_hz(), case.frequency_hz, "{}", case.name);
            assert_eq!(s.t_end(), case.t_end_s, "{}", case.name);
            assert!(case.name.starts_with(&format!("fig{}_", case.figure)), "{}", case.name);
            let table: toml::Table = toml::from_str(case.toml).unwrap();
            let robot = table["robot"].as_table().unwrap();
            assert_eq!(robot["m1"].as_float(), Some(PRINTED.m1), "{}", case.name);
            assert_eq!(robot["m2"].as_float(), Some(PRINTED.m2), "{}", case.name);
            if let Some(r) = robot.get("r") {
                assert_eq!(r.as_float(), Some(PRINTED.r), "{}", case.name);
            }
        }
    }

    /// Every reported figure names one case and measure, none twice, and every case reports one.
    #[test]
    fn every_reported_figure_has_one_place() {
        for r in &REPORTED {
            assert!(std::ptr::eq(reported(r.case, r.measure), r), "{} {}", r.figure, r.quantity);
            assert!(r.value > 0.0, "{} {}", r.figure, r.quantity);
        }
        for case in CASES {
            assert!(REPORTED.iter().any(|r| r.case.name == case.name), "{}", case.name);
        }
        for v in SOLENOID_VARIANTS {
            let sets: Vec<String> = v.1.iter().map(|s| s.to_string()).collect();
            FIG5.scenario(&sets).unwrap();
        }
    }
}
