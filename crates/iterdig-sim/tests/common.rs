//! Shared fixtures of the simulator tests.
#![allow(dead_code)]

use iterdig_control::{ControlError, Controller, PassRecord};
use iterdig_model::path::CutReference;
use iterdig_model::{Joint3, JointTrajectory};
use iterdig_sim::config::SensorConfig;

/// Pure open-loop commands: tick i returns u[i] (the last one past the end).
pub struct OpenLoop {
    pub u: Vec<Joint3>,
}

impl Controller for OpenLoop {
    fn name(&self) -> &'static str {
        "open-loop"
    }
    fn begin_pass(&mut self, _pass: usize) {}
    fn tick(&mut self, i: usize, _q: &Joint3) -> Joint3 {
        self.u[i.min(self.u.len() - 1)]
    }
    fn end_pass(&mut self, _rec: &PassRecord) -> Result<(), ControlError> {
        Ok(())
    }
    fn feedforward(&self) -> &[Joint3] {
        &self.u
    }
}

/// Encoders without quantisation or noise.
pub fn ideal_sensors() -> SensorConfig {
    SensorConfig {
        resolution: 0.0,
        noise_std: 0.0,
        seed: 0,
    }
}

/// A reference that holds pose q0 for n samples at 100 Hz.
pub fn hold_reference(
    q0: Joint3,
    tip: iterdig_model::kinematics::Point2,
    n: usize,
) -> CutReference {
    CutReference {
        joints: JointTrajectory {
            dt: 0.01,
            q: vec![q0; n],
            qd: vec![Joint3::zeros(); n],
            qdd: vec![Joint3::zeros(); n],
        },
        tip: vec![tip; n],
        attack: vec![q0.sum(); n],
    }
}

/// Root mean square and maximum of the distances between two tip sequences, m. The
/// RMS sums the squared distances as they are (not squares of rounded distances): the
/// time-aligned metric of Fig. 8 (`iterdig_experiments::metrics::rms_tip_error`), to
/// the bit; the maximum is the largest `norm()` (which is √`norm_squared()`).
pub fn tip_error(a: &[nalgebra::Vector2<f64>], b: &[nalgebra::Vector2<f64>]) -> (f64, f64) {
    assert_eq!(a.len(), b.len());
    let mut se = 0.0;
    let mut mx: f64 = 0.0;
    for (x, y) in a.iter().zip(b) {
        let d2 = (x - y).norm_squared();
        se += d2;
        mx = mx.max(d2.sqrt());
    }
    ((se / a.len() as f64).sqrt(), mx)
}
