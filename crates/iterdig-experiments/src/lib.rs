//! # iterdig-experiments
//!
//! The experiments of iterdig as a library, under every front end (the `iterdig`
//! CLI, the Python package): no command-line parsing, no progress bars, no plotting.
//!
//! * [`setup`]: the [`Context`] (machine, controller settings, reference pass, F·r)
//!   and controllers by name; [`law`]: any control law ([`Law`]), shipped or yours;
//! * [`field`]: passes in live soil or free air (optionally with a dataset at the
//!   servo input: the extraction's round trip), their logs, the paper's cuts A–D;
//! * [`free_air`]: passes without soil, and the excitation path for `identify`;
//! * [`extraction`]: disturbances by eq. (11);
//! * [`replay`]: the replay benchmark of §IV-B; [`table1`]: Table I;
//! * [`live`]: live-soil trials (Fig. 9); [`trench`]: a trench as a sequence of cuts;
//! * [`vso_model`]: the VSO's m and d on the controllers' model machine (mismatch);
//! * [`lifted`]: the replay's closed loop as a lifted matrix, and the ILC's local
//!   convergence on it;
//! * [`tune`]: the fair grid search on cut A; [`metrics`]: RMS tip error and path
//!   distance; [`sensitivity`]: the clay results against c_u; [`reproduce`]: all of
//!   the paper's experiments in one call;
//! * [`sweep`]: Table I over many sites, soils and model mismatch, sharded, with
//!   [`stats`] (bootstrap, Wilcoxon signed-rank);
//! * [`speed`]: the speed bench of the plant simulation (`iterdig bench`; not the
//!   paper's replay benchmark);
//! * [`limits`]: the bounds of every count above, checked here for every front end.
//!
//! Every multi-pass run (replay, field, free air, live, trench, tune) goes through the
//! one pass loop of the simulator, `iterdig_sim::Simulator::run_passes`; each module
//! only says what a pass gets and what is kept of it (`iterdig_sim::PassPlan`).
//!
//! Errors ([`ExperimentError`]) keep bad input apart from failed simulations and I/O;
//! progress goes through the [`Progress`] trait. With the default `parallel`
//! feature, independent runs use rayon; results are the same bits either way.
//!
//! ## Features
//!
//! * `parallel` (default): independent runs (cuts × laws, sites, grid points) on
//!   rayon's thread pool; without it they run one after the other, to the same bits.
//! * `parquet` (default): `sweep` also writes `rows.parquet` beside `rows.csv`
//!   ([`sweep_parquet`]; the parquet crate's column writer, no Arrow, no codecs).
//!
//! The workspace names this crate without its default features, so each member chooses
//! them; a user's `Cargo.toml` gets both unless it says `default-features = false`.

pub mod error;
pub mod extraction;
pub mod field;
pub mod free_air;
pub mod law;
pub mod lifted;
pub mod limits;
pub mod live;
pub mod metrics;
mod par;
pub mod progress;
pub mod record;
pub mod replay;
pub mod reproduce;
pub mod sensitivity;
mod serde_by_name;
pub mod setup;
pub mod speed;
pub mod stall;
pub mod stats;
pub mod sweep;
#[cfg(feature = "parquet")]
pub mod sweep_parquet;
pub mod table1;
pub mod trench;
pub mod tune;
pub mod vso_model;

pub use error::{ExperimentError, Result, SimulationFailure};
pub use law::{FnLaw, Law};
pub use progress::{NoProgress, Progress};
pub use setup::{Context, ControllerSettings};
