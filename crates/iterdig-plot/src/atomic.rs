//! Atomic file writes: render to a temporary file in the target directory,
//! then rename it over the target. On failure the temporary file is removed.

use crate::PlotError;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// A temporary path next to `path`, hidden, unique within this process, and
/// keeping the extension of `path` (plotters' bitmap backend picks the
/// encoder from the extension).
pub(crate) fn temp_path_for(path: &Path) -> Result<PathBuf, PlotError> {
    let name = path
        .file_name()
        .ok_or_else(|| PlotError::InvalidFigure(format!("not a file path: {}", path.display())))?;
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut tmp = format!(
        ".{}.tmp-{}-{}",
        name.to_string_lossy(),
        std::process::id(),
        n
    );
    if let Some(ext) = path.extension() {
        tmp.push('.');
        tmp.push_str(&ext.to_string_lossy());
    }
    Ok(match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir.join(tmp),
        _ => PathBuf::from(tmp),
    })
}

/// Run `produce` to create the file at a temporary path, then rename it to
/// `path`. Nothing is left behind on failure.
pub(crate) fn atomic_with(
    path: &Path,
    produce: impl FnOnce(&Path) -> Result<(), PlotError>,
) -> Result<(), PlotError> {
    let tmp = temp_path_for(path)?;
    let result = produce(&tmp).and_then(|()| {
        // Make the content durable before it becomes visible under its name.
        fs::File::open(&tmp)
            .and_then(|f| f.sync_all())
            .map_err(|e| PlotError::io(&tmp, e))?;
        fs::rename(&tmp, path).map_err(|e| PlotError::io(path, e))
    });
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Write `bytes` to `path` atomically (temporary file in the same directory,
/// `fsync`, rename). On error no file is left behind and `path` is untouched.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), PlotError> {
    atomic_with(path, |tmp| {
        let mut f = fs::File::create(tmp).map_err(|e| PlotError::io(tmp, e))?;
        f.write_all(bytes).map_err(|e| PlotError::io(tmp, e))?;
        f.sync_all().map_err(|e| PlotError::io(tmp, e))
    })
}
