//! The exact solver (`simulation.method = "exact"`): closed-form flows of the robots that are
//! linear within each mode, and certified location of the first event.
//!
//! # The linear system of a mode
//!
//! Within a mode the force-driven solenoid robot with the linear buffer and the
//! constant-speed centrifugal robot are linear ODEs with constant coefficients driven by a
//! harmonic (or, for the square and pulse waveforms, constant) force. With the augmented state
//! `z = [y, cos(w t), sin(w t), 1]` each mode is `z' = A z` and each guard is `g_i = c_i^T z`:
//!
//! ```text
//! A = [ A_y  p  q  b ]     y' = A_y y + p cos(w t) + q sin(w t) + b   (the model's rhs)
//!     [ 0    0 -w  0 ]     (cos w t)' = -w sin(w t)
//!     [ 0    w  0  0 ]     (sin w t)' =  w cos(w t)
//!     [ 0    0  0  0 ]     1' = 0
//! ```
//!
//! For the solenoid robot (state `x1, v1, x2, v2`, `d = x2 - x1`, `F(t) = F0 cos(w t + phi)`
//! or the piece's level, slope force per unit mass `g_s = g sin(alpha)`, `k = k1 + k2`,
//! `c = c1 + c2` and the buffer's constant `-k2 delta0` while the contact is closed, `k = k1`,
//! `c = c1` open or clamped):
//!
//! ```text
//! x1' = v1
//! v1' = (F + k d + c (v2 - v1) [+ k2 delta0 term] - m1 g_s - F_r - c_r v1) / M_b   clutch rolling
//! v1' = 0                                                                        clutch held
//! x2' = v2
//! v2' = (-F - k d - c (v2 - v1) [- buffer constant]) / m2 - g_s
//! ```
//!
//! and for the centrifugal robot (state `x1, v1`, `M = m1 + m2`): `x1' = v1`,
//! `v1' = (m2 r w^2 cos(w t + phi) - M g_s - F_r - c_r v1) / M` rolling, `0` held. The guards
//! (`v1`, the drive `D = N - F_r` and its rate, the penetration `d - delta0`, the buffer law
//! `k2 delta + c2 delta'`) are affine in `z` too. The matrices are not written here a second
//! time: [`system::Affine::of`] reads them off the model's own `rhs` and `guard_values`,
//! which a model opts into with [`crate::hybrid::HybridSystem::linear_in_modes`], and checks
//! them at a generic point.
//!
//! # The flow
//!
//! Each mode's `A` is balanced (`D^-1 A D`, `D` diagonal powers of two) and its substep is
//! `h = THETA / |D^-1 A D|_inf` (at most the model's step bound). On a substep from `z0`,
//! `z(t0 + s h) = sum_{k <= K} s^k T_k z0` with `T_k = (A h)^k / k!`, `K =`
//! [`system::DEGREE`]; the matrices are computed once per mode and reused. The truncation
//! error is below `tail(THETA) |D^-1 z0|_inf` (2.4e-18 relative, [`system::tail`]), far
//! below the round-off of one step; the forcing components of `z` are reset from `t` at every
//! substep, so its phase does not drift.
//!
//! # The guarantee of event location
//!
//! On each substep each guard is the polynomial `P_i(s) = sum_k s^k c_i^T T_k z0`, within
//! `R_i = |c_i^T D|_1 tail(THETA) |D^-1 z0|_inf` of the exact guard
//! (`ModeFlow::remainder` in `flow.rs`). For each guard, oriented so that a crossing is `P` rising
//! through zero, `first_crossing` (in `roots.rs`) covers the substep by pieces, halving left first;
//! on each piece enclosures of `P`, `P'` and `P''` from its shifted coefficients (quadratic
//! bounds of the tail, widened for rounding) decide one of:
//! - `P <= 0` throughout (no crossing), or `P` monotone (the ends decide), or `P` convex (the
//!   maximum is at an end);
//! - `P` concave: the slope falls through zero at most once; that root (a graze, a
//!   tangency) is located and `P` tested there;
//! - otherwise the piece is halved.
//!
//! **Guarantee.** Assuming the model's premise (its rhs and guards affine in `z` within
//! each mode, checked at a generic point), every crossing of `P_i` on the substep is found
//! and the first is returned, located by ITP to four ulps of `t` (the option `event_tol` is the Runge–Kutta
//! driver's), except an excursion past the surface that lasts less than that; the exact guard
//! differs from `P_i` by at most `R_i` plus the rounding of its coefficients (about `1e-16`
//! relative), so every excursion of the exact guard deeper than that is an excursion of
//! `P_i`. A search that does not decide within 4096 pieces stops the run with
//! [`crate::SimError::Uncertified`]; nothing is silently skipped. There is no step-size
//! control and no tolerance on the flow: `rtol` and `atol` are not used.
//!
//! Jumps, restarts, carried guard values, breakpoints and the chattering guard follow the
//! Runge–Kutta driver ([`crate::driver`]); observers see each substep as a
//! [`crate::Segment`] whose `eval` is the closed form.
//!
//! What it covers: see each model's `linear_in_modes`; anything else is refused with
//! [`crate::SimError::Unsupported`] naming the setting.

mod flow;
mod poly;
mod roots;
mod run;
pub mod system;

pub use run::simulate;
