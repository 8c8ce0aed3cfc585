//! The optimiser against brute-force sweeps of the damped solenoid robot, its constraints,
//! its determinism, and its messages for bad input.

use std::sync::atomic::AtomicBool;

use vibrobot_scenario::Scenario;
use vibrobot_study::optimize::{
    optimize, parse_bounds, Constraint, Evaluation, Objective, OptimizeError, Problem, Settings,
};
use vibrobot_study::StudyOptions;

const DAMPED: &str = include_str!("../../../scenarios/solenoid_damped.toml");

fn problem(vary: &[&str], objective: &str, constraints: &[&str]) -> Problem {
    let base = Scenario::parse(DAMPED, "solenoid_damped.toml", &[]).unwrap();
    let vary: Vec<String> = vary.iter().map(|s| s.to_string()).collect();
    let constraints = constraints.iter().map(|c| Constraint::parse(c).unwrap()).collect();
    Problem::new(
        base,
        parse_bounds(&vary).unwrap(),
        Objective::parse(objective).unwrap(),
        constraints,
        StudyOptions::default(),
    )
    .unwrap()
}

/// Every point of the grid with `n[i]` values over `[lo[i], hi[i]]` (unit coordinates).
fn brute_force(p: &Problem, lo: &[f64], hi: &[f64], n: &[usize]) -> Vec<Evaluation> {
    use rayon::prelude::*;
    let total: usize = n.iter().product();
    (0..total)
        .into_par_iter()
        .map(|mut k| {
            let mut u = vec![0.0; n.len()];
            for i in (0..n.len()).rev() {
                u[i] = lo[i] + (hi[i] - lo[i]) * (k % n[i]) as f64 / (n[i] - 1) as f64;
                k /= n[i];
            }
            p.evaluate(&u)
        })
        .collect()
}

fn best(points: &[Evaluation]) -> &Evaluation {
    points
        .iter()
        .filter(|e| e.feasible())
        .max_by(|a, b| a.objective.partial_cmp(&b.objective).unwrap())
        .unwrap()
}

/// The optimiser, from seeds 1, 2 and 3, finds the best point of a brute-force sweep: no point
/// of a coarse sweep of the whole box (`coarse` values per key) beats it, and no point of a fine
/// sweep (`fine` values per key) over the coarse cells either side of seed 1's point does
/// either, unless within one fine spacing of it. The three seeds agree within that spacing.
fn check_against_sweep(p: &Problem, coarse: &[usize], fine: usize, budget: usize) {
    let n = p.bounds.len();
    let found: Vec<Evaluation> = [1, 2, 3]
        .map(|seed| {
            let s = Settings { seed, evaluations: budget, ..Settings::default() };
            optimize(p, &s, &AtomicBool::new(false), &|| {}).best().unwrap().clone()
        })
        .to_vec();
    let coarse_best = best(&brute_force(p, &vec![0.0; n], &vec![1.0; n], coarse)).clone();
    let u = &found[0].u;
    let lo: Vec<f64> = u.iter().zip(coarse).map(|(u, c)| (u - 1.0 / (*c - 1) as f64).max(0.0)).collect();
    let hi: Vec<f64> = u.iter().zip(coarse).map(|(u, c)| (u + 1.0 / (*c - 1) as f64).min(1.0)).collect();
    let spacing: Vec<f64> = lo.iter().zip(&hi).map(|(a, b)| (b - a) / (fine - 1) as f64).collect();
    let fine_best = best(&brute_force(p, &lo, &hi, &vec![fine; n])).clone();
    let near = |a: &Evaluation, b: &Evaluation| {
        a.u.iter().zip(&b.u).zip(&spacing).all(|((x, y), h)| (x - y).abs() <= *h)
    };
    for (seed, b) in found.iter().enumerate() {
        let v = b.objective.unwrap();
        assert!(
            v >= coarse_best.objective.unwrap(),
            "seed {}: {v} at {:?}; the coarse sweep has {:?}",
            seed + 1,
            b.values,
            coarse_best
        );
        assert!(
            fine_best.objective.unwrap() <= v * (1.0 + 1e-9) || near(b, &fine_best),
            "seed {}: {v} at {:?}; the fine sweep has {:?}",
            seed + 1,
            b.values,
            fine_best
        );
        assert!(near(b, &found[0]), "seed {} at {:?}, seed 1 at {:?}", seed + 1, b.values, found[0].values);
    }
}

#[test]
fn finds_the_sweeps_best_frequency_from_three_seeds() {
    let p = problem(&["excitation.frequency_hz=2:12"], "max:steady_mean_speed_m_s", &[]);
    // Coarse spacing 0.1 Hz; fine 0.005 Hz.
    check_against_sweep(&p, &[101], 41, 300);
}

#[test]
fn finds_the_sweeps_best_frequency_and_gap_from_three_seeds() {
    let p = problem(
        &["excitation.frequency_hz=2:12", "robot.delta0=0.002:0.02"],
        "max:steady_mean_speed_m_s",
        &[],
    );
    // Coarse spacing 0.25 Hz x 2.25 mm; fine 0.025 Hz x 0.225 mm.
    check_against_sweep(&p, &[41, 9], 21, 600);
}

#[test]
fn the_returned_point_meets_its_constraint() {
    let p = problem(&["excitation.frequency_hz=2:12"], "max:steady_mean_speed_m_s", &["max_accel_m_s2<=20"]);
    let o =
        optimize(&p, &Settings { evaluations: 600, ..Settings::default() }, &AtomicBool::new(false), &|| {});
    let b = o.best().unwrap();
    // Run the point again on its own.
    let again = p.evaluate(&b.u);
    assert!(again.constrained[0].unwrap() <= 20.0, "max accel {:?}", again.constrained);
    let sweep = brute_force(&p, &[0.0], &[1.0], &[101]);
    let unconstrained = sweep.iter().filter_map(|e| e.objective).fold(0.0, f64::max);
    let feasible = best(&sweep).objective.unwrap();
    let v = b.objective.unwrap();
    assert!(
        v >= feasible && v < 0.5 * unconstrained,
        "{v}: sweep {feasible} feasible, {unconstrained} without the limit"
    );
}

#[test]
fn a_seed_gives_the_same_search_on_any_number_of_threads() {
    let p = problem(&["excitation.frequency_hz=3:6", "robot.delta0=0.005:0.01"], "min:max_accel_m_s2", &[]);
    let s = Settings { seed: 9, evaluations: 30, ..Settings::default() };
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| optimize(&p, &s, &AtomicBool::new(false), &|| {}))
    };
    let one = run(1);
    assert_eq!(one, run(2));
    assert_ne!(
        one.history,
        optimize(&p, &Settings { seed: 10, ..s }, &AtomicBool::new(false), &|| {}).history
    );
}

#[test]
fn a_cancelled_search_keeps_what_it_has() {
    let p = problem(&["excitation.frequency_hz=3:6"], "max:steady_mean_speed_m_s", &[]);
    let o = optimize(&p, &Settings::default(), &AtomicBool::new(true), &|| {});
    assert_eq!(o.stop, vibrobot_study::optimize::Stop::Interrupted);
    assert!(o.history.is_empty() && o.best.is_none());
}

#[test]
fn bad_input_is_named() {
    let bound = |s: &str| parse_bounds(&[s.to_string()]).unwrap_err().to_string();
    assert_eq!(
        bound("excitation.frequency_hz=12:2"),
        "--vary excitation.frequency_hz=12:2: the bounds are inverted or empty (LO = 12 must be below HI = 2)"
    );
    assert_eq!(
        bound("robot.body_inertia=1:2"),
        "--vary robot.body_inertia=1:2: `robot.body_inertia` does not take a number (it takes paper, physical)"
    );
    assert_eq!(
        bound("robot.mass=1:2"),
        "--vary robot.mass=1:2: no such key `robot.mass` (see `vibrobot keys`)"
    );
    assert_eq!(bound("robot.m1=1"), "--vary robot.m1=1: expected KEY=LO:HI");
    assert_eq!(bound("robot.m1=1:x"), "--vary robot.m1=1:x: `x` is not a number");
    assert_eq!(parse_bounds(&[]).unwrap_err(), OptimizeError::NoBounds);
    let objective = Objective::parse("max:speed").unwrap_err().to_string();
    assert!(
        objective.starts_with(
            "--objective max:speed: no field `speed`; the numeric fields are steady_mean_speed_m_s, "
        ),
        "{objective}"
    );
    assert_eq!(
        Objective::parse("fastest").unwrap_err().to_string(),
        "--objective fastest: expected max:FIELD or min:FIELD"
    );
    assert_eq!(
        Constraint::parse("max_accel_m_s2<20").unwrap_err().to_string(),
        "--constraint max_accel_m_s2<20: expected FIELD<=VALUE or FIELD>=VALUE"
    );
    assert_eq!(
        Constraint::parse("max_accel_m_s2<=lots").unwrap_err().to_string(),
        "--constraint max_accel_m_s2<=lots: `lots` is not a number"
    );
    assert!(Constraint::parse("accel<=2")
        .unwrap_err()
        .to_string()
        .starts_with("--constraint accel<=2: no field `accel`"));
    let base = Scenario::parse(DAMPED, "solenoid_damped.toml", &[]).unwrap();
    let e = Problem::new(
        base,
        parse_bounds(&["excitation.frequency_hz=-1:2".into()]).unwrap(),
        Objective::parse("max:steady_mean_speed_m_s").unwrap(),
        vec![],
        StudyOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert_eq!(
        e,
        "--vary excitation.frequency_hz=-1:2: excitation.frequency_hz = -1: must be a finite number > 0"
    );
    assert_eq!(
        Settings { evaluations: 3, ..Settings::default() }.check(2).unwrap_err().to_string(),
        "--evaluations 3: must be at least 6 (one generation)"
    );
}
