//! The energy account against closed forms: the constant-speed rotor's shaft work with the
//! body held, the solenoid's force work against a hand quadrature, a plastic landing's loss.

use std::f64::consts::TAU;

use vibrobot_core::energy::Loss;
use vibrobot_core::ground::{self, GroundParams, LawKind};
use vibrobot_core::models::centrifugal::{CentrifugalParams, CentrifugalRobot};
use vibrobot_core::models::solenoid::{ContactLaw, SolenoidParams, SolenoidRobot};
use vibrobot_core::{run, Options, RecordOptions};

fn record(sample_hz: f64) -> RecordOptions {
    RecordOptions { sample_hz, keep_samples: true, keep_events: true }
}

#[test]
fn held_rotor_shaft_work_is_the_unbalance_weight_torque_integral() {
    // Rolling resistance far above the centrifugal force: the clutch holds the body, and the
    // shaft torque is the unbalance's weight torque alone, tau = m2 g r cos(phi + alpha), so
    // W_in(t) = m2 g r (sin(phi(t) + alpha) - sin(phi0 + alpha)): zero over whole periods.
    let alpha_deg: f64 = 10.0;
    let p = CentrifugalParams {
        resistance_n: 1e3,
        phase_rad: 0.4,
        ground: GroundParams { incline_deg: alpha_deg, ..GroundParams::default() },
        ..CentrifugalParams::default()
    };
    let robot = CentrifugalRobot::new(p).unwrap();
    let (w, alpha) = (TAU * p.frequency_hz, alpha_deg.to_radians());
    let g = p.ground.g;
    for t_end in [0.37, 5.0 / p.frequency_hz] {
        let out = run(&robot, t_end, &Options::default(), &record(100.0)).unwrap();
        assert_eq!(out.summary.final_displacement_m, 0.0, "the body is held");
        let e = out.summary.energy.unwrap();
        let exact = p.m2 * g * p.r * ((w * t_end + p.phase_rad + alpha).sin() - (p.phase_rad + alpha).sin());
        println!("t = {t_end} s: W_in = {:e} J, closed form {exact:e} J", e.input_work_j);
        assert!((e.input_work_j - exact).abs() < 1e-12, "t = {t_end}: {} vs {exact}", e.input_work_j);
        assert!((e.stored_change.gravitational - exact).abs() < 1e-12);
        assert_eq!(e.cost_of_transport, None, "a robot that did not move has no cost of transport");
    }
}

#[test]
fn solenoid_force_work_matches_a_hand_quadrature() {
    // The paper's robot with its impacts, a damped plunger and rolling damping: W_in is
    // int -F(t) d' dt. The hand quadrature is the trapezoid rule on 200 kHz samples (its
    // error, where the integrand kinks at impacts, is far below the tolerance).
    let p = SolenoidParams { c1: 0.5, damping_n_s_m: 2.0, ..SolenoidParams::default() };
    let robot = SolenoidRobot::new(p).unwrap();
    let out = run(&robot, 1.0, &Options::default(), &record(200_000.0)).unwrap();
    let tr = &out.trajectory;
    let w = TAU * p.frequency_hz;
    let power: Vec<f64> =
        (0..tr.len()).map(|k| -p.amplitude_n * (w * tr.t[k]).cos() * (tr.y[3][k] - tr.y[1][k])).collect();
    let hand: f64 = (1..tr.len()).map(|k| 0.5 * (power[k] + power[k - 1]) * (tr.t[k] - tr.t[k - 1])).sum();
    let e = out.summary.energy.unwrap();
    println!("W_in = {:.12} J, trapezoid {hand:.12} J", e.input_work_j);
    assert!((e.input_work_j - hand).abs() < 1e-7 * hand.abs(), "{} vs {hand}", e.input_work_j);
    // The dampers take what the plunger loses: their losses are the same hand quadrature.
    let c1: f64 = (1..tr.len())
        .map(|k| {
            let r = |k: usize| tr.y[3][k] - tr.y[1][k];
            0.5 * p.c1 * (r(k) * r(k) + r(k - 1) * r(k - 1)) * (tr.t[k] - tr.t[k - 1])
        })
        .sum();
    let plunger = e.losses.iter().find(|(n, _)| *n == Loss::PlungerDamping.name()).unwrap().1;
    assert!((plunger - c1).abs() < 1e-7 * c1, "{plunger} vs {c1}");
}

#[test]
fn a_plastic_landing_loses_the_body_s_kinetic_energy_and_the_drive_works_through_it() {
    // The centrifugal robot at 12 Hz on dry friction leaves the floor (m2 r w^2 > M g). In
    // flight M y'' = m2 r w^2 sin(phi) - M g, from lift-off at t_l with y' = 0:
    // y'(t) = -(m2 r w / M)(cos(phi(t)) - cos(phi(t_l))) - g (t - t_l). At touchdown the
    // normal impulse Λn = -M y'- sets y' = 0 and dry friction's impulse acts on v1 (the body
    // sticks if M |v1-| <= mu_s Λn, else slides on with Λt = -mu_k Λn). The constant-speed
    // drive supplies the impulsive torque m2 r (cos(phi) Δy' - sin(phi) Δv1), whose work
    // w Λphi is input work; the landing loses the body's 1/2 M (y'-^2 + v1-^2 - v1+^2).
    let p = CentrifugalParams {
        frequency_hz: 12.0,
        ground: GroundParams { law: LawKind::Coulomb, flight: true, ..GroundParams::default() },
        ..CentrifugalParams::default()
    };
    let robot = CentrifugalRobot::new(p).unwrap();
    let probe = run(&robot, 0.5, &Options::default(), &record(100.0)).unwrap();
    let lift = probe.events.iter().find(|e| e.kind == ground::LIFT_OFF).expect("lift-off").t;
    let landing = probe.events.iter().find(|e| e.kind == ground::LANDING).expect("landing");
    let land = landing.t;
    // The speed that arrives: the state a nanosecond before the landing, carried to it with
    // the flight's M x1'' = m2 r w^2 cos(phi) (an error of order 1e-18 m/s).
    let (m, g, w) = (p.m1 + p.m2, p.ground.g, TAU * p.frequency_hz);
    let phi = |t: f64| w * t + p.phase_rad;
    let dt = 1e-9;
    let before = run(&robot, land - dt, &Options::default(), &record(100.0)).unwrap();
    let v1_in = before.summary.final_state[1] + p.m2 * p.r * w * w * phi(land).cos() / m * dt;
    // Stop between the first landing and the next lift-off.
    let next = probe.events.iter().filter(|e| e.kind == ground::LIFT_OFF).nth(1).map_or(0.5, |e| e.t);
    let out = run(&robot, 0.5 * (land + next), &Options::default(), &record(100.0)).unwrap();
    let vy = -(p.m2 * p.r * w / m) * (phi(land).cos() - phi(lift).cos()) - g * (land - lift);
    let normal = -m * vy;
    let v1_out = if m * v1_in.abs() <= p.ground.mu_s * normal {
        0.0
    } else {
        v1_in - v1_in.signum() * p.ground.mu_k * normal / m
    };
    let lost = 0.5 * m * (vy * vy + v1_in * v1_in - v1_out * v1_out);
    let drive = w * p.m2 * p.r * (-phi(land).cos() * vy - phi(land).sin() * (v1_out - v1_in));
    let e = out.summary.energy.unwrap();
    let booked = e.losses.iter().find(|(n, _)| *n == "plastic_landing_j").unwrap().1;
    println!(
        "lift-off {lift:.6} s, landing {land:.6} s at y' = {vy:.6} m/s, v1 {v1_in:.6} -> {v1_out:.6} m/s: \
         loss {booked:e} J, closed form {lost:e} J; the drive's impulsive work {drive:e} J"
    );
    assert!(vy < -0.01 && lost > 0.0 && v1_out.abs() < v1_in.abs());
    assert!((landing.y[1] - v1_out).abs() < 1e-9 * v1_in.abs(), "v1+ {} vs {v1_out}", landing.y[1]);
    assert!((booked - lost).abs() < 1e-8 * lost, "{booked} vs {lost}");
    assert!(e.relative_residual.unwrap() < 1e-9, "{:?}", e.relative_residual);
    // Without the drive's impulsive work the balance would be off by it.
    assert!(drive.abs() > 1e3 * e.residual_j.abs(), "{drive} vs residual {}", e.residual_j);
}

#[test]
fn steady_input_power_of_a_held_damped_plunger_is_the_forced_oscillator_closed_form() {
    // Body held (rolling resistance far above every force), buffer out of reach: the plunger
    // is a damped oscillator under -F0 cos(w t), whose steady mean input power is
    // 1/2 c1 w^2 X^2 with X = F0 / |k1 - m2 w^2 + i c1 w|.
    use vibrobot_core::steady::{steady_state, Periodicity, SteadyOptions};
    let p = SolenoidParams {
        c1: 0.5,
        delta0: 0.2,
        amplitude_n: 1.0,
        frequency_hz: 3.0,
        resistance_n: 1e3,
        ..SolenoidParams::default()
    };
    let robot = SolenoidRobot::new(p).unwrap();
    let sopts = SteadyOptions { t_max: 60.0, ..SteadyOptions::default() };
    let st = steady_state(&robot, None, &Options::default(), &sopts, false).unwrap();
    assert_eq!(st.periodicity, Periodicity::Periodic(1));
    let w = TAU * p.frequency_hz;
    let x2 = p.amplitude_n.powi(2) / ((p.k1 - p.m2 * w * w).powi(2) + (p.c1 * w).powi(2));
    let exact = 0.5 * p.c1 * w * w * x2;
    println!("steady mean input power {:e} W, closed form {exact:e} W", st.steady_mean_input_power_w);
    assert!((st.steady_mean_input_power_w - exact).abs() < 1e-7 * exact);
    assert_eq!(st.steady_cost_of_transport, None, "a held robot has no cost of transport");
    assert_eq!(st.speed_per_power_m_per_j(), Some(0.0));
}

#[test]
fn motor_on_dry_friction_and_in_flight_balances_its_energy() {
    // The gearmotor robot of scenarios/centrifugal_motor_12v_gearmotor.toml from rest, on dry
    // friction (W, and so mu_k W, moves with the rotor's Omega'), and a faster motor (90 rad/s
    // no-load: m2 r Omega^2 passes M g = 11.3 N at 63.5 rad/s) that hops once spun up. A
    // friction loss booked on another W than the dynamics use leaves a residual far above the
    // bound (measured on the first case: 0.12 of the work with the static M g cos(alpha),
    // 4.5e-4 with the held body's W, which lacks the slip's Omega' term).
    use vibrobot_core::excitation::SOURCE;
    use vibrobot_core::ground::{FLIGHT, INCLINE, LAW, MU_K_BACK, MU_S_BACK};
    use vibrobot_core::models::{centrifugal, centrifugal::motor};
    use vibrobot_core::spec::{Key, Value, Values};
    struct Case<'a> {
        name: &'a str,
        law: &'a str,
        no_load: f64,
        flight: bool,
        extra: &'a [(&'a Key, f64)],
    }
    let slope: &[(&Key, f64)] = &[(&INCLINE, 5.0), (&MU_S_BACK, 0.5), (&MU_K_BACK, 0.4)];
    let cases = [
        Case { name: "gearmotor", law: "coulomb", no_load: 55.0, flight: false, extra: &[] },
        Case {
            name: "gearmotor 5 deg uphill, mu_back 0.5/0.4",
            law: "coulomb",
            no_load: 55.0,
            flight: false,
            extra: slope,
        },
        Case { name: "fast motor", law: "coulomb", no_load: 90.0, flight: true, extra: &[] },
        Case { name: "fast motor", law: "clutch", no_load: 90.0, flight: true, extra: &[] },
    ];
    for Case { name, law, no_load, flight, extra } in cases {
        let mut v = Values::new();
        v.set(&SOURCE, Value::Word("motor")).unwrap();
        v.set(&LAW, Value::Word(law)).unwrap();
        v.set(&FLIGHT, Value::Flag(flight)).unwrap();
        let motor_keys =
            [(&motor::STALL_TORQUE, 0.6), (&motor::NO_LOAD_SPEED, no_load), (&motor::ROTOR_INERTIA, 5e-4)];
        for (key, x) in motor_keys.iter().chain(extra) {
            v.set(key, Value::Real(*x)).unwrap();
        }
        let model = (centrifugal::SPEC.build)(&v).unwrap().model;
        let out = model.run(3.0, &Options::default(), &record(100.0)).unwrap();
        let e = out.summary.energy.unwrap();
        let loss = |n: &str| e.losses.iter().find(|(k, _)| *k == n).unwrap().1;
        let rel = e.relative_residual.unwrap();
        println!(
            "{name}, {law}, flight {flight}: W_in {:.6e} J, friction {:.4e} J, landings {:.4e} J, \
             residual {:.2e} J ({rel:.2e}), events {:?}",
            e.input_work_j,
            loss("friction_j"),
            loss("plastic_landing_j"),
            e.residual_j,
            out.summary.stats.events,
        );
        assert_eq!(loss("friction_j") > 0.0, law == "coulomb", "{name}, {law}");
        assert_eq!(loss("plastic_landing_j") > 0.0, flight, "{name}, {law}");
        assert!(rel < 1e-7, "{name}, {law}: residual {:e} J is {rel:e} of the input work", e.residual_j);
    }
}

#[test]
fn a_clamping_hunt_crossley_buffer_books_the_energy_it_gives_up_exactly() {
    // Exponent n < 2 and a buffer that clamps (1 + lambda delta' < 0 as the plunger leaves):
    // while clamped it pushes nothing and gives up its elastic energy k2 delta^(n+1) / (n+1),
    // whose rate -k2 delta^n delta' is not smooth at delta = 0. Integrated by quadrature the
    // account was left 3.9e-5 J short whatever the tolerance; booked as the difference of the
    // potential over each step the residual falls with the tolerance.
    let p = SolenoidParams {
        k1: 22.0,
        k2: 2402.811414134754,
        contact_law: ContactLaw::HuntCrossley { exponent: 1.25, damping_s_m: 0.8 },
        delta0: 0.009,
        frequency_hz: 6.0,
        amplitude_n: 12.0,
        ..SolenoidParams::default()
    };
    let robot = SolenoidRobot::new(p).unwrap();
    let opts = Options { rtol: 1e-12, ..Options::default() };
    let out = run(&robot, 2.0, &opts, &record(100.0)).unwrap();
    let clamps = out.events.iter().filter(|e| e.kind.name() == "contact_clamp").count();
    let e = out.summary.energy.unwrap();
    println!("{clamps} clamps, input {:e} J, residual {:e} J", e.input_work_j, e.residual_j);
    assert!(clamps > 5, "{clamps} clamps");
    assert!(e.residual_j.abs() < 1e-8, "residual {} J of {} J", e.residual_j, e.input_work_j);
}
