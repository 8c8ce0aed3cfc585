//! `vibrobot reproduce`: the paper's scenarios, their figures and the reproduction report.
//!
//! The scenario files are the ones shipped in `scenarios/`, compiled in, so the command needs
//! no arguments and works from any directory.

use std::path::Path;

use anyhow::{Context, Result};
use vibrobot_core::{reference, Run};
use vibrobot_plot::{kinematics, xy, Curve, Scale, Style};
use vibrobot_scenario::outdir::OutDir;
use vibrobot_scenario::{Model, Scenario};

use crate::files;
use crate::report;

/// One of the paper's cases.
pub struct Case {
    pub name: &'static str,
    pub toml: &'static str,
}

macro_rules! case {
    ($name:literal) => {
        Case { name: $name, toml: include_str!(concat!("../../../scenarios/", $name, ".toml")) }
    };
}

pub const CASES: [Case; 6] = [
    case!("fig5_solenoid_6hz_1s"),
    case!("fig6_centrifugal_3hz_1s"),
    case!("fig6_centrifugal_6hz_1s"),
    case!("fig6_centrifugal_9hz_1s"),
    case!("fig7_solenoid_6hz_3s"),
    case!("fig8_centrifugal_6hz_3s"),
];

/// Variations of the solenoid case that the paper leaves open (see the report).
pub const SOLENOID_VARIANTS: [(&str, &[&str]); 4] = [
    ("physical inertia M_b = m1", &["robot.body_inertia=physical"]),
    ("square push-pull, duty 0.5", &["excitation.waveform=square", "excitation.duty=0.5"]),
    ("one-way pulses, duty 0.5", &["excitation.waveform=pulse", "excitation.duty=0.5"]),
    ("damped buffer c2 = 2 N s/m", &["robot.c2=2.0"]),
];

/// A finished case.
pub struct Done {
    pub name: String,
    pub scenario: Scenario,
    pub model: Model,
    pub run: Run,
}

fn simulate(name: &str, toml: &str, sets: &[String]) -> Result<Done> {
    let origin = format!("scenarios/{name}.toml (built in)");
    let scenario = Scenario::parse(toml, &origin, sets)?;
    let (model, _) = Model::from_scenario(&scenario)?;
    let run = model.run(&scenario).with_context(|| format!("simulating {name}"))?;
    Ok(Done { name: name.to_string(), scenario, model, run })
}

/// Beyond the paper's three frequencies: the centrifugal robot's steady mean speed from
/// vibrobot (steady-state runs, 1–12 Hz) and its closed form, and the 1-s displacements at
/// 3, 6 and 9 Hz of vibrobot (`one_second`) and of the paper's Fig. 6.
fn speed_against_frequency(stem: &Path, one_second: &[f64]) -> Result<()> {
    let f: Vec<f64> = (0..=44).map(|i| 1.0 + 0.25 * i as f64).collect();
    let mut measured = Vec::with_capacity(f.len());
    for &fi in &f {
        let toml = format!("[robot]\nkind = \"centrifugal\"\n[excitation]\nfrequency_hz = {fi}\n[simulation]\nt_end_s = 20.0\n");
        let s = Scenario::parse(&toml, "speed_vs_frequency", &[])?;
        let (model, _) = Model::from_scenario(&s)?;
        let st = model.steady(&s, &vibrobot_study::StudyOptions::default().steady(&s), None, false)?;
        measured.push(st.steady_mean_speed_m_s);
    }
    let exact: Vec<f64> =
        f.iter().map(|&fi| reference::centrifugal_mean_speed(1.05, 0.1, 0.028, fi)).collect();
    let (pf, pv) = ([3.0, 6.0, 9.0], [0.014, 0.056, 0.126]);
    let curves = [
        Curve { label: "vibrobot, steady mean speed".into(), x: &f, y: &measured, style: Style::Markers },
        Curve {
            label: "closed form m₂ r ω / (m₁ + m₂)".into(), x: &f, y: &exact, style: Style::Reference
        },
        Curve { label: "vibrobot, displacement in 1 s".into(), x: &pf, y: one_second, style: Style::Line },
        Curve { label: "paper Fig. 6, displacement in 1 s".into(), x: &pf, y: &pv, style: Style::Line },
    ];
    let title = "Centrifugal robot: mean speed against frequency";
    xy(
        stem,
        title,
        "frequency f, Hz",
        "mean speed, m/s (displacement in 1 s, m)",
        &curves,
        Scale::default(),
    )?;
    Ok(())
}

pub fn reproduce(out: &Path) -> Result<()> {
    let dir = OutDir::create(out).with_context(|| format!("creating output directory {}", out.display()))?;
    let mut done = Vec::new();
    for case in &CASES {
        let d = simulate(case.name, case.toml, &[])?;
        files::write_run(&dir.root().join(case.name), &d.scenario, &d.model, &d.run)?;
        println!(
            "{:<26} x1({} s) = {:.4} m",
            case.name, d.run.summary.t_end_s, d.run.summary.final_displacement_m
        );
        done.push(d);
    }
    let mut variants = Vec::new();
    for (label, sets) in SOLENOID_VARIANTS {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        variants.push((label, simulate(CASES[0].name, CASES[0].toml, &sets)?));
    }

    let by = |name: &str| done.iter().find(|d| d.name == name).expect("case ran");
    let single = |stem: &str, d: &Done| -> Result<()> {
        kinematics(
            &dir.path(stem),
            &files::title(&d.scenario, &d.model),
            &[files::series(files::title(&d.scenario, &d.model), &d.run)],
        )?;
        Ok(())
    };
    single("fig5_solenoid", by("fig5_solenoid_6hz_1s"))?;
    single("fig7_solenoid", by("fig7_solenoid_6hz_3s"))?;
    single("fig8_centrifugal", by("fig8_centrifugal_6hz_3s"))?;
    let fig6: Vec<_> = ["fig6_centrifugal_3hz_1s", "fig6_centrifugal_6hz_1s", "fig6_centrifugal_9hz_1s"]
        .iter()
        .map(|n| {
            let d = by(n);
            files::series(format!("f = {} Hz", d.scenario.frequency_hz()), &d.run)
        })
        .collect();
    kinematics(&dir.path("fig6_centrifugal"), "Centrifugal robot at 3, 6 and 9 Hz (paper Fig. 6)", &fig6)?;

    let one_second: Vec<f64> =
        ["fig6_centrifugal_3hz_1s", "fig6_centrifugal_6hz_1s", "fig6_centrifugal_9hz_1s"]
            .iter()
            .map(|n| by(n).run.summary.final_displacement_m)
            .collect();
    speed_against_frequency(&dir.path("speed_vs_frequency"), &one_second)?;

    std::fs::write(dir.path("report.md"), report::render(&done, &variants)).context("writing report.md")?;
    let written = dir.commit().with_context(|| format!("moving output into {}", out.display()))?;
    println!("wrote {} (report.md, fig5-8 as PNG and SVG, one folder per scenario)", written.display());
    Ok(())
}
