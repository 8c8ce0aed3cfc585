//! `vibrobot reproduce`: the paper's scenarios, their figures and the reproduction report.
//!
//! The scenario files are the ones shipped in `scenarios/`, compiled in, so the command needs
//! no arguments and works from any directory.

use std::path::Path;

use anyhow::{Context, Result};
use vibrobot_core::Run;
use vibrobot_plot::kinematics;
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

    std::fs::write(dir.path("report.md"), report::render(&done, &variants)).context("writing report.md")?;
    let written = dir.commit().with_context(|| format!("moving output into {}", out.display()))?;
    println!("wrote {} (report.md, fig5-8 as PNG and SVG, one folder per scenario)", written.display());
    Ok(())
}
