//! The default reference cut path: one drag pass of the bucket tip along a profile
//! 60 cm below the terrain surface (as in the paper's Figs. 1–2), with a smooth
//! speed profile, sampled at 100 Hz and turned into joint references by inverse
//! kinematics.
//!
//! **Geometry** (x decreasing: the bucket is dragged toward the machine), with the
//! septic smoothstep S(t) = 35t⁴ − 84t⁵ + 70t⁶ − 20t⁷ clamped to [0, 1] (S′ = S″ = S‴ = 0
//! at both ends):
//!
//! z(x) = z_top + (z_bot − z_top)·S((x_start − x)/L_in) + (z_top − z_bot)·S((x_end + L_out − x)/L_out)
//!
//! with z_top = ground + clearance and z_bot = ground − depth; the attack angle
//! (bucket link to horizontal) blends the same way from `attack_start` through
//! `attack_drag_start`…`attack_drag_end` (a third smoothstep over the drag section) to
//! `attack_end`, so every joint reference is three times continuously differentiable
//! (C³: no jerk steps, which the dynamic inverse F would have to answer with a kink of
//! the valve command).
//!
//! **Timing**: the tip's path length follows the same septic step, s(t) = S_len·S(t/T):
//! path speed v(t) = (S_len/T)·140τ³(1 − τ)³, τ = t/T, so the arm starts and ends at rest
//! with zero acceleration and zero jerk (it rests before t = 0 and after t = T). x(t) is integrated from dx/dt = −v(t)/√(1 + z′(x)²) with RK4
//! at 1 ms, then q(t) = IK(x, z(x), attack(x)); q̇ and q̈ come from central
//! differences of the 1 ms solution, sampled every `1/sample_rate_hz`.

use crate::kinematics::{inverse_kinematics, ArmModel, IkError, Point2};
use crate::trajectory::JointTrajectory;
use nalgebra::Vector3;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Parameters of the reference cut (TOML table `[path]`).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Deserialize, Serialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct CutPathParams {
    /// Height of the undisturbed terrain surface relative to the boom pivot, m.
    pub ground_z: f64,
    /// Height of the start and end points above the surface, m.
    pub clearance: f64,
    /// Depth of the desired profile below the surface, m.
    pub depth: f64,
    /// Tip x at the start of the pass, m.
    pub x_start: f64,
    /// Tip x at the end of the pass, m (< x_start).
    pub x_end: f64,
    /// Horizontal length of the entry ramp, m.
    pub entry_length: f64,
    /// Horizontal length of the exit ramp, m.
    pub exit_length: f64,
    /// Attack angle at the start, degrees.
    pub attack_start_deg: f64,
    /// Attack angle at the bottom of the entry ramp, degrees.
    pub attack_drag_start_deg: f64,
    /// Attack angle at the start of the exit ramp, degrees.
    pub attack_drag_end_deg: f64,
    /// Attack angle at the end, degrees.
    pub attack_end_deg: f64,
    /// Duration of the pass, s.
    pub duration: f64,
    /// Control and logging rate, Hz.
    pub sample_rate_hz: f64,
}

impl CutPathParams {
    /// Appends every non-physical value to `c`.
    pub fn validate(&self, c: &mut crate::params::Checker) {
        c.open("path.ground_z", self.ground_z, -10.0, 10.0, "m");
        c.closed("path.clearance", self.clearance, 0.0, 2.0, "m");
        c.open("path.depth", self.depth, 0.0, 5.0, "m");
        c.open("path.x_start", self.x_start, 0.0, 20.0, "m");
        c.open("path.x_end", self.x_end, 0.0, 20.0, "m");
        if self.x_end.is_finite() && self.x_start.is_finite() && self.x_end >= self.x_start {
            c.push(
                "path.x_end",
                self.x_end,
                &format!("< x_start = {} m", self.x_start),
            );
        }
        c.open("path.entry_length", self.entry_length, 0.0, 20.0, "m");
        c.open("path.exit_length", self.exit_length, 0.0, 20.0, "m");
        let span = self.x_start - self.x_end;
        if span.is_finite() && self.entry_length + self.exit_length > span {
            c.push(
                "path.entry_length",
                self.entry_length,
                &format!(
                    "entry_length + exit_length <= x_start - x_end = {span} m (ramps overlap)"
                ),
            );
        }
        for (k, v) in [
            ("path.attack_start_deg", self.attack_start_deg),
            ("path.attack_drag_start_deg", self.attack_drag_start_deg),
            ("path.attack_drag_end_deg", self.attack_drag_end_deg),
            ("path.attack_end_deg", self.attack_end_deg),
        ] {
            c.closed(k, v, -360.0, 360.0, "deg");
        }
        c.closed("path.duration", self.duration, 0.5, 600.0, "s");
        c.closed(
            "path.sample_rate_hz",
            self.sample_rate_hz,
            10.0,
            10000.0,
            "Hz",
        );
    }
}

/// Septic smoothstep S(t) = 35t⁴ − 84t⁵ + 70t⁶ − 20t⁷ on [0, 1] (0 below, 1 above) and
/// its first two derivatives: S′, S″ and S‴ vanish at both ends, so a blend of such
/// steps is C³ (no jerk steps where it joins a constant).
fn smoothstep(t: f64) -> (f64, f64, f64) {
    if t <= 0.0 {
        (0.0, 0.0, 0.0)
    } else if t >= 1.0 {
        (1.0, 0.0, 0.0)
    } else {
        let t2 = t * t;
        let t3 = t2 * t;
        let u = 1.0 - t;
        (
            t2 * t2 * (35.0 - 84.0 * t + 70.0 * t2 - 20.0 * t3),
            140.0 * t3 * u * u * u,
            420.0 * t2 * u * u * (1.0 - 2.0 * t),
        )
    }
}

impl CutPathParams {
    fn blend(&self, x: f64, a: f64, b: f64, c: f64, d: f64) -> (f64, f64) {
        // Value and d/dx of a + (b−a)·S_in + (c−b)·S_mid + (d−c)·S_out: three septic
        // smoothsteps (entry ramp, drag section, exit ramp) that meet with zero first,
        // second and third derivatives, so the joint references are C³ (no jerk steps).
        let (si, dsi, _) = smoothstep((self.x_start - x) / self.entry_length);
        let (so, dso, _) = smoothstep((self.x_end + self.exit_length - x) / self.exit_length);
        let span = (self.x_start - self.entry_length) - (self.x_end + self.exit_length);
        let (sm, dsm) = if span > 0.0 {
            let (v, dv, _) = smoothstep((self.x_start - self.entry_length - x) / span);
            (v, dv / span)
        } else {
            (0.5, 0.0)
        };
        let value = a + (b - a) * si + (c - b) * sm + (d - c) * so;
        let slope =
            -(b - a) * dsi / self.entry_length - (c - b) * dsm - (d - c) * dso / self.exit_length;
        (value, slope)
    }

    /// Tip height z(x) and slope dz/dx of the reference profile.
    pub fn profile(&self, x: f64) -> (f64, f64) {
        let top = self.ground_z + self.clearance;
        let bot = self.ground_z - self.depth;
        self.blend(x, top, bot, bot, top)
    }

    /// Bucket attack angle at x, rad.
    pub fn attack(&self, x: f64) -> f64 {
        self.blend(
            x,
            self.attack_start_deg.to_radians(),
            self.attack_drag_start_deg.to_radians(),
            self.attack_drag_end_deg.to_radians(),
            self.attack_end_deg.to_radians(),
        )
        .0
    }

    /// Desired terrain profile after the cut: the reference path clipped to the
    /// original surface, as (x, z) pairs every `dx` metres.
    pub fn desired_profile(&self, dx: f64) -> Vec<(f64, f64)> {
        let n = ((self.x_start - self.x_end) / dx).ceil() as usize;
        (0..=n)
            .map(|i| {
                let x = self.x_end + i as f64 * (self.x_start - self.x_end) / n as f64;
                (x, self.profile(x).0.min(self.ground_z))
            })
            .collect()
    }
}

/// A reference pass: tip path and joint trajectory, sampled at the control rate.
#[derive(Clone, Debug, PartialEq)]
pub struct CutReference {
    /// Joint references r = (q_r, q̇_r, q̈_r).
    pub joints: JointTrajectory,
    /// Desired tip positions, m.
    pub tip: Vec<Point2>,
    /// Desired attack angles, rad.
    pub attack: Vec<f64>,
}

/// Why a path cannot be followed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("path waypoint {index} at t = {time:.3} s: {source}")]
pub struct PathError {
    /// Sample index of the failing waypoint (0-based, at the control rate).
    pub index: usize,
    /// Its time, s.
    pub time: f64,
    /// The IK failure, naming the coordinates and the limit.
    #[source]
    pub source: IkError,
}

/// Builds the reference of the default cut: geometry, timing, IK, derivatives.
pub fn cut_reference(arm: &ArmModel, p: &CutPathParams) -> Result<CutReference, PathError> {
    // Arc length of the profile between x_end and x_start (fine trapezoid).
    let n_len = 20_000;
    let dx = (p.x_start - p.x_end) / n_len as f64;
    let mut length = 0.0;
    for i in 0..n_len {
        let x0 = p.x_start - i as f64 * dx;
        let s0 = (1.0 + p.profile(x0).1.powi(2)).sqrt();
        let s1 = (1.0 + p.profile(x0 - dx).1.powi(2)).sqrt();
        length += 0.5 * (s0 + s1) * dx;
    }
    let t_total = p.duration;
    let speed = |t: f64| length / t_total * smoothstep(t / t_total).1;
    let xdot = |t: f64, x: f64| -speed(t) / (1.0 + p.profile(x).1.powi(2)).sqrt();

    // Integrate x(t) at a fine step that divides the sample period.
    let dt = 1.0 / p.sample_rate_hz;
    let sub = 10usize;
    let h = dt / sub as f64;
    let n_samples = (t_total * p.sample_rate_hz).round() as usize + 1;
    let n_fine = (n_samples - 1) * sub;
    let mut xs = Vec::with_capacity(n_fine + 3);
    let mut x = p.x_start;
    xs.push(x);
    for k in 0..n_fine + 1 {
        let t = k as f64 * h;
        let k1 = xdot(t, x);
        let k2 = xdot(t + 0.5 * h, x + 0.5 * h * k1);
        let k3 = xdot(t + 0.5 * h, x + 0.5 * h * k2);
        let k4 = xdot(t + h, x + h * k3);
        x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        xs.push(x);
    }
    let pose = |x: f64| (Point2::new(x, p.profile(x).0), p.attack(x));
    let q_at = |k: usize| {
        let (tip, att) = pose(xs[k]);
        inverse_kinematics(arm, tip, att)
    };
    let mut q = Vec::with_capacity(n_samples);
    let mut qd = Vec::with_capacity(n_samples);
    let mut qdd = Vec::with_capacity(n_samples);
    let mut tip = Vec::with_capacity(n_samples);
    let mut attack = Vec::with_capacity(n_samples);
    for i in 0..n_samples {
        let k = i * sub;
        let err = |source| PathError {
            index: i,
            time: i as f64 * dt,
            source,
        };
        let qk = q_at(k).map_err(err)?;
        // One-sided neighbours at the ends, where the arm is at rest anyway.
        let (qm, qp) = if k == 0 {
            (qk, q_at(1).map_err(err)?)
        } else {
            (q_at(k - 1).map_err(err)?, q_at(k + 1).map_err(err)?)
        };
        let (v, a) = if k == 0 {
            (Vector3::zeros(), Vector3::zeros())
        } else {
            ((qp - qm) / (2.0 * h), (qp - 2.0 * qk + qm) / (h * h))
        };
        q.push(qk);
        qd.push(v);
        qdd.push(a);
        let (t, att) = pose(xs[k]);
        tip.push(t);
        attack.push(att);
    }
    Ok(CutReference {
        joints: JointTrajectory { dt, q, qd, qdd },
        tip,
        attack,
    })
}
