//! Sampled joint trajectories and the inverse-model interface **F**.
//!
//! A [`JointTrajectory`] holds joint positions, velocities and accelerations sampled
//! at a fixed period (100 Hz in iterdig). The trait [`InverseModel`] is the paper's
//! block *F*: a joint motion (q, q̇, q̈) in, free-motion valve commands in [-1, 1]
//! out. Control laws (DLC, the feedforward F·r) are written against this trait only,
//! so they can run with a user's own model of a real machine.

use nalgebra::Vector3;

/// Per-joint triple (boom, stick, bucket), SI units.
pub type Joint3 = Vector3<f64>;

/// Joint names in storage order.
pub const JOINT_NAMES: [&str; 3] = ["boom", "stick", "bucket"];

/// Joint positions (rad), velocities (rad/s) and accelerations (rad/s²) sampled
/// every `dt` seconds starting at t = 0.
#[derive(Clone, Debug, PartialEq)]
pub struct JointTrajectory {
    /// Sample period in seconds.
    pub dt: f64,
    /// Joint angles, rad.
    pub q: Vec<Joint3>,
    /// Joint velocities, rad/s.
    pub qd: Vec<Joint3>,
    /// Joint accelerations, rad/s².
    pub qdd: Vec<Joint3>,
}

impl JointTrajectory {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.q.len()
    }

    /// True when the trajectory holds no sample.
    pub fn is_empty(&self) -> bool {
        self.q.is_empty()
    }

    /// Time of sample `i` in seconds.
    pub fn time(&self, i: usize) -> f64 {
        i as f64 * self.dt
    }
}

/// The free-motion inverse model F: joint motion → normalised valve commands.
pub trait InverseModel: Sync {
    /// Valve commands (each in [-1, 1]) that drive the unloaded arm through the
    /// state (q, q̇, q̈) at steady hydraulic flow.
    fn valve_commands(&self, q: &Joint3, qd: &Joint3, qdd: &Joint3) -> Joint3;

    /// F applied sample by sample to a whole trajectory.
    fn valve_commands_along(&self, traj: &JointTrajectory) -> Vec<Joint3> {
        traj.q
            .iter()
            .zip(&traj.qd)
            .zip(&traj.qdd)
            .map(|((q, qd), qdd)| self.valve_commands(q, qd, qdd))
            .collect()
    }
}
