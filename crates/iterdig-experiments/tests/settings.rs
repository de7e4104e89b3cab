//! Controller settings files: a partial file overrides the shipped settings key by
//! key; a complete file is read as is; errors keep file and line.

use iterdig_experiments::ControllerSettings;

#[test]
fn a_partial_file_overrides_the_shipped_settings_key_by_key() {
    let shipped = ControllerSettings::builtin();
    let s = ControllerSettings::from_toml_str("[ilc]\np = [1.5, 2.5, 3.5]\n", "partial.toml", 0.01)
        .expect("a file with only [ilc] p is valid");
    assert_eq!(s.ilc.p, [1.5, 2.5, 3.5]);
    // Everything it leaves out is the shipped value, not a code default.
    let mut expect = shipped.clone();
    expect.ilc.p = [1.5, 2.5, 3.5];
    assert_eq!(s, expect);
    // An empty file is the shipped settings.
    assert_eq!(
        ControllerSettings::from_toml_str("", "empty.toml", 0.01).unwrap(),
        shipped
    );
}

#[test]
fn a_partial_file_still_rejects_unknown_keys_and_bad_values() {
    let e = ControllerSettings::from_toml_str("[ilc]\nnope = 1\n", "typo.toml", 0.01).unwrap_err();
    let m = e.to_string();
    assert!(m.contains("typo.toml") && m.contains("nope"), "{m}");
    let e = ControllerSettings::from_toml_str("[ilc]\np = [-1.0, 1.0, 1.0]\n", "neg.toml", 0.01)
        .unwrap_err()
        .to_string();
    assert!(e.contains("neg.toml") && e.contains("ilc.p"), "{e}");
}

/// The shipped Q-filters at controller level. The zero-phase Q of DLC and ILC is a
/// 2nd-order Butterworth (bilinear, prewarped) run forward and backward, so a sinusoid
/// at f leaves the interior of the pass scaled by
/// |H(f)|² = 1 / (1 + (tan(π·f·dt) / tan(π·f_c·dt))⁴), unshifted. The test feeds
/// each controller, with its shipped cutoff read from configs/controllers.toml, a pass
/// whose learnable signal is a sinusoid at f_c (gain 1/2) and at the boom's hydraulic
/// mode (3.76 Hz, docs/model.md §6), and compares its learned command with that
/// oracle, twelve filter time constants away from the ends of a 30 s record.
/// DLC: arm at rest at a pose, u_sent = F·y + δ(t), so the learned disturbance is Q·δ
/// (smooth_half_width is shipped 0). ILC: its shipped Q with P = 1, D = 0, so the
/// learned part is Q·e.
#[test]
fn the_shipped_q_filters_pass_the_analytic_butterworth_gain() {
    use iterdig_control::*;
    use iterdig_model::{InverseModel, Joint3, JointTrajectory};
    use std::f64::consts::PI;
    use std::sync::Arc;
    let shipped = ControllerSettings::builtin();
    let machine = iterdig_sim::MachineConfig::builtin().machine();
    let (dt, n) = (0.01, 3000);
    let pose = Joint3::new(0.04, -1.22, -0.94);
    let r = JointTrajectory {
        dt,
        q: vec![pose; n],
        qd: vec![Joint3::zeros(); n],
        qdd: vec![Joint3::zeros(); n],
    };
    let gain = |f: f64, fc: f64| 1.0 / (1.0 + ((PI * f * dt).tan() / (PI * fc * dt).tan()).powi(4));
    let fb = FeedbackSettings::default();
    let check = |name: &str, fc: f64, learned: &dyn Fn(&[Joint3]) -> Vec<Joint3>| {
        for f in [fc, 3.76] {
            let amp = Joint3::new(0.02, -0.01, 0.03);
            let sig: Vec<Joint3> = (0..n)
                .map(|i| amp * (2.0 * PI * f * i as f64 * dt).sin())
                .collect();
            let out = learned(&sig);
            let g = gain(f, fc);
            // Twelve time constants √2/(2π·f_c) of the filter from either end.
            let margin = (12.0 * 2f64.sqrt() / (2.0 * PI * fc) / dt).ceil() as usize;
            let mut worst: f64 = 0.0;
            for i in margin..n - margin {
                for j in 0..3 {
                    worst = worst.max((out[i][j] - g * sig[i][j]).abs() / amp[j].abs());
                }
            }
            println!("{name}: f_c {fc} Hz, f {f} Hz: gain {g:.4e}, worst deviation {worst:.2e} of the amplitude");
            // Measured ≤ 1.8e-6 of the amplitude (at 3.76 Hz the gains are 3.1e-4 and 4.9e-3);
            // bound 1e-4. With the Q-filter skipped the deviation is 1 − gain ≥ 0.5.
            assert!(worst < 1e-4, "{name} at {f} Hz: {worst:.3e}");
        }
    };
    // One learning step from a pass that measured q_meas while sending u_sent; the
    // learned part u_2 − F·r.
    let ff = machine.inverse(&r);
    let learned_part = |c: &mut dyn Controller, q_meas: &[Joint3], u_sent: &[Joint3]| {
        let rec = PassRecord {
            pass: 1,
            dt,
            q_meas,
            u_sent,
        };
        c.end_pass(&rec).unwrap();
        let learned: Vec<Joint3> = c
            .feedforward()
            .iter()
            .zip(&ff)
            .map(|(u, f)| u - f)
            .collect();
        learned
    };
    let dlc_fc = shipped.dlc.q_filter_hz.expect("the DLC ships a Q-filter");
    check("dlc", dlc_fc, &|delta| {
        let mut c = DlcController::new(&r, Arc::new(machine.clone()), &fb, &shipped.dlc).unwrap();
        let zeros = vec![Joint3::zeros(); n];
        let minus_fy = estimate_disturbance(&machine, dt, &r.q, &zeros, &shipped.dlc.diff());
        let u_sent: Vec<Joint3> = delta.iter().zip(&minus_fy).map(|(d, m)| d - m).collect();
        learned_part(&mut c, &r.q, &u_sent)
    });
    let ilc_fc = shipped.ilc.q_filter_hz.expect("the ILC ships a Q-filter");
    let ilc = IlcSettings {
        p: [1.0; 3],
        d: [0.0; 3],
        ..shipped.ilc.clone()
    };
    check("ilc", ilc_fc, &|e| {
        let mut c = IlcController::new(&r, &machine, &fb, &ilc).unwrap();
        let q_meas: Vec<Joint3> = r.q.iter().zip(e).map(|(q, e)| q - e).collect();
        learned_part(&mut c, &q_meas, &r.q)
    });
}
