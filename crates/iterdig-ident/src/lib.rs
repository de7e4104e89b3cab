//! # iterdig-ident
//!
//! Identification of the machine-file parameters the inverse model F depends on most,
//! from a log of valve commands u and joint angles y (an excitation run in free air,
//! `iterdig field --soil none --path excitation`, or the same motion on a real arm):
//!
//! * per joint: valve flow gain K_j, viscous friction b_j, Coulomb friction F_c,j and
//!   spool dead band d_j (`hydraulics.cylinders.*.{valve_gain,viscous,coulomb,dead_band}`);
//! * the spool time constant τ_v (`hydraulics.valve_time_constant`, one value shared by
//!   the three valves in the machine file).
//!
//! **Output-error least squares.** Every logged pass is replayed OPEN LOOP through the
//! plant of `iterdig-sim` ([`simulate_commands`]): from rest at the first logged pose
//! (hold pressures, valves centred — the state a pass starts in), the logged command
//! u_i is held over [t_i, t_{i+1}] as the digital controller held it. The parameters θ
//! minimise ½ Σ_passes Σ_i ‖q_sim,i(θ) − y_i‖² (rad), by Levenberg–Marquardt ([`lm`]).
//! Each parameter is scaled by its base value (or a typical one when the base is 0),
//! so the unknowns are O(1); bounds keep K and τ_v positive and friction and dead
//! bands non-negative (d ≤ 0.5).
//!
//! **Confidence intervals** are the linearised 95 % intervals of nonlinear least
//! squares, ±1.96·√(σ²·[(JᵀJ)⁻¹]_kk) with σ² = ‖r‖²/(N − p) (Seber & Wild, "Nonlinear
//! Regression", 1989, §5.1). They assume independent residuals; an output error
//! integrates model error, so its residuals are correlated in time and the intervals
//! are optimistic when the model structure is not exact (a real arm): read them as
//! relative precision, and check a fit by the tracking of a held-out pass.
//!
//! Everything else in the machine file is taken from the base file unchanged.
//!
//! ## Features
//!
//! * `parallel` (default): the Jacobian columns of Levenberg–Marquardt are evaluated
//!   on rayon's thread pool; the fit is the same bits at any thread count.

pub mod lm;
mod machine_file;

pub use machine_file::{identified_machine_file, identify_field_log};

use iterdig_model::params::{ArmParams, HydraulicParams, ParamIssue};
use iterdig_model::{Joint3, MachineModel, JOINT_NAMES};
use iterdig_sim::plant::{control_period, NonFiniteState, PlantInputs, PlantState};
use lm::{levenberg_marquardt, LmError, LmOptions};
use nalgebra::{DVector, Vector3};

/// One parameter identify can fit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Parameter {
    /// Valve flow gain K of joint j, m³/(s·√Pa).
    ValveGain(usize),
    /// Viscous friction b of cylinder j, N·s/m.
    Viscous(usize),
    /// Coulomb friction F_c of cylinder j, N.
    Coulomb(usize),
    /// Spool dead band d of valve j (normalised spool travel).
    DeadBand(usize),
    /// Spool time constant τ_v shared by the valves, s.
    SpoolTimeConstant,
}

impl Parameter {
    /// All thirteen, in the order they are reported.
    pub const ALL: [Parameter; 13] = [
        Parameter::ValveGain(0),
        Parameter::ValveGain(1),
        Parameter::ValveGain(2),
        Parameter::SpoolTimeConstant,
        Parameter::Coulomb(0),
        Parameter::Coulomb(1),
        Parameter::Coulomb(2),
        Parameter::Viscous(0),
        Parameter::Viscous(1),
        Parameter::Viscous(2),
        Parameter::DeadBand(0),
        Parameter::DeadBand(1),
        Parameter::DeadBand(2),
    ];

    /// Dotted key in the machine file.
    pub fn key(self) -> String {
        let cyl = |j: usize, leaf: &str| format!("hydraulics.cylinders.{}.{leaf}", JOINT_NAMES[j]);
        match self {
            Parameter::ValveGain(j) => cyl(j, "valve_gain"),
            Parameter::Viscous(j) => cyl(j, "viscous"),
            Parameter::Coulomb(j) => cyl(j, "coulomb"),
            Parameter::DeadBand(j) => cyl(j, "dead_band"),
            Parameter::SpoolTimeConstant => "hydraulics.valve_time_constant".to_string(),
        }
    }

    /// Unit of the value.
    pub fn unit(self) -> &'static str {
        match self {
            Parameter::ValveGain(_) => "m³/(s·√Pa)",
            Parameter::Viscous(_) => "N·s/m",
            Parameter::Coulomb(_) => "N",
            Parameter::DeadBand(_) => "",
            Parameter::SpoolTimeConstant => "s",
        }
    }

    /// Its value in `h`.
    pub fn get(self, h: &HydraulicParams) -> f64 {
        let c = h.cylinders.as_array();
        match self {
            Parameter::ValveGain(j) => c[j].valve_gain,
            Parameter::Viscous(j) => c[j].viscous,
            Parameter::Coulomb(j) => c[j].coulomb,
            Parameter::DeadBand(j) => c[j].dead_band,
            Parameter::SpoolTimeConstant => h.valve_time_constant,
        }
    }

    /// Sets its value in `h`.
    pub fn set(self, h: &mut HydraulicParams, v: f64) {
        fn cyl(h: &mut HydraulicParams, j: usize) -> &mut iterdig_model::params::CylinderParams {
            match j {
                0 => &mut h.cylinders.boom,
                1 => &mut h.cylinders.stick,
                _ => &mut h.cylinders.bucket,
            }
        }
        match self {
            Parameter::ValveGain(j) => cyl(h, j).valve_gain = v,
            Parameter::Viscous(j) => cyl(h, j).viscous = v,
            Parameter::Coulomb(j) => cyl(h, j).coulomb = v,
            Parameter::DeadBand(j) => cyl(h, j).dead_band = v,
            Parameter::SpoolTimeConstant => h.valve_time_constant = v,
        }
    }

    /// Scale used when the base value is 0 (the order of magnitude of a 1–2 t arm).
    fn typical(self) -> f64 {
        match self {
            Parameter::ValveGain(_) => 3e-7,
            Parameter::Viscous(_) => 3000.0,
            Parameter::Coulomb(_) => 200.0,
            Parameter::DeadBand(_) => 0.05,
            Parameter::SpoolTimeConstant => 0.005,
        }
    }

    /// Feasible range [lo, hi] of the value, given its scale.
    fn bounds(self, scale: f64) -> (f64, f64) {
        match self {
            Parameter::ValveGain(_) => (1e-3 * scale, 9e-4),
            Parameter::SpoolTimeConstant => (1e-4, 0.5),
            Parameter::DeadBand(_) => (0.0, 0.5),
            Parameter::Viscous(_) | Parameter::Coulomb(_) => (0.0, f64::INFINITY),
        }
    }
}

/// One logged pass: encoder angles y_i (rad) and commands u_i (normalised), same length.
#[derive(Clone, Copy, Debug)]
pub struct PassData<'a> {
    /// Joint angles, rad.
    pub q: &'a [Joint3],
    /// Valve commands, normalised, as sent (held over the following period).
    pub u: &'a [Joint3],
}

/// Settings of [`identify`].
#[derive(Clone, Debug, PartialEq)]
pub struct IdentifyOptions {
    /// Parameters to fit (the others stay at their base values).
    pub parameters: Vec<Parameter>,
    /// Sample period of the log, s.
    pub dt: f64,
    /// RK4 substeps per period in the replay.
    pub substeps: usize,
    /// Optimiser settings.
    pub lm: LmOptions,
}

impl IdentifyOptions {
    /// All thirteen parameters at `dt` and `substeps`.
    pub fn all(dt: f64, substeps: usize) -> Self {
        IdentifyOptions {
            parameters: Parameter::ALL.to_vec(),
            dt,
            substeps,
            lm: LmOptions::default(),
        }
    }
}

/// One fitted parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// Which parameter.
    pub parameter: Parameter,
    /// Value in the base file.
    pub initial: f64,
    /// Fitted value.
    pub value: f64,
    /// Half-width of the linearised 95 % confidence interval (module doc).
    pub ci95: f64,
}

/// Result of [`identify`].
#[derive(Clone, Debug)]
pub struct Identification {
    /// Fitted parameters, in the order asked.
    pub estimates: Vec<Estimate>,
    /// The base hydraulics with the fitted values.
    pub hydraulics: HydraulicParams,
    /// RMS of q_sim − y over all samples and joints with the base values, rad.
    pub rms_initial_rad: f64,
    /// The same at the fit, rad.
    pub rms_rad: f64,
    /// RMS per joint at the fit, rad.
    pub rms_per_joint_rad: [f64; 3],
    /// Samples used (per joint).
    pub samples: usize,
    /// Jacobian evaluations.
    pub iterations: usize,
    /// Whether the optimiser stopped on a tolerance.
    pub converged: bool,
}

/// Why identification failed.
#[derive(Debug, thiserror::Error)]
pub enum IdentifyError {
    /// No pass, or no pass with two samples.
    #[error("the log holds no pass with at least two samples")]
    NoData,
    /// A pass whose angle and command series differ in length.
    #[error("pass {pass}: {q} angle samples but {u} command samples")]
    Length {
        /// 1-based pass.
        pass: usize,
        /// Angle samples.
        q: usize,
        /// Command samples.
        u: usize,
    },
    /// The base parameters are not physical.
    #[error("base machine: {}", .0.iter().map(ToString::to_string).collect::<Vec<_>>().join("; "))]
    Base(Vec<ParamIssue>),
    /// The replay with the base parameters diverged.
    #[error("replay with the base parameters: pass {pass}: {source}")]
    Replay {
        /// 1-based pass.
        pass: usize,
        /// Where.
        source: NonFiniteState,
    },
    /// The optimiser could not start.
    #[error("least squares: {0}")]
    Lm(#[from] LmError),
    /// The sample period or substeps are unusable.
    #[error("dt = {dt} s and substeps = {substeps}: expected dt > 0 and substeps ≥ 1")]
    Settings {
        /// Sample period.
        dt: f64,
        /// Substeps.
        substeps: usize,
    },
}

/// Replays commands open loop from rest at `q0`: the angles at every sample (the first
/// is `q0`), `u[i]` held over [t_i, t_{i+1}] (saturated to [−1, 1] by the plant).
pub fn simulate_commands(
    m: &MachineModel,
    dt: f64,
    substeps: usize,
    q0: &Joint3,
    u: &[Joint3],
) -> Result<Vec<Joint3>, NonFiniteState> {
    let mut s = PlantState::at_rest(m, q0, &Vector3::zeros());
    let mut out = Vec::with_capacity(u.len());
    for (i, ui) in u.iter().enumerate() {
        out.push(s.q);
        if i + 1 == u.len() {
            break;
        }
        let inp = PlantInputs::new(*ui, Vector3::zeros());
        s = control_period(m, &s, &inp, dt, substeps, i as f64 * dt)?;
    }
    Ok(out)
}

/// Scale of the initial-pose unknowns, rad (about an encoder step).
const POSE_SCALE: f64 = 1e-3;
/// Bound of the initial-pose unknowns, rad.
const POSE_BOUND: f64 = 0.05;

/// Residuals q_sim − y of every pass, joint-interleaved; pass k starts at rest at
/// y_0 + `pose_offsets[k]`.
fn residuals(
    arm: &ArmParams,
    h: &HydraulicParams,
    pose_offsets: &[Joint3],
    opts: &IdentifyOptions,
    passes: &[PassData],
) -> Result<DVector<f64>, (usize, Option<NonFiniteState>)> {
    let m = MachineModel::new(arm, h).map_err(|_| (0, None))?;
    let n: usize = passes.iter().map(|p| p.q.len()).sum();
    let mut r = Vec::with_capacity(3 * n);
    for (k, p) in passes.iter().enumerate() {
        let q0 = p.q[0] + pose_offsets[k];
        let sim = simulate_commands(&m, opts.dt, opts.substeps, &q0, p.u)
            .map_err(|e| (k + 1, Some(e)))?;
        for (qs, y) in sim.iter().zip(p.q) {
            r.extend((qs - y).iter());
        }
    }
    Ok(DVector::from_vec(r))
}

fn rms_per_joint(r: &DVector<f64>) -> [f64; 3] {
    let n = (r.len() / 3).max(1) as f64;
    std::array::from_fn(|j| (r.iter().skip(j).step_by(3).map(|x| x * x).sum::<f64>() / n).sqrt())
}

/// Fits `opts.parameters` (module doc) starting from `base`; the other parameters
/// keep their base values.
pub fn identify(
    arm: &ArmParams,
    base: &HydraulicParams,
    passes: &[PassData],
    opts: &IdentifyOptions,
) -> Result<Identification, IdentifyError> {
    if !(opts.dt.is_finite() && opts.dt > 0.0 && opts.substeps >= 1) {
        return Err(IdentifyError::Settings {
            dt: opts.dt,
            substeps: opts.substeps,
        });
    }
    for (k, p) in passes.iter().enumerate() {
        if p.q.len() != p.u.len() {
            return Err(IdentifyError::Length {
                pass: k + 1,
                q: p.q.len(),
                u: p.u.len(),
            });
        }
    }
    let passes: Vec<PassData> = passes.iter().copied().filter(|p| p.q.len() >= 2).collect();
    if passes.is_empty() {
        return Err(IdentifyError::NoData);
    }
    MachineModel::new(arm, base).map_err(IdentifyError::Base)?;
    let params = &opts.parameters;
    let scale: Vec<f64> = params
        .iter()
        .map(|p| {
            let v = p.get(base);
            if v > 0.0 {
                v
            } else {
                p.typical()
            }
        })
        .collect();
    let bounds: Vec<(f64, f64)> = params
        .iter()
        .zip(&scale)
        .map(|(p, &s)| p.bounds(s))
        .collect();
    // Unknowns: the parameters (scaled), then the initial pose of each pass (the
    // first encoder reading is off by up to a quantisation step, and a hydraulic arm
    // keeps a position offset: without these 3 per pass the offsets bias the fit).
    let np = params.len();
    let to_params = |x: &DVector<f64>| {
        let mut h = base.clone();
        for (k, p) in params.iter().enumerate() {
            p.set(&mut h, x[k] * scale[k]);
        }
        h
    };
    let to_poses = |x: &DVector<f64>| -> Vec<Joint3> {
        (0..passes.len())
            .map(|k| Joint3::from_fn(|j, _| x[np + 3 * k + j] * POSE_SCALE))
            .collect()
    };
    let zero_poses = vec![Joint3::zeros(); passes.len()];
    let r0 = residuals(arm, base, &zero_poses, opts, &passes).map_err(|(pass, e)| match e {
        Some(source) => IdentifyError::Replay { pass, source },
        None => IdentifyError::Base(Vec::new()),
    })?;
    let x0 = DVector::from_iterator(
        np + 3 * passes.len(),
        params
            .iter()
            .zip(&scale)
            .map(|(p, s)| p.get(base) / s)
            .chain(std::iter::repeat_n(0.0, 3 * passes.len())),
    );
    let f = |x: &DVector<f64>| residuals(arm, &to_params(x), &to_poses(x), opts, &passes).ok();
    let project = |x: &mut DVector<f64>| {
        for k in 0..x.len() {
            let (lo, hi) = if k < np {
                (bounds[k].0 / scale[k], bounds[k].1 / scale[k])
            } else {
                (-POSE_BOUND / POSE_SCALE, POSE_BOUND / POSE_SCALE)
            };
            x[k] = x[k].clamp(lo, hi);
        }
    };
    let res = levenberg_marquardt(f, project, x0, &opts.lm)?;
    let n = res.residuals.len();
    let p = res.x.len();
    let sigma2 = res.residuals.norm_squared() / (n - p).max(1) as f64;
    let jtj = res.jacobian.transpose() * &res.jacobian;
    let cov = jtj
        .clone()
        .try_inverse()
        .unwrap_or_else(|| nalgebra::DMatrix::from_element(p, p, f64::INFINITY));
    let hydraulics = to_params(&res.x);
    let estimates = params
        .iter()
        .enumerate()
        .map(|(k, &parameter)| Estimate {
            parameter,
            initial: parameter.get(base),
            value: parameter.get(&hydraulics),
            ci95: 1.96 * (sigma2 * cov[(k, k)]).max(0.0).sqrt() * scale[k],
        })
        .collect();
    let rms = |r: &DVector<f64>| (r.norm_squared() / r.len().max(1) as f64).sqrt();
    Ok(Identification {
        estimates,
        hydraulics,
        rms_initial_rad: rms(&r0),
        rms_rad: rms(&res.residuals),
        rms_per_joint_rad: rms_per_joint(&res.residuals),
        samples: n / 3,
        iterations: res.iterations,
        converged: res.converged,
    })
}
