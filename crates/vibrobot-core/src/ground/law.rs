//! The interface every ground law implements ([`GroundLaw`]), and the macro that turns the
//! list of laws into the [`super::Law`] and [`super::GroundMode`] enums with their one
//! dispatch point.
//!
//! A law sees the body along the ground only: its speed `v1`, the active force `P` on it and
//! the normal load `W` (both from [`Loads`]; `W` is read only where a law needs it). It gives the body's
//! acceleration in each of its modes, the guards of each mode and their values, the jump when
//! one fires, the mode from rest, what a landing does to `v1`, and its losses. Lift-off,
//! flight and landing are the ground's ([`super::Ground`]), the same for every law.

use crate::events::EventKind;
use crate::hybrid::Guard;
use crate::power::Power;
use crate::spec::{Key, Value};

use super::{Body, GroundParams, Landing, Loads, Response};

/// A ground law (one file under [`crate::ground`] and one line in its `ground_laws!` list).
pub trait GroundLaw: Copy + std::fmt::Debug + PartialEq {
    /// The body's modes under this law (a field-less enum).
    type Mode: Copy + Eq + std::fmt::Debug + 'static;
    /// The law's word for the key `ground.law`.
    const NAME: &'static str;
    /// Every mode, in the order of [`GroundLaw::index`].
    const MODES: &'static [Self::Mode];
    /// The guards of each mode of [`GroundLaw::MODES`], in the same order.
    const GUARDS: &'static [&'static [Guard]];
    /// Whether the law needs a loaded floor (dry friction means nothing without one): its
    /// floor modes watch the normal load even without flight, and where the floor carries no
    /// load and the body may not fly the run ends with a lift-off error.
    const NEEDS_LOAD: bool;
    /// The keys only this law reads (given under another law, they are noted as ignored).
    const KEYS: &'static [&'static Key];

    /// The law of `params` under `body`.
    fn new(params: &GroundParams, body: &Body) -> Self;
    /// Position of `mode` in [`GroundLaw::MODES`].
    fn index(mode: Self::Mode) -> usize;
    /// The body inertia along the ground `M_b`, kg.
    fn body_mass(&self) -> f64;
    /// Body acceleration `a1` in `mode` for active force `p`, speed `v1` and normal load `w()`.
    fn accel(&self, mode: Self::Mode, p: f64, v1: f64, w: impl FnOnce() -> f64) -> f64;
    /// How [`GroundLaw::accel`] depends on `P`, `v1` and `W` in `mode` (it is affine in each
    /// mode); `ay_per_w` is 0 (the floor holds the height).
    fn response(&self, mode: Self::Mode) -> Response;
    /// Values of the guards of `mode` under `loads`; `p_rate` and `w_rate` give `dP/dt` and
    /// `dW/dt` along the flow of the resting body (asked for only where a mode watches extrema).
    fn guard_values(
        &self,
        mode: Self::Mode,
        v1: f64,
        loads: &impl Loads,
        p_rate: impl FnOnce() -> f64,
        w_rate: impl FnOnce() -> f64,
        out: &mut [f64],
    );
    /// Jump when guard `index` of `mode` fires, `P` rising at `p_rate`: the new mode and the
    /// event (`None`: nothing to log); may reset `v1`.
    fn jump(
        &self,
        mode: Self::Mode,
        index: usize,
        v1: &mut f64,
        loads: &impl Loads,
        p_rate: f64,
    ) -> (Self::Mode, Option<EventKind>);
    /// The consistent mode at speed `v1` (from rest where `v1 = 0`).
    fn initial(&self, v1: f64, loads: &impl Loads) -> Self::Mode;
    /// The body speed `v1+` just after a plastic landing: the law's tangential impulse
    /// applied to the landing's momentum equations.
    fn land(&self, landing: &Landing) -> f64;
    /// Adds the law's dissipation rates in `mode` at speed `v1` to `power`.
    fn losses(&self, mode: Self::Mode, v1: f64, w: impl FnOnce() -> f64, power: &mut Power);
    /// The law's own resolved values for `summary.json`.
    fn parameters(params: &GroundParams) -> Vec<(&'static str, Option<Value>)>;
}

/// `ground_laws! { Variant(Type), ... }`: the ground laws, each a [`GroundLaw`] type and the
/// name of its variant in [`super::Law`], [`super::LawKind`] and [`super::GroundMode`]. It
/// writes those enums, the word list of `ground.law`, the table of every mode's guards and the
/// dispatch from the enums to the laws.
macro_rules! ground_laws {
    ($($variant:ident($law:ty)),+ $(,)?) => {
        /// Which ground law (the key `ground.law`).
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum LawKind {
            $(#[doc = concat!("`", stringify!($variant), "`: [`", stringify!($law), "`].")] $variant,)+
        }

        /// The words of `ground.law`, in the order of [`LawKind`].
        pub const LAW_NAMES: &[&str] = &[$(<$law as GroundLaw>::NAME),+];

        impl LawKind {
            /// The law named `word` (a checked value of `ground.law`).
            pub fn of_word(word: &str) -> Option<LawKind> {
                $(if word == <$law as GroundLaw>::NAME {
                    return Some(LawKind::$variant);
                })+
                None
            }

            /// The law's word.
            pub fn name(self) -> &'static str {
                match self {
                    $(LawKind::$variant => <$law as GroundLaw>::NAME,)+
                }
            }

            fn needs_load(self) -> bool {
                match self {
                    $(LawKind::$variant => <$law as GroundLaw>::NEEDS_LOAD,)+
                }
            }

            fn keys(self) -> &'static [&'static Key] {
                match self {
                    $(LawKind::$variant => <$law as GroundLaw>::KEYS,)+
                }
            }

            /// Every law.
            const ALL: &[LawKind] = &[$(LawKind::$variant),+];

            fn parameters(self, params: &GroundParams) -> Vec<(&'static str, Option<Value>)> {
                match self {
                    $(LawKind::$variant => <$law as GroundLaw>::parameters(params),)+
                }
            }
        }

        /// The law a [`Ground`] applies.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub enum Law {
            $(#[doc = concat!("The law [`", stringify!($law), "`].")] $variant($law),)+
        }

        /// The body's mode on (or over) the ground.
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum GroundMode {
            $(#[doc = concat!("A mode of [`", stringify!($law), "`], on the floor.")] $variant(<$law as GroundLaw>::Mode),)+
            /// Off the floor (`ground.flight = true` only).
            Airborne,
        }

        impl GroundMode {
            /// The number of modes of every law, and `Airborne`.
            pub const COUNT: usize = 1 $(+ <$law as GroundLaw>::MODES.len())+;

            /// Every mode, in the order of [`GroundMode::index`]: the laws' in the order of
            /// [`LawKind`], then `Airborne`.
            pub const ALL: [GroundMode; GroundMode::COUNT] = {
                let mut all = [GroundMode::Airborne; GroundMode::COUNT];
                let mut n = 0;
                $(
                    let modes = <$law as GroundLaw>::MODES;
                    let mut i = 0;
                    while i < modes.len() {
                        all[n] = GroundMode::$variant(modes[i]);
                        (n, i) = (n + 1, i + 1);
                    }
                )+
                all
            };

            /// Position in [`GroundMode::ALL`] (for tables built per mode).
            pub fn index(self) -> usize {
                let mut offset = 0;
                $(
                    if let GroundMode::$variant(mode) = self {
                        return offset + <$law as GroundLaw>::index(mode);
                    }
                    offset += <$law as GroundLaw>::MODES.len();
                )+
                offset
            }

            /// The guards of every mode in the order of [`GroundMode::ALL`]: the law's alone
            /// (`[i][0]`), and followed by [`LIFT_GUARD`] (`[i][1]`).
            pub const GUARDS: [[GuardList; 2]; GroundMode::COUNT] = {
                let mut table = [[GuardList::join(&AIRBORNE_GUARDS, &[]); 2]; GroundMode::COUNT];
                let mut n = 0;
                $(
                    let guards = <$law as GroundLaw>::GUARDS;
                    let mut i = 0;
                    while i < guards.len() {
                        table[n] = [GuardList::join(guards[i], &[]), GuardList::join(guards[i], &[LIFT_GUARD])];
                        (n, i) = (n + 1, i + 1);
                    }
                )+
                table
            };
        }

        impl Law {
            fn new(kind: LawKind, params: &GroundParams, body: &Body) -> Law {
                match kind {
                    $(LawKind::$variant => Law::$variant(<$law as GroundLaw>::new(params, body)),)+
                }
            }

            fn body_mass(&self) -> f64 {
                match self {
                    $(Law::$variant(law) => law.body_mass(),)+
                }
            }

            /// `a1` in floor mode `mode`; `None` off the floor.
            fn accel(&self, mode: GroundMode, p: f64, v1: f64, w: impl FnOnce() -> f64) -> Option<f64> {
                match (self, mode) {
                    $((Law::$variant(law), GroundMode::$variant(m)) => Some(law.accel(m, p, v1, w)),)+
                    _ => None,
                }
            }

            fn response(&self, mode: GroundMode) -> Option<Response> {
                match (self, mode) {
                    $((Law::$variant(law), GroundMode::$variant(m)) => Some(law.response(m)),)+
                    _ => None,
                }
            }

            /// Writes the guard values of floor mode `mode`; `false` off the floor.
            fn guard_values(
                &self,
                mode: GroundMode,
                v1: f64,
                loads: &impl Loads,
                p_rate: impl FnOnce() -> f64,
                w_rate: impl FnOnce() -> f64,
                out: &mut [f64],
            ) -> bool {
                match (self, mode) {
                    $((Law::$variant(law), GroundMode::$variant(m)) => {
                        law.guard_values(m, v1, loads, p_rate, w_rate, out);
                        true
                    })+
                    _ => false,
                }
            }

            fn jump(
                &self,
                mode: GroundMode,
                index: usize,
                v1: &mut f64,
                loads: &impl Loads,
                p_rate: f64,
            ) -> (GroundMode, Option<EventKind>) {
                match (self, mode) {
                    $((Law::$variant(law), GroundMode::$variant(m)) => {
                        let (m, kind) = law.jump(m, index, v1, loads, p_rate);
                        (GroundMode::$variant(m), kind)
                    })+
                    _ => unreachable!("a jump of a mode of another law, or in flight"),
                }
            }

            fn initial(&self, v1: f64, loads: &impl Loads) -> GroundMode {
                match self {
                    $(Law::$variant(law) => GroundMode::$variant(law.initial(v1, loads)),)+
                }
            }

            fn land(&self, landing: &Landing) -> f64 {
                match self {
                    $(Law::$variant(law) => law.land(landing),)+
                }
            }

            fn losses(&self, mode: GroundMode, v1: f64, w: impl FnOnce() -> f64, power: &mut Power) {
                match (self, mode) {
                    $((Law::$variant(law), GroundMode::$variant(m)) => law.losses(m, v1, w, power),)+
                    _ => {}
                }
            }
        }
    };
}
pub(crate) use ground_laws;
