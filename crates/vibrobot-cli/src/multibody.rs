//! The multibody model from the command line: `vibrobot run` with `robot.model = "multibody"`,
//! and `vibrobot compare` (lumped against multibody, as the paper's Section 8 compares
//! Mathematica and SolidWorks Motion).

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use indicatif::ProgressBar;
use vibrobot_core::models::centrifugal::CentrifugalParams;
use vibrobot_core::models::solenoid::BodyInertia;
use vibrobot_core::models::Counterpart;
use vibrobot_core::Run;
use vibrobot_multibody::animation::{hop_exaggeration, side_view_svg};
use vibrobot_multibody::scenario::{params, summary_json};
use vibrobot_multibody::{simulate, Exciter, MultibodyParams, MultibodyRun};
use vibrobot_plot::{kinematics, xy, Curve, Marker, Scale, Style};
use vibrobot_scenario::number::{fixed, signed};
use vibrobot_scenario::outdir::OutDir;
use vibrobot_scenario::output::{write_events, write_json, write_timeseries};
use vibrobot_scenario::paper::{self, Comparison};
use vibrobot_scenario::{Model, Scenario, ScenarioError};

use vibrobot_study::figure::capitalised;

use crate::files;
use crate::study::progress_of;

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
    format!("{} robot (multibody), f = {} Hz, {} s", capitalised(s.kind()), s.frequency_hz(), s.t_end())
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
        "{} robot (multibody), {} s: x1 = {} m, mean speed {} m/s, steady {} m/s",
        s.kind(),
        sm.t_end_s,
        fixed(sm.final_displacement_m, 6),
        fixed(sm.mean_speed_m_s, 6),
        fixed(sm.steady_mean_speed_m_s, 6)
    );
    println!(
        "  speed {} .. {} m/s, airborne {:.2} % of the time, largest clutch slip {:.1e} rad",
        fixed(sm.min_speed_m_s, 6),
        fixed(sm.max_speed_m_s, 6),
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

    /// The case's lumped scenario and model, `extra` on top; with `flight`, allowed to leave
    /// the floor (`ground.flight = true`).
    fn lumped(&self, name: &str, flight: bool, extra: &[String]) -> Result<(Scenario, Model)> {
        let mut all = vec!["robot.model=lumped".to_string()];
        if flight {
            all.push("ground.flight=true".into());
        }
        all.extend_from_slice(extra);
        let s = self.scenario(name, &all)?;
        let (model, _) = Model::from_scenario(&s)?;
        Ok((s, model))
    }
}

/// A case of `vibrobot compare`, checked before anything runs.
struct Case<'a> {
    name: &'a str,
    source: &'a Source,
    lumped: (Scenario, Model),
    /// The same lumped robot with flight, run where the first one's normal load falls below zero.
    flight: (Scenario, Model),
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

/// A lifting case: its frequency, the gaps (%) of the lumped displacement without and with flight
/// to the multibody one, and of the multibody one with the axle at the centre to the lumped
/// one with flight.
struct Lifting {
    frequency_hz: f64,
    lumped_gap: f64,
    flight_gap: f64,
    centred_gap: Option<f64>,
}

/// The centrifugal cases run.
struct Centrifugal {
    wheel_inertia_factor: f64,
    /// Multibody and lumped lift-off frequencies, Hz.
    f_lift: f64,
    f_lumped: f64,
    /// Frequencies at which the multibody robot stays on the ground, and hops.
    ground: Vec<f64>,
    air: Vec<f64>,
}

/// What the explanation of `compare.md` needs to know about the cases run.
#[derive(Default)]
struct Findings {
    centrifugal: Option<Centrifugal>,
    /// Solenoid: the multibody driven inertia and the lumped body inertia (kg), and which
    /// option gave the latter.
    solenoid: Option<(f64, f64, &'static str)>,
    /// The cases whose lumped normal load fell below zero.
    lifting: Vec<Lifting>,
}

/// `vibrobot compare [SCENARIO]`: the paper's cases, or one scenario file.
pub fn compare(scenario: Option<&Path>, sets: &[String], out: &Path) -> Result<()> {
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
            eprintln!("note: {name}: {n}");
        }
        cases.push(Case { name, source, lumped, flight, mb_s, p });
    }
    let lift_off_case = cases.iter().position(|c| matches!(c.p.exciter, Exciter::Centrifugal { .. }));
    let bar = progress_of(
        cases.len() + lift_off_case.map_or(0, |i| lift_off_steps(&cases[i])),
        "{bar:40} {pos}/{len} runs  {msg}  eta {eta}",
    );
    let dir = OutDir::create(out).with_context(|| format!("creating output directory {}", out.display()))?;
    let mut md = String::from("# Lumped against multibody\n\nGenerated by `vibrobot compare`.\n\n");
    md += "| case | model | duration, s | displacement, m | mean speed, m/s | steady mean speed, m/s | speed range, m/s | acceleration range, m/s² | notes |\n";
    md += "|---|---|---|---|---|---|---|---|---|\n";
    let mut found = Findings::default();
    for case in &cases {
        let name = case.name;
        bar.set_message(name.to_string());
        let lumped_run =
            case.lumped.1.run(&case.lumped.0).with_context(|| format!("{name}: lumped run failed"))?;
        let flight_run = if held_down(&lumped_run) {
            let (s, model) = &case.flight;
            Some(model.run(s).with_context(|| format!("{name}: lumped run with flight failed"))?)
        } else {
            None
        };
        let p = &case.p;
        let mb = case.simulate(p)?;
        note_findings(&mut found, p, &case.lumped.1, &mb);
        let x_mb = mb.run.summary.final_displacement_m;
        let f = p.frequency_hz;
        // Lumped and multibody keep their colours in every figure; flight comes third.
        let mut series =
            vec![files::series("lumped".into(), &lumped_run), files::series("multibody".into(), &mb.run)];
        let title = if let Some(fr) = &flight_run {
            series.push(files::series("lumped, flight".into(), fr));
            format!(
                "{} robot at {f} Hz, {} s: lumped without and with flight, and multibody",
                capitalised(case.lumped.1.kind()),
                case.mb_s.t_end()
            )
        } else {
            format!(
                "{} robot at {f} Hz, {} s: lumped and multibody",
                capitalised(case.lumped.1.kind()),
                case.mb_s.t_end()
            )
        };
        kinematics(&dir.path(name), &title, &series)?;
        fs::write(dir.path(&format!("{name}_animation.svg")), animation(p, &mb, &title))?;
        write(&dir.root().join(name), &case.mb_s, p, &mb, &title)?;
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
            found.lifting.push(Lifting { frequency_hz: f, lumped_gap, flight_gap, centred_gap: None });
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
        bar.inc(1);
        bar.suspend(|| {
            println!(
                "{name:<16} lumped {} m{}, multibody {} m",
                fixed(lumped_run.summary.final_displacement_m, 4),
                flight_run.as_ref().map_or(String::new(), |fr| format!(
                    ", lumped with flight {} m",
                    fixed(fr.summary.final_displacement_m, 4)
                )),
                fixed(x_mb, 4),
            );
        });
    }
    md += &explanation(&found);
    if let Some(i) = lift_off_case {
        md += &across_lift_off(&cases[i], &dir, &bar)?;
    }
    bar.finish_and_clear();
    fs::write(dir.path("compare.md"), md)?;
    let written = dir.commit()?;
    println!("wrote {} (compare.md, overlaid figures, animations)", written.display());
    Ok(())
}

/// Frequency at which the lumped centrifugal robot's normal load first reaches zero,
/// `m2 r w^2 = (m1 + m2) g cos(alpha)`.
fn lumped_lift_off_hz(p: &CentrifugalParams) -> f64 {
    let weight = (p.m1 + p.m2) * p.ground.g * p.ground.incline_deg.to_radians().cos();
    (weight / (p.m2 * p.r)).sqrt() / std::f64::consts::TAU
}

/// The lumped lift-off frequency of a centrifugal `case`.
fn lift_off_hz(case: &Case) -> Option<f64> {
    match case.lumped.1.counterpart() {
        Some(Counterpart::Centrifugal(cp)) => Some(lumped_lift_off_hz(&cp)),
        _ => None,
    }
}

/// The steps of [`across_lift_off`] for the progress bar: its multibody and its lumped frequencies.
fn lift_off_steps(case: &Case) -> usize {
    lift_off_hz(case).map_or(0, |f| frequencies(f, 1.0).len() + frequencies(f, 5.0).len())
}

/// A 1-2-5 step near `x` (> 0).
fn round_step(x: f64) -> f64 {
    let decade = 10f64.powf(x.log10().floor());
    let m = x / decade;
    let mantissa = if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    decade * mantissa
}

/// Frequencies from 0.85 to 1.4 times `f_lift` on a 1-2-5 step near `f_lift / 20`, and that
/// step divided by `fine` (9 to 14 Hz by 0.5 Hz for the paper's robot with `fine` = 1).
fn frequencies(f_lift: f64, fine: f64) -> Vec<f64> {
    let step = round_step(f_lift / 20.0) / fine;
    let (k0, k1) = ((0.85 * f_lift / step).ceil() as i64, (1.4 * f_lift / step).floor() as i64);
    (k0..=k1).map(|k| (k as f64 * step * 1e9).round() / 1e9).collect()
}

/// One frequency across lift-off: mean speeds (m/s) and airborne fractions.
struct Point {
    frequency_hz: f64,
    /// The lumped robot held on the floor (`None`: its run stopped, as dry friction does at
    /// lift-off without flight).
    lumped: Option<f64>,
    flight: (f64, f64),
    mb: (f64, f64),
    /// The multibody robot with the axle at the frame's centre (`None`: it is there already).
    centred: Option<(f64, f64)>,
}

/// Mean speed and airborne fraction of a multibody run.
fn mb_point(mb: &MultibodyRun) -> (f64, f64) {
    (mb.run.summary.mean_speed_m_s, mb.airborne_fraction)
}

/// A speed (m/s), or "—".
fn speed_cell(v: Option<f64>) -> String {
    v.map_or("—".into(), |v| fixed(v, 4))
}

/// A fraction as a percentage, or "—".
fn percent_cell(v: Option<f64>) -> String {
    v.map_or("—".into(), |v| format!("{:.1} %", 100.0 * v))
}

/// Where the lumped robot with flight and the multibody one with the axle at the centre part:
/// the highest of the first frequencies at which their gap is at most one point larger than at
/// the lowest frequency (where the robot stays on the floor and the gap is the wheels' inertia).
fn parting(points: &[Point]) -> String {
    let gaps: Vec<(f64, f64)> =
        points.iter().filter_map(|q| q.centred.map(|c| (q.frequency_hz, gap(q.flight.0, c.0)))).collect();
    let Some(&(f0, floor)) = gaps.first() else {
        return "the multibody robot is the one in the fourth column".into();
    };
    let together = gaps.iter().take_while(|(_, g)| g.abs() <= floor.abs() + 1.0).count();
    let (f_last, g_last) = gaps[together - 1];
    let mut s = format!(
        "the gap stays within the floor's ({floor:+.1} % at {f0} Hz, the wheels' inertia) up to {f_last} Hz ({g_last:+.1} %)"
    );
    if let Some((f, g)) = gaps.get(together) {
        let _ = write!(s, " and then grows ({g:+.1} % at {f} Hz)");
    }
    s
}

/// The section "Across lift-off" of `compare.md`, and its figure `lift_off.png`: the robot of
/// `case` from 0.85 to 1.4 times the lumped lift-off frequency, the lumped model without and
/// with flight, the multibody model as given and with the rotor axle at the frame's centre.
fn across_lift_off(case: &Case, dir: &OutDir, bar: &ProgressBar) -> Result<String> {
    let Some(f_lift) = lift_off_hz(case) else {
        return Ok(String::new());
    };
    let lumped = |flight: bool, f: f64| -> Result<Result<Run, String>> {
        let (s, model) = case.source.lumped(case.name, flight, &[format!("excitation.frequency_hz={f}")])?;
        Ok(model.run(&s).map_err(|e| e.to_string()))
    };
    let mut stopped = None;
    let mut held = |f: f64| -> Result<Option<f64>> {
        Ok(match lumped(false, f)? {
            Ok(run) => Some(run.summary.mean_speed_m_s),
            Err(e) => {
                stopped.get_or_insert(format!("at {f} Hz: {e}"));
                None
            }
        })
    };
    let flying = |f: f64| -> Result<(f64, f64)> {
        let run = lumped(true, f)?
            .map_err(anyhow::Error::msg)
            .with_context(|| format!("{} at {f} Hz: lumped run with flight failed", case.name))?;
        Ok((run.summary.mean_speed_m_s, airborne(&run)))
    };
    let mut points = Vec::new();
    for f in frequencies(f_lift, 1.0) {
        bar.set_message(format!("{} across lift-off, {f} Hz", case.name));
        bar.inc(1);
        let p = MultibodyParams { frequency_hz: f, ..case.p };
        let centred = axle_at_centre(&p).map(|c| case.simulate(&c)).transpose()?;
        points.push(Point {
            frequency_hz: f,
            lumped: held(f)?,
            flight: flying(f)?,
            mb: mb_point(&case.simulate(&p)?),
            centred: centred.as_ref().map(mb_point),
        });
    }
    let fine = frequencies(f_lift, 5.0);
    let (mut held_f, mut held_v, mut flight_v) = (Vec::new(), Vec::new(), Vec::new());
    for &f in &fine {
        bar.set_message(format!("{}, lumped across lift-off, {f} Hz", case.name));
        bar.inc(1);
        if let Some(v) = held(f)? {
            held_f.push(f);
            held_v.push(v);
        }
        flight_v.push(flying(f)?.0);
    }
    let coarse: Vec<f64> = points.iter().map(|q| q.frequency_hz).collect();
    let mb_v: Vec<f64> = points.iter().map(|q| q.mb.0).collect();
    let (centred_f, centred_v): (Vec<f64>, Vec<f64>) =
        points.iter().filter_map(|q| q.centred.map(|c| (q.frequency_hz, c.0))).unzip();
    // Where two series coincide both stay visible: the lumped line is dashed over the one with
    // flight, the axle-at-centre points are open diamonds around the multibody dots.
    let all_v = || held_v.iter().chain(&mb_v).chain(&flight_v).chain(&centred_v).copied();
    let (lo, hi) = all_v().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    let lift_label = format!("lumped lift-off, {f_lift:.2} Hz");
    let mut curves = vec![
        Curve { label: "lumped".into(), x: &held_f, y: &held_v, style: Style::Dashed },
        Curve { label: "multibody".into(), x: &coarse, y: &mb_v, style: Style::Markers },
        Curve { label: "lumped, flight".into(), x: &fine, y: &flight_v, style: Style::Line },
    ];
    if !centred_f.is_empty() {
        curves.push(Curve {
            label: "multibody, axle at centre".into(),
            x: &centred_f,
            y: &centred_v,
            style: Style::Shape(Marker::OpenDiamond),
        });
    }
    let (lift_x, lift_y) = ([f_lift, f_lift], [lo, hi]);
    curves.push(Curve { label: lift_label, x: &lift_x, y: &lift_y, style: Style::Reference });
    let title = format!(
        "{} robot across lift-off (lumped lift-off at {f_lift:.2} Hz), {} s runs",
        capitalised(case.lumped.1.kind()),
        case.mb_s.t_end()
    );
    xy(&dir.path("lift_off"), &title, "frequency f, Hz", "mean speed, m/s", &curves, Scale::default())?;
    let mut md = format!(
        "\n## Across lift-off\n\nThe {} robot of case `{}` at frequencies from 0.85 to 1.4 times the \
         lumped lift-off frequency {f_lift:.2} Hz ({} s each; figure `lift_off.png`). \"Axle at centre\": \
         the multibody robot with `multibody.exciter_height_m = 0`, so that the rotor force has no \
         moment about the frame's centre. Gaps are of the mean speed, i.e. of the displacement.\n\n",
        case.lumped.1.kind(),
        case.name,
        case.mb_s.t_end()
    );
    md += "| f, Hz | lumped, m/s | lumped, flight, m/s | multibody, m/s | axle at centre, m/s | airborne: lumped, flight | multibody | axle at centre | lumped vs multibody | lumped, flight vs multibody | lumped, flight vs axle at centre |\n";
    md += "|---|---|---|---|---|---|---|---|---|---|---|\n";
    let gap_cell = |v: Option<f64>, to: Option<f64>| match (v, to) {
        (Some(v), Some(to)) => format!("{} %", signed(gap(v, to), 1)),
        _ => "—".into(),
    };
    for q in &points {
        let centred = q.centred.map(|c| c.0);
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            q.frequency_hz,
            speed_cell(q.lumped),
            fixed(q.flight.0, 4),
            fixed(q.mb.0, 4),
            speed_cell(centred),
            percent_cell(Some(q.flight.1)),
            percent_cell(Some(q.mb.1)),
            percent_cell(q.centred.map(|c| c.1)),
            gap_cell(q.lumped, Some(q.mb.0)),
            gap_cell(Some(q.flight.0), Some(q.mb.0)),
            gap_cell(Some(q.flight.0), centred),
        );
    }
    if let Some(s) = stopped {
        let _ = writeln!(md, "\n—: the lumped run held on the floor stopped ({s}).");
    }
    let change = points.iter().filter_map(|q| q.lumped.map(|v| gap(q.flight.0, v).abs())).fold(0.0, f64::max);
    let _ = writeln!(
        md,
        "\nFlight changes the lumped mean speed by at most {change:.1} % here. The lumped body obeys \
         `M a1 = P` on the floor and in the air alike; the two differ only where the clutch would \
         stop a backward motion, which in the air goes on until the landing sets it to zero. So \
         flight cannot close the gap to the multibody robot. The rotor's bearing force acts \
         `multibody.exciter_height_m` above the frame's centre, and its moment pitches the frame \
         in the air and as it lands; with the axle at the centre (last column) {}.",
        parting(&points)
    );
    Ok(md)
}

fn note_findings(found: &mut Findings, p: &MultibodyParams, lumped: &Model, mb: &MultibodyRun) {
    match (p.exciter, lumped.counterpart()) {
        (Exciter::Centrifugal { .. }, Some(Counterpart::Centrifugal(cp))) => {
            let f_lift = p.lift_off_frequency_hz().unwrap_or(f64::INFINITY);
            let entry = found.centrifugal.get_or_insert(Centrifugal {
                wheel_inertia_factor: p.wheel_inertia_factor(),
                f_lift,
                f_lumped: lumped_lift_off_hz(&cp),
                ground: vec![],
                air: vec![],
            });
            if mb.airborne_fraction > 0.0 {
                entry.air.push(p.frequency_hz);
            } else {
                entry.ground.push(p.frequency_hz);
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
    if let Some(Centrifugal { wheel_inertia_factor: factor, f_lift, f_lumped, ground, air }) =
        &found.centrifugal
    {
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
  the ground once `m2 r w^2` exceeds the weight of everything it lifts, at {f_lift:.1} Hz here
  (the lumped robot, whose wheels weigh nothing, at {f_lumped:.1} Hz)"
        );
        if !ground.is_empty() {
            let _ = write!(md, ";\n  at {} Hz it stays on the ground", hz_list(ground));
        }
        if !air.is_empty() {
            let _ =
                write!(md, ";\n  at {} Hz it hops, as the lumped model can only with flight", hz_list(air));
        }
        md += ".\n";
    }
    for l in &found.lifting {
        let _ = write!(
            md,
            "- **Flight.** At {} Hz the lumped normal load falls below zero. Held on the floor, the lumped
  displacement is {:+.1} % from the multibody one; allowed to fly (`ground.flight = true`), {:+.1} %:
  flight hardly moves the lumped robot (see \"Across lift-off\")",
            l.frequency_hz, l.lumped_gap, l.flight_gap
        );
        if let Some(c) = l.centred_gap {
            let _ = write!(
                md,
                ". With the rotor axle at the frame's centre
  (`multibody.exciter_height_m = 0`), so that the rotor force cannot pitch the frame, the
  lumped displacement with flight is {c:+.1} % from the multibody one: the pitching makes
  the difference"
            );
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

    /// The paper's robot lifts off at 10.1024 Hz (`sqrt(1.15 * 9.81 / 0.0028) / 2 pi`): the sweep runs from 9 to 14 Hz by 0.5 Hz.
    #[test]
    fn sweep_frequencies_across_lift_off() {
        let cp = CentrifugalParams::from_values(&vibrobot_core::spec::Values::new());
        let f_lift = lumped_lift_off_hz(&cp);
        assert!((f_lift - 10.1024).abs() < 1e-4, "{f_lift}");
        let f = frequencies(f_lift, 1.0);
        assert_eq!(f, (18..=28).map(|k| 0.5 * k as f64).collect::<Vec<_>>());
        assert_eq!(frequencies(f_lift, 5.0).len(), 56);
        for (x, step) in [(0.505, 0.5), (1.6, 2.0), (0.031, 0.02), (8.0, 10.0)] {
            assert!((round_step(x) / step - 1.0).abs() < 1e-12, "{x}: {}", round_step(x));
        }
    }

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
