//! The section "Across lift-off" of `compare.md` and its figure `lift_off.png`.

use std::fmt::Write as _;

use anyhow::{Context, Result};
use vibrobot_core::models::centrifugal::CentrifugalParams;
use vibrobot_core::registry::Counterpart;
use vibrobot_core::Run;
use vibrobot_multibody::{MultibodyParams, MultibodyRun};
use vibrobot_plot::{xy, Curve, Marker, Scale, Style};
use vibrobot_scenario::number::{fixed, signed};
use vibrobot_scenario::outdir::OutDir;

use super::{airborne, axle_at_centre, gap, Case, Observer};
use crate::figure::capitalised;

/// Frequency at which the lumped centrifugal robot's normal load first reaches zero,
/// `m2 r w^2 = (m1 + m2) g cos(alpha)`.
pub(super) fn lumped_lift_off_hz(p: &CentrifugalParams) -> f64 {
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
pub(super) fn lift_off_steps(case: &Case) -> usize {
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
    /// The planar body (`None`: it does not take the scenario).
    planar: Option<(f64, f64)>,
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

/// What the planar body showed across lift-off: its largest gap to the multibody robot and
/// where, or why it did not run.
fn planar_finding(case: &Case, points: &[Point]) -> String {
    match &case.planar {
        Some(Err(e)) => format!("\nThe planar body does not take this scenario: {e}.\n"),
        None => String::new(),
        Some(Ok(_)) => {
            let gaps = points.iter().filter_map(|q| q.planar.map(|p| (q.frequency_hz, gap(p.0, q.mb.0))));
            let Some((f, g)) = gaps.clone().max_by(|a, b| a.1.abs().total_cmp(&b.1.abs())) else {
                return String::new();
            };
            let within = gaps.clone().filter(|(_, g)| g.abs() <= 5.0).count();
            format!(
                "\nThe planar lumped body (`robot.body = \"planar\"`) pitches, lifts each axle on its own \
                 and carries the wheels' mass and spin: across these frequencies it stays within \
                 {:.1} % of the multibody robot (largest gap {g:+.1} % at {f} Hz; within 5 % at {within} of \
                 {} frequencies).\n",
                g.abs(),
                gaps.count()
            )
        }
    }
}

/// The section "Across lift-off" of `compare.md`, and its figure `lift_off.png`: the robot of
/// `case` from 0.85 to 1.4 times the lumped lift-off frequency: the lumped point mass without
/// and with flight, the planar body (where it takes the scenario), the multibody model as given
/// and with the rotor axle at the frame's centre.
pub(super) fn across_lift_off(case: &Case, dir: &OutDir, observer: &dyn Observer) -> Result<String> {
    let Some(f_lift) = lift_off_hz(case) else {
        return Ok(String::new());
    };
    let lumped = |flight: bool, f: f64| -> Result<Result<Run, String>> {
        let (s, model) = case.source.lumped(case.name, flight, &[format!("excitation.frequency_hz={f}")])?;
        Ok(model.run_scenario(&s).map_err(|e| e.to_string()))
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
    let planar = |f: f64| -> Result<Option<(f64, f64)>> {
        let Some(Ok(_)) = &case.planar else {
            return Ok(None);
        };
        let (s, model) = case
            .source
            .planar(case.name, &[format!("excitation.frequency_hz={f}")])
            .map_err(anyhow::Error::msg)?;
        let run = model
            .run_scenario(&s)
            .with_context(|| format!("{} at {f} Hz: planar lumped run failed", case.name))?;
        Ok(Some((run.summary.mean_speed_m_s, airborne(&run))))
    };
    let mut points = Vec::new();
    for f in frequencies(f_lift, 1.0) {
        observer.begin(&format!("{} across lift-off, {f} Hz", case.name));
        observer.end();
        let p = MultibodyParams { frequency_hz: f, ..case.p };
        let centred = axle_at_centre(&p).map(|c| case.simulate(&c)).transpose()?;
        points.push(Point {
            frequency_hz: f,
            lumped: held(f)?,
            flight: flying(f)?,
            planar: planar(f)?,
            mb: mb_point(&case.simulate(&p)?),
            centred: centred.as_ref().map(mb_point),
        });
    }
    let fine = frequencies(f_lift, 5.0);
    let (mut held_f, mut held_v, mut flight_v, mut planar_f, mut planar_v) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for &f in &fine {
        observer.begin(&format!("{}, lumped across lift-off, {f} Hz", case.name));
        observer.end();
        if let Some(v) = held(f)? {
            held_f.push(f);
            held_v.push(v);
        }
        flight_v.push(flying(f)?.0);
        if let Some((v, _)) = planar(f)? {
            planar_f.push(f);
            planar_v.push(v);
        }
    }
    let coarse: Vec<f64> = points.iter().map(|q| q.frequency_hz).collect();
    let mb_v: Vec<f64> = points.iter().map(|q| q.mb.0).collect();
    let (centred_f, centred_v): (Vec<f64>, Vec<f64>) =
        points.iter().filter_map(|q| q.centred.map(|c| (q.frequency_hz, c.0))).unzip();
    // Where two series coincide both stay visible: the lumped line is dashed over the one with
    // flight, the axle-at-centre points are open diamonds around the multibody dots.
    let all_v = || held_v.iter().chain(&mb_v).chain(&flight_v).chain(&centred_v).chain(&planar_v).copied();
    let (lo, hi) = all_v().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    let lift_label = format!("lumped lift-off, {f_lift:.2} Hz");
    let mut curves = vec![
        Curve { label: "lumped".into(), x: &held_f, y: &held_v, style: Style::Dashed },
        Curve { label: "multibody".into(), x: &coarse, y: &mb_v, style: Style::Markers },
        Curve { label: "lumped, flight".into(), x: &fine, y: &flight_v, style: Style::Line },
    ];
    if !planar_f.is_empty() {
        curves.push(Curve { label: "lumped, planar".into(), x: &planar_f, y: &planar_v, style: Style::Line });
    }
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
    md += "| f, Hz | lumped, m/s | lumped, flight, m/s | planar, m/s | multibody, m/s | axle at centre, m/s | airborne: flight, planar, multibody, axle at centre | lumped vs multibody | lumped, flight vs multibody | planar vs multibody | lumped, flight vs axle at centre |\n";
    md += "|---|---|---|---|---|---|---|---|---|---|---|\n";
    let gap_cell = |v: Option<f64>, to: Option<f64>| match (v, to) {
        (Some(v), Some(to)) => format!("{} %", signed(gap(v, to), 1)),
        _ => "—".into(),
    };
    for q in &points {
        let centred = q.centred.map(|c| c.0);
        let airborne = [Some(q.flight.1), q.planar.map(|p| p.1), Some(q.mb.1), q.centred.map(|c| c.1)]
            .map(percent_cell)
            .join(", ");
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {airborne} | {} | {} | {} | {} |",
            q.frequency_hz,
            speed_cell(q.lumped),
            fixed(q.flight.0, 4),
            speed_cell(q.planar.map(|p| p.0)),
            fixed(q.mb.0, 4),
            speed_cell(centred),
            gap_cell(q.lumped, Some(q.mb.0)),
            gap_cell(Some(q.flight.0), Some(q.mb.0)),
            gap_cell(q.planar.map(|p| p.0), Some(q.mb.0)),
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
    md += &planar_finding(case, &points);
    Ok(md)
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
}
