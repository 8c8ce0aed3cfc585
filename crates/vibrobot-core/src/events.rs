//! The kinds of switching events, and the classes the studies count them by.
//!
//! A model's jump map names what happened with an [`EventKind`]; the event log, the counts of
//! `summary.json` and `events.csv` use its [`EventKind::name`]. Studies report events per
//! period by [`EventClass`] (locks, grazes, impacts), so a new kind in an existing class is
//! counted with no change elsewhere.

/// What an event means for the motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum EventClass {
    /// The body comes to rest against the ground (a clutch locks, dry friction sticks).
    Lock,
    /// The body leaves rest.
    Release,
    /// A touch of the constraint that does not stick.
    Graze,
    /// An impact begins.
    Impact,
    /// Anything else (contacts ending, clamps, events of systems outside the registry).
    Other,
    /// The state left the region where the model's equations hold: the run stops with
    /// [`crate::driver::SimError::Fault`].
    Fault,
}

/// A kind of switching event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum EventKind {
    /// The clutch locks: the body stops with `v1 := 0`.
    ClutchLock,
    /// The locked clutch lets go.
    ClutchRelease,
    /// The speed touches zero without sticking.
    ClutchGraze,
    /// The end of the instant a graze holds the body.
    ClutchGrazeEnd,
    /// The plunger reaches the buffer.
    ContactClose,
    /// The plunger leaves the buffer.
    ContactOpen,
    /// The damped buffer's force reaches zero before the gap reopens (it cannot pull).
    ContactClamp,
    /// The damped buffer pushes again.
    ContactUnclamp,
    /// The coil current reaches zero and the freewheeling diode blocks it (coil-driven solenoid).
    CoilIdle,
    /// The coil voltage turns positive again and the current flows.
    CoilConduct,
    /// The coil's magnetic gap reaches zero (a fault: the model has no end stop there).
    MagneticGapClosed,
    /// Dry friction holds the body: it comes to rest inside the static band.
    Stick,
    /// The body leaves rest forward (the band's upper edge was crossed).
    SlipForward,
    /// The body leaves rest backward (the band's lower edge was crossed).
    SlipBackward,
    /// The sliding body stops outside the static band on the other side and reverses.
    SlipReverse,
    /// The normal load falls through zero: the body leaves (or, kept down, would leave) the floor.
    LiftOff,
    /// The flying body lands (plastically).
    Landing,
    /// An event of a hybrid system outside the registry (tests, users' own systems).
    Other(&'static str),
}

impl EventKind {
    /// The name in the event log, `events.csv` and `summary.json`.
    pub fn name(&self) -> &'static str {
        match self {
            EventKind::ClutchLock => "clutch_lock",
            EventKind::ClutchRelease => "clutch_release",
            EventKind::ClutchGraze => "clutch_graze",
            EventKind::ClutchGrazeEnd => "clutch_graze_end",
            EventKind::ContactClose => "contact_close",
            EventKind::ContactOpen => "contact_open",
            EventKind::ContactClamp => "contact_clamp",
            EventKind::ContactUnclamp => "contact_unclamp",
            EventKind::CoilIdle => "coil_idle",
            EventKind::CoilConduct => "coil_conduct",
            EventKind::MagneticGapClosed => "magnetic_gap_closed",
            EventKind::Stick => "stick",
            EventKind::SlipForward => "slip_forward",
            EventKind::SlipBackward => "slip_backward",
            EventKind::SlipReverse => "slip_reverse",
            EventKind::LiftOff => "lift_off",
            EventKind::Landing => "landing",
            EventKind::Other(name) => name,
        }
    }

    pub fn class(&self) -> EventClass {
        match self {
            EventKind::ClutchLock | EventKind::Stick => EventClass::Lock,
            EventKind::ClutchRelease | EventKind::SlipForward | EventKind::SlipBackward => {
                EventClass::Release
            }
            EventKind::ClutchGraze => EventClass::Graze,
            EventKind::ContactClose | EventKind::Landing => EventClass::Impact,
            EventKind::ClutchGrazeEnd
            | EventKind::SlipReverse
            | EventKind::LiftOff
            | EventKind::ContactOpen
            | EventKind::ContactClamp
            | EventKind::ContactUnclamp
            | EventKind::CoilIdle
            | EventKind::CoilConduct
            | EventKind::Other(_) => EventClass::Other,
            EventKind::MagneticGapClosed => EventClass::Fault,
        }
    }

    /// What a [`EventClass::Fault`] means and the way out, for its error message.
    pub fn fault_text(&self) -> &'static str {
        match self {
            EventKind::MagneticGapClosed => {
                "the coil's magnetic gap reached zero (the plunger hit the pole piece, where the coil \
                 model has no end stop): lower coil.voltage_v or the duty, or raise coil.gap0_m or robot.k1"
            }
            _ => self.name(),
        }
    }
}

impl std::fmt::Display for EventKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
