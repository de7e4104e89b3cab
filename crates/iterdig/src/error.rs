//! The CLI's error classes and their exit codes (documented in docs/user-guide.md):
//!
//! | code | meaning |
//! |---|---|
//! | 0 | success |
//! | 1 | internal error (a bug in iterdig: please report it) |
//! | 2 | bad input: a file, flag or value (the message names it and the expected range) |
//! | 3 | the simulation failed for valid input (plant diverged, non-finite commands) |
//! | 4 | writing an output failed (permissions, full disk); nothing half-written is left |

use iterdig_experiments::ExperimentError;

/// Why a command failed.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad input: exit code 2.
    #[error("{0}")]
    Input(String),
    /// The simulation failed: exit code 3.
    #[error("simulation failed: {0}")]
    Simulation(String),
    /// Writing an output failed: exit code 4.
    #[error("{0}")]
    Output(String),
    /// A bug: exit code 1.
    #[error("internal error: {0}")]
    Bug(String),
    /// The reader of stdout went away (`iterdig … | head`): end quietly, exit 0.
    #[error("standard output closed")]
    StdoutClosed,
}

impl CliError {
    /// The process exit code of this error.
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Input(_) => 2,
            CliError::Simulation(_) => 3,
            CliError::Output(_) => 4,
            CliError::Bug(_) => 1,
            CliError::StdoutClosed => 0,
        }
    }

    /// Bad input from anything displayable.
    pub fn input(e: impl std::fmt::Display) -> Self {
        CliError::Input(e.to_string())
    }
}

impl From<ExperimentError> for CliError {
    fn from(e: ExperimentError) -> Self {
        match e {
            ExperimentError::Input(m) => CliError::Input(m),
            e @ ExperimentError::Simulation { .. } => CliError::Simulation(e.to_string()),
            ExperimentError::Io(e) => CliError::Output(e.to_string()),
        }
    }
}

/// Writing an output file failed.
impl From<iterdig_io::IoError> for CliError {
    fn from(e: iterdig_io::IoError) -> Self {
        CliError::Output(e.to_string())
    }
}

/// Writing a figure or the report failed.
impl From<iterdig_plot::PlotError> for CliError {
    fn from(e: iterdig_plot::PlotError) -> Self {
        match e {
            iterdig_plot::PlotError::Io { .. } => CliError::Output(e.to_string()),
            e => CliError::Bug(e.to_string()),
        }
    }
}

/// A reproduction failed: the experiments' classes, a figure, or a serialisation (a bug).
impl From<iterdig_report::ReportError> for CliError {
    fn from(e: iterdig_report::ReportError) -> Self {
        match e {
            iterdig_report::ReportError::Experiment(e) => e.into(),
            iterdig_report::ReportError::Plot(e) => e.into(),
            e @ iterdig_report::ReportError::Serialize(_) => CliError::Bug(e.to_string()),
        }
    }
}

/// A result that could not be serialised (a bug): worded once, by the report crate
/// ([`iterdig_report::ReportError::Serialize`]), so the CLI's own JSON and TOML
/// outputs and a reproduction's name such a failure alike.
impl From<serde_json::Error> for CliError {
    fn from(e: serde_json::Error) -> Self {
        iterdig_report::ReportError::from(e).into()
    }
}

/// As for JSON: worded by [`iterdig_report::ReportError::Serialize`].
impl From<toml::ser::Error> for CliError {
    fn from(e: toml::ser::Error) -> Self {
        iterdig_report::ReportError::from(e).into()
    }
}

impl From<std::fmt::Error> for CliError {
    fn from(e: std::fmt::Error) -> Self {
        CliError::Bug(format!("formatting: {e}"))
    }
}

/// Result of a command.
pub type Result<T = (), E = CliError> = std::result::Result<T, E>;
