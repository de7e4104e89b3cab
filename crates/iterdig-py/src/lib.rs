//! # iterdig-py
//!
//! The Python extension module `iterdig._iterdig` (re-exported by the `iterdig`
//! package in `python/`): thin bindings over the iterdig libraries. Every long call
//! releases the GIL; errors arrive as Python exceptions with the CLI's messages
//! (module `errors`). Built by maturin (`pip install ./python`); documented in
//! `docs/python.md`.

mod convert;
mod dataset;
mod errors;
mod machine;
mod pycontroller;
mod replay;
mod session;
mod settings;
mod sweep;

use pyo3::prelude::*;

#[pymodule]
fn _iterdig(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add(
        "SimulationError",
        m.py().get_type::<errors::SimulationError>(),
    )?;
    m.add_class::<machine::Machine>()?;
    m.add_class::<dataset::Dataset>()?;
    m.add_class::<session::ReplaySession>()?;
    m.add_class::<session::PassResult>()?;
    m.add_class::<pycontroller::PassRecord>()?;
    m.add_class::<replay::ReplayResult>()?;
    m.add_function(wrap_pyfunction!(replay::replay_py, m)?)?;
    m.add_function(wrap_pyfunction!(replay::table1, m)?)?;
    m.add_function(wrap_pyfunction!(replay::convergence, m)?)?;
    m.add_function(wrap_pyfunction!(replay::builtin_settings, m)?)?;
    m.add_function(wrap_pyfunction!(session::_rust_pass_seconds, m)?)?;
    m.add_function(wrap_pyfunction!(session::_run_many, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::_sweep_spec, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::_sweep_sites, m)?)?;
    Ok(())
}
