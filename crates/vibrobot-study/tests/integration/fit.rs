//! The fitter on synthetic traces made by vibrobot itself: exact recovery without noise,
//! honest standard errors with noise, and its messages for bad traces.

use rand::rngs::Xoshiro256PlusPlus;
use rand::SeedableRng;
use vibrobot_scenario::output::Num;
use vibrobot_scenario::{Model, Scenario};
use vibrobot_study::fit::{fit, FitProblem, Trace};
use vibrobot_study::optimize::cmaes::standard_normal;
use vibrobot_study::optimize::parse_bounds;

const DAMPED: &str = include_str!("../../../../scenarios/solenoid_damped.toml");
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
    let tr = model.run_scenario(&s).unwrap().trajectory;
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
    assert_eq!(f.sensitivity, [true; 3], "the Jacobian from the sensitivities");
}

/// A 1.5-s trace of every column at 100 Hz from the true parameters, between the model's
/// samples (t = 0.003 + k/100 s, so every value is interpolated), with weights.
fn every_column(extra: &[&str]) -> String {
    let mut sets = vec!["simulation.t_end_s=1.6".to_string()];
    sets.extend(extra.iter().map(|s| s.to_string()));
    let s = scenario(&sets);
    let (model, _) = Model::from_scenario(&s).unwrap();
    let tr = model.run_scenario(&s).unwrap().trajectory;
    let mut text = String::from("t,x1,v1,a1,x2,w_a1\n");
    for k in 0..150 {
        let t = 0.003 + k as f64 * 0.01;
        let at = |ys: &[f64]| {
            let i = tr.t.partition_point(|s| *s < t);
            Num(ys[i]).to_string()
        };
        let (x1, v1, x2) = (tr.column("x1").unwrap(), tr.column("v1").unwrap(), tr.column("x2").unwrap());
        text += &format!("{},{},{},{},{},0.01\n", Num(t), at(x1), at(v1), at(&tr.a1), at(x2));
    }
    text
}

/// The Jacobian of the residuals at `x`: column `j` by central differences of whole runs.
fn fd_column(p: &FitProblem, x: &[f64], j: usize) -> Vec<f64> {
    let h = 1e-6 * x[j];
    let at = |d: f64| {
        let mut y = x.to_vec();
        y[j] += d;
        p.residuals(&y).unwrap()
    };
    at(h).iter().zip(at(-h)).map(|(a, b)| (a - b) / (2.0 * h)).collect()
}

#[test]
fn the_sensitivity_jacobian_is_that_of_the_residuals() {
    let trace = every_column(&[]);
    let p = problem(&trace, [3.0, 1.0, 3.0]);
    let x = [3.5, 0.8, 2.5];
    let columns = p.sensitivity_columns(&x);
    for (j, column) in columns.into_iter().enumerate() {
        let sens = column.expect("a sensitivity for a real key of a harmonic force");
        let fd = fd_column(&p, &x, j);
        let scale = fd.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let worst = sens.iter().zip(&fd).map(|(s, f)| (s - f).abs()).fold(0.0, f64::max);
        assert!(scale > 0.0 && worst <= 1e-5 * scale, "column {j}: off by {worst} of {scale}");
    }
}

#[test]
fn a_key_that_moves_the_forcings_breakpoints_takes_differences() {
    let trace = every_column(&["excitation.waveform=\"square\""]);
    let sets = ["excitation.waveform=\"square\"".to_string()];
    let bounds = parse_bounds(&["excitation.frequency_hz=4:8".into(), "robot.c1=0.1:2".into()]).unwrap();
    let p =
        FitProblem::new(scenario(&sets), bounds, Trace::parse(&trace, "t.csv").unwrap(), "t.csv").unwrap();
    let columns = p.sensitivity_columns(&[6.0, 0.5]);
    assert_eq!(columns[0], None, "the edges move with the frequency");
    assert!(columns[1].is_some(), "c1 moves no edge");
    let f = fit(&p, 1, 1).unwrap();
    assert_eq!(f.sensitivity, [false, true]);
    let json = vibrobot_study::fit::fit_json(&p, &f);
    assert_eq!(json["parameters"][0]["jacobian"], "finite differences");
    assert_eq!(json["parameters"][1]["jacobian"], "sensitivity");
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

/// The centrifugal robot with rolling damping, the scenario the points tests fit.
const CENTRIFUGAL: &str = "[robot]\nkind = \"centrifugal\"\nr = 0.02\nrolling_damping_n_s_m = 1.5\n";
const POINT_VARY: [&str; 2] = ["robot.r=0.005:0.05", "robot.rolling_damping_n_s_m=0:5"];

/// Points of every kind, at three frequencies, with the values vibrobot gives at `r = 0.02 m`
/// and `c_r = 1.5 N s/m`.
fn own_points() -> String {
    let points = [
        ("quantity = \"x1\"\nt_s = 1.0\nfrequency_hz = 3.0", "x1 at 1 s"),
        ("quantity = \"v1\"\nt_s = 0.7\nfrequency_hz = 6.0", "v1 at 0.7 s"),
        ("quantity = \"v1_max\"\nfrom_s = 0.5\nto_s = 1.0\nfrequency_hz = 9.0", "v1 max"),
        ("quantity = \"a1_min\"\nfrom_s = 0.0\nto_s = 1.0\nfrequency_hz = 9.0", "a1 min"),
        ("quantity = \"steady_mean_speed\"\nfrequency_hz = 6.0", "steady"),
    ];
    let draft: String = points
        .iter()
        .map(|(p, s)| format!("[[point]]\n{p}\nvalue = 0.0\ntolerance = 1e-3\nsource = \"{s}\"\n"))
        .collect();
    let pts = vibrobot_study::fit::points::parse(&draft, "draft.toml").unwrap();
    let base = Scenario::parse(CENTRIFUGAL, "c.toml", &[]).unwrap();
    let p = FitProblem::points(base, bounds(&POINT_VARY), pts.clone(), "draft.toml").unwrap();
    let model = p.predict_points(&pts, &[0.02, 1.5]).unwrap();
    points
        .iter()
        .zip(&model)
        .map(|((p, s), v)| {
            format!("[[point]]\n{p}\nvalue = {}\ntolerance = 1e-3\nsource = \"{s}\"\n", Num(*v))
        })
        .collect()
}

fn bounds(vary: &[&str]) -> Vec<vibrobot_study::optimize::Bound> {
    parse_bounds(&vary.iter().map(|s| s.to_string()).collect::<Vec<_>>()).unwrap()
}

#[test]
fn recovers_the_parameters_of_points_vibrobot_made() {
    let text = own_points();
    let pts = vibrobot_study::fit::points::parse(&text, "own.toml").unwrap();
    // Starts away from the truth (the scenario's own values are the first start).
    let base = Scenario::parse(
        CENTRIFUGAL,
        "c.toml",
        &["robot.r=0.04".into(), "robot.rolling_damping_n_s_m=4".into()],
    )
    .unwrap();
    let p = FitProblem::points(base, bounds(&POINT_VARY), pts, "own.toml").unwrap();
    let f = fit(&p, 1, 1).unwrap();
    for (x, t) in f.x.iter().zip([0.02, 1.5]) {
        assert!(((x - t) / t).abs() < 1e-6, "{x} against {t} ({f:?})");
    }
    assert_eq!(f.dof, 3);
    assert!(f.residuals.iter().all(|r| r.abs() < 1e-3), "{:?}", f.residuals);
    let json = vibrobot_study::fit::fit_json(&p, &f);
    assert_eq!(json["points"][4]["quantity"], "steady mean speed, 6 Hz");
    assert_eq!(json["points"][2]["quantity"], "v1 max over 0.5–1 s, 9 Hz");
    let reach = vibrobot_study::fit::reach(&p, &f, 2, 1);
    assert_eq!(reach.len(), 5);
    assert!(reach.iter().all(|r| *r <= 1.0), "{reach:?}");
}

#[test]
fn reach_finds_what_no_value_in_range_reproduces() {
    // A positive minimum speed: the ideal clutch grazes zero every period, for any r and c_r.
    let text =
        "[[point]]\nquantity = \"v1_min\"\nfrom_s = 0.5\nto_s = 1.0\nvalue = 0.04\ntolerance = 0.004\n\
                [[point]]\nquantity = \"x1\"\nt_s = 1.0\nvalue = 0.05\ntolerance = 0.005\n\
                [[point]]\nquantity = \"x1\"\nt_s = 0.5\nvalue = 0.02\ntolerance = 0.005\n";
    let pts = vibrobot_study::fit::points::parse(text, "p.toml").unwrap();
    let base = Scenario::parse(CENTRIFUGAL, "c.toml", &[]).unwrap();
    let p = FitProblem::points(base, bounds(&POINT_VARY), pts, "p.toml").unwrap();
    let f = fit(&p, 2, 1).unwrap();
    let reach = vibrobot_study::fit::reach(&p, &f, 2, 1);
    assert!((reach[0] - 10.0).abs() < 1e-3, "v1_min stays at 0: {reach:?}");
    assert!(reach[1] <= 1.0 && reach[2] <= 1.0, "{reach:?} ({f:?})");
}

#[test]
fn bad_points_files_are_named() {
    let e =
        |text: &str, origin: &str| vibrobot_study::fit::points::parse(text, origin).unwrap_err().to_string();
    let ok = "quantity = \"x1\"\nt_s = 1.0\nvalue = 0.01\ntolerance = 0.001\n";
    assert_eq!(e("", "p.toml"), "p.toml: no points");
    assert_eq!(e("quantity,value,tolerance\n", "p.csv"), "p.csv: no points");
    assert_eq!(e(ok, "p.txt"), "p.txt: the format follows the extension, .toml or .csv");
    assert_eq!(
        e(&format!("[[point]]\n{ok}[[point]]\nquantity = \"x3\"\nvalue = 1\ntolerance = 1\n"), "p.toml"),
        "p.toml: [[point]] 2: unknown quantity `x3` (known: x1, v1, a1, x2, x1_min, v1_min, a1_min, x2_min, \
         x1_max, v1_max, a1_max, x2_max, steady_mean_speed)"
    );
    assert_eq!(e("quantity,t_s,value\nx1,1,0.01\n", "p.csv"), "p.csv: no column `tolerance`");
    assert_eq!(
        e("quantity,t_s,value,tolerance\nx1,1,0.01,0.001\nx1,1,NaN,0.001\n", "p.csv"),
        "p.csv: row 2, value: `NaN` is not a finite number"
    );
    assert_eq!(
        e("[[point]]\nquantity = \"x1\"\nt_s = 1.0\nvalue = nan\ntolerance = 0.001\n", "p.toml"),
        "p.toml: [[point]] 1, value: `nan` is not a finite number"
    );
    assert_eq!(
        e("quantity,t_s,value,tolerance\nx1,1,0.01,0\n", "p.csv"),
        "p.csv: row 1, tolerance = 0: must be > 0"
    );
    assert_eq!(
        e("quantity,t_s,value,tolerance\nx1,1,0.01,-0.5\n", "p.csv"),
        "p.csv: row 1, tolerance = -0.5: must be > 0"
    );
    assert_eq!(
        e("quantity,value,tolerance\nx1,0.01,0.001\n", "p.csv"),
        "p.csv: row 1: quantity `x1` needs `t_s`"
    );
    assert_eq!(
        e("[[point]]\nquantity = \"x1\"\nt_s = 1\nvalue = 0.01\n", "p.toml"),
        "p.toml: [[point]] 1: quantity `x1` needs `tolerance`"
    );
    assert_eq!(
        e("quantity,t_s,value,tolerance\nsteady_mean_speed,1,0.01,0.001\n", "p.csv"),
        "p.csv: row 1: quantity `steady_mean_speed` takes no `t_s`"
    );
    assert_eq!(
        e("quantity,from_s,to_s,value,tolerance\nv1_max,1,0.5,0.01,0.001\n", "p.csv"),
        "p.csv: row 1: window from_s = 1 s to to_s = 0.5 s; needs 0 <= from_s < to_s"
    );
    assert_eq!(
        e("quantity,t_s,value,tolerance,sigma\nx1,1,0.01,0.001,2\n", "p.csv"),
        "p.csv: row 1: unknown key `sigma`"
    );
    assert_eq!(
        e("[[point]]\nt_s = 1.0\nvalue = 0.01\ntolerance = 0.001\n", "p.toml"),
        "p.toml: [[point]] 1: no `quantity`"
    );
    // A point of a state the robot does not have, and too few points for the parameters.
    let pts = |text: &str| vibrobot_study::fit::points::parse(text, "p.csv").unwrap();
    let base = || Scenario::parse(CENTRIFUGAL, "c.toml", &[]).unwrap();
    let lacking = FitProblem::points(
        base(),
        bounds(&POINT_VARY[..1]),
        pts("quantity,t_s,value,tolerance\nx2,1,0,1\nx1,1,0,1\n"),
        "p.csv",
    )
    .unwrap_err()
    .to_string();
    assert_eq!(lacking, "p.csv: column x2: the centrifugal robot has no such state");
    let short = FitProblem::points(
        base(),
        bounds(&POINT_VARY),
        pts("quantity,t_s,value,tolerance\nx1,1,0,1\nx1,0.5,0,1\n"),
        "p.csv",
    )
    .unwrap_err()
    .to_string();
    assert_eq!(short, "p.csv: 2 values for 2 parameters; a fit needs more values than parameters");
}

#[test]
fn shipped_points_files_parse_and_cite_the_paper() {
    for cal in &vibrobot_scenario::paper::CALIBRATIONS {
        let origin = format!("{}.toml", cal.points_path);
        let pts = vibrobot_study::fit::points::parse(cal.points, &origin).unwrap();
        assert!(pts.len() > cal.vary.len(), "{origin}");
        for p in &pts {
            assert!(p.source.starts_with("Sec. "), "{origin}: {p:?}");
            assert!((p.tolerance - 0.1 * p.value.abs()).abs() < 1e-12, "{origin}: 10 % tolerance: {p:?}");
        }
        let vary: Vec<String> = cal.vary.iter().map(|s| s.to_string()).collect();
        FitProblem::points(cal.case.scenario(&[]).unwrap(), parse_bounds(&vary).unwrap(), pts, &origin)
            .unwrap();
    }
}
