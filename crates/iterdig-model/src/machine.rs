//! The whole machine model (arm + actuators) and the free-motion inverse model **F**.
//!
//! F maps a joint motion (q, q̇, q̈) to valve commands in four steps (issue #2, §7):
//! 1. torques from (12): τ = M(q)q̈ + v(q, q̇) + g(q) (by [`crate::dynamics::rnea`]);
//! 2. cylinder forces F_j = τ_j / (dl_j/dq_j), plus the friction the cylinder must
//!    overcome at ẋ_j = (dl_j/dq_j)·q̇_j;
//! 3. load pressures and flows: at steady flow Q_A = A_A·ẋ and Q_B = −A_B·ẋ through
//!    the two metering orifices, which fixes p_A and p_B as functions of the spool;
//! 4. the spool opening for which p_A·A_A − p_B·A_B equals the required force
//!    ([`crate::actuator::Cylinder::steady_spool`]), clamped to [−1, 1].
//!
//! It neglects the transient flows that compress the oil (V/β·ṗ) and the spool lag,
//! both small at excavation speeds; their effect on open-loop tracking is measured
//! by the tests (`tests/inverse_model.rs` in iterdig-sim).

use crate::actuator::Actuators;
use crate::dynamics::rnea;
use crate::kinematics::ArmModel;
use crate::params::{ArmParams, Checker, HydraulicParams, ParamIssue};
use crate::trajectory::{InverseModel, Joint3};
use nalgebra::Vector3;

/// Arm + hydraulic actuators: everything needed to simulate or invert the machine.
#[derive(Clone, Debug, PartialEq)]
pub struct MachineModel {
    /// Rigid-body and kinematic constants.
    pub arm: ArmModel,
    /// Cylinders, valves, supply.
    pub actuators: Actuators,
}

impl MachineModel {
    /// Validates the parameters and builds the model.
    pub fn new(arm: &ArmParams, hydraulics: &HydraulicParams) -> Result<Self, Vec<ParamIssue>> {
        let mut c = Checker::default();
        arm.validate(&mut c);
        hydraulics.validate(&mut c);
        if !c.issues.is_empty() {
            return Err(c.issues);
        }
        let arm_model = ArmModel::new(arm);
        let actuators = Actuators::new(hydraulics, &arm_model.q_min, &arm_model.q_max);
        Ok(MachineModel {
            arm: arm_model,
            actuators,
        })
    }

    /// Cylinder forces (N, along extension) that produce joint torques τ at pose q.
    pub fn cylinder_forces(&self, q: &Vector3<f64>, tau: &Vector3<f64>) -> Vector3<f64> {
        Vector3::from_fn(|j, _| tau[j] / self.actuators.cylinders[j].length_and_arm(q[j]).1)
    }

    /// Chamber pressures (p_A, p_B) per joint that hold pose q at rest against gravity
    /// plus extra joint torques `tau_ext` acting on the arm.
    pub fn hold_pressures(&self, q: &Vector3<f64>, tau_ext: &Vector3<f64>) -> [(f64, f64); 3] {
        let g = rnea(&self.arm, q, &Vector3::zeros(), &Vector3::zeros());
        let f = self.cylinder_forces(q, &(g - tau_ext));
        std::array::from_fn(|j| {
            self.actuators.cylinders[j].hold_pressures(f[j], &self.actuators.hydraulics)
        })
    }

    /// Lowest hydraulic natural frequency per joint (Hz) at pose q, each joint alone
    /// with the others locked: ω_j² = k_h,j·(dl_j/dq_j)² / M_jj(q).
    pub fn hydraulic_natural_frequencies(&self, q: &Vector3<f64>) -> Vector3<f64> {
        let m = crate::dynamics::mass_matrix(&self.arm, q);
        Vector3::from_fn(|j, _| {
            let c = &self.actuators.cylinders[j];
            let (l, arm) = c.length_and_arm(q[j]);
            let k = c.hydraulic_stiffness(l, self.actuators.hydraulics.bulk_modulus) * arm * arm;
            (k / m[(j, j)]).sqrt() / std::f64::consts::TAU
        })
    }
}

impl InverseModel for MachineModel {
    fn valve_commands(&self, q: &Joint3, qd: &Joint3, qdd: &Joint3) -> Joint3 {
        let tau = rnea(&self.arm, q, qd, qdd);
        Vector3::from_fn(|j, _| {
            let c = &self.actuators.cylinders[j];
            let (_, arm) = c.length_and_arm(q[j]);
            let xd = arm * qd[j];
            let force = tau[j] / arm + c.friction(xd);
            (c.command_sign() * c.steady_spool(xd, force, &self.actuators.hydraulics))
                .clamp(-1.0, 1.0)
        })
    }
}
