//! `cargo bench -p vibrobot-multibody`: wall time of 3 s of simulated time at the default
//! time step (1e-4 s, 30 000 steps), one core, median of 5 runs.

use std::time::Instant;

use vibrobot_core::models::solenoid::SolenoidParams;
use vibrobot_multibody::{simulate, Exciter, MultibodyParams, RotorModel};

fn main() {
    let cases = [
        (
            "centrifugal 6 Hz",
            MultibodyParams::new(Exciter::Centrifugal { m2: 0.1, r: 0.028, rotor: RotorModel::Full }, 6.0),
        ),
        (
            "solenoid 6 Hz",
            MultibodyParams::new(
                Exciter::solenoid(&SolenoidParams { amplitude_n: 3.979, ..Default::default() }),
                6.0,
            ),
        ),
    ];
    for (name, p) in cases {
        let mut times: Vec<f64> = (0..5)
            .map(|_| {
                let t0 = Instant::now();
                std::hint::black_box(simulate(&p, 3.0, 2000.0, 25.0).unwrap());
                t0.elapsed().as_secs_f64()
            })
            .collect();
        times.sort_by(f64::total_cmp);
        println!("{name:<18} 3 s simulated: median {:.3} s, min {:.3} s", times[2], times[0]);
    }
}
