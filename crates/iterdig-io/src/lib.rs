//! # iterdig-io
//!
//! The file formats of iterdig, validated on read and written atomically:
//!
//! * [`dataset`]: the disturbance DATASET (`pass,time_s,boom,stick,bucket`, 100 Hz), one
//!   file `cut_<NAME>.csv` per cut in a dataset folder, the exchange format other tools
//!   write;
//! * [`fieldlog`]: the per-pass FIELD LOG of a (real or simulated) field trial, from which
//!   disturbances are extracted with eq. (11) of Maeda & Rye (2012), and the per-pass
//!   TERRAIN profile file;
//! * [`atomic`]: write-to-temporary, fsync, rename.
//!
//! Every reader reports the file, the 1-based line (header = line 1) and the reason
//! of the first violation ([`IoError`]); every writer validates first and never leaves a
//! half-written file. Floats are written in Rust's shortest round-trip form, so a read
//! gives bit-identical values and a rewrite identical bytes. The formats are specified
//! in `docs/formats.md`.

pub mod atomic;
pub mod dataset;
mod error;
pub mod fieldlog;
mod table;

pub use atomic::{write_atomic, write_atomic_with};
pub use dataset::{
    dataset_file_name, read_dataset, read_dataset_dir, write_dataset, write_dataset_dir, Dataset,
    DATASET_HEADER,
};
pub use error::IoError;
pub use fieldlog::{
    read_field_log, read_terrain, write_field_log, write_terrain, FieldLog, PassLog, TerrainRow,
    FIELD_LOG_COLUMNS, FIELD_LOG_REQUIRED, TERRAIN_HEADER,
};
pub use table::{SAMPLE_PERIOD_S, SAMPLE_RATE_HZ, TIME_TOLERANCE_S};
