//! The sample rate is a parameter of the machine file (`path.sample_rate_hz`), honoured
//! end to end (issues 9 and 10): a machine at 200 Hz or 50 Hz runs `field` → `dataset
//! extract` → `replay` → `table1`, the files state their rate, and a recording at
//! another rate than the machine's, or a cutoff above the machine's Nyquist frequency,
//! is an exit-2 error before any output is written.

mod common;

use common::{argv, exits_with, file, iterdig, numbers, s, tmp};
use iterdig_io::{read_dataset, read_field_log, write_dataset, write_field_log, Dataset};
use serde_json::Value;
use std::path::{Path, PathBuf};

const PC05: &str = include_str!("../../../configs/pc05.toml");

/// configs/pc05.toml with `path.sample_rate_hz` (and, if given, another line) replaced.
fn machine_at(dir: &Path, rate: u32, replace: Option<(&str, &str)>) -> PathBuf {
    let mut text = PC05.replacen(
        "sample_rate_hz = 100.0",
        &format!("sample_rate_hz = {rate}.0"),
        1,
    );
    assert_ne!(text, PC05, "configs/pc05.toml has `sample_rate_hz = 100.0`");
    if let Some((from, to)) = replace {
        let before = text.clone();
        text = text.replacen(from, to, 1);
        assert_ne!(text, before, "configs/pc05.toml has `{from}`");
    }
    file(dir, &format!("pc05_{rate}hz.toml"), &text)
}

/// `args` is refused with exit 2 and a message containing `expected`, and `out` was
/// not written (the check comes before any work).
fn refused_before_writing(args: &[&str], expected: &str, out: &Path) {
    let e = exits_with(2, args);
    assert!(e.contains(expected), "`{expected}` not in: {e}");
    assert!(!out.exists(), "{} was written", out.display());
}

fn first_line(p: &Path) -> String {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .to_string()
}

#[test]
fn machines_at_200_and_50_hz_run_field_extract_replay_table1() {
    for rate in [200u32, 50] {
        let dir = tmp("rate", &format!("e2e-{rate}"));
        let m = machine_at(&dir, rate, None);
        let field = dir.join("field");
        let (c, _, e) = iterdig(&argv(
            "field --config {} --passes 2 --out {}",
            &[s(&m), s(&field)],
        ));
        assert_eq!(c, 0, "{rate} Hz field: {e}");
        let log_path = field.join("field_log.csv");
        assert_eq!(first_line(&log_path), format!("# sample_rate_hz = {rate}"));
        let log = read_field_log(&log_path).unwrap();
        // 8 s passes, both ends included.
        let n = 8 * rate as usize + 1;
        assert!(log
            .passes
            .iter()
            .all(|p| p.len() == n && p.dt == 1.0 / rate as f64));

        let data = dir.join("data");
        let cut = data.join("cut_X.csv");
        let (c, _, e) = iterdig(&argv(
            "dataset extract {} --config {} --out {}",
            &[s(&log_path), s(&m), s(&cut)],
        ));
        assert_eq!(c, 0, "{rate} Hz extract: {e}");
        assert_eq!(first_line(&cut), format!("# sample_rate_hz = {rate}"));
        let ds = read_dataset(&cut).unwrap();
        assert_eq!(ds.sample_rate_hz(), rate as f64);
        assert_eq!(ds.passes.iter().map(Vec::len).collect::<Vec<_>>(), [n, n]);
        // Line 4 is the second sample of pass 1, at t = 1/R.
        let text = std::fs::read_to_string(&cut).unwrap();
        let second_time = text.lines().nth(3).unwrap().split(',').nth(1).unwrap();
        assert_eq!(second_time, format!("{}", 1.0 / rate as f64));

        let (c, out, e) = iterdig(&argv(
            "replay --config {} --data {} --repeat 1 --controllers ct,dlc --json",
            &[s(&m), s(&cut)],
        ));
        assert_eq!(c, 0, "{rate} Hz replay: {e}");
        let v: Value = serde_json::from_str(&out).unwrap();
        let rms = |k: &str| numbers(&v["controllers"][k]["rms_m"]);
        let (ct, dlc) = (rms("ct"), rms("dlc"));
        assert_eq!((ct.len(), dlc.len()), (3, 3));
        // The DLC learns at either rate: after one recorded pass its RMS is well below
        // the baseline's (measured 25.9 against 43.3 cm at 200 Hz, 20.1 against 38.1 cm
        // at 50 Hz; ratios 0.60 and 0.53).
        assert!(dlc[1] < 0.8 * ct[1], "{rate} Hz: dlc {dlc:?}, ct {ct:?}");

        let (c, out, e) = iterdig(&["table1", "--config", s(&m), "--data", s(&data), "--json"]);
        assert_eq!(c, 0, "{rate} Hz table1: {e}");
        let t: Value = serde_json::from_str(&out).unwrap();
        assert_eq!(t["cuts"][0]["cut"], "X");
        // Table I's VSO entry is the minimum over the passes of a separate `replay` of
        // the VSO (both with the default 4 repeats): the same bits (JSON floats print
        // and parse round-trip), and on that pass.
        let (c, out, e) = iterdig(&argv(
            "replay --config {} --data {} --controllers vso --json",
            &[s(&m), s(&cut)],
        ));
        assert_eq!(c, 0, "{rate} Hz vso replay: {e}");
        let vso =
            numbers(&serde_json::from_str::<Value>(&out).unwrap()["controllers"]["vso"]["rms_m"]);
        assert_eq!(vso.len(), 2 + 4);
        let (i_min, v_min) =
            vso.iter().enumerate().fold(
                (0, f64::INFINITY),
                |b, (i, v)| if *v < b.1 { (i, *v) } else { b },
            );
        let row = &t["cuts"][0]["vso"];
        assert_eq!(
            row["rms_m"].as_f64().unwrap().to_bits(),
            v_min.to_bits(),
            "{rate} Hz: table1 {row}, replay {vso:?}"
        );
        assert_eq!(
            row["pass"].as_u64(),
            Some(i_min as u64 + 1),
            "{rate} Hz: {row}"
        );
    }
}

#[test]
fn a_recording_at_another_rate_than_the_machine_is_exit_2_and_nothing_is_written() {
    let dir = tmp("rate", "mismatch");
    // A 200 Hz dataset of the right duration for a 200 Hz machine, replayed on the
    // built-in 100 Hz machine.
    let ds = Dataset::with_period("H", 0.005, vec![vec![[0.0; 3]; 1601]]);
    let cut = dir.join("cut_H.csv");
    write_dataset(&cut, &ds).unwrap();
    let e = exits_with(2, &["replay", "--data", s(&cut), "--controllers", "ct"]);
    assert!(
        e.contains("dataset \"H\" is sampled at 200 Hz but the machine file's path.sample_rate_hz = 100 Hz"),
        "{e}"
    );
    let e = exits_with(2, &["table1", "--data", s(&dir)]);
    assert!(e.contains("sampled at 200 Hz"), "{e}");

    // A 200 Hz field log extracted with the built-in machine: refused before the output
    // folder is created.
    let mut p = iterdig_io::PassLog::new(false, false, false);
    p.dt = 0.005;
    p.time = (0..1601).map(|i| i as f64 / 200.0).collect();
    p.q = vec![[0.0; 3]; 1601];
    p.u = vec![[0.0; 3]; 1601];
    let log = dir.join("log.csv");
    write_field_log(&log, &iterdig_io::FieldLog { passes: vec![p] }).unwrap();
    let out = dir.join("new").join("cut_Y.csv");
    refused_before_writing(
        &["dataset", "extract", s(&log), "--out", s(&out)],
        "sampled at 200 Hz",
        &dir.join("new"),
    );

    // A 200 Hz file without its rate line reads at 100 Hz, and the message says why.
    let text = std::fs::read_to_string(&cut).unwrap();
    let bare = dir.join("bare");
    std::fs::create_dir_all(&bare).unwrap();
    std::fs::write(
        bare.join("cut_B.csv"),
        text.lines().skip(1).collect::<Vec<_>>().join("\n"),
    )
    .unwrap();
    let e = exits_with(2, &["replay", "--data", s(&bare.join("cut_B.csv"))]);
    assert!(
        e.contains("line 3: time_s = 0.005 but expected 0.01 (100 Hz sampling, pass 1); the file has no `# sample_rate_hz = R` line"),
        "{e}"
    );
}

#[test]
fn cutoffs_above_the_machines_nyquist_frequency_are_exit_2_before_any_work() {
    let dir = tmp("rate", "nyquist");
    // 30 Hz is below the Nyquist frequency of 100 Hz, not of 50 Hz.
    let m = machine_at(
        &dir,
        50,
        Some(("velocity_filter_hz = 5.0", "velocity_filter_hz = 30.0")),
    );
    let line = std::fs::read_to_string(&m)
        .unwrap()
        .lines()
        .position(|l| l.starts_with("velocity_filter_hz = 30.0"))
        .unwrap()
        + 1;
    let out = dir.join("out");
    refused_before_writing(
        &argv("field --config {} --passes 1 --out {}", &[s(&m), s(&out)]),
        &format!(
            "{}:{line}: key `feedback.velocity_filter_hz` = 30 is out of range: expected a cutoff in (0, 25) Hz, below the Nyquist frequency of the 50 Hz sample rate",
            m.display()
        ),
        &out,
    );

    let m = machine_at(&dir, 50, None);
    let settings = file(
        &dir,
        "q.toml",
        "# Q-filter only\n[dlc]\nq_filter_hz = 30.0\n",
    );
    refused_before_writing(
        &argv(
            "field --config {} --settings {} --controller dlc --passes 1 --out {}",
            &[s(&m), s(&settings), s(&out)],
        ),
        &format!(
            "{}:3: invalid setting `dlc.q_filter_hz` = 30: expected a cutoff in (0, 25) Hz",
            settings.display()
        ),
        &out,
    );
}

#[test]
fn a_partial_settings_file_says_which_keys_keep_the_shipped_values() {
    let dir = tmp("rate", "partial");
    let settings = file(
        &dir,
        "p.toml",
        "[ilc]\np = [1.0, 1.0, 1.0]\n[vso.boom]\nw = 0.004\n",
    );
    let e = exits_with(
        0,
        &argv(
            "field --settings {} --soil none --passes 1 --controller ilc --out {}",
            &[s(&settings), s(&dir.join("o"))],
        ),
    );
    let note = e
        .lines()
        .find(|l| l.starts_with("note: "))
        .expect("a note on stderr");
    assert_eq!(
        note,
        format!(
            "note: {} leaves out dlc, ilc.d, ilc.lead, ilc.q_filter_hz, ilc.velocity_half_width, vso.boom.d, vso.boom.gamma_e, vso.boom.l1, vso.boom.l2, vso.boom.m, vso.bucket, vso.stick: they keep the shipped values of configs/controllers.toml (built in)",
            settings.display()
        )
    );
    // A complete file (the shipped one) gets no note.
    let full = dir.join("full.toml");
    std::fs::write(&full, include_str!("../../../configs/controllers.toml")).unwrap();
    let e = exits_with(
        0,
        &argv(
            "field --settings {} --soil none --passes 1 --out {}",
            &[s(&full), s(&dir.join("o2"))],
        ),
    );
    assert!(!e.contains("note:"), "{e}");
}
