//! Ground laws: how the body's contact with the floor turns the active force on it into
//! motion (the user guide's ground chapter, `docs/src/models/ground.md`). Each law is one file; [`Ground`] is the one interface
//! both robots use.
//!
//! A robot hands the ground its *active force along the ground* `P(t, y)` (every force on the
//! body except the ground's tangential reaction, gravity along the slope included); the ground
//! knows the normal load
//!
//! ```text
//! W(t) = M_g g cos(alpha) - F_y(t)        M_g = m1 + m2,  F_y: the exciter's upward force
//! ```
//!
//! (for both robots a function of time alone: `F_y = m2 r w^2 sin(w t + phi0)` for the
//! centrifugal robot, 0 for the solenoid robot) and supplies the body's modes, its
//! acceleration, the guards of each mode with their values, the jumps and the initial mode.
//! Each law ([`clutch`], [`coulomb`]) implements [`GroundLaw`] in its own file; the list in
//! `ground_laws!` below makes them the variants of [`Law`] and [`GroundMode`], so the
//! right-hand side is one `match`, not a dynamic call. A new law is its file and its line there.
//!
//! A robot whose exciter's upward force depends on its state (the DC motor's rotor,
//! [`crate::models::centrifugal::motor`]) marks its ground with [`Ground::with_state_load`]: `load`
//! then holds only the static part `M_g g cos(alpha)`, the robot computes `W` from its state
//! ([`crate::model::Robot::normal_load`]), and the summary watches that `W` along the dense
//! output instead of the closed form ([`crate::analysis`]). Such a robot calls the `_with`
//! methods ([`Ground::rhs_with`], [`Ground::guard_values_with`], [`Ground::jump_with`],
//! [`Ground::initial_with`], [`Ground::admissible_with`]) with its own [`Loads`]: where its
//! `P` and `W` depend on the body's acceleration (the motor's do, through `Omega'`), it hands
//! the ground their values with the body held (`x1'' = y'' = 0`), on which the law decides as
//! the clutch decides on the force it must hold, takes the held accelerations of
//! [`Ground::rhs_with`], and solves the coupling itself from the law's affine
//! [`Ground::response`]; [`Loads::w_in`] is its actual normal load in a mode (lift-off, the
//! decision to fly). For a robot with `W(t)` the methods without `_with` read the closed form.
//!
//! Lift-off. Under the clutch law without flight the run goes on as the paper's model (its
//! guards and events exactly as before) and the summary reports when the robot would have
//! left the floor first, from the closed form of `W` ([`NormalLoad::first_zero`]). Otherwise
//! every floor mode has one more guard, `W` falling through zero (`lift_off`): under the
//! Coulomb law without flight the run stops there with a lift-off error ([`SimError::Model`]). With `ground.flight = true` the body leaves the
//! floor (mode [`GroundMode::Airborne`]): a height `y >= 0` and its rate join the state after
//! the robot's own components, `M_g y'' = F_y(t) - M_g g cos(alpha) = -W(t)` and
//! `M_b a1 = P` (no ground force along x). It lands when `y` falls to 0 (or, found between
//! samples, at a minimum of `y` below 0): plastically, `y = y' := 0`, as an impact with a
//! normal impulse `Λn` and the law's tangential one ([`Landing`], [`GroundLaw::land`]: the
//! clutch locks impulsively against a backward `v1`; dry friction sticks where the stopping
//! impulse is at most `mu_s Λn`, else slides on with `Λt = -+ mu_k Λn`), and the mode is
//! decided as from rest. A
//! landing where `W <= 0` (in the mode the law would take) only stops the fall: the body
//! stays off the floor (no event); there a landing guard that fires while the body is not
//! falling (`y' >= 0`: `y` a hair below 0 by round-off just after a lift-off, where
//! `y = y' = 0`) changes nothing.

pub mod clutch;
pub mod coulomb;
mod law;

use crate::error::{ParamError, SimError};
use crate::events::{EventClass, EventKind};
use crate::hybrid::{Direction, Guard, GuardList};
use crate::power::Power;
use crate::spec::{check_real, real_key, DefaultValue, Domain, Key, Range, Value, Values};
use clutch::Chassis;
use coulomb::Coulomb;
pub use coulomb::{MU_K, MU_K_BACK, MU_S, MU_S_BACK};
use law::ground_laws;
pub use law::GroundLaw;

ground_laws! {
    Clutch(Chassis),
    Coulomb(Coulomb),
}

/// The normal load falls through zero: the body leaves (or, kept down, would leave) the floor.
pub const LIFT_OFF: EventKind = EventKind::new("lift_off", EventClass::Other);
/// The flying body lands (plastically).
pub const LANDING: EventKind = EventKind::new("landing", EventClass::Impact);
/// A body on several contacts puts a second one down (plastically) while another is on the
/// floor (the planar body's second wheel).
pub const WHEEL_LANDING: EventKind = EventKind::new("wheel_landing", EventClass::Impact);
/// A wheel of a body in flight touches the floor and leaves it at once: the plastic impact only
/// stopped its fall, and no wheel stays on the floor (the planar body, pitching).
pub const WHEEL_TOUCH: EventKind = EventKind::new("wheel_touch", EventClass::Impact);

/// Key `ground.law`.
pub const LAW: Key = Key {
    path: "ground.law",
    unit: "-",
    default: DefaultValue::Word("clutch"),
    domain: Domain::Choice(LAW_NAMES),
    meaning: "the paper's overrunning clutch, or dry friction both ways (Coulomb)",
};
real_key!(
    INCLINE,
    "ground.incline_deg",
    "deg",
    DefaultValue::Real(0.0),
    Range::Interval { lo: -90.0, lo_open: true, hi: 90.0, hi_open: true },
    "slope of the ground, positive: travelling uphill"
);
real_key!(G, "ground.g", "m/s^2", DefaultValue::Real(9.81), Range::NonNegative, "gravity");
/// Key `ground.flight`.
pub const FLIGHT: Key = Key {
    path: "ground.flight",
    unit: "-",
    default: DefaultValue::Flag(false),
    domain: Domain::Flag,
    meaning: "let the lumped robot leave the floor where the normal load falls to zero (ballistic flight, plastic landing)",
};

/// The ground keys' values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundParams {
    /// [`LAW`].
    pub law: LawKind,
    /// [`MU_S`], [`MU_K`], [`MU_S_BACK`], [`MU_K_BACK`] (coulomb).
    pub mu_s: f64,
    /// [`MU_K`].
    pub mu_k: f64,
    /// [`MU_S_BACK`].
    pub mu_s_back: f64,
    /// [`MU_K_BACK`].
    pub mu_k_back: f64,
    /// Slope `alpha`, degrees ([`INCLINE`]).
    pub incline_deg: f64,
    /// Gravity, m/s^2 ([`G`]).
    pub g: f64,
    /// [`FLIGHT`].
    pub flight: bool,
}

impl GroundParams {
    /// The ground values of `v` (absent keys take their defaults; the backward coefficients
    /// default to the forward ones).
    pub fn from_values(v: &Values) -> Self {
        let (mu_s, mu_k) = (v.real(&MU_S), v.real(&MU_K));
        GroundParams {
            law: LawKind::of_word(v.word(&LAW)).expect("a checked value of ground.law"),
            mu_s,
            mu_k,
            mu_s_back: v.real_opt(&MU_S_BACK).unwrap_or(mu_s),
            mu_k_back: v.real_opt(&MU_K_BACK).unwrap_or(mu_k),
            incline_deg: v.real(&INCLINE),
            g: v.real(&G),
            flight: v.flag(&FLIGHT),
        }
    }

    /// Checks every value against its key, and `mu_k <= mu_s` in each direction.
    pub fn check(&self) -> Result<(), ParamError> {
        for (key, v) in [
            (&MU_S, self.mu_s),
            (&MU_K, self.mu_k),
            (&MU_S_BACK, self.mu_s_back),
            (&MU_K_BACK, self.mu_k_back),
            (&INCLINE, self.incline_deg),
            (&G, self.g),
        ] {
            check_real(key, v)?;
        }
        for (kinetic, k, static_key, s) in
            [(&MU_K, self.mu_k, &MU_S, self.mu_s), (&MU_K_BACK, self.mu_k_back, &MU_S_BACK, self.mu_s_back)]
        {
            if k > s {
                return Err(ParamError::new(
                    kinetic.path,
                    &k,
                    format!("<= {} = {s} (kinetic friction cannot exceed static friction)", static_key.path),
                ));
            }
        }
        Ok(())
    }

    /// Notes on given ground keys the law does not read.
    pub fn notes(v: &Values) -> Vec<String> {
        let law = LawKind::of_word(v.word(&LAW)).expect("a checked value of ground.law");
        LawKind::ALL
            .iter()
            .filter(|other| **other != law)
            .flat_map(|other| other.keys())
            .filter(|k| v.has(k))
            .map(|k| format!("{} is ignored: ground.law is {}", k.path, law.name()))
            .collect()
    }

    /// The resolved values for `summary.json` (the coefficients only under the Coulomb law).
    pub fn parameters(&self) -> Vec<(&'static str, Option<Value>)> {
        let real = |name, v| (name, Some(Value::Real(v)));
        let mut out = vec![
            ("ground_law", Some(Value::Word(self.law.name()))),
            real("incline_deg", self.incline_deg),
            real("g_m_s2", self.g),
            ("flight", Some(Value::Flag(self.flight))),
        ];
        out.extend(self.law.parameters(self));
        out
    }
}

impl Default for GroundParams {
    /// Every ground key at its default: the paper's clutch on flat ground.
    fn default() -> Self {
        GroundParams::from_values(&Values::new())
    }
}

/// The normal load `W(t) = static_n - lift_n sin(omega t + phase)`, N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalLoad {
    /// `M_g g cos(alpha)`, N.
    pub static_n: f64,
    /// Amplitude of the exciter's upward force, N (0: none).
    pub lift_n: f64,
    /// Angular frequency of the exciter's upward force, rad/s.
    pub omega: f64,
    /// Its phase, rad.
    pub phase: f64,
}

impl NormalLoad {
    /// `W(t)`, N.
    pub fn at(&self, t: f64) -> f64 {
        if self.lift_n == 0.0 {
            self.static_n
        } else {
            self.static_n - self.lift_n * (self.omega * t + self.phase).sin()
        }
    }

    /// `dW/dt`, N/s.
    pub fn rate(&self, t: f64) -> f64 {
        if self.lift_n == 0.0 {
            0.0
        } else {
            -self.lift_n * self.omega * (self.omega * t + self.phase).cos()
        }
    }

    /// The first instant in `[t0, t1]` where `W <= 0` (`t0` itself if it starts so), exact:
    /// `sin(omega t + phase) = static_n / lift_n` with the sine rising.
    pub fn first_zero(&self, t0: f64, t1: f64) -> Option<f64> {
        if self.at(t0) <= 0.0 {
            return Some(t0);
        }
        if self.lift_n <= self.static_n {
            return None;
        }
        let tau = std::f64::consts::TAU;
        let theta = (self.static_n / self.lift_n).asin();
        let k = ((self.omega * t0 + self.phase - theta) / tau).ceil();
        let t = (theta + k * tau - self.phase) / self.omega;
        (t <= t1).then_some(t)
    }

    /// The exact minimum over `[t0, t1]`.
    pub fn min_over(&self, t0: f64, t1: f64) -> f64 {
        if self.lift_n == 0.0 {
            return self.static_n;
        }
        // The first maximum of the lift at or after t0: omega t + phase = pi/2 + 2 pi k.
        let tau = std::f64::consts::TAU;
        let k = ((self.omega * t0 + self.phase - 0.25 * tau) / tau).ceil();
        let t_peak = (0.25 * tau + k * tau - self.phase) / self.omega;
        if t_peak <= t1 {
            self.static_n - self.lift_n
        } else {
            self.at(t0).min(self.at(t1))
        }
    }
}

/// The robot's side of its contact: what a ground law needs besides its own keys.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Body inertia `M_b` along x, kg.
    pub mass: f64,
    /// All mass the ground carries, `M_g`, kg.
    pub carried_mass: f64,
    /// The exciter's upward force `F_y = lift_n sin(omega t + phase)`.
    pub lift_n: f64,
    /// Angular frequency of the exciter's upward force, rad/s.
    pub omega: f64,
    /// Its phase, rad.
    pub phase: f64,
    /// The robot's own state components (the height follows them in flight).
    pub dim: usize,
    /// Rolling resistance and graze threshold (clutch law).
    pub resistance_n: f64,
    /// Viscous rolling resistance `c_r`, N s/m (clutch law).
    pub damping_n_s_m: f64,
    /// The clutch's graze threshold, m/s.
    pub graze_speed: f64,
}

/// Guard of every floor mode: the normal load `W` falling through zero.
pub const LIFT_GUARD: Guard = Guard { name: "normal_load", direction: Direction::Down };
/// Guard of `Airborne`: the height `y` falling to zero.
pub const LAND_GUARD: Guard = Guard { name: "height", direction: Direction::Down };
/// Guard of `Airborne`: the vertical speed rising through zero (a minimum of `y`).
pub const LOWEST_GUARD: Guard = Guard { name: "vertical_speed", direction: Direction::Up };

static AIRBORNE_GUARDS: [Guard; 2] = [LAND_GUARD, LOWEST_GUARD];

/// [`GroundMode::GUARDS`], for the guard lists the ground hands out.
static GUARD_TABLE: [[GuardList; 2]; GroundMode::COUNT] = GroundMode::GUARDS;

/// A ground law with the normal load it carries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ground {
    /// The law and its parameters.
    pub law: Law,
    /// The normal load (its static part only where the robot computes `W` from its state).
    pub load: NormalLoad,
    /// `g sin(alpha)`: gravity along the slope per unit mass, m/s^2 (the robot subtracts
    /// `m g sin(alpha)` from the active force on each of its masses).
    pub slope_accel: f64,
    carried_mass: f64,
    /// Index of the height `y` in the state, in flight (its rate follows).
    flight: Option<usize>,
    /// Whether the floor modes watch `W` falling through zero (in flight, and under the
    /// Coulomb law).
    watch_lift: bool,
    /// Whether `W` depends on the robot's state, not on time alone ([`Ground::with_state_load`]).
    state_load: bool,
    /// Whether the law needs a loaded floor ([`GroundLaw::NEEDS_LOAD`]).
    needs_load: bool,
}

impl Ground {
    /// The ground of `params` under `body`.
    pub fn new(params: &GroundParams, body: Body) -> Result<Ground, ParamError> {
        params.check()?;
        let alpha = params.incline_deg.to_radians();
        let law = Law::new(params.law, params, &body);
        let load = NormalLoad {
            static_n: body.carried_mass * params.g * alpha.cos(),
            lift_n: body.lift_n,
            omega: body.omega,
            phase: body.phase,
        };
        Ok(Ground {
            law,
            load,
            slope_accel: params.g * alpha.sin(),
            carried_mass: body.carried_mass,
            flight: params.flight.then_some(body.dim),
            watch_lift: params.flight || params.law.needs_load(),
            state_load: false,
            needs_load: params.law.needs_load(),
        })
    }

    /// This ground under a normal load that the robot computes from its state: `load` keeps
    /// the static part only, and the summary tracks `W` along the run.
    pub fn with_state_load(self) -> Ground {
        Ground { state_load: true, ..self }
    }

    /// Whether `W` depends on the robot's state ([`Ground::with_state_load`]).
    pub fn load_from_state(&self) -> bool {
        self.state_load
    }

    /// The guards of `mode`: the law's, then the lift-off guard on the floor where `W` is
    /// watched ([`Ground::watches_lift`]).
    pub fn guards(&self, mode: GroundMode) -> &'static [Guard] {
        GUARD_TABLE[mode.index()][usize::from(self.watch_lift)].as_slice()
    }

    /// Whether the floor modes watch `W` falling through zero (in flight, and under a law
    /// that needs a loaded floor).
    pub fn watches_lift(&self) -> bool {
        self.watch_lift
    }

    /// Index of the lift-off guard among the guards of `mode`, if it has one.
    fn lift_index(&self, mode: GroundMode) -> Option<usize> {
        (self.watch_lift && mode != GroundMode::Airborne).then(|| self.guards(mode).len() - 1)
    }

    /// State components the ground adds (the height and its rate, in flight).
    pub fn extra_dim(&self) -> usize {
        if self.flight.is_some() {
            2
        } else {
            0
        }
    }

    /// Weight of all the ground carries, `M_g g`, N.
    pub fn carried_weight(&self) -> f64 {
        self.load.static_n.hypot(self.carried_mass * self.slope_accel)
    }

    /// Whether the body may leave the floor.
    pub fn flies(&self) -> bool {
        self.flight.is_some()
    }

    /// The loads of a robot whose normal load is this ground's `W(t)`, for active force `p`.
    fn at(&self, t: f64, p: f64) -> TimeLoads<'_> {
        TimeLoads { load: &self.load, t, p }
    }

    /// Writes `dy[1]` (and the height's rates, in flight) for active force `p`.
    #[inline]
    pub fn rhs(&self, mode: GroundMode, t: f64, y: &[f64], p: f64, dy: &mut [f64]) {
        self.rhs_with(mode, y, p, || self.load.at(t), dy);
    }

    /// [`Ground::rhs`] for active force `p` and normal load `w()` (read only where the mode
    /// needs it: slipping on dry friction, and in flight).
    #[inline]
    pub fn rhs_with(&self, mode: GroundMode, y: &[f64], p: f64, w: impl Fn() -> f64, dy: &mut [f64]) {
        dy[1] = self.law.accel(mode, p, y[1], &w).unwrap_or_else(|| p / self.law.body_mass());
        if let Some(h) = self.flight {
            (dy[h], dy[h + 1]) = match mode {
                GroundMode::Airborne => (y[h + 1], -w() / self.carried_mass),
                _ => (0.0, 0.0),
            };
        }
    }

    /// How the accelerations of [`Ground::rhs_with`] in `mode` depend on its inputs (constant
    /// within a mode: every law is affine in `P`, `v1` and `W`).
    pub fn response(&self, mode: GroundMode) -> Response {
        self.law.response(mode).unwrap_or(Response {
            a1_per_p: 1.0 / self.law.body_mass(),
            a1_per_v1: 0.0,
            a1_per_w: 0.0,
            ay_per_w: -1.0 / self.carried_mass,
        })
    }

    /// The ground's rows of the state Jacobian (row-major, `n x n`, `n = dp_dy.len()`): row 1,
    /// `d a1/dy`, for an active force with gradient `dp_dy`, and in flight the height's rows.
    /// The other rows are left as they are.
    pub fn jacobian_rows(&self, mode: GroundMode, dp_dy: &[f64], jac: &mut [f64]) {
        let n = dp_dy.len();
        let Response { a1_per_p, a1_per_v1, .. } = self.response(mode);
        for (a, dp) in jac[n..2 * n].iter_mut().zip(dp_dy) {
            *a = a1_per_p * dp;
        }
        jac[n + 1] += a1_per_v1;
        if let Some(h) = self.flight {
            jac[h * n..(h + 2) * n].fill(0.0);
            if mode == GroundMode::Airborne {
                jac[h * n + h + 1] = 1.0;
            }
        }
    }

    /// Values of the guards of `mode` for active force `p`; `p_rate` gives `dP/dt` along the
    /// flow (asked for only while the body rests).
    pub fn guard_values(
        &self,
        mode: GroundMode,
        t: f64,
        y: &[f64],
        p: f64,
        p_rate: impl FnOnce() -> f64,
        out: &mut [f64],
    ) {
        self.guard_values_with(mode, y, &self.at(t, p), p_rate, || self.load.rate(t), out);
    }

    /// [`Ground::guard_values`] under `loads`; `w_rate` gives `dW/dt` along the flow of the
    /// resting body (asked for only while it sticks on dry friction).
    pub fn guard_values_with(
        &self,
        mode: GroundMode,
        y: &[f64],
        loads: &impl Loads,
        p_rate: impl FnOnce() -> f64,
        w_rate: impl FnOnce() -> f64,
        out: &mut [f64],
    ) {
        if !self.law.guard_values(mode, y[1], loads, p_rate, w_rate, out) {
            let h = self.flight.expect("airborne only in flight");
            (out[0], out[1]) = (y[h], y[h + 1]);
            return;
        }
        if let Some(lift) = self.lift_index(mode) {
            out[lift] = loads.w_in(mode, y);
        }
    }

    /// Jump when guard `index` of `mode` fires, for active force `p` rising at `p_rate`.
    pub fn jump(
        &self,
        mode: GroundMode,
        index: usize,
        t: f64,
        y: &mut [f64],
        p: f64,
        p_rate: f64,
    ) -> (GroundMode, Option<EventKind>) {
        self.jump_with(mode, index, y, &self.at(t, p), p_rate)
    }

    /// [`Ground::jump`] under `loads`.
    pub fn jump_with(
        &self,
        mode: GroundMode,
        index: usize,
        y: &mut [f64],
        loads: &impl Loads,
        p_rate: f64,
    ) -> (GroundMode, Option<EventKind>) {
        if mode == GroundMode::Airborne {
            let h = self.flight.expect("airborne only in flight");
            if index == 1 && y[h] >= 0.0 {
                return (mode, None);
            }
            let before = (y[1], y[h], y[h + 1]);
            let landing = loads.landing(y).unwrap_or(Landing {
                v1_free: y[1],
                tangential_mass: self.law.body_mass(),
                normal_free: -self.carried_mass * y[h + 1],
                normal_per_tangential: 0.0,
            });
            (y[h], y[h + 1]) = (0.0, 0.0);
            y[1] = self.law.land(&landing);
            let next = self.initial_with(y, loads);
            if next != GroundMode::Airborne {
                return (next, Some(LANDING));
            }
            // Where the floor carries no load the landing only stops a fall; a body not falling
            // (a round-off dip of `y` below 0 as a flight begins) is left as it is.
            if before.2 >= 0.0 {
                (y[1], y[h], y[h + 1]) = before;
            }
            return (mode, None);
        }
        if self.lift_index(mode) == Some(index) {
            let next = if self.flies() { GroundMode::Airborne } else { mode };
            return (next, Some(LIFT_OFF));
        }
        self.law.jump(mode, index, &mut y[1], loads, p_rate)
    }

    /// Consistent mode at `(t, y)` for active force `p`: off the floor in flight where
    /// `W <= 0` or `y > 0`, else the law's.
    pub fn initial(&self, t: f64, y: &[f64], p: f64) -> GroundMode {
        self.initial_with(y, &self.at(t, p))
    }

    /// [`Ground::initial`] under `loads`: the law's mode for `P` and `W` (from rest where
    /// `v1 = 0`), or off the floor in flight where `y > 0` or the floor would carry no load in
    /// that mode.
    pub fn initial_with(&self, y: &[f64], loads: &impl Loads) -> GroundMode {
        let floor = self.law.initial(y[1], loads);
        match self.flight {
            Some(h) if y[h] > 0.0 || loads.w_in(floor, y) <= 0.0 => GroundMode::Airborne,
            _ => floor,
        }
    }

    /// Adds the ground's dissipation rates in `mode` at speed `v1` to `power` (`w()`: the
    /// floor's normal load in `mode`, read only where the law needs it; none in flight).
    pub fn losses(&self, mode: GroundMode, v1: f64, w: impl FnOnce() -> f64, power: &mut Power) {
        self.law.losses(mode, v1, w, power);
    }

    /// A law that needs a loaded floor (dry friction) cannot go on where the floor carries
    /// none.
    pub fn admissible(&self, mode: GroundMode, t: f64) -> Result<(), SimError> {
        self.admissible_with(mode, t, || self.load.at(t))
    }

    /// [`Ground::admissible`] where the floor carries `w()` in `mode`.
    pub fn admissible_with(&self, mode: GroundMode, t: f64, w: impl FnOnce() -> f64) -> Result<(), SimError> {
        if self.needs_load && mode != GroundMode::Airborne {
            let w = w();
            if w <= 0.0 {
                return Err(lift_off_error(t, w));
            }
        }
        Ok(())
    }
}

/// The run's end where dry friction meets a floor that carries no load (`w <= 0` at `t`).
fn lift_off_error(t: f64, w: f64) -> SimError {
    let message = format!(
        "the robot leaves the floor at t = {t} s: the normal load W = {w:e} N falls to zero, where dry \
         friction means nothing (set ground.flight = true to let it fly, lower the excitation, or use \
         ground.law = \"clutch\")"
    );
    SimError::model(t, LIFT_OFF.name(), Some(w), message)
}

/// How a ground's accelerations depend on the active force, the body's speed and the normal
/// load in one mode ([`Ground::response`]): `a1 = a1_per_p P + a1_per_v1 v1 + a1_per_w W +
/// const`, and in flight `y'' = ay_per_w W`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Response {
    /// `d a1 / dP`, 1/kg.
    pub a1_per_p: f64,
    /// `d a1 / dv1`, 1/s.
    pub a1_per_v1: f64,
    /// `d a1 / dW`, 1/kg.
    pub a1_per_w: f64,
    /// `d y'' / dW`, 1/kg (in flight).
    pub ay_per_w: f64,
}

/// What a ground law reads of the robot's loads at one instant. A robot whose `P` and `W`
/// depend on the body's acceleration (the DC motor, through its rotor's `Omega'`) gives them
/// with the body held (`x1'' = y'' = 0`): the law decides on those, as the clutch decides
/// on the force it must hold; its actual normal load in a mode is [`Loads::w_in`].
pub trait Loads {
    /// The active force along the ground `P`, N.
    fn p(&self) -> f64;
    /// The normal load `W`, N.
    fn w(&self) -> f64;
    /// The normal load in `mode` at `y`, N (what lift-off watches and dry friction needs).
    fn w_in(&self, mode: GroundMode, y: &[f64]) -> f64;
    /// How the body's momenta answer a landing at `y` ([`Landing`]), where a coordinate
    /// coupled to the body's makes them differ from a point mass's (`None`: the body is a
    /// point mass, `M_b` along the ground and `M_g` across it).
    fn landing(&self, _y: &[f64]) -> Option<Landing> {
        None
    }
}

/// A landing as the ground's law sees it: an impact at fixed positions, with a normal impulse
/// `Λn >= 0` just large enough for `y'+ = 0` and a tangential one `Λt` from the law. The
/// robot's momentum equations (its mass matrix, with the momenta of every coordinate driven
/// by a finite force conserved) make both affine in `Λt`:
///
/// ```text
/// v1+ = v1_free + Λt / tangential_mass,     Λn = normal_free + normal_per_tangential Λt
/// ```
///
/// For a point mass `v1_free = v1-`, `tangential_mass = M_b`, `normal_free = -M_g y'-` and no
/// coupling; a robot with a coupled coordinate (the DC motor's rotor, whose momentum is
/// conserved) gives its own through [`Loads::landing`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Landing {
    /// The body speed after the landing without a tangential impulse, m/s.
    pub v1_free: f64,
    /// The mass a tangential impulse moves, kg.
    pub tangential_mass: f64,
    /// The normal impulse without a tangential one, N s.
    pub normal_free: f64,
    /// The change of the normal impulse per unit tangential impulse.
    pub normal_per_tangential: f64,
}

/// Loads given as numbers, for the laws' tests.
#[cfg(test)]
pub(crate) struct Given {
    pub p: f64,
    pub w: f64,
}

#[cfg(test)]
impl Loads for Given {
    fn p(&self) -> f64 {
        self.p
    }

    fn w(&self) -> f64 {
        self.w
    }

    fn w_in(&self, _mode: GroundMode, _y: &[f64]) -> f64 {
        self.w
    }
}

/// The loads of a robot whose normal load is its ground's closed form `W(t)`.
struct TimeLoads<'g> {
    load: &'g NormalLoad,
    t: f64,
    p: f64,
}

impl Loads for TimeLoads<'_> {
    fn p(&self) -> f64 {
        self.p
    }

    fn w(&self) -> f64 {
        self.load.at(self.t)
    }

    fn w_in(&self, _mode: GroundMode, _y: &[f64]) -> f64 {
        self.load.at(self.t)
    }
}

#[cfg(test)]
mod tests {
    use super::coulomb::Slip;
    use super::*;

    #[test]
    fn bad_ground_values_name_key_and_value() {
        let mut v = Values::new();
        assert_eq!(
            v.set(&MU_S, Value::Real(-0.1)).unwrap_err().to_string(),
            "ground.mu_s = -0.1: must be a finite number >= 0"
        );
        assert_eq!(
            v.set(&INCLINE, Value::Real(90.0)).unwrap_err().to_string(),
            "ground.incline_deg = 90: must be in (-90, 90)"
        );
        assert!(v
            .set(&INCLINE, Value::Real(-95.0))
            .unwrap_err()
            .to_string()
            .starts_with("ground.incline_deg = -95"));
        assert!(v.set(&G, Value::Real(f64::NAN)).unwrap_err().to_string().starts_with("ground.g = NaN"));
        assert!(v
            .set(&MU_K_BACK, Value::Real(f64::INFINITY))
            .unwrap_err()
            .to_string()
            .starts_with("ground.mu_k_back = inf"));
        v.set(&MU_K, Value::Real(0.4)).unwrap();
        let err = GroundParams::from_values(&v).check().unwrap_err();
        assert_eq!(
            err.to_string(),
            "ground.mu_k = 0.4: must be <= ground.mu_s = 0.3 (kinetic friction cannot exceed static friction)"
        );
        // The backward coefficients default to the forward ones, so the rule holds for them too.
        let mut v = Values::new();
        v.set(&MU_S_BACK, Value::Real(0.1)).unwrap();
        let err = GroundParams::from_values(&v).check().unwrap_err();
        assert_eq!(err.key, "ground.mu_k_back");
        assert_eq!(err.value, "0.25");
        // Struct-built parameters are checked too.
        let p = GroundParams { mu_s: -1.0, ..GroundParams::default() };
        assert_eq!(p.check().unwrap_err().key, "ground.mu_s");
    }

    #[test]
    fn a_landing_only_stops_a_fall_where_the_floor_carries_nothing() {
        // W(t) = 10 - 20 sin(2 t): at t = pi/4 the floor carries -10 N.
        let body = Body {
            mass: 1.0,
            carried_mass: 1.0,
            lift_n: 20.0,
            omega: 2.0,
            phase: 0.0,
            dim: 2,
            resistance_n: 0.0,
            damping_n_s_m: 0.0,
            graze_speed: 1e-8,
        };
        let params = GroundParams { law: LawKind::Coulomb, flight: true, g: 10.0, ..GroundParams::default() };
        let ground = Ground::new(&params, body).unwrap();
        let t = std::f64::consts::FRAC_PI_4;
        // Falling onto a floor that carries nothing: the fall stops, the body stays off it. The
        // impact's normal impulse 0.2 N s brings dry friction's: the stopping impulse 0.3 N s is
        // beyond mu_s 0.2, so the body slides on, slowed by mu_k 0.2 = 0.05 N s.
        let mut y = [0.0, 0.3, -1e-9, -0.2];
        assert_eq!(ground.jump(GroundMode::Airborne, 0, t, &mut y, 0.0, 0.0), (GroundMode::Airborne, None));
        assert!((y[1] - 0.25).abs() < 1e-15 && y[2..] == [0.0, 0.0], "{y:?}");
        // Rising with y a hair below 0 (round-off as a flight begins): nothing changes.
        for (index, vy) in [(0, 1e-25), (1, 1e-25), (0, 0.0)] {
            let mut y = [0.0, 0.3, -5e-33, vy];
            assert_eq!(
                ground.jump(GroundMode::Airborne, index, t, &mut y, 0.0, 0.0),
                (GroundMode::Airborne, None)
            );
            assert_eq!(y, [0.0, 0.3, -5e-33, vy]);
        }
        // Where the floor carries load the body lands, sliding on with the friction impulse;
        // a slower landing sticks (stopping impulse 0.05 <= mu_s 0.2 = 0.06 N s).
        let mut y = [0.0, 0.3, -1e-9, -0.2];
        let landed = ground.jump(GroundMode::Airborne, 0, 0.0, &mut y, 0.0, 0.0);
        assert_eq!(landed, (GroundMode::Coulomb(Slip::Forward), Some(LANDING)));
        assert!((y[1] - 0.25).abs() < 1e-15 && y[2..] == [0.0, 0.0], "{y:?}");
        let mut y = [0.0, 0.05, -1e-9, -0.2];
        let landed = ground.jump(GroundMode::Airborne, 0, 0.0, &mut y, 0.0, 0.0);
        assert_eq!(landed, (GroundMode::Coulomb(Slip::Stick), Some(LANDING)));
        assert_eq!(y, [0.0, 0.0, 0.0, 0.0]);
        // Backward, the backward coefficients (here equal) and a forward impulse.
        let mut y = [0.0, -0.3, -1e-9, -0.2];
        ground.jump(GroundMode::Airborne, 0, 0.0, &mut y, 0.0, 0.0);
        assert!((y[1] + 0.25).abs() < 1e-15, "{y:?}");
    }

    #[test]
    fn normal_load_minimum_is_exact() {
        let load = NormalLoad { static_n: 10.0, lift_n: 4.0, omega: 2.0, phase: 0.3 };
        // The lift peaks at t = (pi/2 - 0.3)/2 = 0.635...
        assert_eq!(load.min_over(0.0, 0.6), load.at(0.6));
        assert_eq!(load.min_over(0.0, 0.7), 6.0);
        assert_eq!(load.min_over(0.7, 1.0), load.at(0.7).min(load.at(1.0)));
        assert_eq!(NormalLoad { lift_n: 0.0, ..load }.min_over(0.0, 9.0), 10.0);
        assert_eq!(load.first_zero(0.0, 100.0), None);
        let lifting = NormalLoad { lift_n: 20.0, ..load };
        let t = lifting.first_zero(0.0, 100.0).unwrap();
        assert!(lifting.at(t).abs() < 1e-12 && lifting.rate(t) < 0.0 && t > 0.0 && t < 0.635);
        assert_eq!(lifting.first_zero(0.0, 0.5 * t), None);
        // Starting off the floor: the start itself.
        assert_eq!(lifting.first_zero(1.0, 100.0), Some(1.0));
    }
}
