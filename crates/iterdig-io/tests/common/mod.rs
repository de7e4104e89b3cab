//! Test helpers: fresh scratch folders under Cargo's per-target tmp dir.
#![allow(dead_code)]

use iterdig_io::IoError;
use std::fmt::Debug;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};

static N: AtomicU32 = AtomicU32::new(0);

/// A new, empty folder unique to this call.
pub fn scratch(tag: &str) -> PathBuf {
    let n = N.fetch_add(1, Ordering::Relaxed);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("iterdig-io-tests")
        .join(format!("{tag}-{}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes `text` to `dir/name` and returns the path.
pub fn file(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Names of the hidden (temporary) files in `dir`.
pub fn hidden_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect()
}

/// Asserts that `read` refuses `path` with a format error at `line` whose reason
/// contains `needle`, the message starting with the file and line.
pub fn assert_rejected_by<T: Debug>(
    read: impl FnOnce(&Path) -> Result<T, IoError>,
    path: &Path,
    line: u64,
    needle: &str,
) {
    let err = read(path).expect_err("must be rejected");
    let shown = err.to_string();
    assert_eq!(err.path(), path, "{shown}");
    assert_eq!(err.line(), Some(line), "{shown}");
    assert!(
        shown.starts_with(&format!("{}: line {line}: ", path.display())),
        "{shown}"
    );
    assert!(shown.contains(needle), "`{shown}` lacks `{needle}`");
}

/// For each case (file name, text, line, reason): `dir/name` holding `text` fails
/// `check` (a test file's `assert_rejects`) at `line` with `reason`.
pub fn assert_each_rejected(
    check: fn(&Path, u64, &str),
    dir: &Path,
    cases: &[(&str, &str, u64, &str)],
) {
    for &(name, text, line, reason) in cases {
        check(&file(dir, name, text), line, reason);
    }
}

/// Asserts that `dir` holds `n` entries and no hidden (temporary) file.
pub fn assert_entries_and_no_temp(dir: &Path, n: usize) {
    assert!(hidden_files(dir).is_empty(), "{:?}", hidden_files(dir));
    assert_eq!(std::fs::read_dir(dir).unwrap().count(), n);
}
