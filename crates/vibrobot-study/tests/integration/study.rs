//! Sweeps against the closed form, thread-count independence, shards and merging.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use vibrobot_scenario::scenario::parse_table;
use vibrobot_scenario::ScenarioError;
use vibrobot_study::bifurcation::{bifurcation, BifurcationOptions};
use vibrobot_study::shard::{merge, Manifest, Shard, ShardError};
use vibrobot_study::table::{self, Table, TableError};
use vibrobot_study::{Grid, PointError, Row, Source, Study, StudyOptions};

fn study(base: &str, vary: &[&str]) -> Study {
    let vary: Vec<String> = vary.iter().map(|s| s.to_string()).collect();
    let source = Source { table: parse_table(base, "test").unwrap(), origin: "test".into(), sets: vec![] };
    Study::new(source, Grid::parse(&vary, false).unwrap(), StudyOptions::default()).unwrap()
}

const CENTRIFUGAL: &str = "[robot]\nkind = \"centrifugal\"\n[simulation]\nt_end_s = 10.0\n";
const DAMPED: &str =
    "[robot]\nkind = \"solenoid\"\nc1 = 0.5\nrolling_damping_n_s_m = 2.0\n[simulation]\nt_end_s = 20.0\n";

#[test]
fn centrifugal_sweep_matches_the_closed_form_everywhere() {
    let s = study(CENTRIFUGAL, &["excitation.frequency_hz=1:20:60", "robot.r=0.01,0.05"]);
    let rows = s.run(&(0..s.grid.len()).collect::<Vec<_>>(), &AtomicBool::new(false), &|| {});
    assert_eq!(rows.len(), 120);
    for r in &rows {
        let p = r.outcome.as_ref().unwrap();
        let exact = p.reference_mean_speed.unwrap();
        let rel = (p.steady.steady_mean_speed_m_s - exact).abs() / exact;
        assert!(rel < 1e-6, "point {} {:?}: {rel:e}", r.index, r.values);
        assert_eq!(p.steady.periodicity, vibrobot_core::steady::Periodicity::Periodic(1));
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let s = study(DAMPED, &["excitation.frequency_hz=4:11:12"]);
    let all: Vec<usize> = (0..s.grid.len()).collect();
    let text = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        table::render(&s.grid, &pool.install(|| s.run(&all, &AtomicBool::new(false), &|| {})))
    };
    let one = text(1);
    assert_eq!(one, text(3));
    assert_eq!(one, text(2));
    // Some points are periodic with period > 1 here: the grid is not trivial.
    assert!(one.contains("period-2"), "{one}");
}

#[test]
fn a_failed_point_gives_an_error_row_and_the_rest_run() {
    let s = study(CENTRIFUGAL, &["excitation.frequency_hz=3,0,-1,6"]);
    let rows = s.run(&[0, 1, 2, 3], &AtomicBool::new(false), &|| {});
    assert!(rows[0].outcome.is_ok() && rows[3].outcome.is_ok());
    assert_eq!(
        rows[1].outcome.as_ref().unwrap_err().to_string(),
        "excitation.frequency_hz = 0: must be a finite number > 0"
    );
    let text = table::render(&s.grid, &rows);
    assert!(text
        .lines()
        .nth(2)
        .unwrap()
        .ends_with(",excitation.frequency_hz = 0: must be a finite number > 0"));
}

#[test]
fn cancelled_points_are_skipped() {
    let s = study(CENTRIFUGAL, &["excitation.frequency_hz=1:2:5"]);
    let rows = s.run(&[0, 1, 2, 3, 4], &AtomicBool::new(true), &|| {});
    assert!(rows.is_empty());
}

fn write_part(dir: &Path, s: &Study, shard: Shard, rows: &[Row]) -> PathBuf {
    let csv = dir.join(format!("{}.csv", shard.stem()));
    std::fs::write(&csv, table::render(&s.grid, rows)).unwrap();
    std::fs::write(csv.with_extension("json"), Manifest::new(s, Some(shard), rows.len(), false).to_json())
        .unwrap();
    csv
}

fn write_parts(dir: &Path, s: &Study, count: usize) -> Vec<PathBuf> {
    (0..count)
        .map(|i| {
            let shard = Shard { index: i, count };
            let rows = s.run(&shard.indices(s.grid.len()), &AtomicBool::new(false), &|| {});
            write_part(dir, s, shard, &rows)
        })
        .collect()
}

#[test]
fn merged_shards_equal_the_unsharded_sweep() {
    let s = study(DAMPED, &["excitation.frequency_hz=4:9:7", "robot.delta0=0.005,0.01"]);
    let whole = table::render(
        &s.grid,
        &s.run(&(0..s.grid.len()).collect::<Vec<_>>(), &AtomicBool::new(false), &|| {}),
    );
    let dir = tempfile::tempdir().unwrap();
    let parts = write_parts(dir.path(), &s, 3);
    let (manifest, merged) = merge(&parts).unwrap();
    assert_eq!(merged, whole);
    assert_eq!(manifest.rows, 14);
    assert_eq!(manifest.shard, None);
    // Missing and doubled shards are refused.
    assert_eq!(
        merge(&parts[..2]).unwrap_err(),
        ShardError::Coverage { index: 2, count: 3, problem: "missing" }
    );
    let doubled = vec![parts[0].clone(), parts[1].clone(), parts[0].clone()];
    assert_eq!(
        merge(&doubled).unwrap_err(),
        ShardError::Coverage { index: 0, count: 3, problem: "given twice" }
    );
}

#[test]
fn parts_of_different_studies_do_not_merge() {
    let dir = tempfile::tempdir().unwrap();
    let a = study(CENTRIFUGAL, &["excitation.frequency_hz=1:3:4"]);
    let b = study(CENTRIFUGAL, &["excitation.frequency_hz=1:3:5"]);
    let pa = write_parts(dir.path(), &a, 2);
    let sub = dir.path().join("b");
    std::fs::create_dir(&sub).unwrap();
    let pb = write_parts(&sub, &b, 2);
    let err = merge(&[pa[0].clone(), pb[1].clone()]).unwrap_err();
    assert!(
        matches!(err, ShardError::Mismatch { what: "scenario, grid or settings (scenario hash)", .. }),
        "{err}"
    );
}

/// Rows whose error text needs CSV quoting: a comma, a double quote and a line break.
fn failed_rows(s: &Study, indices: &[usize]) -> Vec<Row> {
    let error = |i| {
        PointError::Scenario(ScenarioError::Invalid {
            key: format!("point {i}: robot.m1"),
            value: "-1, -2".into(),
            expected: "must be \"positive\"\nsee the README".into(),
        })
    };
    indices.iter().map(|&i| Row { index: i, values: s.grid.point(i), outcome: Err(error(i)) }).collect()
}

#[test]
fn error_texts_with_commas_quotes_and_newlines_survive_a_merge() {
    let s = study(CENTRIFUGAL, &["excitation.frequency_hz=0.1,3,1e-7", "robot.r=0.01,12345.678"]);
    let dir = tempfile::tempdir().unwrap();
    let parts: Vec<PathBuf> = (0..2)
        .map(|i| {
            let shard = Shard { index: i, count: 2 };
            write_part(dir.path(), &s, shard, &failed_rows(&s, &shard.indices(s.grid.len())))
        })
        .collect();
    let (manifest, merged) = merge(&parts).unwrap();
    assert_eq!(manifest.rows, 6);
    // The bytes: numbers in shortest round-trip form, the error quoted with its quotes doubled.
    let mut expected = "point,excitation.frequency_hz,robot.r,steady_mean_speed_m_s,\
        reference_mean_speed_m_s,min_speed_m_s,max_speed_m_s,min_accel_m_s2,max_accel_m_s2,\
        periodicity,period_multiple,converged,transient_s,t_end_s,locks_per_period,\
        grazes_per_period,impacts_per_period,steady_mean_input_power_w,steady_cost_of_transport,\
        steady_speed_per_power_m_per_j,accepted_steps,rejected_steps,rhs_evals,error\n"
        .to_string();
    let values = ["0.1,0.01", "0.1,12345.678", "3,0.01", "3,12345.678", "1e-7,0.01", "1e-7,12345.678"];
    for (i, v) in values.iter().enumerate() {
        let empty = ",".repeat(21);
        expected += &format!(
            "{i},{v}{empty}\"point {i}: robot.m1 = -1, -2: must be \"\"positive\"\"\nsee the README\"\n"
        );
    }
    assert_eq!(merged, expected);
    let rows = failed_rows(&s, &(0..6).collect::<Vec<_>>());
    assert_eq!(merged, table::render(&s.grid, &rows));
    // Read back, every error text is whole again.
    let t = Table::read(&merged).unwrap();
    let errors: Vec<&str> = t.rows.iter().map(|r| r.last().unwrap().as_str()).collect();
    let given: Vec<String> = rows.iter().map(|r| r.outcome.as_ref().unwrap_err().to_string()).collect();
    assert_eq!(errors, given);
    assert_eq!(t.column("robot.r").unwrap()[5], Some(12345.678));
}

#[test]
fn a_part_with_a_wrong_column_count_is_refused_with_its_file_and_row() {
    let s = study(CENTRIFUGAL, &["excitation.frequency_hz=1:3:6"]);
    let dir = tempfile::tempdir().unwrap();
    let parts = write_parts(dir.path(), &s, 2);
    assert!(merge(&parts).is_ok());
    let text = std::fs::read_to_string(&parts[1]).unwrap();
    // Row 2 (point 3) of part 1 gets one field too many.
    let broken = text.replacen("\n3,", "\n3,9,", 1);
    assert_ne!(broken, text);
    std::fs::write(&parts[1], broken).unwrap();
    let err = merge(&parts).unwrap_err();
    let path = parts[1].display().to_string();
    assert_eq!(
        err,
        ShardError::Table {
            path: path.clone(),
            error: TableError { row: 2, line: 3, message: "24 fields where the header has 23".into() }
        }
    );
    assert_eq!(err.to_string(), format!("{path}, row 2 (line 3): 24 fields where the header has 23"));
    // A row that is short by one is refused the same way.
    std::fs::write(&parts[1], text.replacen("\n3,", "\n", 1)).unwrap();
    assert_eq!(
        merge(&parts).unwrap_err().to_string(),
        format!("{path}, row 2 (line 3): 22 fields where the header has 23")
    );
}

#[test]
fn a_part_with_a_foreign_header_or_point_is_refused() {
    let s = study(CENTRIFUGAL, &["excitation.frequency_hz=1:3:6"]);
    let dir = tempfile::tempdir().unwrap();
    let parts = write_parts(dir.path(), &s, 2);
    let text = std::fs::read_to_string(&parts[0]).unwrap();
    let path = parts[0].display().to_string();
    std::fs::write(&parts[0], text.replacen("rhs_evals", "rhs", 1)).unwrap();
    assert!(matches!(&merge(&parts).unwrap_err(), ShardError::Header { path: p, .. } if *p == path));
    // Point 2 belongs to shard 0 of 2; point 3 does not.
    std::fs::write(&parts[0], text.replacen("\n2,", "\n3,", 1)).unwrap();
    assert_eq!(
        merge(&parts).unwrap_err().to_string(),
        format!("{path}, row 2: point = 3: not a point of shard 0 of 2")
    );
    std::fs::write(&parts[0], text.replacen("\n2,", "\n0,", 1)).unwrap();
    assert_eq!(merge(&parts).unwrap_err().to_string(), format!("{path}, row 2: point = 0: given twice"));
}

#[test]
fn shard_specs_are_checked() {
    assert_eq!(Shard::parse("3/10").unwrap(), Shard { index: 3, count: 10 });
    assert_eq!(
        Shard::parse("10/10").unwrap_err().to_string(),
        "shard `10/10`: shard index 10 must be below the shard count 10"
    );
    assert_eq!(
        Shard::parse("1/0").unwrap_err().to_string(),
        "shard `1/0`: shard index 1 must be below the shard count 0"
    );
    assert_eq!(
        Shard::parse("a/3").unwrap_err().to_string(),
        "shard `a/3`: expected I/N with whole numbers 0 <= I < N"
    );
    assert_eq!(Shard { index: 1, count: 3 }.indices(8), vec![1, 4, 7]);
}

#[test]
fn bifurcation_shows_period_two_as_two_branches() {
    let s = study(DAMPED, &["excitation.frequency_hz=5,6"]);
    for continuation in [false, true] {
        let cols = bifurcation(&s, &BifurcationOptions { skip: 150, samples: 12, continuation });
        let distinct = |i: usize| {
            let mut v: Vec<f64> = cols[i].outcome.as_ref().unwrap().iter().map(|r| r[0]).collect();
            v.sort_by(f64::total_cmp);
            v.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
            v.len()
        };
        assert_eq!(distinct(0), 1, "5 Hz is period-1");
        assert_eq!(distinct(1), 2, "6 Hz is period-2");
    }
}
