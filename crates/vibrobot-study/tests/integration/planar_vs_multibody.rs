//! The centrifugal robot's planar body against the multibody model across lift-off: the 3-s
//! displacement of the paper's robot from 9 to 14 Hz, lumped point mass (held on the floor
//! and with flight), planar body and multibody (at its default step and at a quarter of it),
//! and the planar body and multibody with the rotor axle at the frame's centre.
//! A measurement, not a check (a multibody run takes about a second, four at the finer step):
//!
//! ```sh
//! cargo test -p vibrobot-study --features multibody --test planar_vs_multibody -- --ignored --nocapture
//! ```
#![cfg(feature = "multibody")]

use vibrobot_scenario::{Model, Scenario};

const T_END: f64 = 3.0;

/// The lumped run of the paper's robot at `f` Hz with `sets`: its displacement and airborne share.
fn lumped(f: f64, sets: &[&str]) -> (f64, f64) {
    let mut all = vec![format!("excitation.frequency_hz={f}"), format!("simulation.t_end_s={T_END}")];
    all.extend(sets.iter().map(|s| s.to_string()));
    let s = Scenario::parse("[robot]\nkind = \"centrifugal\"\n", "planar", &all).unwrap();
    let (model, _) = Model::from_scenario(&s).unwrap();
    let run = model.run_scenario(&s).unwrap();
    let ground = run.summary.ground.unwrap();
    (run.summary.final_displacement_m, ground.airborne_fraction.unwrap_or(0.0))
}

/// The multibody run of the same scenario with time step `dt`: displacement and airborne share.
fn multibody(f: f64, dt: f64, more: &[&str]) -> (f64, f64) {
    let mut sets = vec![
        format!("excitation.frequency_hz={f}"),
        "robot.model=multibody".to_string(),
        format!("multibody.time_step_s={dt}"),
    ];
    sets.extend(more.iter().map(|s| s.to_string()));
    let s = Scenario::parse("[robot]\nkind = \"centrifugal\"\n", "multibody", &sets).unwrap();
    let (p, _) = vibrobot_multibody::scenario::params(&s).unwrap();
    let mb = vibrobot_multibody::simulate(&p, T_END, 1000.0, 25.0).unwrap();
    (mb.run.summary.final_displacement_m, mb.airborne_fraction)
}

#[test]
#[ignore = "a measurement: about a minute of multibody runs"]
fn planar_body_against_multibody_across_lift_off() {
    println!(
        "| f, Hz | multibody (1e-4 s) | multibody (2.5e-5 s) | planar | point, held | point, flight | planar vs mb | point, flight vs mb | airborne: mb, planar, point | centred: multibody | centred: planar | centred: planar vs mb |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let pct = |x: f64, r: f64| format!("{:+.1} %", 100.0 * (x / r - 1.0));
    for k in 18..=28 {
        let f = 0.5 * k as f64;
        let (mb, mb_air) = multibody(f, 1e-4, &[]);
        let (fine, _) = multibody(f, 2.5e-5, &[]);
        let centre = "multibody.exciter_height_m=0";
        let (mb_centred, _) = multibody(f, 1e-4, &[centre]);
        let (planar_centred, _) = lumped(f, &["robot.body=planar", centre]);
        let (planar, planar_air) = lumped(f, &["robot.body=planar"]);
        let (held, _) = lumped(f, &[]);
        let (flight, flight_air) = lumped(f, &["ground.flight=true"]);
        println!(
            "| {f} | {mb:.4} | {fine:.4} | {planar:.4} | {held:.4} | {flight:.4} | {} | {} | {:.1}, {:.1}, {:.1} % | {mb_centred:.4} | {planar_centred:.4} | {} |",
            pct(planar, mb),
            pct(flight, mb),
            100.0 * mb_air,
            100.0 * planar_air,
            100.0 * flight_air,
            pct(planar_centred, mb_centred)
        );
    }
}
