//! The VSO's model of the machine under model mismatch (issue 12).
//!
//! The observer (13)–(16) carries its own model of each joint, m·ÿ + d·ẏ = u + δ,
//! with d the identified valve gain (cmd per rad/s: steady joint speed ≈ u/d) and
//! τ = m/d the time constant of the speed (docs/control.md). When the controllers'
//! model machine differs from the plant (`--model-config`, a `--mismatch` point), F
//! comes from the model machine, and so must the VSO's m and d: the VSO believes the
//! same wrong machine as F does.
//!
//! The valve gain is identified on both machines by the one step test of the
//! benchmark's tuning ([`identify_valve_gain_of`]: a step of [`VALVE_GAIN_STEP`] on
//! each joint from the middle pose of the reference, the other joints on their
//! feedback, the plant's sensors), and the settings' observer of joint j is scaled by
//! ρ_j = d_j(model) / d_j(plant) ([`iterdig_control::VsoJointSettings::scaled`]):
//! d and m by ρ_j (τ kept), W by ρ_j, L1, L2 and γe kept, so the error poles stay
//! where the settings placed them (for the shipped, pole-placed sets this is
//! `VsoJointSettings::from_poles(ρ·m, ρ·d, p, γe)`).
//!
//! **Why the ratio, not the identified value.** The settings' d need not be this
//! simulation's step test: it may come from a real arm's step test, from another
//! step size, or from a hand tuning; the ratio carries only what the model file
//! changes and keeps the user's calibration. The test's own biases (the speed read
//! 0.3–0.6 s after the step, before the last of the transient has died; friction
//! and load in the pressure drop; the encoder's counts) are shared by the two
//! machines and cancel to first order in the ratio. And a model machine equal to
//! the plant gives the very same bits in both tests, ρ = 1 exactly, so the settings
//! are untouched bit for bit: no mismatch, no change. τ is kept because the step
//! test does not measure it (`iterdig tune` searches it); the poles and γe because
//! they are the tuning, not the machine.

use crate::error::{ExperimentError, Result};
use crate::setup::Context;
use iterdig_model::MachineModel;
use serde::{Deserialize, Serialize};

/// Step of the valve-gain identification, cmd (the tuning's and the VSO's model's).
pub const VALVE_GAIN_STEP: f64 = 0.1;

/// The VSO's valve gains as identified on the plant and on the controllers' model
/// machine, and the factors the settings' observers were scaled by.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct VsoModel {
    /// d identified on the plant, per joint (boom, stick, bucket), cmd·s/rad.
    pub d_plant: [f64; 3],
    /// d identified on the model machine, cmd·s/rad.
    pub d_model: [f64; 3],
    /// ρ = d_model / d_plant: the factor on the settings' m, d and W.
    pub scale: [f64; 3],
}

/// Identifies the valve gain on the plant of `ctx` and on `model` and returns the
/// scaling of the VSO's observers (module doc). Bad input when a gain is not a
/// finite positive number (a model machine whose joint does not move under the step).
pub fn identify_vso_model(ctx: &Context, model: &MachineModel) -> Result<VsoModel> {
    let d_plant = identify_valve_gain_of(ctx, &ctx.machine, VALVE_GAIN_STEP)?;
    let d_model = identify_valve_gain_of(ctx, model, VALVE_GAIN_STEP)?;
    let mut scale = [0.0; 3];
    for j in 0..3 {
        scale[j] = d_model[j] / d_plant[j];
        if !(scale[j].is_finite() && scale[j] > 0.0) {
            return Err(ExperimentError::Input(format!(
                "the VSO's valve gain of the {} identified on the model machine is {} (on the plant {}): expected a finite positive value, i.e. a joint that moves under a {VALVE_GAIN_STEP} step",
                iterdig_model::JOINT_NAMES[j],
                d_model[j],
                d_plant[j]
            )));
        }
    }
    Ok(VsoModel {
        d_plant,
        d_model,
        scale,
    })
}

/// Identifies d_j = u / q̇_ss of `machine`: open-loop step of `step` on joint j from
/// the middle pose of the reference of `ctx` (the other joints held by their
/// feedback; the sensors and substeps of `ctx`), the steady speed measured from the
/// encoder readings between 0.3 s and 0.6 s after the step.
pub fn identify_valve_gain_of(
    ctx: &Context,
    machine: &MachineModel,
    step: f64,
) -> Result<[f64; 3]> {
    use iterdig_control::CtController;
    use iterdig_model::{Joint3, JointTrajectory};
    let r = &ctx.reference;
    let mid = r.joints.len() / 2;
    let n = 100;
    let q0 = r.joints.q[mid];
    let traj = JointTrajectory {
        dt: r.joints.dt,
        q: vec![q0; n],
        qd: vec![Joint3::zeros(); n],
        qdd: vec![Joint3::zeros(); n],
    };
    let hold = iterdig_model::path::CutReference {
        joints: traj.clone(),
        tip: vec![r.tip[mid]; n],
        attack: vec![r.attack[mid]; n],
    };
    let sim = iterdig_sim::Simulator {
        machine,
        reference: &hold,
        substeps: ctx.cfg.simulation.substeps,
        sensors: ctx.cfg.sensors.clone(),
    };
    let mut d = [0.0; 3];
    for j in 0..3 {
        let mut fb = ctx.cfg.feedback.clone();
        fb.kp[j] = 0.0;
        fb.kd[j] = 0.0;
        let mut ctrl = CtController::with_feedforward(&traj, vec![Joint3::zeros(); n], &fb)
            .map_err(ExperimentError::input)?;
        let mut dist = vec![Joint3::zeros(); n];
        for v in dist.iter_mut().skip(10) {
            v[j] = step;
        }
        let log = sim
            .run_pass(&mut ctrl, 1, 7, Some(&dist), None)
            .map_err(|e| ExperimentError::simulation("valve-gain step test", e))?;
        let (a, b) = (40, 70);
        let speed = (log.q_meas[b][j] - log.q_meas[a][j]) / ((b - a) as f64 * r.joints.dt);
        d[j] = step / speed;
    }
    Ok(d)
}
