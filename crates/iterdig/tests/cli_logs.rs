//! `field --soil none --path excitation --mcap`, `identify`, `log import` and
//! `log export`, run as the built binary (issue 13).

mod common;
use common::{argv, exits_with, file, numbers, s, succeeds, tmp};

/// This file's temporary folders: `iterdig-cli-logs-<pid>-<name>`.
const P: &str = "cli-logs";

/// The excitation run of the built-in machine, identified from the built-in file
/// (the truth is the start value here; the perturbed case is
/// `iterdig-ident/tests/identify.rs`): every value comes back within 5 %, dead bands
/// near 0; the machine file is accepted by `--config`; the MCAP of the run imports
/// back to the same samples.
#[test]
fn excitation_identify_and_mcap_round_trip_through_the_cli() {
    let dir = tmp(P, "exc");
    let mcap = dir.join("run.mcap");
    succeeds(&argv(
        "field --soil none --path excitation --passes 1 --out {} --mcap {}",
        &[s(&dir), s(&mcap)],
    ));
    assert!(!dir.join("terrain.csv").exists());
    let log = dir.join("field_log.csv");
    let machine = dir.join("machine.toml");
    let (out, _) = succeeds(&["identify", "--log", s(&log), "--out", s(&machine), "--json"]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for est in v["estimates"].as_array().unwrap() {
        let (base, value) = (
            est["base"].as_f64().unwrap(),
            est["value"].as_f64().unwrap(),
        );
        if base == 0.0 {
            assert!(value < 1e-3, "{est}"); // dead bands: none in the truth
        } else {
            assert!((value / base - 1.0).abs() < 0.05, "{est}");
        }
    }
    // The identified file is a machine file `--config` accepts.
    succeeds(&["inspect", "arm", "--config", s(&machine)]);

    let back = dir.join("back.csv");
    let (out, _) = succeeds(&["log", "import", s(&mcap), "--out", s(&back)]);
    assert!(out.contains("1 passes, 4001 samples"), "{out}");
    let a = iterdig_io::read_field_log(&log).unwrap();
    let b = iterdig_io::read_field_log(&back).unwrap();
    assert_eq!(a.passes.len(), b.passes.len());
    let d = a.passes[0]
        .q
        .iter()
        .flatten()
        .zip(b.passes[0].q.iter().flatten())
        .chain(
            a.passes[0]
                .u
                .iter()
                .flatten()
                .zip(b.passes[0].u.iter().flatten()),
        )
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(d <= 1e-12, "{d}");

    let again = dir.join("again.mcap");
    succeeds(&argv(
        "log export {} --mcap {} --controller ct",
        &[s(&log), s(&again)],
    ));
    assert!(again.is_file());
}

#[test]
fn bad_logs_exit_2_naming_the_place() {
    let dir = tmp(P, "bad");
    let f = file(&dir, "x.csv", "time_s,q_boom,q_stick,q_bucket,u_boom,u_stick,u_bucket\n0,0,0,0,0,0,0\n0.01,0,nan?,0,0,0,0\n");
    let e = exits_with(2, &["log", "import", s(&f), "--out", s(&dir.join("o.csv"))]);
    assert!(e.contains("line 3") && e.contains("q_stick"), "{e}");
    assert!(!dir.join("o.csv").exists());
    exits_with(
        2,
        &["identify", "--log", s(&f), "--out", s(&dir.join("m.toml"))],
    );
    let e = exits_with(
        2,
        &argv("field --soil none --path zigzag --out {}", &[s(&dir)]),
    );
    assert!(e.contains("zigzag"), "{e}");
}

/// Largest difference of the angles, commands and tip between two field logs with the
/// same passes.
fn max_diff(a: &iterdig_io::FieldLog, b: &iterdig_io::FieldLog) -> f64 {
    assert_eq!(a.passes.len(), b.passes.len());
    let mut d: f64 = 0.0;
    for (p, q) in a.passes.iter().zip(&b.passes) {
        assert_eq!(p.len(), q.len());
        let pairs = p.q.iter().flatten().zip(q.q.iter().flatten());
        let pairs = pairs.chain(p.u.iter().flatten().zip(q.u.iter().flatten()));
        let tips = p.tip.as_ref().unwrap().iter().flatten();
        let pairs = pairs.chain(tips.zip(q.tip.as_ref().unwrap().iter().flatten()));
        d = pairs.map(|(x, y)| (x - y).abs()).fold(d, f64::max);
    }
    d
}

/// `--mcap` on `live`, `replay` and `trench`: one file per run, named after the run
/// when there are several; a live site's MCAP imports back to the field log of the
/// same site dug by `field` (to 1e-12); the trench's base steps back pass by pass.
#[test]
fn live_replay_and_trench_write_their_runs_as_mcap() {
    let dir = tmp(P, "runs");
    let live = dir.join("live.mcap");
    succeeds(&argv(
        "live --cuts 2 --passes 2 --controllers dlc --seed 9 --mcap {}",
        &[s(&live)],
    ));
    assert!(!live.exists(), "several runs: one file per run");
    let site2 = dir.join("live-dlc-site2.mcap");
    assert!(dir.join("live-dlc-site1.mcap").is_file() && site2.is_file());
    let meta = iterdig_log::mcap_io::read_metadata(&site2).unwrap();
    let seed = &meta["iterdig"]["site_seed"];
    assert_eq!(seed, &iterdig_model::rng::derive_seed(9, 1).to_string());
    let field = dir.join("field");
    succeeds(&argv(
        "field --passes 2 --controller dlc --seed {} --out {}",
        &[seed, s(&field)],
    ));
    let back = dir.join("site2.csv");
    succeeds(&["log", "import", s(&site2), "--out", s(&back)]);
    let a = iterdig_io::read_field_log(field.join("field_log.csv")).unwrap();
    let b = iterdig_io::read_field_log(&back).unwrap();
    let d = max_diff(&a, &b);
    assert!(d <= 1e-12, "{d}");

    let replay = dir.join("replay.mcap");
    let data = common::root().join("data/paper/cut_B.csv");
    succeeds(&argv(
        "replay --data {} --controllers ilc --repeat 1 --mcap {}",
        &[s(&data), s(&replay)],
    ));
    let meta = iterdig_log::mcap_io::read_metadata(&replay).unwrap();
    assert_eq!(meta["iterdig"]["controller"], "ilc");
    assert_eq!(meta["iterdig"]["cut"], "B");
    let recorded: usize = meta["iterdig"]["recorded_passes"].parse().unwrap();
    let back = dir.join("replay.csv");
    succeeds(&["log", "import", s(&replay), "--out", s(&back)]);
    assert_eq!(
        iterdig_io::read_field_log(&back).unwrap().passes.len(),
        recorded + 1
    );

    let trench = dir.join("trench.mcap");
    let (out, _) = succeeds(&argv(
        "trench --length 2 --max-passes 2 --controller ct --json --mcap {}",
        &[s(&trench)],
    ));
    let r: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(r.get("record").is_none(), "the JSON result carries no logs");
    let passes: Vec<usize> = r["passes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p.as_u64().unwrap() as usize)
        .collect();
    let cuts: Vec<f64> = numbers(&r["base_x_m"]);
    let meta = iterdig_log::mcap_io::read_metadata(&trench).unwrap();
    let bases: Vec<f64> = meta["iterdig"]["base_x_m"]
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    let expected: Vec<f64> = cuts
        .iter()
        .zip(&passes)
        .flat_map(|(&b, &n)| std::iter::repeat(b).take(n))
        .collect();
    assert_eq!(bases, expected);
    assert!(cuts.len() >= 2);
}
