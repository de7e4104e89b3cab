mod common;

use std::path::Path;

use common::{assert_each_rejected, assert_rejected_by, file, hidden_files, scratch};
use iterdig_io::{
    read_dataset, read_dataset_dir, write_dataset, write_dataset_dir, Dataset, IoError,
    DATASET_HEADER,
};

fn sample() -> Dataset {
    Dataset::new(
        "A",
        vec![
            vec![
                [0.0, -0.1, 0.25],
                [0.012345678901234567, 1e-9, -0.3],
                [0.1, 0.2, 0.3],
            ],
            vec![[-0.0, 0.5, 1.0 / 3.0], [2.0f64.sqrt(), -1e12, 5e-324]],
        ],
    )
}

fn bits(ds: &Dataset) -> Vec<u64> {
    ds.passes
        .iter()
        .flatten()
        .flatten()
        .map(|x| x.to_bits())
        .collect()
}

/// Asserts a format error at `line` of `path` whose reason contains `needle`.
fn assert_rejects(path: &Path, line: u64, needle: &str) {
    assert_rejected_by(|p| read_dataset(p), path, line, needle);
}

const H: &str = "pass,time_s,boom,stick,bucket\n";

#[test]
fn round_trip_values_and_bytes() {
    let dir = scratch("ds-rt");
    let p = dir.join("cut_A.csv");
    let ds = sample();
    write_dataset(&p, &ds).unwrap();
    let back = read_dataset(&p).unwrap();
    assert_eq!(back.name, "A");
    assert_eq!(back.dt, 0.01);
    assert_eq!(back.passes.len(), 2);
    assert_eq!(bits(&back), bits(&ds), "bit-identical values");
    let bytes = std::fs::read(&p).unwrap();
    let p2 = dir.join("cut_B.csv");
    write_dataset(&p2, &back).unwrap();
    assert_eq!(std::fs::read(&p2).unwrap(), bytes, "byte-identical rewrite");
    let text = String::from_utf8(bytes).unwrap();
    assert!(text.starts_with(&format!("{DATASET_HEADER}\n1,0,0,-0.1,0.25\n1,0.01,")));
    assert!(text.contains("\n2,0,-0,0.5,0.3333333333333333\n"), "{text}");
    assert!(hidden_files(&dir).is_empty());
}

#[test]
fn times_print_as_short_decimals() {
    let dir = scratch("ds-times");
    let p = dir.join("cut_t.csv");
    let ds = Dataset::new("t", vec![vec![[0.0; 3]; 120]]);
    write_dataset(&p, &ds).unwrap();
    let text = std::fs::read_to_string(&p).unwrap();
    let times: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap())
        .collect();
    assert_eq!(&times[..4], &["0", "0.01", "0.02", "0.03"]);
    assert_eq!(times[7], "0.07");
    assert_eq!(times[119], "1.19");
}

#[test]
fn accepts_tolerances_whitespace_crlf_and_blank_lines() {
    let dir = scratch("ds-lenient");
    let text = "pass, time_s ,boom,stick,bucket\r\n1,0.0,1,2,3\r\n\r\n1,0.0100000005,+4,5e-1,-6\r\n2, 0 ,7,8,9\r\n";
    let p = file(&dir, "cut_x.csv", text);
    let ds = read_dataset(&p).unwrap();
    assert_eq!(
        ds.passes,
        vec![
            vec![[1.0, 2.0, 3.0], [4.0, 0.5, -6.0]],
            vec![[7.0, 8.0, 9.0]]
        ]
    );
}

/// No file, no rows, no header or another header.
#[test]
fn rejects_missing_or_wrong_header() {
    let dir = scratch("ds-header");
    assert_each_rejected(
        assert_rejects,
        &dir,
        &[
            (
                "e.csv",
                "",
                1,
                "empty file: expected the header `pass,time_s,boom,stick,bucket`",
            ),
            ("h.csv", H, 2, "no data rows after the header"),
            (
                "m.csv",
                "1,0,0.1,0.2,0.3\n",
                1,
                "header `1,0,0.1,0.2,0.3` but expected exactly `pass,time_s,boom,stick,bucket`",
            ),
            (
                "w.csv",
                "pass,time_s,stick,boom,bucket\n1,0,0,0,0\n",
                1,
                "header `pass,time_s,stick,boom,bucket` but expected exactly",
            ),
            (
                "w2.csv",
                "pass,time_s,boom,stick\n1,0,0,0\n",
                1,
                "but expected exactly",
            ),
            (
                "w3.csv",
                "pass,time_s,boom,stick,bucket,extra\n1,0,0,0,0,0\n",
                1,
                "but expected exactly",
            ),
        ],
    );
}

#[test]
fn rejects_ragged_rows() {
    let dir = scratch("ds-ragged");
    assert_each_rejected(
        assert_rejects,
        &dir,
        &[
            (
                "r.csv",
                &format!("{H}1,0,1,2,3\n1,0.01,1,2\n"),
                3,
                "expected 5 fields (header `pass,time_s,boom,stick,bucket`), found 4",
            ),
            ("r2.csv", &format!("{H}1,0,1,2,3,4\n"), 2, "found 6"),
        ],
    );
}

#[test]
fn rejects_unparsable_numbers() {
    let dir = scratch("ds-parse");
    assert_each_rejected(
        assert_rejects,
        &dir,
        &[
            (
                "a.csv",
                &format!("{H}1,0,1,abc,3\n"),
                2,
                "stick = `abc` is not a number",
            ),
            (
                "b.csv",
                &format!("{H}1,0,1,2,3\n1,,1,2,3\n"),
                3,
                "time_s = `` is not a number",
            ),
            (
                "c.csv",
                &format!("{H}1.5,0,1,2,3\n"),
                2,
                "pass = `1.5` is not a non-negative integer",
            ),
            (
                "d.csv",
                &format!("{H}-1,0,1,2,3\n"),
                2,
                "pass = `-1` is not a non-negative integer",
            ),
        ],
    );
}

#[test]
fn rejects_non_finite_values() {
    let dir = scratch("ds-nonfinite");
    assert_each_rejected(
        assert_rejects,
        &dir,
        &[
            (
                "n.csv",
                &format!("{H}1,0,1,2,NaN\n"),
                2,
                "bucket = NaN is not finite",
            ),
            (
                "i.csv",
                &format!("{H}1,0,1,2,3\n1,0.01,-inf,2,3\n"),
                3,
                "boom = -inf is not finite",
            ),
            (
                "t.csv",
                &format!("{H}1,inf,1,2,3\n"),
                2,
                "time_s = inf is not finite",
            ),
        ],
    );
}

/// Passes start at 1, are consecutive and never go back.
#[test]
fn rejects_bad_pass_numbers() {
    let dir = scratch("ds-pass");
    assert_each_rejected(
        assert_rejects,
        &dir,
        &[
            (
                "z.csv",
                &format!("{H}0,0,1,2,3\n"),
                2,
                "pass = 0 but the first pass must be 1",
            ),
            (
                "t.csv",
                &format!("{H}2,0,1,2,3\n"),
                2,
                "pass = 2 but the first pass must be 1",
            ),
            (
                "s.csv",
                &format!("{H}1,0,1,2,3\n1,0.01,1,2,3\n3,0,1,2,3\n"),
                4,
                "pass = 3 after pass 1: passes must be consecutive (pass 2 is missing)",
            ),
            (
                "b.csv",
                &format!("{H}1,0,1,2,3\n2,0,1,2,3\n1,0.01,1,2,3\n"),
                4,
                "pass = 1 after pass 2: pass numbers must not go backwards",
            ),
        ],
    );
}

#[test]
fn rejects_pass_not_starting_at_time_zero() {
    let dir = scratch("ds-t0");
    assert_each_rejected(
        assert_rejects,
        &dir,
        &[
            (
                "a.csv",
                &format!("{H}1,0.01,1,2,3\n"),
                2,
                "time_s = 0.01 but a pass must start at time 0 (pass 1)",
            ),
            (
                "b.csv",
                &format!("{H}1,0,1,2,3\n1,0.01,1,2,3\n2,0.02,1,2,3\n"),
                4,
                "time_s = 0.02 but a pass must start at time 0 (pass 2)",
            ),
        ],
    );
}

#[test]
fn rejects_non_uniform_sampling_with_expected_value() {
    // The documented example: line 17 of data/x.csv.
    let dir = scratch("ds-uniform").join("data");
    std::fs::create_dir_all(&dir).unwrap();
    let mut text = String::from(H);
    for i in 0..12 {
        text += &format!("1,{},0,0,0\n", i as f64 / 100.0);
    }
    for t in ["0", "0.01", "0.02", "0.035"] {
        text += &format!("2,{t},0,0,0\n");
    }
    let p = file(&dir, "x.csv", &text);
    assert_rejects(
        &p,
        17,
        "time_s = 0.035 but expected 0.03 (100 Hz sampling, pass 2)",
    );
    let shown = read_dataset(&p).unwrap_err().to_string();
    assert!(
        shown.ends_with(
            "data/x.csv: line 17: time_s = 0.035 but expected 0.03 (100 Hz sampling, pass 2)"
        ),
        "{shown}"
    );
    // Just outside the 1e-6 s tolerance.
    let p = file(&dir, "y.csv", &format!("{H}1,0,0,0,0\n1,0.010002,0,0,0\n"));
    assert_rejects(
        &p,
        3,
        "time_s = 0.010002 but expected 0.01 (100 Hz sampling, pass 1)",
    );
    // A gap (missing sample).
    let p = file(&dir, "g.csv", &format!("{H}1,0,0,0,0\n1,0.02,0,0,0\n"));
    assert_rejects(&p, 3, "time_s = 0.02 but expected 0.01");
}

#[test]
fn rejects_out_of_order_time() {
    let dir = scratch("ds-order");
    assert_each_rejected(
        assert_rejects,
        &dir,
        &[
            ("o.csv", &format!("{H}1,0,0,0,0\n1,0.01,0,0,0\n1,0.02,0,0,0\n1,0.01,0,0,0\n"), 5, "time_s = 0.01 is not after the previous time 0.02 (out of order; expected 0.03, pass 1)"),
            ("d.csv", &format!("{H}1,0,0,0,0\n1,0,0,0,0\n"), 3, "time_s = 0 is not after the previous time 0 (out of order; expected 0.01, pass 1)"),
        ],
    );
}

#[test]
fn missing_file_is_an_io_error() {
    let dir = scratch("ds-missing");
    let p = dir.join("nope.csv");
    let err = read_dataset(&p).unwrap_err();
    assert!(matches!(err, IoError::Io { .. }));
    assert_eq!(err.path(), p.as_path());
}

#[test]
fn write_rejects_invalid_datasets_without_touching_the_file() {
    let dir = scratch("ds-write-invalid");
    let p = file(&dir, "cut_k.csv", "precious\n");
    let cases: Vec<(Dataset, &str)> = vec![
        (
            Dataset::new("k", vec![vec![[0.0, f64::NAN, 0.0]]]),
            "pass 1, sample 0: stick = NaN is not finite",
        ),
        (
            Dataset::new("k", vec![vec![[0.0; 3]], vec![]]),
            "pass 2 has no sample",
        ),
        (Dataset::new("k", vec![]), "dataset has no pass"),
        (
            Dataset::with_period("k", 0.0, vec![vec![[0.0; 3]]]),
            "dt = 0 s is not a sample period of the formats (a rate in [1, 100000] Hz)",
        ),
        (
            Dataset::with_period("k", f64::NAN, vec![vec![[0.0; 3]]]),
            "dt = NaN s is not a sample period",
        ),
    ];
    for (ds, needle) in cases {
        let err = write_dataset(&p, &ds).unwrap_err();
        assert!(matches!(err, IoError::Invalid { .. }));
        assert!(err.to_string().contains(needle), "{err}");
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "precious\n");
    }
    assert!(hidden_files(&dir).is_empty());
}

#[test]
fn dataset_dir_round_trip_sorted_by_name() {
    let dir = scratch("ds-dir").join("sets");
    let mut a = sample();
    a.name = "D".into();
    let mut b = sample();
    b.name = "A".into();
    b.passes.truncate(1);
    let written = write_dataset_dir(&dir, &[a.clone(), b.clone()]).unwrap();
    assert_eq!(written, vec![dir.join("cut_D.csv"), dir.join("cut_A.csv")]);
    file(&dir, "README.md", "not a dataset");
    file(&dir, "terrain.csv", "pass,x_m,z_m,state\n");
    let sets = read_dataset_dir(&dir).unwrap();
    assert_eq!(
        sets.iter().map(|d| d.name.as_str()).collect::<Vec<_>>(),
        ["A", "D"]
    );
    assert_eq!(bits(&sets[0]), bits(&b));
    assert_eq!(bits(&sets[1]), bits(&a));
}

#[test]
fn dataset_dir_errors() {
    let dir = scratch("ds-dir-err");
    file(&dir, "notes.txt", "x");
    let err = read_dataset_dir(&dir).unwrap_err();
    assert_eq!(err.path(), dir.as_path());
    assert!(
        err.to_string().contains("no dataset file `cut_<NAME>.csv`"),
        "{err}"
    );

    file(&dir, "cut_.csv", &format!("{H}1,0,0,0,0\n"));
    let err = read_dataset_dir(&dir).unwrap_err();
    assert!(err.to_string().contains("empty name"), "{err}");
    std::fs::remove_file(dir.join("cut_.csv")).unwrap();

    file(&dir, "cut_good.csv", &format!("{H}1,0,0,0,0\n"));
    let bad = file(&dir, "cut_bad.csv", &format!("{H}1,0,0,0,x\n"));
    let err = read_dataset_dir(&dir).unwrap_err();
    assert_eq!(err.path(), bad.as_path());
    assert_eq!(err.line(), Some(2));

    let err = read_dataset_dir(dir.join("absent")).unwrap_err();
    assert!(matches!(err, IoError::Io { .. }));

    let bad_name = Dataset::new("../evil", vec![vec![[0.0; 3]]]);
    assert!(write_dataset_dir(&dir, &[bad_name])
        .unwrap_err()
        .to_string()
        .contains("is not usable"));
    let dup = Dataset::new("A", vec![vec![[0.0; 3]]]);
    assert!(write_dataset_dir(&dir, &[dup.clone(), dup])
        .unwrap_err()
        .to_string()
        .contains("given twice"));
}

/// The rate line: a dataset at another rate than 100 Hz states it before the header,
/// reads back at that rate, and rewrites to the same bytes; at 100 Hz the file has no
/// rate line (the bytes of files written before it existed).
#[test]
fn a_dataset_states_its_rate_and_round_trips() {
    let dir = scratch("ds-rate");
    let passes = vec![vec![[0.5, -0.25, 1e-9]; 4], vec![[1.0; 3]; 3]];
    for (dt, line) in [
        (0.005, Some("# sample_rate_hz = 200")),
        (0.02, Some("# sample_rate_hz = 50")),
        (1.0 / 300.0, Some("# sample_rate_hz = 300")),
        (0.01, None),
    ] {
        let p = dir.join("cut_R.csv");
        let ds = Dataset::with_period("R", dt, passes.clone());
        write_dataset(&p, &ds).unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        let mut lines = text.lines();
        if let Some(l) = line {
            assert_eq!(lines.next(), Some(l));
        }
        assert_eq!(lines.next(), Some("pass,time_s,boom,stick,bucket"));
        assert_eq!(lines.next().unwrap(), "1,0,0.5,-0.25,0.000000001");
        let t1: f64 = lines
            .next()
            .unwrap()
            .split(',')
            .nth(1)
            .unwrap()
            .parse()
            .unwrap();
        assert!((t1 - dt).abs() < 1e-15, "{t1} vs {dt}");
        let back = read_dataset(&p).unwrap();
        assert!((back.dt - dt).abs() <= 1e-15 * dt, "{} vs {dt}", back.dt);
        assert_eq!(back.passes, passes);
        assert_eq!(back.sample_rate_hz(), (1.0 / dt).round());
        write_dataset(&p, &back).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), text);
    }
}

#[test]
fn rate_lines_are_checked() {
    let dir = scratch("ds-rate-bad");
    let body = "pass,time_s,boom,stick,bucket\n1,0,0,0,0\n1,0.005,0,0,0\n";
    let cases: [(&str, u64, &str); 6] = [
        ("# sample_rate = 200\n", 1, "`# sample_rate = 200`: the only line allowed before the header is `# sample_rate_hz = R`"),
        ("# sample_rate_hz = fast\n", 1, "sample_rate_hz = `fast` is not a number (Hz)"),
        ("# sample_rate_hz = 0\n", 1, "sample_rate_hz = 0 is out of range: expected a rate in [1, 100000] Hz"),
        ("# sample_rate_hz = inf\n", 1, "sample_rate_hz = inf is out of range"),
        ("# sample_rate_hz = 200\n# sample_rate_hz = 200\n", 2, "a second line before the header"),
        ("# sample_rate_hz = 100\n", 4, "time_s = 0.005 but expected 0.01 (100 Hz sampling, pass 1)"),
    ];
    for (k, (head, line, needle)) in cases.iter().enumerate() {
        let p = file(&dir, &format!("r{k}.csv"), &format!("{head}{body}"));
        assert_rejects(&p, *line, needle);
    }
    // The line states the rate: the same body at 200 Hz is valid, and a rate line
    // alone is an error at the line after it.
    let p = file(&dir, "ok.csv", &format!("# sample_rate_hz = 200\n{body}"));
    assert_eq!(read_dataset(&p).unwrap().sample_rate_hz(), 200.0);
    let p = file(&dir, "only.csv", "# sample_rate_hz = 200\n");
    assert_rejects(
        &p,
        2,
        "expected the header `pass,time_s,boom,stick,bucket` after the rate line",
    );
    // Without the line the file is at 100 Hz, and the message says where a rate goes.
    let p = file(&dir, "bare.csv", body);
    assert_rejects(
        &p,
        3,
        "(100 Hz sampling, pass 1); the file has no `# sample_rate_hz = R` line before its header",
    );
}
