//! Time integration of the hydraulic arm: rigid-body dynamics (12) driven by three
//! servo-valve-controlled cylinders.
//!
//! State (15 numbers): joint angles q and rates q̇, chamber pressures p_A, p_B and
//! spool positions x_v per joint. Its derivative:
//!
//! * spool: ẋ_v = (σ·u − x_v)/τ_v, u the servo input clamped to [−1, 1] in joint
//!   sense and σ = ±1 the cylinder's mounting sign (+u always drives q up);
//! * chambers: ṗ_A = β/V_A·(Q_A − A_A·ẋ), ṗ_B = β/V_B·(Q_B + A_B·ẋ), ẋ = (dl/dq)·q̇
//!   (valve flows and volumes in [`iterdig_model::actuator`]);
//! * arm: M(q)·q̈ = τ_cyl + τ_ext − v(q, q̇) − g(q), τ_cyl,j = F_j·dl_j/dq_j with
//!   F_j = p_A·A_A − p_B·A_B − F_f(ẋ) + F_stop.
//!
//! [`rk4_step`] is the classical fourth-order Runge–Kutta step; a control period is
//! `substeps` such steps with the servo input held (zero-order hold, as a 100 Hz
//! digital controller does). External torques that depend on the state (the soil on
//! the bucket) are evaluated at every stage ([`rk4_step_with`]): held over a substep
//! they were first order in h and did not converge at the shipped step (docs/model.md
//! §8).
//! The model is immutable ([`MachineModel`]); the state is a plain `Copy` struct;
//! nothing allocates.

use iterdig_model::dynamics::{mass_matrix_with, rnea_with, solve_spd, PoseGeometry};
use iterdig_model::{Joint3, MachineModel, JOINT_NAMES};
use nalgebra::Vector3;

/// Everything that changes in time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantState {
    /// Joint angles, rad.
    pub q: Joint3,
    /// Joint rates, rad/s.
    pub qd: Joint3,
    /// Cap-side chamber pressures, Pa.
    pub p_a: Joint3,
    /// Rod-side chamber pressures, Pa.
    pub p_b: Joint3,
    /// Spool positions, normalised.
    pub spool: Joint3,
}

impl PlantState {
    #[inline]
    fn axpy(&self, h: f64, d: &PlantState) -> PlantState {
        PlantState {
            q: self.q + h * d.q,
            qd: self.qd + h * d.qd,
            p_a: self.p_a + h * d.p_a,
            p_b: self.p_b + h * d.p_b,
            spool: self.spool + h * d.spool,
        }
    }

    /// Arm at rest at pose q, valves centred, chambers at the pressures that hold q
    /// against gravity and the constant external torques `tau_ext`.
    pub fn at_rest(machine: &MachineModel, q: &Joint3, tau_ext: &Joint3) -> Self {
        let hold = machine.hold_pressures(q, tau_ext);
        PlantState {
            q: *q,
            qd: Vector3::zeros(),
            p_a: Vector3::from_fn(|j, _| hold[j].0),
            p_b: Vector3::from_fn(|j, _| hold[j].1),
            spool: Vector3::zeros(),
        }
    }

    /// The first non-finite quantity, as (joint, quantity name).
    pub fn first_non_finite(&self) -> Option<(usize, &'static str)> {
        let fields: [(&Joint3, &'static str); 5] = [
            (&self.q, "joint angle"),
            (&self.qd, "joint rate"),
            (&self.p_a, "cap-side pressure"),
            (&self.p_b, "rod-side pressure"),
            (&self.spool, "spool position"),
        ];
        for (v, name) in fields {
            for j in 0..3 {
                if !v[j].is_finite() {
                    return Some((j, name));
                }
            }
        }
        None
    }
}

/// Inputs held over a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantInputs {
    /// Servo-valve inputs (controller output plus any injected disturbance), clamped
    /// to [−1, 1] by [`PlantInputs::new`].
    pub servo: Joint3,
    /// External joint torques (soil), N·m.
    pub tau_ext: Joint3,
}

impl PlantInputs {
    /// Inputs with the servo command saturated to the valve's [−1, 1] range.
    pub fn new(servo: Joint3, tau_ext: Joint3) -> Self {
        PlantInputs {
            servo: servo.map(|u| u.clamp(-1.0, 1.0)),
            tau_ext,
        }
    }
}

/// (sin, cos) of each joint angle: the only transcendental pose terms of the plant.
pub type JointTrig = [(f64, f64); 3];

/// (sin, cos) of each joint angle, directly.
#[inline]
pub fn joint_trig(q: &Joint3) -> JointTrig {
    [q[0].sin_cos(), q[1].sin_cos(), q[2].sin_cos()]
}

// Taylor coefficients 1/3!, 1/5!, 1/7! and 1/2!, 1/4!, 1/6!, 1/8!.
const S3: f64 = 1.0 / 6.0;
const S5: f64 = 1.0 / 120.0;
const S7: f64 = 1.0 / 5040.0;
const C2: f64 = 0.5;
const C4: f64 = 1.0 / 24.0;
const C6: f64 = 1.0 / 720.0;
const C8: f64 = 1.0 / 40320.0;

/// |Δq| (rad) up to which [`shifted_trig`] uses the Taylor series of sin Δq and cos Δq.
pub const SHIFT_TAYLOR_MAX: f64 = 1.0 / 32.0;

/// (sin, cos) of `q_new` from those of `q` (`base`) by the angle-addition formulas,
/// sin(q + Δ) = sin q·cos Δ + cos q·sin Δ, cos(q + Δ) = cos q·cos Δ − sin q·sin Δ with
/// Δ = q_new − q (exact in floating point for the nearby angles of the RK4 stages). For
/// |Δ| ≤ 1/32 rad sin Δ and cos Δ come from their Taylor series to Δ⁷ and Δ⁸ (truncation
/// below 3e-18 relative, i.e. round-off); larger shifts fall back to sin_cos.
#[inline]
pub fn shifted_trig(base: &JointTrig, q: &Joint3, q_new: &Joint3) -> JointTrig {
    let mut out = *base;
    for j in 0..3 {
        let d = q_new[j] - q[j];
        if d.abs() > SHIFT_TAYLOR_MAX {
            out[j] = q_new[j].sin_cos();
            continue;
        }
        let d2 = d * d;
        let sd = d - d * d2 * (S3 - d2 * (S5 - d2 * S7));
        // 1 − cos Δ, kept separate so that cos Δ is not rounded to 1 before use.
        let omc = d2 * (C2 - d2 * (C4 - d2 * (C6 - d2 * C8)));
        let (s, c) = base[j];
        out[j] = (s - s * omc + c * sd, c - c * omc - s * sd);
    }
    out
}

/// Time derivative of the plant state.
#[inline]
pub fn state_derivative(m: &MachineModel, s: &PlantState, inp: &PlantInputs) -> PlantState {
    state_derivative_trig(m, s, &joint_trig(&s.q), inp)
}

/// [`state_derivative`] with the joint trigonometry `trig` of `s.q` supplied.
#[inline]
pub fn state_derivative_trig(
    m: &MachineModel,
    s: &PlantState,
    trig: &JointTrig,
    inp: &PlantInputs,
) -> PlantState {
    let act = &m.actuators;
    let hy = &act.hydraulics;
    let mut tau = inp.tau_ext;
    let mut dp_a = Vector3::zeros();
    let mut dp_b = Vector3::zeros();
    let mut spool_target = Vector3::zeros();
    for j in 0..3 {
        let c = &act.cylinders[j];
        let (l, arm) = c.length_and_arm_trig(s.q[j], trig[j].0, trig[j].1);
        let xd = arm * s.qd[j];
        let (va, vb) = c.volumes(l);
        let (qa, qb) = c.valve_flows(s.spool[j], s.p_a[j], s.p_b[j], hy);
        dp_a[j] = hy.bulk_modulus / va * (qa - c.area_cap * xd);
        dp_b[j] = hy.bulk_modulus / vb * (qb + c.area_rod * xd);
        let force = s.p_a[j] * c.area_cap - s.p_b[j] * c.area_rod - c.friction(xd)
            + act.stop_force(j, l, xd);
        tau[j] += force * arm;
        spool_target[j] = c.command_sign() * inp.servo[j];
    }
    let geo = PoseGeometry::from_joint_trig(&m.arm, trig);
    let bias = rnea_with(&m.arm, &geo, &s.qd, &Vector3::zeros(), m.arm.gravity);
    let qdd = solve_spd(&mass_matrix_with(&m.arm, &geo), &(tau - bias));
    PlantState {
        q: s.qd,
        qd: qdd,
        p_a: dp_a,
        p_b: dp_b,
        spool: (spool_target - s.spool) / hy.valve_time_constant,
    }
}

/// One classical Runge–Kutta step of length h. The joint sines and cosines are
/// evaluated once, at the step's start; the three later stages, whose angles differ
/// by O(h·q̇), get theirs by [`shifted_trig`] (equal to direct evaluation to round-off).
#[inline]
pub fn rk4_step(m: &MachineModel, s: &PlantState, inp: &PlantInputs, h: f64) -> PlantState {
    rk4_step_with(m, s, inp, |_| inp.tau_ext, h)
}

/// [`rk4_step`] with external torques that depend on the state: `inp.tau_ext` at the
/// step's start (stage 1) and `tau_ext(s_k)` at each later stage's state s_k, so a stiff
/// state-dependent load (the soil on the bucket, `crate::pass::env_substep`) is
/// integrated to the method's order instead of being held over the step (docs/model.md
/// §8). The servo input is held over the step (the control period's zero-order hold).
#[inline]
pub fn rk4_step_with(
    m: &MachineModel,
    s: &PlantState,
    inp: &PlantInputs,
    mut tau_ext: impl FnMut(&PlantState) -> Joint3,
    h: f64,
) -> PlantState {
    let at = |tau| PlantInputs {
        servo: inp.servo,
        tau_ext: tau,
    };
    let t1 = joint_trig(&s.q);
    let k1 = state_derivative_trig(m, s, &t1, inp);
    let s2 = s.axpy(0.5 * h, &k1);
    let k2 = state_derivative_trig(m, &s2, &shifted_trig(&t1, &s.q, &s2.q), &at(tau_ext(&s2)));
    let s3 = s.axpy(0.5 * h, &k2);
    let k3 = state_derivative_trig(m, &s3, &shifted_trig(&t1, &s.q, &s3.q), &at(tau_ext(&s3)));
    let s4 = s.axpy(h, &k3);
    let k4 = state_derivative_trig(m, &s4, &shifted_trig(&t1, &s.q, &s4.q), &at(tau_ext(&s4)));
    PlantState {
        q: s.q + h / 6.0 * (k1.q + 2.0 * k2.q + 2.0 * k3.q + k4.q),
        qd: s.qd + h / 6.0 * (k1.qd + 2.0 * k2.qd + 2.0 * k3.qd + k4.qd),
        p_a: s.p_a + h / 6.0 * (k1.p_a + 2.0 * k2.p_a + 2.0 * k3.p_a + k4.p_a),
        p_b: s.p_b + h / 6.0 * (k1.p_b + 2.0 * k2.p_b + 2.0 * k3.p_b + k4.p_b),
        spool: s.spool + h / 6.0 * (k1.spool + 2.0 * k2.spool + 2.0 * k3.spool + k4.spool),
    }
}

/// The plant diverged.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("simulation diverged at t = {time:.3} s: {joint} {quantity} is not finite (integrator step {step:.2e} s too large for these parameters?)")]
pub struct NonFiniteState {
    /// Simulated time, s.
    pub time: f64,
    /// Joint name.
    pub joint: &'static str,
    /// Which state quantity.
    pub quantity: &'static str,
    /// Integrator step, s.
    pub step: f64,
}

/// Advances one control period `dt` in `substeps` RK4 steps with inputs held, and
/// checks the result is finite. `time` is the time at the start of the period.
pub fn control_period(
    m: &MachineModel,
    s: &PlantState,
    inp: &PlantInputs,
    dt: f64,
    substeps: usize,
    time: f64,
) -> Result<PlantState, NonFiniteState> {
    let h = dt / substeps as f64;
    let mut x = *s;
    for _ in 0..substeps {
        x = rk4_step(m, &x, inp, h);
    }
    check_finite(&x, time + dt, h)?;
    Ok(x)
}

/// Error naming the first non-finite quantity of `s`.
pub fn check_finite(s: &PlantState, time: f64, step: f64) -> Result<(), NonFiniteState> {
    match s.first_non_finite() {
        None => Ok(()),
        Some((j, quantity)) => Err(NonFiniteState {
            time,
            joint: JOINT_NAMES[j],
            quantity,
            step,
        }),
    }
}
