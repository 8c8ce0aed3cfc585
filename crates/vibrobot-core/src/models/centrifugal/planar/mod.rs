//! The centrifugal robot's planar body (`robot.body = "planar"`): a rigid frame that moves
//! along the ground, rises and pitches, on a front and a rear axle with wheels; each axle's
//! wheels roll on an overrunning clutch and stand on the floor through a unilateral contact
//! with dry friction. The rotor turns at constant speed as in the point-mass model
//! ([`super::unbalance`]).
//!
//! # Body
//!
//! The chassis is the multibody model's ([`crate::chassis`]; mass properties in `frame.rs`):
//! the frame (mass `m1`, pitch inertia `I_C` about its centre, key [`PITCH_INERTIA`]) carries
//! the rotor's mass `m2` at the rotor axle, `h` above its centre, and two wheels per axle (each
//! of mass `m_w` and radius `r_w`, a solid sphere) half the wheelbase `L` ahead and behind, `a`
//! below its centre. `M`, `I_G` (about the centre of mass `G`, the wheels' masses included at
//! their axles) and `J = 2 (2/5) m_w r_w^2` (one axle's wheels) follow. Coordinates, in the
//! ground's axes (`x` along the slope `alpha`, `y` normal to it):
//!
//! ```text
//! q = (x, y, theta, psi_f, psi_r)     G's position (y from its height at rest), the pitch
//!                                      (nose up > 0), each axle's wheel angle (forward > 0)
//! u = (vx, vy, Omega, omega_f, omega_r),   mass matrix M = diag(M, M, I_G, J, J)
//! D_i = R(theta) d_i, D_E = R(theta) d_E   axle i and the rotor axle from G
//! h_i = y + D_iy - d_iy                    wheel i's clearance above the floor
//! ```
//!
//! State `[x1, v1, y, vy, pitch, pitch_rate, spin_front, spin_rear]` = `(x, vx, y, vy, theta,
//! Omega, omega_f, omega_r)`; the wheel angles do not enter.
//!
//! # Equations of motion (Newton–Euler with multipliers)
//!
//! ```text
//! M u' = Q + B^T lambda,    A u' = b                   (the rows of the mode, below)
//! Q = (F_x - M g sin(alpha), F_y - M g cos(alpha), D_Ex F_y - D_Ey F_x, 0, 0)
//! F = m2 r w^2 (cos(phi), sin(phi)),  phi = w t + phi0    the bearing force, at the rotor axle
//! ```
//!
//! as the multibody model applies it (the rotor's mass rides at its axle and its angle is held
//! in the ground's axes; the drive's reaction torque on the frame is left out, as there). The
//! rows `A` and the directions `B` of their forces, with their multipliers:
//!
//! ```text
//! wheel i on the floor     n_i u = vy + Omega D_ix = 0                  N_i >= 0 (normal load)
//!   rolling                t_i u = vx - Omega D_iy - r_w omega_i = 0    T_i, |T_i| <= mu N_i
//!   slipping, rim sense s  force N_i (n_i - s mu t_i) on the row n_i    (s = sign of t_i u)
//! clutch i locked          c_i u = omega_i + Omega = 0                   K_i >= 0 (its torque)
//! b = Omega^2 (D_iy, D_ix, 0) for the rows n_i, t_i, c_i               (the rows' -A' u)
//! ```
//!
//! (`lambda = (A M^-1 B^T)^-1 (b - A M^-1 Q)`, `dynamics.rs`; `mu` is `multibody.friction`).
//! The clutch lets a wheel turn only forward relative to the frame, `r_w (omega_i + Omega) >=
//! 0`: for a rolling wheel the forward speed of the frame's point at the wheel's contact,
//! `vx - Omega (D_iy - r_w)` (the axle's forward speed `vx - Omega D_iy`, up to the frame's own
//! turning `r_w Omega`). A wheel off the floor spins on (`omega_i' = 0`) or, locked, turns with
//! the frame. On both axles the frame cannot pitch (`theta = Omega = vy = 0`), so two rolling
//! wheels turn alike and their clutches lock and release together, with one row for both; the
//! split of the held body's tangential force between its wheels is then not determined, and
//! its friction cone is that of the pair, `|T_f + T_r| <= mu (N_f + N_r)`.
//!
//! Friction is needed for more than the match with the multibody model: a rolling wheel with
//! spin inertia takes a tangential force `T_i` from the floor whatever its load, and without a bound on it a
//! wheel whose load falls to zero can neither stay nor leave (leaving removes `T_i`'s moment,
//! which pushes it back down). With the bound the wheel slips first, and leaves at `N_i = 0`
//! with nothing to remove.
//!
//! # Modes and guards
//!
//! Each wheel rolls, slips forward or backward, or is off the floor, its clutch free or locked
//! (`modes.rs`). The guards of a mode, in order:
//!
//! ```text
//! wheel rolling        N_i + e falling through 0; mu N_i +- T_i falling through 0  lift-off; slip
//!   (held on both)     N_i + e; mu (N_f + N_r) +- (T_f + T_r)
//! wheel slipping       N_i + e falling through 0; s t_i u + d falling to 0      lift-off; grip
//! wheel off the floor  h_i + d falling to 0; h_i' rising through 0             landing; its minimum
//! clutch free          r_w (omega_i + Omega) + d falling to 0; its rate rising  lock; its minimum
//! clutch locked        K_i falling through 0 (held on both: also its rate rising)  release; its minimum
//! ```
//!
//! (`d` = 1e-9 m or m/s, so that a guard that has just been left at round-off on the wrong side
//! is still seen to cross, and `e` = 1e-8 N, the tolerance of consistent below, so that a load
//! accepted slightly below zero is still seen to fall through it; a minimum is a guard so that a crossing and return between the guard
//! samples is found: a landing where `h_i + d < 0` there, a lock where the speed is below `-d`,
//! a release where `K_i < 0`).
//!
//! # Switching
//!
//! At an event the next mode is the consistent one among those that differ only in the event's
//! element and the active ones (the wheels on the floor, the locked clutches): active rows with
//! `N_i >= 0`, rolling within the cone, slipping the way the rim moves (from rest: the way it
//! starts to move), `K_i >= 0` on a clutch at rest relative to the frame (a clutch that
//! overruns, `omega_i + Omega > 0`, cannot lock); inactive ones with `h_i'' >= 0` at the floor,
//! and a free clutch at rest with `omega_i' + Omega' >= 0` (one that overruns is free whatever
//! its rate). It
//! is a small complementarity problem, solved by trying the candidates nearest the event's own
//! change first (`switch.rs`); at the state an event has just crossed to, both sides are
//! consistent but for round-off, and a candidate within 1e-8 of consistent counts as such, so
//! that the event's own change wins. The velocities are first brought onto the rows they keep
//! (the drift of the integration; the plastic impulse of a lock or a grip; a grip that settles
//! on another mode, such as the body held on both axles, onto that mode's rows), and a body on
//! both wheels is put back on the floor, level. A lock whose clutch then needs no torque is a graze
//! (the clutch stays free).
//!
//! Landing (plastic impact). The landing wheel's rows, the other wheel's if it is on the floor,
//! and each clutch, locked or free, take impulses `Λ`:
//!
//! ```text
//! M (u+ - u-) = B^T Λ,  A u+ = 0     Λ_N >= 0 and a rolling |Λ_T| <= mu Λ_N, or slipping on;
//!                                     Λ_K >= 0; a contact that opens h_j'+ >= 0; a free clutch
//!                                     omega_i+ + Omega+ >= 0
//! ```
//!
//! and the motion goes on from the consistent mode at `u+`. The kinetic energy lost is
//! `1/2 (u+ - u-)^T M (u+ - u-)` (with sliding friction, more); the drive's impulsive work
//! `w Λphi` ([`super::unbalance`]) keeps the rotor's speed. The landing wheel is put on the
//! floor from the depth `d` it was found at (so that, leaving at once, its landing guard starts
//! at `d`). A touch-down from flight that leaves no wheel on the floor only stopped a fall
//! (`wheel_touch`). Events: `lift_off` (the last wheel leaves the floor), `wheel_lift_off` (one
//! of two), `landing` (the first wheel touches down from flight), `wheel_landing` (the second),
//! `wheel_touch`, `wheel_slip`, `wheel_grip`, `clutch_lock`, `clutch_graze`,
//! `clutch_release`.
//!
//! # Energy
//!
//! Stored: `1/2 u^T M u` and `M g (x sin(alpha) + y cos(alpha))`, with the rotor's terms for its
//! axle's velocity `v_E = (vx - Omega D_Ey, vy + Omega D_Ex)`; the input is the shaft power
//! `tau w` for the axle's acceleration. Rolling and locked rows do no work; a slipping wheel
//! loses `mu N_i |t_i u|` (`friction_j`); the jumps lose what the energy chapter books.
//!
//! On both axles the body is level and its rows stand still, so each such mode's response to
//! the applied force is a constant matrix, computed once (`dynamics.rs`).
//!
//! # Limits and refusals
//!
//! With massless wheels, a pitch inertia so large that the frame cannot pitch and friction that
//! never lets go, the body is the point mass below lift-off (`M a1 = F_x` rolling, held
//! otherwise); on both rolling wheels it is the point mass of `m1 + m2 + 4 m_w (1 + 2/5)`:
//! `tests/planar.rs` checks both against the point mass and its closed form. Refused with an
//! error naming the key: the DC motor (`excitation.source`), dry friction of the body
//! (`ground.law = "coulomb"`), rolling resistance, and the solenoid robot (`robot.body`). The
//! body leaves the floor wherever its loads fall to zero (`ground.flight` does not apply).
//!
//! # Against the multibody model
//!
//! 3-s displacement of the paper's robot from rest, m (this model at DOP853, rtol 1e-9; the
//! multibody model at its default step 1e-4 s; the study crate's `planar_vs_multibody`
//! measurement, which the user guide's planar chapter tabulates in full):
//!
//! ```text
//! f, Hz      9      9.5    10     10.5   11     11.5   12     12.5   13     13.5   14
//! multibody  0.3678 0.3931 0.4096 0.4356 0.5430 0.7024 0.7591 0.8428 0.8548 0.7963 0.8217
//! planar     0.3682 0.3935 0.4100 0.4349 0.5587 0.6613 0.7406 0.7883 0.7901 0.7924 0.7853
//!   gap, %   +0.1   +0.1   +0.1   -0.2   +2.9   -5.8   -2.4   -6.5   -7.6   -0.5   -4.4
//! point mass, flight, gap to multibody, %
//!            +9.8   +9.8   +9.9   +9.7   -8.7   -25.5  -28.8  -32.6  -31.5  -23.8  -28.1
//! ```
//!
//! (the multibody robot moves by up to 11 % between steps of 1e-4 and 2.5e-5 s above
//! lift-off; with the rotor axle at the frame's centre this model stays within 5.3 % of it).
//!
//! A 3-s run (sampled at 2000 Hz, release build) took 1.3 ms at 6 Hz, 5.6 ms at 12 Hz and
//! 6.9 ms at 14 Hz (the fastest of 150 on a shared 2-core VM; the point mass 0.7–1.5 ms).

mod dynamics;
mod frame;
mod modes;
mod switch;

use switch::{CONSISTENT, TOUCH};

use crate::chassis::{
    EXCITER_HEIGHT, FRAME_HEIGHT, FRAME_LENGTH, FRICTION, WHEELBASE, WHEEL_MASS, WHEEL_RADIUS,
};
use crate::error::ParamError;
use crate::excitation::{reduced_phase, unread_by_source, Excitation, Waveform, SOURCE};
use crate::ground::{self, Body, Ground, GroundParams};
use crate::hybrid::{Guard, HybridSystem, Jump};
use crate::initial::StateFlaw;
use crate::model::{Built, Robot};
use crate::power::{Loss, Power, Stored};
use crate::spec::{check_real, real_key, DefaultValue, Domain, Key, Range, Value, Values};
use crate::spec::{BODY, GRAZE_SPEED, ROLLING_DAMPING, ROLLING_RESISTANCE};

use super::unbalance::{Turn, Unbalance};
use super::{harmonic, motor, CentrifugalParams};
use dynamics::{rolling_row, Constraints, Row, Solution, Still, U};
use frame::{point_acceleration, point_velocity, Frame, Pose};
pub use modes::{Contact, PlanarMode, Sense, Surface, Wheel, WHEEL_GRIP, WHEEL_LIFT_OFF, WHEEL_SLIP};

real_key!(
    PITCH_INERTIA,
    "robot.pitch_inertia_kg_m2",
    "kg m^2",
    DefaultValue::Derived("m1 (0.16^2 + 0.04^2) / 12"),
    Range::Positive,
    "pitch inertia of the frame alone about its centre, planar body (default: the multibody model's 0.16 x 0.04 m frame box of mass m1)"
);

/// The keys the planar body reads and the point mass does not.
const PLANAR_KEYS: [&Key; 6] =
    [&PITCH_INERTIA, &WHEEL_RADIUS, &WHEEL_MASS, &WHEELBASE, &EXCITER_HEIGHT, &FRICTION];

/// `I_C` of the multibody model's frame box of mass `m1`, kg m^2.
pub fn box_pitch_inertia(m1: f64) -> f64 {
    m1 * (FRAME_LENGTH * FRAME_LENGTH + FRAME_HEIGHT * FRAME_HEIGHT) / 12.0
}

/// Notes on the planar body's keys given to the point-mass body (the geometry keys only
/// where the lumped model runs: the multibody model reads them).
pub fn unread_by_point(v: &Values) -> Vec<String> {
    PLANAR_KEYS
        .iter()
        .filter(|k| v.has(k))
        .map(|k| format!("{} is ignored by the point-mass body: {} = point", k.path, BODY.path))
        .collect()
}

/// Parameters of the planar body (units, defaults and ranges: the keys named).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarParams {
    /// The rotor, its speed and the ground, as for the point mass.
    pub centrifugal: CentrifugalParams,
    /// [`WHEEL_RADIUS`], m.
    pub wheel_radius_m: f64,
    /// [`WHEEL_MASS`] (one wheel), kg.
    pub wheel_mass_kg: f64,
    /// [`WHEELBASE`], m.
    pub wheelbase_m: f64,
    /// [`EXCITER_HEIGHT`], m.
    pub exciter_height_m: f64,
    /// [`PITCH_INERTIA`], kg m^2.
    pub pitch_inertia_kg_m2: f64,
    /// [`FRICTION`].
    pub friction: f64,
}

impl PlanarParams {
    /// The parameters of `v` (absent keys take their defaults).
    pub fn from_values(v: &Values) -> Self {
        let centrifugal = CentrifugalParams::from_values(v);
        PlanarParams {
            wheel_radius_m: v.real(&WHEEL_RADIUS),
            wheel_mass_kg: v.real(&WHEEL_MASS),
            wheelbase_m: v.real(&WHEELBASE),
            exciter_height_m: v.real(&EXCITER_HEIGHT),
            pitch_inertia_kg_m2: v.real_opt(&PITCH_INERTIA).unwrap_or(box_pitch_inertia(centrifugal.m1)),
            friction: v.real(&FRICTION),
            centrifugal,
        }
    }

    fn keyed(&self) -> [(&'static Key, f64); 6] {
        [
            (&WHEEL_RADIUS, self.wheel_radius_m),
            (&WHEEL_MASS, self.wheel_mass_kg),
            (&WHEELBASE, self.wheelbase_m),
            (&EXCITER_HEIGHT, self.exciter_height_m),
            (&PITCH_INERTIA, self.pitch_inertia_kg_m2),
            (&FRICTION, self.friction),
        ]
    }
}

impl Default for PlanarParams {
    /// The paper's robot at 6 Hz on the multibody model's geometry.
    fn default() -> Self {
        PlanarParams::from_values(&Values::new())
    }
}

/// The error of a key whose `value` the planar body does not take: it must be `expected`,
/// and `why`.
fn refused(key: &'static Key, value: &dyn std::fmt::Display, expected: &str, why: &str) -> ParamError {
    ParamError::new(key.path, value, format!("{expected} for {} = planar ({why})", BODY.path))
}

/// Builds the planar body (the centrifugal spec's build for `robot.body = "planar"`): refuses
/// what it does not implement, notes the keys it does not read.
pub fn build(v: &Values) -> Result<Built, ParamError> {
    let source = v.word(&SOURCE);
    if source != "force" {
        return Err(refused(
            &SOURCE,
            &source,
            "force",
            "the rotor at constant speed; the DC motor drives the point mass only",
        ));
    }
    harmonic(v)?;
    let law = v.word(&ground::LAW);
    if law != "clutch" {
        return Err(refused(&ground::LAW, &law, "clutch", "dry friction of the body is the point mass's"));
    }
    for key in [&ROLLING_RESISTANCE, &ROLLING_DAMPING] {
        let x = v.real(key);
        if x != 0.0 {
            return Err(refused(key, &x, "0", "rolling resistance is the point mass's"));
        }
    }
    let mut built = Built::new(PlanarRobot::new(PlanarParams::from_values(v))?);
    built.notes.extend(unread_by_source(v, motor::KEYS));
    built.notes.extend(GroundParams::notes(v));
    if v.has(&GRAZE_SPEED) {
        built.notes.push(format!("{} is ignored: {} = planar", GRAZE_SPEED.path, BODY.path));
    }
    if v.has(&ground::FLIGHT) && !v.flag(&ground::FLIGHT) {
        built.notes.push(format!(
            "{} = false is ignored: the planar body's wheels leave the floor where their loads fall to zero",
            ground::FLIGHT.path
        ));
    }
    Ok(built)
}

/// The state's component names.
const NAMES: [&str; 8] = ["x1", "v1", "y", "vy", "pitch", "pitch_rate", "spin_front", "spin_rear"];

/// The centrifugal robot on its planar body, as a hybrid system with modes [`PlanarMode`].
#[derive(Debug, Clone)]
pub struct PlanarRobot {
    /// The parameters it was built from.
    pub params: PlanarParams,
    /// Its mass properties and the places of its axles.
    pub frame: Frame,
    /// The ground's normal load and flight, for the summary (the body's own contacts do the
    /// rest).
    pub ground: Ground,
    excitation: Excitation,
    rotor: Unbalance,
    /// `g sin(alpha)`, `g cos(alpha)`, m/s^2.
    gs: f64,
    gc: f64,
    /// The level pose, and each mode's response on both axles (`None`: a mode with a wheel off
    /// the floor, or not valid).
    level: Pose,
    still: Box<[Option<Still>; modes::COUNT]>,
}

impl PlanarRobot {
    /// The robot of `params`, each value checked against its key.
    pub fn new(params: PlanarParams) -> Result<Self, ParamError> {
        let p = &params.centrifugal;
        // The point mass's checks, then the planar body's keys.
        super::CentrifugalRobot::new(*p)?;
        for (key, v) in params.keyed() {
            check_real(key, v)?;
        }
        let phase_rad = reduced_phase(p.phase_rad)?;
        let w = std::f64::consts::TAU * p.frequency_hz;
        let excitation = Excitation {
            amplitude: p.m2 * p.r * w * w,
            frequency_hz: p.frequency_hz,
            phase_rad,
            waveform: Waveform::Harmonic,
        };
        let frame = Frame::new(&frame::Build {
            m1: p.m1,
            m2: p.m2,
            wheel_mass: params.wheel_mass_kg,
            wheel_radius: params.wheel_radius_m,
            wheelbase: params.wheelbase_m,
            exciter_height: params.exciter_height_m,
            frame_inertia: params.pitch_inertia_kg_m2,
            friction: params.friction,
        });
        // The summary's ground: the closed-form load of the whole body, and flight.
        let body = Body {
            mass: frame.mass,
            carried_mass: frame.mass,
            lift_n: excitation.amplitude,
            omega: w,
            phase: phase_rad,
            dim: NAMES.len(),
            resistance_n: 0.0,
            damping_n_s_m: 0.0,
            graze_speed: p.graze_speed,
        };
        let ground = Ground::new(&GroundParams { flight: true, ..p.ground }, body)?;
        let alpha = p.ground.incline_deg.to_radians();
        let level = frame.pose(0.0);
        let still = Box::new(std::array::from_fn(|m| {
            let mode = PlanarMode::of_index(m);
            (mode.valid() && mode.contacts() == 2).then(|| Constraints::of(&frame, &level, mode, 0.0).still())
        }));
        Ok(PlanarRobot {
            params,
            frame,
            ground,
            excitation,
            rotor: Unbalance { m2: p.m2, r: p.r },
            gs: p.ground.g * alpha.sin(),
            gc: p.ground.g * alpha.cos(),
            level,
            still,
        })
    }

    /// The applied generalized force `Q` at the rotor's angle `turn` in `pose`.
    fn applied(&self, turn: &Turn, pose: &Pose) -> [f64; 5] {
        let f = self.rotor.bearing_force(turn);
        let (m, d) = (self.frame.mass, pose.exciter);
        [f[0] - m * self.gs, f[1] - m * self.gc, d[0] * f[1] - d[1] * f[0], 0.0, 0.0]
    }

    /// The pose, and the motion and reactions in `mode` at `(t, y)`. On both axles the body is
    /// level and its rows stand still, and the mode's response to the applied force is the one
    /// computed at the start.
    fn solve(&self, mode: PlanarMode, t: f64, y: &[f64]) -> (Pose, Solution) {
        let turn = Turn::at(&self.excitation, t);
        if let Some(still) = &self.still[mode.index()] {
            return (self.level, still.apply(&self.applied(&turn, &self.level)));
        }
        let pose = self.frame.pose(y[4]);
        let q = self.applied(&turn, &pose);
        if active_rows(mode) {
            let rows = Constraints::of(&self.frame, &pose, mode, y[5]);
            (pose, rows.accelerate(&q))
        } else {
            (pose, Solution::free(self.frame.inverse_mass(), &q))
        }
    }

    /// The rate of the clutch torque of the body held on both axles (`mode`), N m/s: the rows
    /// stand still, so the torque follows the rate of the bearing force alone.
    fn held_torque_rate(&self, mode: PlanarMode, t: f64) -> f64 {
        let turn = Turn::at(&self.excitation, t);
        let f = self.rotor.bearing_force(&turn);
        let df = [-turn.w * f[1], turn.w * f[0]];
        let d = self.level.exciter;
        let q = [df[0], df[1], d[0] * df[1] - d[1] * df[0], 0.0, 0.0];
        let still = self.still[mode.index()].as_ref().expect("a held mode is on both axles");
        still.apply(&q).multiplier(Row::Clutch(0))
    }

    /// The speed of wheel `i`'s rim over the floor, m/s.
    fn rim_speed(&self, pose: &Pose, i: usize, u: &[f64; 5]) -> f64 {
        rolling_row(&self.frame, pose, i).iter().zip(u).map(|(a, b)| a * b).sum()
    }
}

/// Whether `mode` has constraint rows: a wheel on the floor or a clutch locked.
fn active_rows(mode: PlanarMode) -> bool {
    mode.wheels.iter().any(|w| w.on_floor() || w.locked)
}

/// The generalized velocities of the state `y`.
fn velocities(y: &[f64]) -> [f64; 5] {
    U.map(|k| y[k])
}

fn set_velocities(y: &mut [f64], u: &[f64; 5]) {
    for (k, v) in U.iter().zip(u) {
        y[*k] = *v;
    }
}

impl HybridSystem for PlanarRobot {
    type Mode = PlanarMode;

    fn dim(&self) -> usize {
        NAMES.len()
    }

    fn state_names(&self) -> &'static [&'static str] {
        &NAMES
    }

    fn rhs(&self, mode: &PlanarMode, t: f64, y: &[f64], dy: &mut [f64]) {
        let (_, sol) = self.solve(*mode, t, y);
        (dy[0], dy[2], dy[4]) = (y[1], y[3], y[5]);
        set_velocities(dy, &sol.du);
    }

    fn guards(&self, mode: &PlanarMode) -> &'static [Guard] {
        mode.guards()
    }

    fn guard_values(&self, mode: &PlanarMode, t: f64, y: &[f64], out: &mut [f64]) {
        let (pose, sol) = self.solve(*mode, t, y);
        let u = velocities(y);
        let (rw, mu) = (self.frame.wheel_radius, self.frame.friction);
        for (value, surface) in out.iter_mut().zip(mode.surfaces()) {
            *value = match *surface {
                // A load accepted within CONSISTENT of zero at the last event is still seen
                // to fall through its guard.
                Surface::Load(i) => sol.multiplier(Row::Normal(i)) + CONSISTENT,
                Surface::Grip(i, s) => {
                    mu * sol.multiplier(Row::Normal(i)) + f64::from(s) * sol.multiplier(Row::Rolling(i))
                }
                Surface::HeldGrip(s) => {
                    let (n, t) = self.held_forces(&sol);
                    mu * n + f64::from(s) * t
                }
                Surface::Slide(i) => match mode.wheels[i].contact {
                    Contact::Slip(s) => f64::from(s) * self.rim_speed(&pose, i, &u) + TOUCH,
                    _ => unreachable!("a slip guard of a wheel that does not slip"),
                },
                Surface::Height(i) => self.frame.clearance(&pose, i, y[2]) + TOUCH,
                Surface::Lowest(i) => point_velocity(pose.axles[i], &u)[1],
                Surface::Speed(i) => rw * (u[3 + i] + u[2]) + TOUCH,
                Surface::SpeedMin(i) => rw * (sol.du[3 + i] + sol.du[2]),
                Surface::Torque(i) => sol.multiplier(Row::Clutch(i)),
                Surface::HeldMin => self.held_torque_rate(*mode, t),
            };
        }
    }

    fn jump(&self, mode: &PlanarMode, index: usize, t: f64, y: &mut [f64]) -> Jump<PlanarMode> {
        let mode = *mode;
        let surfaces = mode.surfaces();
        let mut g = [0.0; 10];
        self.guard_values(&mode, t, y, &mut g[..surfaces.len()]);
        // The value of the guard watching `s` (the same wheel's other surface).
        let value = |s: Surface| surfaces.iter().position(|x| *x == s).map_or(0.0, |k| g[k]);
        let jump = match surfaces[index] {
            Surface::Load(i) => self.lift(mode, i, t, y),
            Surface::Grip(i, s) => self.slip(mode, &[i], s, t, y),
            Surface::HeldGrip(s) => self.slip(mode, &[0, 1], s, t, y),
            Surface::Slide(i) => self.stop(mode, i, t, y),
            Surface::Height(i) if value(Surface::Lowest(i)) < 0.0 => self.land(mode, i, t, y),
            Surface::Lowest(i) if value(Surface::Height(i)) < 0.0 => self.land(mode, i, t, y),
            Surface::Speed(i) => self.lock(mode, i, t, y),
            Surface::SpeedMin(i) if value(Surface::Speed(i)) < 0.0 => self.lock(mode, i, t, y),
            Surface::Torque(i) => self.release(mode, i, t, y),
            Surface::HeldMin if value(Surface::Torque(0)) < 0.0 => self.release(mode, 0, t, y),
            _ => Jump { mode, kind: None },
        };
        self.place(jump.mode, y);
        jump
    }

    /// Wheels at the floor and not rising stand on it (rolling where their rims are at rest),
    /// slow clutches may lock: the consistent mode among those.
    fn initial_mode(&self, t: f64, y: &[f64]) -> PlanarMode {
        self.start(t, y)
    }

    fn max_step(&self) -> f64 {
        0.25 * self.excitation.period()
    }

    fn linear_in_modes(&self) -> Result<f64, String> {
        Err(format!("{} = planar (the frame's pitch makes it nonlinear within its modes)", BODY.path))
    }
}

impl Robot for PlanarRobot {
    const KIND: &'static str = super::SPEC.kind;

    /// Both axles' wheels on or above the floor: clearance `h_i >= 0` at the pitch given.
    fn check_start(&self, _t: f64, y: &[f64]) -> Result<(), StateFlaw> {
        let pose = self.frame.pose(y[4]);
        let lowest = (0..2).map(|i| self.frame.clearance(&pose, i, y[2])).fold(f64::INFINITY, f64::min);
        if lowest >= 0.0 {
            return Ok(());
        }
        Err(StateFlaw {
            index: 2,
            expected: format!(
                "a height at which both axles' wheels are on or above the floor at pitch {} rad \
                 (the lower is {} m below it)",
                y[4], -lowest
            ),
        })
    }

    /// The body's kinetic and gravitational energy with the rotor's terms at its axle.
    fn stored_energy(&self, t: f64, y: &[f64]) -> Stored {
        let turn = Turn::at(&self.excitation, t);
        let u = velocities(y);
        let v_axle = point_velocity(self.frame.pose(y[4]).exciter, &u);
        let m = self.frame.mass;
        Stored {
            kinetic: self.rotor.kinetic(&turn, self.frame.kinetic(&u), v_axle),
            elastic: 0.0,
            magnetic: 0.0,
            gravitational: self.rotor.gravitational(
                &turn,
                m * (self.gs * y[0] + self.gc * y[2]),
                self.gs,
                self.gc,
            ),
        }
    }

    /// The shaft power `tau w` for the rotor axle's acceleration, and the slipping wheels'
    /// friction `mu N_i |t_i u|`.
    fn power(&self, mode: &PlanarMode, t: f64, y: &[f64]) -> Power {
        let turn = Turn::at(&self.excitation, t);
        let (pose, sol) = self.solve(*mode, t, y);
        let u = velocities(y);
        let a_axle = point_acceleration(pose.exciter, &u, &sol.du);
        let mut out =
            Power { input: self.rotor.torque(&turn, a_axle, self.gs, self.gc) * turn.w, ..Power::default() };
        for i in (0..2).filter(|&i| matches!(mode.wheels[i].contact, Contact::Slip(_))) {
            let slip = self.rim_speed(&pose, i, &u).abs();
            out.add(Loss::Friction, self.frame.friction * sol.multiplier(Row::Normal(i)) * slip);
        }
        out
    }

    /// The drive's work through a jump of the rotor axle's velocity.
    fn impulsive_work(&self, t: f64, before: &[f64], after: &[f64]) -> f64 {
        let d = self.frame.pose(before[4]).exciter;
        let (b, a) = (point_velocity(d, &velocities(before)), point_velocity(d, &velocities(after)));
        self.rotor.impulsive_work(&Turn::at(&self.excitation, t), [a[0] - b[0], a[1] - b[1]])
    }

    fn title(&self) -> String {
        format!("Centrifugal robot (planar body), f = {} Hz", self.params.centrifugal.frequency_hz)
    }

    fn parameters(&self) -> Vec<(&'static str, Option<Value>)> {
        let (p, q) = (&self.params.centrifugal, &self.params);
        let real = |name, v| (name, Some(Value::Real(v)));
        let mut out = vec![
            ("body", Some(Value::Word("planar"))),
            real("m1_kg", p.m1),
            real("m2_kg", p.m2),
            real("r_m", p.r),
            real("frequency_hz", p.frequency_hz),
            real("phase_rad", p.phase_rad),
            real("wheel_radius_m", q.wheel_radius_m),
            real("wheel_mass_kg", q.wheel_mass_kg),
            real("wheelbase_m", q.wheelbase_m),
            real("exciter_height_m", q.exciter_height_m),
            real("frame_pitch_inertia_kg_m2", q.pitch_inertia_kg_m2),
            real("friction", q.friction),
            real("total_mass_kg", self.frame.mass),
            real("pitch_inertia_about_centre_of_mass_kg_m2", self.frame.inertia),
            real("force_amplitude_n", self.excitation.amplitude),
            ("waveform", Some(Value::Word("harmonic"))),
        ];
        out.extend(GroundParams { flight: true, ..p.ground }.parameters());
        out
    }

    fn excitation(&self) -> &Excitation {
        &self.excitation
    }

    fn rest_state(&self) -> Vec<f64> {
        vec![0.0; NAMES.len()]
    }

    fn ground(&self) -> &Ground {
        &self.ground
    }

    fn relative_names(&self) -> &'static [&'static str] {
        &NAMES[1..]
    }

    fn relative_state(&self, y: &[f64]) -> Vec<f64> {
        y[1..].to_vec()
    }
}
