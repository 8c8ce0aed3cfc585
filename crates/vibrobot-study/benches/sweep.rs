//! `cargo bench -p vibrobot-study`: wall time of parameter studies, by points and threads.
//!
//! 1. The centrifugal robot over 1000 frequencies (1–20 Hz), 10 s each (target: < 2 s on 2 cores).
//! 2. A solenoid design map of 100 × 100 points (frequency 2–12 Hz × gap 2–20 mm), 10 s each
//!    (target: < 60 s).
//! 3. Scaling: the solenoid map at 10 × 10, 32 × 32 and 100 × 100 points, on 1 and 2 threads.
//!
//! "full" runs every point for its whole 10 s; "early" stops a point once its motion is
//! classified (the default of `vibrobot sweep`).

use std::sync::atomic::AtomicBool;
use std::time::Instant;

use vibrobot_scenario::scenario::parse_table;
use vibrobot_study::{Grid, Source, Study, StudyOptions};

const CENTRIFUGAL: &str = "[robot]\nkind = \"centrifugal\"\n[simulation]\nt_end_s = 10.0\n";
const SOLENOID: &str = "[robot]\nkind = \"solenoid\"\nc1 = 0.5\nrolling_damping_n_s_m = 2.0\n\
                        [excitation]\namplitude_n = 3.979\n[simulation]\nt_end_s = 10.0\n";

fn study(base: &str, vary: &[String], stop_early: bool) -> Study {
    let source = Source { table: parse_table(base, "bench").unwrap(), origin: "bench".into(), sets: vec![] };
    Study::new(
        source,
        Grid::parse(vary, false).unwrap(),
        StudyOptions { stop_early, ..StudyOptions::default() },
    )
    .unwrap()
}

/// Wall time of the whole study on `threads` threads, and the failed-point count.
fn time(s: &Study, threads: usize) -> (f64, usize) {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let all: Vec<usize> = (0..s.grid.len()).collect();
    let t0 = Instant::now();
    let rows = pool.install(|| s.run(&all, &AtomicBool::new(false), &|| {}));
    (t0.elapsed().as_secs_f64(), rows.iter().filter(|r| r.outcome.is_err()).count())
}

fn map(n: usize) -> Vec<String> {
    vec![format!("excitation.frequency_hz=2:12:{n}"), format!("robot.delta0=0.002:0.02:{n}")]
}

fn main() {
    println!("| study | points | mode | threads | wall time | failed |");
    println!("|---|---|---|---|---|---|");
    let freq = vec!["excitation.frequency_hz=1:20:1000".to_string()];
    for (mode, early) in [("full", false), ("early", true)] {
        let s = study(CENTRIFUGAL, &freq, early);
        for threads in [1, 2] {
            let (t, failed) = time(&s, threads);
            println!("| centrifugal, 1-20 Hz, 10 s | 1000 | {mode} | {threads} | {t:.2} s | {failed} |");
        }
    }
    for (mode, early) in [("full", false), ("early", true)] {
        let s = study(SOLENOID, &map(100), early);
        let (t, failed) = time(&s, 2);
        println!("| solenoid map, 10 s | 10000 | {mode} | 2 | {t:.2} s | {failed} |");
    }
    for n in [10, 32, 100] {
        let s = study(SOLENOID, &map(n), true);
        for threads in [1, 2] {
            let (t, failed) = time(&s, threads);
            println!("| solenoid map, 10 s | {} | early | {threads} | {t:.2} s | {failed} |", n * n);
        }
    }
}
