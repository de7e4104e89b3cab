//! # iterdig-control
//!
//! Control laws for the hydraulic excavator arm of Maeda & Rye (2012), written against
//! measured joint angles and the inverse-model trait [`iterdig_model::InverseModel`]
//! only — no dependency on the simulator, so they can drive a real arm.
//!
//! * [`feedback`]: bounded PD feedback C with a filtered encoder-difference velocity.
//! * [`CtController`] (`ct`): u = F·r + C(e).
//! * [`IlcController`] (`ilc`): PD-type ILC (§IV-C, law (5)).
//! * [`DlcController`] (`dlc`): disturbance learning control (8), (11).
//! * [`VsoController`] (`vso`): variable-structure observer (13)–(16), Fig. 6.
//! * [`lifted`]: lifted-system ILC theory, convergence checks for (7), (9), (10).
//! * [`settings`]: the controller settings file (`configs/controllers.toml`), parsed and
//!   validated for the sample rate the controllers run at.
//!
//! Conventions: SI units (rad, rad/s); valve commands normalised and clamped to
//! [-1, 1] before they are sent; per-joint vectors (boom, stick, bucket); the tick
//! period is the reference's `dt`; passes are numbered from 1. See `docs/control.md`.
//!
//! ## Features
//!
//! * `serde` (default): `Serialize`/`Deserialize` of every settings struct, of
//!   [`ControllerKind`] and of the convergence report, and the settings file reader
//!   ([`parse_settings`], [`read_settings_file`], [`ControllerSettings::builtin`];
//!   serde + toml). Without it (`default-features = false`), the laws depend on
//!   `iterdig-model` (itself without serde), nalgebra and thiserror only: a controller
//!   on a real arm builds its settings in code ([`IlcSettings`], [`DlcSettings`],
//!   [`VsoSettings`], [`FeedbackSettings`]) and checks them with their `validate`.
//!   `cargo check -p iterdig-control --no-default-features` is part of CI.

// Per-joint numeric loops index several arrays at once.
#![allow(clippy::needless_range_loop)]

pub mod controller;
pub mod ct;
pub mod dlc;
pub mod error;
pub mod feedback;
pub mod ilc;
pub mod lifted;
pub mod settings;
pub mod vso;

pub use controller::{free_motion_commands, Controller, ControllerKind, PassRecord};
pub use ct::CtController;
pub use dlc::{
    estimate_disturbance, observe_disturbance, recorded_motion, DlcController, DlcSettings,
};
pub use error::ControlError;
pub use feedback::{clamp_command, FeedbackSettings, PdFeedback};
pub use ilc::{pd_learning_increment, IlcController, IlcSettings};
pub use lifted::{check_convergence, toeplitz_lower, ConvergenceReport};
pub use settings::ControllerSettings;
#[cfg(feature = "serde")]
pub use settings::{
    parse_settings, read_settings_file, SettingsFile, SHIPPED_CONTROLLERS_NAME,
    SHIPPED_CONTROLLERS_TOML,
};
pub use vso::{VsObserver, VsoController, VsoJointSettings, VsoSettings};
