//! Bounded (low-gain) joint-space PD feedback C.
//!
//! u_fb = Kp·(q_r − q) + Kd·(q̇_r − q̇̂), per joint, where q̇̂ is the backward encoder
//! difference (q_i − q_{i−1})/dt passed through a causal first-order low-pass with cutoff
//! `velocity_filter_hz` (exact ZOH pole a = e^{−2π·fc·dt}). Gains are deliberately bounded
//! (paper §I): high gains would excite the arm's hydraulic resonance.

use crate::ControlError;
use iterdig_model::{Joint3, JOINT_NAMES};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

fn default_velocity_filter_hz() -> f64 {
    5.0
}

/// Settings of the feedback C, the `[feedback]` table of an arm config:
///
/// ```toml
/// [feedback]
/// kp = [2.0, 2.0, 2.0]          # cmd/rad
/// kd = [0.05, 0.05, 0.05]       # cmd·s/rad
/// velocity_filter_hz = 5.0      # Hz, optional (default 5)
/// ```
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct FeedbackSettings {
    /// Proportional gains per joint (boom, stick, bucket), normalised command per rad.
    #[cfg_attr(
        feature = "serde",
        serde(deserialize_with = "iterdig_model::params::exact_array")
    )]
    pub kp: [f64; 3],
    /// Derivative gains per joint, normalised command per rad/s.
    #[cfg_attr(
        feature = "serde",
        serde(deserialize_with = "iterdig_model::params::exact_array")
    )]
    pub kd: [f64; 3],
    /// Cutoff of the causal first-order low-pass on the encoder-difference velocity, Hz.
    #[cfg_attr(feature = "serde", serde(default = "default_velocity_filter_hz"))]
    pub velocity_filter_hz: f64,
}

impl Default for FeedbackSettings {
    /// Placeholder low-stiffness gains (our assumption, not from the paper).
    fn default() -> Self {
        Self {
            kp: [2.0, 2.0, 2.0],
            kd: [0.05, 0.05, 0.05],
            velocity_filter_hz: default_velocity_filter_hz(),
        }
    }
}

/// Check that `v` is finite and ≥ 0, naming `key` otherwise.
pub(crate) fn check_nonneg(key: String, v: f64) -> Result<(), ControlError> {
    check_finite_and(key, v, v >= 0.0, ">= 0")
}

/// Check that `v` is finite and > 0, naming `key` otherwise.
pub(crate) fn check_pos(key: String, v: f64) -> Result<(), ControlError> {
    check_finite_and(key, v, v > 0.0, "> 0")
}

/// `Ok` when `v` is finite and `holds`; else the error naming `key` and `bound`.
fn check_finite_and(key: String, v: f64, holds: bool, bound: &str) -> Result<(), ControlError> {
    if v.is_finite() && holds {
        Ok(())
    } else {
        Err(ControlError::InvalidSetting {
            key,
            value: format!("{v}"),
            expected: format!("a finite number {bound}"),
        })
    }
}

/// Largest accepted feedback gain (`kp`, `kd`), cmd/rad and cmd·s/rad: far above any
/// bounded (low-gain) feedback, it only catches typos.
pub const MAX_FEEDBACK_GAIN: f64 = 1e3;

impl FeedbackSettings {
    /// Validate for the loop's sample period `dt` (s): gains in [0, 1000], the
    /// velocity-filter cutoff in (0, 1/(2·dt)) Hz (below the Nyquist frequency of the
    /// loop). Errors name the key as `feedback.kp[j]` etc., the value and the range.
    pub fn validate(&self, dt: f64) -> Result<(), ControlError> {
        for (name, gains, unit) in [("kp", &self.kp, "cmd/rad"), ("kd", &self.kd, "cmd·s/rad")] {
            for (j, &v) in gains.iter().enumerate() {
                if !(v.is_finite() && (0.0..=MAX_FEEDBACK_GAIN).contains(&v)) {
                    return Err(ControlError::InvalidSetting {
                        key: format!("feedback.{name}[{j}]"),
                        value: format!("{v}"),
                        expected: format!("a finite number in [0, {MAX_FEEDBACK_GAIN}] {unit}"),
                    });
                }
            }
        }
        check_below_nyquist("feedback.velocity_filter_hz", self.velocity_filter_hz, dt)
    }
}

/// A cutoff `f` (Hz) of a filter run every `dt` seconds must lie in (0, 1/(2·dt)): below
/// the Nyquist frequency of that rate. The error states the rate and the range.
pub(crate) fn check_below_nyquist(key: &str, f: f64, dt: f64) -> Result<(), ControlError> {
    check_pos("sample period dt".into(), dt)?;
    let nyquist = 0.5 / dt;
    if f.is_finite() && f > 0.0 && f < nyquist {
        return Ok(());
    }
    Err(ControlError::InvalidSetting {
        key: key.into(),
        value: format!("{f}"),
        expected: format!(
            "a cutoff in (0, {nyquist}) Hz, below the Nyquist frequency of the {} Hz sample rate (path.sample_rate_hz)",
            1.0 / dt
        ),
    })
}

/// The PD feedback law with its online velocity estimator. No allocation.
#[derive(Clone, Debug)]
pub struct PdFeedback {
    kp: Joint3,
    kd: Joint3,
    a: f64,
    dt: f64,
    q_prev: Joint3,
    v_hat: Joint3,
    started: bool,
}

impl PdFeedback {
    /// Build for a sample period `dt` (s). Validates the settings.
    pub fn new(settings: &FeedbackSettings, dt: f64) -> Result<Self, ControlError> {
        check_pos("reference.dt".into(), dt)?;
        settings.validate(dt)?;
        Ok(Self {
            kp: Joint3::from(settings.kp),
            kd: Joint3::from(settings.kd),
            a: (-2.0 * std::f64::consts::PI * settings.velocity_filter_hz * dt).exp(),
            dt,
            q_prev: Joint3::zeros(),
            v_hat: Joint3::zeros(),
            started: false,
        })
    }

    /// Forget the estimator state; the next [`PdFeedback::update`] re-initialises it.
    pub fn reset(&mut self) {
        self.started = false;
    }

    /// Current filtered velocity estimate q̇̂, rad/s.
    pub fn velocity_estimate(&self) -> &Joint3 {
        &self.v_hat
    }

    /// One tick: feed the measured angles, get u_fb (not clamped). On the first call
    /// after a reset the estimator starts at q̇̂ = `qd_ref` (zero derivative error).
    /// A non-finite measured joint is replaced by the previous measurement.
    pub fn update(&mut self, q_ref: &Joint3, qd_ref: &Joint3, q_meas: &Joint3) -> Joint3 {
        let mut q = *q_meas;
        for j in 0..3 {
            if !q[j].is_finite() {
                q[j] = if self.started {
                    self.q_prev[j]
                } else {
                    q_ref[j]
                };
            }
        }
        if self.started {
            let raw = (q - self.q_prev) / self.dt;
            self.v_hat = self.v_hat * self.a + raw * (1.0 - self.a);
        } else {
            self.v_hat = *qd_ref;
            self.started = true;
        }
        self.q_prev = q;
        (q_ref - q).component_mul(&self.kp) + (qd_ref - self.v_hat).component_mul(&self.kd)
    }
}

/// Clamp each joint command to [-1, 1]; a non-finite command becomes 0 (valve closed).
pub fn clamp_command(u: &Joint3) -> Joint3 {
    u.map(|v| {
        if v.is_finite() {
            v.clamp(-1.0, 1.0)
        } else {
            0.0
        }
    })
}

pub(crate) fn joint_name(j: usize) -> &'static str {
    JOINT_NAMES[j]
}
