//! `lifted`: the replay's closed loop linearised as a lifted matrix, and the local
//! convergence of the PD-ILC's learning on it (docs/control.md, "Where the ILC's gains
//! stop converging").
//!
//! Around a feedforward u* the replay pass maps a feedforward deviation δu to a change
//! of the encoder readings δq = T·δu + o(δu). T (3N × 3N, joint-major) is identified
//! by finite differences on the simulator: column (j, i) is the change over the pass
//! when joint j's feedforward at sample i moves by ε, with the bounded feedback C, the
//! clamping at ±1 and the pass's recorded disturbance in the loop (a sample at a valve
//! stop gives a zero column: the stop absorbs the change). The encoders are ideal for
//! it (no quantisation, no noise): a difference of quantised readings is a count over
//! ε, not a slope. With the ILC's law, δu_{k+1} = Q(I − L·T)·δu_k
//! ([`iterdig_control::lifted::ilc_pass_matrix`]), so the learning converges near u*
//! iff ρ(Q(I − L·T)) < 1 (Bristow, Tharayil and Alleyne, "A survey of iterative
//! learning control", IEEE Control Systems Magazine, 2006).

use crate::error::{ExperimentError, Result};
use crate::law::Law;
use crate::replay::{check_dataset, replay_controller, replay_pass};
use crate::setup::Context;
use iterdig_control::lifted::{ilc_pass_matrix, spectral_radius_by_growth};
use iterdig_control::{Controller, ControllerKind, CtController, IlcSettings};
use iterdig_io::Dataset;
use iterdig_model::Joint3;
use nalgebra::DMatrix;
use serde::Serialize;

/// Step of the finite differences, in command units (of the [-1, 1] range). The
/// closed loop is only piecewise smooth (valve stops, the orifices' switch of chamber
/// at a closed spool), so a large step straddles kinks: at 1e-4 T's entries were off
/// by up to 2.4e-3 on cut A. At 1e-6 T agrees with 1e-7 to round-off, and T·v predicts
/// the change of the readings under a whole-pass change h·v within 6e-5 of its largest
/// value (1.2e-5 at 1e-7; docs/control.md, python/tests/test_session.py).
pub const LIFT_EPS: f64 = 1e-6;

/// Power-iteration steps of [`ilc_convergence`]'s spectral radius.
pub const GROWTH_STEPS: usize = 600;

/// The lifted plant T of replay pass `pass` (from 1) around the feedforward `u`
/// (one per sample of the reference), with ideal encoders (module doc). Columns in
/// parallel; the same bits on any thread count.
pub fn lifted_plant(
    ctx: &Context,
    data: &Dataset,
    u: &[Joint3],
    pass: usize,
    eps: f64,
) -> Result<DMatrix<f64>> {
    check_dataset(ctx, data)?;
    let n = ctx.reference.joints.len();
    if u.len() != n || pass == 0 || !(eps.is_finite() && eps > 0.0) {
        return Err(ExperimentError::Input(format!(
            "lifted_plant: u has {} samples (the reference {n}), pass {pass} (from 1), \
             eps {eps} (> 0)",
            u.len()
        )));
    }
    let mut cfg = ctx.cfg.clone();
    cfg.sensors.resolution = 0.0;
    cfg.sensors.noise_std = 0.0;
    let ideal = ctx.rebuilt(cfg, ctx.controllers.clone())?;
    let run = |u: Vec<Joint3>| -> Result<Vec<Joint3>> {
        let mut c = CtController::with_feedforward(&ideal.reference.joints, u, &ideal.cfg.feedback)
            .map_err(ExperimentError::input)?;
        let log = replay_pass(&ideal, &mut c as &mut dyn Controller, data, pass)
            .map_err(|e| ExperimentError::simulation("lifted plant", e))?;
        Ok(log.q_meas)
    };
    let base = run(u.to_vec())?;
    let columns: Vec<usize> = (0..3 * n).collect();
    let cols = crate::par::map(&columns, |&c| -> Result<Vec<f64>> {
        let (j, i) = (c / n, c % n);
        let mut v = u.to_vec();
        v[i][j] += eps;
        let q = run(v)?;
        Ok((0..3 * n)
            .map(|r| (q[r % n][r / n] - base[r % n][r / n]) / eps)
            .collect())
    });
    let mut t = DMatrix::zeros(3 * n, 3 * n);
    for (c, col) in cols.into_iter().enumerate() {
        for (r, v) in col?.into_iter().enumerate() {
            t[(r, c)] = v;
        }
    }
    Ok(t)
}

/// The local convergence of the ILC's learning at several settings, around the
/// shipped ILC's last feedforward on `data`.
#[derive(Clone, Debug, Serialize)]
pub struct IlcConvergence {
    /// The pass linearised: the last one of the shipped ILC's replay (M + repeat).
    pub pass: usize,
    /// Samples whose three columns of T are all zero (every valve at a stop).
    pub zero_columns: usize,
    /// Per settings given, ρ(Q(I − L·T)) ([`spectral_radius_by_growth`]).
    pub spectral_radius: Vec<f64>,
}

/// Replays `data` with the context's ILC (`repeat` repeated passes), linearises the
/// last pass around its final feedforward ([`lifted_plant`]) and gives ρ(Q(I − L·T))
/// for each of `settings` on that one T.
pub fn ilc_convergence(
    ctx: &Context,
    data: &Dataset,
    repeat: usize,
    settings: &[IlcSettings],
) -> Result<IlcConvergence> {
    let dt = ctx.reference.joints.dt;
    for s in settings {
        s.validate(dt).map_err(ExperimentError::input)?;
    }
    let mut ilc = ControllerKind::Ilc.build(ctx)?;
    replay_controller(ctx, "ilc", ilc.as_mut(), data, repeat)?;
    let pass = data.passes.len() + repeat;
    let t = lifted_plant(ctx, data, ilc.feedforward(), pass, LIFT_EPS)?;
    let zero_columns = (0..t.ncols())
        .filter(|&c| t.column(c).iter().all(|&v| v == 0.0))
        .count();
    let spectral_radius = settings
        .iter()
        .map(|s| spectral_radius_by_growth(&ilc_pass_matrix(&t, s, dt), GROWTH_STEPS))
        .collect();
    Ok(IlcConvergence {
        pass,
        zero_columns,
        spectral_radius,
    })
}
