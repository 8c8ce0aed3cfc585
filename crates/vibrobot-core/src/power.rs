//! The energy terms a model reports at one instant: its stored energies ([`Stored`]), the
//! actuator's power and each dissipation rate ([`Power`], by [`Loss`]), and the losses booked
//! at jumps ([`JumpLoss`]). [`crate::energy`] integrates them over a run; each loss is defined
//! there.

/// A continuous loss.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Loss {
    /// Coulomb rolling resistance `F_r v1` (clutch law, rolling).
    RollingResistance,
    /// Viscous rolling resistance `c_r v1^2`.
    RollingDamping,
    /// Dry friction `mu_k W |v1|` (Coulomb law, slipping).
    Friction,
    /// The plunger damper `c1 d'^2`.
    PlungerDamping,
    /// The buffer's damping (see the module doc).
    BufferDamping,
    /// The coil's `R i^2`.
    CoilResistance,
    /// The motor bearing's `b Omega^2`.
    Bearing,
}

impl Loss {
    /// Every continuous loss, in the order of [`Power::loss`].
    pub const ALL: [Loss; 7] = [
        Loss::RollingResistance,
        Loss::RollingDamping,
        Loss::Friction,
        Loss::PlungerDamping,
        Loss::BufferDamping,
        Loss::CoilResistance,
        Loss::Bearing,
    ];

    /// The name in `summary.json`, J.
    pub fn name(self) -> &'static str {
        match self {
            Loss::RollingResistance => "rolling_resistance_j",
            Loss::RollingDamping => "rolling_damping_j",
            Loss::Friction => "friction_j",
            Loss::PlungerDamping => "plunger_damping_j",
            Loss::BufferDamping => "buffer_damping_j",
            Loss::CoilResistance => "coil_resistance_j",
            Loss::Bearing => "bearing_j",
        }
    }
}

/// A loss booked at jumps of the state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JumpLoss {
    /// Plastic landings (`y' := 0`, and the clutch's `v1 := 0` of a backward landing).
    PlasticLanding,
    /// Every other reset (clutch locks, the diode, a landing where the floor carries nothing).
    OtherResets,
}

impl JumpLoss {
    /// Every jump loss, in the order of the losses after the continuous ones.
    pub const ALL: [JumpLoss; 2] = [JumpLoss::PlasticLanding, JumpLoss::OtherResets];

    /// Its name in `summary.json`.
    pub fn name(self) -> &'static str {
        match self {
            JumpLoss::PlasticLanding => "plastic_landing_j",
            JumpLoss::OtherResets => "other_resets_j",
        }
    }
}

/// Stored energies at one instant, J.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Stored {
    /// Kinetic energy, J.
    pub kinetic: f64,
    /// Elastic energy of the springs and the buffer, J.
    pub elastic: f64,
    /// Magnetic energy of the coil, J.
    pub magnetic: f64,
    /// Potential energy of gravity, J.
    pub gravitational: f64,
}

impl Stored {
    /// The sum, J.
    pub fn total(&self) -> f64 {
        self.kinetic + self.elastic + self.magnetic + self.gravitational
    }

    /// `self - before`, term by term.
    pub fn change_from(&self, before: &Stored) -> Stored {
        Stored {
            kinetic: self.kinetic - before.kinetic,
            elastic: self.elastic - before.elastic,
            magnetic: self.magnetic - before.magnetic,
            gravitational: self.gravitational - before.gravitational,
        }
    }
}

/// The actuator's power and each dissipation rate at one instant, W.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Power {
    /// The actuator's power, W.
    pub input: f64,
    /// By [`Loss::ALL`].
    pub loss: [f64; 7],
}

impl Power {
    /// Adds `rate` (W) to `loss`.
    pub fn add(&mut self, loss: Loss, rate: f64) {
        self.loss[loss as usize] += rate;
    }
}
