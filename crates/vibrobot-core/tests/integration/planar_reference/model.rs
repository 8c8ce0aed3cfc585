//! The reference planar body: its equations of motion in each mode, its guards, its mode
//! selection and landing impulses, and a fixed-step sixth-order Runge–Kutta integrator with
//! event location by bisection, written from the user guide's planar chapter and the planar
//! module's documentation (none of the library's integrator, driver or model code is used).
//!
//! Where the documentation leaves a choice open, the smallest reading taken here:
//! - every jump is a plastic impulse `M (u+ - u-) = B^T L`, `A u+ = 0` onto the rows kept (as
//!   the landing's), slipping rows with their friction;
//! - the start chooses among all modes (the wheels on the floor, the clutches at rest);
//! - a graze keeps the lock's impulse (the clutch's speed stays at zero);
//! - the pair of rolling wheels' clutches is one element: a grip that leaves both wheels
//!   rolling with one clutch locked lets the other lock with it;
//! - a guard is watched while it is above zero at a step's start; a minimum found below zero
//!   gives the crossing before it;
//! - among candidates as near as each other, the order of enumeration (never needed in the
//!   tests' cases); the 1e-8 of consistency in SI units for every condition.

/// The chassis constant that is no key: the axles are 10 mm below the frame's centre.
const AXLE_BELOW_CENTRE: f64 = 0.01;
/// The guards' offset `d` (m or m/s): landings at `h_i + d = 0`, locks at `r_w (omega_i +
/// Omega) + d = 0`, grips at `s t_i u + d = 0`.
const D: f64 = 1e-9;
/// A candidate mode within this of consistent counts as consistent.
const CONSISTENT: f64 = 1e-8;
/// A velocity row this close to zero is satisfied (after the projections it is at round-off).
const AT_REST: f64 = 1e-12;
/// Bisection stops at this bracket width, s.
const TIME_TOL: f64 = 1e-15;
/// The sixth-order Runge–Kutta method (Butcher's, seven stages): nodes, coefficients, weights.
const C: [f64; 7] = [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0 / 3.0, 0.5, 0.5, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 3.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.0, 2.0 / 3.0, 0.0, 0.0, 0.0, 0.0],
    [1.0 / 12.0, 1.0 / 3.0, -1.0 / 12.0, 0.0, 0.0, 0.0],
    [-1.0 / 16.0, 9.0 / 8.0, -3.0 / 16.0, -3.0 / 8.0, 0.0, 0.0],
    [0.0, 9.0 / 8.0, -3.0 / 8.0, -3.0 / 4.0, 0.5, 0.0],
    [9.0 / 44.0, -9.0 / 11.0, 63.0 / 44.0, 18.0 / 11.0, 0.0, -16.0 / 11.0],
];
const B: [f64; 7] = [11.0 / 120.0, 0.0, 27.0 / 40.0, 27.0 / 40.0, -4.0 / 15.0, -4.0 / 15.0, 11.0 / 120.0];

/// The scenario's parameters (the keys' defaults are the paper's robot on the multibody
/// model's chassis).
#[derive(Debug, Clone, Copy)]
pub struct Params {
    pub m1: f64,
    pub m2: f64,
    pub r: f64,
    pub frequency_hz: f64,
    pub phase_rad: f64,
    pub pitch_inertia: f64,
    pub wheel_mass: f64,
    pub wheel_radius: f64,
    pub wheelbase: f64,
    pub exciter_height: f64,
    pub friction: f64,
    pub incline_deg: f64,
    pub g: f64,
}

impl Params {
    /// The paper's robot at `frequency_hz` with every other key at its default.
    pub fn paper(frequency_hz: f64) -> Params {
        Params {
            m1: 1.05,
            m2: 0.1,
            r: 0.028,
            frequency_hz,
            phase_rad: 0.0,
            pitch_inertia: 1.05 * (0.16f64.powi(2) + 0.04f64.powi(2)) / 12.0,
            wheel_mass: 0.02,
            wheel_radius: 0.02,
            wheelbase: 0.12,
            exciter_height: 0.03,
            friction: 0.9,
            incline_deg: 0.0,
            g: 9.81,
        }
    }
}

/// A wheel (one axle's pair): off the floor, rolling, or slipping with its rim's sense `s`
/// (the sign of `t_i u`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wheel {
    Off,
    Roll,
    Slip(i8),
}

/// Each wheel's contact and each clutch (front, rear).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Mode {
    pub wheel: [Wheel; 2],
    pub locked: [bool; 2],
}

impl Mode {
    fn on_floor(&self, i: usize) -> bool {
        self.wheel[i] != Wheel::Off
    }
    /// Both wheels rolling on the floor: they turn alike, their clutches as one.
    fn both_rolling(&self) -> bool {
        self.wheel == [Wheel::Roll, Wheel::Roll]
    }
    /// The held body: both rolling, the clutches locked.
    fn held(&self) -> bool {
        self.both_rolling() && self.locked == [true, true]
    }
    fn valid(&self) -> bool {
        !self.both_rolling() || self.locked[0] == self.locked[1]
    }
    fn distance(&self, other: &Mode) -> usize {
        (0..2)
            .map(|i| {
                (self.wheel[i] != other.wheel[i]) as usize + (self.locked[i] != other.locked[i]) as usize
            })
            .sum()
    }
}

/// What a multiplier belongs to.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Tag {
    Normal(usize),
    Tangent(usize),
    Clutch(usize),
    ClutchPair,
}

/// A constraint row: `a u = 0` (its acceleration form `a u' = rhs`), its force along `b`.
#[derive(Debug, Clone, Copy)]
struct Row {
    a: [f64; 5],
    b: [f64; 5],
    rhs: f64,
    tag: Tag,
}

/// The accelerations and the reactions of a mode at a state.
#[derive(Debug, Clone, Copy, Default)]
pub struct Eval {
    /// `u' = (vx', vy', Omega', omega_f', omega_r')`.
    du: [f64; 5],
    /// Normal loads, N.
    n: [f64; 2],
    /// Tangential forces of rolling wheels (slipping: `-s mu N`), N.
    t: [f64; 2],
    /// Clutch torques, N m (the held pair: the one row's multiplier, on each wheel).
    k: [f64; 2],
}

/// The guards: what each watches.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Guard {
    LiftOff(usize),
    /// A rolling wheel reaching its cone, to slip with sense `s`.
    Slip(usize, i8),
    /// The held pair reaching the pair's cone.
    PairSlip(i8),
    Grip(usize),
    Landing(usize),
    Lock(usize),
    /// The rolling pair's clutches (one guard for both).
    PairLock,
    Release(usize),
    PairRelease,
}

/// A recorded event: its time, its kind's name and the state after it.
#[derive(Debug, Clone)]
pub struct Event {
    pub t: f64,
    pub kind: &'static str,
    pub y: [f64; 8],
}

/// The body: mass properties, geometry and the drive.
#[derive(Debug, Clone)]
pub struct Body {
    mass: f64,
    inertia: f64,
    spin: f64,
    /// Axles from `G` in the frame's axes (front, rear), and the rotor axle.
    d: [[f64; 2]; 2],
    de: [f64; 2],
    rw: f64,
    mu: f64,
    f0: f64,
    w: f64,
    phi0: f64,
    /// Gravity's components along and normal to the ground, on the whole mass.
    gx: f64,
    gy: f64,
}

fn rot(theta: f64, v: [f64; 2]) -> [f64; 2] {
    let (s, c) = theta.sin_cos();
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

fn dot(a: &[f64; 5], b: &[f64; 5]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Solves `m x = r` (m rows) by Gaussian elimination with partial pivoting.
fn solve(mut m: Vec<Vec<f64>>, mut r: Vec<f64>) -> Vec<f64> {
    let n = r.len();
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs())).unwrap();
        m.swap(c, p);
        r.swap(c, p);
        assert!(m[c][c].abs() > 1e-300, "singular constraint rows");
        for i in c + 1..n {
            let f = m[i][c] / m[c][c];
            let pivot_row = m[c].clone();
            for (x, p) in m[i].iter_mut().zip(&pivot_row).skip(c) {
                *x -= f * p;
            }
            r[i] -= f * r[c];
        }
    }
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|j| m[i][j] * x[j]).sum();
        x[i] = (r[i] - s) / m[i][i];
    }
    x
}

fn velocity(y: &[f64; 8]) -> [f64; 5] {
    [y[1], y[3], y[5], y[6], y[7]]
}

fn set_velocity(y: &mut [f64; 8], u: &[f64; 5]) {
    y[1] = u[0];
    y[3] = u[1];
    y[5] = u[2];
    y[6] = u[3];
    y[7] = u[4];
}

impl Body {
    pub fn new(p: &Params) -> Body {
        let (a, h, l) = (AXLE_BELOW_CENTRE, p.exciter_height, p.wheelbase);
        let mass = p.m1 + p.m2 + 4.0 * p.wheel_mass;
        let g = (p.m2 * h - 4.0 * p.wheel_mass * a) / mass;
        let e = a + g;
        let inertia = p.pitch_inertia
            + p.m1 * g * g
            + p.m2 * (h - g).powi(2)
            + 4.0 * p.wheel_mass * (l * l / 4.0 + e * e);
        let w = 2.0 * std::f64::consts::PI * p.frequency_hz;
        let alpha = p.incline_deg.to_radians();
        Body {
            mass,
            inertia,
            spin: 2.0 * 0.4 * p.wheel_mass * p.wheel_radius.powi(2),
            d: [[l / 2.0, -e], [-l / 2.0, -e]],
            de: [0.0, h - g],
            rw: p.wheel_radius,
            mu: p.friction,
            f0: p.m2 * p.r * w * w,
            w,
            phi0: p.phase_rad,
            gx: mass * p.g * alpha.sin(),
            gy: mass * p.g * alpha.cos(),
        }
    }

    fn minv(&self) -> [f64; 5] {
        [1.0 / self.mass, 1.0 / self.mass, 1.0 / self.inertia, 1.0 / self.spin, 1.0 / self.spin]
    }

    /// Axle `i` from `G` at pitch `theta`.
    fn axle(&self, i: usize, theta: f64) -> [f64; 2] {
        rot(theta, self.d[i])
    }

    /// Wheel `i`'s clearance above the floor.
    fn clearance(&self, i: usize, y: &[f64; 8]) -> f64 {
        y[2] + self.axle(i, y[4])[1] - self.d[i][1]
    }

    fn normal_row(&self, i: usize, y: &[f64; 8]) -> ([f64; 5], f64) {
        let di = self.axle(i, y[4]);
        ([0.0, 1.0, di[0], 0.0, 0.0], y[5] * y[5] * di[1])
    }

    fn tangent_row(&self, i: usize, y: &[f64; 8]) -> ([f64; 5], f64) {
        let di = self.axle(i, y[4]);
        let mut a = [1.0, 0.0, -di[1], 0.0, 0.0];
        a[3 + i] = -self.rw;
        (a, y[5] * y[5] * di[0])
    }

    fn clutch_row(i: usize) -> [f64; 5] {
        let mut a = [0.0, 0.0, 1.0, 0.0, 0.0];
        a[3 + i] = 1.0;
        a
    }

    /// Slip speed `t_i u` of wheel `i`'s rim on the floor.
    fn slip_speed(&self, i: usize, y: &[f64; 8]) -> f64 {
        dot(&self.tangent_row(i, y).0, &velocity(y))
    }

    /// Clutch `i`'s forward speed `r_w (omega_i + Omega)`.
    fn clutch_speed(&self, i: usize, y: &[f64; 8]) -> f64 {
        self.rw * (y[6 + i] + y[5])
    }

    /// The rows of `mode` at `y`.
    fn rows(&self, mode: &Mode, y: &[f64; 8]) -> Vec<Row> {
        let mut rows = Vec::with_capacity(5);
        for i in 0..2 {
            let (n, nb) = self.normal_row(i, y);
            let (t, tb) = self.tangent_row(i, y);
            match mode.wheel[i] {
                Wheel::Off => {}
                Wheel::Roll => {
                    rows.push(Row { a: n, b: n, rhs: nb, tag: Tag::Normal(i) });
                    rows.push(Row { a: t, b: t, rhs: tb, tag: Tag::Tangent(i) });
                }
                Wheel::Slip(s) => {
                    let mut b = n;
                    for k in 0..5 {
                        b[k] -= s as f64 * self.mu * t[k];
                    }
                    rows.push(Row { a: n, b, rhs: nb, tag: Tag::Normal(i) });
                }
            }
        }
        if mode.held() {
            let c = [0.0, 0.0, 2.0, 1.0, 1.0];
            rows.push(Row { a: c, b: c, rhs: 0.0, tag: Tag::ClutchPair });
        } else {
            for i in 0..2 {
                if mode.locked[i] {
                    let c = Self::clutch_row(i);
                    rows.push(Row { a: c, b: c, rhs: 0.0, tag: Tag::Clutch(i) });
                }
            }
        }
        rows
    }

    /// The applied forces `Q` at `(t, y)`.
    fn applied(&self, t: f64, y: &[f64; 8]) -> [f64; 5] {
        let phi = self.w * t + self.phi0;
        let (fx, fy) = (self.f0 * phi.cos(), self.f0 * phi.sin());
        let de = rot(y[4], self.de);
        [fx - self.gx, fy - self.gy, de[0] * fy - de[1] * fx, 0.0, 0.0]
    }

    /// `S lambda = r` with `S = A M^-1 B^T`.
    fn delassus(&self, rows: &[Row]) -> Vec<Vec<f64>> {
        let minv = self.minv();
        rows.iter()
            .map(|ri| rows.iter().map(|rj| (0..5).map(|k| ri.a[k] * minv[k] * rj.b[k]).sum()).collect())
            .collect()
    }

    /// The accelerations and reactions of `mode` at `(t, y)`.
    pub fn eval(&self, mode: &Mode, t: f64, y: &[f64; 8]) -> Eval {
        let rows = self.rows(mode, y);
        let q = self.applied(t, y);
        let minv = self.minv();
        let r: Vec<f64> =
            rows.iter().map(|row| row.rhs - (0..5).map(|k| row.a[k] * minv[k] * q[k]).sum::<f64>()).collect();
        let lambda = if rows.is_empty() { Vec::new() } else { solve(self.delassus(&rows), r) };
        let mut f = q;
        let mut ev = Eval::default();
        for (row, l) in rows.iter().zip(&lambda) {
            for (fk, bk) in f.iter_mut().zip(&row.b) {
                *fk += bk * l;
            }
            match row.tag {
                Tag::Normal(i) => {
                    ev.n[i] = *l;
                    if let Wheel::Slip(s) = mode.wheel[i] {
                        ev.t[i] = -(s as f64) * self.mu * l;
                    }
                }
                Tag::Tangent(i) => ev.t[i] = *l,
                Tag::Clutch(i) => ev.k[i] = *l,
                Tag::ClutchPair => ev.k = [*l, *l],
            }
        }
        for k in 0..5 {
            ev.du[k] = minv[k] * f[k];
        }
        ev
    }

    fn deriv(&self, mode: &Mode, t: f64, y: &[f64; 8]) -> [f64; 8] {
        let du = self.eval(mode, t, y).du;
        [y[1], du[0], y[3], du[1], y[5], du[2], du[3], du[4]]
    }

    /// One Runge–Kutta step of size `h` from `(t, y)` in `mode`.
    fn step(&self, mode: &Mode, t: f64, y: &[f64; 8], h: f64) -> [f64; 8] {
        let mut k = [[0.0; 8]; 7];
        for s in 0..7 {
            let mut ys = *y;
            for (j, kj) in k.iter().enumerate().take(s) {
                for c in 0..8 {
                    ys[c] += h * A[s][j] * kj[c];
                }
            }
            k[s] = self.deriv(mode, t + C[s] * h, &ys);
        }
        let mut out = *y;
        for (s, ks) in k.iter().enumerate() {
            for c in 0..8 {
                out[c] += h * B[s] * ks[c];
            }
        }
        out
    }

    /// The guards of `mode` at `(t, y)`: each one's value, and for the landing and lock guards
    /// their rate (so that a dip below zero between two step ends is found at its minimum).
    fn guards(&self, mode: &Mode, t: f64, y: &[f64; 8]) -> Vec<(Guard, f64, Option<f64>)> {
        let ev = self.eval(mode, t, y);
        let mut g = Vec::new();
        let mu = self.mu;
        if mode.held() {
            let (n, tt) = (ev.n[0] + ev.n[1], ev.t[0] + ev.t[1]);
            g.push((Guard::LiftOff(0), ev.n[0] + CONSISTENT, None));
            g.push((Guard::LiftOff(1), ev.n[1] + CONSISTENT, None));
            g.push((Guard::PairSlip(-1), mu * n - tt, None));
            g.push((Guard::PairSlip(1), mu * n + tt, None));
            g.push((Guard::PairRelease, ev.k[0], None));
            return g;
        }
        for i in 0..2 {
            match mode.wheel[i] {
                Wheel::Roll => {
                    g.push((Guard::LiftOff(i), ev.n[i] + CONSISTENT, None));
                    g.push((Guard::Slip(i, -1), mu * ev.n[i] - ev.t[i], None));
                    g.push((Guard::Slip(i, 1), mu * ev.n[i] + ev.t[i], None));
                }
                Wheel::Slip(s) => {
                    g.push((Guard::LiftOff(i), ev.n[i] + CONSISTENT, None));
                    g.push((Guard::Grip(i), s as f64 * self.slip_speed(i, y) + D, None));
                }
                Wheel::Off => {
                    let rate = dot(&self.normal_row(i, y).0, &velocity(y));
                    g.push((Guard::Landing(i), self.clearance(i, y) + D, Some(rate)));
                }
            }
        }
        if mode.both_rolling() {
            let rate = self.rw * (ev.du[3] + ev.du[2]);
            g.push((Guard::PairLock, self.clutch_speed(0, y) + D, Some(rate)));
        } else {
            for i in 0..2 {
                if mode.locked[i] {
                    g.push((Guard::Release(i), ev.k[i], None));
                } else {
                    let rate = self.rw * (ev.du[3 + i] + ev.du[2]);
                    g.push((Guard::Lock(i), self.clutch_speed(i, y) + D, Some(rate)));
                }
            }
        }
        g
    }

    /// The plastic impulse onto `mode`'s rows: `M (u+ - u-) = B^T L`, `A u+ = 0`; the impulses
    /// by tag.
    fn project(&self, mode: &Mode, y: &mut [f64; 8]) -> Vec<(Tag, f64)> {
        let rows = self.rows(mode, y);
        if rows.is_empty() {
            return Vec::new();
        }
        let u = velocity(y);
        let r: Vec<f64> = rows.iter().map(|row| -dot(&row.a, &u)).collect();
        let l = solve(self.delassus(&rows), r);
        let minv = self.minv();
        let mut up = u;
        for (row, li) in rows.iter().zip(&l) {
            for k in 0..5 {
                up[k] += minv[k] * row.b[k] * li;
            }
        }
        set_velocity(y, &up);
        rows.iter().map(|r| r.tag).zip(l).collect()
    }

    /// Whether `mode` may hold at `y` by its velocities: rolling rims, locked clutches at rest,
    /// slipping rims not moving against their sense.
    fn admissible(&self, mode: &Mode, y: &[f64; 8]) -> bool {
        (0..2).all(|i| {
            let ok_wheel = match mode.wheel[i] {
                Wheel::Off => true,
                Wheel::Roll => self.slip_speed(i, y).abs() <= AT_REST,
                Wheel::Slip(s) => s as f64 * self.slip_speed(i, y) >= -AT_REST,
            };
            ok_wheel && (!mode.locked[i] || self.clutch_speed(i, y).abs() <= AT_REST)
        })
    }

    /// Whether `mode` is consistent at `(t, y)` (its velocities on its rows): the conditions of
    /// the active rows, and of the inactive contacts and clutches at their boundary.
    fn consistent(&self, mode: &Mode, t: f64, y: &[f64; 8]) -> bool {
        let ev = self.eval(mode, t, y);
        let u = velocity(y);
        for i in 0..2 {
            let di = self.axle(i, y[4]);
            match mode.wheel[i] {
                Wheel::Off => {
                    let at_floor = self.clearance(i, y).abs() <= 2.0 * D;
                    let rate = dot(&self.normal_row(i, y).0, &u);
                    let accel = ev.du[1] + ev.du[2] * di[0] - y[5] * y[5] * di[1];
                    if at_floor && rate.abs() <= AT_REST && accel < -CONSISTENT {
                        return false;
                    }
                }
                Wheel::Roll | Wheel::Slip(_) => {
                    if ev.n[i] < -CONSISTENT {
                        return false;
                    }
                }
            }
            match mode.wheel[i] {
                Wheel::Roll if !mode.held() && self.mu * ev.n[i] - ev.t[i].abs() < -CONSISTENT => {
                    return false;
                }
                Wheel::Slip(s) => {
                    let v = self.slip_speed(i, y);
                    let accel = ev.du[0] - ev.du[2] * di[1] - self.rw * ev.du[3 + i] - y[5] * y[5] * di[0];
                    if v.abs() <= AT_REST && (s as f64) * accel < -CONSISTENT {
                        return false;
                    }
                }
                _ => {}
            }
            if mode.locked[i] {
                if ev.k[i] < -CONSISTENT {
                    return false;
                }
            } else if self.clutch_speed(i, y).abs() <= AT_REST && ev.du[3 + i] + ev.du[2] < -CONSISTENT {
                return false;
            }
        }
        if mode.held() {
            let (n, tt) = (ev.n[0] + ev.n[1], ev.t[0] + ev.t[1]);
            if self.mu * n - tt.abs() < -CONSISTENT {
                return false;
            }
        }
        true
    }

    /// The consistent mode nearest `target` among those that differ from it in the elements
    /// that are active in `target` or `current` (the wheels on the floor, the locked clutches);
    /// `y`'s velocities are first brought onto `target`'s rows, and a body on both wheels is
    /// put back level on the floor.
    fn select(&self, current: &Mode, target: &Mode, t: f64, y: &mut [f64; 8]) -> Mode {
        let mut rows_of = *target;
        if !rows_of.valid() {
            rows_of.locked = [true, true];
        }
        self.project(&rows_of, y);
        let wheel_options = |i: usize| -> Vec<Wheel> {
            if target.on_floor(i) || current.on_floor(i) {
                let mut o = vec![target.wheel[i]];
                for w in [Wheel::Roll, Wheel::Slip(1), Wheel::Slip(-1), Wheel::Off] {
                    if !o.contains(&w) {
                        o.push(w);
                    }
                }
                o
            } else {
                vec![target.wheel[i]]
            }
        };
        // Two rolling wheels' clutches are one element: a grip that leaves both wheels rolling
        // with one clutch locked lets the other lock with it (the docs leave this case open).
        let pair = target.both_rolling() && (target.locked.contains(&true) || current.locked.contains(&true));
        let clutch_options = |i: usize| -> Vec<bool> {
            if target.locked[i] || current.locked[i] || pair {
                vec![target.locked[i], !target.locked[i]]
            } else {
                vec![false]
            }
        };
        let mut candidates = Vec::new();
        for wf in wheel_options(0) {
            for wr in wheel_options(1) {
                for lf in clutch_options(0) {
                    for lr in clutch_options(1) {
                        let m = Mode { wheel: [wf, wr], locked: [lf, lr] };
                        if m.valid() {
                            candidates.push(m);
                        }
                    }
                }
            }
        }
        candidates.sort_by_key(|m| m.distance(target));
        let chosen = candidates
            .into_iter()
            .find(|m| self.admissible(m, y) && self.consistent(m, t, y))
            .unwrap_or_else(|| panic!("no consistent mode at t = {t} near {target:?}, y = {y:?}"));
        self.project(&chosen, y);
        if chosen.on_floor(0) && chosen.on_floor(1) {
            y[2] = 0.0;
            y[4] = 0.0;
        }
        chosen
    }

    /// The plastic landing of wheel `i` from `mode`: the impulses of the landing wheel's rows,
    /// the other wheel's if on the floor, and each clutch, solved together; the mode they leave
    /// (before the motion's own mode is chosen).
    fn land(&self, mode: &Mode, i: usize, y: &mut [f64; 8]) -> Mode {
        let j = 1 - i;
        let mut nominal = *mode;
        nominal.wheel[i] = Wheel::Roll;
        let mut options_j = vec![mode.wheel[j]];
        if mode.on_floor(j) {
            for w in [Wheel::Roll, Wheel::Slip(1), Wheel::Slip(-1), Wheel::Off] {
                if !options_j.contains(&w) {
                    options_j.push(w);
                }
            }
        }
        let mut candidates = Vec::new();
        for wi in [Wheel::Roll, Wheel::Slip(1), Wheel::Slip(-1)] {
            for &wj in &options_j {
                for lf in [mode.locked[0], !mode.locked[0]] {
                    for lr in [mode.locked[1], !mode.locked[1]] {
                        let mut m = Mode { wheel: [Wheel::Off; 2], locked: [lf, lr] };
                        m.wheel[i] = wi;
                        m.wheel[j] = wj;
                        if m.valid() {
                            candidates.push(m);
                        }
                    }
                }
            }
        }
        candidates.sort_by_key(|m| m.distance(&nominal));
        let before = *y;
        for m in candidates {
            let mut trial = before;
            let impulses = self.project(&m, &mut trial);
            let ok_impulses = impulses.iter().all(|&(tag, l)| match tag {
                Tag::Normal(_) | Tag::Clutch(_) | Tag::ClutchPair => l >= -CONSISTENT,
                Tag::Tangent(k) => {
                    let ln = impulses.iter().find(|(t, _)| *t == Tag::Normal(k)).unwrap().1;
                    l.abs() <= self.mu * ln + CONSISTENT
                }
            });
            let ok_slip = (0..2).all(|k| match m.wheel[k] {
                Wheel::Slip(s) => s as f64 * self.slip_speed(k, &trial) >= -AT_REST,
                _ => true,
            });
            let ok_open = m.on_floor(j)
                || !mode.on_floor(j)
                || dot(&self.normal_row(j, &trial).0, &velocity(&trial)) >= -AT_REST;
            let ok_free = (0..2).all(|k| m.locked[k] || self.clutch_speed(k, &trial) >= -AT_REST);
            if ok_impulses && ok_slip && ok_open && ok_free {
                *y = trial;
                // The landing wheel is put on the floor from the depth `d` it was found at.
                y[2] -= self.clearance(i, y);
                return m;
            }
        }
        panic!("no consistent landing impulse of wheel {i} from {mode:?} at {before:?}");
    }

    /// The event at `(t, y)` of `guard` in `mode`: the next mode, `y` after the jump, and the
    /// event's name.
    fn switch(&self, mode: &Mode, guard: Guard, t: f64, y: &mut [f64; 8]) -> (Mode, &'static str) {
        let mut target = *mode;
        let kind = match guard {
            Guard::LiftOff(i) => {
                target.wheel[i] = Wheel::Off;
                if mode.on_floor(1 - i) {
                    "wheel_lift_off"
                } else {
                    "lift_off"
                }
            }
            Guard::Slip(i, s) => {
                target.wheel[i] = Wheel::Slip(s);
                "wheel_slip"
            }
            Guard::PairSlip(s) => {
                target.wheel = [Wheel::Slip(s); 2];
                "wheel_slip"
            }
            Guard::Grip(i) => {
                target.wheel[i] = Wheel::Roll;
                "wheel_grip"
            }
            Guard::Landing(i) => {
                let kind = if mode.on_floor(1 - i) { "wheel_landing" } else { "landing" };
                target = self.land(mode, i, y);
                kind
            }
            Guard::Lock(i) => {
                target.locked[i] = true;
                "clutch_lock"
            }
            Guard::PairLock => {
                target.locked = [true, true];
                "clutch_lock"
            }
            Guard::Release(i) => {
                target.locked[i] = false;
                "clutch_release"
            }
            Guard::PairRelease => {
                target.locked = [false, false];
                "clutch_release"
            }
        };
        let next = self.select(mode, &target, t, y);
        let kind = match guard {
            Guard::Lock(i) if !next.locked[i] => "clutch_graze",
            Guard::PairLock if next.locked != [true, true] => "clutch_graze",
            // A touch-down from flight that leaves no wheel on the floor.
            Guard::Landing(_) if kind == "landing" && !next.on_floor(0) && !next.on_floor(1) => "wheel_touch",
            // A wheel landing beside the other that leaves neither on the floor: the body leaves.
            Guard::Landing(_) if !next.on_floor(0) && !next.on_floor(1) => "lift_off",
            _ => kind,
        };
        (next, kind)
    }

    /// Bisection on `tau` in `(lo, hi]` of `f(step(tau))`, with `f(lo) > 0 >= f(hi)`: the
    /// crossed end.
    fn bisect(
        &self,
        mode: &Mode,
        t: f64,
        y: &[f64; 8],
        mut lo: f64,
        mut hi: f64,
        f: impl Fn(f64, &[f64; 8]) -> f64,
    ) -> f64 {
        while hi - lo > TIME_TOL {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if f(t + mid, &self.step(mode, t, y, mid)) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        hi
    }

    /// The first guard of `mode` crossed in the step `[t, t + h]` from `y`: its step fraction
    /// `tau` (the crossed side) and the guard.
    fn first_crossing(
        &self,
        mode: &Mode,
        t: f64,
        y: &[f64; 8],
        h: f64,
        y1: &[f64; 8],
    ) -> Option<(f64, Guard)> {
        let g0 = self.guards(mode, t, y);
        let g1 = self.guards(mode, t + h, y1);
        let mut first: Option<(f64, Guard)> = None;
        for (k, &(guard, v0, rate0)) in g0.iter().enumerate() {
            let (_, v1, rate1) = g1[k];
            let value = |tt: f64, yy: &[f64; 8]| {
                self.guards(mode, tt, yy).into_iter().find(|g| g.0 == guard).unwrap().1
            };
            if v0 <= 0.0 {
                continue;
            }
            let mut hi = None;
            if v1 <= 0.0 {
                hi = Some(h);
            } else if let (Some(r0), Some(r1)) = (rate0, rate1) {
                if r0 < 0.0 && r1 > 0.0 {
                    // The guard's minimum in the step: a crossing and return if it dips below.
                    let rate = |tt: f64, yy: &[f64; 8]| {
                        -self.guards(mode, tt, yy).into_iter().find(|g| g.0 == guard).unwrap().2.unwrap()
                    };
                    let tm = self.bisect(mode, t, y, 0.0, h, rate);
                    if value(t + tm, &self.step(mode, t, y, tm)) <= 0.0 {
                        hi = Some(tm);
                    }
                }
            }
            if let Some(hi) = hi {
                let tau = self.bisect(mode, t, y, 0.0, hi, value);
                if first.is_none_or(|(t0, _)| tau < t0) {
                    first = Some((tau, guard));
                }
            }
        }
        first
    }
}

/// A reference run: the states at `times` and the events, with steps of at most `h_max`.
#[derive(Debug)]
pub struct Run {
    pub samples: Vec<[f64; 8]>,
    pub events: Vec<Event>,
}

/// Runs the body from rest at `t = 0` to `t_end` with steps of at most `h_max`, recording
/// the states at the increasing `times`.
pub fn run(p: &Params, t_end: f64, times: &[f64], h_max: f64) -> Run {
    let body = Body::new(p);
    let mut y = [0.0; 8];
    // From rest every element may change: the wheels are on the floor, the clutches at rest.
    let free = Mode { wheel: [Wheel::Roll; 2], locked: [false; 2] };
    let mut t = 0.0;
    let mut mode = body.select(&Mode { locked: [true; 2], ..free }, &free, t, &mut y);
    let mut out = Run { samples: Vec::new(), events: Vec::new() };
    let mut next = 0;
    while next < times.len() && times[next] <= t {
        out.samples.push(y);
        next += 1;
    }
    while t < t_end {
        let stop = if next < times.len() { times[next].min(t_end) } else { t_end };
        let h = h_max.min(stop - t);
        let y1 = body.step(&mode, t, &y, h);
        if let Some((tau, guard)) = body.first_crossing(&mode, t, &y, h, &y1) {
            let mut ye = body.step(&mode, t, &y, tau);
            t += tau;
            let (m, kind) = body.switch(&mode, guard, t, &mut ye);
            mode = m;
            y = ye;
            out.events.push(Event { t, kind, y });
            continue;
        }
        y = y1;
        t = if h == stop - t { stop } else { t + h };
        while next < times.len() && times[next] <= t {
            out.samples.push(y);
            next += 1;
        }
    }
    out
}
