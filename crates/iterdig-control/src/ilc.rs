//! `ilc`: PD-type iterative learning control (paper §IV-C, law (5) with L = P + D·d/dt).
//!
//! u_{k+1} = Q[ u_k − F·r + P·q̃_k(· + lead) + D·q̃̇_k(· + lead) ] + F·r,
//! q̃ = q_r − q_meas, q̃̇ = central difference of q̃ smoothed by a centred moving
//! average; Q is off by default (identity) or a zero-phase forward–backward
//! 2nd-order Butterworth low-pass (`iterdig_model::signal::filtfilt_lowpass`, amplitude
//! 1/2 at the cutoff) applied to the learned part only (F·r is never filtered).
//! Pass 1 uses u_1 = F·r. The command is u = clamp(u_k + C(e)).

use crate::controller::{
    check_finite, feedforward_plus_feedback, new_from_inverse_model, resumed, Controller, Core,
    PassRecord,
};
use crate::feedback::{check_below_nyquist, check_nonneg, FeedbackSettings};
use crate::ControlError;
use iterdig_model::signal::{
    central_difference, filtfilt_lowpass_padded, moving_average_centered, Padding,
};
use iterdig_model::{Joint3, JointTrajectory};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Settings of the PD learning function, the `[ilc]` table:
///
/// ```toml
/// [ilc]
/// p = [0.5, 0.5, 0.5]        # cmd/rad per pass
/// d = [0.1, 0.1, 0.1]        # cmd·s/rad per pass
/// velocity_half_width = 5    # samples, centred moving average on the error derivative
/// lead = 0                   # samples the update is shifted ahead (non-causal lead)
/// q_filter_hz = 2.0          # optional; zero-phase Q-filter cutoff, absent = off
/// ```
///
/// A key left out takes its value from [`IlcSettings::default`].
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct IlcSettings {
    /// Proportional learning gain per joint, cmd/rad.
    #[cfg_attr(
        feature = "serde",
        serde(deserialize_with = "iterdig_model::params::exact_array")
    )]
    pub p: [f64; 3],
    /// Derivative learning gain per joint, cmd·s/rad.
    #[cfg_attr(
        feature = "serde",
        serde(deserialize_with = "iterdig_model::params::exact_array")
    )]
    pub d: [f64; 3],
    /// Half width (samples) of the centred moving average smoothing q̃̇.
    pub velocity_half_width: usize,
    /// Shift of the update, samples: Δu(i) uses the error at i + lead (held at the end).
    pub lead: usize,
    /// Cutoff (Hz) of the optional zero-phase Q-filter (forward–backward 2nd-order
    /// Butterworth, amplitude gain 1/2 at the cutoff); `None` = no filter. Must be below
    /// the Nyquist frequency 1/(2·dt).
    pub q_filter_hz: Option<f64>,
}

impl Default for IlcSettings {
    fn default() -> Self {
        Self {
            p: [0.5; 3],
            d: [0.1; 3],
            velocity_half_width: 5,
            lead: 0,
            q_filter_hz: None,
        }
    }
}

impl IlcSettings {
    /// Gains finite and ≥ 0, Q-filter cutoff in (0, 1/(2·dt)) when present; `dt` is the
    /// sample period of the passes, s.
    pub fn validate(&self, dt: f64) -> Result<(), ControlError> {
        for j in 0..3 {
            check_nonneg(format!("ilc.p[{j}]"), self.p[j])?;
            check_nonneg(format!("ilc.d[{j}]"), self.d[j])?;
        }
        check_q_filter("ilc.q_filter_hz", self.q_filter_hz, dt)
    }
}

/// A Q-filter cutoff, when present, must lie in (0, 1/(2·dt)) Hz.
pub(crate) fn check_q_filter(key: &str, cutoff: Option<f64>, dt: f64) -> Result<(), ControlError> {
    match cutoff {
        Some(f) => check_below_nyquist(key, f, dt),
        None => Ok(()),
    }
}

/// The PD learning increment for one joint: Δu(i) = p·ẽ(i+lead) + d·ẽ̇(i+lead), with
/// ẽ̇ = moving_average(central_difference(ẽ)). Linear in `e`; the lifted matrix of this
/// map is [`crate::lifted::pd_learning_matrix`].
pub fn pd_learning_increment(
    e: &[f64],
    dt: f64,
    p: f64,
    d: f64,
    half_width: usize,
    lead: usize,
) -> Vec<f64> {
    let n = e.len();
    if n == 0 {
        return Vec::new();
    }
    let ed = moving_average_centered(&central_difference(e, dt), half_width);
    (0..n)
        .map(|i| {
            let s = (i + lead).min(n - 1);
            p * e[s] + d * ed[s]
        })
        .collect()
}

/// PD-type ILC controller.
#[derive(Clone, Debug)]
pub struct IlcController {
    core: Core,
    settings: IlcSettings,
    /// Current total feedforward u_k (includes F·r).
    u: Vec<Joint3>,
}

impl IlcController {
    /// Name returned by [`Controller::name`].
    pub const NAME: &'static str = "ilc";

    new_from_inverse_model!(
        /// Build from the reference and the inverse model; u_1 = F·r.
        settings: IlcSettings
    );

    /// Build from a precomputed u_F = F·r.
    pub fn with_feedforward(
        r: &JointTrajectory,
        u_ff: Vec<Joint3>,
        feedback: &FeedbackSettings,
        settings: &IlcSettings,
    ) -> Result<Self, ControlError> {
        let core = Core::new(Self::NAME, r, u_ff, feedback)?;
        settings.validate(r.dt)?;
        Ok(Self {
            u: core.u_ff.clone(),
            core,
            settings: settings.clone(),
        })
    }

    /// The law resumed from a learned part u_k − F·r (one per sample, e.g. the
    /// [`IlcController::learned`] of an earlier session on the same reference): the
    /// next pass sends F·r + `learned` and learns from there.
    pub fn with_learned(mut self, learned: &[Joint3]) -> Result<Self, ControlError> {
        self.u = resumed(Self::NAME, &self.core.u_ff, learned)?;
        Ok(self)
    }

    /// The settings in use.
    pub fn settings(&self) -> &IlcSettings {
        &self.settings
    }

    /// Learned part u_k − F·r.
    pub fn learned(&self) -> Vec<Joint3> {
        self.u
            .iter()
            .zip(&self.core.u_ff)
            .map(|(a, b)| a - b)
            .collect()
    }
}

impl Controller for IlcController {
    feedforward_plus_feedback!(u);
    fn end_pass(&mut self, rec: &PassRecord) -> Result<(), ControlError> {
        self.core.check_record(Self::NAME, rec)?;
        let n = self.core.n();
        let dt = self.core.r.dt;
        let s = &self.settings;
        let mut next = self.u.clone();
        for j in 0..3 {
            let e: Vec<f64> = (0..n)
                .map(|i| self.core.r.q[i][j] - rec.q_meas[i][j])
                .collect();
            let du = pd_learning_increment(&e, dt, s.p[j], s.d[j], s.velocity_half_width, s.lead);
            let mut w: Vec<f64> = (0..n)
                .map(|i| self.u[i][j] - self.core.u_ff[i][j] + du[i])
                .collect();
            if let Some(fc) = s.q_filter_hz {
                // The learned command is zero outside the pass: zero padding.
                w = filtfilt_lowpass_padded(&w, dt, fc, Padding::Zero);
            }
            for i in 0..n {
                next[i][j] = self.core.u_ff[i][j] + w[i];
            }
        }
        check_finite(Self::NAME, rec.pass, &next)?;
        self.u = next;
        Ok(())
    }
}
