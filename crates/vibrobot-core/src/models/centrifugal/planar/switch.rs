//! How the planar body changes mode at an event (the rules are in the module documentation of
//! [`super`]): the consistent mode, found by trying the candidate modes nearest the event's
//! own change first; the plastic impulses of a landing, a lock and a grip; the event each
//! change is named by.

use super::dynamics::{rolling_row, Constraints, Row, Solution};
use super::frame::{point_acceleration, point_velocity, Pose};
use super::modes::{Contact, PlanarMode, Wheel, COUNT, WHEEL_GRIP, WHEEL_LIFT_OFF, WHEEL_SLIP};
use super::{set_velocities, velocities, PlanarRobot};
use crate::events::EventKind;
use crate::ground::clutch::{GRAZE, LOCK, RELEASE};
use crate::ground::{LANDING, LIFT_OFF, WHEEL_LANDING, WHEEL_TOUCH};
use crate::hybrid::Jump;

/// A rim slower than this over the floor (m/s) rolls; a clutch slower than this (m/s at the
/// rim) may lock; a wheel within this of the floor (m), not rising faster than this (m/s),
/// stands on it. Used where a state's mode is decided from the state alone (a start), for
/// the slip of a wheel whose rolling has just been projected to round-off, and as the depth
/// at which a wheel off the floor lands (so that one that has just left it, at a clearance of
/// round-off, is seen to land).
pub const TOUCH: f64 = 1e-9;

/// The elements a change may reach, as bits: contact `i` is bit `2 i`, clutch `i` bit `2 i + 1`.
pub const fn contact_bit(i: usize) -> u8 {
    1 << (2 * i)
}

pub const fn clutch_bit(i: usize) -> u8 {
    1 << (2 * i + 1)
}

/// The active elements of `mode`: its wheels on the floor and its locked clutches.
pub fn active(mode: PlanarMode) -> u8 {
    (0..2).fold(0, |bits, i| {
        let w = mode.wheels[i];
        bits | if w.on_floor() { contact_bit(i) } else { 0 } | if w.locked { clutch_bit(i) } else { 0 }
    })
}

/// The positive part of `-x`: how far `x >= 0` is violated.
fn short(x: f64) -> f64 {
    (-x).max(0.0)
}

/// A candidate this close to consistent is (N, m/s^2, rad/s^2, N s): at the state an event has
/// just crossed to, both sides of the surface are consistent but for round-off.
pub const CONSISTENT: f64 = 1e-8;

/// The valid mode that keeps `mode`'s elements outside `open` and has the least `violation`:
/// the first within [`CONSISTENT`] of none, trying those nearest `proposal` (fewest wheels'
/// contacts and clutches changed) first, so that at an event's surface the event's change wins.
fn pick(
    mode: PlanarMode,
    proposal: PlanarMode,
    open: u8,
    violation: impl Fn(PlanarMode) -> f64,
) -> PlanarMode {
    let keeps = |m: PlanarMode| {
        (0..2).all(|i| {
            let (a, b) = (m.wheels[i], mode.wheels[i]);
            (open & contact_bit(i) != 0 || a.contact == b.contact)
                && (open & clutch_bit(i) != 0 || a.locked == b.locked)
        })
    };
    let distance = |m: PlanarMode| -> usize {
        let differ =
            |a: Wheel, b: Wheel| usize::from(a.contact != b.contact) + usize::from(a.locked != b.locked);
        differ(m.wheels[0], proposal.wheels[0]) + differ(m.wheels[1], proposal.wheels[1])
    };
    let mut best = (f64::INFINITY, proposal);
    for d in 0..=4 {
        let candidates = (0..COUNT).map(PlanarMode::of_index);
        for m in candidates.filter(|m| m.valid() && keeps(*m) && distance(*m) == d) {
            let v = violation(m);
            if v <= CONSISTENT {
                return m;
            }
            if v < best.0 {
                best = (v, m);
            }
        }
    }
    best.1
}

/// The jump from `before` to `after`, named by the change of its contacts (the body or one
/// wheel leaving the floor or landing), else by `own`.
fn named(before: PlanarMode, after: PlanarMode, own: Option<EventKind>) -> Jump<PlanarMode> {
    let kind = match (before.contacts(), after.contacts()) {
        (b, 0) if b > 0 => Some(LIFT_OFF),
        (0, a) if a > 0 => Some(LANDING),
        (b, a) if a < b => Some(WHEEL_LIFT_OFF),
        (b, a) if a > b => Some(WHEEL_LANDING),
        _ => own,
    };
    Jump { mode: after, kind }
}

impl PlanarRobot {
    /// The rim speed `t_i u` of wheel `i` over the floor and its rate, m/s and m/s^2.
    fn rim(&self, pose: &Pose, i: usize, u: &[f64; 5], du: &[f64; 5]) -> (f64, f64) {
        let t = rolling_row(&self.frame, pose, i);
        let dot = |v: &[f64; 5]| t.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
        (dot(u), dot(du) - u[2] * u[2] * pose.axles[i][0])
    }

    /// How far `m` is from consistent at `(t, y)` with the motion `sol`, for the elements
    /// `open` (0: consistent): on the floor `N_i >= 0`, rolling within the friction cone
    /// (`|T_i| <= mu N_i`, for a held body on its two wheels together) at rest on the floor,
    /// slipping in the sense of the rim's motion (or of its rate, from rest); off it `h_i'' >= 0`;
    /// a locked clutch at rest relative to the frame with `K_i >= 0`, a free one at rest
    /// `omega_i' + Omega' >= 0` (one that overruns, turning forward relative to the frame, is
    /// free whatever its rate).
    fn violation(&self, m: PlanarMode, open: u8, pose: &Pose, y: &[f64], sol: &Solution) -> f64 {
        let u = velocities(y);
        let mu = self.frame.friction;
        let mut bad = 0.0;
        for i in 0..2 {
            if open & contact_bit(i) != 0 {
                let n = sol.multiplier(Row::Normal(i));
                let (speed, rate) = self.rim(pose, i, &u, &sol.du);
                bad += match m.wheels[i].contact {
                    Contact::Air => short(point_acceleration(pose.axles[i], &u, &sol.du)[1]),
                    Contact::Roll if speed.abs() > TOUCH => f64::INFINITY,
                    Contact::Roll if m.held() => short(n),
                    Contact::Roll => short(n) + short(mu * n - sol.multiplier(Row::Rolling(i)).abs()),
                    Contact::Slip(s) => {
                        let s = f64::from(s);
                        match s * speed {
                            v if v < -TOUCH => f64::INFINITY,
                            v if v <= TOUCH => short(n) + short(s * rate),
                            _ => short(n),
                        }
                    }
                };
            }
            if open & clutch_bit(i) != 0 {
                let turning = self.frame.wheel_radius * (u[3 + i] + u[2]) > TOUCH;
                bad += if m.wheels[i].locked && turning {
                    // An overrunning clutch locks only once its wheel has stopped turning
                    // forward relative to the frame (the plastic impulse of a lock has done so).
                    f64::INFINITY
                } else if m.clutch_row(i) {
                    short(sol.multiplier(Row::Clutch(i)))
                } else if m.wheels[i].locked || turning {
                    // Held on both axles the rear clutch has no row of its own; a free clutch
                    // that overruns has no condition on its rate.
                    0.0
                } else {
                    short(sol.du[3 + i] + sol.du[2])
                };
            }
        }
        if m.held() && open & (contact_bit(0) | contact_bit(1)) != 0 {
            let (n, t) = self.held_forces(sol);
            bad += short(mu * n - t.abs());
        }
        bad
    }

    /// The held body's total normal load and tangential force on its wheels, N.
    pub(super) fn held_forces(&self, sol: &Solution) -> (f64, f64) {
        let sum = |row: fn(usize) -> Row| sol.multiplier(row(0)) + sol.multiplier(row(1));
        (sum(Row::Normal), sum(Row::Rolling))
    }

    /// The consistent mode at `(t, y)` among those that keep `mode`'s elements outside `open`,
    /// nearest `proposal` first; each candidate is judged with its wheels on the floor placed
    /// on it ([`PlanarRobot::place`], which the jump then applies to the state).
    fn settle(&self, mode: PlanarMode, proposal: PlanarMode, open: u8, t: f64, y: &[f64]) -> PlanarMode {
        pick(mode, proposal, open, |m| {
            let mut placed = [0.0; 8];
            placed.copy_from_slice(y);
            self.place(m, &mut placed);
            let (pose, sol) = self.solve(m, t, &placed);
            self.violation(m, open, &pose, &placed, &sol)
        })
    }

    /// Brings the velocities onto the rows of `mode` by their plastic impulses (a lock, a grip,
    /// or only the drift of the integration).
    fn project(&self, mode: PlanarMode, y: &mut [f64]) {
        let pose = self.frame.pose(y[4]);
        let rows = Constraints::of(&self.frame, &pose, mode, y[5]);
        set_velocities(y, &rows.impulse(&velocities(y)).du);
    }

    /// Puts a body of `mode` with both wheels on the floor exactly on it, level: `y = theta =
    /// 0`, undoing the drift of the integration (on one wheel the drift, of the order of the
    /// tolerance, stays below the landing depth [`TOUCH`]).
    pub(super) fn place(&self, mode: PlanarMode, y: &mut [f64]) {
        if mode.contacts() == 2 {
            (y[2], y[4]) = (0.0, 0.0);
        }
    }

    /// The consistent mode at a start `(t, y)`: wheels within [`TOUCH`] of the floor and not
    /// rising stand on it (rolling where their rims are at rest), clutches slower than
    /// [`TOUCH`] may lock.
    pub(super) fn start(&self, t: f64, y: &[f64]) -> PlanarMode {
        let pose = self.frame.pose(y[4]);
        let u = velocities(y);
        let mut mode = PlanarMode { wheels: [Wheel { contact: Contact::Air, locked: false }; 2] };
        let mut open = 0;
        for i in 0..2 {
            let h = self.frame.clearance(&pose, i, y[2]);
            if h <= TOUCH && point_velocity(pose.axles[i], &u)[1] <= TOUCH {
                let speed = self.rim(&pose, i, &u, &[0.0; 5]).0;
                mode.wheels[i].contact =
                    if speed.abs() <= TOUCH { Contact::Roll } else { Contact::Slip(speed.signum() as i8) };
                open |= contact_bit(i);
            }
            if self.frame.wheel_radius * (u[3 + i] + u[2]) <= TOUCH {
                open |= clutch_bit(i);
            }
        }
        self.settle(mode, mode, open, t, y)
    }

    /// Wheel `i`'s load falls to zero.
    pub(super) fn lift(&self, mode: PlanarMode, i: usize, t: f64, y: &mut [f64]) -> Jump<PlanarMode> {
        self.project(mode, y);
        let mut proposal = mode;
        proposal.wheels[i].contact = Contact::Air;
        named(mode, self.settle(mode, proposal, active(mode), t, y), None)
    }

    /// Rolling wheel `i` (both, for the body held on both axles) reaches the edge of its
    /// friction cone in sense `sense`.
    pub(super) fn slip(
        &self,
        mode: PlanarMode,
        wheels: &[usize],
        sense: i8,
        t: f64,
        y: &mut [f64],
    ) -> Jump<PlanarMode> {
        self.project(mode, y);
        let mut proposal = mode;
        for &i in wheels {
            proposal.wheels[i].contact = Contact::Slip(sense);
        }
        let next = self.settle(mode, proposal, active(mode), t, y);
        named(mode, next, (next != mode).then_some(WHEEL_SLIP))
    }

    /// Slipping wheel `i`'s rim comes to rest: it grips (the plastic impulse of its rolling
    /// row) or slips on the other way.
    pub(super) fn stop(&self, mode: PlanarMode, i: usize, t: f64, y: &mut [f64]) -> Jump<PlanarMode> {
        let mut proposal = mode;
        proposal.wheels[i].contact = Contact::Roll;
        let mut open = active(mode);
        if proposal.rolls_on_both() {
            proposal.wheels[i].locked = mode.wheels[1 - i].locked;
            open |= clutch_bit(0) | clutch_bit(1);
        }
        self.project(proposal, y);
        let next = self.settle(mode, proposal, open, t, y);
        if next != proposal {
            // Onto the rows of the mode it settles on (a grip that leaves the body held on both
            // axles stops it).
            self.project(next, y);
        }
        let own = if next.wheels[i].rolls() { WHEEL_GRIP } else { WHEEL_SLIP };
        named(mode, next, Some(own))
    }

    /// Clutch `i` reaches zero speed: its plastic impulse, then locked or (a graze) free.
    pub(super) fn lock(&self, mode: PlanarMode, i: usize, t: f64, y: &mut [f64]) -> Jump<PlanarMode> {
        let (proposal, open) = toggle_clutch(mode, i, true);
        self.project(proposal, y);
        let next = self.settle(mode, proposal, open, t, y);
        named(mode, next, Some(if next.wheels[i].locked { LOCK } else { GRAZE }))
    }

    /// Clutch `i`'s torque falls to zero.
    pub(super) fn release(&self, mode: PlanarMode, i: usize, t: f64, y: &mut [f64]) -> Jump<PlanarMode> {
        self.project(mode, y);
        let (proposal, open) = toggle_clutch(mode, i, false);
        let next = self.settle(mode, proposal, open, t, y);
        named(mode, next, (!next.wheels[i].locked).then_some(RELEASE))
    }

    /// A landing of wheel `i`: the plastic impact (written into `y`), then the consistent mode.
    pub(super) fn land(&self, mode: PlanarMode, i: usize, t: f64, y: &mut [f64]) -> Jump<PlanarMode> {
        let j = 1 - i;
        let mut open = contact_bit(i) | clutch_bit(0) | clutch_bit(1);
        if mode.wheels[j].on_floor() {
            open |= contact_bit(j);
        }
        let mut proposal = mode;
        proposal.wheels[i].contact = Contact::Roll;
        if proposal.rolls_on_both() {
            proposal.wheels[i].locked = proposal.wheels[j].locked;
        }
        let pose = self.frame.pose(y[4]);
        let (u, mu) = (velocities(y), self.frame.friction);
        let impact = |m: PlanarMode| Constraints::of(&self.frame, &pose, m, y[5]).impulse(&u);
        let hit = pick(mode, proposal, open, |m| {
            if !m.wheels[i].on_floor() {
                return f64::INFINITY;
            }
            let s = impact(m);
            let mut bad = 0.0;
            for k in 0..2 {
                if open & contact_bit(k) != 0 {
                    let n = s.multiplier(Row::Normal(k));
                    bad += match m.wheels[k].contact {
                        Contact::Air => short(point_velocity(pose.axles[k], &s.du)[1]),
                        Contact::Roll if m.held() => short(n),
                        Contact::Roll => short(n) + short(mu * n - s.multiplier(Row::Rolling(k)).abs()),
                        Contact::Slip(sense) => {
                            short(n) + short(f64::from(sense) * self.rim(&pose, k, &s.du, &[0.0; 5]).0)
                        }
                    };
                }
                bad += if m.clutch_row(k) {
                    short(s.multiplier(Row::Clutch(k)))
                } else if m.wheels[k].locked {
                    0.0
                } else {
                    short(s.du[3 + k] + s.du[2])
                };
            }
            if m.held() {
                let (n, t) = self.held_forces(&s);
                bad += short(mu * n - t.abs());
            }
            bad
        });
        set_velocities(y, &impact(hit).du);
        // On the floor from the depth `TOUCH` it was found at, so that if it leaves again at
        // once its landing guard starts at `TOUCH`, not at zero.
        y[2] -= self.frame.clearance(&pose, i, y[2]);
        let next = self.settle(hit, hit, active(hit), t, y);
        // A touch-down from flight that leaves no wheel on the floor only stopped the fall.
        named(mode, next, Some(if mode.contacts() > 0 { WHEEL_LANDING } else { WHEEL_TOUCH }))
    }
}

/// `mode` with clutch `i` locked or free (both, for two rolling wheels), and the elements that
/// may change: the active ones and that clutch.
fn toggle_clutch(mode: PlanarMode, i: usize, locked: bool) -> (PlanarMode, u8) {
    let mut proposal = mode;
    let mut open = active(mode) | clutch_bit(i);
    proposal.wheels[i].locked = locked;
    if mode.rolls_on_both() {
        proposal.wheels[1 - i].locked = locked;
        open |= clutch_bit(1 - i);
    }
    (proposal, open)
}
