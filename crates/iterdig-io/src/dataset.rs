//! The disturbance DATASET format: the per-pass disturbances `u_dist` of one cut, eq. (11)
//! of Maeda & Rye (2012), replayed into the simulated servo valves.
//!
//! A CSV file with the header (exactly) `pass,time_s,boom,stick,bucket`; one row per
//! sample; `pass` an integer numbered from 1, consecutive and non-decreasing; `time_s`
//! restarting at 0 in every pass and sampled at 100 Hz (`time_s = i/100 ± 1e-6 s`);
//! `boom, stick, bucket` the disturbance in normalised valve-command units (finite).
//! A dataset FOLDER holds one file per cut, `cut_<NAME>.csv`. See `docs/formats.md`.

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::atomic::write_atomic_with;
use crate::table::{check_dt, parse_finite, parse_pass, sample_time, CsvFile, PassClock};
use crate::{IoError, SAMPLE_PERIOD_S};

/// Header of a dataset file.
pub const DATASET_HEADER: &str = "pass,time_s,boom,stick,bucket";
/// File-name prefix of the dataset files in a dataset folder.
pub const DATASET_FILE_PREFIX: &str = "cut_";
/// File-name extension of dataset files.
pub const DATASET_FILE_EXT: &str = "csv";

const COLUMNS: [&str; 5] = ["pass", "time_s", "boom", "stick", "bucket"];

/// The disturbances of one cut: `passes[k][i]` is `[boom, stick, bucket]` of pass
/// `k + 1` at time `i·dt`, normalised valve-command units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Dataset {
    /// Name of the cut (`NAME` of `cut_NAME.csv`).
    pub name: String,
    /// Sample period, s (always 0.01 in this format).
    pub dt: f64,
    /// One vector of samples per pass, in pass order.
    pub passes: Vec<Vec<[f64; 3]>>,
}

impl Dataset {
    /// A dataset at the format's 100 Hz.
    pub fn new(name: impl Into<String>, passes: Vec<Vec<[f64; 3]>>) -> Self {
        Self {
            name: name.into(),
            dt: SAMPLE_PERIOD_S,
            passes,
        }
    }

    /// File name of this dataset in a dataset folder, `cut_<name>.csv`.
    pub fn file_name(&self) -> String {
        dataset_file_name(&self.name)
    }
}

/// `cut_<name>.csv`.
pub fn dataset_file_name(name: &str) -> String {
    format!("{DATASET_FILE_PREFIX}{name}.{DATASET_FILE_EXT}")
}

/// Dataset name implied by a file path: the file stem, without a `cut_` prefix.
fn name_from_path(path: &Path) -> String {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    match stem.strip_prefix(DATASET_FILE_PREFIX) {
        Some(rest) if !rest.is_empty() => rest.to_string(),
        _ => stem,
    }
}

/// Reads and validates one dataset file. The name is the file stem without its `cut_`
/// prefix (`data/cut_A.csv` → `A`).
///
/// Rejected, with file, line and reason: empty file, wrong header, header without data
/// rows, wrong field count, unparsable or non-finite number, pass not starting at 1,
/// skipping or going backwards, time not starting at 0 in a pass, time out of order or
/// not on the 100 Hz grid.
pub fn read_dataset(path: impl AsRef<Path>) -> Result<Dataset, IoError> {
    let path = path.as_ref();
    let mut csv = CsvFile::open(path)?;
    let (hline, header) = csv.header(DATASET_HEADER)?;
    if header != COLUMNS {
        return Err(csv.err(
            hline,
            format!(
                "header `{}` but expected exactly `{DATASET_HEADER}`",
                header.join(",")
            ),
        ));
    }
    let mut clock = PassClock::new(1);
    let mut passes: Vec<Vec<[f64; 3]>> = Vec::new();
    let mut last_line = hline;
    while let Some(line) = csv.next_record()? {
        last_line = line;
        csv.expect_fields(line, COLUMNS.len(), DATASET_HEADER)?;
        let row = parse_row(&csv.rec).map_err(|r| csv.err(line, r))?;
        let (pass, time_text, time, values) = row;
        let new_pass = clock
            .advance(pass, time_text, time)
            .map_err(|r| csv.err(line, r))?;
        if new_pass {
            passes.push(Vec::new());
        }
        passes.last_mut().expect("a pass was opened").push(values);
    }
    if passes.is_empty() {
        return Err(csv.err(
            last_line + 1,
            "no data rows after the header (a dataset needs at least one sample)",
        ));
    }
    Ok(Dataset {
        name: name_from_path(path),
        dt: SAMPLE_PERIOD_S,
        passes,
    })
}

type Row<'a> = (u64, &'a str, f64, [f64; 3]);

fn parse_row(rec: &csv::StringRecord) -> Result<Row<'_>, String> {
    let pass = parse_pass(&rec[0])?;
    let time = parse_finite(&rec[1], COLUMNS[1])?;
    let mut v = [0.0; 3];
    for (j, slot) in v.iter_mut().enumerate() {
        *slot = parse_finite(&rec[2 + j], COLUMNS[2 + j])?;
    }
    Ok((pass, &rec[1], time, v))
}

/// Checks that a dataset can be written: 100 Hz, at least one pass, no empty pass,
/// finite values.
fn validate(ds: &Dataset) -> Result<(), String> {
    check_dt(ds.dt)?;
    if ds.passes.is_empty() {
        return Err("dataset has no pass".into());
    }
    for (k, pass) in ds.passes.iter().enumerate() {
        if pass.is_empty() {
            return Err(format!("pass {} has no sample", k + 1));
        }
        for (i, v) in pass.iter().enumerate() {
            if let Some(j) = v.iter().position(|x| !x.is_finite()) {
                return Err(format!(
                    "pass {}, sample {i}: {} = {} is not finite",
                    k + 1,
                    COLUMNS[2 + j],
                    v[j]
                ));
            }
        }
    }
    Ok(())
}

/// The file content of a dataset (no validation). Floats use Rust's shortest
/// round-trip formatting, so reading back gives bit-identical values and rewriting
/// gives identical bytes.
fn render(ds: &Dataset, w: &mut dyn Write) -> std::io::Result<()> {
    let mut line = String::with_capacity(96);
    writeln!(w, "{DATASET_HEADER}")?;
    for (k, pass) in ds.passes.iter().enumerate() {
        for (i, v) in pass.iter().enumerate() {
            line.clear();
            let _ = writeln!(
                line,
                "{},{},{},{},{}",
                k + 1,
                sample_time(i),
                v[0],
                v[1],
                v[2]
            );
            w.write_all(line.as_bytes())?;
        }
    }
    Ok(())
}

/// Writes a dataset file atomically (the name field is not stored: the file name
/// carries it). Fails without touching `path` if the dataset is not at 100 Hz, has no
/// pass, an empty pass or a non-finite value.
pub fn write_dataset(path: impl AsRef<Path>, ds: &Dataset) -> Result<(), IoError> {
    let path = path.as_ref();
    validate(ds).map_err(|r| IoError::invalid(path, r))?;
    write_atomic_with(path, |w| render(ds, w))
}

/// Checks a dataset name for use in `cut_<NAME>.csv`.
fn check_name(name: &str) -> Result<(), String> {
    let ok = !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
    if ok {
        Ok(())
    } else {
        Err(format!(
            "dataset name `{name}` is not usable in a file name (use letters, digits, `_`, `-`, `.`; not empty, not starting with `.`)"
        ))
    }
}

/// Writes every dataset as `dir/cut_<name>.csv` (atomic per file), creating `dir`.
/// Returns the paths written. Names must be non-empty, unique, of letters, digits,
/// `_`, `-`, `.`, and not start with `.`; all are checked before anything is written.
pub fn write_dataset_dir(
    dir: impl AsRef<Path>,
    datasets: &[Dataset],
) -> Result<Vec<PathBuf>, IoError> {
    let dir = dir.as_ref();
    let mut names: Vec<&str> = Vec::with_capacity(datasets.len());
    for ds in datasets {
        let path = dir.join(ds.file_name());
        check_name(&ds.name).map_err(|r| IoError::invalid(&path, r))?;
        if names.contains(&ds.name.as_str()) {
            return Err(IoError::invalid(
                &path,
                format!("dataset name `{}` given twice", ds.name),
            ));
        }
        names.push(&ds.name);
        validate(ds).map_err(|r| IoError::invalid(&path, r))?;
    }
    std::fs::create_dir_all(dir).map_err(|e| IoError::io(dir, e))?;
    datasets
        .iter()
        .map(|ds| {
            let path = dir.join(ds.file_name());
            write_dataset(&path, ds)?;
            Ok(path)
        })
        .collect()
}

/// Reads every `cut_<NAME>.csv` of a dataset folder, sorted by name. Other files are
/// ignored. Errors: the folder cannot be listed, holds no `cut_*.csv`, a file is named
/// `cut_.csv` (empty name), or any file is invalid (see [`read_dataset`]).
pub fn read_dataset_dir(dir: impl AsRef<Path>) -> Result<Vec<Dataset>, IoError> {
    let dir = dir.as_ref();
    let entries = std::fs::read_dir(dir).map_err(|e| IoError::io(dir, e))?;
    let mut found: Vec<(String, PathBuf)> = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| IoError::io(dir, e))?;
        let path = entry.path();
        let Some(file_name) = path.file_name().and_then(|n| n.to_str()) else {
            continue;
        };
        let Some(name) = file_name
            .strip_prefix(DATASET_FILE_PREFIX)
            .and_then(|rest| rest.strip_suffix(".csv"))
        else {
            continue;
        };
        if !path.is_file() {
            continue;
        }
        if name.is_empty() {
            return Err(IoError::invalid(
                &path,
                "dataset file has an empty name (expected `cut_<NAME>.csv`)",
            ));
        }
        found.push((name.to_string(), path));
    }
    if found.is_empty() {
        return Err(IoError::invalid(
            dir,
            "no dataset file `cut_<NAME>.csv` in this folder",
        ));
    }
    found.sort_by(|a, b| a.0.cmp(&b.0));
    found
        .into_iter()
        .map(|(name, path)| {
            let mut ds = read_dataset(&path)?;
            ds.name = name;
            Ok(ds)
        })
        .collect()
}
