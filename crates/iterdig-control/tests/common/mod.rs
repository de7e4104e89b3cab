//! Test fixtures: a tiny linear "arm" (three identical independent joints) simulated
//! sample by sample, its exact inverse model, and a rest-to-rest reference.
#![allow(dead_code)]

use iterdig_control::{ControlError, Controller, PassRecord};
use iterdig_model::{InverseModel, Joint3, JointTrajectory};

pub const DT: f64 = 0.01;

/// Joint model m·q̈ + c·q̇ = v (v = valve command + disturbance).
#[derive(Clone, Copy, Debug)]
pub struct LinearModel {
    pub m: f64,
    pub c: f64,
}

impl InverseModel for LinearModel {
    fn steady_inverse(&self, _q: &Joint3, qd: &Joint3, qdd: &Joint3) -> Joint3 {
        qdd * self.m + qd * self.c
    }
}

/// Discrete plant: m·(y[i+1] − 2y[i] + y[i−1])/dt² + c·(y[i+1] − y[i−1])/(2dt) = v[i].
/// Its exact inverse is `LinearModel` evaluated with central differences.
#[derive(Clone, Debug)]
pub struct DiscretePlant {
    pub model: LinearModel,
    pub dt: f64,
    pub y_prev: Joint3,
    pub y: Joint3,
}

impl DiscretePlant {
    pub fn new(model: LinearModel, dt: f64, y0: Joint3) -> Self {
        Self {
            model,
            dt,
            y_prev: y0,
            y: y0,
        }
    }
    pub fn step(&mut self, v: &Joint3) {
        let a = self.model.m / (self.dt * self.dt);
        let b = self.model.c / (2.0 * self.dt);
        let next = (v + self.y * (2.0 * a) - self.y_prev * (a - b)) / (a + b);
        self.y_prev = self.y;
        self.y = next;
    }
}

/// Rest-to-rest reference (rest for the first `rest` samples), with q̇, q̈ the central
/// differences of q (so F·r is the exact inverse of the discrete plant).
pub fn reference(n: usize, rest: usize) -> JointTrajectory {
    let amp = Joint3::new(0.3, -0.2, 0.4);
    let q0 = Joint3::new(0.1, -0.5, 0.2);
    let span = (n - 2 * rest) as f64;
    let q: Vec<Joint3> = (0..n)
        .map(|i| {
            let s = ((i as f64 - rest as f64) / span).clamp(0.0, 1.0);
            q0 + amp * (0.5 - 0.5 * (std::f64::consts::PI * s).cos())
        })
        .collect();
    let mut qd = vec![Joint3::zeros(); n];
    let mut qdd = vec![Joint3::zeros(); n];
    for i in 1..n - 1 {
        qd[i] = (q[i + 1] - q[i - 1]) / (2.0 * DT);
        qdd[i] = (q[i + 1] - q[i] * 2.0 + q[i - 1]) / (DT * DT);
    }
    JointTrajectory { dt: DT, q, qd, qdd }
}

/// A disturbance that is zero for `rest` samples, then a smooth load of size `scale`.
pub fn disturbance(n: usize, rest: usize, scale: f64) -> Vec<Joint3> {
    (0..n)
        .map(|i| {
            if i < rest + 3 {
                Joint3::zeros()
            } else {
                let t = (i - rest - 3) as f64 * DT;
                Joint3::new(-0.2, 0.15, -0.1) * scale * (1.0 - (-t / 0.3).exp())
                    + Joint3::new(0.05, 0.0, 0.03) * scale * (3.0 * t).sin()
            }
        })
        .collect()
}

/// Run one pass of `ctrl` on a fresh plant under disturbance `d` (added to the
/// servo input after clamping); learn at the end. Returns the tracking errors.
pub fn run_pass(
    ctrl: &mut dyn Controller,
    model: LinearModel,
    r: &JointTrajectory,
    d: &[Joint3],
    pass: usize,
) -> Vec<Joint3> {
    let n = r.len();
    let mut plant = DiscretePlant::new(model, r.dt, r.q[0]);
    let mut q_meas = Vec::with_capacity(n);
    let mut u_sent = Vec::with_capacity(n);
    ctrl.begin_pass(pass);
    for i in 0..n {
        let y = plant.y;
        let u = ctrl.tick(i, &y);
        assert!(u.iter().all(|v| v.abs() <= 1.0));
        q_meas.push(y);
        u_sent.push(u);
        plant.step(&(u + d[i]));
    }
    let e = r.q.iter().zip(&q_meas).map(|(a, b)| a - b).collect();
    learn(ctrl, pass, r.dt, &q_meas, &u_sent).unwrap();
    e
}

pub fn max_abs(e: &[Joint3]) -> f64 {
    e.iter().map(|v| v.amax()).fold(0.0, f64::max)
}

pub fn rms(e: &[Joint3]) -> f64 {
    (e.iter().map(|v| v.norm_squared()).sum::<f64>() / e.len() as f64).sqrt()
}

/// The learning step of `ctrl` after pass `pass` (period `dt`), which measured
/// `q_meas` while sending `u_sent`.
pub fn learn(
    ctrl: &mut dyn Controller,
    pass: usize,
    dt: f64,
    q_meas: &[Joint3],
    u_sent: &[Joint3],
) -> Result<(), ControlError> {
    ctrl.end_pass(&PassRecord {
        pass,
        dt,
        q_meas,
        u_sent,
    })
}
