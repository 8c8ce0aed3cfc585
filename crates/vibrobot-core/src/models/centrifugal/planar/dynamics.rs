//! The planar body's constrained motion in one mode: the constraint rows of its contacts,
//! rolling wheels and locked clutches, the directions of their forces, and their multipliers,
//! at the level of accelerations (the reactions) and of velocities (the plastic impulses).
//! The equations are in the module documentation of [`super`].

use super::frame::{Frame, Pose};
use super::modes::{Contact, PlanarMode};

/// Where the generalized velocities `u = (vx, vy, Omega, omega_f, omega_r)` sit in the state.
pub const U: [usize; 5] = [1, 3, 5, 6, 7];

/// Most rows a mode has: both contacts with their rolling rows, and the one clutch row of a
/// body held on both axles.
const MAX_ROWS: usize = 5;

/// A constraint row, named by what its multiplier is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Row {
    /// Wheel `i` on the floor; the multiplier is its normal load `N_i`, N.
    Normal(usize),
    /// Wheel `i` rolls without slipping; the multiplier is the floor's tangential force `T_i`
    /// on it, N.
    Rolling(usize),
    /// Clutch `i` locked; the multiplier is its torque `K_i` on the wheel, N m (forward > 0).
    Clutch(usize),
}

/// The rows `A u = 0` of a mode at one pose, the directions `B` of their forces (`B = A` but
/// for a slipping wheel's contact, whose force carries its friction), and the biases `-A' u`.
#[derive(Debug, Clone, Copy)]
pub struct Constraints {
    /// Each row's [`Row::slot`].
    slots: [u8; MAX_ROWS],
    a: [[f64; 5]; MAX_ROWS],
    /// The rows' forces as accelerations, `M^-1 B^T`.
    wb: [[f64; 5]; MAX_ROWS],
    bias: [f64; MAX_ROWS],
    n: usize,
    /// `M^-1`.
    minv: [f64; 5],
    /// `r_w` for a wheel that rolls with its clutch locked, whose rolling row is the frame's
    /// (see [`Constraints::of`]); 0 otherwise.
    frame_rolling: [f64; 2],
}

impl Row {
    /// Where the row's multiplier sits in [`Solution`].
    const fn slot(self) -> usize {
        match self {
            Row::Normal(i) => i,
            Row::Rolling(i) => 2 + i,
            Row::Clutch(i) => 4 + i,
        }
    }
}

/// A solution in one mode: the accelerations `du` (or the velocities after an impulse) and the
/// multipliers, by [`Row::slot`] (0 for the rows the mode does not have).
#[derive(Debug, Clone, Copy)]
pub struct Solution {
    pub du: [f64; 5],
    multipliers: [f64; 6],
}

impl Solution {
    /// The motion without rows (off the floor, the clutches free): `du = M^-1 q`.
    pub fn free(minv: &[f64; 5], q: &[f64; 5]) -> Solution {
        Solution { du: std::array::from_fn(|k| minv[k] * q[k]), multipliers: [0.0; 6] }
    }

    /// The multiplier of `row` (0 where the mode has no such row).
    pub fn multiplier(&self, row: Row) -> f64 {
        self.multipliers[row.slot()]
    }
}

/// The rolling row of wheel `i` at `pose`: `t_i u` is the speed of its rim over the floor.
pub fn rolling_row(frame: &Frame, pose: &Pose, i: usize) -> [f64; 5] {
    let mut t = [1.0, 0.0, -pose.axles[i][1], 0.0, 0.0];
    t[3 + i] = -frame.wheel_radius;
    t
}

impl Constraints {
    /// The rows of `mode` at `pose` for the pitch rate `pitch_rate`: per wheel on the floor its
    /// contact `vy + Omega D_ix = 0` (bias `Omega^2 D_iy`) and, rolling, `t_i u = vx - Omega D_iy
    /// - r_w omega_i = 0` (bias `Omega^2 D_ix`; slipping in sense `s`, the contact's force is
    ///   `N_i (n_i - s mu t_i)` instead); per locked clutch `omega_i + Omega = 0` (one row for a
    ///   body held on both axles, whose clutches turn alike). A rolling wheel with a locked
    ///   clutch takes `t_i + r_w c_i` (the frame's point at the contact at rest) for its rolling
    ///   row: both rows act on the wheel's small spin inertia `J`, and together they would make
    ///   `A M^-1 B^T` nearly singular by `1/J`; their multipliers are then `T_i` and
    ///   `K_i - r_w T_i`.
    pub fn of(frame: &Frame, pose: &Pose, mode: PlanarMode, pitch_rate: f64) -> Constraints {
        let minv = frame.inverse_mass();
        let mut c = Constraints {
            slots: [0; MAX_ROWS],
            a: [[0.0; 5]; MAX_ROWS],
            wb: [[0.0; 5]; MAX_ROWS],
            bias: [0.0; MAX_ROWS],
            n: 0,
            minv: *minv,
            frame_rolling: [0.0; 2],
        };
        let w2 = pitch_rate * pitch_rate;
        for (i, d) in pose.axles.iter().enumerate() {
            let sense = match mode.wheels[i].contact {
                Contact::Air => continue,
                Contact::Roll => None,
                Contact::Slip(s) => Some(f64::from(s)),
            };
            let normal = [0.0, 1.0, d[0], 0.0, 0.0];
            let mut t = rolling_row(frame, pose, i);
            match sense {
                None => {
                    c.push(Row::Normal(i), normal, normal, w2 * d[1], minv);
                    if mode.clutch_row(i) {
                        c.frame_rolling[i] = frame.wheel_radius;
                        (t[2], t[3 + i]) = (t[2] + frame.wheel_radius, 0.0);
                    }
                    c.push(Row::Rolling(i), t, t, w2 * d[0], minv);
                }
                Some(s) => {
                    let force = std::array::from_fn(|k| normal[k] - s * frame.friction * t[k]);
                    c.push(Row::Normal(i), normal, force, w2 * d[1], minv);
                }
            }
        }
        for i in (0..2).filter(|&i| mode.clutch_row(i)) {
            let mut clutch = [0.0, 0.0, 1.0, 0.0, 0.0];
            clutch[3 + i] = 1.0;
            c.push(Row::Clutch(i), clutch, clutch, 0.0, minv);
        }
        c
    }

    fn push(&mut self, row: Row, a: [f64; 5], b: [f64; 5], bias: f64, minv: &[f64; 5]) {
        let wb = std::array::from_fn(|k| minv[k] * b[k]);
        (self.slots[self.n], self.a[self.n], self.wb[self.n], self.bias[self.n]) =
            (row.slot() as u8, a, wb, bias);
        self.n += 1;
    }

    /// The accelerations under the applied generalized force `q` and the reactions:
    /// `M du = q + B^T lambda`, `A du = bias`.
    pub fn accelerate(&self, q: &[f64; 5]) -> Solution {
        let free: [f64; 5] = std::array::from_fn(|k| self.minv[k] * q[k]);
        let rhs = std::array::from_fn(|j| self.bias[j] - dot(&self.a[j], &free));
        self.solve(free, rhs)
    }

    /// The response to the generalized force `q` without the biases: `M du = q + B^T lambda`,
    /// `A du = 0` (where the rows stand still, the rates of the reactions for the rate of `q`).
    pub fn respond(&self, q: &[f64; 5]) -> Solution {
        let free: [f64; 5] = std::array::from_fn(|k| self.minv[k] * q[k]);
        let rhs = std::array::from_fn(|j| -dot(&self.a[j], &free));
        self.solve(free, rhs)
    }

    /// The velocities after the plastic impulses that bring `u` onto the rows:
    /// `M (u+ - u) = B^T Λ`, `A u+ = 0`.
    pub fn impulse(&self, u: &[f64; 5]) -> Solution {
        let rhs = std::array::from_fn(|j| -dot(&self.a[j], u));
        self.solve(*u, rhs)
    }

    /// The response to any applied force where the rows and their biases stand still (the
    /// body level on both axles): `du = P q`, `lambda = R q`, from the responses to unit forces.
    pub fn still(&self) -> Still {
        let mut still = Still { p: [[0.0; 5]; 5], r: [[0.0; 5]; 6] };
        for k in 0..5 {
            let mut q = [0.0; 5];
            q[k] = 1.0;
            let unit = self.respond(&q);
            for i in 0..5 {
                still.p[i][k] = unit.du[i];
            }
            for j in 0..6 {
                still.r[j][k] = unit.multipliers[j];
            }
        }
        still
    }

    /// `base + M^-1 B^T x` with `(A M^-1 B^T) x = rhs`.
    fn solve(&self, base: [f64; 5], rhs: [f64; MAX_ROWS]) -> Solution {
        let (n, wb) = (self.n, &self.wb);
        let mut s = [[0.0; MAX_ROWS]; MAX_ROWS];
        for (row, a) in s.iter_mut().zip(&self.a).take(n) {
            for (entry, w) in row.iter_mut().zip(wb).take(n) {
                *entry = dot(a, w);
            }
        }
        let mut x = rhs;
        lu_solve(&mut s, &mut x, n);
        let mut du = base;
        for (w, x) in wb.iter().zip(x).take(n) {
            for (v, w) in du.iter_mut().zip(w) {
                *v += w * x;
            }
        }
        let mut multipliers = [0.0; 6];
        for (slot, x) in self.slots[..n].iter().zip(x) {
            multipliers[usize::from(*slot)] = x;
        }
        for (i, rw) in self.frame_rolling.iter().enumerate() {
            multipliers[Row::Clutch(i).slot()] += rw * multipliers[Row::Rolling(i).slot()];
        }
        Solution { du, multipliers }
    }
}

/// A mode's response to the applied generalized force where its rows stand still
/// ([`Constraints::still`]).
#[derive(Debug, Clone, Copy)]
pub struct Still {
    p: [[f64; 5]; 5],
    /// By [`Row::slot`].
    r: [[f64; 5]; 6],
}

impl Still {
    /// The motion and the reactions under `q`.
    pub fn apply(&self, q: &[f64; 5]) -> Solution {
        Solution { du: self.p.map(|p| dot(&p, q)), multipliers: self.r.map(|r| dot(&r, q)) }
    }
}

fn dot(a: &[f64; 5], b: &[f64; 5]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Solves `S x = b` (the first `n` rows and columns) by Gaussian elimination with partial
/// pivoting, overwriting `b` with `x` and `S` with its factors.
fn lu_solve(s: &mut [[f64; MAX_ROWS]; MAX_ROWS], b: &mut [f64; MAX_ROWS], n: usize) {
    for j in 0..n {
        let p = (j..n).max_by(|&a, &c| s[a][j].abs().total_cmp(&s[c][j].abs())).unwrap_or(j);
        s.swap(j, p);
        b.swap(j, p);
        let (pivot, below) = s.split_at_mut(j + 1);
        let pivot = &pivot[j];
        for (i, row) in below.iter_mut().enumerate().take(n - j - 1) {
            let f = row[j] / pivot[j];
            for (x, p) in row[j..n].iter_mut().zip(&pivot[j..n]) {
                *x -= f * p;
            }
            b[j + 1 + i] -= f * b[j];
        }
    }
    for i in (0..n).rev() {
        b[i] = (b[i] - (i + 1..n).map(|k| s[i][k] * b[k]).sum::<f64>()) / s[i][i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lu_solves_a_small_system() {
        let mut s = [[0.0; MAX_ROWS]; MAX_ROWS];
        // S = [[1, 2, 0], [4, 5, 1], [0, 1, 3]], x = (1, -1, 2): b = (-1, 1, 5).
        s[0][..3].copy_from_slice(&[1.0, 2.0, 0.0]);
        s[1][..3].copy_from_slice(&[4.0, 5.0, 1.0]);
        s[2][..3].copy_from_slice(&[0.0, 1.0, 3.0]);
        let mut b = [-1.0, 1.0, 5.0, 0.0, 0.0];
        lu_solve(&mut s, &mut b, 3);
        for (x, want) in b.iter().zip([1.0, -1.0, 2.0]) {
            assert!((x - want).abs() < 1e-14, "{b:?}");
        }
    }
}
