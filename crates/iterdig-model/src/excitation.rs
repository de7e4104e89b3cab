//! The free-air EXCITATION path used to identify a machine file from a log
//! (`iterdig field --soil none --path excitation`, then `iterdig identify`).
//!
//! Each joint follows a multisine about a centre pose q_c, faded in and out:
//!
//! q_j(t) = q_c,j + w(t)·Σ_k a_j·sin(2π f_jk (t − T_r) + φ_k),   a_j = A_j / n,
//!
//! * the n lines f_jk of joint j are distinct from those of the other joints (the 3n
//!   lines of a log-spaced grid between `f_min_hz` and `f_max_hz`, rounded to
//!   multiples of 1/(T − 2T_r), are dealt to the joints in turn), so over the window
//!   the three joints are uncorrelated and every parameter sees its own joint's
//!   motion;
//! * Schroeder phases φ_k = −π·k(k + 1)/n (a low crest factor: Schroeder, "Synthesis of
//!   low-peak-factor signals and binary sequences with low autocorrelation", IEEE
//!   Trans. Inf. Theory, 1970);
//! * w(t) is the quintic smoothstep S over the ramps [0, T_r] and [T − T_r, T], 1 in
//!   between, so the arm starts and ends at rest with zero acceleration at q_c;
//! * A_j starts at `amplitude_fraction` of joint j's half range (|q − q_c| ≤ A_j keeps
//!   the joint inside its limits by construction), and is then scaled down until the
//!   free-motion commands F·r of the given machine stay within `max_command` (the
//!   valve range left to feedback). Velocities and accelerations are analytic.
//!
//! On a real arm: lift the bucket clear of the ground and of the machine, check that
//! the centre pose ± the amplitudes printed by `iterdig inspect`/the run stay inside
//! the mechanical stops with margin, start with a small `amplitude_fraction`, and keep
//! a hand on the stop (docs/identify.md).

use crate::kinematics::forward_kinematics;
use crate::path::CutReference;
use crate::trajectory::{InverseModel, Joint3, JointTrajectory, JOINT_NAMES};
use crate::MachineModel;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

/// Settings of the excitation path.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Deserialize, Serialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct ExcitationParams {
    /// Total duration T, s.
    pub duration: f64,
    /// Fade-in and fade-out time T_r, s.
    pub ramp: f64,
    /// Lowest line, Hz.
    pub f_min_hz: f64,
    /// Highest line, Hz.
    pub f_max_hz: f64,
    /// Lines per joint n.
    pub lines: usize,
    /// Initial amplitude bound A_j as a fraction of the joint's half range (0, 0.9].
    pub amplitude_fraction: f64,
    /// Largest |F·r| allowed per joint, (0, 1].
    pub max_command: f64,
    /// Centre pose in degrees; `None` = the middle of each joint's range.
    pub center_deg: Option<[f64; 3]>,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
}

impl Default for ExcitationParams {
    fn default() -> Self {
        ExcitationParams {
            duration: 40.0,
            ramp: 2.0,
            f_min_hz: 0.1,
            f_max_hz: 2.0,
            lines: 6,
            amplitude_fraction: 0.3,
            max_command: 0.6,
            center_deg: None,
            sample_rate_hz: 100.0,
        }
    }
}

/// An excitation that cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ExcitationError {
    /// A setting is out of range.
    #[error("excitation setting `{key}` = {value}: expected {expected}")]
    Setting {
        /// Setting name.
        key: &'static str,
        /// Offending value.
        value: String,
        /// Expected range.
        expected: &'static str,
    },
    /// The centre pose is outside the joint range.
    #[error("excitation centre of the {joint} joint, {value_deg} deg, is outside its range [{min_deg}, {max_deg}] deg")]
    Center {
        /// Joint name.
        joint: &'static str,
        /// Centre, degrees.
        value_deg: f64,
        /// Lower limit, degrees.
        min_deg: f64,
        /// Upper limit, degrees.
        max_deg: f64,
    },
    /// F·r cannot be brought within the valve range.
    #[error("excitation: the {joint} command F·r stays at {peak:.2} > max_command {max:.2} after scaling the amplitude down")]
    Valve {
        /// Joint name.
        joint: &'static str,
        /// Peak |F·r|.
        peak: f64,
        /// Allowed peak.
        max: f64,
    },
}

/// The lines and amplitudes of a built excitation (for reports and docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Multisine {
    /// Centre pose, rad.
    pub center: Joint3,
    /// Amplitude bound A_j per joint, rad.
    pub amplitude: Joint3,
    /// Line frequencies per joint, Hz.
    pub freqs: [Vec<f64>; 3],
    /// Fade time, s.
    pub ramp: f64,
    /// Duration, s.
    pub duration: f64,
}

impl Multisine {
    /// (q, q̇, q̈) of joint j at time t (analytic).
    pub fn eval(&self, j: usize, t: f64) -> (f64, f64, f64) {
        let n = self.freqs[j].len();
        let a = self.amplitude[j] / n as f64;
        let (mut s, mut sd, mut sdd) = (0.0, 0.0, 0.0);
        for (k, &f) in self.freqs[j].iter().enumerate() {
            let w = TAU * f;
            let ph = w * (t - self.ramp) + schroeder_phase(k, n);
            let (sn, cs) = ph.sin_cos();
            s += a * sn;
            sd += a * w * cs;
            sdd -= a * w * w * sn;
        }
        let (w, wd, wdd) = window(t, self.ramp, self.duration);
        (
            self.center[j] + w * s,
            wd * s + w * sd,
            wdd * s + 2.0 * wd * sd + w * sdd,
        )
    }

    /// The trajectory sampled every `dt` from 0 to the duration.
    pub fn sample(&self, dt: f64) -> JointTrajectory {
        let n = (self.duration / dt).round() as usize + 1;
        let mut tr = JointTrajectory {
            dt,
            q: Vec::with_capacity(n),
            qd: Vec::with_capacity(n),
            qdd: Vec::with_capacity(n),
        };
        for i in 0..n {
            let t = i as f64 * dt;
            let v: [(f64, f64, f64); 3] = std::array::from_fn(|j| self.eval(j, t));
            tr.q.push(Joint3::new(v[0].0, v[1].0, v[2].0));
            tr.qd.push(Joint3::new(v[0].1, v[1].1, v[2].1));
            tr.qdd.push(Joint3::new(v[0].2, v[1].2, v[2].2));
        }
        tr
    }
}

fn schroeder_phase(k: usize, n: usize) -> f64 {
    -PI * (k * (k + 1)) as f64 / n as f64
}

/// Quintic smoothstep fade window and its first two derivatives.
fn window(t: f64, ramp: f64, duration: f64) -> (f64, f64, f64) {
    let s = |x: f64| {
        let x = x.clamp(0.0, 1.0);
        (
            x * x * x * (10.0 - 15.0 * x + 6.0 * x * x),
            30.0 * x * x * (1.0 - x) * (1.0 - x),
            60.0 * x * (1.0 - x) * (1.0 - 2.0 * x),
        )
    };
    if t < ramp {
        let (w, d, dd) = s(t / ramp);
        (w, d / ramp, dd / (ramp * ramp))
    } else if t > duration - ramp {
        let (w, d, dd) = s((duration - t) / ramp);
        (w, -d / ramp, dd / (ramp * ramp))
    } else {
        (1.0, 0.0, 0.0)
    }
}

/// Longest excitation, s (10 minutes: 60 000 samples at 100 Hz; a real arm's
/// hydraulics warm up and drift on longer runs, so split them).
pub const MAX_DURATION_S: f64 = 600.0;

/// Checks every setting against its range (what [`excitation_reference`] refuses).
pub fn check(p: &ExcitationParams) -> Result<(), ExcitationError> {
    let bad = |key, value: f64, expected| {
        Err(ExcitationError::Setting {
            key,
            value: value.to_string(),
            expected,
        })
    };
    if !(p.sample_rate_hz.is_finite() && p.sample_rate_hz > 0.0) {
        return bad("sample_rate_hz", p.sample_rate_hz, "> 0 Hz");
    }
    if !(p.ramp.is_finite() && p.ramp > 0.0) {
        return bad("ramp", p.ramp, "> 0 s");
    }
    if !(p.duration.is_finite() && p.duration > 2.0 * p.ramp + 1.0) {
        return bad("duration", p.duration, "> 2·ramp + 1 s");
    }
    if p.duration > MAX_DURATION_S {
        return bad("duration", p.duration, "at most 600 s (split longer runs)");
    }
    let nyquist = 0.5 * p.sample_rate_hz;
    if !(p.f_min_hz.is_finite() && p.f_min_hz > 0.0) {
        return bad("f_min_hz", p.f_min_hz, "> 0 Hz");
    }
    if !(p.f_max_hz > p.f_min_hz && p.f_max_hz < 0.25 * nyquist) {
        return bad(
            "f_max_hz",
            p.f_max_hz,
            "> f_min_hz > 0 and below a quarter of the Nyquist rate",
        );
    }
    if !(1..=50).contains(&p.lines) {
        return bad("lines", p.lines as f64, "in [1, 50]");
    }
    if !(p.amplitude_fraction > 0.0 && p.amplitude_fraction <= 0.9) {
        return bad("amplitude_fraction", p.amplitude_fraction, "in (0, 0.9]");
    }
    if !(p.max_command > 0.0 && p.max_command <= 1.0) {
        return bad("max_command", p.max_command, "in (0, 1]");
    }
    Ok(())
}

/// The 3n distinct lines, dealt to the joints in turn.
fn line_grid(p: &ExcitationParams) -> [Vec<f64>; 3] {
    let f0 = 1.0 / (p.duration - 2.0 * p.ramp);
    let total = 3 * p.lines;
    let mut harmonics: Vec<u64> = Vec::with_capacity(total);
    for k in 0..total {
        let x = if total == 1 {
            0.0
        } else {
            k as f64 / (total - 1) as f64
        };
        let f = p.f_min_hz * (p.f_max_hz / p.f_min_hz).powf(x);
        let mut h = (f / f0).round().max(1.0) as u64;
        // Distinct lines: move up past any taken harmonic.
        while harmonics.contains(&h) {
            h += 1;
        }
        harmonics.push(h);
    }
    std::array::from_fn(|j| {
        harmonics
            .iter()
            .skip(j)
            .step_by(3)
            .map(|&h| h as f64 * f0)
            .collect()
    })
}

/// Builds the excitation for `machine`: lines, centre and amplitudes (scaled until
/// max |F·r| ≤ `max_command` per joint, at most 8 rounds), sampled as a reference.
pub fn excitation_reference(
    machine: &MachineModel,
    p: &ExcitationParams,
) -> Result<(CutReference, Multisine), ExcitationError> {
    check(p)?;
    let arm = &machine.arm;
    let center = match p.center_deg {
        None => (arm.q_min + arm.q_max) * 0.5,
        Some(c) => {
            let c = Joint3::new(c[0], c[1], c[2]).map(f64::to_radians);
            for j in 0..3 {
                if !(c[j] > arm.q_min[j] && c[j] < arm.q_max[j]) {
                    return Err(ExcitationError::Center {
                        joint: JOINT_NAMES[j],
                        value_deg: c[j].to_degrees(),
                        min_deg: arm.q_min[j].to_degrees(),
                        max_deg: arm.q_max[j].to_degrees(),
                    });
                }
            }
            c
        }
    };
    // Half range available around the centre (the nearer limit).
    let half = Joint3::from_fn(|j, _| (center[j] - arm.q_min[j]).min(arm.q_max[j] - center[j]));
    let mut ms = Multisine {
        center,
        amplitude: half * p.amplitude_fraction,
        freqs: line_grid(p),
        ramp: p.ramp,
        duration: p.duration,
    };
    let dt = 1.0 / p.sample_rate_hz;
    for round in 0..8 {
        let traj = ms.sample(dt);
        let u = machine.inverse(&traj);
        let peak = Joint3::from_fn(|j, _| u.iter().map(|x| x[j].abs()).fold(0.0, f64::max));
        let worst = (0..3).find(|&j| peak[j] > p.max_command);
        match worst {
            None => {
                let reference = reference_of(machine, traj);
                return Ok((reference, ms));
            }
            Some(j) if round == 7 => {
                return Err(ExcitationError::Valve {
                    joint: JOINT_NAMES[j],
                    peak: peak[j],
                    max: p.max_command,
                })
            }
            Some(_) => {
                for j in 0..3 {
                    if peak[j] > p.max_command {
                        ms.amplitude[j] *= 0.97 * p.max_command / peak[j];
                    }
                }
            }
        }
    }
    unreachable!("the loop returns by round 7")
}

/// A reference (tip path and attack angle by forward kinematics) of a joint trajectory.
pub fn reference_of(machine: &MachineModel, joints: JointTrajectory) -> CutReference {
    let (tip, attack) = joints
        .q
        .iter()
        .map(|q| {
            let fk = forward_kinematics(&machine.arm, q);
            (fk.tip(), fk.theta[2])
        })
        .unzip();
    CutReference {
        joints,
        tip,
        attack,
    }
}
