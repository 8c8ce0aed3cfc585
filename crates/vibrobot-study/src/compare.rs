//! Lumped against multibody, as the paper's Section 8 compares Mathematica and SolidWorks
//! Motion: the paper's cases (3, 6, 9 Hz centrifugal; 6 Hz solenoid) or one scenario file, each
//! lumped without and with flight and multibody, their overlaid figures and animations, the
//! centrifugal robot across lift-off, and `compare.md` with why they differ.
//!
//! - [`findings`]: what the cases showed, and the "why they differ" section;
//! - [`lift_off`]: the centrifugal robot across its lift-off frequency.

mod findings;
mod lift_off;

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use vibrobot_core::Run;
use vibrobot_multibody::animation::{hop_exaggeration, side_view_svg};
use vibrobot_multibody::scenario::{params, summary_json};
use vibrobot_multibody::{simulate, Exciter, MultibodyParams, MultibodyRun};
use vibrobot_plot::kinematics;
use vibrobot_scenario::number::{fixed, signed};
use vibrobot_scenario::outdir::OutDir;
use vibrobot_scenario::output::{write_events, write_json, write_timeseries};
use vibrobot_scenario::paper::{self, Comparison};
use vibrobot_scenario::{Model, Scenario, ScenarioError};

use crate::figure::{capitalised, series};
use findings::{explanation, note_findings, Findings, Lifting};
use lift_off::{across_lift_off, lift_off_steps};

/// What a comparison reports while it runs (a progress bar, notes on stderr).
pub trait Observer {
    /// The number of steps (cases and frequencies across lift-off) to come.
    fn planned(&self, steps: usize);
    /// A step begins: what it runs.
    fn begin(&self, what: &str);
    /// A step has finished.
    fn end(&self);
    /// A case has finished: its one-line summary.
    fn case(&self, summary: &str);
    /// A note on a case's scenario (keys the multibody model does not use).
    fn note(&self, note: &str);
}

/// Keyframes of `animation.svg` per excitation period, so that the rotor's turn and a hop
/// within each period play as they happen (at a fixed 25 per second a 12-Hz run had two per
/// period, and its hop every period played as a false 0.5-Hz beat).
const FRAMES_PER_PERIOD: f64 = 32.0;

/// Keyframe rate of a run of `p`, frames per second (at least 25).
pub fn frame_rate(p: &MultibodyParams) -> f64 {
    (FRAMES_PER_PERIOD * p.frequency_hz).max(25.0)
}

/// The side view of `mb`, a hop enlarged so that it shows (the figure says by how much).
fn animation(p: &MultibodyParams, mb: &MultibodyRun, title: &str) -> String {
    side_view_svg(p, &mb.frames, title, hop_exaggeration(&mb.frames))
}

/// Writes the files of the multibody run `mb` of `s` (with parameters `p`) into `dir`: the data,
/// `summary.json`, the resolved scenario, the figure and the animation, titled `title`.
pub fn write_run(
    dir: &Path,
    s: &Scenario,
    p: &MultibodyParams,
    mb: &MultibodyRun,
    title: &str,
) -> Result<()> {
    fs::create_dir_all(dir)?;
    write_timeseries(&dir.join("timeseries.csv"), &mb.run)?;
    write_events(&dir.join("events.csv"), &mb.run)?;
    write_json(&dir.join("summary.json"), &summary_json(p, s, mb))?;
    fs::write(dir.join("scenario.toml"), s.to_toml())?;
    kinematics(&dir.join("figure"), title, &[series(title.to_string(), &mb.run)])?;
    fs::write(dir.join("animation.svg"), animation(p, mb, title))?;
    Ok(())
}

/// The title of a multibody run's figures.
pub fn run_title(s: &Scenario) -> String {
    format!("{} robot (multibody), f = {} Hz, {} s", capitalised(s.kind()), s.frequency_hz(), s.t_end())
}

/// Where a case of `vibrobot compare` comes from.
enum Source {
    /// A paper case at a frequency.
    Paper(&'static Comparison),
    /// A scenario file with the user's overrides (`key.path=value`).
    File(PathBuf, Vec<String>),
}

impl Source {
    /// The case's scenario with `extra` overrides on top.
    fn scenario(&self, name: &str, extra: &[String]) -> Result<Scenario, ScenarioError> {
        match self {
            Source::Paper(c) => {
                let mut all = vec![format!("excitation.frequency_hz={}", c.frequency_hz)];
                all.extend_from_slice(extra);
                Scenario::parse(c.case.toml, name, &all)
            }
            Source::File(path, sets) => {
                let mut all = sets.clone();
                all.extend_from_slice(extra);
                Scenario::load(path, &all)
            }
        }
    }

    /// The case's lumped scenario and model on the point-mass body (whatever body the file
    /// names), `extra` on top; with `flight`, allowed to leave the floor (`ground.flight = true`).
    fn lumped(&self, name: &str, flight: bool, extra: &[String]) -> Result<(Scenario, Model)> {
        let mut all = vec!["robot.model=lumped".to_string(), "robot.body=point".to_string()];
        if flight {
            all.push("ground.flight=true".into());
        }
        all.extend_from_slice(extra);
        let s = self.scenario(name, &all)?;
        let (model, _) = Model::from_scenario(&s)?;
        Ok((s, model))
    }

    /// The case's lumped robot on the planar body (`robot.body = "planar"`), `extra` on top,
    /// or why that body does not take the scenario (a motor drive, the Coulomb law, …).
    fn planar(&self, name: &str, extra: &[String]) -> Result<(Scenario, Model), String> {
        let mut all = vec!["robot.body=planar".to_string()];
        all.extend_from_slice(extra);
        self.lumped(name, false, &all).map_err(|e| format!("{e:#}"))
    }
}

/// A case of `vibrobot compare`, checked before anything runs.
struct Case<'a> {
    name: &'a str,
    source: &'a Source,
    lumped: (Scenario, Model),
    /// The same lumped robot with flight, run where the first one's normal load falls below zero.
    flight: (Scenario, Model),
    /// The centrifugal robot on the planar body, or why it does not apply (`None`: a solenoid
    /// robot, which has no planar body).
    planar: Option<Result<(Scenario, Model), String>>,
    mb_s: Scenario,
    p: MultibodyParams,
}

impl Case<'_> {
    fn simulate(&self, p: &MultibodyParams) -> Result<MultibodyRun> {
        simulate(p, self.mb_s.t_end(), self.mb_s.sample_hz(), frame_rate(p))
            .with_context(|| format!("{}: multibody run at {} Hz failed", self.name, p.frequency_hz))
    }
}

/// Whether the floor's load fell below zero in `run` while the robot was held on it (no flight).
fn held_down(run: &Run) -> bool {
    run.summary.ground.as_ref().is_some_and(|g| g.min_normal_load_n < 0.0 && g.airborne_fraction.is_none())
}

/// Share of `run` off the floor (0 without flight).
fn airborne(run: &Run) -> f64 {
    run.summary.ground.as_ref().and_then(|g| g.airborne_fraction).unwrap_or(0.0)
}

/// Relative difference of the displacements `x` and `reference`, %.
fn gap(x: f64, reference: f64) -> f64 {
    100.0 * (x / reference - 1.0)
}

/// `p` with the rotor axle at the frame's centre (`multibody.exciter_height_m = 0`), where the
/// rotor force has no moment about it; `None` where it is there already.
fn axle_at_centre(p: &MultibodyParams) -> Option<MultibodyParams> {
    (p.exciter_height_m != 0.0).then_some(MultibodyParams { exciter_height_m: 0.0, ..*p })
}

fn row(md: &mut String, case: &str, model: &str, run: &Run, extra: &str) {
    let s = &run.summary;
    let _ = writeln!(
        md,
        "| {case} | {model} | {} | {} | {} | {} | {} … {} | {} … {} | {extra} |",
        s.t_end_s,
        fixed(s.final_displacement_m, 4),
        fixed(s.mean_speed_m_s, 4),
        fixed(s.steady_mean_speed_m_s, 4),
        fixed(s.min_speed_m_s, 4),
        fixed(s.max_speed_m_s, 4),
        fixed(s.min_accel_m_s2, 3),
        fixed(s.max_accel_m_s2, 3)
    );
}

/// `vibrobot compare [SCENARIO]`: the paper's cases, or one scenario file.
pub fn compare(
    scenario: Option<&Path>,
    sets: &[String],
    out: &Path,
    observer: &dyn Observer,
) -> Result<PathBuf> {
    let sources: Vec<(String, Source)> = match scenario {
        None => paper::COMPARISONS.iter().map(|c| (c.name.to_string(), Source::Paper(c))).collect(),
        Some(path) => {
            let name = path.file_stem().map_or("scenario".into(), |s| s.to_string_lossy().into_owned());
            vec![(name, Source::File(path.to_path_buf(), sets.to_vec()))]
        }
    };
    // Every scenario is checked before anything runs or is written.
    let mut cases = Vec::new();
    for (name, source) in &sources {
        let lumped = source.lumped(name, false, &[])?;
        let flight = source.lumped(name, true, &[])?;
        let mb_s = source.scenario(name, &["robot.model=multibody".into()])?;
        let (p, notes) = params(&mb_s)?;
        for n in notes {
            observer.note(&format!("{name}: {n}"));
        }
        let planar = matches!(p.exciter, Exciter::Centrifugal { .. }).then(|| source.planar(name, &[]));
        if let Some(Err(e)) = &planar {
            observer.note(&format!("{name}: no planar body ({e})"));
        }
        cases.push(Case { name, source, lumped, flight, planar, mb_s, p });
    }
    let lift_off_case = cases.iter().position(|c| matches!(c.p.exciter, Exciter::Centrifugal { .. }));
    observer.planned(cases.len() + lift_off_case.map_or(0, |i| lift_off_steps(&cases[i])));
    let dir = OutDir::create(out).with_context(|| format!("creating output directory {}", out.display()))?;
    let mut md = String::from("# Lumped against multibody\n\nGenerated by `vibrobot compare`.\n\n");
    md += "| case | model | duration, s | displacement, m | mean speed, m/s | steady mean speed, m/s | speed range, m/s | acceleration range, m/s² | notes |\n";
    md += "|---|---|---|---|---|---|---|---|---|\n";
    let mut found = Findings::default();
    for case in &cases {
        let name = case.name;
        observer.begin(name);
        let lumped_run = case
            .lumped
            .1
            .run_scenario(&case.lumped.0)
            .with_context(|| format!("{name}: lumped run failed"))?;
        let flight_run = if held_down(&lumped_run) {
            let (s, model) = &case.flight;
            Some(model.run_scenario(s).with_context(|| format!("{name}: lumped run with flight failed"))?)
        } else {
            None
        };
        let planar_run = match &case.planar {
            Some(Ok((s, model))) => {
                Some(model.run_scenario(s).with_context(|| format!("{name}: planar lumped run failed"))?)
            }
            _ => None,
        };
        let p = &case.p;
        let mb = case.simulate(p)?;
        note_findings(&mut found, p, &case.lumped.1, &mb);
        let x_mb = mb.run.summary.final_displacement_m;
        let f = p.frequency_hz;
        // Lumped and multibody keep their colours in every figure; flight comes third.
        let mut overlaid = vec![series("lumped".into(), &lumped_run), series("multibody".into(), &mb.run)];
        if let Some(fr) = &flight_run {
            overlaid.push(series("lumped, flight".into(), fr));
        }
        if let Some(pr) = &planar_run {
            overlaid.push(series("lumped, planar".into(), pr));
        }
        let lumped_kinds = match (flight_run.is_some(), planar_run.is_some()) {
            (false, false) => "lumped and",
            (true, false) => "lumped without and with flight, and",
            (false, true) => "lumped point mass and planar body, and",
            (true, true) => "lumped point mass without and with flight, planar body, and",
        };
        let title = format!(
            "{} robot at {f} Hz, {} s: {lumped_kinds} multibody",
            capitalised(case.lumped.1.kind()),
            case.mb_s.t_end()
        );
        kinematics(&dir.path(name), &title, &overlaid)?;
        fs::write(dir.path(&format!("{name}_animation.svg")), animation(p, &mb, &title))?;
        write_run(&dir.root().join(name), &case.mb_s, p, &mb, &title)?;
        let lumped_gap = gap(lumped_run.summary.final_displacement_m, x_mb);
        row(
            &mut md,
            name,
            "lumped",
            &lumped_run,
            &format!("displacement {} % vs multibody", signed(lumped_gap, 1)),
        );
        if let Some(fr) = &flight_run {
            let flight_gap = gap(fr.summary.final_displacement_m, x_mb);
            let extra = format!(
                "airborne {:.1} %, displacement {} % vs multibody",
                100.0 * airborne(fr),
                signed(flight_gap, 1)
            );
            row(&mut md, name, "lumped, flight", fr, &extra);
            let planar_gap = planar_run.as_ref().map(|pr| gap(pr.summary.final_displacement_m, x_mb));
            found.lifting.push(Lifting {
                frequency_hz: f,
                lumped_gap,
                flight_gap,
                centred_gap: None,
                planar_gap,
            });
        }
        if let Some(pr) = &planar_run {
            let extra = format!(
                "airborne {:.1} %, displacement {} % vs multibody",
                100.0 * airborne(pr),
                signed(gap(pr.summary.final_displacement_m, x_mb), 1)
            );
            row(&mut md, name, "lumped, planar", pr, &extra);
        }
        let extra = format!(
            "airborne {:.1} %, clutch slip ≤ {:.1e} rad",
            100.0 * mb.airborne_fraction,
            mb.max_backward_slip_rad
        );
        row(&mut md, name, "multibody", &mb.run, &extra);
        if let (Some(fr), Some(centred)) = (&flight_run, axle_at_centre(p)) {
            let c = case.simulate(&centred)?;
            let centred_gap = gap(fr.summary.final_displacement_m, c.run.summary.final_displacement_m);
            let extra = format!(
                "exciter_height_m = 0: airborne {:.1} %; lumped, flight {} % vs this",
                100.0 * c.airborne_fraction,
                signed(centred_gap, 1)
            );
            row(&mut md, name, "multibody, axle at centre", &c.run, &extra);
            if let Some(l) = found.lifting.last_mut() {
                l.centred_gap = Some(centred_gap);
            }
        }
        observer.end();
        observer.case(&format!(
            "{name:<16} lumped {} m{}{}, multibody {} m",
            fixed(lumped_run.summary.final_displacement_m, 4),
            flight_run.as_ref().map_or(String::new(), |fr| format!(
                ", lumped with flight {} m",
                fixed(fr.summary.final_displacement_m, 4)
            )),
            planar_run.as_ref().map_or(String::new(), |pr| format!(
                ", planar {} m",
                fixed(pr.summary.final_displacement_m, 4)
            )),
            fixed(x_mb, 4),
        ));
    }
    md += &explanation(&found);
    if let Some(i) = lift_off_case {
        md += &across_lift_off(&cases[i], &dir, observer)?;
    }
    fs::write(dir.path("compare.md"), md)?;
    Ok(dir.commit()?)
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
