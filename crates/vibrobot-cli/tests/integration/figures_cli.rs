//! What the figures and report.md say: titles with the run's duration and scenario, axes with
//! names and units from the key registry, legends that say what each mark is, and report.md
//! defining its codes before the table uses them.

use crate::common::{ok, p, scenario};
use std::fs;
use std::path::Path;

/// The text of an SVG figure, its markup's entities decoded.
fn svg_text(path: &Path) -> String {
    fs::read_to_string(path).unwrap().replace("&apos;", "'").replace("&quot;", "\"").replace("&amp;", "&")
}

#[test]
fn reproduce_titles_legends_and_report() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("r");
    ok(&["reproduce", "--out", p(&out)]);
    // The 1-s and 3-s runs of one robot, and Figs. 5 and 7, have titles of their own.
    let fig5 = svg_text(&out.join("fig5_solenoid_6hz_1s/figure.svg"));
    let fig7 = svg_text(&out.join("fig7_solenoid_6hz_3s/figure.svg"));
    assert!(fig5.contains("1 s (fig5_solenoid_6hz_1s)") && fig7.contains("3 s (fig7_solenoid_6hz_3s)"));
    // Figs. 7 and 8: the curve is vibrobot's, set beside a SolidWorks figure.
    for f in ["fig7_solenoid.svg", "fig8_centrifugal.svg"] {
        let text = svg_text(&out.join(f));
        assert!(!text.contains("SolidWorks Motion; 6 Hz assumed)"), "{f}");
        assert!(
            text.contains("vibrobot's lumped equations at 6 Hz (assumed), beside the paper's Fig."),
            "{f}"
        );
    }
    let speed = svg_text(&out.join("speed_vs_frequency.svg"));
    assert!(speed.contains("paper, Fig. 6") && speed.contains("steady mean speed, m/s"));
    let report = fs::read_to_string(out.join("report.md")).unwrap();
    let codes = report.find("**A** force amplitude").expect("the codes are defined");
    assert!(codes < report.find("| Fig. |").unwrap(), "defined before the table");
    // One unit per column of compared numbers: the paper's in SI beside its words.
    assert!(report.contains("| about 175 mm in 3 s | 0.175 m | 0.8889 m in 3 s |"), "{report}");
    // A key at its bound has no standard error; "alone" only where the joint fit misses.
    assert!(
        report.contains("| `robot.rolling_resistance_n` | 0 | 0 … 1 | 0 | — (at its bound) |"),
        "{report}"
    );
    let solenoid = report.split("### Solenoid robot").nth(1).unwrap();
    let within = solenoid.lines().find(|l| l.starts_with("| 3 |")).unwrap();
    assert!(within.ends_with("| -0.05 | — |"), "{within}");
}

#[test]
fn study_figures_name_their_axes_and_marks() {
    let tmp = tempfile::tempdir().unwrap();
    let sol = scenario("solenoid_damped.toml");
    let sweep = tmp.path().join("s");
    ok(&[
        "sweep",
        &sol,
        "--vary",
        "excitation.frequency_hz=4,5",
        "--vary",
        "robot.delta0=0.004,0.008",
        "--out",
        p(&sweep),
    ]);
    let map = svg_text(&sweep.join("sweep.svg"));
    assert!(
        map.contains("frequency f, Hz") && map.contains("gap δ₀, m") && !map.contains("robot.delta0"),
        "{map}"
    );
    let branch = tmp.path().join("c");
    ok(&["continue", &sol, "--vary", "excitation.frequency_hz=2:12", "--out", p(&branch)]);
    let text = svg_text(&branch.join("branch.svg"));
    assert!(text.contains("fold") && text.contains("period doubling") && !text.contains("fold / doubling"));
    assert!(text.contains("frequency f, Hz") && !text.contains("excitation.frequency_hz"), "{text}");
    let orbit = tmp.path().join("o");
    ok(&["orbit", &scenario("fig6_centrifugal_6hz_1s.toml"), "--out", p(&orbit)]);
    for f in ["orbit.svg", "orbit-phase.svg"] {
        let text = svg_text(&orbit.join(f));
        assert!(!text.contains("x1 - x1(0)") && text.contains("x₁ − x₁(0)"), "{f}");
        assert!(!text.contains("orbit: phase"), "{f}: a second colon");
    }
    let run = tmp.path().join("e");
    ok(&["run", &scenario("fig8_centrifugal_6hz_3s.toml"), "--out", p(&run)]);
    let energy = svg_text(&run.join("energy.svg"));
    assert!(energy.contains("time t, s") && !energy.contains("t [s]") && !energy.contains("[J]"));
    // The centrifugal robot with an ideal clutch loses nothing: no losses panel.
    assert!(energy.contains("stored energy change (no losses)") && !energy.contains("losses stacked"));
}
