//! Passes of the arm along the reference under a controller: the 100 Hz loop of one
//! pass (encoders → controller → servo input (+ injected disturbance) → plant), with an
//! optional soil environment acting on the bucket tip, and the one multi-pass loop
//! ([`Simulator::run_passes`]) that every experiment runs its passes through.
//!
//! At every sample i the encoders read the arm, the controller returns u_i (what is
//! logged as u_actual), the servo receives clamp(u_i + d_i) where d is the replayed
//! disturbance of §IV-B (input d of Figs. 3–4, never shown to the controller), and the
//! plant advances one period. The soil force is evaluated at every RK4 stage of every
//! substep (held over a substep it was first order in the step and did not converge at
//! the shipped one, docs/model.md §8); its terrain is advanced once per period.
//!
//! A pass is bracketed by the controller's `begin_pass(k)` before its first tick and
//! its `end_pass` (the learning step, from the measured angles and the commands sent)
//! after its last, both in [`Simulator::run_pass`]: whoever runs a pass gets both.

use crate::plant::{
    check_finite, rk4_step, rk4_step_with, NonFiniteState, PlantInputs, PlantState,
};
use crate::sensors::Encoders;
use iterdig_control::{ControlError, Controller, PassRecord};
use iterdig_model::kinematics::{forward_kinematics, tip_jacobian, tip_jacobian_of, Point2};
use iterdig_model::path::CutReference;
use iterdig_model::{Joint3, MachineModel};
use nalgebra::{Matrix2x3, Vector2, Vector3};
use std::ops::ControlFlow;

/// Bucket kinematics handed to the soil.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToolKinematics {
    /// Bucket tip (cutting edge) position, m.
    pub tip: Point2,
    /// Tip velocity, m/s.
    pub tip_vel: Vector2<f64>,
    /// Attack angle θ3 = q1 + q2 + q3 (bucket link to horizontal), rad.
    pub attack: f64,
    /// Bucket joint position, m.
    pub bucket_joint: Point2,
    /// (sin, cos) of the attack angle.
    pub attack_sin_cos: (f64, f64),
    /// Tip Jacobian ∂tip/∂q at this pose (maps a tip force to joint torques, Jᵀ·F).
    pub jacobian: Matrix2x3<f64>,
}

impl ToolKinematics {
    /// Tool kinematics of the arm state (q, q̇), from one forward-kinematics pass.
    pub fn of(machine: &MachineModel, q: &Joint3, qd: &Joint3) -> Self {
        let fk = forward_kinematics(&machine.arm, q);
        let j = tip_jacobian_of(&fk);
        ToolKinematics {
            tip: fk.tip(),
            tip_vel: j * qd,
            attack: fk.theta[2],
            bucket_joint: fk.points[2],
            attack_sin_cos: fk.sin_cos[2],
            jacobian: j,
        }
    }

    /// Joint torques of a force on the tip at this pose, τ = Jᵀ·F.
    #[inline]
    pub fn torques(&self, force: &Vector2<f64>) -> Joint3 {
        self.jacobian.transpose() * force
    }
}

/// Something that pushes on the bucket: the soil, or nothing.
pub trait Environment {
    /// Force on the bucket tip in world axes, N. Pure: called at every RK4 stage.
    fn tool_force(&self, tool: &ToolKinematics) -> Vector2<f64>;
    /// Advances the environment state (terrain removal, fill, inclusions) by one
    /// control period after the arm moved.
    fn advance(&mut self, tool: &ToolKinematics, dt: f64);
    /// Updates fast contact states (e.g. the mobilisation of the soil resistance) after
    /// each integrator substep of length `h`; the default does nothing.
    fn substep(&mut self, _tool: &ToolKinematics, _h: f64) {}
}

/// Joint torques of a tip force: τ = Jᵀ·F.
#[inline]
pub fn tip_force_torques(machine: &MachineModel, q: &Joint3, force: &Vector2<f64>) -> Joint3 {
    tip_jacobian(&machine.arm, q).transpose() * force
}

/// One RK4 substep of length `h` in contact with `env`: the force at the substep's
/// start, `force` = `env.tool_force(tool)` (the caller passes it because it often has it
/// already: the logged force of a sample is that of its first substep), and at each
/// later stage the force at that stage's pose and velocity (Jᵀ·F, [`rk4_step_with`]),
/// then the environment's fast update at the new pose. Returns the new state and its
/// tool kinematics (those of the next substep's start).
#[inline]
pub fn env_substep(
    machine: &MachineModel,
    state: &PlantState,
    tool: &ToolKinematics,
    force: &Vector2<f64>,
    env: &mut dyn Environment,
    servo: Joint3,
    h: f64,
) -> (PlantState, ToolKinematics) {
    let inputs = PlantInputs::new(servo, tool.torques(force));
    let next = rk4_step_with(
        machine,
        state,
        &inputs,
        |s| {
            let t = ToolKinematics::of(machine, &s.q, &s.qd);
            t.torques(&env.tool_force(&t))
        },
        h,
    );
    let next_tool = ToolKinematics::of(machine, &next.q, &next.qd);
    env.substep(&next_tool, h);
    (next, next_tool)
}

/// Everything recorded during a simulated pass, one entry per control sample: the true
/// state, the encoder readings, the commands, the tip and the soil force. (A pass of a
/// field-log file, the measured channels only, is `iterdig_io::PassLog`;
/// `iterdig_experiments::field::field_log` converts.)
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SimulatedPass {
    /// Pass number (from 1).
    pub pass: usize,
    /// Sample period, s.
    pub dt: f64,
    /// True joint angles, rad.
    pub q: Vec<Joint3>,
    /// True joint rates, rad/s.
    pub qd: Vec<Joint3>,
    /// Encoder readings, rad.
    pub q_meas: Vec<Joint3>,
    /// Commands the controller sent (u_actual), normalised.
    pub u: Vec<Joint3>,
    /// True bucket-tip positions, m.
    pub tip: Vec<Point2>,
    /// Soil force on the tip, N.
    pub soil_force: Vec<Vector2<f64>>,
}

/// Share of a pass's samples (0–1) at which valves were at a stop of their range.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct ClampedFraction {
    /// Samples with at least one valve command at ±1.
    pub any: f64,
    /// Per valve (boom, stick, bucket): samples with that command at ±1.
    pub per_valve: [f64; 3],
}

impl SimulatedPass {
    /// Fraction of the samples at which the sent command `u` of some valve was at
    /// ±1 (`clamp_command` returns exactly ±1 there), and per valve. A saturated
    /// valve is where a controller has run out of authority: whatever it learns
    /// beyond the stop is not sent (docs/benchmark.md §6). Zero for an empty log.
    pub fn clamped_fraction(&self) -> ClampedFraction {
        let n = self.u.len();
        if n == 0 {
            return ClampedFraction::default();
        }
        let at_stop = |v: f64| v.abs() >= 1.0;
        let mut any = 0usize;
        let mut per = [0usize; 3];
        for u in &self.u {
            let mut hit = false;
            for (j, c) in per.iter_mut().enumerate() {
                if at_stop(u[j]) {
                    *c += 1;
                    hit = true;
                }
            }
            any += usize::from(hit);
        }
        let f = |c: usize| c as f64 / n as f64;
        ClampedFraction {
            any: f(any),
            per_valve: [f(per[0]), f(per[1]), f(per[2])],
        }
    }
}

/// Why a pass could not be simulated.
#[derive(Debug, thiserror::Error)]
pub enum PassError {
    /// Divergence of the plant.
    #[error("pass {pass}: {source}")]
    NonFinite {
        /// Pass number.
        pass: usize,
        /// Where it diverged.
        source: NonFiniteState,
    },
    /// The controller's learning step after the pass failed.
    #[error("pass {pass}: learning: {source}")]
    Learning {
        /// Pass number.
        pass: usize,
        /// What the controller reported.
        source: ControlError,
    },
    /// The disturbance does not match the reference.
    #[error(
        "pass {pass}: the disturbance has {found} samples but the reference path has {expected}"
    )]
    DisturbanceLength {
        /// Pass number.
        pass: usize,
        /// Samples in the disturbance.
        found: usize,
        /// Samples in the reference.
        expected: usize,
    },
}

/// Plant + sensors + reference: runs passes.
pub struct Simulator<'a> {
    /// The machine.
    pub machine: &'a MachineModel,
    /// The reference pass.
    pub reference: &'a CutReference,
    /// RK4 substeps per control period.
    pub substeps: usize,
    /// Encoder settings.
    pub sensors: crate::config::SensorConfig,
}

/// What one pass of a multi-pass run is given: the encoders' noise stream, the
/// disturbance injected at the servo input (one vector per sample) and the environment.
pub struct PassInputs<'e> {
    /// Noise stream of the encoders (with the sensor seed).
    pub noise_stream: u64,
    /// Servo-input disturbance d, if any.
    pub disturbance: Option<&'e [Joint3]>,
    /// What pushes on the bucket, if anything (free air: `None`).
    pub environment: Option<&'e mut dyn Environment>,
}

/// The parts of a multi-pass run that differ between experiments (replay, field,
/// free air, injection, trench): what each pass gets, and what is kept after it.
pub trait PassPlan {
    /// Inputs of pass `pass` (from 1).
    fn inputs(&mut self, pass: usize) -> PassInputs<'_>;
    /// Pass `log.pass` has run and the controller has learned from it: keep what is
    /// needed (metrics, terrain, the log), and `Break` to stop before the next pass.
    fn after_pass(&mut self, log: SimulatedPass) -> ControlFlow<()>;
}

impl<'a> Simulator<'a> {
    /// The simulator of a machine file: its substeps and encoders, with `machine` (its
    /// model, or a perturbed one) following `reference`.
    pub fn of_config(
        machine: &'a MachineModel,
        reference: &'a CutReference,
        cfg: &crate::MachineConfig,
    ) -> Self {
        Self {
            machine,
            reference,
            substeps: cfg.simulation.substeps,
            sensors: cfg.sensors.clone(),
        }
    }

    /// The multi-pass loop: passes 1..=`passes` of `controller`, each with the inputs
    /// `plan` gives ([`PassPlan::inputs`]), run by [`Simulator::run_pass`] (which
    /// begins the pass and ends it with the learning step), then handed to
    /// [`PassPlan::after_pass`], which may stop the run early. Returns the number of
    /// passes run.
    pub fn run_passes(
        &self,
        controller: &mut dyn Controller,
        passes: usize,
        plan: &mut dyn PassPlan,
    ) -> Result<usize, PassError> {
        for pass in 1..=passes {
            let inputs = plan.inputs(pass);
            let log = self.run_pass(
                controller,
                pass,
                inputs.noise_stream,
                inputs.disturbance,
                inputs.environment,
            )?;
            if plan.after_pass(log).is_break() {
                return Ok(pass);
            }
        }
        Ok(passes)
    }

    /// Runs pass `pass` with the controller, an optional replayed servo disturbance
    /// (one vector per sample) and an optional environment: `begin_pass(pass)`, one
    /// tick per sample of the reference, then the learning step `end_pass` from the
    /// measured angles and the commands sent. The encoders' noise stream depends on
    /// (sensor seed, `noise_stream`).
    pub fn run_pass(
        &self,
        controller: &mut dyn Controller,
        pass: usize,
        noise_stream: u64,
        disturbance: Option<&[Joint3]>,
        mut env: Option<&mut dyn Environment>,
    ) -> Result<SimulatedPass, PassError> {
        let r = &self.reference.joints;
        let n = r.len();
        if let Some(d) = disturbance {
            if d.len() != n {
                return Err(PassError::DisturbanceLength {
                    pass,
                    found: d.len(),
                    expected: n,
                });
            }
        }
        let m = self.machine;
        let dt = r.dt;
        let mut encoders = Encoders::new(&self.sensors, noise_stream);
        let tool0 = ToolKinematics::of(m, &r.q[0], &Vector3::zeros());
        let f0 = env
            .as_ref()
            .map_or(Vector2::zeros(), |e| e.tool_force(&tool0));
        let mut state = PlantState::at_rest(m, &r.q[0], &tip_force_torques(m, &r.q[0], &f0));
        let mut log = SimulatedPass {
            pass,
            dt,
            q: Vec::with_capacity(n),
            qd: Vec::with_capacity(n),
            q_meas: Vec::with_capacity(n),
            u: Vec::with_capacity(n),
            tip: Vec::with_capacity(n),
            soil_force: Vec::with_capacity(n),
        };
        controller.begin_pass(pass);
        for i in 0..n {
            let y = encoders.measure(&state.q);
            let u = controller.tick(i, &y);
            let tool = ToolKinematics::of(m, &state.q, &state.qd);
            let force = env
                .as_ref()
                .map_or(Vector2::zeros(), |e| e.tool_force(&tool));
            log.q.push(state.q);
            log.qd.push(state.qd);
            log.q_meas.push(y);
            log.u.push(u);
            log.tip.push(tool.tip);
            log.soil_force.push(force);
            if i + 1 == n {
                break;
            }
            let servo = u + disturbance.map_or(Vector3::zeros(), |d| d[i]);
            state = self
                .period(
                    &state,
                    tool,
                    force,
                    servo,
                    env.as_deref_mut(),
                    i as f64 * dt,
                )
                .map_err(|source| PassError::NonFinite { pass, source })?;
        }
        controller
            .end_pass(&PassRecord {
                pass,
                dt,
                q_meas: &log.q_meas,
                u_sent: &log.u,
            })
            .map_err(|source| PassError::Learning { pass, source })?;
        Ok(log)
    }

    /// One control period from `state` (time `time`) with the servo input held at
    /// `servo`: RK4 substeps; with an environment, its force as Jᵀ·F at every RK4
    /// stage ([`env_substep`]; `force` for the first stage of the first substep: the one
    /// logged for this sample, same tool and environment state since `tool_force` is
    /// pure), its fast update after each substep, and its once-per-period advance at
    /// the end.
    fn period<'e>(
        &self,
        state: &PlantState,
        tool: ToolKinematics,
        force: Vector2<f64>,
        servo: Joint3,
        mut env: Option<&mut (dyn Environment + 'e)>,
        time: f64,
    ) -> Result<PlantState, NonFiniteState> {
        let m = self.machine;
        let dt = self.reference.joints.dt;
        let h = dt / self.substeps as f64;
        let (mut state, mut tool, mut f) = (*state, tool, force);
        for k in 0..self.substeps {
            match env.as_deref_mut() {
                // Free air: no external torque, no tool kinematics to update.
                None => state = rk4_step(m, &state, &PlantInputs::new(servo, Vector3::zeros()), h),
                // The tool kinematics after a substep are those at the start of the
                // next one: one forward-kinematics pass per substep.
                Some(e) => {
                    if k > 0 {
                        f = e.tool_force(&tool);
                    }
                    (state, tool) = env_substep(m, &state, &tool, &f, e, servo, h);
                }
            }
        }
        check_finite(&state, time + dt, h)?;
        if let Some(e) = env {
            e.advance(&tool, dt);
        }
        Ok(state)
    }
}
