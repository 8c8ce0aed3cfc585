//! `vibrobot orbit`: the periodic orbit near the attractor a simulation reaches from rest.

use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use vibrobot_core::orbit::OrbitOptions;
use vibrobot_core::steady::Periodicity;
use vibrobot_scenario::number::fixed;
use vibrobot_scenario::outdir::OutDir;
use vibrobot_study::orbit::{orbit_figures, orbit_json};
use vibrobot_study::StudyOptions;

use crate::out_path::default_out;

/// Samples of the orbit's time history.
const TRACE_SAMPLES: usize = 1000;

pub fn orbit(
    path: &Path,
    sets: &[String],
    multiple: Option<usize>,
    tol: f64,
    out: Option<PathBuf>,
) -> Result<()> {
    if !(tol.is_finite() && tol > 0.0) {
        bail!("--tol {tol}: must be a finite number > 0");
    }
    if multiple == Some(0) {
        bail!("--multiple 0: must be at least 1");
    }
    let (s, model) = crate::files::load_lumped(path, sets)?;
    // The attractor from rest is the start.
    let st = model
        .steady(None, &s.options(), &StudyOptions::default().steady(&s), false)
        .context("simulation failed")?;
    let found = match st.periodicity {
        Periodicity::Periodic(n) => Some(n),
        _ => None,
    };
    let n = match (multiple, found) {
        (Some(m), _) => m,
        (None, Some(n)) => n,
        (None, None) => bail!(
            "the motion from rest is {} within simulation.t_end_s = {} s: give --multiple n to look for a period-n orbit near where it ended",
            st.periodicity.label(),
            s.t_end()
        ),
    };
    let oopts = OrbitOptions { multiple: n, tol, ..OrbitOptions::default() };
    let orbit = model.orbit(&st.strobe_state, &s.options(), &oopts).context("no periodic orbit")?;
    let period = n as f64 * model.period();
    let (t, y) =
        model.trace(&orbit.state, period, &s.options(), TRACE_SAMPLES).context("simulation failed")?;
    let target = out.unwrap_or_else(|| default_out(path, Some("orbit"), sets));
    let dir = OutDir::create(&target).with_context(|| format!("creating {}", target.display()))?;
    let steady_speed = found.filter(|&m| m == n).map(|_| st.steady_mean_speed_m_s);
    let json = orbit_json(&model, &orbit, steady_speed);
    fs::write(dir.path("orbit.json"), serde_json::to_string_pretty(&json)? + "\n")?;
    let title = format!("{}, period-{n} orbit", crate::files::title(&s, &model));
    orbit_figures(&dir.path("orbit"), &title, &model, &t, &y)?;
    let written = dir.commit()?;
    let moduli: Vec<String> = orbit.multipliers.iter().map(|z| format!("{:.6}", z.0.hypot(z.1))).collect();
    println!(
        "period-{n} orbit: mean speed {} m/s, |multipliers| [{}], {:?}, {} Newton iterations (residual {:.1e})",
        fixed(orbit.mean_speed_m_s, 9),
        moduli.join(", "),
        orbit.stability,
        orbit.iterations,
        orbit.residual
    );
    if orbit.on_unit_circle() > 0 {
        println!(
            "  {} multiplier(s) on the unit circle: a direction that neither grows nor decays (no dissipation acts on it)",
            orbit.on_unit_circle()
        );
    }
    if orbit.tangential_events > 0 {
        println!(
            "  {} tangential crossing(s) on the orbit: the map is not differentiable there",
            orbit.tangential_events
        );
    }
    println!("  wrote {}", written.display());
    Ok(())
}
