//! Disturbance extraction, eq. (11): u_dist = u_actual − F·y.
//!
//! Round trip: a KNOWN smooth command disturbance d is added at the servo input of a
//! soil-free pass of the `ct` controller (u_servo = u_sent + d, after the clamp, see
//! docs/control.md "Disturbance injection"), then (11) is applied to the measured
//! angles and the commands the controller sent.
//!
//! Sign: the plant moves as if it had received u_sent + d, so F·y ≈ u_sent + d and
//! u_dist = u_sent − F·y ≈ −d. The code follows the equation literally
//! (`estimate_disturbance` returns u_actual − F·y), so the recovered signal is **−d**.
//! (docs/control.md writes "u_dist = u_actual − F·y ≈ d" in its conventions section,
//! which is the opposite sign; the test asserts what the equation implies and also
//! checks that +d is far off, so a sign flip in the code would fail it.)
//!
//! The CLI part checks `iterdig dataset extract` on a log written by `iterdig field`
//! and its rejection of malformed logs.

use iterdig::experiment::{extract_disturbance, Context};
use iterdig_control::ControllerKind;
use iterdig_model::Joint3;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Known smooth disturbance: per joint a sum of low-frequency sines (≤ 0.9 Hz),
/// amplitude ~0.05–0.1 in normalised command units.
fn known_disturbance(n: usize, dt: f64) -> Vec<Joint3> {
    use std::f64::consts::TAU;
    (0..n)
        .map(|i| {
            let t = i as f64 * dt;
            Joint3::new(
                0.06 * (TAU * 0.25 * t + 0.3).sin() + 0.03 * (TAU * 0.7 * t).sin(),
                -0.05 * (TAU * 0.4 * t + 1.0).sin() + 0.04 * (TAU * 0.15 * t).cos(),
                0.04 * (TAU * 0.55 * t + 2.0).sin() + 0.03 * (TAU * 0.9 * t + 0.5).sin(),
            )
        })
        .collect()
}

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
    (s / n.max(1) as f64).sqrt()
}

/// Per joint: (RMS error of `est` vs `sign·d`, RMS of d) over the interior samples.
fn errors(est: &[Joint3], d: &[Joint3], sign: f64, skip: usize) -> [(f64, f64); 3] {
    let n = d.len();
    let idx = skip..n - skip;
    std::array::from_fn(|j| {
        let e = rms(idx.clone().map(|i| est[i][j] - sign * d[i][j]));
        let s = rms(idx.clone().map(|i| d[i][j]));
        (e, s)
    })
}

#[test]
fn extraction_recovers_a_known_servo_disturbance() {
    let ctx = Context::builtin().unwrap();
    let n = ctx.reference.joints.len();
    let dt = ctx.reference.joints.dt;
    assert!((dt - 0.01).abs() < 1e-12, "100 Hz reference");
    let d = known_disturbance(n, dt);
    let sim = ctx.simulator();
    let mut ctrl = ctx.controller(ControllerKind::Ct).unwrap();
    let log = sim
        .run_pass(ctrl.as_mut(), 1, 7, Some(&d), None)
        .expect("soil-free pass");
    assert_eq!(log.q_meas.len(), n);
    assert_eq!(log.u.len(), n);
    // The disturbance must have actually moved the arm: compare with the undisturbed pass.
    let mut ctrl0 = ctx.controller(ControllerKind::Ct).unwrap();
    let log0 = sim.run_pass(ctrl0.as_mut(), 1, 7, None, None).unwrap();
    let dev = rms((0..n).map(|i| (log.q[i] - log0.q[i]).norm()));
    assert!(dev > 1e-3, "the injected disturbance barely moved the arm ({dev} rad)");

    let est = extract_disturbance(ctx.machine.as_ref(), dt, &log.q_meas, &log.u);
    assert_eq!(est.len(), n);
    let skip = (0.3 / dt).round() as usize; // exclude the first/last 0.3 s
    let minus = errors(&est, &d, -1.0, skip);
    let plus = errors(&est, &d, 1.0, skip);
    for (j, name) in ["boom", "stick", "bucket"].iter().enumerate() {
        let (e, s) = minus[j];
        let (ep, _) = plus[j];
        println!(
            "{name:>6}: RMS(d) = {s:.5}, RMS(u_dist + d) = {e:.6} ({:.2} % of RMS(d)); RMS(u_dist − d) = {ep:.5}",
            100.0 * e / s
        );
        assert!(
            e < 0.05 * s,
            "{name}: extraction error {e} is not < 5 % of the signal RMS {s} (u_dist ≈ −d expected)"
        );
        assert!(
            ep > 1.5 * s,
            "{name}: u_dist is not of the sign −d (RMS(u_dist − d) = {ep}, RMS(d) = {s})"
        );
    }
}

#[test]
fn extraction_of_an_undisturbed_pass_is_near_zero() {
    // Without any disturbance, (11) recovers only model/noise residue: compare with the
    // amplitude used above (0.05–0.1) — it must be well below 5 % of it.
    let ctx = Context::builtin().unwrap();
    let n = ctx.reference.joints.len();
    let dt = ctx.reference.joints.dt;
    let mut ctrl = ctx.controller(ControllerKind::Ct).unwrap();
    let log = ctx.simulator().run_pass(ctrl.as_mut(), 1, 3, None, None).unwrap();
    let est = extract_disturbance(ctx.machine.as_ref(), dt, &log.q_meas, &log.u);
    let skip = 30;
    for j in 0..3 {
        let r = rms((skip..n - skip).map(|i| est[i][j]));
        println!("joint {j}: RMS(u_dist) of a free pass = {r:.6}");
        assert!(r < 0.002, "joint {j}: free-motion residue {r}");
    }
}

// ---------------------------------------------------------------- CLI

fn iterdig(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_iterdig"))
        .args(args)
        .output()
        .expect("run iterdig");
    (
        out.status.code().expect("exit code"),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("iterdig-extraction-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn cli_extract_on_a_field_log() {
    let dir = tmp("field");
    let fdir = dir.join("field");
    let (c, _, e) = iterdig(&["field", "--soil", "sandy-clay-loam", "--passes", "2", "--out", s(&fdir)]);
    assert_eq!(c, 0, "field failed: {e}");
    let out = dir.join("ds").join("cut_X.csv");
    std::fs::create_dir_all(out.parent().unwrap()).unwrap();
    let (c, _, e) = iterdig(&["dataset", "extract", s(&fdir.join("field_log.csv")), "--out", s(&out)]);
    assert_eq!(c, 0, "extract failed: {e}");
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
    let dir = tmp(tag);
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
    assert!(e.contains(s(&log)), "{tag}: message does not name the file: {e}");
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
    rows.swap(2, 3); // times 0.03 then 0.02
    check_rejected("order", rows, 4, &["out of order"]);
}
