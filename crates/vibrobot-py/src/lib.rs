//! # vibrobot-py
//!
//! The native module `vibrobot._vibrobot` of the Python package `vibrobot` (in `python/`):
//! - [`scenario`]: `Scenario`, the typed scenario of `vibrobot-scenario`, from a file, a
//!   dict or TOML text, with typed overrides;
//! - [`run`]: a run of a scenario (lumped or multibody) as numpy arrays, its event log and
//!   the `summary.json` of `vibrobot run` as a dict;
//! - [`study`]: `steady`, `sweep` and `bifurcation` of `vibrobot-study`;
//! - [`orbit`]: the periodic orbit of `vibrobot orbit`;
//! - [`continuation`]: the branches of `vibrobot continue`; [`curves`]: its period-doubling
//!   curves in a plane (`--follow period-doubling`);
//! - [`optimize`]: the optimum of `vibrobot optimize`; [`fit`]: the fit of `vibrobot fit`;
//! - [`interrupt`]: Ctrl-C during a long call; [`progress`]: its progress reports;
//! - [`errors`]: Rust errors as the exceptions of `vibrobot.errors`;
//! - [`convert`]: Python values to scenario values and JSON to Python objects.
//!
//! The interpreter lock is released while Rust computes, so Python threads run simulations
//! in parallel; every long call watches for Ctrl-C while it runs ([`interrupt`]).

use pyo3::prelude::*;

mod continuation;
mod convert;
mod curves;
mod errors;
mod fit;
mod interrupt;
mod optimize;
mod orbit;
mod progress;
mod run;
mod scenario;
mod study;

#[pymodule]
fn _vibrobot(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<scenario::PyScenario>()?;
    m.add_function(wrap_pyfunction!(study::steady, m)?)?;
    m.add_function(wrap_pyfunction!(study::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(study::bifurcation_diagram, m)?)?;
    m.add_function(wrap_pyfunction!(orbit::periodic_orbit, m)?)?;
    m.add_function(wrap_pyfunction!(continuation::branches, m)?)?;
    m.add_function(wrap_pyfunction!(curves::curves, m)?)?;
    m.add_function(wrap_pyfunction!(optimize::search, m)?)?;
    m.add_function(wrap_pyfunction!(fit::fitted, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::key_table, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("STEADY_DEFAULTS", study::defaults(m.py())?)?;
    Ok(())
}
