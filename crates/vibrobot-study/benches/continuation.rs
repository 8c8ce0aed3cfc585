//! `cargo bench -p vibrobot-study --bench continuation`: the continuation of the damped
//! solenoid over 2-12 Hz against the brute-force sweep that gives the same stable speeds.
//!
//! 1. Wall time of `continue_orbit` (best of 5, one thread; target < 1 s with >= 200 points),
//!    of the period-1 branch alone and with the switch onto the period-2 branches.
//! 2. Work: excitation periods simulated by the continuation, against those of steady-state
//!    runs from rest (what `vibrobot sweep` does) at every stable branch point, at state
//!    tolerances 1e-7..1e-11: at each, how many points give the branch's speed to 1e-8
//!    relative and the periods spent; and an oracle that takes each point's cheapest
//!    agreeing tolerance (a lower bound of the sweep's work). Target: >= 20 times fewer
//!    periods.

use std::path::Path;
use std::time::Instant;

use vibrobot_core::orbit::Stability;
use vibrobot_core::spec::Value;
use vibrobot_core::steady::{Periodicity, SteadyOptions};
use vibrobot_scenario::{Model, Scenario};
use vibrobot_study::continuation::{continue_orbit, Branch, ContinuationOptions};

const KEY: &str = "excitation.frequency_hz";

fn damped() -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/solenoid_damped.toml");
    Scenario::load(&path, &[]).unwrap()
}

const STATE_TOLS: [f64; 5] = [1e-7, 1e-8, 1e-9, 1e-10, 1e-11];

/// For each of [`STATE_TOLS`]: the periods a steady-state run from rest at `f` takes, and
/// whether it gives period 1 at `speed` to 1e-8 relative.
fn brute_force(base: &Scenario, f: f64, speed: f64) -> Vec<(f64, bool)> {
    let mut s = base.clone();
    s.set(KEY, Value::Real(f)).unwrap();
    let (model, _) = Model::from_scenario(&s).unwrap();
    STATE_TOLS
        .iter()
        .map(|&state_tol| {
            let sopts = SteadyOptions { t_max: 300.0, state_tol, ..SteadyOptions::default() };
            let st = model.steady(None, &s.options(), &sopts, false).unwrap();
            let agrees = (st.steady_mean_speed_m_s - speed).abs() <= 1e-8 * speed.abs();
            (st.t_end_s / model.period(), agrees && st.periodicity == Periodicity::Periodic(1))
        })
        .collect()
}

fn main() {
    let base = damped();
    let timed = |switch: bool| -> (f64, Vec<Branch>) {
        let opts = ContinuationOptions { switch, ..ContinuationOptions::new(KEY, 2.0, 12.0) };
        let mut best = f64::INFINITY;
        let mut branches = Vec::new();
        for _ in 0..5 {
            let t0 = Instant::now();
            branches = continue_orbit(&base, &opts).unwrap();
            best = best.min(t0.elapsed().as_secs_f64());
        }
        (best, branches)
    };
    let (best_switched, switched) = timed(true);
    let points: usize = switched.iter().map(|b| b.points.len()).sum();
    let periods: f64 = switched.iter().map(|b| b.periods_simulated).sum();
    println!(
        "with switching: {} branches, {points} points in {best_switched:.3} s (best of 5), {periods:.0} periods simulated",
        switched.len()
    );
    for b in &switched {
        println!(
            "  {}: {} points, {:.0} periods, stopped: {:?}",
            b.name,
            b.points.len(),
            b.periods_simulated,
            b.stopped
        );
    }
    let (best, mut branches) = timed(false);
    let branch = branches.remove(0);
    let stable: Vec<_> = branch.points.iter().filter(|p| p.stability == Stability::Stable).collect();
    println!(
        "period-1 branch alone: {} points ({} stable) over 2-12 Hz in {:.3} s (best of 5), {:.0} periods simulated",
        branch.points.len(),
        stable.len(),
        best,
        branch.periods_simulated
    );
    let t0 = Instant::now();
    let runs: Vec<Vec<(f64, bool)>> =
        stable.iter().map(|p| brute_force(&base, p.parameter, p.mean_speed_m_s)).collect();
    println!(
        "brute force from rest at the {} stable points ({:.1} s):",
        stable.len(),
        t0.elapsed().as_secs_f64()
    );
    // One sweep at one state tolerance, as `vibrobot sweep` runs.
    for (k, tol) in STATE_TOLS.iter().enumerate() {
        let periods: f64 = runs.iter().map(|r| r[k].0).sum();
        let agree = runs.iter().filter(|r| r[k].1).count();
        println!(
            "  state_tol {tol:e}: {agree} points agree to 1e-8, {periods:.0} periods ({:.1} x the continuation's)",
            periods / branch.periods_simulated
        );
    }
    // An oracle that knows each point's cheapest tolerance that agrees.
    let cheapest: Vec<Option<f64>> = runs.iter().map(|r| r.iter().find(|x| x.1).map(|x| x.0)).collect();
    let periods: f64 = cheapest.iter().flatten().sum();
    println!(
        "  cheapest agreeing tolerance per point (oracle): {} points, {periods:.0} periods ({:.1} x)",
        cheapest.iter().flatten().count(),
        periods / branch.periods_simulated
    );
    let missed: Vec<f64> =
        stable.iter().zip(&cheapest).filter(|(_, c)| c.is_none()).map(|(p, _)| p.parameter).collect();
    if !missed.is_empty() {
        println!("  never reproduced from rest (another attractor, or slow decay) at {KEY} = {missed:.4?}");
    }
}
