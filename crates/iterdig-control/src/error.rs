//! Errors of the control crate.

use thiserror::Error;

/// Everything that can go wrong when building a controller or learning between passes.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ControlError {
    /// A pass record (or a learned command given to `with_learned`) does not have as
    /// many samples as the reference.
    #[error(
        "{controller}: pass {pass}: `{field}` has {got} samples but the reference has {expected}"
    )]
    LengthMismatch {
        /// Controller name (`ct`, `ilc`, `dlc`, `vso`).
        controller: &'static str,
        /// Pass number (from 1; 0 for a learned command given before any pass).
        pass: usize,
        /// Which record field (`q_meas`, `u_sent`, `feedforward`, ...).
        field: &'static str,
        /// Samples found.
        got: usize,
        /// Samples expected (reference length).
        expected: usize,
    },
    /// The record's sample period differs from the reference's.
    #[error("{controller}: pass {pass}: record dt = {got} s but the reference dt = {expected} s")]
    SamplePeriodMismatch {
        /// Controller name.
        controller: &'static str,
        /// Pass number (from 1).
        pass: usize,
        /// Record dt, s.
        got: f64,
        /// Reference dt, s.
        expected: f64,
    },
    /// Learning produced (or `with_learned` was given) a NaN or infinite command; the
    /// previous feedforward is kept.
    #[error(
        "{controller}: pass {pass}: non-finite learned command {value} at joint {joint} ({joint_name}), sample {sample}"
    )]
    NonFiniteCommand {
        /// Controller name.
        controller: &'static str,
        /// Pass number whose record was being learned from (0: given to `with_learned`).
        pass: usize,
        /// Joint index 0..3.
        joint: usize,
        /// Joint name (boom, stick, bucket).
        joint_name: &'static str,
        /// Sample index in the pass.
        sample: usize,
        /// The offending value.
        value: f64,
    },
    /// A pass record holds a NaN or infinite sample.
    #[error("{controller}: pass {pass}: non-finite `{field}` value {value} at joint {joint} ({joint_name}), sample {sample}")]
    NonFiniteRecord {
        /// Controller name.
        controller: &'static str,
        /// Pass number (from 1).
        pass: usize,
        /// Record field (`q_meas` or `u_sent`).
        field: &'static str,
        /// Joint index 0..3.
        joint: usize,
        /// Joint name.
        joint_name: &'static str,
        /// Sample index.
        sample: usize,
        /// The offending value.
        value: f64,
    },
    /// A setting is out of its admissible range.
    #[error("invalid setting `{key}` = {value}: expected {expected}")]
    InvalidSetting {
        /// Dotted TOML key, e.g. `feedback.kp[1]`.
        key: String,
        /// Offending value, printed.
        value: String,
        /// Admissible range, in words.
        expected: String,
    },
    /// A settings file (or text) could not be used: its name, the 1-based line (0 when
    /// unknown) and the reason, naming the key, the value and the range.
    #[error("{file}:{line}: {message}")]
    SettingsFile {
        /// File name as given (or a description such as `settings dict`).
        file: String,
        /// 1-based line, 0 when unknown.
        line: usize,
        /// What is wrong (control characters escaped).
        message: String,
    },
    /// The reference trajectory (or a precomputed feedforward) is unusable.
    #[error("invalid reference: {0}")]
    InvalidReference(String),
}
