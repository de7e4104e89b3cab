mod common;

use std::io;

use common::{assert_entries_and_no_temp, hidden_files, scratch};
use iterdig_io::{write_atomic, write_atomic_with, IoError};

#[test]
fn success_writes_content_and_leaves_no_temp_file() {
    let dir = scratch("atomic-ok");
    let p = dir.join("out.csv");
    write_atomic(&p, b"hello\n").unwrap();
    assert_eq!(std::fs::read(&p).unwrap(), b"hello\n");
    write_atomic_with(&p, |w| {
        w.write_all(b"new ")?;
        write!(w, "{}", 42)
    })
    .unwrap();
    assert_eq!(std::fs::read_to_string(&p).unwrap(), "new 42");
    assert_entries_and_no_temp(&dir, 1);
}

#[test]
fn failing_writer_removes_temp_and_keeps_existing_file() {
    let dir = scratch("atomic-fail");
    let p = dir.join("keep.csv");
    std::fs::write(&p, "old content\n").unwrap();
    let err = write_atomic_with(&p, |w| {
        w.write_all(&vec![b'x'; 100_000])?; // more than the buffer: reaches the temp file
        Err(io::Error::other("simulated failure"))
    })
    .unwrap_err();
    assert!(matches!(err, IoError::Io { .. }));
    assert_eq!(err.path(), p.as_path());
    assert!(err.to_string().contains("simulated failure"), "{err}");
    assert_eq!(std::fs::read_to_string(&p).unwrap(), "old content\n");
    assert_entries_and_no_temp(&dir, 1);
}

#[test]
fn failing_writer_creates_nothing_when_target_absent() {
    let dir = scratch("atomic-fail-new");
    let p = dir.join("never.csv");
    write_atomic_with(&p, |_| Err(io::Error::other("no"))).unwrap_err();
    assert!(!p.exists());
    assert_entries_and_no_temp(&dir, 0);
}

#[test]
fn missing_directory_is_an_io_error_for_the_target() {
    let dir = scratch("atomic-nodir");
    let p = dir.join("no/such/dir/f.csv");
    let err = write_atomic(&p, b"x").unwrap_err();
    assert!(matches!(err, IoError::Io { .. }));
    assert_eq!(err.path(), p.as_path());
    assert!(err.line().is_none());
}

#[test]
fn path_without_file_name_is_rejected() {
    let err = write_atomic("..", b"x").unwrap_err();
    assert!(matches!(err, IoError::Invalid { .. }), "{err}");
}

#[test]
fn replaces_a_longer_existing_file_completely() {
    let dir = scratch("atomic-replace");
    let p = dir.join("f.txt");
    std::fs::write(&p, "a much longer old content\n").unwrap();
    write_atomic(&p, b"new\n").unwrap();
    assert_eq!(std::fs::read(&p).unwrap(), b"new\n");
    assert!(hidden_files(&dir).is_empty());
}
