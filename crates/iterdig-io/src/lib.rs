//! # iterdig-io
//!
//! The file formats of iterdig, validated on read and written atomically:
//!
//! * [`dataset`]: the disturbance DATASET (`pass,time_s,boom,stick,bucket` at the
//!   rate its `# sample_rate_hz` line states, 100 Hz without it), one
//!   file `cut_<NAME>.csv` per cut in a dataset folder, the exchange format other tools
//!   write;
//! * [`fieldlog`]: the per-pass FIELD LOG of a (real or simulated) field trial, from which
//!   disturbances are extracted with eq. (11) of Maeda & Rye (2012), and the per-pass
//!   TERRAIN profile file;
//! * [`table1`]: Table I of the paper as data (`table1.json`), shared by the
//!   experiments that compute it and the report that draws it;
//! * [`atomic`]: write-to-temporary, fsync, rename;
//! * guards every front end uses: [`ensure_not_input`] (an output is never an input,
//!   by file identity) and [`escape_control`] (names reach a terminal escaped).
//!
//! Readers accept regular files only (no FIFO, device or folder) of at most
//! [`MAX_INPUT_BYTES`].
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
mod guard;
pub mod staging;
mod table;
pub mod table1;

pub use atomic::{write_atomic, write_atomic_to_path, write_atomic_with};
pub use dataset::{
    check_dataset_name, check_dataset_path, dataset_file_name, dataset_name_of, read_dataset,
    read_dataset_dir, read_dataset_from, write_dataset, write_dataset_dir, Dataset, DATASET_HEADER,
};
pub use error::IoError;
pub use fieldlog::{
    read_field_log, read_field_log_from, read_terrain, read_terrain_from, write_field_log,
    write_terrain, FieldLog, PassLog, TerrainRow, FIELD_LOG_COLUMNS, FIELD_LOG_REQUIRED,
    TERRAIN_HEADER,
};
pub use guard::{ensure_not_input, escape_control, escape_path};
pub use staging::Staging;
pub use table::{
    same_sample_period, sample_rate_of_period, DEFAULT_SAMPLE_PERIOD_S, DEFAULT_SAMPLE_RATE_HZ,
    MAX_INPUT_BYTES, SAMPLE_RATE_KEY, SAMPLE_RATE_RANGE_HZ, TIME_TOLERANCE_S,
};
pub use table1::{
    paper_table1, sustained_pass, table1_entry, table1_entry_with, table1_row, vso_minimum, Table1,
    Table1Entry, Table1Other, Table1Row, VsoMinimum,
};
