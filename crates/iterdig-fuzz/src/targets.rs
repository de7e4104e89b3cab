//! The fuzz targets: one per parser, each with its seed documents, a dictionary and,
//! for the CSV formats, a generator of random well-formed documents that the
//! mutations then damage (so the deep rules — pass order, 100 Hz grid, column groups —
//! are reached, not only the header check).

use std::fmt::Write as _;
use std::io::Cursor;

use iterdig_io::{read_dataset_from, read_field_log_from, read_terrain_from, FIELD_LOG_COLUMNS};
use iterdig_model::rng::Rng;
use iterdig_sim::MachineConfig;

use crate::finite::first_non_finite;
use crate::mutate::{below, pick, NASTY_VALUES};
use crate::{check_message, Target, Verdict};

/// Every target, in report order.
pub fn all() -> Vec<Target> {
    vec![
        machine_toml(),
        settings_toml(),
        soil_toml(),
        dataset_csv(),
        field_log_csv(),
        terrain_csv(),
        crate::cli::cli_args(),
    ]
}

/// The target called `name`.
pub fn by_name(name: &str) -> Option<Target> {
    all().into_iter().find(|t| t.name == name)
}

/// A TOML target: mutations of its `seeds` only (no generator), with the dictionary
/// of its `keys`.
fn toml_target(
    name: &'static str,
    seeds: Vec<Vec<u8>>,
    keys: &[&str],
    check: fn(&[u8]) -> Result<Verdict, String>,
) -> Target {
    Target {
        name,
        seeds,
        dict: toml_dict(keys),
        generate: None,
        check,
    }
}

fn toml_dict(keys: &[&str]) -> Vec<Vec<u8>> {
    let mut d: Vec<Vec<u8>> = [
        "\n[x]\n",
        "[[a]]\n",
        "\"\"\"",
        "'''",
        " = ",
        "a.b.c = 1\n",
        "# c\n",
        "{ x = 1 }",
        "[1, 2, 3, nan, \"x\"]",
        "\r\n",
        "\\u0000",
        "\u{1b}[31m",
        "1979-05-27T07:32:00Z",
    ]
    .iter()
    .map(|s| s.as_bytes().to_vec())
    .collect();
    d.extend(keys.iter().map(|k| format!("\n{k} = ").into_bytes()));
    d.extend(NASTY_VALUES.iter().map(|v| v.as_bytes().to_vec()));
    d
}

/// Comments removed: the same keys in half the bytes (faster cases, same coverage).
fn strip_comments(text: &str) -> String {
    text.lines()
        .map(|l| match l.find('#') {
            Some(i) if !l[..i].contains('"') => l[..i].trim_end(),
            _ => l,
        })
        .filter(|l| !l.is_empty())
        .map(|l| format!("{l}\n"))
        .collect()
}

fn text_of(input: &[u8]) -> std::borrow::Cow<'_, str> {
    String::from_utf8_lossy(input)
}

fn finite<T: serde::Serialize>(v: &T, what: &str) -> Result<(), String> {
    match first_non_finite(v) {
        Some(p) => Err(format!("accepted a {what} with a non-finite value: {p}")),
        None => Ok(()),
    }
}

/// The verdict on one parse, the same for every target: a rejection must carry a
/// clean message ([`check_message`]); an accepted `what` must hold no non-finite
/// value and pass `invariants` (the target's own checks).
fn verdict<T: serde::Serialize, E: std::fmt::Display>(
    parsed: Result<T, E>,
    what: &str,
    invariants: impl FnOnce(&T) -> Result<(), String>,
) -> Result<Verdict, String> {
    match parsed {
        Err(e) => check_message(&e.to_string()),
        Ok(v) => {
            finite(&v, what)?;
            invariants(&v)?;
            Ok(Verdict::Accepted)
        }
    }
}

// ---------------------------------------------------------------- machine TOML

fn machine_toml() -> Target {
    let full = iterdig_sim::config::DEFAULT_CONFIG_TOML;
    // Comment-free copies weighted 3:1: the same keys in half the bytes.
    let seeds = vec![
        full.as_bytes().to_vec(),
        strip_comments(full).into_bytes(),
        strip_comments(full).into_bytes(),
        strip_comments(full).into_bytes(),
    ];
    let keys = [
        "kp",
        "com",
        "sample_rate_hz",
        "substeps",
        "bore",
        "duration",
    ];
    toml_target("machine-toml", seeds, &keys, check_machine)
}

fn check_machine(input: &[u8]) -> Result<Verdict, String> {
    let text = text_of(input);
    let parsed = MachineConfig::from_toml_str(&text, "fuzz.toml");
    verdict(parsed, "machine file", |cfg| {
        // A validated configuration must build its model and either give a
        // reference path or a clean error (never a panic).
        let m = cfg.machine();
        // The reference depends on the arm and the path only: most accepted cases
        // mutate other tables, so each distinct (arm, path) is computed once.
        if !first_time(&format!("{:?}{:?}", cfg.arm, cfg.path)) {
            return Ok(());
        }
        match iterdig_model::path::cut_reference(&m.arm, &cfg.path) {
            Ok(r) => {
                let bad = r.joints.q.iter().chain(&r.joints.qd).chain(&r.joints.qdd);
                if bad.flat_map(|v| v.iter()).any(|x| !x.is_finite()) {
                    return Err("accepted path gives a non-finite reference".into());
                }
            }
            Err(e) => check_message(&e.to_string()).map(|_| ())?,
        }
        Ok(())
    })
}

/// True the first time this thread sees `key` (a bounded memo: cleared when full).
fn first_time(key: &str) -> bool {
    use std::cell::RefCell;
    use std::collections::HashSet;
    thread_local! {
        static SEEN: RefCell<HashSet<u64>> = RefCell::new(HashSet::new());
    }
    let h = key.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    });
    SEEN.with(|s| {
        let mut s = s.borrow_mut();
        if s.len() > 100_000 {
            s.clear();
        }
        s.insert(h)
    })
}

// ---------------------------------------------------------------- settings TOML

fn settings_toml() -> Target {
    let full = iterdig_experiments::setup::DEFAULT_CONTROLLERS_TOML;
    let seeds = vec![
        full.as_bytes().to_vec(),
        strip_comments(full).into_bytes(),
        b"[ilc]\np = [1.0, 1.0, 1.0]\n[dlc]\n[vso]\n".to_vec(),
    ];
    let keys = ["p", "d", "q_filter_hz", "diff_order", "l2", "w", "gamma_e"];
    toml_target("settings-toml", seeds, &keys, check_settings)
}

fn check_settings(input: &[u8]) -> Result<Verdict, String> {
    let text = text_of(input);
    let parsed = iterdig_experiments::ControllerSettings::from_toml_str(&text, "fuzz.toml", 0.01)
        .map_err(|e| format!("{e:#}"));
    verdict(parsed, "settings file", |_| Ok(()))
}

// ---------------------------------------------------------------- soil TOML

fn soil_toml() -> Target {
    let mut seeds = Vec::new();
    for name in iterdig_soil::SoilPreset::names() {
        let text = iterdig_soil::SoilPreset::text(name).expect("preset text");
        seeds.push(text.as_bytes().to_vec());
        seeds.push(strip_comments(text).into_bytes());
    }
    let keys = [
        "phi_deg",
        "cohesion",
        "density",
        "rate",
        "radius_max",
        "strength",
    ];
    toml_target("soil-toml", seeds, &keys, check_soil)
}

fn check_soil(input: &[u8]) -> Result<Verdict, String> {
    let text = text_of(input);
    verdict(
        iterdig_soil::parse_soil(&text, "fuzz.toml"),
        "soil file",
        |_| Ok(()),
    )
}

// ---------------------------------------------------------------- CSV helpers

/// A CSV target whose seeds are the first four documents of its own generator (seeded
/// with `rng_seed`), the generator also serving as the fuzzer's source of fresh cases.
fn generated_csv(
    name: &'static str,
    rng_seed: u64,
    dict: Vec<Vec<u8>>,
    generate: fn(&mut Rng) -> Vec<u8>,
    check: fn(&[u8]) -> Result<Verdict, String>,
) -> Target {
    let mut rng = Rng::new(rng_seed);
    Target {
        name,
        seeds: (0..4).map(|_| generate(&mut rng)).collect(),
        dict,
        generate: Some(generate),
        check,
    }
}

fn csv_dict(header: &str) -> Vec<Vec<u8>> {
    let mut d: Vec<Vec<u8>> = [
        ",",
        "\r\n",
        "\n\n",
        "\"",
        "\"a\nb\"",
        "\u{feff}",
        " ",
        "1,0,0,0,0\n",
        "2,0,0,0,0\n",
        ",,,,",
        "\u{1b}[31m",
    ]
    .iter()
    .map(|s| s.as_bytes().to_vec())
    .collect();
    d.push(format!("{header}\n").into_bytes());
    d.extend(NASTY_VALUES.iter().map(|v| v.as_bytes().to_vec()));
    d
}

/// A value for a generated row: mostly ordinary, sometimes awkward but valid.
fn value(rng: &mut Rng) -> String {
    match below(rng, 8) {
        0 => "0".into(),
        1 => "-0".into(),
        2 => format!("{:e}", rng.uniform_range(-1.0, 1.0)),
        3 => "1e-300".into(),
        _ => format!("{}", rng.uniform_range(-1.0, 1.0)),
    }
}

fn line_end(rng: &mut Rng) -> &'static str {
    if rng.chance(0.2) {
        "\r\n"
    } else {
        "\n"
    }
}

// ---------------------------------------------------------------- dataset CSV

fn dataset_csv() -> Target {
    let dict = csv_dict(iterdig_io::DATASET_HEADER);
    generated_csv("dataset-csv", 1, dict, gen_dataset, check_dataset)
}

fn gen_dataset(rng: &mut Rng) -> Vec<u8> {
    let end = line_end(rng);
    let mut s = format!("{}{end}", iterdig_io::DATASET_HEADER);
    for pass in 1..=1 + below(rng, 4) {
        for i in 0..1 + below(rng, 12) {
            let _ = write!(s, "{pass},{}", i as f64 / 100.0);
            for _ in 0..3 {
                let _ = write!(s, ",{}", value(rng));
            }
            s.push_str(end);
        }
    }
    s.into_bytes()
}

fn check_dataset(input: &[u8]) -> Result<Verdict, String> {
    let parsed = read_dataset_from(Cursor::new(input.to_vec()), "fuzz/cut_F.csv");
    verdict(parsed, "dataset", |ds| {
        if ds.passes.is_empty() || ds.passes.iter().any(Vec::is_empty) {
            return Err("accepted a dataset with an empty pass".into());
        }
        Ok(())
    })
}

// ---------------------------------------------------------------- field-log CSV

fn field_log_csv() -> Target {
    let mut dict = csv_dict(&FIELD_LOG_COLUMNS.join(","));
    dict.extend(
        FIELD_LOG_COLUMNS
            .iter()
            .map(|c| format!(",{c}").into_bytes()),
    );
    generated_csv("fieldlog-csv", 2, dict, gen_field_log, check_field_log)
}

fn gen_field_log(rng: &mut Rng) -> Vec<u8> {
    // Required columns always, each optional group with probability 1/2, an extra
    // column sometimes, in a random order.
    let mut cols: Vec<&str> = vec![
        "pass", "time_s", "q_boom", "q_stick", "q_bucket", "u_boom", "u_stick", "u_bucket",
    ];
    for group in [
        &FIELD_LOG_COLUMNS[5..8],
        &FIELD_LOG_COLUMNS[11..13],
        &FIELD_LOG_COLUMNS[13..15],
    ] {
        if rng.chance(0.5) {
            cols.extend_from_slice(group);
        }
    }
    if rng.chance(0.3) {
        cols.push("note");
    }
    for i in (1..cols.len()).rev() {
        cols.swap(i, below(rng, i + 1));
    }
    let end = line_end(rng);
    let mut s = format!("{}{end}", cols.join(","));
    for pass in 1..=1 + below(rng, 3) {
        for i in 0..1 + below(rng, 8) {
            let row: Vec<String> = cols
                .iter()
                .map(|&c| match c {
                    "pass" => pass.to_string(),
                    "time_s" => format!("{}", i as f64 / 100.0),
                    "note" => pick(rng, &["", "NaN", "\"a,b\"", "ok"]).to_string(),
                    _ => value(rng),
                })
                .collect();
            s.push_str(&row.join(","));
            s.push_str(end);
        }
    }
    s.into_bytes()
}

fn check_field_log(input: &[u8]) -> Result<Verdict, String> {
    let parsed = read_field_log_from(Cursor::new(input.to_vec()), "fuzz/log.csv");
    verdict(parsed, "field log", |log| {
        for (k, p) in log.passes.iter().enumerate() {
            let n = p.time.len();
            let ok = n > 0
                && p.q.len() == n
                && p.u.len() == n
                && p.qd.as_ref().is_none_or(|v| v.len() == n)
                && p.tip.as_ref().is_none_or(|v| v.len() == n)
                && p.soil_force.as_ref().is_none_or(|v| v.len() == n);
            if !ok {
                return Err(format!(
                    "accepted a field log whose pass {} has inconsistent lengths",
                    k + 1
                ));
            }
        }
        Ok(())
    })
}

// ---------------------------------------------------------------- terrain CSV

fn terrain_csv() -> Target {
    let dict = csv_dict(iterdig_io::TERRAIN_HEADER);
    generated_csv("terrain-csv", 3, dict, gen_terrain, check_terrain)
}

fn gen_terrain(rng: &mut Rng) -> Vec<u8> {
    let end = line_end(rng);
    let mut s = format!("{}{end}", iterdig_io::TERRAIN_HEADER);
    for pass in 0..1 + below(rng, 3) {
        let mut x = rng.uniform_range(0.0, 1.0);
        for _ in 0..1 + below(rng, 6) {
            x += rng.uniform_range(0.01, 0.2);
            let state = pick(rng, &["undisturbed", "loose", "compacted"]);
            let _ = write!(s, "{pass},{x},{},{state}{end}", value(rng));
        }
    }
    s.into_bytes()
}

fn check_terrain(input: &[u8]) -> Result<Verdict, String> {
    let parsed = read_terrain_from(Cursor::new(input.to_vec()), "fuzz/terrain.csv");
    verdict(parsed, "terrain file", |_| Ok(()))
}
