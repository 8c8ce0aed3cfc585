//! `vibrobot orbit`: the periodic orbit near the attractor a simulation reaches from rest (or
//! near the scenario's initial state), by single or multiple shooting.

use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use vibrobot_core::orbit::{Shooting, MAX_SECTIONS};
use vibrobot_scenario::number::fixed;
use vibrobot_scenario::outdir::OutDir;
use vibrobot_study::orbit::{orbit_figures, orbit_json, FindError, Found, Guess, Search};

use crate::out_path::default_out;

/// The flags of `vibrobot orbit` besides the scenario, its `--set`s and `--out`.
pub struct Flags {
    /// `--multiple`: the period multiple (`None`: the period the run from rest finds).
    pub multiple: Option<usize>,
    /// `--tol`: Newton's tolerance.
    pub tol: f64,
    /// `--shooting`: `single` or `multiple`.
    pub shooting: String,
    /// `--guess`: `attractor` (a run from rest first) or `initial` (the scenario's state).
    pub guess: String,
}

/// `vibrobot orbit SCENARIO`: the periodic orbit, its multipliers, `orbit.json` and figures.
pub fn orbit(path: &Path, sets: &[String], flags: &Flags, out: Option<PathBuf>) -> Result<()> {
    let Flags { multiple, tol, .. } = *flags;
    if !(tol.is_finite() && tol > 0.0) {
        bail!("--tol {tol}: must be a finite number > 0");
    }
    if multiple == Some(0) {
        bail!("--multiple 0: must be at least 1");
    }
    let Some(shooting) = Shooting::parse(&flags.shooting) else {
        bail!("--shooting {}: expected single or multiple", flags.shooting);
    };
    if let (Shooting::Multiple, Some(n)) = (shooting, multiple) {
        if n > MAX_SECTIONS {
            bail!("--multiple {n} with --shooting multiple: must be at most {MAX_SECTIONS} (its Newton matrix is dense)");
        }
    }
    let Some(guess) = Guess::parse(&flags.guess) else {
        bail!("--guess {}: expected attractor or initial", flags.guess);
    };
    let (s, model) = crate::files::load_lumped(path, sets)?;
    let search = Search { multiple, tol, shooting, guess };
    let found = vibrobot_study::orbit::find(&s, &model, &search, &s.options());
    let Found { orbit, steady_speed, t, y } = match found {
        Err(FindError::NoPeriod { motion, t_end }) => bail!(
            "the motion from rest is {motion} within simulation.t_end_s = {t_end} s: give --multiple n to look for a period-n orbit near where it ended"
        ),
        // The error's text holds its source's already.
        found => found.map_err(|e| anyhow::anyhow!("{e}"))?,
    };
    let n = orbit.multiple;
    let target = out.unwrap_or_else(|| default_out(path, Some("orbit"), sets));
    let dir = OutDir::create(&target).with_context(|| format!("creating {}", target.display()))?;
    let json = orbit_json(&model, &orbit, steady_speed);
    fs::write(dir.path("orbit.json"), serde_json::to_string_pretty(&json)? + "\n")?;
    let title = format!("{}, period-{n} orbit", crate::files::title(&s, &model));
    orbit_figures(&dir.path("orbit"), &title, &model, &t, &y)?;
    let written = dir.commit()?;
    let moduli: Vec<String> = orbit.multipliers.iter().map(|z| format!("{:.6}", z.0.hypot(z.1))).collect();
    println!(
        "period-{n} orbit: mean speed {} m/s, |multipliers| [{}], {:?}, {} Newton iterations of {} shooting (residual {:.1e})",
        fixed(orbit.mean_speed_m_s, 9),
        moduli.join(", "),
        orbit.stability,
        orbit.iterations,
        orbit.shooting.name(),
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
