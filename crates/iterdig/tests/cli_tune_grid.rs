//! `iterdig tune --grid FILE`: a small grid. The best point it chooses is checked
//! against two independent paths: a direct `iterdig replay` of every grid point (its
//! settings written as a controller-settings file) whose mean per-pass RMS must equal
//! the trial's score, and the shipped settings, which are the best point of the full
//! grid on cut A (docs/benchmark.md §3) and so must win any grid that contains them.
//! Also: the controllers the grid leaves out keep their settings, the same bytes with
//! one and two threads, and bad grid files are exit 2 naming file, line, key and value.

mod common;
use common::{file, iterdig, iterdig_env, s, tmp};
use serde_json::Value;

/// The shipped settings with `[dlc]`'s diff_half_width and q_filter_hz replaced
/// (q_filter_hz `None`: the key left out of a complete file, i.e. no Q-filter).
fn settings_with_dlc(hw: u64, q: Option<f64>) -> String {
    let shipped = std::fs::read_to_string(common::root().join("configs/controllers.toml")).unwrap();
    let mut out = String::new();
    let mut table = "";
    for line in shipped.lines() {
        if line.starts_with('[') {
            table = if line.trim() == "[dlc]" {
                "dlc"
            } else {
                "other"
            };
        }
        if table == "dlc" && line.starts_with("diff_half_width") {
            out += &format!("diff_half_width = {hw}\n");
        } else if table == "dlc" && line.starts_with("q_filter_hz") {
            if let Some(q) = q {
                out += &format!("q_filter_hz = {q:?}\n");
            }
        } else {
            out += line;
            out.push('\n');
        }
    }
    out
}

/// (diff_half_width, q_filter_hz) of a DLC trial's label
/// (`diff_half_width = 20, q_filter_hz = Some(0.5)`).
fn dlc_point(label: &str) -> (u64, Option<f64>) {
    let (hw, q) = label.split_once(", ").unwrap();
    let hw = hw
        .strip_prefix("diff_half_width = ")
        .unwrap()
        .parse()
        .unwrap();
    let q = q.strip_prefix("q_filter_hz = ").unwrap();
    let q = (q != "None").then(|| {
        q.strip_prefix("Some(")
            .unwrap()
            .strip_suffix(')')
            .unwrap()
            .parse()
            .unwrap()
    });
    (hw, q)
}

#[test]
fn a_small_grid_chooses_the_point_a_direct_replay_ranks_best() {
    let dir = tmp("tune-grid", "small");
    // Four points, the shipped one (20, 0.5 Hz) among them, in no particular order.
    let grid = file(
        &dir,
        "grid.toml",
        "[dlc]\ndiff_half_width = [3, 20]\nq_filter_hz = [\"none\", 0.5]\n",
    );
    let args = ["tune", "--grid", s(&grid), "--json"];
    let [one, two] = ["1", "2"].map(|n| {
        let (c, out, err) = iterdig_env(&args, &[("RAYON_NUM_THREADS", n)]);
        assert_eq!(c, 0, "{n} thread(s): {err}");
        out
    });
    assert!(one == two, "one and two threads differ");
    let rep: Value = serde_json::from_str(&one).unwrap();
    let trials = rep["trials"].as_array().unwrap();
    assert_eq!(trials.len(), 4, "{trials:?}");
    assert!(
        trials.iter().all(|t| t["controller"] == "dlc"),
        "{trials:?}"
    );

    // Every trial's score is the mean per-pass RMS of a direct replay of its point.
    let mut best: Option<((u64, Option<f64>), f64)> = None;
    for t in trials {
        let point = dlc_point(t["settings"].as_str().unwrap());
        let settings = dir.join(format!("dlc_{}_{:?}.toml", point.0, point.1));
        std::fs::write(&settings, settings_with_dlc(point.0, point.1)).unwrap();
        let (c, out, err) = iterdig(&[
            "replay",
            "--data",
            "data/paper/cut_A.csv",
            "--controllers",
            "dlc",
            "--settings",
            s(&settings),
            "--json",
        ]);
        assert_eq!(c, 0, "{point:?}: {err}");
        assert!(
            err.is_empty(),
            "a complete settings file, nothing from the shipped one: {err}"
        );
        let r: Value = serde_json::from_str(&out).unwrap();
        let rms: Vec<f64> = r["controllers"]["dlc"]["rms_m"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let mean = rms.iter().sum::<f64>() / rms.len() as f64;
        let score = t["score_m"].as_f64().unwrap();
        println!("{point:?}: tune {score:.6} m, replay {mean:.6} m");
        assert!(
            (score - mean).abs() <= 1e-12 * mean,
            "{point:?}: {score} vs {mean}"
        );
        if best.is_none_or(|(_, b)| mean < b) {
            best = Some((point, mean));
        }
    }
    let ((hw, q), _) = best.unwrap();
    assert_eq!(rep["dlc"]["diff_half_width"].as_u64(), Some(hw));
    assert_eq!(rep["dlc"]["q_filter_hz"].as_f64(), q);
    // The shipped point is the full grid's best, so it wins this subgrid too.
    assert_eq!((hw, q), (20, Some(0.5)));

    // The controllers the grid leaves out keep the shipped settings, to the bit: the
    // TOML the text output ends with, read by the toml crate (serde_json's default
    // float parser is not exact to the last bit).
    let (c, text, err) = iterdig(&["tune", "--grid", s(&grid)]);
    assert_eq!(c, 0, "{err}");
    assert!(text.contains("ilc: not searched"), "{text}");
    assert!(text.contains("vso: not searched"), "{text}");
    assert!(text.contains("dlc: best of 4 settings"), "{text}");
    // Its best point (20, 0.5 Hz) sits at the end of both keys of this grid: the largest
    // half width, and the smallest cutoff ("none" lies beyond 0.5 Hz). `tune` says so on
    // stderr and in `edges`.
    for (key, value, side) in [
        ("dlc.diff_half_width", 20.0, "largest"),
        ("dlc.q_filter_hz", 0.5, "smallest"),
    ] {
        assert!(
            err.contains(&format!("{key} = {value}, the {side} value searched")),
            "{key}: {err}"
        );
        let edge = rep["edges"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["key"] == key)
            .unwrap_or_else(|| panic!("{key}: {}", rep["edges"]));
        assert_eq!(edge["value"].as_f64(), Some(value));
        assert_eq!(
            (edge["controller"].as_str(), edge["side"].as_str()),
            (Some("dlc"), Some(side))
        );
    }
    assert_eq!(
        rep["edges"].as_array().unwrap().len(),
        2,
        "{}",
        rep["edges"]
    );
    let (_, best) = text
        .split_once("# best settings, for configs/controllers.toml:\n")
        .unwrap();
    let best: toml::Table = toml::from_str(best).unwrap();
    let shipped: toml::Table = toml::from_str(
        &std::fs::read_to_string(common::root().join("configs/controllers.toml")).unwrap(),
    )
    .unwrap();
    assert_eq!(best["ilc"], shipped["ilc"]);
    assert_eq!(best["vso"], shipped["vso"]);
    assert_eq!(best["dlc"], shipped["dlc"], "the shipped DLC point won");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_grid_is_exit_2_naming_file_line_key_and_value() {
    let dir = tmp("tune-grid", "bad");
    // (file text, what the message must name)
    let cases: [(&str, &[&str]); 9] = [
        (
            "[dlc]\ndiff_half_widht = [20]\n",
            &[":2:", "dlc.diff_half_widht", "unknown field"],
        ),
        (
            "[dlc]\nq_filter_hz = [80.0]\n",
            &[":2:", "dlc.q_filter_hz", "80", "(0, 50) Hz"],
        ),
        (
            "[dlc]\nq_filter_hz = [\"nope\"]\n",
            &[":2:", "dlc.q_filter_hz", "\"nope\"", "\"none\""],
        ),
        ("[ilc]\np = []\n", &[":2:", "ilc.p", "0 values", "1 to 100"]),
        ("[ilc]\n\nd = [-1.0]\n", &[":3:", "ilc.d", "-1", "≥ 0"]),
        (
            "[dlc]\ndiff_half_width = [2.5]\n",
            &[":2:", "dlc.diff_half_width", "2.5"],
        ),
        (
            "[dlc]\ndiff_half_width = [0]\n",
            &[":2:", "dlc.diff_half_width", "1..=1000"],
        ),
        (
            "[vso]\ntau_s = [0.002]\npole_rad_s = [10.0]\n",
            &[":3:", "vso.pole_rad_s", "> 1/3"],
        ),
        ("# no tables\n", &["names no controller", "[dlc]"]),
    ];
    for (k, (text, needles)) in cases.iter().enumerate() {
        let grid = dir.join(format!("grid{k}.toml"));
        std::fs::write(&grid, text).unwrap();
        let (c, out, err) = iterdig(&["tune", "--grid", s(&grid), "--json"]);
        assert_eq!(c, 2, "{text:?}: {err}");
        assert!(out.is_empty(), "{text:?}: {out}");
        assert!(err.contains(s(&grid)), "{text:?}: {err}");
        for n in *needles {
            assert!(err.contains(n), "{text:?}: {n:?} not in {err}");
        }
    }
    let (c, _, err) = iterdig(&["tune", "--grid", s(&dir.join("missing.toml"))]);
    assert_eq!(c, 2, "{err}");
    assert!(
        err.contains("missing.toml") && err.contains("cannot read"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
