//! `iterdig.ReplaySession`: the replay benchmark of §IV-B at the level of passes, for
//! learning laws written in Python (numpy) that run at native speed.
//!
//! Pass k (0-based) is run with a feedforward u chosen by the caller: the servo gets
//! clamp(u_i + C(e_i)) + d_i, where C is the machine's bounded feedback (the `ct`
//! controller with feedforward u) and d the dataset's disturbance of pass
//! min(k + 1, M) injected as in the replay. The encoders' noise stream is the pass
//! number, as in the replay, so a law written here reproduces the same law run by
//! `replay` (tests: a ten-line DLC equals the Rust DLC).

use crate::convert::{joints_from, joints_to, points_to, JointArray};
use crate::dataset::Dataset;
use crate::errors::{experiment_error, simulation_error, value_error};
use crate::machine::Machine;
use iterdig_control::{Controller, CtController};
use iterdig_experiments::metrics::{rms_path_distance, rms_tip_error};
use iterdig_experiments::replay::{check_dataset, replay_pass};
use iterdig_experiments::{Context, ControllerSettings};
use iterdig_model::Joint3;
use iterdig_sim::pass::SimulatedPass;
use iterdig_sim::MachineConfig;
use numpy::PyArray2;
use pyo3::prelude::*;
use rayon::prelude::*;
use std::sync::Arc;

/// Everything a session needs, shared by the threads of `run_passes`.
pub struct SessionCore {
    /// Machine, reference, F·r (`u_ff`).
    pub ctx: Context,
    pub data: Arc<iterdig_io::Dataset>,
    /// Recorded + repeated passes.
    pub passes: usize,
}

/// What one pass left behind.
pub struct PassOut {
    pub k: usize,
    pub log: SimulatedPass,
    pub rms_m: f64,
    pub path_rms_m: f64,
}

impl SessionCore {
    fn check_k(&self, k: usize) -> PyResult<()> {
        if k < self.passes {
            Ok(())
        } else {
            Err(value_error(format!(
                "pass index {k} out of range: the session has {} passes (0..{})",
                self.passes, self.passes
            )))
        }
    }

    fn check_u(&self, u: &[Joint3]) -> PyResult<()> {
        let n = self.ctx.reference.joints.len();
        if u.len() == n {
            Ok(())
        } else {
            Err(value_error(format!(
                "u has {} samples but the reference path has {n}",
                u.len()
            )))
        }
    }

    /// Runs pass `k` (0-based) with feedforward `u`.
    pub fn run(&self, k: usize, u: Vec<Joint3>) -> PyResult<PassOut> {
        let ctx = &self.ctx;
        let mut ctrl = CtController::with_feedforward(&ctx.reference.joints, u, &ctx.cfg.feedback)
            .map_err(value_error)?;
        let log = replay_pass(ctx, &mut ctrl as &mut dyn Controller, &self.data, k + 1)
            .map_err(|e| simulation_error(format!("cut {}: {e}", self.data.name)))?;
        Ok(PassOut {
            k,
            rms_m: rms_tip_error(&log.tip, &ctx.reference.tip),
            path_rms_m: rms_path_distance(&log.tip, &ctx.reference.tip),
            log,
        })
    }

    fn with_noise_seed(&self, seed: u64) -> Self {
        let c = &self.ctx;
        let mut cfg = c.cfg.clone();
        cfg.sensors.seed = seed;
        Self {
            ctx: Context {
                cfg,
                machine: c.machine.clone(),
                model: c.model.clone(),
                reference: c.reference.clone(),
                u_ff: c.u_ff.clone(),
                controllers: c.controllers.clone(),
                vso_model: c.vso_model,
            },
            data: self.data.clone(),
            passes: self.passes,
        }
    }
}

/// A pass-level replay of one dataset for your own learning law.
///
/// ``ReplaySession(ds, machine=None, repeat=4)``: the passes are the dataset's M
/// recorded ones followed by ``repeat`` passes repeating the last disturbance (the
/// asterisk passes of Fig. 8). ``run_pass(k, u)`` runs pass ``k`` (0-based) with the
/// feedforward ``u`` ((N, 3) normalised valve commands); the shipped bounded feedback
/// C is added and the disturbance of that pass injected at the servo input as in
/// :func:`iterdig.replay`. Start from ``u0`` = F·r (12).
#[pyclass(module = "iterdig", frozen)]
pub struct ReplaySession {
    pub core: Arc<SessionCore>,
}

impl ReplaySession {
    /// The lifted loop of pass `k` (0-based) around `u`, the inputs checked; in Rust
    /// with the GIL released.
    fn lifted(
        &self,
        py: Python<'_>,
        k: usize,
        u: &JointArray<'_>,
        eps: f64,
    ) -> PyResult<iterdig_experiments::lifted::LiftedLoop> {
        self.core.check_k(k)?;
        let u = joints_from(u, "u")?;
        self.core.check_u(&u)?;
        let core = self.core.clone();
        py.detach(move || {
            iterdig_experiments::lifted::lifted_loop(&core.ctx, &core.data, &u, k + 1, eps)
        })
        .map_err(experiment_error)
    }
}

#[pymethods]
impl ReplaySession {
    #[new]
    #[pyo3(signature = (dataset, machine = None, repeat = 4))]
    fn new(
        py: Python<'_>,
        dataset: &Dataset,
        machine: Option<&Machine>,
        repeat: usize,
    ) -> PyResult<Self> {
        let cfg = match machine {
            Some(m) => m.cfg.clone(),
            None => MachineConfig::builtin(),
        };
        iterdig_experiments::limits::check_count(
            "repeat",
            repeat,
            0,
            iterdig_experiments::limits::MAX_REPEAT,
        )
        .map_err(experiment_error)?;
        let data = dataset.inner.clone();
        let core = py.detach(move || -> PyResult<SessionCore> {
            // The controller settings play no part in a session (the law is yours).
            let ctx = Context::new(cfg, ControllerSettings::builtin()).map_err(experiment_error)?;
            check_dataset(&ctx, &data).map_err(experiment_error)?;
            Ok(SessionCore {
                passes: data.passes.len() + repeat,
                ctx,
                data,
            })
        })?;
        Ok(Self {
            core: Arc::new(core),
        })
    }

    /// Reference joint angles q_r, (N, 3) rad.
    #[getter]
    fn reference<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        joints_to(py, &self.core.ctx.reference.joints.q)
    }

    /// Reference bucket-tip path, (N, 2) x, z in m.
    #[getter]
    fn reference_tip<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_to(py, &self.core.ctx.reference.tip)
    }

    /// Sample period, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.core.ctx.reference.joints.dt
    }

    /// Passes in the session: recorded + repeated.
    #[getter]
    fn passes(&self) -> usize {
        self.core.passes
    }

    /// Recorded passes M of the dataset.
    #[getter]
    fn recorded_passes(&self) -> usize {
        self.core.data.passes.len()
    }

    /// Samples per pass N.
    #[getter]
    fn samples(&self) -> usize {
        self.core.ctx.reference.joints.len()
    }

    /// F·r (12), (N, 3) normalised valve commands: what every controller starts from.
    #[getter]
    fn u0<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        joints_to(py, &self.core.ctx.u_ff)
    }

    /// Runs pass ``k`` (0-based; pass ``k + 1``) with feedforward ``u`` (N, 3) and
    /// returns its :class:`PassResult`. Releases the GIL. ``SimulationError`` if the
    /// plant diverges.
    fn run_pass(&self, py: Python<'_>, k: usize, u: JointArray<'_>) -> PyResult<PassResult> {
        self.core.check_k(k)?;
        let u = joints_from(&u, "u")?;
        self.core.check_u(&u)?;
        let core = self.core.clone();
        let out = py.detach(move || core.run(k, u))?;
        Ok(PassResult::from(out))
    }

    /// The lifted plant T of pass ``k`` (0-based) around the feedforward ``u`` (N, 3):
    /// a (3N, 3N) array, joint-major (row and column ``j*N + i`` are joint ``j`` at
    /// sample ``i``; lift an (N, 3) array with ``a.T.reshape(-1)``), such that a small
    /// feedforward change ``du`` changes the encoder readings by ``T @ du``. Found by
    /// finite differences of step ``eps`` (command units) with ideal encoders, feedback,
    /// clamping and the pass's disturbance in the loop (3N + 1 passes in Rust, all
    /// cores). For a linear learning law ``u_next = u + L @ e`` the pass-to-pass matrix
    /// is ``I - L @ T``; the shipped ILC's is ``Q (I - L T)`` (docs/control.md, "Where
    /// the ILC's gains stop converging").
    #[pyo3(signature = (k, u, eps = iterdig_experiments::lifted::LIFT_EPS))]
    fn lifted_plant<'py>(
        &self,
        py: Python<'py>,
        k: usize,
        u: JointArray<'py>,
        eps: f64,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let l = self.lifted(py, k, &u, eps)?;
        Ok(crate::convert::matrix_to(py, &l.readings))
    }

    /// ``(T, S, q)``: ``lifted_plant``'s T, S the same for the commands sent (``u_sent``
    /// of the pass; the identity but for the feedback's answer and the valve stops) and
    /// ``q`` (N, 3) the ideal readings of the pass at ``u``. The DLC's pass-to-pass matrix
    /// before its filters is ``S - J @ T`` with ``J = machine.lifted_inverse(q, ...)``.
    #[pyo3(signature = (k, u, eps = iterdig_experiments::lifted::LIFT_EPS))]
    #[allow(clippy::type_complexity)]
    fn lifted_loop<'py>(
        &self,
        py: Python<'py>,
        k: usize,
        u: JointArray<'py>,
        eps: f64,
    ) -> PyResult<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
    )> {
        let l = self.lifted(py, k, &u, eps)?;
        Ok((
            crate::convert::matrix_to(py, &l.readings),
            crate::convert::matrix_to(py, &l.sent),
            joints_to(py, &l.q),
        ))
    }

    /// Runs several passes ``[(k, u), ...]`` in parallel in Rust (rayon, all cores);
    /// the results, in the order given, equal those of ``run_pass`` one by one.
    fn run_passes(
        &self,
        py: Python<'_>,
        jobs: Vec<(usize, JointArray<'_>)>,
    ) -> PyResult<Vec<PassResult>> {
        let mut parsed = Vec::with_capacity(jobs.len());
        for (j, (k, u)) in jobs.iter().enumerate() {
            self.core.check_k(*k)?;
            let u = joints_from(u, &format!("jobs[{j}] u"))?;
            self.core.check_u(&u)?;
            parsed.push((*k, u));
        }
        let core = self.core.clone();
        let outs: Vec<PyResult<PassOut>> = py.detach(move || {
            parsed
                .into_par_iter()
                .map(|(k, u)| core.run(k, u))
                .collect()
        });
        outs.into_iter().map(|o| o.map(PassResult::from)).collect()
    }

    /// The same session with another encoder-noise seed (``sensors.seed`` of the
    /// machine file; each pass still derives its own stream from the pass number).
    fn with_noise_seed(&self, seed: u64) -> Self {
        Self {
            core: Arc::new(self.core.with_noise_seed(seed)),
        }
    }

    /// Encoder-noise seed in use.
    #[getter]
    fn noise_seed(&self) -> u64 {
        self.core.ctx.cfg.sensors.seed
    }

    /// Name of the cut.
    #[getter]
    fn name(&self) -> &str {
        &self.core.data.name
    }

    fn __repr__(&self) -> String {
        format!(
            "ReplaySession(cut={:?}, passes={}, recorded={}, samples={})",
            self.core.data.name,
            self.core.passes,
            self.core.data.passes.len(),
            self.core.ctx.reference.joints.len()
        )
    }
}

/// One simulated pass.
#[pyclass(module = "iterdig", frozen)]
pub struct PassResult {
    k: usize,
    log: SimulatedPass,
    rms_m: f64,
    path_rms_m: f64,
}

impl From<PassOut> for PassResult {
    fn from(o: PassOut) -> Self {
        Self {
            k: o.k,
            log: o.log,
            rms_m: o.rms_m,
            path_rms_m: o.path_rms_m,
        }
    }
}

#[pymethods]
impl PassResult {
    /// Index of the pass in the session (0-based).
    #[getter]
    fn k(&self) -> usize {
        self.k
    }
    /// Pass number (from 1).
    #[getter]
    fn pass_number(&self) -> usize {
        self.log.pass
    }
    /// Sample period, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.log.dt
    }
    /// Encoder readings, (N, 3) rad.
    #[getter]
    fn q_meas<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        joints_to(py, &self.log.q_meas)
    }
    /// True joint angles, (N, 3) rad.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        joints_to(py, &self.log.q)
    }
    /// Commands sent (clamped u + C(e), without the disturbance), (N, 3) normalised.
    #[getter]
    fn u_sent<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        joints_to(py, &self.log.u)
    }
    /// True bucket-tip path, (N, 2) x, z in m.
    #[getter]
    fn tip<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_to(py, &self.log.tip)
    }
    /// Time-aligned RMS tip error against the reference, m (Fig. 8, Table I).
    #[getter]
    fn rms_m(&self) -> f64 {
        self.rms_m
    }
    /// RMS geometric distance of the tip to the reference path, m.
    #[getter]
    fn path_rms_m(&self) -> f64 {
        self.path_rms_m
    }
    fn __repr__(&self) -> String {
        format!(
            "PassResult(pass_number={}, rms_m={:.6})",
            self.log.pass, self.rms_m
        )
    }
}

/// Passes of several sessions ``[(session, k, u), ...]`` in parallel in Rust (the
/// vectorised gym environment); results in the order given.
#[pyfunction]
pub fn _run_many(
    py: Python<'_>,
    jobs: Vec<(PyRef<'_, ReplaySession>, usize, JointArray<'_>)>,
) -> PyResult<Vec<PassResult>> {
    let mut parsed = Vec::with_capacity(jobs.len());
    for (j, (s, k, u)) in jobs.iter().enumerate() {
        s.core.check_k(*k)?;
        let u = joints_from(u, &format!("jobs[{j}] u"))?;
        s.core.check_u(&u)?;
        parsed.push((s.core.clone(), *k, u));
    }
    let outs: Vec<PyResult<PassOut>> = py.detach(move || {
        parsed
            .into_par_iter()
            .map(|(core, k, u)| core.run(k, u))
            .collect()
    });
    outs.into_iter().map(|o| o.map(PassResult::from)).collect()
}

/// Wall times of the same pass run `repeats` times entirely in Rust (no Python
/// conversion), s: the reference of the speed bench (python/bench.py).
#[pyfunction]
pub fn _rust_pass_seconds(
    py: Python<'_>,
    session: &ReplaySession,
    k: usize,
    u: JointArray<'_>,
    repeats: usize,
) -> PyResult<Vec<f64>> {
    session.core.check_k(k)?;
    let u = joints_from(&u, "u")?;
    session.core.check_u(&u)?;
    let core = session.core.clone();
    py.detach(move || {
        (0..repeats)
            .map(|_| {
                let t = std::time::Instant::now();
                let out = core.run(k, u.clone())?;
                std::hint::black_box(&out);
                Ok(t.elapsed().as_secs_f64())
            })
            .collect()
    })
}
