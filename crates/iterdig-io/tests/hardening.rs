//! Issue 10, the reader/writer classes: inputs that are not regular files, the size
//! limit, line numbers under every line ending, the dataset-name rule shared by writers
//! and the folder reader, same-file refusal and escaped names.

mod common;

use std::path::Path;

use common::{file, hidden_files, scratch};
use iterdig_io::{
    check_dataset_path, ensure_not_input, escape_control, read_dataset, read_dataset_dir,
    read_field_log, read_terrain, write_dataset, Dataset, IoError, MAX_INPUT_BYTES,
};

const H: &str = "pass,time_s,boom,stick,bucket";

fn ds1() -> Dataset {
    Dataset::new("Q", vec![vec![[0.0; 3]; 3]])
}

fn assert_invalid(err: &IoError, path: &Path, needle: &str) {
    let shown = err.to_string();
    assert!(matches!(err, IoError::Invalid { .. }), "{shown}");
    assert_eq!(err.path(), path, "{shown}");
    assert!(shown.contains(needle), "`{shown}` lacks `{needle}`");
}

/// Both readers of a pass file refuse `path` before parsing it: the dataset reader with
/// a message containing `dataset_needle`, the field-log reader with `log_needle`.
fn assert_both_readers_refuse(path: &Path, dataset_needle: &str, log_needle: &str) {
    assert_invalid(&read_dataset(path).unwrap_err(), path, dataset_needle);
    assert_invalid(&read_field_log(path).unwrap_err(), path, log_needle);
}

#[test]
fn dev_zero_is_refused_without_reading() {
    let p = Path::new("/dev/zero");
    if !p.exists() {
        return;
    }
    assert_both_readers_refuse(
        p,
        "a character device, not a regular file",
        "not a regular file",
    );
    assert_invalid(&read_terrain(p).unwrap_err(), p, "not a regular file");
    // Through a symlink too (the check follows links).
    let dir = scratch("h-zero");
    let link = dir.join("cut_Z.csv");
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(p, &link).unwrap();
        assert_invalid(&read_dataset(&link).unwrap_err(), &link, "character device");
        assert_invalid(
            &read_dataset_dir(&dir).unwrap_err(),
            &link,
            "character device",
        );
    }
}

#[test]
fn fifo_is_refused_without_blocking() {
    let dir = scratch("h-fifo");
    let p = dir.join("cut_F.csv");
    let made = std::process::Command::new("mkfifo").arg(&p).status();
    if !made.is_ok_and(|s| s.success()) {
        return; // no mkfifo on this platform
    }
    // Opening a FIFO without a writer would block forever: the check comes first.
    assert_both_readers_refuse(&p, "a FIFO (named pipe)", "FIFO");
    assert_invalid(&read_dataset_dir(&dir).unwrap_err(), &p, "FIFO");
}

#[test]
fn folder_as_input_is_refused() {
    let dir = scratch("h-dir");
    assert_both_readers_refuse(&dir, "a folder, not a regular file", "a folder");
}

#[test]
fn files_over_the_size_limit_are_refused_before_reading() {
    let dir = scratch("h-big");
    let p = file(&dir, "cut_B.csv", &format!("{H}\n1,0,0,0,0\n"));
    // A sparse file: no disk space used, nothing is read.
    let f = std::fs::OpenOptions::new().write(true).open(&p).unwrap();
    f.set_len(MAX_INPUT_BYTES + 1).unwrap();
    drop(f);
    assert_both_readers_refuse(&p, "more than the readers' limit", "2 GiB");
}

/// Python's csv writer ends lines with `\r\n`: errors must still name the file line.
#[test]
fn line_numbers_are_right_with_crlf_blank_lines_and_quoted_breaks() {
    let dir = scratch("h-crlf");
    // (file name, text after the header, line of the bad value)
    for (name, rows, line) in [
        (
            "lf.csv",
            "\n1,0,0,0,0\n1,0.01,0,0,0\n1,0.02,0,0,0\n1,0.03,x,0,0\n",
            5,
        ),
        (
            "crlf.csv",
            "\r\n1,0,0,0,0\r\n1,0.01,0,0,0\r\n1,0.02,0,0,0\r\n1,0.03,x,0,0\r\n",
            5,
        ),
        ("blank.csv", "\r\n\r\n1,0,0,0,0\r\n\r\n1,0.01,x,0,0\r\n", 5),
        ("blank_lf.csv", "\n\n1,0,0,0,0\n\n\n1,0.01,x,0,0\n", 6),
    ] {
        let p = &file(&dir, name, &format!("{H}{rows}"));
        let err = read_dataset(p).unwrap_err();
        assert_eq!(err.line(), Some(line), "{}: {err}", p.display());
        assert!(
            err.to_string()
                .contains(&format!("line {line}: boom = `x`")),
            "{err}"
        );
    }
    // A field log whose extra column holds a quoted line break: the next rows' lines
    // are file lines, not record counts.
    let log = file(
        &dir,
        "log.csv",
        "pass,time_s,q_boom,q_stick,q_bucket,u_boom,u_stick,u_bucket,note\r\n\
         1,0,0,0,0,0,0,0,\"two\r\nlines\"\r\n\
         1,0.01,0,0,0,0,0,x,ok\r\n",
    );
    let err = read_field_log(&log).unwrap_err();
    assert_eq!(err.line(), Some(4), "{err}");
    // Field-count errors too.
    let short = file(
        &dir,
        "short.csv",
        &format!("{H}\r\n1,0,0,0,0\r\n1,0.01,0,0\r\n"),
    );
    assert_eq!(read_dataset(&short).unwrap_err().line(), Some(3));
}

#[test]
fn writers_enforce_the_folder_readers_name_rule() {
    let dir = scratch("h-names");
    for bad in [
        "cut_Q",
        "cut_R.CSV",
        "cut_a b$c;d.csv",
        "cut_.csv",
        "Q.csv",
        "cut_.hidden.csv",
        "cut_\u{1b}[31mRED.csv",
    ] {
        let p = dir.join(bad);
        let err = write_dataset(&p, &ds1()).unwrap_err();
        assert!(matches!(err, IoError::Invalid { .. }), "{bad}: {err}");
        assert!(check_dataset_path(&p).is_err(), "{bad}");
        assert!(!p.exists(), "{bad} was written");
    }
    assert!(hidden_files(&dir).is_empty());
    // Whatever a writer accepts, the folder reader finds under the same name.
    for good in ["A", "cut_1", "x-y.z_2"] {
        let p = dir.join(format!("cut_{good}.csv"));
        assert_eq!(check_dataset_path(&p).unwrap(), good);
        write_dataset(&p, &ds1()).unwrap();
    }
    let names: Vec<String> = read_dataset_dir(&dir)
        .unwrap()
        .into_iter()
        .map(|d| d.name)
        .collect();
    assert_eq!(names, ["A", "cut_1", "x-y.z_2"]);
}

#[test]
fn folder_entries_that_claim_to_be_datasets_are_reported_by_name() {
    let ok = format!("{H}\n1,0,0,0,0\n");
    // A folder named like a dataset.
    let dir = scratch("h-entry-dir");
    file(&dir, "cut_A.csv", &ok);
    std::fs::create_dir(dir.join("cut_D.csv")).unwrap();
    assert_invalid(
        &read_dataset_dir(&dir).unwrap_err(),
        &dir.join("cut_D.csv"),
        "is a folder",
    );
    // Names outside the rule.
    for bad in [
        "cut_R.CSV",
        "cut_a b$c;d.csv",
        "CUT_X.csv",
        "cut_Q",
        "cut_\u{1b}[31mRED\u{1b}[0m.csv",
    ] {
        let dir = scratch("h-entry-name");
        file(&dir, "cut_A.csv", &ok);
        let p = file(&dir, bad, &ok);
        let err = read_dataset_dir(&dir).unwrap_err();
        assert_eq!(err.path(), p, "{bad}: {err}");
        assert!(!err.to_string().contains('\u{1b}'), "raw ESC in `{err}`");
    }
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        // A broken symlink.
        let dir = scratch("h-entry-link");
        file(&dir, "cut_A.csv", &ok);
        let link = dir.join("cut_L.csv");
        std::os::unix::fs::symlink(dir.join("gone.csv"), &link).unwrap();
        assert_invalid(
            &read_dataset_dir(&dir).unwrap_err(),
            &link,
            "broken symbolic link",
        );
        // A non-UTF-8 name.
        let dir = scratch("h-entry-utf8");
        file(&dir, "cut_A.csv", &ok);
        let raw = dir.join(std::ffi::OsStr::from_bytes(b"cut_\xff.csv"));
        std::fs::write(&raw, &ok).unwrap();
        assert_invalid(
            &read_dataset_dir(&dir).unwrap_err(),
            &raw,
            "not valid UTF-8",
        );
    }
    // No dataset at all: the message lists what the folder holds.
    let dir = scratch("h-entry-none");
    file(&dir, "notes.txt", "x");
    std::fs::create_dir(dir.join("sub")).unwrap();
    let err = read_dataset_dir(&dir).unwrap_err();
    assert!(
        err.to_string()
            .contains("it holds 2 other entries: `notes.txt`, `sub`"),
        "{err}"
    );
}

#[test]
fn an_output_that_is_an_input_is_refused_by_identity() {
    let dir = scratch("h-same");
    let a = file(&dir, "cut_X.csv", "x");
    let b = file(&dir, "cut_Y.csv", "y");
    let other_spelling = dir.join(".").join("cut_X.csv");
    let err = ensure_not_input(&other_spelling, &[&b, &a]).unwrap_err();
    assert!(
        err.to_string().contains("is the same file as the input"),
        "{err}"
    );
    ensure_not_input(&b, &[&a]).unwrap();
    ensure_not_input(&dir.join("new.csv"), &[&a]).unwrap();
    ensure_not_input(&a, &[&dir.join("absent.csv")]).unwrap();
    let hard = dir.join("hard.csv");
    std::fs::hard_link(&a, &hard).unwrap();
    assert!(ensure_not_input(&hard, &[&a]).is_err());
    #[cfg(unix)]
    {
        let soft = dir.join("soft.csv");
        std::os::unix::fs::symlink(&a, &soft).unwrap();
        assert!(ensure_not_input(&a, &[&soft]).is_err());
    }
    assert_eq!(std::fs::read_to_string(&a).unwrap(), "x");
}

#[test]
fn control_characters_never_reach_the_terminal_raw() {
    assert_eq!(escape_control("cut_A"), "cut_A");
    assert_eq!(
        escape_control("cut_\u{1b}[31mRED\u{1b}[0m\r\n\t\u{7f}\u{9b}"),
        "cut_\\u{1b}[31mRED\\u{1b}[0m\\r\\n\\t\\u{7f}\\u{9b}"
    );
    assert_eq!(escape_control("Grüße ✓"), "Grüße ✓");
    let dir = scratch("h-esc");
    let p = file(
        &dir,
        "cut_\u{1b}[31mRED\u{1b}[0m.csv",
        &format!("{H}\n1,0,x,0,0\n"),
    );
    let shown = read_dataset(&p).unwrap_err().to_string();
    assert!(!shown.chars().any(char::is_control), "{shown:?}");
    assert!(
        shown.contains("cut_\\u{1b}[31mRED\\u{1b}[0m.csv: line 2"),
        "{shown}"
    );
}
