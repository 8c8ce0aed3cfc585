//! Excitation: the periodic driving force of amplitude `F0`, frequency `f`, phase `phi`.
//!
//! With `w = 2 pi f` and the cycle fraction `u(t) = frac((w t + phi) / (2 pi))`:
//!
//! ```text
//! harmonic:  F(t) = F0 cos(w t + phi)
//! square:    F(t) = +F0 if u < D, else -F0          (push-pull, duty D)
//! pulse:     F(t) =  F0 if u < D, else 0            (one-way pull, duty D)
//! ```
//!
//! The piecewise waveforms jump at `u = 0` and `u = D`; those instants are breakpoints of
//! the hybrid system and the active level is part of the mode ([`Level`]), so a step never
//! straddles a jump and the right-hand side on each step is smooth.

use std::f64::consts::TAU;

use crate::error::ParamError;
use crate::spec::{check_real, real_key, DefaultValue, Domain, Key, Range, Values, PHASE};

/// Checks an initial phase (key `excitation.phase_rad`) and reduces it modulo `2 pi`:
/// `fmod(phi0, TAU)`, which is exact in floating point, in `(-2 pi, 2 pi)` with the sign of
/// `phi0`.
pub fn reduced_phase(phase_rad: f64) -> Result<f64, ParamError> {
    check_real(&PHASE, phase_rad)?;
    Ok(phase_rad % TAU)
}

/// Key `excitation.waveform`.
pub const WAVEFORM: Key = Key {
    path: "excitation.waveform",
    unit: "-",
    default: DefaultValue::Word("harmonic"),
    domain: Domain::Choice(&["harmonic", "square", "pulse"]),
    meaning: "solenoid force shape; the centrifugal force is always harmonic",
};
real_key!(
    DUTY,
    "excitation.duty",
    "-",
    DefaultValue::Real(0.5),
    Range::Interval { lo: 0.0, lo_open: true, hi: 1.0, hi_open: false },
    "fraction of the period at +F0 (square, pulse)"
);

/// Key `excitation.source`: what drives the exciter (the user guide's actuator chapter, `docs/src/models/actuators.md`).
pub const SOURCE: Key = Key {
    path: "excitation.source",
    unit: "-",
    default: DefaultValue::Word("force"),
    domain: Domain::Choice(&["force", "coil", "motor"]),
    meaning: "force: the paper's prescribed force or rotor speed; coil: solenoid from its voltage; \
              motor: rotor from a DC motor (centrifugal)",
};

/// Notes on the given `keys` that the chosen `excitation.source` does not read.
pub fn unread_by_source(v: &Values, keys: &[&Key]) -> Vec<String> {
    let source = v.word(&SOURCE);
    keys.iter()
        .filter(|k| v.has(k))
        .map(|k| format!("{} is ignored: {} = {source}", k.path, SOURCE.path))
        .collect()
}

/// Shape of the driving force over one period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Waveform {
    /// `cos(w t + phi0)`.
    Harmonic,
    /// Push-pull square wave: `+F0` for a fraction `duty` of each period, `-F0` otherwise.
    Square {
        /// Fraction of the period spent at the first level, in (0, 1].
        duty: f64,
    },
    /// One-way pulses: `F0` for a fraction `duty` of each period, `0` otherwise.
    Pulse {
        /// Fraction of the period spent at the first level, in (0, 1].
        duty: f64,
    },
}

impl Waveform {
    /// The waveform of keys `excitation.waveform` and `excitation.duty`.
    pub fn from_values(v: &Values) -> Waveform {
        match v.word(&WAVEFORM) {
            "square" => Waveform::Square { duty: v.real(&DUTY) },
            "pulse" => Waveform::Pulse { duty: v.real(&DUTY) },
            _ => Waveform::Harmonic,
        }
    }

    /// Checks the duty of a piecewise waveform.
    pub fn check(&self) -> Result<(), ParamError> {
        match *self {
            Waveform::Harmonic => Ok(()),
            Waveform::Square { duty } | Waveform::Pulse { duty } => check_real(&DUTY, duty),
        }
    }

    /// The waveform's word for `excitation.waveform`.
    pub fn name(&self) -> &'static str {
        match self {
            Waveform::Harmonic => "harmonic",
            Waveform::Square { .. } => "square",
            Waveform::Pulse { .. } => "pulse",
        }
    }
}

/// Active level of a piecewise waveform on the current smooth piece.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// Harmonic forcing: no pieces.
    Smooth,
    /// First part of the cycle (`u < D`).
    On,
    /// Rest of the cycle.
    Off,
}

/// A periodic force `F(t)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Excitation {
    /// Amplitude `F0`, N.
    pub amplitude: f64,
    /// Frequency `f`, Hz.
    pub frequency_hz: f64,
    /// Phase `phi`, rad (see [`reduced_phase`]).
    pub phase_rad: f64,
    /// The waveform.
    pub waveform: Waveform,
}

impl Excitation {
    /// Angular frequency `w = 2 pi f`, rad/s.
    pub fn omega(&self) -> f64 {
        TAU * self.frequency_hz
    }

    /// Period `1 / f`, s.
    pub fn period(&self) -> f64 {
        1.0 / self.frequency_hz
    }

    /// The force on a piece with level `level`.
    pub fn force(&self, t: f64, level: Level) -> f64 {
        let f0 = self.amplitude;
        match (self.waveform, level) {
            (Waveform::Harmonic, _) => f0 * (self.omega() * t + self.phase_rad).cos(),
            (Waveform::Square { .. }, Level::Off) => -f0,
            (Waveform::Pulse { .. }, Level::Off) => 0.0,
            (_, _) => f0,
        }
    }

    /// `dF/dt` on a piece with level `level` (zero on the flat pieces).
    pub fn force_rate(&self, t: f64, level: Level) -> f64 {
        match self.waveform {
            Waveform::Harmonic => {
                let w = self.omega();
                let _ = level;
                -self.amplitude * w * (w * t + self.phase_rad).sin()
            }
            _ => 0.0,
        }
    }

    fn duty(&self) -> Option<f64> {
        match self.waveform {
            Waveform::Harmonic => None,
            Waveform::Square { duty } | Waveform::Pulse { duty } => Some(duty),
        }
    }

    /// Cycle count `(w t + phi) / 2 pi` (its fractional part is `u`).
    fn cycles(&self, t: f64) -> f64 {
        self.frequency_hz * t + self.phase_rad / TAU
    }

    /// Time at which the cycle count equals `c`.
    fn time_of(&self, c: f64) -> f64 {
        (c - self.phase_rad / TAU) / self.frequency_hz
    }

    /// First jump of the force strictly after `t` (infinite for harmonic forcing).
    pub fn next_breakpoint(&self, t: f64) -> f64 {
        let Some(duty) = self.duty() else {
            return f64::INFINITY;
        };
        // Ignore candidates within a tiny fraction of a period of t (t itself may be one).
        let guard = 1e-9 * self.period();
        let k = self.cycles(t).floor() - 1.0;
        let mut best = f64::INFINITY;
        for dk in 0..4 {
            for off in [0.0, duty] {
                let tb = self.time_of(k + dk as f64 + off);
                if tb > t + guard && tb < best {
                    best = tb;
                }
            }
        }
        best
    }

    /// Level of the smooth piece that starts at `t` (decided at the middle of the piece, so
    /// round-off at the breakpoint itself cannot pick the wrong side).
    pub fn level_after(&self, t: f64) -> Level {
        let Some(duty) = self.duty() else {
            return Level::Smooth;
        };
        let mid = 0.5 * (t + self.next_breakpoint(t));
        let c = self.cycles(mid);
        if c - c.floor() < duty {
            Level::On
        } else {
            Level::Off
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::MAX_PHASE_RAD;

    fn square(duty: f64, phase: f64) -> Excitation {
        Excitation {
            amplitude: 2.0,
            frequency_hz: 4.0,
            phase_rad: phase,
            waveform: Waveform::Square { duty },
        }
    }

    #[test]
    fn square_breakpoints_and_levels() {
        let e = square(0.25, 0.0);
        // Period 0.25 s: jumps at 0.0625 (u = D) and 0.25 (u = 0).
        assert!((e.next_breakpoint(0.0) - 0.0625).abs() < 1e-15);
        assert!((e.next_breakpoint(0.0625) - 0.25).abs() < 1e-15);
        assert_eq!(e.level_after(0.0), Level::On);
        assert_eq!(e.level_after(0.0625), Level::Off);
        assert_eq!(e.force(0.1, Level::Off), -2.0);
    }

    #[test]
    fn phase_shifts_the_pulse_train() {
        let e = Excitation { waveform: Waveform::Pulse { duty: 0.5 }, ..square(0.5, std::f64::consts::PI) };
        // Half a cycle ahead: at t = 0 the pulse is off and switches on at t = T/2.
        assert_eq!(e.level_after(0.0), Level::Off);
        assert!((e.next_breakpoint(0.0) - 0.125).abs() < 1e-15);
        assert_eq!(e.force(0.0, Level::Off), 0.0);
    }

    #[test]
    fn harmonic_rate_is_the_derivative() {
        let e =
            Excitation { amplitude: 3.0, frequency_hz: 6.0, phase_rad: 0.3, waveform: Waveform::Harmonic };
        let (t, d) = (0.123, 1e-6);
        let fd = (e.force(t + d, Level::Smooth) - e.force(t - d, Level::Smooth)) / (2.0 * d);
        assert!((fd - e.force_rate(t, Level::Smooth)).abs() < 1e-6);
        assert_eq!(e.next_breakpoint(0.0), f64::INFINITY);
    }

    #[test]
    fn phase_is_reduced_exactly_and_bounded() {
        assert_eq!(reduced_phase(0.0), Ok(0.0));
        assert_eq!(reduced_phase(-7.0), Ok(-7.0 % TAU));
        let big = 0.3 + 1000.0 * TAU;
        assert!((reduced_phase(big).unwrap() - 0.3).abs() < 1e-12);
        assert!(reduced_phase(MAX_PHASE_RAD).is_ok());
        let err = reduced_phase(1e17).unwrap_err();
        assert_eq!(err.to_string(), "excitation.phase_rad = 100000000000000000: must be in [-1e6, 1e6]");
        assert!(reduced_phase(f64::NAN).is_err());
    }
}
