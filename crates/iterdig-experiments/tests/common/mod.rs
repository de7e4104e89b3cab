//! Helpers shared by the experiments' test files (`mod common;`): the workspace root
//! and the shipped paper cuts. Each file uses some of them.
#![allow(dead_code)]

use iterdig_io::Dataset;
use std::path::{Path, PathBuf};

/// The workspace root (where `data/` and `configs/` are).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The shipped paper cuts A–D (`data/paper/cut_*.csv`), in that order.
pub fn paper_cuts() -> Vec<Dataset> {
    let dir = root().join("data/paper");
    ["A", "B", "C", "D"]
        .iter()
        .map(|c| iterdig_io::read_dataset(dir.join(format!("cut_{c}.csv"))).unwrap())
        .collect()
}
