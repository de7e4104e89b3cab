//! Where the arm is at its force limit during a field run: the stall diagnosis of
//! docs/benchmark.md §6 (`cargo run --release -p iterdig-experiments --example stall`).
//!
//! A sample *stalls* when the stick valve is at −1 and the bucket tip moves slower than
//! [`STALL_TIP_SPEED`]. There the joint torque the cylinders must deliver to hold the arm
//! against gravity and the soil is, from (12) with q̇ ≈ 0 and q̈ ≈ 0,
//!
//! τ = g(q) − J(q)ᵀ·F_soil,
//!
//! J the tip Jacobian, F_soil the soil's force on the bucket. It is set against the
//! cylinders' torque limits at q (`Actuators::torque_limits`, the supply pressure on one
//! side and the tank on the other): τ/limit = 1 means that cylinder is at its force.

use crate::field::FieldRun;
use crate::setup::Context;
use iterdig_model::dynamics::gravity_torques;
use iterdig_model::kinematics::tip_jacobian;

/// Tip speed below which a sample with the stick valve at −1 stalls, m/s.
pub const STALL_TIP_SPEED: f64 = 0.02;

/// The stall samples of one pass: their share and the medians over them (`NaN` when
/// the pass has none).
#[derive(Clone, Debug, PartialEq)]
pub struct StallPass {
    /// Pass number (from 1).
    pub pass: usize,
    /// Share of the pass's samples that stall, 0–1.
    pub fraction: f64,
    /// Median tip position (x, z) over the stall samples, m.
    pub tip_m: [f64; 2],
    /// Median |F_soil| over the stall samples, N.
    pub soil_force_n: f64,
    /// Median τ/limit per joint (boom, stick, bucket) over the stall samples.
    pub torque_ratio: [f64; 3],
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The stall of every pass of `run`, dug on `ctx`'s machine.
pub fn stall_passes(ctx: &Context, run: &FieldRun) -> Vec<StallPass> {
    let m = &ctx.machine;
    run.logs
        .iter()
        .map(|log| {
            let n = log.u.len();
            let (mut xs, mut zs, mut fs) = (vec![], vec![], vec![]);
            let mut ratio = [vec![], vec![], vec![]];
            for i in 1..n {
                let v = (log.tip[i] - log.tip[i - 1]).norm() / log.dt;
                if log.u[i][1] > -1.0 || v >= STALL_TIP_SPEED {
                    continue;
                }
                let q = log.q[i];
                let f = log.soil_force[i];
                let tau = gravity_torques(&m.arm, &q) - tip_jacobian(&m.arm, &q).transpose() * f;
                let (pos, neg) = m.actuators.torque_limits(&q);
                for j in 0..3 {
                    let lim = if tau[j] >= 0.0 { pos[j] } else { neg[j] };
                    ratio[j].push(tau[j] / lim);
                }
                xs.push(log.tip[i].x);
                zs.push(log.tip[i].y);
                fs.push(f.norm());
            }
            StallPass {
                pass: log.pass,
                fraction: xs.len() as f64 / n.max(1) as f64,
                tip_m: [median(xs), median(zs)],
                soil_force_n: median(fs),
                torque_ratio: ratio.map(median),
            }
        })
        .collect()
}
