//! Labels of switching events, and the classes the studies count them by.
//!
//! A model's jump map names what happened with an [`EventKind`]: a name (the event log,
//! `events.csv` and the counts of `summary.json` use it) and an [`EventClass`]. The engine
//! knows no kind: each ground law and model declares its own as constants beside its guards
//! (`ground::clutch::LOCK`, `models::solenoid::CONTACT_CLOSE`, ...). Studies report events per
//! period by class (locks, grazes, impacts), so a new kind in an existing class is counted
//! with no change elsewhere.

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
    /// [`crate::error::SimError::Model`].
    Fault,
}

/// A kind of switching event: its name and its class (and, for a fault, what it means).
/// Ordered and compared by name first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct EventKind {
    name: &'static str,
    class: EventClass,
    fault: &'static str,
}

impl EventKind {
    /// The kind `name` of class `class`.
    pub const fn new(name: &'static str, class: EventClass) -> EventKind {
        EventKind { name, class, fault: "" }
    }

    /// A fault `name`: the run stops there, with `text` (what happened and the way out) in its
    /// error message.
    pub const fn fault(name: &'static str, text: &'static str) -> EventKind {
        EventKind { name, class: EventClass::Fault, fault: text }
    }

    /// A kind of class [`EventClass::Other`], for hybrid systems outside the registry.
    pub const fn other(name: &'static str) -> EventKind {
        EventKind::new(name, EventClass::Other)
    }

    /// The name in the event log, `events.csv` and `summary.json`.
    pub fn name(&self) -> &'static str {
        self.name
    }

    /// The class the studies count the kind by.
    pub fn class(&self) -> EventClass {
        self.class
    }

    /// What a fault means and the way out, for its error message (the name for other kinds).
    pub fn fault_text(&self) -> &'static str {
        if self.fault.is_empty() {
            self.name
        } else {
            self.fault
        }
    }
}

impl std::fmt::Display for EventKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name)
    }
}
