//! `iterdig field` then `iterdig dataset extract`, run as the built binary.

mod common;
use common::{argv, iterdig, rms, s, succeeds, tmp};

/// This file's temporary folders: `iterdig-extraction-<pid>-<name>`.
const P: &str = "extraction";

use iterdig_experiments::Context;

#[test]
fn cli_extract_on_a_field_log() {
    let dir = tmp(P, "field");
    let fdir = dir.join("field");
    succeeds(&argv(
        "field --soil sandy-clay-loam --passes 2 --out {}",
        &[s(&fdir)],
    ));
    let out = dir.join("ds").join("cut_X.csv");
    std::fs::create_dir_all(out.parent().unwrap()).unwrap();
    succeeds(&argv(
        "dataset extract {} --out {}",
        &[s(&fdir.join("field_log.csv")), s(&out)],
    ));
    let ds = iterdig_io::read_dataset(&out).expect("extracted dataset parses");
    let n = Context::builtin().unwrap().reference.joints.len();
    assert_eq!(ds.name, "X");
    assert_eq!(ds.passes.len(), 2);
    for p in &ds.passes {
        assert_eq!(p.len(), n, "pass length = reference length");
    }
    // In soil the disturbance is not zero (the bucket meets resistance).
    let r = rms(ds.passes[0].iter().flat_map(|v| v.iter().copied()));
    assert!(r > 1e-3, "soil disturbance of pass 1 is ~0 ({r})");
    let _ = std::fs::remove_dir_all(&dir);
}

const HEADER: &str = "pass,time_s,q_boom,q_stick,q_bucket,u_boom,u_stick,u_bucket";

fn good_rows() -> Vec<String> {
    (0..6)
        .map(|i| format!("1,{},0.5,-1.2,-0.8,0.1,-0.3,0.05", i as f64 / 100.0))
        .collect()
}

/// Writes a log with `rows` (data rows; line k+2 of the file is rows[k]), runs the
/// extraction and checks exit 2, file and line in the message, and no output.
fn check_rejected(tag: &str, rows: Vec<String>, bad_line: usize, words: &[&str]) {
    let dir = tmp(P, tag);
    let log = dir.join("log.csv");
    let mut text = String::from(HEADER);
    text.push('\n');
    for r in &rows {
        text.push_str(r);
        text.push('\n');
    }
    std::fs::write(&log, text).unwrap();
    let outdir = dir.join("out");
    std::fs::create_dir_all(&outdir).unwrap();
    let out = outdir.join("cut_Y.csv");
    let (c, so, e) = iterdig(&["dataset", "extract", s(&log), "--out", s(&out)]);
    assert_eq!(c, 2, "{tag}: exit code (stdout {so:?}, stderr {e:?})");
    assert!(
        e.contains(s(&log)),
        "{tag}: message does not name the file: {e}"
    );
    assert!(
        e.contains(&format!("line {bad_line}")),
        "{tag}: message does not name line {bad_line}: {e}"
    );
    for w in words {
        assert!(e.contains(w), "{tag}: message lacks {w:?}: {e}");
    }
    let left: Vec<_> = std::fs::read_dir(&outdir).unwrap().collect();
    assert!(left.is_empty(), "{tag}: something was written: {left:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn cli_extract_rejects_a_ragged_row() {
    let mut rows = good_rows();
    rows[3] = "1,0.03,0.5,-1.2,-0.8,0.1,-0.3".into(); // 7 fields instead of 8
    check_rejected("ragged", rows, 5, &["8 fields", "found 7"]);
}

#[test]
fn cli_extract_rejects_a_non_finite_value() {
    let mut rows = good_rows();
    rows[2] = "1,0.02,0.5,NaN,-0.8,0.1,-0.3,0.05".into();
    check_rejected("nan", rows, 4, &["q_stick", "not finite"]);
    let mut rows = good_rows();
    rows[4] = "1,0.04,0.5,-1.2,-0.8,inf,-0.3,0.05".into();
    check_rejected("inf", rows, 6, &["u_boom"]);
}

#[test]
fn cli_extract_rejects_out_of_order_time() {
    let mut rows = good_rows();
    rows[3] = "1,0.01,0.5,-1.2,-0.8,0.1,-0.3,0.05".into(); // 0.01 after 0.02
    check_rejected("order", rows, 5, &["out of order", "0.01", "0.02"]);
}
