//! The planar body's modes (each wheel rolling, slipping or off the floor, its clutch free or
//! locked), the guards of each mode with the surface each one watches, and the event kinds of
//! the body's wheels.

use crate::events::{EventClass, EventKind};
use crate::hybrid::{Direction, Guard};

/// One wheel leaves the floor while the other stays on it.
pub const WHEEL_LIFT_OFF: EventKind = EventKind::new("wheel_lift_off", EventClass::Other);
/// A rolling wheel starts to slip on the floor (or a slip reverses).
pub const WHEEL_SLIP: EventKind = EventKind::new("wheel_slip", EventClass::Other);
/// A slipping wheel grips the floor again.
pub const WHEEL_GRIP: EventKind = EventKind::new("wheel_grip", EventClass::Other);

/// The way a wheel's rim slides over the floor: forward (`+1`) or backward (`-1`).
pub type Sense = i8;

/// A wheel's contact with the floor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contact {
    /// Off the floor.
    Air,
    /// On the floor, rolling without slip.
    Roll,
    /// On the floor, its rim sliding in the sense given (dry friction `mu N` against it).
    Slip(Sense),
}

/// The state of one axle's wheels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Wheel {
    /// How it touches the floor.
    pub contact: Contact,
    /// The clutch locked: the wheel turns with the frame.
    pub locked: bool,
}

impl Wheel {
    /// The wheel of code `code` (`0..8`): contact `code / 2` (air, roll, slip forward, slip
    /// backward), locked if odd.
    const fn of_code(code: usize) -> Wheel {
        let contact = match code / 2 {
            0 => Contact::Air,
            1 => Contact::Roll,
            2 => Contact::Slip(1),
            _ => Contact::Slip(-1),
        };
        Wheel { contact, locked: code % 2 == 1 }
    }

    const fn code(self) -> usize {
        let contact = match self.contact {
            Contact::Air => 0,
            Contact::Roll => 1,
            Contact::Slip(s) if s > 0 => 2,
            Contact::Slip(_) => 3,
        };
        2 * contact + self.locked as usize
    }

    /// Whether it is on the floor (rolling or slipping).
    pub const fn on_floor(self) -> bool {
        !matches!(self.contact, Contact::Air)
    }

    /// Whether it rolls on the floor without slip.
    pub const fn rolls(self) -> bool {
        matches!(self.contact, Contact::Roll)
    }
}

/// The planar body's mode: its front and rear wheels. On both axles the frame cannot pitch, so
/// two rolling wheels turn alike and their clutches lock and release together.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlanarMode {
    /// The front and the rear wheels.
    pub wheels: [Wheel; 2],
}

/// Number of modes ([`PlanarMode::index`] runs over `0..COUNT`).
pub const COUNT: usize = 64;

impl PlanarMode {
    /// The mode of index `index`.
    pub const fn of_index(index: usize) -> PlanarMode {
        PlanarMode { wheels: [Wheel::of_code(index % 8), Wheel::of_code(index / 8)] }
    }

    /// The front wheel's code plus 8 times the rear's.
    pub const fn index(self) -> usize {
        self.wheels[0].code() + 8 * self.wheels[1].code()
    }

    /// Whether both wheels roll on the floor (their clutches then share one row and one guard).
    pub const fn rolls_on_both(self) -> bool {
        self.wheels[0].rolls() && self.wheels[1].rolls()
    }

    /// The body held on both axles: both wheels rolling, the clutches locked.
    pub const fn held(self) -> bool {
        self.rolls_on_both() && self.wheels[0].locked
    }

    /// A mode the body can be in: with both wheels rolling, both clutches locked or both free.
    pub const fn valid(self) -> bool {
        !self.rolls_on_both() || self.wheels[0].locked == self.wheels[1].locked
    }

    /// Whether clutch `i` has a constraint row (held on both axles, only the front one does).
    pub const fn clutch_row(self, i: usize) -> bool {
        self.wheels[i].locked && !(self.rolls_on_both() && i == 1)
    }

    /// Number of wheels on the floor.
    pub fn contacts(self) -> usize {
        self.wheels.iter().filter(|w| w.on_floor()).count()
    }
}

/// What a guard watches, for wheel `i` (the clutch of two rolling wheels is wheel 0's).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Surface {
    /// The normal load `N_i` falling through zero: lift-off.
    Load(usize),
    /// The friction margin `mu N_i + s T_i` falling through zero: the rolling wheel slips in
    /// sense `s`.
    Grip(usize, Sense),
    /// The body held on both axles: `mu (N_f + N_r) + s (T_f + T_r)` falling through zero (the
    /// split of the held body's tangential force between its wheels is not determined).
    HeldGrip(Sense),
    /// The slip speed `s v_slip,i` falling to zero: the wheel grips (or slips the other way).
    Slide(usize),
    /// The clearance `h_i` falling to zero: landing.
    Height(usize),
    /// The clearance's rate rising through zero: its minimum (a landing found between samples).
    Lowest(usize),
    /// The clutch speed `r_w (omega_i + Omega)` falling to zero: the clutch locks.
    Speed(usize),
    /// Its rate rising through zero: its minimum (a touch found between samples).
    SpeedMin(usize),
    /// The clutch torque `K_i` falling through zero: the clutch lets go.
    Torque(usize),
    /// The body held on both axles: the rate of the clutches' torque rising through zero, its
    /// minimum (a release found between samples, where the held body's steps are long).
    HeldMin,
}

const fn down(name: &'static str) -> Guard {
    Guard { name, direction: Direction::Down }
}

const fn up(name: &'static str) -> Guard {
    Guard { name, direction: Direction::Up }
}

const LOAD: [&str; 2] = ["front_load", "rear_load"];
const GRIP_FORWARD: [&str; 2] = ["front_grip_forward", "rear_grip_forward"];
const GRIP_BACKWARD: [&str; 2] = ["front_grip_backward", "rear_grip_backward"];
const SLIDE: [&str; 2] = ["front_slip_speed", "rear_slip_speed"];
const HEIGHT: [&str; 2] = ["front_height", "rear_height"];
const LOWEST: [&str; 2] = ["front_height_rate", "rear_height_rate"];
// The clutch guards of each wheel, and the one pair of two rolling wheels.
const SPEED: [&str; 3] = ["front_clutch_speed", "rear_clutch_speed", "clutch_speed"];
const SPEED_MIN: [&str; 3] = ["front_clutch_speed_rate", "rear_clutch_speed_rate", "clutch_speed_rate"];
const TORQUE: [&str; 3] = ["front_clutch_torque", "rear_clutch_torque", "clutch_torque"];

/// Most guards of a mode.
const MAX: usize = 10;

/// Every mode's guards and the surfaces they watch, by [`PlanarMode::index`].
struct Table {
    guards: [[Guard; MAX]; COUNT],
    surfaces: [[Surface; MAX]; COUNT],
    len: [usize; COUNT],
}

/// Appends `guard`, watching `surface`, to mode `m`'s list.
const fn push(t: &mut Table, m: usize, guard: Guard, surface: Surface) {
    t.guards[m][t.len[m]] = guard;
    t.surfaces[m][t.len[m]] = surface;
    t.len[m] += 1;
}

const fn table() -> Table {
    let mut t = Table {
        guards: [[down(""); MAX]; COUNT],
        surfaces: [[Surface::HeldMin; MAX]; COUNT],
        len: [0; COUNT],
    };
    let mut m = 0;
    while m < COUNT {
        let mode = PlanarMode::of_index(m);
        let mut i = 0;
        while i < 2 {
            match mode.wheels[i].contact {
                Contact::Air => {
                    push(&mut t, m, down(HEIGHT[i]), Surface::Height(i));
                    push(&mut t, m, up(LOWEST[i]), Surface::Lowest(i));
                }
                Contact::Roll => {
                    push(&mut t, m, down(LOAD[i]), Surface::Load(i));
                    if !mode.held() {
                        push(&mut t, m, down(GRIP_FORWARD[i]), Surface::Grip(i, 1));
                        push(&mut t, m, down(GRIP_BACKWARD[i]), Surface::Grip(i, -1));
                    }
                }
                Contact::Slip(_) => {
                    push(&mut t, m, down(LOAD[i]), Surface::Load(i));
                    push(&mut t, m, down(SLIDE[i]), Surface::Slide(i));
                }
            }
            i += 1;
        }
        if mode.held() {
            push(&mut t, m, down("grip_forward"), Surface::HeldGrip(1));
            push(&mut t, m, down("grip_backward"), Surface::HeldGrip(-1));
            push(&mut t, m, down(TORQUE[2]), Surface::Torque(0));
            push(&mut t, m, up("clutch_torque_rate"), Surface::HeldMin);
        } else {
            let mut i = 0;
            while i < 2 {
                let shared = mode.rolls_on_both();
                if !(shared && i == 1) {
                    let name = if shared { 2 } else { i };
                    if mode.wheels[i].locked {
                        push(&mut t, m, down(TORQUE[name]), Surface::Torque(i));
                    } else {
                        push(&mut t, m, down(SPEED[name]), Surface::Speed(i));
                        push(&mut t, m, up(SPEED_MIN[name]), Surface::SpeedMin(i));
                    }
                }
                i += 1;
            }
        }
        m += 1;
    }
    t
}

static TABLE: Table = table();

impl PlanarMode {
    /// The guards of this mode: the contacts' (front, rear), then the clutches'.
    pub fn guards(self) -> &'static [Guard] {
        let m = self.index();
        &TABLE.guards[m][..TABLE.len[m]]
    }

    /// What the guards of this mode watch, in their order.
    pub fn surfaces(self) -> &'static [Surface] {
        let m = self.index();
        &TABLE.surfaces[m][..TABLE.len[m]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_mode_has_its_guards_once_each() {
        for m in 0..COUNT {
            let mode = PlanarMode::of_index(m);
            assert_eq!(mode.index(), m);
            let guards = mode.guards();
            assert_eq!(guards.len(), mode.surfaces().len());
            for (k, g) in guards.iter().enumerate() {
                assert!(guards[..k].iter().all(|o| o.name != g.name), "{mode:?}: {} twice", g.name);
            }
        }
        let rolling = PlanarMode { wheels: [Wheel { contact: Contact::Roll, locked: false }; 2] };
        let names: Vec<&str> = rolling.guards().iter().map(|g| g.name).collect();
        assert_eq!(
            names,
            [
                "front_load",
                "front_grip_forward",
                "front_grip_backward",
                "rear_load",
                "rear_grip_forward",
                "rear_grip_backward",
                "clutch_speed",
                "clutch_speed_rate"
            ]
        );
        let held = PlanarMode { wheels: [Wheel { contact: Contact::Roll, locked: true }; 2] };
        assert_eq!(held.guards().len(), 6);
    }
}
