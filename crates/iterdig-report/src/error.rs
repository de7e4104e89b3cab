//! Why a reproduction failed: an experiment's own classes (bad input, a failed
//! simulation, I/O; [`ExperimentError`]), a figure or the report that could not be
//! drawn or written ([`PlotError`]), or a result that could not be serialised (a bug).

use iterdig_experiments::ExperimentError;
use iterdig_plot::PlotError;

/// Why a reproduction failed.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// An experiment failed or was given bad input, or reading or writing a file
    /// failed ([`ExperimentError`] keeps the three apart).
    #[error(transparent)]
    Experiment(#[from] ExperimentError),
    /// Drawing or writing a figure or the report failed.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// A result or a configuration could not be serialised (a bug in iterdig).
    #[error("{0}")]
    Serialize(String),
}

impl From<iterdig_io::IoError> for ReportError {
    fn from(e: iterdig_io::IoError) -> Self {
        ReportError::Experiment(ExperimentError::Io(e))
    }
}

impl From<serde_json::Error> for ReportError {
    fn from(e: serde_json::Error) -> Self {
        ReportError::Serialize(format!("JSON serialisation: {e}"))
    }
}

impl From<toml::ser::Error> for ReportError {
    fn from(e: toml::ser::Error) -> Self {
        ReportError::Serialize(format!("TOML serialisation: {e}"))
    }
}

/// Result of this crate.
pub type Result<T, E = ReportError> = std::result::Result<T, E>;
