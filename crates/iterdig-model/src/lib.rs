//! # iterdig-model
//!
//! The immutable models of the hydraulic mini-excavator arm used throughout iterdig:
//! parameters (loaded from TOML), forward/inverse kinematics and the tip Jacobian,
//! rigid-body dynamics (equation (12) of Maeda & Rye 2012), hydraulic actuator
//! geometry and the free-motion inverse model **F** that maps a joint motion to valve
//! commands, the default cut path, and offline signal processing.
//!
//! Nothing here integrates time: the simulator lives in `iterdig-sim` and the control
//! laws in `iterdig-control`, which both depend on this crate only.
//!
//! ## Features
//!
//! * `serde` (default): `Serialize`/`Deserialize` of the parameter structs (the tables
//!   of a machine file), the strict array reader [`params::exact_array`] and TOML error
//!   locations ([`params::TomlIssue::of`], [`params::toml_key_at`]; serde + toml).
//!   Without it the crate depends on nalgebra and thiserror only (parameters built in
//!   code); `cargo check -p iterdig-model --no-default-features` is part of CI.

pub mod actuator;
pub mod dynamics;
pub mod excitation;
pub mod kinematics;
pub mod machine;
pub mod params;
pub mod path;
pub mod polyline;
pub mod rng;
pub mod signal;
pub mod text;
pub mod toml_lines;
pub mod trajectory;

pub use machine::MachineModel;
pub use trajectory::{InverseModel, Joint3, JointTrajectory, JOINT_NAMES};
