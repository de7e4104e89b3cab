//! One module per subcommand: its clap arguments and its `run`.

pub mod bench;
pub mod convergence;
pub mod dataset;
pub mod field;
pub mod identify;
pub mod inspect;
pub mod live;
pub mod log;
pub mod replay;
pub mod reproduce;
pub mod sweep;
pub mod table1;
pub mod trench;
pub mod tune;
