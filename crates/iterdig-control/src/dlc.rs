//! `dlc`: disturbance learning control, paper eq. (8) — a disturbance observer in the
//! iteration domain.
//!
//! After pass k the learned command is u_{k+1} = (u_actual)_k − F·y_k, where
//! (u_actual)_k is what was sent to the servos (clamped, without d) and F·y_k is the
//! free-motion command of the *recorded* motion, computed offline: the measured angles
//! are smoothed and differentiated zero-phase (Savitzky–Golay) to (q, q̇, q̈) and fed to
//! the inverse model. Pass k+1 sends u = clamp(F·r + u_{k+1} + C(e)); pass 1 has
//! u_1 = 0. With F = G⁻¹ the error obeys (10): e_{k+1} = −T(d_{k+1} − d_k).

use crate::controller::{
    check_finite, column, feedforward_plus_feedback, resumed, Controller, Core, PassRecord,
};
use crate::feedback::FeedbackSettings;
use crate::ControlError;
use iterdig_model::signal::{
    filtfilt_lowpass_padded, moving_average_centered, smooth_derivatives_at_rest, DiffSettings,
    Padding, SAVGOL_MAX_ORDER,
};
use iterdig_model::{InverseModel, Joint3, JointTrajectory};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Settings of the DLC, the `[dlc]` table:
///
/// ```toml
/// [dlc]
/// diff_half_width = 10     # samples; Savitzky–Golay window for q, q̇, q̈ of the record
/// diff_order = 3           # degree of the local Savitzky–Golay polynomial
/// smooth_half_width = 0    # samples; centred moving average of the learned command, 0 = off
/// ```
///
/// A key left out takes its value from [`DlcSettings::default`].
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct DlcSettings {
    /// Half width (samples) of the Savitzky–Golay window used to smooth and
    /// differentiate the measured angles before F·y (window 2h+1 samples, so its
    /// duration scales with the sample period: 0.21 s at 100 Hz, 0.105 s at 200 Hz).
    /// Default 10, `iterdig_model::signal::DiffSettings::default()`.
    pub diff_half_width: usize,
    /// Degree of the local polynomial (≤ 2·diff_half_width, ≤ 10). Default 3.
    /// `diff_half_width = 1, diff_order = 2` is plain central differences.
    pub diff_order: usize,
    /// Half width (samples) of an optional centred moving average (zero-phase) of the
    /// learned command u_{k+1}; 0 disables it (default).
    pub smooth_half_width: usize,
    /// Cutoff (Hz) of an optional zero-phase Q-filter (forward–backward 2nd-order
    /// Butterworth, amplitude 1/2 at the cutoff) applied to the learned command each
    /// pass, u_{k+1} ← Q·u_{k+1}. F·y is taken on smoothed derivatives of noisy
    /// encoder readings, so around the arm's hydraulic resonance, where T·F ≫ 1,
    /// 1 − T(F + C) of (9) is far from 0 and an unfiltered update amplifies that band
    /// pass after pass (the paper's remark on low-pass filtering the learned signal,
    /// \[13\]; docs/control.md). `None` = off (the law as printed).
    pub q_filter_hz: Option<f64>,
}

impl Default for DlcSettings {
    fn default() -> Self {
        let diff = DiffSettings::default();
        Self {
            diff_half_width: diff.half_width,
            diff_order: diff.order,
            smooth_half_width: 0,
            q_filter_hz: None,
        }
    }
}

impl DlcSettings {
    /// The Savitzky–Golay settings for the offline differentiation.
    pub fn diff(&self) -> DiffSettings {
        DiffSettings {
            half_width: self.diff_half_width,
            order: self.diff_order,
        }
    }

    /// `diff_order` ≤ 2·`diff_half_width` and ≤ 10; ≥ 2 so that q̈ is estimated; the
    /// Q-filter cutoff, when present, in (0, 1/(2·dt)) Hz for the passes' sample period
    /// `dt` (s).
    pub fn validate(&self, dt: f64) -> Result<(), ControlError> {
        if self.diff_order < 2
            || self.diff_order > SAVGOL_MAX_ORDER.min(self.diff_half_width.saturating_mul(2))
        {
            return Err(ControlError::InvalidSetting {
                key: "dlc.diff_order".into(),
                value: format!("{}", self.diff_order),
                expected: format!(
                    "an integer in 2..={} (min(10, 2·diff_half_width), diff_half_width = {})",
                    SAVGOL_MAX_ORDER.min(self.diff_half_width.saturating_mul(2)),
                    self.diff_half_width
                ),
            });
        }
        crate::ilc::check_q_filter("dlc.q_filter_hz", self.q_filter_hz, dt)
    }
}

/// Joint motion (q, q̇, q̈) of a record, recovered offline by zero-phase
/// Savitzky–Golay smoothing and differentiation (`iterdig_model::signal`). A pass
/// starts and ends at rest, so the record is extended by at-rest readings before t = 0
/// and after its end ([`smooth_derivatives_at_rest`]): every sample gets the centred
/// fit, and the first and last samples of F·y are no noisier than the others (the
/// one-sided end fits made the DLC update grow at sample 0 from pass to pass, issue 8).
///
/// # Panics
/// If `dt` is not positive and finite or `diff` is inadmissible (see
/// [`DlcSettings::validate`]).
pub fn recorded_motion(q_meas: &[Joint3], dt: f64, diff: &DiffSettings) -> JointTrajectory {
    let n = q_meas.len();
    let mut t = JointTrajectory {
        dt,
        q: vec![Joint3::zeros(); n],
        qd: vec![Joint3::zeros(); n],
        qdd: vec![Joint3::zeros(); n],
    };
    for j in 0..3 {
        let sd = smooth_derivatives_at_rest(&column(q_meas, j), dt, diff);
        for i in 0..n {
            t.q[i][j] = sd.value[i];
            t.qd[i][j] = sd.first[i];
            t.qdd[i][j] = sd.second[i];
        }
    }
    t
}

/// Disturbance in command units, paper eq. (11): u_dist = u_actual − F·y, with F·y from
/// [`recorded_motion`]. This is also the DLC update (8). Lengths must match.
pub fn estimate_disturbance(
    model: &dyn InverseModel,
    dt: f64,
    q_meas: &[Joint3],
    u_actual: &[Joint3],
    diff: &DiffSettings,
) -> Vec<Joint3> {
    let y = recorded_motion(q_meas, dt, diff);
    model
        .inverse(&y)
        .iter()
        .zip(u_actual)
        .map(|(fy, u)| u - fy)
        .collect()
}

/// Disturbance observed on a recorded pass: (11) followed by a zero-phase low-pass Q,
/// u_dist = Q·(u_actual − F·y), as a disturbance observer filters its estimate
/// (Q: forward–backward 2nd-order Butterworth, amplitude 1/2 at `cutoff_hz`; zeros
/// outside the pass, which starts and ends at rest). Above the arm's hydraulic
/// bandwidth a servo-input disturbance hardly moves the arm, so there u_actual − F·y is
/// the differentiation noise of the encoder readings (F·y needs the jerk of y) and F's
/// model error, not the disturbance; the caller picks the cutoff from the machine
/// (the experiments use the lowest hydraulic natural frequency of the arm along the
/// pass, docs/control.md).
///
/// # Panics
/// As [`estimate_disturbance`], and if `cutoff_hz` is not in (0, 1/(2·dt)).
pub fn observe_disturbance(
    model: &dyn InverseModel,
    dt: f64,
    q_meas: &[Joint3],
    u_actual: &[Joint3],
    diff: &DiffSettings,
    cutoff_hz: f64,
) -> Vec<Joint3> {
    let mut d = estimate_disturbance(model, dt, q_meas, u_actual, diff);
    map_columns(&mut d, |x| {
        filtfilt_lowpass_padded(x, dt, cutoff_hz, Padding::Zero)
    });
    d
}

/// Disturbance learning controller.
pub struct DlcController {
    core: Core,
    model: Arc<dyn InverseModel + Send + Sync>,
    settings: DlcSettings,
    /// Learned disturbance command u_k (pass 1: zero).
    learned: Vec<Joint3>,
    /// F·r + u_k, what [`Controller::feedforward`] returns.
    total: Vec<Joint3>,
}

impl std::fmt::Debug for DlcController {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DlcController")
            .field("settings", &self.settings)
            .field("samples", &self.core.n())
            .finish_non_exhaustive()
    }
}

impl DlcController {
    /// Name returned by [`Controller::name`].
    pub const NAME: &'static str = "dlc";

    /// Build from the reference and the inverse model (kept for the offline F·y).
    pub fn new(
        r: &JointTrajectory,
        model: Arc<dyn InverseModel + Send + Sync>,
        feedback: &FeedbackSettings,
        settings: &DlcSettings,
    ) -> Result<Self, ControlError> {
        let u_ff = model.inverse(r);
        Self::with_feedforward(r, u_ff, model, feedback, settings)
    }

    /// Build with a precomputed u_F = F·r (the model is still needed for F·y).
    pub fn with_feedforward(
        r: &JointTrajectory,
        u_ff: Vec<Joint3>,
        model: Arc<dyn InverseModel + Send + Sync>,
        feedback: &FeedbackSettings,
        settings: &DlcSettings,
    ) -> Result<Self, ControlError> {
        settings.validate(r.dt)?;
        let core = Core::new(Self::NAME, r, u_ff, feedback)?;
        Ok(Self {
            learned: vec![Joint3::zeros(); core.n()],
            total: core.u_ff.clone(),
            core,
            model,
            settings: settings.clone(),
        })
    }

    /// Learned disturbance-compensation command u_k (≈ −d of the last pass).
    pub fn learned(&self) -> &[Joint3] {
        &self.learned
    }

    /// The law resumed from a learned command u_k (one per sample, e.g. the
    /// [`DlcController::learned`] of an earlier session on the same reference): the
    /// next pass sends F·r + `learned`.
    pub fn with_learned(mut self, learned: &[Joint3]) -> Result<Self, ControlError> {
        self.total = resumed(Self::NAME, &self.core.u_ff, learned)?;
        self.learned = learned.to_vec();
        Ok(self)
    }

    /// The settings in use.
    pub fn settings(&self) -> &DlcSettings {
        &self.settings
    }
}

/// Replaces every joint's column of `v` by `f` of it (zero-phase filters of a signal).
fn map_columns(v: &mut [Joint3], f: impl Fn(&[f64]) -> Vec<f64>) {
    for j in 0..3 {
        let filtered = f(&column(v, j));
        for (x, fj) in v.iter_mut().zip(filtered) {
            x[j] = fj;
        }
    }
}

impl Controller for DlcController {
    feedforward_plus_feedback!(total);
    fn end_pass(&mut self, rec: &PassRecord) -> Result<(), ControlError> {
        self.core.check_record(Self::NAME, rec)?;
        let mut next = estimate_disturbance(
            self.model.as_ref(),
            self.core.r.dt,
            rec.q_meas,
            rec.u_sent,
            &self.settings.diff(),
        );
        if self.settings.smooth_half_width > 0 {
            map_columns(&mut next, |x| {
                moving_average_centered(x, self.settings.smooth_half_width)
            });
        }
        if let Some(fc) = self.settings.q_filter_hz {
            // The learned command is zero outside the pass (nothing is sent before t = 0
            // or after the end): zero padding, so the end samples are filtered like the
            // others (odd reflection would pass u_{k+1}(0) through unchanged).
            map_columns(&mut next, |x| {
                filtfilt_lowpass_padded(x, self.core.r.dt, fc, Padding::Zero)
            });
        }
        check_finite(Self::NAME, rec.pass, &next)?;
        self.total = self
            .core
            .u_ff
            .iter()
            .zip(&next)
            .map(|(a, b)| a + b)
            .collect();
        self.learned = next;
        Ok(())
    }
}
