//! Period-doubling curves of the damped solenoid in the plane of frequency and gap, against
//! the one-parameter doublings and the brute-force period of the motion from rest.

use std::sync::atomic::AtomicBool;

use vibrobot_core::spec::Value;
use vibrobot_core::steady::Periodicity;
use vibrobot_scenario::Scenario;
use vibrobot_study::continuation::two_parameter::{doubling_curves, CurveOptions, DoublingCurve};
use vibrobot_study::continuation::{continue_orbit, ContinuationOptions, Label};
use vibrobot_study::grid::Grid;
use vibrobot_study::sweep::{Study, StudyOptions};

const F: &str = "excitation.frequency_hz";
const GAP: &str = "robot.delta0";

fn damped(t_end_s: f64) -> Scenario {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/solenoid_damped.toml");
    Scenario::load(&path, &[format!("simulation.t_end_s={t_end_s}")]).unwrap()
}

/// The period-doubling curves over 2-12 Hz and gaps of 2-20 mm, from the scenario's gap.
fn curves() -> Vec<DoublingCurve> {
    let opts = CurveOptions::new(F, (2.0, 12.0), GAP, (0.002, 0.02)).checked().unwrap();
    let found = doubling_curves(&damped(10.0), &opts).unwrap();
    assert_eq!(found.second_start, 0.009, "the scenario's own gap");
    assert!(found.failures.is_empty(), "{:?}", found.failures);
    found.curves
}

/// The frequency of `curve` at gap `g`, linear between the two points about `g` (none where
/// the curve does not reach `g` inside the box).
fn frequency_at(curve: &DoublingCurve, g: f64) -> Option<f64> {
    let w = curve.points.windows(2).find(|w| (w[0].parameters[1] - g) * (w[1].parameters[1] - g) <= 0.0)?;
    let (a, b) = (w[0].parameters, w[1].parameters);
    Some(a[0] + (b[0] - a[0]) * (g - a[1]) / (b[1] - a[1]))
}

/// At the scenario's own gap the curves pass through the doublings the one-parameter
/// continuation finds (where its period-2 branches start), and each half of each curve runs
/// to the box's edge.
#[test]
fn curves_pass_through_the_one_parameter_doublings() {
    let branches = continue_orbit(&damped(10.0), &ContinuationOptions::new(F, 2.0, 12.0)).unwrap();
    let doublings: Vec<f64> = branches
        .iter()
        .filter(|b| b.multiple == 2)
        .map(|b| {
            assert!(b.points[0].labels.contains(&Label::PeriodDoubling));
            b.points[0].parameter
        })
        .collect();
    let curves = curves();
    assert_eq!(curves.len(), doublings.len(), "one curve per doubling of the period-1 branch");
    for (c, f) in curves.iter().zip(&doublings) {
        let at = c
            .points
            .iter()
            .find(|p| (p.parameters[1] - 0.009).abs() <= 1e-15)
            .expect("a point at the scenario's gap");
        assert!((at.parameters[0] - f).abs() <= 1e-5, "{}: {} Hz against {f} Hz", c.name, at.parameters[0]);
        assert_eq!(c.ends.len(), 2);
        for end in &c.ends {
            assert!(end.edge, "{}: {}", c.name, end.reason);
        }
    }
}

/// Along every curve the multiplier nearest -1 is -1.
#[test]
fn curve_points_have_the_multiplier_minus_one() {
    for c in curves() {
        for p in &c.points {
            let (re, im) = p.critical;
            assert!(
                (re + 1.0).hypot(im) <= 1e-6,
                "{}: multiplier {re} + {im} i at {:?}",
                c.name,
                p.parameters
            );
        }
    }
}

/// At sampled gaps, the 5.83-Hz curve lies at the border between period 1 and period 2 that
/// brute-force simulations from rest find along frequency (grid spacing `h`): the decided
/// points on either side of it differ, and it lies within `h` of the band between
/// the last point of the one period and the first of the other. The spacing is 0.05 Hz: within
/// about 0.03 Hz of a doubling the brute force misjudges (a multiplier near -1 decays over
/// thousands of periods, and the steady-state test may find period 2 in the decaying motion,
/// as at 5.89 Hz and a gap of 5 mm, where the one-parameter continuation has the doubling at
/// 5.9196 Hz, the curve at 5.9196 Hz too, and a finer brute force the border at 5.88 Hz).
/// (Along the 11.19-Hz curve the motion from rest below it is not simply period 2: the
/// period-2 orbit doubles again close by, and other attractors coexist.)
#[test]
fn curves_follow_the_brute_force_period_border() {
    let h = 0.05;
    let curves = curves();
    let c = &curves[0];
    for gap in [0.005, 0.012, 0.018] {
        let f = frequency_at(c, gap).expect("the curve crosses the box");
        let mut s = damped(300.0);
        s.set(GAP, Value::Real(gap)).unwrap();
        let spec = format!("{F}={}:{}:21", f - 10.0 * h, f + 10.0 * h);
        let grid = Grid::parse(&[spec], false).unwrap();
        let options = StudyOptions { state_tol: 1e-8, ..StudyOptions::default() };
        let study = Study::of_scenario(s, "the damped solenoid", grid, options).unwrap();
        let indices: Vec<usize> = (0..study.grid.len()).collect();
        // Period 1 or not; undecided points left out.
        let decided: Vec<(f64, bool)> = study
            .run(&indices, &AtomicBool::new(false), &|| {})
            .into_iter()
            .filter_map(|row| match row.outcome.ok()?.steady.periodicity {
                Periodicity::Periodic(n) => Some((row.values[0], n == 1)),
                Periodicity::NotPeriodic => Some((row.values[0], false)),
                Periodicity::Undecided => None,
            })
            .collect();
        let changes: Vec<(f64, f64)> =
            decided.windows(2).filter(|w| w[0].1 != w[1].1).map(|w| (w[0].0, w[1].0)).collect();
        assert_eq!(changes.len(), 1, "{} at gap {gap}: period changes {changes:?} in {decided:?}", c.name);
        let (lo, hi) = changes[0];
        assert!(
            f >= lo - h && f <= hi + h,
            "{} at gap {gap}: the curve at {f} Hz, the brute-force border between {lo} and {hi} Hz",
            c.name
        );
    }
}
