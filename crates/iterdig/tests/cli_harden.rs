//! Issue 10, the CLI classes, as the built binary: every write to stdout handles
//! errors (exit 4, one message), counts have stated limits (exit 2 naming the flag),
//! negative values parse, outputs are never inputs, names follow the dataset rule,
//! pass lengths are checked at extraction, tune validates like replay, reproduce
//! fails before computing when its target cannot be a folder, names reach the
//! terminal escaped, and messages never repeat themselves.

mod common;
use common::{argv, exits_with, iterdig, root, run_with, s, succeeds, tmp};

/// This file's temporary folders: `iterdig-cli-harden-<pid>-<name>`.
const P: &str = "cli-harden";

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// One message, said once: no `error:` twice, no clause repeated.
fn said_once(err: &str) {
    assert_eq!(err.matches("error:").count(), 1, "{err}");
    let parts: Vec<&str> = err.trim().split(": ").filter(|p| p.len() > 8).collect();
    for (i, p) in parts.iter().enumerate() {
        assert!(!parts[i + 1..].contains(p), "`{p}` repeated in {err}");
    }
}

#[test]
fn a_full_stdout_is_an_output_error_not_a_panic() {
    let Ok(full) = File::options().write(true).open("/dev/full") else {
        return; // no /dev/full on this platform
    };
    for args in [
        &["inspect", "arm"][..],
        &["inspect", "arm", "--json"],
        &["inspect", "path"],
        &["table1", "--json", "--repeat", "0"],
        &["--help"],
    ] {
        let (code, _, err) = run_with(args, Stdio::from(full.try_clone().unwrap()));
        assert_eq!(code, 4, "{args:?}: {err}");
        assert!(
            err.contains("cannot write to standard output"),
            "{args:?}: {err}"
        );
        said_once(&err);
    }
}

#[test]
fn counts_have_stated_limits_named_in_exit_2_messages() {
    for (line, flag, range) in [
        ("field --passes 4294967295 --out o", "--passes", "1..=1000"),
        ("field --passes 0 --out o", "--passes", "1..=1000"),
        (
            "live --cuts 4294967295 --passes 1 --controllers ct --json",
            "--cuts",
            "1..=100",
        ),
        ("live --cuts 100000", "--cuts", "1..=100"),
        ("live --passes 1001", "--passes", "1..=1000"),
        ("bench --repeats 4294967295 --json", "--repeats", "3..=1000"),
        ("bench --repeats 0", "--repeats", "3..=1000"),
        ("bench --repeats 1", "--repeats", "3..=1000"),
        (
            "replay --repeat 4000000000 --data data/paper/cut_A.csv",
            "--repeat",
            "0..=1000",
        ),
        ("table1 --repeat 1001", "--repeat", "0..=1000"),
        ("tune --repeat 4294967295", "--repeat", "0..=100"),
        ("trench --max-passes 0", "--max-passes", "1..=1000"),
    ] {
        let args = argv(line, &[]);
        let (code, out, err) = iterdig(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty());
        assert!(err.contains(flag) && err.contains(range), "{args:?}: {err}");
    }
}

#[test]
fn negative_values_parse_as_numbers() {
    let (out, _) = succeeds(&argv(
        "inspect soil --depth 0.2 --rake 1.0 --velocity -5",
        &[],
    ));
    assert!(out.contains("depth"), "{out}");
    // A negative length is parsed, then refused by the range check (not by clap).
    let err = exits_with(2, &["trench", "--length", "-4"]);
    assert!(err.contains("-4"), "{err}");
    assert!(!err.contains("unexpected argument"), "{err}");
}

/// A field log of `passes` passes of the built-in machine.
fn field_log(dir: &Path, passes: usize) -> PathBuf {
    let out = dir.join("field");
    exits_with(
        0,
        &["field", "--passes", &passes.to_string(), "--out", s(&out)],
    );
    out.join("field_log.csv")
}

#[test]
fn dataset_extract_checks_everything_before_the_work() {
    let dir = tmp(P, "extract");
    let log = field_log(&dir, 2);
    // The output is the input, by another spelling.
    let same = dir.join("cut_X.csv");
    std::fs::copy(&log, &same).unwrap();
    let before = std::fs::read(&same).unwrap();
    let spelled = dir.join(".").join("cut_X.csv");
    let err = exits_with(2, &["dataset", "extract", s(&same), "--out", s(&spelled)]);
    assert!(err.contains("is the same file as the input"), "{err}");
    assert_eq!(std::fs::read(&same).unwrap(), before, "input untouched");
    // Names the folder reader would not find.
    for bad in ["cut_Q", "cut_R.CSV", "cut_a b$c;d.csv"] {
        let out = dir.join("t").join(bad);
        let (code, _, err) = iterdig(&["dataset", "extract", s(&log), "--out", s(&out)]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(!out.exists(), "{bad}");
        said_once(&err);
    }
    // A short last pass is refused at extraction, naming the pass and the path length.
    let text = std::fs::read_to_string(&log).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let short = dir.join("short.csv");
    // Drop the last 600 rows: pass 2 keeps 201 of its 801 samples.
    std::fs::write(&short, lines[..lines.len() - 600].join("\n") + "\n").unwrap();
    let out = dir.join("cut_S.csv");
    let err = exits_with(2, &["dataset", "extract", s(&short), "--out", s(&out)]);
    assert!(
        err.contains("pass 2 has") && err.contains("the reference path has 801"),
        "{err}"
    );
    assert!(!out.exists());
    // The good case still works, and replay accepts what extract wrote.
    let out = dir.join("cut_G.csv");
    exits_with(0, &["dataset", "extract", s(&log), "--out", s(&out)]);
    exits_with(
        0,
        &argv(
            "replay --data {} --controllers ct --repeat 0 --json",
            &[s(&out)],
        ),
    );
}

#[test]
fn tune_validates_datasets_as_replay_does() {
    let dir = tmp(P, "tune");
    for (name, text) in [
        (
            "cut_1.csv",
            "pass,time_s,boom,stick,bucket\n1,0,0,0,0\n".to_string(),
        ),
        ("cut_P.csv", {
            let mut t = String::from("pass,time_s,boom,stick,bucket\n");
            for i in 0..800 {
                t += &format!("1,{},0,0,0\n", i as f64 / 100.0);
            }
            t
        }),
    ] {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        let (rc, _, rerr) = iterdig(&["replay", "--data", s(&p), "--controllers", "ct"]);
        let (tc, tout, terr) = iterdig(&["tune", "--data", s(&p), "--repeat", "0"]);
        assert_eq!((rc, tc), (2, 2), "{name}: replay {rerr} / tune {terr}");
        assert!(tout.is_empty(), "no `best` printed: {tout}");
        assert!(
            terr.contains("samples but the reference path has 801"),
            "{terr}"
        );
        assert_eq!(rerr, terr, "the same rule, the same message");
    }
}

#[test]
fn reproduce_fails_before_computing_when_its_target_cannot_be_a_folder() {
    let t0 = std::time::Instant::now();
    let err = exits_with(
        2,
        &["reproduce", "--out", "data/paper/cut_A.csv", "--quiet"],
    );
    assert!(
        err.contains("exists and is a regular file, not a folder"),
        "{err}"
    );
    said_once(&err);
    // It did not compute first (a full reproduction takes minutes).
    assert!(t0.elapsed().as_secs() < 30, "{:?}", t0.elapsed());
}

#[test]
fn names_and_paths_reach_the_terminal_escaped() {
    let dir = tmp(P, "escape");
    let p = dir.join("cut_\u{1b}[31mRED\u{1b}[0m.csv");
    std::fs::write(&p, "pass,time_s,boom,stick,bucket\n1,0,0,0,x\n").unwrap();
    let (code, out, err) = iterdig(&["replay", "--data", s(&p)]);
    assert_eq!(code, 2, "{err}");
    assert!(
        !err.contains('\u{1b}') && !out.contains('\u{1b}'),
        "{err:?}"
    );
    assert!(err.contains("cut_\\u{1b}[31mRED"), "{err}");
    let err = exits_with(2, &["table1", "--data", s(&dir)]);
    assert!(!err.contains('\u{1b}'), "{err:?}");
}

#[test]
fn data_folder_entries_are_reported_by_name() {
    let dir = tmp(P, "entries");
    std::fs::create_dir(dir.join("cut_D.csv")).unwrap();
    let err = exits_with(2, &["table1", "--data", s(&dir)]);
    assert!(err.contains("cut_D.csv: is a folder"), "{err}");
}

#[test]
fn inputs_that_are_not_regular_files_are_refused() {
    if !Path::new("/dev/zero").exists() {
        return;
    }
    let err = exits_with(2, &["replay", "--data", "/dev/zero"]);
    assert!(
        err.contains("character device, not a regular file"),
        "{err}"
    );
    let dir = tmp(P, "fifo");
    let fifo = dir.join("cut_F.csv");
    if Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success())
    {
        let err = exits_with(2, &["replay", "--data", s(&fifo)]);
        assert!(err.contains("FIFO"), "{err}");
    }
}

/// One machine file, too stiff for its integrator step: every command that simulates
/// says "the simulation failed" with exit 3 (before: 1 for bench, 2 for the others).
#[test]
fn a_diverging_machine_is_exit_3_in_every_command() {
    let dir = tmp(P, "stiff");
    let text = iterdig_sim::config::DEFAULT_CONFIG_TOML
        .replace("bulk_modulus = 1.5e8", "bulk_modulus = 9.0e9")
        .replace("dead_volume = 4.0e-4", "dead_volume = 1.0e-6")
        .replace("dead_volume = 3.0e-4", "dead_volume = 1.0e-6")
        .replace("substeps = 3 ", "substeps = 1 ");
    let cfg = dir.join("stiff.toml");
    std::fs::write(&cfg, text).unwrap();
    let out = dir.join("o");
    for args in [
        &["field", "--passes", "1", "--out", s(&out)][..],
        &[
            "live",
            "--cuts",
            "1",
            "--passes",
            "1",
            "--controllers",
            "ct",
        ],
        &["trench", "--max-passes", "1"],
        &["table1", "--repeat", "0"],
        &[
            "replay",
            "--data",
            "data/paper/cut_A.csv",
            "--controllers",
            "ct",
            "--repeat",
            "0",
        ],
        &["bench", "--repeats", "3"],
    ] {
        let mut a = args.to_vec();
        a.extend(["--config", s(&cfg)]);
        let (code, _, err) = iterdig(&a);
        assert_eq!(code, 3, "{args:?}: {err}");
        assert!(
            err.starts_with("error: simulation failed: "),
            "{args:?}: {err}"
        );
        assert!(err.contains("diverged"), "{args:?}: {err}");
        said_once(&err);
    }
    assert!(!out.exists(), "nothing written by a failed field run");
}

/// Every command that reads and writes files refuses, before any work, an output that
/// is the same file as one of its inputs (same inode: a hard link counts), and leaves
/// the input untouched.
#[test]
fn no_command_overwrites_its_own_input() {
    let dir = tmp(P, "same-file");
    let log = field_log(&dir, 1);
    let machine = root().join("configs/pc05.toml");
    let cfg = dir.join("m.toml");
    std::fs::copy(&machine, &cfg).unwrap();
    let settings = dir.join("c.toml");
    std::fs::copy(root().join("configs/controllers.toml"), &settings).unwrap();
    let data = dir.join("cut_A.csv");
    std::fs::copy(root().join("data/paper/cut_A.csv"), &data).unwrap();
    // A hard link is the same file under another name.
    let linked = dir.join("linked.csv");
    std::fs::hard_link(&log, &linked).unwrap();
    let field_out = dir.join("f");
    std::fs::create_dir_all(&field_out).unwrap();
    let summary = field_out.join("summary.json");
    std::fs::copy(&settings, &summary).unwrap();
    let g = dir.join("g");
    // A sweep shard folder, and a sweep whose output manifest is the machine file.
    let shard = dir.join("shard");
    std::fs::create_dir_all(&shard).unwrap();
    std::fs::write(shard.join("rows.csv"), "x\n").unwrap();
    std::fs::write(shard.join("manifest.json"), "{}\n").unwrap();
    let sweep_out = dir.join("sw");
    std::fs::create_dir_all(&sweep_out).unwrap();
    std::fs::hard_link(&cfg, sweep_out.join("manifest.json")).unwrap();
    let cases: Vec<Vec<&str>> = vec![
        vec!["sweep", "merge", s(&shard), "--out", s(&shard)],
        argv(
            "sweep --sites 1 --config {} --out {}",
            &[s(&cfg), s(&sweep_out)],
        ),
        vec!["log", "import", s(&log), "--out", s(&linked)],
        vec!["log", "export", s(&log), "--mcap", s(&linked)],
        argv(
            "log export {} --mcap {} --config {}",
            &[s(&log), s(&cfg), s(&cfg)],
        ),
        argv(
            "identify --log {} --out {} --config {}",
            &[s(&log), s(&cfg), s(&cfg)],
        ),
        vec!["identify", "--log", s(&log), "--out", s(&linked)],
        argv(
            "replay --data {} --controllers ct --mcap {}",
            &[s(&data), s(&data)],
        ),
        argv(
            "replay --data {} --controllers ct --settings {} --mcap {}",
            &[s(&data), s(&settings), s(&settings)],
        ),
        argv(
            "live --cuts 1 --passes 1 --controllers ct --config {} --mcap {}",
            &[s(&cfg), s(&cfg)],
        ),
        argv(
            "trench --controller ct --config {} --mcap {}",
            &[s(&cfg), s(&cfg)],
        ),
        argv(
            "field --passes 1 --out {} --settings {}",
            &[s(&field_out), s(&summary)],
        ),
        argv(
            "field --passes 1 --out {} --config {} --mcap {}",
            &[s(&g), s(&cfg), s(&cfg)],
        ),
    ];
    let rows = shard.join("rows.csv");
    let inputs = [&log, &cfg, &settings, &data, &summary, &rows];
    let contents =
        || -> Vec<Vec<u8>> { inputs.iter().map(|p| std::fs::read(p).unwrap()).collect() };
    for args in &cases {
        let before = contents();
        let (code, _, err) = iterdig(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(
            err.contains("is the same file as the input"),
            "{args:?}: {err}"
        );
        said_once(&err);
        let after = contents();
        assert_eq!(before, after, "{args:?}: an input changed");
    }
    // replay --mcap with several controllers names one file per controller, each checked.
    let per = dir.join("r-ct.mcap");
    std::fs::hard_link(&data, &per).unwrap();
    let err = exits_with(
        2,
        &argv(
            "replay --data {} --controllers ct,dlc --mcap {}",
            &[s(&data), s(&dir.join("r.mcap"))],
        ),
    );
    assert!(
        err.contains("r-ct.mcap") && err.contains("is the same file"),
        "{err}"
    );
}

/// `reproduce` into a folder that holds its own input (a settings file where an
/// output goes) refuses before touching the folder.
#[test]
fn reproduce_refuses_an_output_that_is_one_of_its_inputs() {
    let dir = tmp(P, "repro-same");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let settings = out.join("table1.json");
    std::fs::copy(root().join("configs/controllers.toml"), &settings).unwrap();
    let before = std::fs::read(&settings).unwrap();
    let data = dir.join("data");
    std::fs::create_dir_all(&data).unwrap();
    std::fs::copy(root().join("data/paper/cut_A.csv"), data.join("cut_A.csv")).unwrap();
    let err = exits_with(
        2,
        &argv(
            "reproduce --quiet --out {} --data {} --settings {}",
            &[s(&out), s(&data), s(&settings)],
        ),
    );
    assert!(err.contains("is the same file as the input"), "{err}");
    assert_eq!(std::fs::read(&settings).unwrap(), before);
    assert_eq!(
        std::fs::read_dir(&out).unwrap().count(),
        1,
        "nothing else appeared"
    );
}

/// The excitation flags: each out-of-range value is exit 2 naming the flag and its
/// range before any work; they need `--path excitation`.
#[test]
fn excitation_flags_are_validated_before_the_work() {
    let dir = tmp(P, "exc-flags");
    let out = dir.join("o");
    let base = [
        "field",
        "--soil",
        "none",
        "--path",
        "excitation",
        "--passes",
        "1",
        "--out",
        s(&out),
    ];
    for (flag, value, says) in [
        ("--excitation-duration", "1e9", "at most 600 s"),
        ("--excitation-duration", "3", "> 2·ramp + 1 s"),
        ("--excitation-duration", "nan", "--excitation-duration"),
        ("--excitation-ramp", "-1", "> 0 s"),
        ("--excitation-amplitude", "0.95", "in (0, 0.9]"),
        ("--excitation-amplitude", "0", "in (0, 0.9]"),
        ("--excitation-max-command", "1.5", "in (0, 1]"),
        ("--excitation-f-min", "0", "> 0 Hz"),
        ("--excitation-f-max", "40", "quarter of the Nyquist"),
        ("--excitation-lines", "51", "in [1, 50]"),
        ("--excitation-center", "1,2", "three finite angles"),
        ("--excitation-center", "0,0,1e9", "outside its range"),
    ] {
        let mut args = base.to_vec();
        args.extend([flag, value]);
        let (code, _, err) = iterdig(&args);
        assert_eq!(code, 2, "{flag} {value}: {err}");
        assert!(err.contains(says), "{flag} {value}: {err}");
        said_once(&err);
        assert!(!out.exists(), "{flag} {value}: wrote output");
    }
    let err = exits_with(
        2,
        &argv(
            "field --passes 1 --out {} --excitation-duration 20",
            &[s(&out)],
        ),
    );
    assert!(
        err.contains("--excitation-duration needs --path excitation"),
        "{err}"
    );
    // A valid setting changes the run: 20 s at 100 Hz is 2001 samples.
    exits_with(0, &argv("field --soil none --path excitation --passes 1 --out {} --excitation-duration 20 --excitation-amplitude 0.2 --excitation-center=10,-90,-60", &[s(&out)]));
    let rows = std::fs::read_to_string(out.join("field_log.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows, 1 + 2001);
}

/// An output that cannot be written (here a name longer than the file system allows,
/// which root cannot override either) is exit 4 with the OS reason said once, in
/// every command that writes; nothing is left behind.
#[test]
fn an_unwritable_output_is_exit_4_said_once() {
    let dir = tmp(P, "exit4");
    let long = "n".repeat(300);
    let data = root().join("data/paper/cut_A.csv");
    let log = field_log(&dir, 1);
    let in_dir = |name: &str| dir.join(format!("{long}{name}"));
    let (mcap, folder, toml) = (in_dir(".mcap"), in_dir(""), in_dir(".toml"));
    let cases: Vec<Vec<&str>> = vec![
        argv(
            "replay --data {} --controllers ct --repeat 0 --mcap {}",
            &[s(&data), s(&mcap)],
        ),
        vec!["log", "export", s(&log), "--mcap", s(&mcap)],
        vec!["log", "import", s(&log), "--out", s(&toml)],
        vec!["field", "--passes", "1", "--out", s(&folder)],
        argv(
            "trench --controller ct --max-passes 1 --length 1.5 --mcap {}",
            &[s(&mcap)],
        ),
    ];
    for args in &cases {
        let (code, _, err) = iterdig(args);
        assert_eq!(code, 4, "{args:?}: {err}");
        assert!(err.to_lowercase().contains("too long"), "{args:?}: {err}");
        said_once(&err);
    }
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n != "field")
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}
