//! `vibrobot reproduce`: the paper's scenarios, their figures and the reproduction report
//! (computed by [`vibrobot_study::reproduction`]).
//!
//! The cases and the figures the paper reports come from the catalogue
//! [`vibrobot_scenario::paper`] (the scenario files of `scenarios/`, compiled in), so the
//! command needs no arguments and works from any directory.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use vibrobot_core::{reference, Run};
use vibrobot_plot::{kinematics, stacked_xy, Axes, Curve, Scale, Style};
use vibrobot_scenario::outdir::OutDir;
use vibrobot_scenario::paper::{self, Calibration, Case, Measure, Printed};
use vibrobot_scenario::{Model, Scenario};
use vibrobot_study::reproduction::{self, Calibrated};

use crate::files;

/// A finished case.
struct Done {
    name: &'static str,
    scenario: Scenario,
    model: Model,
    run: Run,
}

fn simulate(case: &Case, sets: &[String]) -> Result<Done> {
    let scenario = case.scenario(sets)?;
    let (model, _) = Model::from_scenario(&scenario)?;
    let run = model.run_scenario(&scenario).with_context(|| format!("simulating {}", case.name))?;
    Ok(Done { name: case.name, scenario, model, run })
}

/// Beyond the paper's three frequencies, 1–12 Hz: the centrifugal robot's steady mean speed
/// from vibrobot (steady-state runs) and its closed form, and the 1-s displacement of Fig. 6's
/// scenario from vibrobot against the paper's three points (markers: nothing was measured
/// between them). Speed and displacement have panels of their own.
fn speed_against_frequency(stem: &Path) -> Result<()> {
    let f: Vec<f64> = (0..=44).map(|i| 1.0 + 0.25 * i as f64).collect();
    let mut measured = Vec::with_capacity(f.len());
    for &fi in &f {
        let toml = format!("[robot]\nkind = \"centrifugal\"\n[excitation]\nfrequency_hz = {fi}\n[simulation]\nt_end_s = 20.0\n");
        let s = Scenario::parse(&toml, "speed_vs_frequency", &[])?;
        let (model, _) = Model::from_scenario(&s)?;
        let st =
            model.steady(None, &s.options(), &vibrobot_study::StudyOptions::default().steady(&s), false)?;
        measured.push(st.steady_mean_speed_m_s);
    }
    // The 1-s displacement wavers with the fraction of a period the second ends in: sampled
    // finely enough (0.05 Hz) to draw that as a curve.
    let fine: Vec<f64> = (0..=220).map(|i| 1.0 + 0.05 * i as f64).collect();
    let mut one_second = Vec::with_capacity(fine.len());
    for &fi in &fine {
        let d = simulate(&paper::FIG6_6HZ, &[format!("excitation.frequency_hz={fi}")])?;
        one_second.push(d.run.summary.final_displacement_m);
    }
    let Printed { m1, m2, r } = paper::PRINTED;
    let exact: Vec<f64> = f.iter().map(|&fi| reference::centrifugal_mean_speed(m1, m2, r, fi)).collect();
    let (pf, pv): (Vec<f64>, Vec<f64>) = [&paper::FIG6_3HZ, &paper::FIG6_6HZ, &paper::FIG6_9HZ]
        .iter()
        .map(|c| (c.frequency_hz, paper::reported(c, Measure::Displacement).value))
        .unzip();
    // vibrobot keeps one colour in both panels; the paper's values are the black open diamonds
    // of every figure.
    let speeds = [
        Curve { label: "vibrobot".into(), x: &f, y: &measured, style: Style::Markers },
        Curve {
            label: "closed form m₂ r ω / (m₁ + m₂)".into(), x: &f, y: &exact, style: Style::Reference
        },
    ];
    let displacements = [
        Curve { label: "vibrobot".into(), x: &fine, y: &one_second, style: Style::Line },
        Curve { label: "paper, Fig. 6".into(), x: &pf, y: &pv, style: Style::Reported },
    ];
    let panels = [
        Axes { y_label: "steady mean speed, m/s", curves: &speeds },
        Axes { y_label: "displacement in 1 s (Fig. 6 scenario), m", curves: &displacements },
    ];
    let title = "Centrifugal robot against frequency, printed parameters";
    stacked_xy(stem, title, "frequency f, Hz", &panels, Scale::default())?;
    Ok(())
}

/// Calibrates `cal` ([`reproduction::calibrate`]) and writes the fit's files into `folder`.
fn calibrate(cal: &'static Calibration, folder: &Path) -> Result<Calibrated> {
    let c = reproduction::calibrate(cal)?;
    std::fs::create_dir_all(folder)?;
    crate::fit::write(folder, &c.problem, &c.fit)?;
    Ok(c)
}

pub fn reproduce(out: &Path) -> Result<()> {
    let dir = OutDir::create(out).with_context(|| format!("creating output directory {}", out.display()))?;
    let mut done = Vec::new();
    for case in paper::CASES {
        let d = simulate(case, &[])?;
        files::write_run(&dir.root().join(case.name), case.name, &d.scenario, &d.model, &d.run)?;
        println!(
            "{:<26} x1({} s) = {:.4} m",
            case.name, d.run.summary.t_end_s, d.run.summary.final_displacement_m
        );
        done.push(d);
    }
    let mut variants = Vec::new();
    for (label, sets) in paper::SOLENOID_VARIANTS {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        variants.push((label, simulate(&paper::FIG5, &sets)?));
    }

    let by = |case: &Case| done.iter().find(|d| d.name == case.name).expect("case ran");
    // Titles name the run; the legend says which of the paper's figures it stands beside (and
    // for Figs. 7-8, which are SolidWorks Motion results at a frequency the paper does not
    // state, that the curve is vibrobot's equations at an assumed 6 Hz, not SolidWorks').
    let single = |stem: &str, d: &Done, legend: &str| -> Result<()> {
        let title = files::run_title(&d.scenario, &d.model, d.name);
        kinematics(&dir.path(stem), &title, &[files::series(legend.into(), &d.run)])?;
        Ok(())
    };
    single("fig5_solenoid", by(&paper::FIG5), "vibrobot's lumped equations, for the paper's Fig. 5")?;
    single(
        "fig7_solenoid",
        by(&paper::FIG7),
        "vibrobot's lumped equations at 6 Hz (assumed), beside the paper's Fig. 7, a SolidWorks Motion run",
    )?;
    single(
        "fig8_centrifugal",
        by(&paper::FIG8),
        "vibrobot's lumped equations at 6 Hz (assumed), beside the paper's Fig. 8, a SolidWorks Motion run",
    )?;
    let fig6: Vec<_> = [&paper::FIG6_3HZ, &paper::FIG6_6HZ, &paper::FIG6_9HZ]
        .iter()
        .map(|c| {
            let d = by(c);
            files::series(format!("f = {} Hz", d.scenario.frequency_hz()), &d.run)
        })
        .collect();
    kinematics(
        &dir.path("fig6_centrifugal"),
        "Centrifugal robot at 3, 6 and 9 Hz, 1 s: vibrobot's lumped equations, for the paper's Fig. 6",
        &fig6,
    )?;
    speed_against_frequency(&dir.path("speed_vs_frequency"))?;

    let cases: Vec<(&str, &Run)> = done.iter().map(|d| (d.name, &d.run)).collect();
    let variants: Vec<(&str, &Run)> = variants.iter().map(|(label, d)| (*label, &d.run)).collect();
    let mut calibrated = Vec::new();
    for cal in &paper::CALIBRATIONS {
        let started = Instant::now();
        let c = calibrate(cal, &dir.root().join(format!("calibrated_{}", cal.robot)))
            .with_context(|| format!("calibrating the {} robot", cal.robot))?;
        println!(
            "calibrated {:<15} residual norm {:.3} over {} points in {:.1} s",
            cal.robot,
            c.fit.residual_norm,
            c.problem.len(),
            started.elapsed().as_secs_f64()
        );
        calibrated.push(c);
    }
    let md = reproduction::report(&cases, &variants, &calibrated);
    std::fs::write(dir.path("report.md"), md).context("writing report.md")?;
    let written = dir.commit().with_context(|| format!("moving output into {}", out.display()))?;
    println!(
        "wrote {} (report.md, fig5-8 as PNG and SVG, one folder per scenario and per calibration)",
        written.display()
    );
    Ok(())
}
