mod common;

use std::path::Path;

use common::{assert_each_rejected, assert_rejected_by, file, hidden_files, scratch};
use iterdig_io::{
    read_field_log, read_terrain, write_field_log, write_terrain, FieldLog, IoError, PassLog,
    TerrainRow, FIELD_LOG_COLUMNS,
};

fn pass(n: usize, offset: f64, qd: bool, tip: bool, soil: bool) -> PassLog {
    let mut p = PassLog::new(qd, tip, soil);
    for i in 0..n {
        let t = i as f64 / 100.0;
        p.time.push(t);
        p.q.push([offset + t, -0.5 * t, 0.1 + t * t]);
        p.u.push([0.3, -0.2 * t, 1.0 / 3.0]);
        if let Some(v) = p.qd.as_mut() {
            v.push([1.0, -0.5, 2.0 * t]);
        }
        if let Some(v) = p.tip.as_mut() {
            v.push([2.5 - t, -0.25]);
        }
        if let Some(v) = p.soil_force.as_mut() {
            v.push([-1234.5, 678.25e-3]);
        }
    }
    p
}

fn assert_rejects(path: &Path, line: u64, needle: &str) {
    assert_rejected_by(|p| read_field_log(p), path, line, needle);
}

const REQ: &str = "pass,time_s,q_boom,q_stick,q_bucket,u_boom,u_stick,u_bucket\n";

#[test]
fn full_log_round_trip_values_and_bytes() {
    let dir = scratch("log-rt");
    let p = dir.join("log.csv");
    let log = FieldLog {
        passes: vec![
            pass(5, 0.0, true, true, true),
            pass(3, 0.2, true, true, true),
        ],
    };
    write_field_log(&p, &log).unwrap();
    let text = std::fs::read_to_string(&p).unwrap();
    assert_eq!(text.lines().next().unwrap(), FIELD_LOG_COLUMNS.join(","));
    let back = read_field_log(&p).unwrap();
    assert_eq!(back, log);
    let p2 = dir.join("log2.csv");
    write_field_log(&p2, &back).unwrap();
    assert_eq!(std::fs::read_to_string(&p2).unwrap(), text);
    assert!(hidden_files(&dir).is_empty());
}

#[test]
fn required_only_round_trip_and_header() {
    let dir = scratch("log-req");
    let p = dir.join("log.csv");
    let log = FieldLog {
        passes: vec![pass(4, 0.0, false, false, false)],
    };
    write_field_log(&p, &log).unwrap();
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(text.starts_with(REQ), "{text}");
    let back = read_field_log(&p).unwrap();
    assert_eq!(back, log);
    assert!(
        back.passes[0].qd.is_none()
            && back.passes[0].tip.is_none()
            && back.passes[0].soil_force.is_none()
    );
    // Only the tip group.
    let log = FieldLog {
        passes: vec![pass(2, 0.0, false, true, false)],
    };
    write_field_log(&p, &log).unwrap();
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(
        text.starts_with(
            "pass,time_s,q_boom,q_stick,q_bucket,u_boom,u_stick,u_bucket,tip_x,tip_z\n"
        ),
        "{text}"
    );
    assert_eq!(read_field_log(&p).unwrap(), log);
}

#[test]
fn any_column_order_and_unknown_columns_are_accepted() {
    let dir = scratch("log-real");
    let text =
        "stamp_ns,u_bucket,q_boom,operator,pass,time_s,q_stick,q_bucket,u_boom,u_stick,pump_bar\n\
                1700000000,0.3,0.1,\"Smith, J.\",1,0,0.2,0.3,0.1,0.2,210.5\n\
                1700000010,0.31,0.11,n/a,1,0.01,0.21,0.31,0.11,0.21,NaN\n";
    let p = file(&dir, "real.csv", text);
    let log = read_field_log(&p).unwrap();
    assert_eq!(log.passes.len(), 1);
    let ps = &log.passes[0];
    assert_eq!(ps.time, vec![0.0, 0.01]);
    assert_eq!(ps.q, vec![[0.1, 0.2, 0.3], [0.11, 0.21, 0.31]]);
    assert_eq!(ps.u, vec![[0.1, 0.2, 0.3], [0.11, 0.21, 0.31]]);
    assert!(ps.qd.is_none() && ps.tip.is_none() && ps.soil_force.is_none());
    assert_eq!(ps.dt, 0.01);
}

#[test]
fn rejects_missing_incomplete_or_repeated_columns() {
    let dir = scratch("log-missing");
    assert_each_rejected(
        assert_rejects,
        &dir,
        &[
            ("m.csv", "pass,time_s,q_boom,q_stick,q_bucket,u_boom,u_bucket\n1,0,0,0,0,0,0\n", 1, "missing required column(s) `u_stick` (required, any order: `pass,time_s,q_boom,q_stick,q_bucket,u_boom,u_stick,u_bucket`)"),
            ("e.csv", "", 1, "empty file: expected the header `pass,time_s,q_boom"),
            ("h.csv", REQ, 2, "no data rows after the header"),
            ("g.csv", "pass,time_s,q_boom,q_stick,q_bucket,u_boom,u_stick,u_bucket,qd_boom,qd_bucket\n1,0,0,0,0,0,0,0,0,0\n", 1, "incomplete optional columns: `qd_boom`, `qd_bucket` present but `qd_stick` missing (give all of `qd_boom,qd_stick,qd_bucket` or none)"),
            ("d.csv", "pass,time_s,q_boom,q_stick,q_bucket,u_boom,u_stick,u_bucket,q_boom\n1,0,0,0,0,0,0,0,0\n", 1, "column `q_boom` appears twice (columns 3 and 9)"),
        ],
    );
}

#[test]
fn rejects_bad_rows_and_applies_the_dataset_pass_and_time_rules() {
    let dir = scratch("log-clock");
    assert_each_rejected(
        assert_rejects,
        &dir,
        &[
            ("r.csv", &format!("{REQ}1,0,0,0,0,0,0,0\n1,0.01,0,0,0,0,0\n"), 3, "expected 8 fields"),
            ("n.csv", &format!("{REQ}1,0,0,zero,0,0,0,0\n"), 2, "q_stick = `zero` is not a number"),
            ("f.csv", &format!("{REQ}1,0,0,0,0,0,0,inf\n"), 2, "u_bucket = inf is not finite"),
            ("qd.csv", "pass,time_s,q_boom,q_stick,q_bucket,qd_boom,qd_stick,qd_bucket,u_boom,u_stick,u_bucket\n1,0,0,0,0,0,NaN,0,0,0,0\n", 2, "qd_stick = NaN is not finite"),
            (
                "a.csv",
                &format!("{REQ}2,0,0,0,0,0,0,0\n"),
                2,
                "pass = 2 but the first pass must be 1",
            ),
            (
                "b.csv",
                &format!("{REQ}1,0,0,0,0,0,0,0\n3,0,0,0,0,0,0,0\n"),
                3,
                "passes must be consecutive (pass 2 is missing)",
            ),
            (
                "c.csv",
                &format!("{REQ}1,0,0,0,0,0,0,0\n2,0,0,0,0,0,0,0\n1,0.01,0,0,0,0,0,0\n"),
                4,
                "must not go backwards",
            ),
            (
                "d.csv",
                &format!("{REQ}1,0,0,0,0,0,0,0\n2,0.5,0,0,0,0,0,0\n"),
                3,
                "time_s = 0.5 but a pass must start at time 0 (pass 2)",
            ),
            (
                "e.csv",
                &format!("{REQ}1,0,0,0,0,0,0,0\n1,0.015,0,0,0,0,0,0\n"),
                3,
                "time_s = 0.015 but expected 0.01 (100 Hz sampling, pass 1)",
            ),
            (
                "f.csv",
                &format!("{REQ}1,0,0,0,0,0,0,0\n1,-0.01,0,0,0,0,0,0\n"),
                3,
                "is not after the previous time 0 (out of order; expected 0.01, pass 1)",
            ),
        ],
    );
}

#[test]
fn write_rejects_inconsistent_logs_without_touching_the_file() {
    let dir = scratch("log-write-invalid");
    let p = file(&dir, "log.csv", "precious\n");
    let mut short_u = pass(3, 0.0, false, false, false);
    short_u.u.pop();
    let mut bad_time = pass(3, 0.0, false, false, false);
    bad_time.time[2] = 0.025;
    let mut nan = pass(3, 0.0, true, false, false);
    nan.qd.as_mut().unwrap()[1][2] = f64::NAN;
    let mut slow = pass(3, 0.0, false, false, false);
    slow.dt = 0.0;
    let mut mixed = vec![
        pass(3, 0.0, false, false, false),
        pass(3, 0.0, false, false, false),
    ];
    mixed[1].dt = 0.005;
    mixed[1].time = vec![0.0, 0.005, 0.01];
    let cases = vec![
        (
            vec![
                pass(2, 0.0, true, false, false),
                pass(2, 0.0, false, false, false),
            ],
            "pass 2 has optional channels",
        ),
        (vec![short_u], "pass 1: u has 2 samples but time has 3"),
        (
            vec![bad_time],
            "pass 1: time[2] = 0.025 but expected 0.02 (100 Hz sampling)",
        ),
        (vec![nan], "pass 1 holds a non-finite value"),
        (vec![slow], "pass 1: dt = 0 s is not a sample period"),
        (
            mixed,
            "pass 2: dt = 0.005 s but pass 1 has dt = 0.01 s; all passes of a log share one rate",
        ),
        (
            vec![PassLog::new(false, false, false)],
            "pass 1 has no sample",
        ),
        (vec![], "field log has no pass"),
    ];
    for (passes, needle) in cases {
        let err = write_field_log(&p, &FieldLog { passes }).unwrap_err();
        assert!(matches!(err, IoError::Invalid { .. }), "{err}");
        assert!(err.to_string().contains(needle), "`{err}` lacks `{needle}`");
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "precious\n");
    }
    assert!(hidden_files(&dir).is_empty());
}

fn terrain() -> Vec<TerrainRow> {
    let row = |pass, x_m, z_m, s: &str| TerrainRow {
        pass,
        x_m,
        z_m,
        state: s.into(),
    };
    vec![
        row(0, 0.0, 0.0, "undisturbed"),
        row(0, 0.05, 0.001, "undisturbed"),
        row(1, 0.0, -0.1, "cut"),
        row(1, 0.05, -0.1234567890123, "compacted"),
        row(2, -0.5, 0.2, "spoil"),
    ]
}

#[test]
fn terrain_round_trip_values_and_bytes() {
    let dir = scratch("terrain-rt");
    let p = dir.join("terrain.csv");
    write_terrain(&p, &terrain()).unwrap();
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(
        text.starts_with("pass,x_m,z_m,state\n0,0,0,undisturbed\n0,0.05,0.001,undisturbed\n"),
        "{text}"
    );
    let back = read_terrain(&p).unwrap();
    assert_eq!(back, terrain());
    write_terrain(&p, &back).unwrap();
    assert_eq!(std::fs::read_to_string(&p).unwrap(), text);
}

#[test]
fn terrain_rejections() {
    let dir = scratch("terrain-bad");
    let check = |name: &str, text: &str, line: u64, needle: &str| {
        let p = file(&dir, name, text);
        let err = read_terrain(&p).expect_err("must be rejected");
        assert_eq!(err.line(), Some(line), "{err}");
        assert_eq!(err.path(), p.as_path());
        assert!(err.to_string().contains(needle), "`{err}` lacks `{needle}`");
    };
    let h = "pass,x_m,z_m,state\n";
    check("e.csv", "", 1, "empty file");
    check(
        "h.csv",
        "pass,x,z,state\n0,0,0,a\n",
        1,
        "header `pass,x,z,state` but expected exactly `pass,x_m,z_m,state`",
    );
    check("o.csv", h, 2, "no data rows");
    check(
        "p.csv",
        &format!("{h}1,0,0,a\n"),
        2,
        "pass = 1 but the first profile must be pass 0",
    );
    check(
        "s.csv",
        &format!("{h}0,0,0,a\n2,0,0,a\n"),
        3,
        "passes must be consecutive (pass 1 is missing)",
    );
    check(
        "b.csv",
        &format!("{h}0,0,0,a\n1,0,0,a\n0,1,0,a\n"),
        4,
        "must not go backwards",
    );
    check(
        "x.csv",
        &format!("{h}0,0,0,a\n0,0.1,0,a\n0,0.1,0,a\n"),
        4,
        "x_m = 0.1 is not greater than the previous x_m 0.1 (pass 0)",
    );
    check(
        "n.csv",
        &format!("{h}0,0,nan,a\n"),
        2,
        "z_m = nan is not finite",
    );
    check("r.csv", &format!("{h}0,0,0\n"), 2, "expected 4 fields");
    check("t.csv", &format!("{h}0,0,0,\n"), 2, "state is empty");
    let bad = vec![TerrainRow {
        pass: 0,
        x_m: 0.0,
        z_m: 0.0,
        state: "a,b".into(),
    }];
    let err = write_terrain(dir.join("w.csv"), &bad).unwrap_err();
    assert!(err.to_string().contains("must not contain commas"), "{err}");
    assert!(!dir.join("w.csv").exists());
}

/// A field log at 200 Hz states its rate before the header and reads back at it.
#[test]
fn a_field_log_states_its_rate() {
    let dir = scratch("log-rate");
    let mut p = pass(5, 0.1, true, true, false);
    p.dt = 0.005;
    p.time = (0..5).map(|i| i as f64 / 200.0).collect();
    let log = FieldLog {
        passes: vec![p.clone(), p],
    };
    let path = dir.join("log.csv");
    write_field_log(&path, &log).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.starts_with("# sample_rate_hz = 200\npass,time_s,"),
        "{text}"
    );
    assert_eq!(read_field_log(&path).unwrap(), log);
}
