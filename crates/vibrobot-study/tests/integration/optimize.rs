//! The optimiser against brute-force sweeps of the damped solenoid robot, its constraints,
//! its determinism, and its messages for bad input.

use std::sync::atomic::AtomicBool;

use vibrobot_core::orbit::OrbitOptions;
use vibrobot_core::steady::Periodicity;
use vibrobot_scenario::Model;
use vibrobot_scenario::Scenario;
use vibrobot_study::optimize::polish::{speed_gradient, Status};
use vibrobot_study::optimize::{
    optimize, parse_bounds, Constraint, Evaluation, Objective, OptimizeError, Problem, Settings, Stage,
};
use vibrobot_study::StudyOptions;

const DAMPED: &str = include_str!("../../../../scenarios/solenoid_damped.toml");

fn problem(vary: &[&str], objective: &str, constraints: &[&str]) -> Problem {
    problem_with(&[], vary, objective, constraints)
}

/// [`problem`] with scenario values `set` (`KEY=VALUE`).
fn problem_with(set: &[&str], vary: &[&str], objective: &str, constraints: &[&str]) -> Problem {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let base = Scenario::parse(DAMPED, "solenoid_damped.toml", &set).unwrap();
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

/// The steady mean speed's gradient (implicit function theorem on the stroboscopic map)
/// against differences of the periodic orbit's mean speed, at tight tolerances, for a key of
/// the forcing, of the buffer and of the damping.
#[test]
fn the_speed_gradient_matches_differences_of_the_orbit_speed() {
    let p = problem_with(
        &["simulation.rtol=1e-12", "simulation.atol=1e-15"],
        &["excitation.frequency_hz=2:12", "robot.delta0=0.002:0.02", "robot.c1=0.1:2"],
        "max:steady_mean_speed_m_s",
        &[],
    );
    let values = [4.5, 0.006, 0.7];
    let u: Vec<f64> = p.bounds.iter().zip(&values).map(|(b, v)| b.unit(*v)).collect();
    let steady = p.evaluate_point(&u).1.unwrap();
    let Periodicity::Periodic(n) = steady.periodicity else { panic!("{:?}", steady.periodicity) };
    let gradient = speed_gradient(&p, &values, &steady).unwrap();
    let orbit_speed = |v: &[f64]| {
        let s = p.scenario(v).unwrap();
        let (model, _) = Model::from_scenario(&s).unwrap();
        let oopts = OrbitOptions { multiple: n, tol: 1e-13, ..OrbitOptions::default() };
        model.orbit(&steady.strobe_state, &s.options(), &oopts).unwrap().mean_speed_m_s
    };
    for (j, g) in gradient.iter().enumerate() {
        let quotient = |h: f64| {
            let (mut plus, mut minus) = (values, values);
            plus[j] += h;
            minus[j] -= h;
            (orbit_speed(&plus) - orbit_speed(&minus)) / (2.0 * h)
        };
        // Richardson's extrapolation of two central differences.
        let h = 1e-4 * values[j];
        let fd = (4.0 * quotient(0.5 * h) - quotient(h)) / 3.0;
        assert!((g - fd).abs() <= 1e-6 * fd.abs(), "{}: {g} vs differences {fd}", p.bounds[j].key.path);
        assert!(fd.abs() * values[j] > 1e-3, "{}: the speed depends on it: {fd}", p.bounds[j].key.path);
    }
}

/// From a search of 60 evaluations, the polish reaches the optimum over frequency x gap, which
/// lies on the lower gap bound (the speed falls with the gap there): it agrees with a
/// golden-section search over frequency at that bound to 1e-9, where the search alone is
/// short of it, from three seeds.
#[test]
fn the_polish_reaches_the_optimum_on_the_gap_bound() {
    let p = problem(
        &["excitation.frequency_hz=2:12", "robot.delta0=0.002:0.02"],
        "max:steady_mean_speed_m_s",
        &[],
    );
    let at = |f: f64, gap: f64| p.evaluate(&[p.bounds[0].unit(f), p.bounds[1].unit(gap)]).objective.unwrap();
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (4.0, 4.5);
    while b - a > 1e-7 {
        let (c, d) = (b - golden * (b - a), a + golden * (b - a));
        if at(c, 0.002) > at(d, 0.002) {
            b = d;
        } else {
            a = c;
        }
    }
    let optimum = at(0.5 * (a + b), 0.002);
    assert!(at(0.5 * (a + b), 0.0021) < optimum, "the gap bound is the optimum's");
    for seed in 1..=3 {
        let search = Settings { seed, evaluations: 60, polish: 0, ..Settings::default() };
        let alone = optimize(&p, &search, &AtomicBool::new(false), &|| {});
        let o = optimize(&p, &Settings { polish: 50, ..search }, &AtomicBool::new(false), &|| {});
        let (v, before) = (o.best().unwrap().objective.unwrap(), alone.best().unwrap().objective.unwrap());
        assert_eq!(o.polish.status, Status::Converged, "seed {seed}: {:?}", o.polish);
        assert_eq!(o.polish.at_bound, [false, true], "seed {seed}");
        assert_eq!(o.polish.before, Some(before), "seed {seed}");
        assert!((v - optimum).abs() <= 1e-9 * optimum, "seed {seed}: {v} vs golden section {optimum}");
        assert!(before < optimum * (1.0 - 1e-6), "seed {seed}: the search alone has {before}");
        assert_eq!(o.history[..60], alone.history[..], "seed {seed}: the polish comes after the search");
        assert!(o.history[60..].iter().all(|r| r.stage == Stage::Polish));
        let g = o.polish.gradient.as_ref().unwrap();
        // Stationary in frequency (the speed's curvature there is about 2 m/s per Hz^2, so this
        // is an offset of under 3e-6 Hz), falling with the gap.
        assert!(g[1] < 0.0 && g[0].abs() < 1e-5 * optimum, "seed {seed}: gradient {g:?}");
    }
}

#[test]
fn the_polish_is_skipped_where_the_objective_has_no_gradient() {
    let p = problem(&["excitation.frequency_hz=3:6"], "min:max_accel_m_s2", &[]);
    let o =
        optimize(&p, &Settings { evaluations: 8, ..Settings::default() }, &AtomicBool::new(false), &|| {});
    assert_eq!(
        o.polish.status,
        Status::Skipped("max_accel_m_s2 has no sensitivity (only steady_mean_speed_m_s has)".into())
    );
    assert_eq!((o.polish.evaluations, o.history.len()), (0, 8));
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
        "bounds `excitation.frequency_hz=12:2`: the bounds are inverted or empty (LO = 12 must be below HI = 2)"
    );
    assert_eq!(
        bound("robot.body_inertia=1:2"),
        "bounds `robot.body_inertia=1:2`: `robot.body_inertia` cannot be varied: it does not take a number (it takes paper, physical)"
    );
    assert_eq!(
        bound("robot.mass=1:2"),
        "bounds `robot.mass=1:2`: no such key `robot.mass` (see `vibrobot keys`)"
    );
    assert_eq!(bound("robot.m1=1"), "bounds `robot.m1=1`: expected KEY=LO:HI");
    assert_eq!(bound("robot.m1=1:x"), "bounds `robot.m1=1:x`: `x` is not a number");
    assert_eq!(
        parse_bounds(&["robot.m1=1:2".into(), "robot.m1=3:4".into()]).unwrap_err().to_string(),
        "bounds `robot.m1=3:4`: `robot.m1` is varied twice"
    );
    assert_eq!(parse_bounds(&[]).unwrap_err(), OptimizeError::NoBounds);
    let objective = Objective::parse("max:speed").unwrap_err().to_string();
    assert!(
        objective.starts_with(
            "objective `max:speed`: no field `speed`; the numeric fields are steady_mean_speed_m_s, "
        ),
        "{objective}"
    );
    assert_eq!(
        Objective::parse("fastest").unwrap_err().to_string(),
        "objective `fastest`: expected max:FIELD or min:FIELD"
    );
    assert_eq!(
        Constraint::parse("max_accel_m_s2<20").unwrap_err().to_string(),
        "constraint `max_accel_m_s2<20`: expected FIELD<=VALUE or FIELD>=VALUE"
    );
    assert_eq!(
        Constraint::parse("max_accel_m_s2<=lots").unwrap_err().to_string(),
        "constraint `max_accel_m_s2<=lots`: `lots` is not a number"
    );
    assert!(Constraint::parse("accel<=2")
        .unwrap_err()
        .to_string()
        .starts_with("constraint `accel<=2`: no field `accel`"));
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
        "bounds `excitation.frequency_hz=-1:2`: excitation.frequency_hz = -1: must be a finite number > 0"
    );
    assert_eq!(
        Settings { evaluations: 3, ..Settings::default() }.check(2).unwrap_err().to_string(),
        "evaluations = 3: must be at least 6 (one generation)"
    );
}
