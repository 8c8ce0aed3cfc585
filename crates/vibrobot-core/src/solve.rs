//! The one entry to every solver: [`simulate`] runs a hybrid system with the Runge–Kutta
//! driver ([`crate::driver`]) or the exact solver ([`crate::exact`]), as the options' method
//! says. It sits above both, so neither imports the other.

use crate::driver::{Driver, Observer, Options, Outcome};
use crate::error::SimError;
use crate::hybrid::HybridSystem;
use crate::stepper::Method;

/// Integrates `sys` from `(t0, y0)` to `t_end`, reporting steps and events to `obs`: with
/// the Runge–Kutta pair of the options, or with [`crate::exact`] for [`Method::Exact`]
/// ([`Method::Auto`]: whichever [`Method::for_system`] picks; the outcome's
/// [`crate::driver::Stats::method`] says which ran).
pub fn simulate<S: HybridSystem, O: Observer<S>>(
    sys: &S,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    opts: &Options,
    obs: &mut O,
) -> Result<Outcome<S::Mode>, SimError> {
    match opts.method.for_system(sys) {
        Method::Exact => crate::exact::simulate(sys, t0, y0, t_end, opts, obs),
        m if m == opts.method => Driver::new(sys, t0, y0, t_end, opts, obs)?.run(),
        m => Driver::new(sys, t0, y0, t_end, &Options { method: m, ..opts.clone() }, obs)?.run(),
    }
}
