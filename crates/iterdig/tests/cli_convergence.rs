//! `iterdig convergence`: the lifted analysis from the command line. Oracle for the
//! verdicts: docs/control.md's measurement that the ILC with D = 6.4 diverges in the
//! replay (106.5 cm mean RMS against 14.9 cm) while the shipped DLC learns in about one
//! pass; here each law is linearised at its own final feedforward (ILC at D = 6.4:
//! ρ = 1.051, with 1 092 of 2 403 feedforward columns at a valve stop; DLC 0.0232).

mod common;
use common::{exits_with, file, s, succeeds, tmp};
use serde_json::Value;

#[test]
fn a_settings_file_with_the_cliff_gain_is_reported_as_not_converging() {
    let dir = tmp("convergence", "d64");
    let settings = file(&dir, "d64.toml", "[ilc]\nd = [6.4, 6.4, 6.4]\n");
    let cut_a = common::root().join("data/paper/cut_A.csv");
    let (stdout, _) = succeeds(&[
        "convergence",
        "--data",
        s(&cut_a),
        "--settings",
        s(&settings),
        "--json",
    ]);
    let v: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["cut"], "A");
    assert_eq!(v["repeat"], 4);
    let laws = v["laws"].as_array().unwrap();
    assert_eq!(laws.len(), 2);
    let (ilc, dlc) = (&laws[0], &laws[1]);
    assert_eq!(
        (ilc["controller"].as_str(), dlc["controller"].as_str()),
        (Some("ilc"), Some("dlc"))
    );
    assert_eq!(ilc["pass"], 12);
    assert_eq!(ilc["converges"], false);
    assert!(ilc["spectral_radius"].as_f64().unwrap() > 1.0);
    assert_eq!(dlc["converges"], true);
    assert!(dlc["spectral_radius"].as_f64().unwrap() < 0.1);
    let zero = ilc["zero_columns"].as_u64().unwrap();
    assert!(zero > 0 && zero < 3 * 801);
    // σ̄ ≥ ρ for every matrix (ρ within its power iteration's 2e-3); the DLC is monotone.
    for law in laws {
        let (rho, sigma) = (
            law["spectral_radius"].as_f64().unwrap(),
            law["max_singular_value"].as_f64().unwrap(),
        );
        assert!(sigma >= rho * (1.0 - 2e-3), "{law}");
        assert_eq!(law["monotone"], sigma < 1.0, "{law}");
        let share = law["amplified_share_at_stop"].as_f64().unwrap();
        assert!((0.0..=1.0 + 1e-12).contains(&share), "{law}");
        assert!(
            ["boom", "stick", "bucket"].contains(&law["most_amplified_joint"].as_str().unwrap())
        );
        assert!((0.0..=8.0).contains(&law["most_amplified_time_s"].as_f64().unwrap()));
    }
    assert_eq!(
        (ilc["monotone"].as_bool(), dlc["monotone"].as_bool()),
        (Some(false), Some(true))
    );
}

#[test]
fn a_law_without_pass_to_pass_learning_is_exit_2() {
    let cut_a = common::root().join("data/paper/cut_A.csv");
    for law in ["vso", "ct"] {
        let err = exits_with(
            2,
            &["convergence", "--data", s(&cut_a), "--controllers", law],
        );
        assert!(
            err.contains(&format!(
                "{law} has no pass-to-pass learning (expected ilc or dlc)"
            )),
            "{err}"
        );
    }
}
