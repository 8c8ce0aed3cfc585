//! `report.md`: each figure the paper reports beside the number the model gives.

use std::fmt::Write;

use vibrobot_core::reference;
use vibrobot_core::Run;

use crate::reproduce::Done;

/// Speed range over the steady window (the last half of the run, whole periods).
fn steady_speed_range(run: &Run) -> (f64, f64) {
    let t0 = run.summary.steady_window_start_s;
    let tr = &run.trajectory;
    tr.t.iter()
        .zip(&tr.y[1])
        .filter(|(t, _)| **t >= t0)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (_, v)| (lo.min(*v), hi.max(*v)))
}

/// `v` to `decimals` decimals, or `0` where it rounds to zero: a minimum that is round-off
/// (a speed of -4.7e-25 m/s) would otherwise print as "-0.0000".
pub(crate) fn fixed(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-').trim_start_matches(['0', '.']).is_empty() {
        "0".into()
    } else {
        s
    }
}

fn peak_accel(run: &Run) -> f64 {
    run.summary.max_accel_m_s2.abs().max(run.summary.min_accel_m_s2.abs())
}

struct Row {
    figure: &'static str,
    quantity: &'static str,
    paper: &'static str,
    paper_value: f64,
    model: String,
    model_value: f64,
    note: &'static str,
}

pub fn render(done: &[Done], variants: &[(&str, Done)]) -> String {
    let by = |name: &str| &done.iter().find(|d| d.name == name).expect("case ran").run;
    let s5 = by("fig5_solenoid_6hz_1s");
    let c3 = by("fig6_centrifugal_3hz_1s");
    let c6 = by("fig6_centrifugal_6hz_1s");
    let c9 = by("fig6_centrifugal_9hz_1s");
    let s7 = by("fig7_solenoid_6hz_3s");
    let c8 = by("fig8_centrifugal_6hz_3s");
    let range = |r: (f64, f64)| format!("{} … {} m/s", fixed(r.0, 4), fixed(r.1, 4));
    let accel = |run: &Run| {
        format!("{} … {} m/s²", fixed(run.summary.min_accel_m_s2, 3), fixed(run.summary.max_accel_m_s2, 3))
    };
    let disp = |run: &Run| format!("{:.4} m in {} s", run.summary.final_displacement_m, run.summary.t_end_s);
    let rows = vec![
        Row {
            figure: "5",
            quantity: "acceleration",
            paper: "about ±2 m/s²",
            paper_value: 2.0,
            model: accel(s5),
            model_value: peak_accel(s5),
            note: "S",
        },
        Row {
            figure: "5",
            quantity: "speed range",
            paper: "0 … 0.12 m/s",
            paper_value: 0.12,
            model: range((s5.summary.min_speed_m_s, s5.summary.max_speed_m_s)),
            model_value: s5.summary.max_speed_m_s,
            note: "S",
        },
        Row {
            figure: "5",
            quantity: "displacement",
            paper: "about 0.06 m in 1 s",
            paper_value: 0.06,
            model: disp(s5),
            model_value: s5.summary.final_displacement_m,
            note: "S",
        },
        Row {
            figure: "6, 3 Hz",
            quantity: "speed range",
            paper: "0 … 0.02 m/s",
            paper_value: 0.02,
            model: range((c3.summary.min_speed_m_s, c3.summary.max_speed_m_s)),
            model_value: c3.summary.max_speed_m_s,
            note: "A, F",
        },
        Row {
            figure: "6, 3 Hz",
            quantity: "displacement",
            paper: "about 0.014 m in 1 s",
            paper_value: 0.014,
            model: disp(c3),
            model_value: c3.summary.final_displacement_m,
            note: "F",
        },
        Row {
            figure: "6, 6 Hz",
            quantity: "acceleration",
            paper: "about ±0.68 m/s²",
            paper_value: 0.68,
            model: accel(c6),
            model_value: peak_accel(c6),
            note: "A",
        },
        Row {
            figure: "6, 6 Hz",
            quantity: "steady speed range",
            paper: "0.04 … 0.075 m/s (printed 0.4 … 0.75)",
            paper_value: 0.075,
            model: range(steady_speed_range(c6)),
            model_value: steady_speed_range(c6).1,
            note: "A, M",
        },
        Row {
            figure: "6, 6 Hz",
            quantity: "displacement",
            paper: "about 0.056 m in 1 s",
            paper_value: 0.056,
            model: disp(c6),
            model_value: c6.summary.final_displacement_m,
            note: "F",
        },
        Row {
            figure: "6, 9 Hz",
            quantity: "steady speed range",
            paper: "0.086 … 0.17 m/s",
            paper_value: 0.17,
            model: range(steady_speed_range(c9)),
            model_value: steady_speed_range(c9).1,
            note: "A, M",
        },
        Row {
            figure: "6, 9 Hz",
            quantity: "displacement",
            paper: "about 0.126 m in 1 s",
            paper_value: 0.126,
            model: disp(c9),
            model_value: c9.summary.final_displacement_m,
            note: "F",
        },
        Row {
            figure: "7",
            quantity: "acceleration",
            paper: "about ±2000 mm/s² and more",
            paper_value: 2.0,
            model: accel(s7),
            model_value: peak_accel(s7),
            note: "S, W",
        },
        Row {
            figure: "7",
            quantity: "speed range",
            paper: "0 … 117 mm/s",
            paper_value: 0.117,
            model: range((s7.summary.min_speed_m_s, s7.summary.max_speed_m_s)),
            model_value: s7.summary.max_speed_m_s,
            note: "S, W",
        },
        Row {
            figure: "7",
            quantity: "displacement",
            paper: "about 175 mm in 3 s",
            paper_value: 0.175,
            model: disp(s7),
            model_value: s7.summary.final_displacement_m,
            note: "S, W",
        },
        Row {
            figure: "8",
            quantity: "acceleration",
            paper: "about ±676 mm/s²",
            paper_value: 0.676,
            model: accel(c8),
            model_value: peak_accel(c8),
            note: "A, W",
        },
        Row {
            figure: "8",
            quantity: "steady speed range",
            paper: "38 … 75 mm/s",
            paper_value: 0.075,
            model: range(steady_speed_range(c8)),
            model_value: steady_speed_range(c8).1,
            note: "A, M, W",
        },
        Row {
            figure: "8",
            quantity: "displacement",
            paper: "about 169 mm in 3 s",
            paper_value: 0.169,
            model: disp(c8),
            model_value: c8.summary.final_displacement_m,
            note: "F, W",
        },
        Row {
            figure: "conclusions",
            quantity: "centrifugal mean speed",
            paper: "about 56 mm/s",
            paper_value: 0.056,
            model: format!("{:.4} m/s (6 Hz, steady)", c8.summary.steady_mean_speed_m_s),
            model_value: c8.summary.steady_mean_speed_m_s,
            note: "A, W",
        },
        Row {
            figure: "conclusions",
            quantity: "solenoid mean speed",
            paper: "about 60 mm/s",
            paper_value: 0.060,
            model: format!("{:.4} m/s (6 Hz, steady)", s7.summary.steady_mean_speed_m_s),
            model_value: s7.summary.steady_mean_speed_m_s,
            note: "S, W",
        },
    ];
    let mut md = String::new();
    let _ = writeln!(md, "# Reproduction of the paper's figures\n");
    let _ = writeln!(md, "Generated by `vibrobot reproduce` (vibrobot {}).\n", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(
        md,
        "| Fig. | quantity | paper | vibrobot | paper / vibrobot | see |\n|---|---|---|---|---|---|"
    );
    for r in &rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {:.2} | {} |",
            r.figure,
            r.quantity,
            r.paper,
            r.model,
            r.paper_value / r.model_value,
            r.note
        );
    }
    let _ = writeln!(md, "\n## Solenoid variants (1 s)\n\n| variant | displacement | speed range | acceleration |\n|---|---|---|---|");
    for (label, d) in variants {
        let s = &d.run.summary;
        let _ = writeln!(
            md,
            "| {label} | {} m | {} … {} m/s | {} … {} m/s² |",
            fixed(s.final_displacement_m, 4),
            fixed(s.min_speed_m_s, 4),
            fixed(s.max_speed_m_s, 4),
            fixed(s.min_accel_m_s2, 3),
            fixed(s.max_accel_m_s2, 3)
        );
    }
    md += &explanations(done, variants, c6, c9);
    md
}

/// The notes the table points to, with the numbers they rest on.
fn explanations(done: &[Done], variants: &[(&str, Done)], c6: &Run, c9: &Run) -> String {
    let by = |name: &str| &done.iter().find(|d| d.name == name).expect("case ran").run;
    let (m1, m2, r) = (1.05, 0.1, 0.028);
    let w6 = std::f64::consts::TAU * 6.0;
    let a6 = m2 * r * w6 * w6 / (m1 + m2);
    let mr_needed = 0.68 * (m1 + m2) / (w6 * w6);
    let v = |f: f64| reference::centrifugal_mean_speed(m1, m2, r, f);
    let x = |name: &str| by(name).summary.final_displacement_m;
    let (x3, x9) = (x("fig6_centrifugal_3hz_1s"), x("fig6_centrifugal_9hz_1s"));
    let (x5, x7) = (x("fig5_solenoid_6hz_1s"), x("fig7_solenoid_6hz_3s"));
    let s7 = &by("fig7_solenoid_6hz_3s").summary;
    let mut solenoid_1s: Vec<f64> =
        variants.iter().map(|(_, d)| d.run.summary.final_displacement_m).collect();
    solenoid_1s.push(x5);
    let lo = solenoid_1s.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = solenoid_1s.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let reach = if lo > 0.06 {
        "none of them comes down to the paper's 0.06 m".to_string()
    } else {
        format!("the smallest, {lo:.3} m, is at or below the paper's 0.06 m")
    };
    let min6 = fixed(steady_speed_range(c6).0, 4);
    let min9 = fixed(steady_speed_range(c9).0, 4);
    format!(
        "
## Notes

The model numbers come from the equations of `shared/spec/models.md` with the parameters the
paper prints (m1 = 1.05 kg, m2 = 0.1 kg, r = 0.028 m, delta0 = 0.009 m, k1 = 22 N/m,
k2 = 1000 N/m); nothing was tuned to match. \"paper / vibrobot\" divides the paper's number by
the model's peak (acceleration, speed) or final (displacement, mean speed) value.

**W — what Figs. 7 and 8 are.** They are the paper's SolidWorks Motion simulations
(Section 7), not solutions of eqs (1)–(7) in Mathematica like Figs. 5 and 6, and Section 7
states no excitation frequency. vibrobot runs them at 6 Hz, the frequency of the paper's
Mathematica solenoid case (Section 6): an assumption, not the paper's statement. Their rows
compare the equations with the paper's multibody simulation at that assumed frequency.

**A — force amplitude.** In eqs (5)–(7) the rolling robot accelerates at
m2 r w² cos(wt) / (m1 + m2): amplitude {a6:.3} m/s² at 6 Hz with the printed parameters (the
model gives exactly this, see row 6 Hz). The paper's ±0.68 m/s² (Fig. 6) and ±676 mm/s²
(Fig. 8) are {ra:.2} of it; they would need an unbalance m2·r = {mr_needed:.2e} kg·m instead of
the printed 2.8e-3 kg·m. Speed ranges and mean speeds scale with the same factor.

**M — minimum speed.** With an ideal overrunning clutch the steady motion is
v1 = (A/w)(1 + sin wt) (closed form of the spec): the speed touches zero once per period
(logged as `clutch_graze` events) and its mean equals its amplitude. vibrobot's steady-window
minimum is {min6} m/s at 6 Hz and {min9} m/s at 9 Hz. The paper's positive minima
(0.04 m/s at 6 Hz, 0.086 m/s at 9 Hz, 38 mm/s in Fig. 8) cannot occur in eqs (5)–(7) for any
m1, m2, r or f: they need a force that never pulls the body back, or a clutch that slips.

**F — frequency scaling** (figure `speed_vs_frequency.png`). The model's mean speed
m2 r w / (m1 + m2) is proportional to f:
{v3:.4}, {v6:.4} and {v9:.4} m/s at 3, 6 and 9 Hz. The paper's 1-s displacements 0.014, 0.056
and 0.126 m grow as 1 : 4 : 9, i.e. like f², like the force amplitude, not like the rolling
speed F0/(M w) of the clutch model. So the 9-Hz displacement agrees ({x9:.4} m against 0.126 m)
while the 3-Hz one is {r3:.1} times the paper's: no single parameter set makes all three agree.

**S — solenoid.** The paper states neither the solenoid force waveform nor how eq. (1)'s
doubled plunger mass was meant; vibrobot's paper scenario takes the harmonic push-pull force
F0 cos(wt) with F0 = 3.979 N (the rotor's m2 r w² at 6 Hz, as the paper says) and eq. (1) as
printed (M_b = m1 + m2). The robot then travels {x5:.3} m in 1 s and {x7:.3} m in 3 s
(steady {sv7:.3} m/s), {k5:.1} and {k7:.1} times the paper's 0.06 m and 175 mm — factors of
the same order as row A's. The variants above (physical inertia, square and pulse waveforms,
a damped buffer) span {lo:.3} … {hi:.3} m in 1 s; {reach}. The model's acceleration peaks
(up to {amax:.1} m/s²) are the buffer impacts through k2 = 1000 N/m; in the paper's Figs. 5 and 7
the impacts reach only about ±2 m/s².
",
        ra = 0.68 / a6,
        v3 = v(3.0),
        v6 = v(6.0),
        v9 = v(9.0),
        r3 = x3 / 0.014,
        sv7 = s7.steady_mean_speed_m_s,
        k5 = x5 / 0.06,
        k7 = x7 / 0.175,
        amax = s7.max_accel_m_s2,
    )
}

#[cfg(test)]
mod tests {
    use super::fixed;

    #[test]
    fn round_off_prints_as_zero() {
        // The defect: a round-off minimum printed with its sign.
        assert_eq!(format!("{:.4}", -4.7e-25), "-0.0000");
        assert_eq!(fixed(-4.7e-25, 4), "0");
        assert_eq!(fixed(-4e-5, 4), "0");
        assert_eq!(fixed(0.0, 3), "0");
        assert_eq!(fixed(-6e-5, 4), "-0.0001");
        assert_eq!(fixed(0.07512, 4), "0.0751");
        assert_eq!(fixed(-12.3456, 3), "-12.346");
        assert_eq!(fixed(100.0, 0), "100");
    }
}
