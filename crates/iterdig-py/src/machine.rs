//! `iterdig.Machine`: a machine configuration (arm, hydraulics, feedback C, encoders,
//! integrator, cut path) and its inverse model F.

use crate::convert::{joints_from, joints_to, JointArray};
use crate::errors::{config_error, value_error};
use iterdig_control::{estimate_disturbance, recorded_motion, DlcSettings};
use iterdig_model::signal::DiffSettings;
use iterdig_model::{InverseModel, JointTrajectory, MachineModel};
use iterdig_sim::MachineConfig;
use numpy::PyArray2;
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;

/// A machine: the configuration file's contents and the model built from it.
///
/// ``Machine.builtin()`` is the shipped PC05-class arm (``configs/pc05.toml``);
/// ``Machine.from_toml(path)`` reads and validates your own file (``ValueError``
/// naming the file, line, key, value and range; ``OSError`` if it cannot be read).
/// Units: SI (rad, m, s); valve commands normalised to [-1, 1].
#[pyclass(module = "iterdig", frozen)]
pub struct Machine {
    pub cfg: MachineConfig,
    pub model: Arc<MachineModel>,
    pub source: String,
}

impl Machine {
    pub fn new(cfg: MachineConfig, source: String) -> Self {
        Self {
            model: Arc::new(cfg.machine()),
            cfg,
            source,
        }
    }

    /// Sample period of the control loop and of every signal, s.
    pub fn period(&self) -> f64 {
        1.0 / self.cfg.path.sample_rate_hz
    }

    /// A recorded motion's arguments checked: the readings `q` (named `what`), the
    /// Savitzky–Golay settings and the sample period (default the machine's).
    fn record(
        &self,
        q: &JointArray<'_>,
        what: &str,
        half_width: usize,
        order: usize,
        dt: Option<f64>,
    ) -> PyResult<(Vec<iterdig_model::Joint3>, DiffSettings, f64)> {
        let q = joints_from(q, what)?;
        let diff = self.diff(half_width, order)?;
        let dt = check_dt(dt.unwrap_or_else(|| self.period()))?;
        Ok((q, diff, dt))
    }

    /// The DLC's differentiation settings, validated with the DLC's own messages.
    fn diff(&self, half_width: usize, order: usize) -> PyResult<DiffSettings> {
        let s = DlcSettings {
            diff_half_width: half_width,
            diff_order: order,
            ..DlcSettings::default()
        };
        s.validate(self.period()).map_err(value_error)?;
        Ok(s.diff())
    }
}

#[pymethods]
impl Machine {
    /// The built-in machine (``configs/pc05.toml``).
    #[staticmethod]
    fn builtin() -> Self {
        Self::new(
            MachineConfig::builtin(),
            iterdig_sim::config::DEFAULT_CONFIG_NAME.into(),
        )
    }

    /// Reads and validates a machine file (the CLI's ``--config``).
    #[staticmethod]
    fn from_toml(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let cfg = py
            .detach(|| MachineConfig::from_file(&path))
            .map_err(config_error)?;
        Ok(Self::new(cfg, path.display().to_string()))
    }

    /// Where the configuration came from (file name, or the built-in's name).
    #[getter]
    fn source(&self) -> &str {
        &self.source
    }

    /// Sample period of the control loop, s (``1 / path.sample_rate_hz``).
    #[getter]
    fn dt(&self) -> f64 {
        self.period()
    }

    /// Sample rate of the control loop, Hz.
    #[getter]
    fn rate_hz(&self) -> f64 {
        self.cfg.path.sample_rate_hz
    }

    /// F along a motion: valve commands (N, 3) that drive the unloaded arm through
    /// joint angles ``q`` (rad), rates ``qd`` (rad/s) and accelerations ``qdd``
    /// (rad/s²), each (N, 3) (boom, stick, bucket), sampled every ``dt`` s (default
    /// the machine's period). F is a dynamic inverse (spool lag, chamber
    /// compressibility), so it depends on the whole sequence, not sample by sample.
    #[pyo3(signature = (q, qd, qdd, dt = None))]
    fn inverse<'py>(
        &self,
        py: Python<'py>,
        q: JointArray<'py>,
        qd: JointArray<'py>,
        qdd: JointArray<'py>,
        dt: Option<f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let traj = JointTrajectory {
            dt: check_dt(dt.unwrap_or_else(|| self.period()))?,
            q: joints_from(&q, "q")?,
            qd: joints_from(&qd, "qd")?,
            qdd: joints_from(&qdd, "qdd")?,
        };
        if traj.qd.len() != traj.q.len() || traj.qdd.len() != traj.q.len() {
            return Err(value_error(format!(
                "q, qd, qdd have {}, {}, {} rows; they must have the same",
                traj.q.len(),
                traj.qd.len(),
                traj.qdd.len()
            )));
        }
        let m = self.model.clone();
        let u = py.detach(|| m.inverse(&traj));
        Ok(joints_to(py, &u))
    }

    /// F·y of a measured motion: the valve commands (N, 3) that drive the unloaded arm
    /// along the recorded joint angles ``q`` (N, 3, rad), with q̇ and q̈ from the
    /// zero-phase Savitzky–Golay smoothing and differentiation the DLC uses (window
    /// ``2·diff_half_width + 1`` samples, local polynomial of degree ``diff_order``,
    /// same edge handling). ``dt`` (s) defaults to the machine's sample period.
    /// ``u_sent − inverse_measured(q_meas)`` is the disturbance (11) and the DLC
    /// update (8).
    #[pyo3(signature = (q, diff_half_width = 20, diff_order = 3, dt = None))]
    fn inverse_measured<'py>(
        &self,
        py: Python<'py>,
        q: JointArray<'py>,
        diff_half_width: usize,
        diff_order: usize,
        dt: Option<f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (q, diff, dt) = self.record(&q, "q", diff_half_width, diff_order, dt)?;
        let m = self.model.clone();
        let u = py.detach(|| m.inverse(&recorded_motion(&q, dt, &diff)));
        Ok(joints_to(py, &u))
    }

    /// J: the lifted derivative of ``inverse_measured(q)`` with respect to the readings
    /// ``q`` (N, 3), a (3N, 3N) array, joint-major (lift an (N, 3) array with
    /// ``a.T.reshape(-1)``), by finite differences of step ``eps`` rad (in Rust, all
    /// cores). With a session's ``lifted_loop`` it gives the DLC's pass-to-pass matrix
    /// ``S - J @ T`` (before its filters; docs/control.md).
    #[pyo3(signature = (q, diff_half_width = 20, diff_order = 3, dt = None, eps = iterdig_experiments::lifted::INVERSE_EPS))]
    fn lifted_inverse<'py>(
        &self,
        py: Python<'py>,
        q: JointArray<'py>,
        diff_half_width: usize,
        diff_order: usize,
        dt: Option<f64>,
        eps: f64,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (q, diff, dt) = self.record(&q, "q", diff_half_width, diff_order, dt)?;
        let m = self.model.clone();
        let j = py
            .detach(|| iterdig_experiments::lifted::lifted_inverse(m.as_ref(), &q, dt, &diff, eps))
            .map_err(crate::errors::experiment_error)?;
        Ok(crate::convert::matrix_to(py, &j))
    }

    /// The disturbance of a recorded pass in command units, (11):
    /// ``u_sent − inverse_measured(q_meas)``, both (N, 3).
    #[pyo3(signature = (q_meas, u_sent, diff_half_width = 20, diff_order = 3, dt = None))]
    fn disturbance<'py>(
        &self,
        py: Python<'py>,
        q_meas: JointArray<'py>,
        u_sent: JointArray<'py>,
        diff_half_width: usize,
        diff_order: usize,
        dt: Option<f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = joints_from(&q_meas, "q_meas")?;
        let u = joints_from(&u_sent, "u_sent")?;
        if u.len() != q.len() {
            return Err(value_error(format!(
                "q_meas has {} rows but u_sent has {}",
                q.len(),
                u.len()
            )));
        }
        let diff = self.diff(diff_half_width, diff_order)?;
        let dt = check_dt(dt.unwrap_or_else(|| self.period()))?;
        let m = self.model.clone();
        let d = py.detach(|| estimate_disturbance(m.as_ref(), dt, &q, &u, &diff));
        Ok(joints_to(py, &d))
    }

    fn __repr__(&self) -> String {
        format!("Machine(source={:?})", self.source)
    }
}

fn check_dt(dt: f64) -> PyResult<f64> {
    if dt.is_finite() && dt > 0.0 {
        Ok(dt)
    } else {
        Err(value_error(format!(
            "dt = {dt} s: expected a positive finite sample period"
        )))
    }
}
