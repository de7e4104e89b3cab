//! `iterdig.replay` and `iterdig.table1`: the replay benchmark of §IV-B and Table I,
//! run by the experiments library exactly as the CLI runs them (same bits).

use crate::convert::{points_to, vec_to};
use crate::dataset::Dataset;
use crate::errors::{experiment_error, os_error, value_error};
use crate::machine::Machine;
use crate::pycontroller::PyController;
use crate::settings::{dict_to_toml_text, toml_to_py, DICT_NAME};
use iterdig_control::ControllerKind;
use iterdig_experiments::replay::{
    replay, replay_all, replay_controller, ReplayRun, DEFAULT_REPEAT,
};
use iterdig_experiments::setup::{
    parse_controllers, DEFAULT_CONTROLLERS_NAME, DEFAULT_CONTROLLERS_TOML,
};
use iterdig_experiments::{Context, ControllerSettings, NoProgress};
use iterdig_sim::MachineConfig;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use rayon::prelude::*;
use std::path::PathBuf;

/// Controller settings from `None` (shipped), a path, or a dict, validated for
/// controllers run every `dt` seconds (the machine's sample period).
fn settings_of(settings: Option<&Bound<'_, PyAny>>, dt: f64) -> PyResult<ControllerSettings> {
    let Some(s) = settings.filter(|s| !s.is_none()) else {
        return Ok(ControllerSettings::builtin());
    };
    if let Ok(d) = s.cast::<PyDict>() {
        let text = dict_to_toml_text(d)?;
        return ControllerSettings::from_toml_str(&text, DICT_NAME, dt).map_err(value_error);
    }
    let path: PathBuf = s.extract().map_err(|_| {
        value_error("settings must be None, a path to a controllers file or a dict with its layout")
    })?;
    let text = std::fs::read_to_string(&path)
        .map_err(|e| os_error(e.kind(), format!("{}: cannot read: {e}", path.display())))?;
    ControllerSettings::from_toml_str(&text, &path.display().to_string(), dt).map_err(value_error)
}

fn context(
    py: Python<'_>,
    machine: Option<&Machine>,
    settings: Option<&Bound<'_, PyAny>>,
) -> PyResult<Context> {
    let (cfg, name) = match machine {
        Some(m) => (m.cfg.clone(), m.source.clone()),
        None => (
            MachineConfig::builtin(),
            iterdig_sim::config::DEFAULT_CONFIG_NAME.to_string(),
        ),
    };
    let settings = settings_of(settings, 1.0 / cfg.path.sample_rate_hz)?;
    py.detach(|| Context::new(cfg, settings))
        .map_err(|e| value_error(format!("{name}: [path]: {e}")))
}

/// A dataset given as a `Dataset` or a path.
fn dataset_of(d: &Bound<'_, PyAny>) -> PyResult<iterdig_io::Dataset> {
    if let Ok(ds) = d.cast::<Dataset>() {
        return Ok(ds.get().inner.as_ref().clone());
    }
    let path: PathBuf = d.extract().map_err(|_| {
        value_error("dataset must be an iterdig.Dataset or a path to cut_<NAME>.csv")
    })?;
    iterdig_io::read_dataset(&path).map_err(crate::errors::io_error)
}

enum Job {
    Rust(ControllerKind),
    Python(String, PyController),
}

/// Per-pass results of one controller in a replay.
#[pyclass(module = "iterdig", frozen)]
pub struct ReplayResult {
    run: ReplayRun,
}

#[pymethods]
impl ReplayResult {
    /// Controller name.
    #[getter]
    fn controller(&self) -> &str {
        &self.run.controller
    }
    /// Time-aligned RMS tip error per pass, m (recorded passes, then repeated ones).
    #[getter]
    fn rms_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_to(py, &self.run.rms_m)
    }
    /// RMS geometric distance of the tip to the reference path per pass, m.
    #[getter]
    fn path_rms_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_to(py, &self.run.path_rms_m)
    }
    /// Bucket-tip paths, one (N, 2) array (x, z in m) per pass.
    #[getter]
    fn tips<'py>(&self, py: Python<'py>) -> Vec<Bound<'py, PyArray2<f64>>> {
        self.run.tips.iter().map(|t| points_to(py, t)).collect()
    }
    fn __repr__(&self) -> String {
        format!(
            "ReplayResult(controller={:?}, passes={})",
            self.run.controller,
            self.run.rms_m.len()
        )
    }
}

/// The replay benchmark of §IV-B on one dataset: each controller (a name ``"ct"``,
/// ``"ilc"``, ``"dlc"``, ``"vso"`` or an :class:`iterdig.Controller` instance) runs
/// the M recorded passes and ``repeat`` passes repeating the last disturbance, with
/// the disturbance injected at the servo input. Returns ``{name: ReplayResult}`` in
/// the order given; the numbers equal ``iterdig replay --json`` bit for bit. The
/// Rust controllers run in parallel with the GIL released.
#[pyfunction(name = "replay")]
#[pyo3(signature = (dataset, controllers = None, repeat = DEFAULT_REPEAT, machine = None, settings = None))]
pub fn replay_py<'py>(
    py: Python<'py>,
    dataset: &Bound<'py, PyAny>,
    controllers: Option<&Bound<'py, PyAny>>,
    repeat: usize,
    machine: Option<&Machine>,
    settings: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let data = dataset_of(dataset)?;
    let ctx = context(py, machine, settings)?;
    let mut jobs: Vec<Job> = Vec::new();
    let items: Vec<Bound<'py, PyAny>> = match controllers {
        None => ControllerKind::ALL
            .iter()
            .map(|k| PyString::new(py, k.name()).into_any())
            .collect(),
        Some(c) if c.is_instance_of::<PyString>() => c
            .extract::<String>()?
            .split(',')
            .map(|s| PyString::new(py, s.trim()).into_any())
            .collect(),
        Some(c) => c.try_iter()?.collect::<PyResult<_>>()?,
    };
    let mut names: Vec<String> = Vec::new();
    for it in &items {
        let job = if let Ok(s) = it.extract::<String>() {
            let kinds = parse_controllers(&s).map_err(experiment_error)?;
            Job::Rust(kinds[0])
        } else {
            let name = PyController::name_of(it)?;
            Job::Python(name, PyController::new(it.clone().unbind()))
        };
        let name = match &job {
            Job::Rust(k) => k.name().to_string(),
            Job::Python(n, _) => n.clone(),
        };
        if names.contains(&name) {
            return Err(value_error(format!(
                "controller {name:?} given twice (results are keyed by name; give Python controllers distinct `name`s)"
            )));
        }
        names.push(name);
        jobs.push(job);
    }
    let runs: Vec<(
        Result<ReplayRun, iterdig_experiments::ExperimentError>,
        Option<PyErr>,
    )> = py.detach(|| {
        jobs.into_par_iter()
            .map(|job| match job {
                Job::Rust(k) => (replay(&ctx, k, &data, repeat), None),
                Job::Python(name, mut c) => {
                    let r = replay_controller(&ctx, &name, &mut c, &data, repeat);
                    (r, c.error.take())
                }
            })
            .collect()
    });
    let out = PyDict::new(py);
    for (r, pyerr) in runs {
        if let Some(e) = pyerr {
            return Err(e);
        }
        let run = r.map_err(experiment_error)?;
        out.set_item(run.controller.clone(), ReplayResult { run })?;
    }
    Ok(out)
}

/// Table I of the paper on a dataset folder (every ``cut_*.csv``): the replay of VSO,
/// DLC and ILC with ``repeat`` repeated passes, then for each cut the VSO minimum and
/// the first DLC and ILC passes at or below it. Returns the list of cuts of
/// ``iterdig table1 --json`` (dicts with ``cut``, ``vso``, ``dlc``, ``ilc``; RMS in m).
#[pyfunction]
#[pyo3(signature = (data, repeat = DEFAULT_REPEAT, machine = None, settings = None))]
pub fn table1<'py>(
    py: Python<'py>,
    data: PathBuf,
    repeat: usize,
    machine: Option<&Machine>,
    settings: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let ctx = context(py, machine, settings)?;
    let text = py
        .detach(|| -> Result<String, iterdig_experiments::ExperimentError> {
            let cuts = iterdig_io::read_dataset_dir(&data)?;
            let kinds = [
                ControllerKind::Vso,
                ControllerKind::Dlc,
                ControllerKind::Ilc,
            ];
            let replays = replay_all(&ctx, &cuts, &kinds, repeat, &NoProgress)?;
            let t = iterdig_experiments::table1::table1(&replays);
            Ok(serde_json::to_string(&t).expect("Table I serialises"))
        })
        .map_err(experiment_error)?;
    let json = py.import("json")?;
    let v = json.call_method1("loads", (text,))?;
    v.get_item("cuts")
}

/// Whether the learning of ``controllers`` (names from ``"ilc"``, ``"dlc"``) converges
/// near the feedforward its replay of ``dataset`` ends with: ρ (asymptotic) and the
/// largest singular value (monotone) of each law's pass-to-pass matrix on the lifted
/// closed loop (docs/control.md). Returns the dict of ``iterdig convergence --json``:
/// ``{"cut", "repeat", "laws": [{"controller", "pass", "zero_columns",
/// "spectral_radius", "converges", "max_singular_value", "monotone",
/// "most_amplified_joint", "most_amplified_time_s", "amplified_share_at_stop"}]}``.
/// Releases the GIL; ≈ 18 s for both laws on 2 cores.
#[pyfunction]
#[pyo3(signature = (dataset, controllers = None, repeat = DEFAULT_REPEAT, machine = None, settings = None))]
pub fn convergence<'py>(
    py: Python<'py>,
    dataset: &Bound<'py, PyAny>,
    controllers: Option<Vec<String>>,
    repeat: usize,
    machine: Option<&Machine>,
    settings: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let data = dataset_of(dataset)?;
    let ctx = context(py, machine, settings)?;
    let names = controllers.unwrap_or_else(|| vec!["ilc".into(), "dlc".into()]);
    let kinds = iterdig_experiments::setup::parse_controllers(&names.join(","))
        .map_err(experiment_error)?;
    let text = py
        .detach(|| -> Result<String, iterdig_experiments::ExperimentError> {
            let r = iterdig_experiments::lifted::convergence(&ctx, &data, &kinds, repeat)?;
            Ok(serde_json::to_string(&r).expect("the check serialises"))
        })
        .map_err(experiment_error)?;
    py.import("json")?.call_method1("loads", (text,))
}

/// The shipped controller settings (``configs/controllers.toml``) as a dict: edit it
/// and pass it as ``settings=`` to :func:`replay` or :func:`table1`.
#[pyfunction]
pub fn builtin_settings(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    let v: toml::Value = toml::from_str(DEFAULT_CONTROLLERS_TOML)
        .map_err(|e| value_error(format!("{DEFAULT_CONTROLLERS_NAME}: {e}")))?;
    toml_to_py(py, &v)
}
