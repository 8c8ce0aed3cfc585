//! The fitter on synthetic traces made by vibrobot itself: exact recovery without noise,
//! honest standard errors with noise, and its messages for bad traces.

use rand::rngs::Xoshiro256PlusPlus;
use rand::SeedableRng;
use vibrobot_scenario::output::Num;
use vibrobot_scenario::{Model, Scenario};
use vibrobot_study::fit::{fit, FitProblem, Trace};
use vibrobot_study::optimize::cmaes::standard_normal;
use vibrobot_study::optimize::parse_bounds;

const DAMPED: &str = include_str!("../../../scenarios/solenoid_damped.toml");
const TRUE: [f64; 3] = [3.979, 0.5, 2.0];
const VARY: [&str; 3] = ["excitation.amplitude_n=2:6", "robot.c1=0.1:2", "robot.rolling_damping_n_s_m=0.5:5"];
/// Noise of x1 (m) and v1 (m/s).
const SIGMA: [f64; 2] = [1e-4, 2e-3];

fn scenario(sets: &[String]) -> Scenario {
    Scenario::parse(DAMPED, "solenoid_damped.toml", sets).unwrap()
}

/// A 3-s trace of x1 and v1 at 100 Hz from the true parameters, with Gaussian noise of
/// `noise` times [`SIGMA`] and weights `1/σ²`.
fn synthetic(noise: f64, rng: &mut Xoshiro256PlusPlus) -> String {
    let s = scenario(&["simulation.t_end_s=3".into()]);
    let (model, _) = Model::from_scenario(&s).unwrap();
    let tr = model.run(&s).unwrap().trajectory;
    let (x, v) = (tr.column("x1").unwrap(), tr.column("v1").unwrap());
    let mut text = String::from("t,x1,v1,w_x1,w_v1\n");
    for k in (0..tr.len()).step_by(20) {
        let xn = x[k] + noise * SIGMA[0] * standard_normal(rng);
        let vn = v[k] + noise * SIGMA[1] * standard_normal(rng);
        let w = |s: f64| Num(1.0 / (s * s)).to_string();
        text += &format!("{},{},{},{},{}\n", Num(tr.t[k]), Num(xn), Num(vn), w(SIGMA[0]), w(SIGMA[1]));
    }
    text
}

/// The problem of fitting [`VARY`] to `trace`, from a base scenario with `start` values.
fn problem(trace: &str, start: [f64; 3]) -> FitProblem {
    let sets: Vec<String> =
        VARY.iter().zip(start).map(|(v, x)| format!("{}={x}", v.split('=').next().unwrap())).collect();
    let vary: Vec<String> = VARY.iter().map(|s| s.to_string()).collect();
    FitProblem::new(
        scenario(&sets),
        parse_bounds(&vary).unwrap(),
        Trace::parse(trace, "trace.csv").unwrap(),
        "trace.csv",
    )
    .unwrap()
}

#[test]
fn recovers_the_parameters_of_a_noise_free_trace() {
    let trace = synthetic(0.0, &mut Xoshiro256PlusPlus::seed_from_u64(0));
    let f = fit(&problem(&trace, [3.0, 1.0, 3.0]), 3, 1).unwrap();
    for (j, (x, t)) in f.x.iter().zip(TRUE).enumerate() {
        assert!(((x - t) / t).abs() < 1e-6, "parameter {j}: {x} against {t} ({f:?})");
    }
    assert_eq!(f.dof, 2 * 301 - 3);
}

#[test]
fn true_values_lie_within_two_standard_errors_in_nine_trials_of_ten() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(12);
    let trials = 50;
    let mut inside = [0; 3];
    for _ in 0..trials {
        let trace = synthetic(1.0, &mut rng);
        let f = fit(&problem(&trace, [3.5, 0.7, 2.5]), 1, 1).unwrap();
        for j in 0..3 {
            if (f.x[j] - TRUE[j]).abs() <= 2.0 * f.standard_errors[j] {
                inside[j] += 1;
            }
        }
    }
    for (j, n) in inside.iter().enumerate() {
        assert!(*n * 10 >= trials * 9, "parameter {j}: within 2 se in {n} of {trials} trials");
    }
}

#[test]
fn bad_traces_are_named() {
    let e = |text: &str| Trace::parse(text, "m.csv").unwrap_err().to_string();
    assert_eq!(e("time,x1\n0,0\n"), "m.csv: no column `t`");
    assert_eq!(e("t,y\n0,0\n"), "m.csv: none of the fitted columns x1, v1, a1, x2 (columns: t, y)");
    assert_eq!(e("t,x1\n0,0\n0.1,NaN\n"), "m.csv: row 2, column x1: `NaN` is not a finite number");
    assert_eq!(
        e("t,x1\n0,0\n0.2,1\n0.1,2\n"),
        "m.csv: row 3: t = 0.1 s does not increase (the row before has 0.2 s)"
    );
    let vary: Vec<String> = VARY.iter().map(|s| s.to_string()).collect();
    let short = FitProblem::new(
        scenario(&[]),
        parse_bounds(&vary).unwrap(),
        Trace::parse("t,x1\n0,0\n0.1,0.01\n0.2,0.02\n", "m.csv").unwrap(),
        "m.csv",
    )
    .unwrap_err()
    .to_string();
    assert_eq!(short, "m.csv: 3 values for 3 parameters; a fit needs more values than parameters");
    let centrifugal = Scenario::parse("[robot]\nkind = \"centrifugal\"\n", "c.toml", &[]).unwrap();
    let bounds = parse_bounds(&["robot.m1=1:2".into()]).unwrap();
    let lacking =
        FitProblem::new(centrifugal, bounds, Trace::parse("t,x2\n0,0\n0.1,0\n", "m.csv").unwrap(), "m.csv")
            .unwrap_err()
            .to_string();
    assert_eq!(lacking, "m.csv: column x2: the centrifugal robot has no such state");
}
