//! `--model-config` (issue 12): F and the VSO's model from another machine file while
//! the plant is `--config`, through the one `SetupArgs::context` of replay, table1,
//! live, field, trench and reproduce.

mod common;

use common::{iterdig, s, tmp};

fn replay(extra: &[&str]) -> (String, String) {
    let mut args = vec![
        "replay",
        "--data",
        "data/paper/cut_A.csv",
        "--controllers",
        "dlc,vso",
        "--repeat",
        "0",
        "--json",
    ];
    args.extend_from_slice(extra);
    let (code, out, err) = iterdig(&args);
    assert_eq!(code, 0, "{err}");
    (out, err)
}

#[test]
fn a_model_file_moves_f_and_the_vso_and_the_plants_own_file_moves_nothing() {
    let (plain, err) = replay(&[]);
    assert!(!err.contains("--model-config"), "{err}");
    // The plant's own file as the model: the same bytes, the VSO scaled by exactly 1.
    let (same, err) = replay(&["--model-config", "configs/pc05.toml"]);
    assert_eq!(same, plain);
    assert!(err.contains("m, d and W × [1.0, 1.0, 1.0]"), "{err}");
    // A model whose valves are 20 % stronger than the plant's: F·r, the DLC and the
    // VSO's observer change (its d scaled by ≈ 1/1.2, named on stderr).
    let dir = tmp("cli_model", "strong");
    let text = std::fs::read_to_string(common::root().join("configs/pc05.toml")).unwrap();
    let strong = text.replace("valve_gain = 3.5e-7", "valve_gain = 4.2e-7");
    assert_eq!(strong.matches("4.2e-7").count(), 3);
    let file = dir.join("strong.toml");
    std::fs::write(&file, strong).unwrap();
    let (moved, err) = replay(&["--model-config", s(&file)]);
    let v: serde_json::Value = serde_json::from_str(&moved).unwrap();
    let p: serde_json::Value = serde_json::from_str(&plain).unwrap();
    for c in ["dlc", "vso"] {
        assert_ne!(
            v["controllers"][c]["rms_m"], p["controllers"][c]["rms_m"],
            "{c}"
        );
    }
    let scale: Vec<f64> = err
        .split("m, d and W × [")
        .nth(1)
        .and_then(|t| t.split(']').next())
        .unwrap_or_else(|| panic!("no VSO note in {err}"))
        .split(", ")
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(scale.len(), 3);
    // One encoder count of the step test is ≤ 1.7 % of the boom's speed (see
    // iterdig-experiments/tests/sweep.rs); 0.05 only separates 1/1.2 from 1 and 1.2.
    assert!(
        scale.iter().all(|r| (r - 1.0 / 1.2).abs() < 0.05),
        "{scale:?}"
    );
}
