//! `lifted`: the replay's closed loop linearised as a lifted matrix, and the local
//! convergence of the PD-ILC's and the DLC's learning on it (docs/control.md, "Where
//! the ILC's gains stop converging" and "How close the DLC comes to one-pass learning").
//!
//! Around a feedforward u* the replay pass maps a feedforward deviation δu to a change
//! of the encoder readings δq = T·δu + o(δu). T (3N × 3N, joint-major) is identified
//! by finite differences on the simulator: column (j, i) is the change over the pass
//! when joint j's feedforward at sample i moves by ε, with the bounded feedback C, the
//! clamping at ±1 and the pass's recorded disturbance in the loop (a sample at a valve
//! stop gives a zero column: the stop absorbs the change; so does the last sample,
//! whose command acts after the pass's last reading). The encoders are ideal for
//! it (no quantisation, no noise): a difference of quantised readings is a count over
//! ε, not a slope. With the ILC's law, δu_{k+1} = Q(I − L·T)·δu_k
//! ([`iterdig_control::lifted::ilc_pass_matrix`]), so the learning converges near u*
//! iff ρ(Q(I − L·T)) < 1 (Bristow, Tharayil and Alleyne, "A survey of iterative
//! learning control", IEEE Control Systems Magazine, 2006). The DLC (8) learns from
//! the commands sent and F·y of the readings: δu_{k+1} = Q·A·(S − J·T)·δu_k with S the
//! lifted map to the commands sent and J the derivative of F·y
//! ([`iterdig_control::lifted::dlc_pass_matrix`]); it is 0 for an exact F and no
//! valve stop, the paper's one-pass learning (10).
//!
//! ρ < 1 is asymptotic convergence. σ̄ = ‖M‖₂ < 1, the largest singular value of the
//! pass-to-pass matrix M, is monotone convergence: every feedforward deviation shrinks
//! in the 2-norm at every pass (Bristow et al. 2006). With ρ < 1 ≤ σ̄ a deviation along
//! M's top right singular vector grows by σ̄ in one pass before the learning converges.

use crate::error::{ExperimentError, Result};
use crate::law::Law;
use crate::replay::{check_dataset, replay_controller, replay_pass};
use crate::setup::Context;
use iterdig_control::dlc::recorded_motion;
use iterdig_control::lifted::{
    dlc_pass_matrix, ilc_pass_matrix, largest_singular_triplet, spectral_radius_by_growth,
};
use iterdig_control::{Controller, ControllerKind, CtController, DlcSettings, IlcSettings};
use iterdig_io::Dataset;
use iterdig_model::signal::DiffSettings;
use iterdig_model::{InverseModel, Joint3, JOINT_NAMES};
use nalgebra::DMatrix;
use serde::Serialize;
use std::slice::from_ref;

/// Step of the finite differences, in command units (of the [-1, 1] range). The
/// closed loop is only piecewise smooth (valve stops, the orifices' switch of chamber
/// at a closed spool), so a large step straddles kinks: at 1e-4 T's entries were off
/// by up to 2.4e-3 on cut A. At 1e-6 T agrees with 1e-7 to round-off, and T·v predicts
/// the change of the readings under a whole-pass change h·v within 6e-5 of its largest
/// value (1.2e-5 at 1e-7; docs/control.md, python/tests/test_session.py).
pub const LIFT_EPS: f64 = 1e-6;

/// Power-iteration steps of the spectral radius of [`learning_convergence`].
pub const GROWTH_STEPS: usize = 600;

/// Power-method steps of the largest singular value of [`learning_convergence`] (each
/// a product with M and one with Mᵀ). On cut A the shipped ILC's and DLC's σ̄ agree
/// with 50 steps to 4 decimals, and the unfiltered DLC's (4.978) with numpy's SVD to
/// 5.4e-16 (python/tests/test_session.py).
pub const SINGULAR_STEPS: usize = 200;

/// The replay's closed loop of one pass, lifted around a feedforward (module doc):
/// what a feedforward change does to the encoder readings and to the commands sent.
#[derive(Clone, Debug)]
pub struct LiftedLoop {
    /// T: d(readings)/d(feedforward), 3N × 3N, joint-major.
    pub readings: DMatrix<f64>,
    /// S: d(commands sent)/d(feedforward) (the identity but for the feedback's answer
    /// and the valve stops), 3N × 3N.
    pub sent: DMatrix<f64>,
    /// The readings of the pass at the feedforward itself (ideal encoders), N samples:
    /// where the DLC's [`LiftedLaw::pass_matrix`] linearises F·y.
    pub q: Vec<Joint3>,
}

impl LiftedLoop {
    /// Per column of T (joint, sample; joint-major), whether it is all zero: the
    /// feedforward of a valve at its stop there, or of the last sample (whose command
    /// acts after the pass's last reading), which the readings do not feel.
    pub fn zero_columns(&self) -> Vec<bool> {
        let t = &self.readings;
        (0..t.ncols())
            .map(|c| t.column(c).iter().all(|&v| v == 0.0))
            .collect()
    }
}

/// The lifted plant T of replay pass `pass` (from 1) around the feedforward `u`
/// (one per sample of the reference), with ideal encoders (module doc).
pub fn lifted_plant(
    ctx: &Context,
    data: &Dataset,
    u: &[Joint3],
    pass: usize,
    eps: f64,
) -> Result<DMatrix<f64>> {
    Ok(lifted_loop(ctx, data, u, pass, eps)?.readings)
}

/// [`lifted_plant`] with the commands sent as well. Columns in parallel; the same
/// bits on any thread count.
pub fn lifted_loop(
    ctx: &Context,
    data: &Dataset,
    u: &[Joint3],
    pass: usize,
    eps: f64,
) -> Result<LiftedLoop> {
    check_dataset(ctx, data)?;
    check_step(eps)?;
    let n = ctx.reference.joints.len();
    if u.len() != n || pass == 0 {
        return Err(ExperimentError::Input(format!(
            "lifted_plant: u has {} samples (the reference {n}), pass {pass} (from 1)",
            u.len()
        )));
    }
    let mut cfg = ctx.cfg.clone();
    cfg.sensors.resolution = 0.0;
    cfg.sensors.noise_std = 0.0;
    let ideal = ctx.rebuilt(cfg, ctx.controllers.clone())?;
    let run = |u: Vec<Joint3>| -> Result<(Vec<Joint3>, Vec<Joint3>)> {
        let mut c = CtController::with_feedforward(&ideal.reference.joints, u, &ideal.cfg.feedback)
            .map_err(ExperimentError::input)?;
        let log = replay_pass(&ideal, &mut c as &mut dyn Controller, data, pass)
            .map_err(|e| ExperimentError::simulation("lifted plant", e))?;
        Ok((log.q_meas, log.u))
    };
    let (mut q0, u0) = run(u.to_vec())?;
    let columns: Vec<usize> = (0..3 * n).collect();
    let cols = crate::par::map(&columns, |&c| -> Result<(Vec<f64>, Vec<f64>)> {
        let (j, i) = (c / n, c % n);
        let mut v = u.to_vec();
        v[i][j] += eps;
        let (q, us) = run(v)?;
        Ok((
            difference_column(&q, &q0, n, eps),
            difference_column(&us, &u0, n, eps),
        ))
    });
    let (dq, du): (Vec<_>, Vec<_>) = cols
        .into_iter()
        .collect::<Result<Vec<_>>>()?
        .into_iter()
        .unzip();
    q0.truncate(n);
    Ok(LiftedLoop {
        readings: from_columns(dq),
        sent: from_columns(du),
        q: q0,
    })
}

/// A finite-difference step must be finite and > 0.
fn check_step(eps: f64) -> Result<()> {
    if eps.is_finite() && eps > 0.0 {
        Ok(())
    } else {
        Err(ExperimentError::Input(format!(
            "eps = {eps}: expected a finite step > 0"
        )))
    }
}

/// (a − b)/eps over the first `n` samples of two per-sample records, joint-major
/// (row j·N + i is joint j at sample i): one column of a lifted matrix.
fn difference_column(a: &[Joint3], b: &[Joint3], n: usize, eps: f64) -> Vec<f64> {
    (0..3 * n)
        .map(|r| (a[r % n][r / n] - b[r % n][r / n]) / eps)
        .collect()
}

/// The square matrix whose columns are `cols`, in order.
fn from_columns(cols: Vec<Vec<f64>>) -> DMatrix<f64> {
    let n = cols.len();
    DMatrix::from_iterator(n, n, cols.into_iter().flatten())
}

/// J: the lifted derivative of the DLC's F·y (the inverse model along the record
/// smoothed and differentiated by `diff`, [`recorded_motion`]) with respect to the
/// readings `q`, by finite differences of step `eps` rad; 3N × 3N, joint-major.
pub fn lifted_inverse(
    model: &dyn InverseModel,
    q: &[Joint3],
    dt: f64,
    diff: &DiffSettings,
    eps: f64,
) -> Result<DMatrix<f64>> {
    check_step(eps)?;
    let n = q.len();
    let fy = |q: &[Joint3]| model.inverse(&recorded_motion(q, dt, diff));
    let base = fy(q);
    let columns: Vec<usize> = (0..3 * n).collect();
    let cols = crate::par::map(&columns, |&c| {
        let mut v = q.to_vec();
        v[c % n][c / n] += eps;
        difference_column(&fy(&v), &base, n, eps)
    });
    Ok(from_columns(cols))
}

/// Step of [`lifted_inverse`]'s finite differences, rad: F·y is smooth in the readings
/// (a Savitzky–Golay fit, then the dynamic inverse), far from the quantisation step.
pub const INVERSE_EPS: f64 = 1e-7;

/// The local convergence of a learning law at several settings, around the context's
/// law's last feedforward on `data` ([`learning_convergence`]).
#[derive(Clone, Debug, Serialize)]
pub struct LearningConvergence {
    /// The pass linearised: the last one of the law's replay (M + repeat).
    pub pass: usize,
    /// Columns of T (joint, sample) that are all zero: that joint's valve is at a stop
    /// at that sample (or it is the last sample), so its feedforward changes nothing.
    pub zero_columns: usize,
    /// One per settings given, in that order.
    pub per_settings: Vec<PassMatrixGrowth>,
}

/// How a feedforward deviation grows under a law's pass-to-pass matrix M.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct PassMatrixGrowth {
    /// ρ(M), the growth per pass in the long run ([`spectral_radius_by_growth`]).
    pub spectral_radius: f64,
    /// σ̄ = ‖M‖₂, the most it can grow (2-norm) in one pass
    /// ([`largest_singular_triplet`]).
    pub max_singular_value: f64,
    /// Where the deviation that grows most (M's top right singular vector) is largest:
    /// its joint (`boom`, `stick`, `bucket`) …
    pub most_amplified_joint: &'static str,
    /// … and time in the pass, s.
    pub most_amplified_time_s: f64,
    /// Share (0–1) of what that deviation becomes (the top left singular vector's
    /// energy) on the samples of `at_stop`: the zero columns of T, the feedforward of a
    /// valve at its stop (or of the last sample), which the readings do not feel.
    pub amplified_share_at_stop: f64,
}

impl PassMatrixGrowth {
    /// ρ and σ̄ of M (3N × 3N, joint-major, sample period `dt`), where its most
    /// amplified deviation lies and how much of what it becomes falls on the samples
    /// marked in `at_stop` (one per row of M, e.g. [`LiftedLoop::zero_columns`]).
    pub fn of(m: &DMatrix<f64>, dt: f64, at_stop: &[bool]) -> Self {
        assert_eq!(at_stop.len(), m.nrows(), "one at_stop flag per row of M");
        let top = largest_singular_triplet(m, SINGULAR_STEPS);
        let n = (m.ncols() / 3).max(1);
        let at = if top.right.is_empty() {
            0
        } else {
            top.right.iamax()
        };
        PassMatrixGrowth {
            spectral_radius: spectral_radius_by_growth(m, GROWTH_STEPS),
            max_singular_value: top.value,
            most_amplified_joint: JOINT_NAMES[(at / n).min(2)],
            most_amplified_time_s: (at % n) as f64 * dt,
            amplified_share_at_stop: top
                .left
                .iter()
                .zip(at_stop)
                .filter(|(_, &stop)| stop)
                .map(|(x, _)| x * x)
                .sum(),
        }
    }
}

/// A pass-to-pass learning law whose settings [`learning_convergence`] can check: the
/// shipped PD-ILC ([`IlcSettings`]) and DLC ([`DlcSettings`]).
pub trait LiftedLaw {
    /// The law whose replay sets the operating point.
    const KIND: ControllerKind;
    /// The settings' own check at sample period `dt` (s), before any work.
    fn validate(&self, dt: f64) -> std::result::Result<(), iterdig_control::ControlError>;
    /// The law's pass-to-pass matrix on the lifted loop of its operating point.
    fn pass_matrix(&self, ctx: &Context, lifted: &LiftedLoop, dt: f64) -> Result<DMatrix<f64>>;
}

/// The PD-ILC: Q(I − L·T) ([`ilc_pass_matrix`]).
impl LiftedLaw for IlcSettings {
    const KIND: ControllerKind = ControllerKind::Ilc;
    fn validate(&self, dt: f64) -> std::result::Result<(), iterdig_control::ControlError> {
        IlcSettings::validate(self, dt)
    }
    fn pass_matrix(&self, _: &Context, lifted: &LiftedLoop, dt: f64) -> Result<DMatrix<f64>> {
        Ok(ilc_pass_matrix(&lifted.readings, self, dt))
    }
}

/// The DLC: Q·A·(S − J·T) ([`dlc_pass_matrix`]), with J from F·y lifted around the
/// pass's readings ([`lifted_inverse`], per settings: J depends on the smoothing). F is
/// the context's model machine, so a context with a wrong model
/// ([`Context::with_model`]) measures what the mismatch does to the DLC's learning.
impl LiftedLaw for DlcSettings {
    const KIND: ControllerKind = ControllerKind::Dlc;
    fn validate(&self, dt: f64) -> std::result::Result<(), iterdig_control::ControlError> {
        DlcSettings::validate(self, dt)
    }
    fn pass_matrix(&self, ctx: &Context, lifted: &LiftedLoop, dt: f64) -> Result<DMatrix<f64>> {
        let j = lifted_inverse(ctx.model.as_ref(), &lifted.q, dt, &self.diff(), INVERSE_EPS)?;
        Ok(dlc_pass_matrix(
            &lifted.sent,
            &j,
            &lifted.readings,
            self,
            dt,
        ))
    }
}

/// Replays `data` with the context's law of kind `S::KIND` (`repeat` repeated passes),
/// linearises the last pass around its final feedforward ([`lifted_loop`]) and gives ρ
/// and σ̄ of the law's pass-to-pass matrix ([`LiftedLaw::pass_matrix`]) for each of
/// `settings` on that one lifted loop. Every settings is checked before any work.
pub fn learning_convergence<S: LiftedLaw>(
    ctx: &Context,
    data: &Dataset,
    repeat: usize,
    settings: &[S],
) -> Result<LearningConvergence> {
    let dt = ctx.reference.joints.dt;
    for s in settings {
        s.validate(dt).map_err(ExperimentError::input)?;
    }
    let mut law = S::KIND.build(ctx)?;
    replay_controller(ctx, S::KIND.name(), law.as_mut(), data, repeat)?;
    let pass = data.passes.len() + repeat;
    let lifted = lifted_loop(ctx, data, law.feedforward(), pass, LIFT_EPS)?;
    let at_stop = lifted.zero_columns();
    let zero_columns = at_stop.iter().filter(|&&z| z).count();
    let per_settings = settings
        .iter()
        .map(|s| {
            let m = s.pass_matrix(ctx, &lifted, dt)?;
            Ok(PassMatrixGrowth::of(&m, dt, &at_stop))
        })
        .collect::<Result<_>>()?;
    Ok(LearningConvergence {
        pass,
        zero_columns,
        per_settings,
    })
}

/// The local convergence of one learning law with the context's settings ([`convergence`]).
#[derive(Clone, Debug, Serialize)]
pub struct LawConvergence {
    /// `ilc` or `dlc`.
    pub controller: String,
    /// The pass linearised: the last one of the law's replay (M + repeat).
    pub pass: usize,
    /// Columns of T (joint, sample) that are all zero (that valve at a stop there, or
    /// the last sample).
    pub zero_columns: usize,
    /// ρ of the law's pass-to-pass matrix.
    pub spectral_radius: f64,
    /// ρ < 1: the learning converges near the law's final feedforward.
    pub converges: bool,
    /// σ̄ = ‖M‖₂ of the law's pass-to-pass matrix: the most a feedforward deviation can
    /// grow (2-norm) from one pass to the next.
    pub max_singular_value: f64,
    /// σ̄ < 1: every deviation shrinks at every pass (monotone convergence); with ρ < 1
    /// and σ̄ ≥ 1 the learning converges, possibly after a transient growth.
    pub monotone: bool,
    /// Joint where the deviation that grows most is largest.
    pub most_amplified_joint: &'static str,
    /// Time in the pass where it is largest, s.
    pub most_amplified_time_s: f64,
    /// Share (0–1) of what it grows into that lies on the zero columns of T (feedforward
    /// samples at a valve stop, or the last sample), which the readings do not feel.
    pub amplified_share_at_stop: f64,
}

/// `iterdig convergence`: each law's local convergence on one dataset.
#[derive(Clone, Debug, Serialize)]
pub struct ConvergenceCheck {
    /// Cut name of the dataset.
    pub cut: String,
    /// Repeated passes of the replays that set the operating points.
    pub repeat: usize,
    /// One per law asked for, in that order.
    pub laws: Vec<LawConvergence>,
}

/// The context's ILC and/or DLC settings checked on `data` ([`learning_convergence`]);
/// `kinds` may hold `Ilc` and `Dlc` only: `ct` does not learn
/// and the VSO's observer is not a pass-to-pass law.
pub fn convergence(
    ctx: &Context,
    data: &Dataset,
    kinds: &[ControllerKind],
    repeat: usize,
) -> Result<ConvergenceCheck> {
    // Every law checked before any work.
    if let Some(other) = kinds
        .iter()
        .find(|k| !matches!(k, ControllerKind::Ilc | ControllerKind::Dlc))
    {
        return Err(ExperimentError::Input(format!(
            "convergence: {} has no pass-to-pass learning (expected ilc or dlc)",
            other.name()
        )));
    }
    let mut laws = Vec::with_capacity(kinds.len());
    for &kind in kinds {
        let r = match kind {
            ControllerKind::Ilc => {
                learning_convergence(ctx, data, repeat, from_ref(&ctx.controllers.ilc))?
            }
            ControllerKind::Dlc => {
                learning_convergence(ctx, data, repeat, from_ref(&ctx.controllers.dlc))?
            }
            _ => unreachable!("checked above"),
        };
        let g = r.per_settings[0];
        laws.push(LawConvergence {
            controller: kind.name().into(),
            pass: r.pass,
            zero_columns: r.zero_columns,
            spectral_radius: g.spectral_radius,
            converges: g.spectral_radius < 1.0,
            max_singular_value: g.max_singular_value,
            monotone: g.max_singular_value < 1.0,
            most_amplified_joint: g.most_amplified_joint,
            most_amplified_time_s: g.most_amplified_time_s,
            amplified_share_at_stop: g.amplified_share_at_stop,
        });
    }
    Ok(ConvergenceCheck {
        cut: data.name.clone(),
        repeat,
        laws,
    })
}
