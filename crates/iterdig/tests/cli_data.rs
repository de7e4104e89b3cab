//! CLI contracts of the data subcommands, run as the built binary: JSON shapes, exit
//! code 2 with messages naming the culprit, files written (and not written).

mod common;
use common::{argv, exits_with, iterdig, iterdig_env, root, s, tmp};

/// This file's temporary folders: `iterdig-cli-data-<pid>-<name>`.
const P: &str = "cli-data";

use serde_json::Value;

fn json_of(args: &[&str]) -> Value {
    let (c, so, e) = iterdig(args);
    assert_eq!(c, 0, "{args:?} failed: {e}");
    serde_json::from_str(&so).unwrap_or_else(|err| panic!("{args:?}: not JSON ({err}): {so}"))
}

fn finite_array(v: &Value, len: usize, what: &str) {
    let a = v
        .as_array()
        .unwrap_or_else(|| panic!("{what}: not an array: {v}"));
    assert_eq!(a.len(), len, "{what}: length");
    assert!(
        a.iter()
            .all(|x| x.as_f64().is_some_and(|f| f.is_finite() && f >= 0.0)),
        "{what}: {v}"
    );
}

#[test]
fn replay_json_shape() {
    let v = json_of(&argv(
        "replay --data data/paper/cut_A.csv --controllers ct,ilc,dlc,vso --repeat 2 --json",
        &[],
    ));
    assert_eq!(v["cut"], "A");
    assert_eq!(v["recorded_passes"], 8);
    let ctrl = v["controllers"].as_object().expect("controllers object");
    let mut keys: Vec<&str> = ctrl.keys().map(String::as_str).collect();
    keys.sort();
    assert_eq!(keys, ["ct", "dlc", "ilc", "vso"]);
    for (k, c) in ctrl {
        finite_array(&c["rms_m"], 10, &format!("{k}.rms_m"));
    }
    // Every controller starts from u0 = F·r with the same disturbance: ct, ilc, dlc
    // have identical first passes (vso compensates within the pass already).
    let first = |k: &str| v["controllers"][k]["rms_m"][0].as_f64().unwrap();
    assert_eq!(first("ct"), first("ilc"));
    assert_eq!(first("ct"), first("dlc"));
}

#[test]
fn table1_json_shape() {
    let v = json_of(&["table1", "--json"]);
    let cuts = v["cuts"].as_array().expect("cuts array");
    assert_eq!(cuts.len(), 4);
    let names: Vec<&str> = cuts.iter().map(|c| c["cut"].as_str().unwrap()).collect();
    assert_eq!(names, ["A", "B", "C", "D"]);
    for c in cuts {
        let vp = c["vso"]["pass"].as_u64().expect("vso.pass is a number");
        assert!(vp >= 1);
        let vr = c["vso"]["rms_m"].as_f64().expect("vso.rms_m");
        assert!(vr > 0.0 && vr.is_finite());
        for k in ["dlc", "ilc"] {
            let e = &c[k];
            for key in ["pass", "extra_passes", "rms_m"] {
                assert!(e.get(key).is_some(), "{k}.{key} missing: {e}");
            }
            match e["pass"].as_u64() {
                None => {
                    assert!(e["pass"].is_null());
                    assert!(e["extra_passes"].is_null() && e["rms_m"].is_null());
                }
                Some(p) => {
                    assert_eq!(e["extra_passes"].as_i64().unwrap(), p as i64 - vp as i64);
                    assert!(e["rms_m"].as_f64().unwrap() <= vr);
                }
            }
        }
    }
}

#[test]
fn unknown_controller_is_exit_2_naming_it() {
    let e = exits_with(
        2,
        &argv(
            "replay --data data/paper/cut_A.csv --controllers ct,foo --json",
            &[],
        ),
    );
    assert!(e.contains("foo"), "{e}");
}

#[test]
fn dataset_of_the_wrong_pass_length_is_exit_2() {
    let dir = tmp(P, "short");
    let path = dir.join("cut_S.csv");
    let ds = iterdig_io::Dataset::new("S", vec![vec![[0.0; 3]; 100]]);
    iterdig_io::write_dataset(&path, &ds).unwrap();
    let e = exits_with(2, &["replay", "--data", s(&path), "--controllers", "ct"]);
    for w in ["\"S\"", "pass 1", "100", "801"] {
        assert!(e.contains(w), "message lacks {w}: {e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn malformed_dataset_is_exit_2_naming_file_and_line() {
    let dir = tmp(P, "header");
    let path = dir.join("cut_H.csv");
    std::fs::write(&path, "pass,time,boom,stick,bucket\n1,0,0,0,0\n").unwrap();
    let e = exits_with(2, &["replay", "--data", s(&path)]);
    assert!(e.contains(s(&path)), "{e}");
    assert!(e.contains("line 1"), "{e}");
    // A bad value further down names its line.
    std::fs::write(
        &path,
        "pass,time_s,boom,stick,bucket\n1,0,0,0,0\n1,0.01,0,abc,0\n",
    )
    .unwrap();
    let e = exits_with(2, &["replay", "--data", s(&path)]);
    assert!(
        e.contains(s(&path)) && e.contains("line 3") && e.contains("abc"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn inspect_soil_json() {
    let keys = [
        "soil",
        "depth",
        "rake",
        "velocity",
        "surcharge",
        "beta",
        "n_gamma",
        "n_c",
        "n_a",
        "n_q",
        "n_i",
        "force",
        "horizontal",
        "vertical",
    ];
    let at = |depth: &str| {
        json_of(&argv(
            "inspect soil --preset sandy-clay-loam --depth {} --rake 1.0 --json",
            &[depth],
        ))
    };
    let v = at("0.2");
    let obj = v.as_object().unwrap();
    for k in keys {
        assert!(obj.contains_key(k), "missing {k}: {v}");
    }
    let mut sk: Vec<&str> = v["soil"]
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    sk.sort();
    assert_eq!(sk, ["adhesion", "cohesion", "delta", "density", "phi"]);
    let f = |k: &str| v[k].as_f64().unwrap();
    assert_eq!(f("depth"), 0.2);
    assert_eq!(f("rake"), 1.0);
    // The preset's angles are given in degrees: 32° and 21° (crates/iterdig-soil/presets).
    approx::assert_relative_eq!(
        v["soil"]["phi"].as_f64().unwrap(),
        32f64.to_radians(),
        max_relative = 1e-12
    );
    approx::assert_relative_eq!(
        v["soil"]["delta"].as_f64().unwrap(),
        21f64.to_radians(),
        max_relative = 1e-12
    );
    let delta = v["soil"]["delta"].as_f64().unwrap();
    let force = f("force");
    assert!(force > 0.0);
    approx::assert_relative_eq!(
        f("horizontal"),
        force * (1.0 + delta).sin(),
        max_relative = 1e-9
    );
    approx::assert_relative_eq!(
        f("vertical"),
        force * (1.0 + delta).cos(),
        max_relative = 1e-9
    );
    // Force grows with depth.
    let forces: Vec<f64> = ["0.05", "0.1", "0.2", "0.4"]
        .iter()
        .map(|d| at(d)["force"].as_f64().unwrap())
        .collect();
    assert!(
        forces.windows(2).all(|w| w[1] > w[0]),
        "force vs depth {forces:?}"
    );
}

#[test]
fn inspect_soil_unknown_preset_lists_the_valid_ones() {
    let e = exits_with(
        2,
        &argv("inspect soil --preset peat --depth 0.2 --rake 1.0", &[]),
    );
    for w in [
        "peat",
        "sandy-clay-loam",
        "clay-bricks-roots",
        "loose-sand",
        "compacted-clay",
    ] {
        assert!(e.contains(w), "lacks {w}: {e}");
    }
}

#[test]
fn soil_toml_out_of_range_names_key_value_and_range() {
    let dir = tmp(P, "soil");
    let preset =
        std::fs::read_to_string(root().join("crates/iterdig-soil/presets/sandy-clay-loam.toml"))
            .unwrap();
    let mut done = false;
    let mut line = 0;
    let text: String = preset
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if !done && l.trim_start().starts_with("phi_deg") {
                done = true;
                line = i + 1;
                "phi_deg = 75.0".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert!(done);
    let path = dir.join("steep.toml");
    std::fs::write(&path, text + "\n").unwrap();
    let e = exits_with(
        2,
        &argv(
            "inspect soil --preset {} --depth 0.2 --rake 1.0 --json",
            &[s(&path)],
        ),
    );
    assert!(
        e.contains(&format!("{}:{line}", s(&path))),
        "names file and line {line}: {e}"
    );
    assert!(e.contains("phi_deg"), "names the key: {e}");
    assert!(e.contains("75"), "names the value: {e}");
    // The range: 0 ≤ phi_deg ≤ 60 (docs/soil.md).
    assert!(e.contains("60"), "states the valid range: {e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn field_writes_exactly_its_three_files() {
    let dir = tmp(P, "field");
    let out = dir.join("run");
    let v = json_of(&argv(
        "field --soil sandy-clay-loam --passes 2 --out {} --json",
        &[s(&out)],
    ));
    finite_array(&v["rms_m"], 2, "rms_m");
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["field_log.csv", "summary.json", "terrain.csv"]);
    let log = iterdig_io::read_field_log(out.join("field_log.csv")).unwrap();
    assert_eq!(log.passes.len(), 2);
    // clamped_fraction recounted from the written commands (an independent oracle):
    // pass 1 of this site saturates the stick and bucket valves (measured 0.53, 0.526,
    // with the soil force at every RK4 stage, a36a572, 2026-12-22; 0.53 on the rock
    // capture from the near side, f6cb4d3, and on the avalanche's projection step; 0.45
    // before it).
    for (k, p) in log.passes.iter().enumerate() {
        let at_stop =
            p.u.iter()
                .filter(|u| u.iter().any(|v| v.abs() >= 1.0))
                .count();
        let want = at_stop as f64 / p.u.len() as f64;
        assert_eq!(
            v["clamped_fraction"][k].as_f64().unwrap(),
            want,
            "pass {}",
            k + 1
        );
        let per = v["clamped_fraction_per_valve"][k].as_array().unwrap();
        assert_eq!(per.len(), 3);
        for j in 0..3 {
            let n = p.u.iter().filter(|u| u[j].abs() >= 1.0).count();
            assert_eq!(per[j].as_f64().unwrap(), n as f64 / p.u.len() as f64);
        }
    }
    assert!(v["clamped_fraction"][0].as_f64().unwrap() > 0.0);
    let terrain = iterdig_io::read_terrain(out.join("terrain.csv")).unwrap();
    assert_eq!(terrain.first().unwrap().pass, 0);
    assert_eq!(terrain.last().unwrap().pass, 2);
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary, v, "summary.json = the printed JSON");
    // --out naming an existing file.
    let file = dir.join("a_file");
    std::fs::write(&file, "keep").unwrap();
    let e = exits_with(2, &["field", "--passes", "1", "--out", s(&file)]);
    assert!(e.contains(s(&file)), "{e}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn live_json_shape() {
    let v = json_of(&["live", "--cuts", "2", "--passes", "2", "--json"]);
    finite_array(&v["controllers"]["dlc"]["mean_rms_m"], 2, "dlc.mean_rms_m");
    let per_cut = v["controllers"]["dlc"]["per_cut_rms_m"].as_array().unwrap();
    assert_eq!(per_cut.len(), 2);
    let clamped = &v["controllers"]["dlc"]["per_cut_clamped_fraction"];
    for p in 0..2 {
        let mean = (clamped[0][p].as_f64().unwrap() + clamped[1][p].as_f64().unwrap()) / 2.0;
        let got = v["controllers"]["dlc"]["clamped_fraction"][p]
            .as_f64()
            .unwrap();
        approx::assert_relative_eq!(got, mean, max_relative = 1e-12);
        assert!((0.0..=1.0).contains(&got));
    }
    // mean = average of the per-cut values (independent recomputation).
    for p in 0..2 {
        let mean = (per_cut[0][p].as_f64().unwrap() + per_cut[1][p].as_f64().unwrap()) / 2.0;
        approx::assert_relative_eq!(
            v["controllers"]["dlc"]["mean_rms_m"][p].as_f64().unwrap(),
            mean,
            max_relative = 1e-12
        );
    }
}

#[test]
fn trench_json_shape() {
    let v = json_of(&["trench", "--max-passes", "2", "--json"]);
    let passes = v["passes"].as_array().expect("passes");
    let base = v["base_x_m"].as_array().expect("base_x_m");
    assert!(!passes.is_empty());
    assert_eq!(passes.len(), base.len(), "one entry per cut");
    assert!(passes
        .iter()
        .all(|p| (1..=2).contains(&p.as_u64().unwrap())));
    let rms = v["rms_m"].as_array().unwrap();
    for (p, r) in passes.iter().zip(rms) {
        assert_eq!(r.as_array().unwrap().len() as u64, p.as_u64().unwrap());
    }
    let f = v["final_profile_rms_m"]
        .as_f64()
        .expect("final_profile_rms_m");
    assert!(f.is_finite() && f >= 0.0);
}

const SUBCOMMANDS: &[&[&str]] = &[
    &["field"],
    &["dataset"],
    &["dataset", "extract"],
    &["dataset", "generate"],
    &["replay"],
    &["table1"],
    &["live"],
    &["trench"],
    &["tune"],
    &["convergence"],
    &["reproduce"],
    &["inspect"],
    &["inspect", "soil"],
    &["inspect", "arm"],
    &["inspect", "dynamics"],
    &["inspect", "ik"],
    &["inspect", "path"],
    &["bench"],
];

#[test]
fn every_subcommand_has_help_and_rejects_unknown_flags() {
    let (c, so, _) = iterdig(&["--help"]);
    assert_eq!(c, 0);
    for sc in SUBCOMMANDS {
        let name = sc.last().unwrap();
        assert!(so.contains(sc[0]), "top-level help lists {}", sc[0]);
        let mut a = sc.to_vec();
        a.push("--help");
        let (c, so, e) = iterdig(&a);
        assert_eq!(c, 0, "{a:?}: {e}");
        assert!(so.contains("Usage"), "{a:?}: {so}");
        let mut a = sc.to_vec();
        a.push("--no-such-flag");
        let (c, _, e) = iterdig(&a);
        assert_eq!(c, 2, "{a:?} ({name}): {e}");
        assert!(e.contains("--no-such-flag"), "{a:?}: {e}");
    }
}

#[test]
fn field_never_dumps_more_than_the_rated_load() {
    // issue 8 §1: pass 1 in clay-bricks-roots used to dump 166 kg (the whole heap in
    // front of the lip) against a rated load of 58 kg
    for soil in ["sandy-clay-loam", "clay-bricks-roots"] {
        let rated = iterdig_soil::BucketParams::default().capacity
            * iterdig_soil::load_preset(soil).unwrap().loose.density;
        for seed in ["303", "404"] {
            let dir = tmp(P, &format!("rated-{soil}-{seed}"));
            let v = json_of(&argv(
                "field --soil {} --seed {} --passes 3 --out {} --json",
                &[soil, seed, s(&dir.join("run"))],
            ));
            let r = v["rated_mass_kg"].as_f64().expect("rated_mass_kg");
            assert!((r - rated).abs() < 1e-9, "{soil}: {r} vs {rated}");
            let fill = v["fill_mass_kg"].as_array().unwrap();
            assert_eq!(fill.len(), 3);
            for (k, m) in fill.iter().enumerate() {
                let m = m.as_f64().unwrap();
                assert!(
                    m <= r + 1e-9,
                    "{soil} seed {seed} pass {}: {m} kg > {r} kg",
                    k + 1
                );
            }
        }
    }
}

/// `inspect soil` outside the FEE's validity (issue 10): exit 2 with a message naming
/// the cause, nothing on stdout — never a number.
#[test]
fn inspect_soil_outside_fee_validity_exits_2() {
    for (args, needle) in [
        (
            ["--depth", "0.2", "--rake", "2.2", "--velocity", "0.3"],
            "no admissible failure plane",
        ),
        (
            ["--depth", "1e155", "--rake", "1.0", "--velocity", "0.3"],
            "depth",
        ),
        (
            ["--depth", "0.2", "--rake", "1.0", "--velocity", "1e200"],
            "velocity",
        ),
    ] {
        let mut a = vec!["inspect", "soil"];
        a.extend(args);
        a.push("--json");
        let (c, out, err) = iterdig(&a);
        assert_eq!(c, 2, "{a:?}: exit {c}, stdout {out}, stderr {err}");
        assert!(out.is_empty(), "{a:?} printed {out}");
        assert!(err.contains(needle), "{a:?}: {err}");
    }
    // Inside the validity it is a number.
    let (c, out, err) = iterdig(&argv("inspect soil --depth 0.2 --rake 1.0 --json", &[]));
    assert_eq!(c, 0, "{err}");
    assert!(out.contains("\"force\""), "{out}");
}

/// Determinism across thread counts (docs/user-guide.md §9): live, trench and tune run
/// in rayon's global pool, sized by RAYON_NUM_THREADS; one and two threads give the
/// same bytes on stdout. (`replay` is checked in-process in iterdig-experiments'
/// replay test; `reproduce` in reproduce.rs, every file with one thread then two.)
/// Negative control, run once: the JSON of `live --seed 10` differs from `--seed 9`'s,
/// so the comparison sees the numbers.
#[test]
fn live_trench_and_tune_give_the_same_bytes_with_one_and_two_threads() {
    let runs: [&[&str]; 3] = [
        &["live", "--cuts", "3", "--passes", "2", "--json"],
        &["trench", "--length", "1.5", "--max-passes", "2", "--json"],
        &["tune", "--repeat", "0", "--json"],
    ];
    for args in runs {
        let [one, two] = ["1", "2"].map(|n| {
            let (c, so, e) = iterdig_env(args, &[("RAYON_NUM_THREADS", n)]);
            assert_eq!(c, 0, "{args:?} with {n} thread(s): {e}");
            so
        });
        assert!(one.len() > 100, "{args:?}: {one}");
        assert!(one == two, "{args:?}: one and two threads differ");
    }
    let (_, other_seed, _) = iterdig(&argv("live --cuts 3 --passes 2 --seed 10 --json", &[]));
    let (_, seed9, _) = iterdig_env(runs[0], &[("RAYON_NUM_THREADS", "2")]);
    assert_ne!(other_seed, seed9, "the seed must reach the numbers");
}

/// Live-trial values (not only their shape): every site is dug by each controller from
/// the same seed, and before their first update the learners send what `ct` sends
/// (F·r + C(e), nothing learned yet), so pass 1 has the same RMS bits for ct, ilc and
/// dlc on every site; pass 2 differs once they have learned. Measured (2 sites; with the
/// soil force at every RK4 stage, a36a572, 2026-12-22): pass 1 equal to the bit (47.2
/// and 40.1 cm), pass 2 ct 42.6/31.6 cm, ilc 41.1/22.7 cm, dlc 39.8/26.7 cm (on the rock
/// capture from the near side, f6cb4d3: pass 1 47.1/39.1 cm, pass 2 ct 41.0/27.1, ilc
/// 40.1/28.5, dlc 38.7/26.9 cm; on the avalanche's projection step the same but dlc
/// 38.8/26.2 cm; before it: ct 40.7/25.1, ilc 38.9/21.7, dlc 38.5/24.9 cm). A controller
/// that learned from the wrong site, a per-controller site seed, or a learner whose
/// first pass is not ct fails.
#[test]
fn live_learners_start_as_ct_on_the_same_sites() {
    let v = json_of(&argv(
        "live --controllers ct,ilc,dlc --cuts 2 --passes 2 --json",
        &[],
    ));
    let rms = |k: &str, cut: usize, pass: usize| {
        v["controllers"][k]["per_cut_rms_m"][cut][pass]
            .as_f64()
            .unwrap()
    };
    for cut in 0..2 {
        for k in ["ilc", "dlc"] {
            assert_eq!(
                rms(k, cut, 0).to_bits(),
                rms("ct", cut, 0).to_bits(),
                "{k} site {cut} pass 1"
            );
            assert_ne!(
                rms(k, cut, 1),
                rms("ct", cut, 1),
                "{k} site {cut} pass 2 did not learn"
            );
        }
    }
    assert_ne!(rms("ct", 0, 0), rms("ct", 1, 0), "the two sites differ");
}
