//! The multibody model from the command line: `vibrobot run` with `robot.model = "multibody"`,
//! and `vibrobot compare` (lumped against multibody, as the paper's Section 8 compares
//! Mathematica and SolidWorks Motion).

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use vibrobot_core::models::solenoid::BodyInertia;
use vibrobot_core::models::Counterpart;
use vibrobot_core::Run;
use vibrobot_multibody::animation::{hop_exaggeration, side_view_svg};
use vibrobot_multibody::scenario::{params, summary_json};
use vibrobot_multibody::{simulate, Exciter, MultibodyParams, MultibodyRun};
use vibrobot_plot::kinematics;
use vibrobot_scenario::outdir::OutDir;
use vibrobot_scenario::output::{write_events, write_json, write_timeseries};
use vibrobot_scenario::paper::{self, Comparison};
use vibrobot_scenario::{Model, Scenario, ScenarioError};

use crate::files;

/// Keyframes of `animation.svg` per excitation period, so that the rotor's turn and a hop
/// within each period play as they happen (at a fixed 25 per second a 12-Hz run had two per
/// period, and its hop every period played as a false 0.5-Hz beat).
const FRAMES_PER_PERIOD: f64 = 32.0;

/// Keyframe rate of a run of `p`, frames per second (at least 25).
fn frame_rate(p: &MultibodyParams) -> f64 {
    (FRAMES_PER_PERIOD * p.frequency_hz).max(25.0)
}

/// The side view of `mb`, a hop enlarged so that it shows (the figure says by how much).
fn animation(p: &MultibodyParams, mb: &MultibodyRun, title: &str) -> String {
    side_view_svg(p, &mb.frames, title, hop_exaggeration(&mb.frames))
}

fn write(dir: &Path, s: &Scenario, p: &MultibodyParams, mb: &MultibodyRun, title: &str) -> Result<()> {
    fs::create_dir_all(dir)?;
    write_timeseries(&dir.join("timeseries.csv"), &mb.run)?;
    write_events(&dir.join("events.csv"), &mb.run)?;
    write_json(&dir.join("summary.json"), &summary_json(p, s, mb))?;
    fs::write(dir.join("scenario.toml"), s.to_toml())?;
    kinematics(&dir.join("figure"), title, &[files::series(title.to_string(), &mb.run)])?;
    fs::write(dir.join("animation.svg"), animation(p, mb, title))?;
    Ok(())
}

fn title(s: &Scenario) -> String {
    format!("{} robot (multibody), f = {} Hz", s.kind(), s.frequency_hz())
}

/// `vibrobot run` of a multibody scenario.
pub fn run(s: &Scenario, target: &Path) -> Result<()> {
    let (p, notes) = params(s)?;
    for n in notes {
        eprintln!("note: {n}");
    }
    let started = Instant::now();
    let mb = simulate(&p, s.t_end(), s.sample_hz(), frame_rate(&p)).context("multibody simulation failed")?;
    let compute = started.elapsed();
    let dir =
        OutDir::create(target).with_context(|| format!("creating output directory {}", target.display()))?;
    write(dir.root(), s, &p, &mb, &title(s))?;
    let written = dir.commit()?;
    let sm = &mb.run.summary;
    println!(
        "{} robot (multibody), {} s: x1 = {:.6} m, mean speed {:.6} m/s, steady {:.6} m/s",
        s.kind(),
        sm.t_end_s,
        sm.final_displacement_m,
        sm.mean_speed_m_s,
        sm.steady_mean_speed_m_s
    );
    println!(
        "  speed {:.6} .. {:.6} m/s, airborne {:.2} % of the time, largest clutch slip {:.1e} rad",
        sm.min_speed_m_s,
        sm.max_speed_m_s,
        100.0 * mb.airborne_fraction,
        mb.max_backward_slip_rad
    );
    println!(
        "  {} steps of {} s, {:.3} s; wrote {}",
        mb.steps,
        p.time_step_s,
        compute.as_secs_f64(),
        written.display()
    );
    Ok(())
}

/// Where a case of `vibrobot compare` comes from.
enum Source {
    /// A paper case at a frequency.
    Paper(&'static Comparison),
    /// A scenario file with the user's `--set` overrides.
    File(PathBuf, Vec<String>),
}

impl Source {
    /// The case's scenario with `extra` overrides on top.
    fn scenario(&self, name: &str, extra: &str) -> Result<Scenario, ScenarioError> {
        match self {
            Source::Paper(c) => Scenario::parse(
                c.case.toml,
                name,
                &[format!("excitation.frequency_hz={}", c.frequency_hz), extra.into()],
            ),
            Source::File(path, sets) => {
                let mut all = sets.clone();
                all.push(extra.into());
                Scenario::load(path, &all)
            }
        }
    }
}

fn row(md: &mut String, case: &str, model: &str, run: &Run, extra: &str) {
    let s = &run.summary;
    let _ = writeln!(
        md,
        "| {case} | {model} | {} | {:.4} | {:.4} | {:.4} … {:.4} | {:.3} … {:.3} | {extra} |",
        s.t_end_s,
        s.mean_speed_m_s,
        s.steady_mean_speed_m_s,
        s.min_speed_m_s,
        s.max_speed_m_s,
        s.min_accel_m_s2,
        s.max_accel_m_s2
    );
}

/// What the explanation of `compare.md` needs to know about the cases run.
#[derive(Default)]
struct Findings {
    /// Centrifugal: wheel-inertia factor, lift-off frequency (Hz), frequencies on the ground
    /// and in the air.
    centrifugal: Option<(f64, f64, Vec<f64>, Vec<f64>)>,
    /// Solenoid: the multibody driven inertia and the lumped body inertia (kg), and which
    /// option gave the latter.
    solenoid: Option<(f64, f64, &'static str)>,
}

/// `vibrobot compare [SCENARIO]`: the paper's cases, or one scenario file.
pub fn compare(scenario: Option<&Path>, sets: &[String], out: &Path) -> Result<()> {
    let cases = match scenario {
        None => paper::COMPARISONS.iter().map(|c| (c.name.to_string(), Source::Paper(c))).collect(),
        Some(path) => {
            let name = path.file_stem().map_or("scenario".into(), |s| s.to_string_lossy().into_owned());
            vec![(name, Source::File(path.to_path_buf(), sets.to_vec()))]
        }
    };
    // Every scenario is checked before anything runs or is written.
    let mut runs = Vec::new();
    for (name, source) in &cases {
        let lumped_s = source.scenario(name, "robot.model=lumped")?;
        let (lumped, _) = Model::from_scenario(&lumped_s)?;
        let mb_s = source.scenario(name, "robot.model=multibody")?;
        let (p, notes) = params(&mb_s)?;
        for n in notes {
            eprintln!("note: {name}: {n}");
        }
        runs.push((name, lumped_s, lumped, mb_s, p));
    }
    let dir = OutDir::create(out).with_context(|| format!("creating output directory {}", out.display()))?;
    let mut md = String::from("# Lumped against multibody\n\nGenerated by `vibrobot compare`.\n\n");
    md += "| case | model | duration, s | mean speed, m/s | steady mean speed, m/s | speed range, m/s | acceleration range, m/s² | notes |\n";
    md += "|---|---|---|---|---|---|---|---|\n";
    let mut found = Findings::default();
    for (name, lumped_s, lumped, mb_s, p) in runs {
        let lumped_run = lumped.run(&lumped_s).with_context(|| format!("{name}: lumped run failed"))?;
        let mb = simulate(&p, mb_s.t_end(), mb_s.sample_hz(), frame_rate(&p))
            .with_context(|| format!("{name}: multibody run failed"))?;
        note_findings(&mut found, &p, &lumped, &mb);
        let f = p.frequency_hz;
        let title = format!("{} at {f} Hz: lumped and multibody", lumped.kind());
        let series =
            [files::series("lumped".into(), &lumped_run), files::series("multibody".into(), &mb.run)];
        kinematics(&dir.path(name), &title, &series)?;
        fs::write(dir.path(&format!("{name}_animation.svg")), animation(&p, &mb, &title))?;
        write(&dir.root().join(name), &mb_s, &p, &mb, &title)?;
        row(&mut md, name, "lumped", &lumped_run, "");
        let extra = format!(
            "airborne {:.1} %, clutch slip ≤ {:.1e} rad",
            100.0 * mb.airborne_fraction,
            mb.max_backward_slip_rad
        );
        row(&mut md, name, "multibody", &mb.run, &extra);
        println!(
            "{name:<16} lumped {:.4} m, multibody {:.4} m",
            lumped_run.summary.final_displacement_m, mb.run.summary.final_displacement_m
        );
    }
    md += &explanation(&found);
    fs::write(dir.path("compare.md"), md)?;
    let written = dir.commit()?;
    println!("wrote {} (compare.md, overlaid figures, animations)", written.display());
    Ok(())
}

fn note_findings(found: &mut Findings, p: &MultibodyParams, lumped: &Model, mb: &MultibodyRun) {
    match (p.exciter, lumped.counterpart()) {
        (Exciter::Centrifugal { .. }, _) => {
            let f_lift = p.lift_off_frequency_hz().unwrap_or(f64::INFINITY);
            let entry = found.centrifugal.get_or_insert((p.wheel_inertia_factor(), f_lift, vec![], vec![]));
            if mb.airborne_fraction > 0.0 {
                entry.3.push(p.frequency_hz);
            } else {
                entry.2.push(p.frequency_hz);
            }
        }
        (Exciter::Solenoid { m2, .. }, Some(Counterpart::Solenoid(sp))) => {
            let (lumped_inertia, option) = match sp.body_inertia {
                BodyInertia::Paper => (p.m1 + m2, "paper"),
                BodyInertia::Physical => (p.m1, "physical"),
            };
            found.solenoid = Some((p.m1 + p.rolling_wheels_kg(), lumped_inertia, option));
        }
        _ => {}
    }
}

fn hz_list(fs: &[f64]) -> String {
    fs.iter().map(|f| format!("{f}")).collect::<Vec<_>>().join(", ")
}

/// The "why they differ" section, with the numbers of the cases run.
fn explanation(found: &Findings) -> String {
    let mut md = String::from("\n## Why they differ\n\n");
    if let Some((factor, f_lift, ground, air)) = &found.centrifugal {
        let _ = write!(
            md,
            "- **Wheel inertia.** The multibody wheels (solid spheres) must be spun up with the body:
  rolling, they add `4 m_w (1 + 2/5)` to the inertia the exciter drives, so the centrifugal
  robot's speeds are `(m1 + m2) / (m1 + m2 + 4 m_w 7/5)` = {factor:.4} of the lumped ones while
  it stays on the ground. With 5-g wheels and the vertical force off the multibody steady speed
  matches the closed form to 2.3 %, and the closed form times this factor to 0.1 %
  (`crates/vibrobot-multibody/tests/multibody.rs`).
- **The vertical force.** Below lift-off the rotor's vertical component only modulates the
  wheel loads; with enough friction it changes the speed by well under 1 %. The robot leaves
  the ground once `m2 r w^2` exceeds the weight of everything it lifts, at {f_lift:.1} Hz here"
        );
        if !ground.is_empty() {
            let _ = write!(md, ";\n  at {} Hz it stays on the ground", hz_list(ground));
        }
        if !air.is_empty() {
            let _ = write!(md, ";\n  at {} Hz it hops, which the lumped model cannot show", hz_list(air));
        }
        md += ".\n";
    }
    md += "- **Pitching and compliance.** The body's centre of mass rocks on its compliant contacts, so
  its speed dips slightly below zero (a few mm/s) although no clutch turns backward (the largest
  backward slip per step is in the last column), and the acceleration shows contact ripple.\n";
    if let Some((mb_inertia, lumped_inertia, option)) = found.solenoid {
        let _ = writeln!(
            md,
            "- **Solenoid.** The multibody plunger is a body of its own, so the inertia the forces
  drive is the physical `m1` plus the rolling wheels, `m1 + 4 m_w 7/5` = {mb_inertia:.3} kg,
  where the lumped scenario drives {lumped_inertia:.3} kg (`body_inertia = \"{option}\"`; the
  paper's `m1 + m2`, or the physical `m1`). The closer the two, the closer the rows. The spring
  and buffer forces are applied once per time step, which converges at first order in the step
  (0.3 % of the 3-s displacement at 1e-4 s)."
        );
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 12-Hz run's animation has at least 20 keyframes per period, and its hop is enlarged.
    #[test]
    fn animation_follows_the_excitation() {
        let s = Scenario::parse(
            "[robot]\nkind = \"centrifugal\"\nmodel = \"multibody\"\n[excitation]\nfrequency_hz = 12.0\n",
            "t",
            &[],
        )
        .unwrap();
        let (p, _) = params(&s).unwrap();
        let t_end = 0.5;
        let mb = simulate(&p, t_end, 100.0, frame_rate(&p)).unwrap();
        let svg = animation(&p, &mb, "t");
        let values = svg.split("values=\"").nth(1).unwrap().split('"').next().unwrap();
        let per_period = values.split(';').count() as f64 / (t_end * p.frequency_hz);
        assert!(per_period >= 20.0, "{per_period} keyframes per period");
        assert!(svg.contains("rise above rest ×"), "the hop is not enlarged");
    }
}
