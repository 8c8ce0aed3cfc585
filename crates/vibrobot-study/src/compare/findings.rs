//! What the cases of a comparison showed, and the "why they differ" section of `compare.md`.

use std::fmt::Write as _;

use vibrobot_core::models::solenoid::BodyInertia;
use vibrobot_core::registry::Counterpart;
use vibrobot_multibody::{Exciter, MultibodyParams, MultibodyRun};
use vibrobot_scenario::Model;

use super::lift_off::lumped_lift_off_hz;

/// A lifting case: its frequency, the gaps (%) of the lumped displacement without and with flight
/// to the multibody one, and of the multibody one with the axle at the centre to the lumped
/// one with flight, and of the planar body's to the multibody one.
pub(super) struct Lifting {
    pub(super) frequency_hz: f64,
    pub(super) lumped_gap: f64,
    pub(super) flight_gap: f64,
    pub(super) centred_gap: Option<f64>,
    pub(super) planar_gap: Option<f64>,
}

/// The centrifugal cases run.
pub(super) struct Centrifugal {
    pub(super) wheel_inertia_factor: f64,
    /// Multibody and lumped lift-off frequencies, Hz.
    pub(super) f_lift: f64,
    pub(super) f_lumped: f64,
    /// Frequencies at which the multibody robot stays on the ground, and hops.
    pub(super) ground: Vec<f64>,
    pub(super) air: Vec<f64>,
}

/// What the explanation of `compare.md` needs to know about the cases run.
#[derive(Default)]
pub(super) struct Findings {
    pub(super) centrifugal: Option<Centrifugal>,
    /// Solenoid: the multibody driven inertia and the lumped body inertia (kg), and which
    /// option gave the latter.
    pub(super) solenoid: Option<(f64, f64, &'static str)>,
    /// The cases whose lumped normal load fell below zero.
    pub(super) lifting: Vec<Lifting>,
}

pub(super) fn note_findings(found: &mut Findings, p: &MultibodyParams, lumped: &Model, mb: &MultibodyRun) {
    match (p.exciter, lumped.counterpart()) {
        (Exciter::Centrifugal { .. }, Some(Counterpart::Centrifugal(cp))) => {
            let f_lift = p.lift_off_frequency_hz().unwrap_or(f64::INFINITY);
            let entry = found.centrifugal.get_or_insert(Centrifugal {
                wheel_inertia_factor: p.wheel_inertia_factor(),
                f_lift,
                f_lumped: lumped_lift_off_hz(&cp),
                ground: vec![],
                air: vec![],
            });
            if mb.airborne_fraction > 0.0 {
                entry.air.push(p.frequency_hz);
            } else {
                entry.ground.push(p.frequency_hz);
            }
        }
        (Exciter::Solenoid { m2, .. }, Some(Counterpart::Solenoid(sp))) => {
            let (lumped_inertia, option) = match sp.body_inertia {
                BodyInertia::Paper => (p.m1 + m2, "paper"),
                BodyInertia::Physical => (p.m1, "physical"),
            };
            found.solenoid = Some((p.m1 + p.rolling_wheels_kg(), lumped_inertia, option));
        }
        _ => {}
    }
}

fn hz_list(fs: &[f64]) -> String {
    fs.iter().map(|f| format!("{f}")).collect::<Vec<_>>().join(", ")
}

/// The "why they differ" section, with the numbers of the cases run.
pub(super) fn explanation(found: &Findings) -> String {
    let mut md = String::from("\n## Why they differ\n\n");
    if let Some(Centrifugal { wheel_inertia_factor: factor, f_lift, f_lumped, ground, air }) =
        &found.centrifugal
    {
        let _ = write!(
            md,
            "- **Wheel inertia.** The multibody wheels (solid spheres) must be spun up with the body:
  rolling, they add `4 m_w (1 + 2/5)` to the inertia the exciter drives, so the centrifugal
  robot's speeds are `(m1 + m2) / (m1 + m2 + 4 m_w 7/5)` = {factor:.4} of the lumped ones while
  it stays on the ground. With 5-g wheels and the vertical force off the multibody steady speed
  matches the closed form to 2.3 %, and the closed form times this factor to 0.1 %
  (`crates/vibrobot-multibody/tests/multibody.rs`).
- **The vertical force.** Below lift-off the rotor's vertical component only modulates the
  wheel loads; with enough friction it changes the speed by well under 1 %. The robot leaves
  the ground once `m2 r w^2` exceeds the weight of everything it lifts, at {f_lift:.1} Hz here
  (the lumped robot, whose wheels weigh nothing, at {f_lumped:.1} Hz)"
        );
        if !ground.is_empty() {
            let _ = write!(md, ";\n  at {} Hz it stays on the ground", hz_list(ground));
        }
        if !air.is_empty() {
            let _ =
                write!(md, ";\n  at {} Hz it hops, as the lumped model can only with flight", hz_list(air));
        }
        md += ".\n";
    }
    for l in &found.lifting {
        let _ = write!(
            md,
            "- **Flight.** At {} Hz the lumped normal load falls below zero. Held on the floor, the lumped
  displacement is {:+.1} % from the multibody one; allowed to fly (`ground.flight = true`), {:+.1} %:
  flight hardly moves the lumped robot (see \"Across lift-off\")",
            l.frequency_hz, l.lumped_gap, l.flight_gap
        );
        if let Some(c) = l.centred_gap {
            let _ = write!(
                md,
                ". With the rotor axle at the frame's centre
  (`multibody.exciter_height_m = 0`), so that the rotor force cannot pitch the frame, the
  lumped displacement with flight is {c:+.1} % from the multibody one: the pitching makes
  the difference"
            );
        }
        if let Some(g) = l.planar_gap {
            let _ = write!(
                md,
                ". The planar body (`robot.body = \"planar\"`), a lumped frame that pitches on two
  axles with spinning wheels, is {g:+.1} % from the multibody robot"
            );
        }
        md += ".\n";
    }
    md += "- **Pitching and compliance.** The body's centre of mass rocks on its compliant contacts, so
  its speed dips slightly below zero (a few mm/s) although no clutch turns backward (the largest
  backward slip per step is in the last column), and the acceleration shows contact ripple.\n";
    if let Some((mb_inertia, lumped_inertia, option)) = found.solenoid {
        let _ = writeln!(
            md,
            "- **Solenoid.** The multibody plunger is a body of its own, so the inertia the forces
  drive is the physical `m1` plus the rolling wheels, `m1 + 4 m_w 7/5` = {mb_inertia:.3} kg,
  where the lumped scenario drives {lumped_inertia:.3} kg (`body_inertia = \"{option}\"`; the
  paper's `m1 + m2`, or the physical `m1`). The closer the two, the closer the rows. The spring
  and buffer forces are applied once per time step, which converges at first order in the step
  (0.3 % of the 3-s displacement at 1e-4 s)."
        );
    }
    md
}
