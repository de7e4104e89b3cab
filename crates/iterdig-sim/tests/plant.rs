//! The hydraulic plant: static hold (test 8), command sign convention, chamber
//! mass conservation, and the non-finite-state error (test 12).

mod common;

use iterdig_model::dynamics::gravity_torques;
use iterdig_model::{Joint3, JOINT_NAMES};
use iterdig_sim::plant::{check_finite, control_period, state_derivative, PlantInputs, PlantState};
use iterdig_sim::MachineConfig;
use nalgebra::Vector3;
use proptest::prelude::*;

fn pose() -> impl Strategy<Value = Joint3> {
    let m = MachineConfig::builtin().machine();
    let (lo, hi) = (m.arm.q_min, m.arm.q_max);
    (lo[0]..=hi[0], lo[1]..=hi[1], lo[2]..=hi[2]).prop_map(|(a, b, c)| Vector3::new(a, b, c))
}

/// Largest |q − q0| (rad) after 1 s from `at_rest(q0)` with zero servo input.
fn hold_drift(m: &iterdig_model::MachineModel, q0: &Joint3, substeps: usize) -> f64 {
    let inputs = PlantInputs::new(Vector3::zeros(), Vector3::zeros());
    let mut s = PlantState::at_rest(m, q0, &Vector3::zeros());
    let mut drift: f64 = 0.0;
    for i in 0..100 {
        s = control_period(m, &s, &inputs, 0.01, substeps, i as f64 * 0.01).unwrap();
        drift = drift.max((s.q - q0).amax());
    }
    drift
}

/// Test 8b along the default cut (every 0.4 s), default 3 substeps: the pose holds.
#[test]
fn hydraulic_hold_along_the_default_cut() {
    let cfg = MachineConfig::builtin();
    let m = cfg.machine();
    let cut = iterdig_model::path::cut_reference(&m.arm, &cfg.path).unwrap();
    let mut worst: f64 = 0.0;
    for q in cut.joints.q.iter().step_by(40) {
        worst = worst.max(hold_drift(&m, q, cfg.simulation.substeps));
    }
    println!("hold along the default cut, 3 substeps: worst drift in 1 s {worst:.2e} rad");
    assert!(worst < 1e-6, "drift {worst:.3e} rad");
}

/// Largest modulus of the RK4 amplification factor R(hλ) = 1 + z + z²/2 + z³/6 + z⁴/24
/// over the eigenvalues λ of the plant linearised (central differences of
/// `state_derivative`) about `at_rest(q)`, and the largest |λ|.
fn rk4_amplification_at_rest(m: &iterdig_model::MachineModel, q: &Joint3, h: f64) -> (f64, f64) {
    use nalgebra::{Complex, DMatrix};
    let pack = |s: &PlantState| -> Vec<f64> {
        [s.q, s.qd, s.p_a, s.p_b, s.spool]
            .iter()
            .flat_map(|v| v.iter().copied())
            .collect()
    };
    let unpack = |v: &[f64]| {
        let g = |k: usize| Vector3::new(v[3 * k], v[3 * k + 1], v[3 * k + 2]);
        PlantState {
            q: g(0),
            qd: g(1),
            p_a: g(2),
            p_b: g(3),
            spool: g(4),
        }
    };
    let inp = PlantInputs::new(Vector3::zeros(), Vector3::zeros());
    let x0 = pack(&PlantState::at_rest(m, q, &Vector3::zeros()));
    // Pressures scaled to MPa so that the differences are well conditioned.
    let sc = |i: usize| if (6..12).contains(&i) { 1e6 } else { 1.0 };
    let mut jac = DMatrix::zeros(15, 15);
    for c in 0..15 {
        let e = 1e-7 * sc(c);
        let (mut xp, mut xm) = (x0.clone(), x0.clone());
        xp[c] += e;
        xm[c] -= e;
        let dp = pack(&state_derivative(m, &unpack(&xp), &inp));
        let dm = pack(&state_derivative(m, &unpack(&xm), &inp));
        for r in 0..15 {
            jac[(r, c)] = (dp[r] - dm[r]) / (2.0 * e) * sc(c) / sc(r);
        }
    }
    let mut amp: f64 = 0.0;
    let mut lmax: f64 = 0.0;
    for l in jac.complex_eigenvalues().iter() {
        let z = l * h;
        let r = Complex::new(1.0, 0.0) + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0;
        amp = amp.max(r.norm());
        lmax = lmax.max(l.norm());
    }
    (amp, lmax)
}

/// Linear stability of the integrator at rest: every mode of the linearised plant must
/// satisfy |R(hλ)| ≤ 1. The stiffest mode is real: the smoothed Coulomb friction acts
/// as a damper F_c/v_s (≈ 30–50 kN·s/m) below v_s = 5 mm/s, giving λ ≈ −(740…880)/s,
/// against the RK4 real-axis limit 2.785/h = 836/s at h = 3.33 ms.
#[test]
fn rk4_step_is_stable_at_rest_with_default_substeps() {
    let cfg = MachineConfig::builtin();
    let m = cfg.machine();
    let q = Vector3::new(-0.2909, -0.8727, -std::f64::consts::FRAC_PI_4);
    let (amp, lmax) = rk4_amplification_at_rest(&m, &q, 0.01 / cfg.simulation.substeps as f64);
    println!("|λ|max = {lmax:.1}/s, RK4 amplification {amp:.4}");
    assert!(
        amp <= 1.0 + 1e-9,
        "RK4 amplification {amp:.4} per step (|λ|max = {lmax:.1}/s)"
    );
}

/// The same check along the default cut and with the step halved everywhere it failed.
#[test]
fn rk4_step_is_stable_at_rest_on_the_default_cut_and_with_6_substeps() {
    let cfg = MachineConfig::builtin();
    let m = cfg.machine();
    let cut = iterdig_model::path::cut_reference(&m.arm, &cfg.path).unwrap();
    let mut worst: (f64, f64) = (0.0, 0.0);
    for q in cut.joints.q.iter().step_by(20) {
        let (a, l) = rk4_amplification_at_rest(&m, q, 0.01 / 3.0);
        worst = (worst.0.max(a), worst.1.max(l));
    }
    println!(
        "default cut at rest, h = 3.33 ms: |λ|max = {:.1}/s, amplification {:.6}",
        worst.1, worst.0
    );
    assert!(worst.0 <= 1.0 + 1e-9);
    for q in [
        Vector3::new(-0.2909, -0.8727, -std::f64::consts::FRAC_PI_4),
        Vector3::new(0.0, -0.7025, -0.4628),
    ] {
        let (a, _) = rk4_amplification_at_rest(&m, &q, 0.01 / 6.0);
        assert!(a <= 1.0 + 1e-9, "{a}");
        // And the detector works: with the stiffer Coulomb smoothing of an earlier
        // configuration (v_s = 5 mm/s) these poses are unstable at 3 substeps.
        let mut stiff = cfg.clone();
        for c in [
            &mut stiff.hydraulics.cylinders.boom,
            &mut stiff.hydraulics.cylinders.stick,
            &mut stiff.hydraulics.cylinders.bucket,
        ] {
            c.coulomb_velocity = 0.005;
        }
        let (a3, _) = rk4_amplification_at_rest(&stiff.machine(), &q, 0.01 / 3.0);
        assert!(a3 > 1.0, "{a3}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(14), ..ProptestConfig::default() })]

    /// Test 8a: at_rest pressures produce exactly the gravity torques through the
    /// moment arms, (p_A·A_A − p_B·A_B)·dl/dq = g(q), on the line p_A + p_B = p_s + p_t.
    #[test]
    fn hold_pressures_balance_gravity(q in pose()) {
        let m = MachineConfig::builtin().machine();
        let s0 = PlantState::at_rest(&m, &q, &Vector3::zeros());
        let g = gravity_torques(&m.arm, &q);
        let hy = &m.actuators.hydraulics;
        for j in 0..3 {
            let c = &m.actuators.cylinders[j];
            let (_, arm) = c.length_and_arm(q[j]);
            let tau = (s0.p_a[j] * c.area_cap - s0.p_b[j] * c.area_rod) * arm;
            prop_assert!((tau - g[j]).abs() <= 1e-9 * (1.0 + g.norm()), "joint {j}: cylinder {tau} N·m, gravity {}", g[j]);
            prop_assert!((s0.p_a[j] + s0.p_b[j] - hy.supply - hy.tank).abs() < 1e-6 * hy.supply);
            // Inside the supply range, so a real valve could have set them.
            prop_assert!(s0.p_a[j] > hy.tank && s0.p_a[j] < hy.supply && s0.p_b[j] > hy.tank && s0.p_b[j] < hy.supply);
        }
        let d = state_derivative(&m, &s0, &PlantInputs::new(Vector3::zeros(), Vector3::zeros()));
        prop_assert!(d.qd.amax() < 1e-9 && d.p_a.amax() == 0.0 && d.p_b.amax() == 0.0);
    }

    /// Test 8b over the whole joint range: the chamber pressures hold the pose for 1 s
    /// with the valves centred, at the default 3 substeps. With the earlier Coulomb
    /// smoothing v_s = 5 mm/s it failed at ~5 % of the range (RK4 unstable at rest,
    /// `rk4_step_is_stable_at_rest_on_the_default_cut_and_with_6_substeps` keeps that
    /// configuration as its negative control); since v_s = 12 mm/s it holds everywhere.
    #[test]
    fn hydraulic_hold_full_range_default_substeps(q in pose()) {
        let cfg = MachineConfig::builtin();
        let drift = hold_drift(&cfg.machine(), &q, cfg.simulation.substeps);
        prop_assert!(drift < 1e-6, "drift {drift:.3e} rad after 1 s");
    }

    /// Test 8b with the step halved (6 substeps, h = 1.67 ms): the pose holds everywhere.
    #[test]
    fn hydraulic_hold_full_range_6_substeps(q in pose()) {
        let m = MachineConfig::builtin().machine();
        let drift = hold_drift(&m, &q, 6);
        prop_assert!(drift < 1e-6, "drift {drift:.3e} rad after 1 s");
    }

    /// Command sign convention: from a hold, +u on joint j drives q_j up and −u down.
    #[test]
    fn positive_command_raises_the_joint(q in pose(), j in 0usize..3, u in 0.05f64..0.5) {
        let cfg = MachineConfig::builtin();
        let m = cfg.machine();
        // Keep away from the end stops for the 0.1 s move.
        let (lo, hi) = (m.arm.q_min[j] + 0.15, m.arm.q_max[j] - 0.15);
        let mut q = q;
        q[j] = q[j].clamp(lo, hi);
        for sign in [1.0, -1.0] {
            let mut servo = Vector3::zeros();
            servo[j] = sign * u;
            let inputs = PlantInputs::new(servo, Vector3::zeros());
            let mut s = PlantState::at_rest(&m, &q, &Vector3::zeros());
            for i in 0..10 {
                s = control_period(&m, &s, &inputs, 0.01, 3, i as f64 * 0.01).unwrap();
            }
            prop_assert!(sign * (s.q[j] - q[j]) > 1e-3, "u = {} on {}: Δq = {}", sign * u, JOINT_NAMES[j], s.q[j] - q[j]);
        }
    }

    /// Chamber equation sanity: with the valve closed, the oil in each chamber is
    /// conserved, so V_A·ṗ_A/β = −A_A·ẋ and V_B·ṗ_B/β = A_B·ẋ for any motion.
    #[test]
    fn closed_valve_conserves_oil(q in pose(), qd in (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0)) {
        let m = MachineConfig::builtin().machine();
        let mut s = PlantState::at_rest(&m, &q, &Vector3::zeros());
        s.qd = Vector3::new(qd.0, qd.1, qd.2);
        let d = state_derivative(&m, &s, &PlantInputs::new(Vector3::zeros(), Vector3::zeros()));
        let beta = m.actuators.hydraulics.bulk_modulus;
        for j in 0..3 {
            let c = &m.actuators.cylinders[j];
            let (l, arm) = c.length_and_arm(q[j]);
            let xd = arm * s.qd[j];
            let (va, vb) = (c.dead_volume + c.area_cap * (l - c.l_lo), c.dead_volume + c.area_rod * (c.l_hi - l));
            prop_assert!((va * d.p_a[j] / beta + c.area_cap * xd).abs() < 1e-12);
            prop_assert!((vb * d.p_b[j] / beta - c.area_rod * xd).abs() < 1e-12);
        }
    }
}

/// Test 12a: `check_finite` names the time, the joint and the quantity.
#[test]
fn non_finite_state_is_named() {
    let m = MachineConfig::builtin().machine();
    let mut s = PlantState::at_rest(&m, &Vector3::new(0.0, -1.2, -0.9), &Vector3::zeros());
    assert!(check_finite(&s, 0.5, 1e-3).is_ok());
    s.p_b[1] = f64::NAN;
    let e = check_finite(&s, 1.23, 1e-3).unwrap_err();
    assert_eq!((e.joint, e.quantity), ("stick", "rod-side pressure"));
    let msg = e.to_string();
    for part in ["t = 1.230 s", "stick", "rod-side pressure"] {
        assert!(msg.contains(part), "{msg:?} lacks {part:?}");
    }
    s.p_b[1] = 0.0;
    s.qd[2] = f64::INFINITY;
    let e = check_finite(&s, 2.0, 1e-3).unwrap_err();
    assert_eq!((e.joint, e.quantity), ("bucket", "joint rate"));
}

/// Test 12b: a diverging simulation is reported as PassError::NonFinite, naming a
/// time, a joint and a quantity. Made stiff on purpose: bulk modulus 9 GPa (allowed by
/// validation, 60× the default) and 1 cm³ dead volumes, one RK4 step per 10 ms and a
/// full-scale servo disturbance.
#[test]
fn stiff_config_diverges_with_a_named_error() {
    let mut text = iterdig_sim::config::DEFAULT_CONFIG_TOML.to_string();
    text = text.replace("bulk_modulus = 1.5e8", "bulk_modulus = 9.0e9");
    text = text.replace("dead_volume = 4.0e-4", "dead_volume = 1.0e-6");
    text = text.replace("dead_volume = 3.0e-4", "dead_volume = 1.0e-6");
    text = text.replace("substeps = 3 ", "substeps = 1 ");
    let cfg = MachineConfig::from_toml_str(&text, "stiff.toml").expect("valid, just stiff");
    assert_eq!(cfg.simulation.substeps, 1);
    let m = cfg.machine();
    let cut = iterdig_model::path::cut_reference(&m.arm, &cfg.path).unwrap();
    let n = cut.joints.len();
    let mut ctrl = common::OpenLoop {
        u: vec![Joint3::zeros(); n],
    };
    let d: Vec<Joint3> = (0..n)
        .map(|i| Vector3::repeat((i as f64 * 0.7).sin()))
        .collect();
    let sim = iterdig_sim::Simulator::of_config(&m, &cut, &cfg);
    match sim.run_pass(&mut ctrl, 1, 1, Some(&d), None) {
        Err(e @ iterdig_sim::pass::PassError::NonFinite { .. }) => {
            let msg = e.to_string();
            println!("{msg}");
            let iterdig_sim::pass::PassError::NonFinite { source, .. } = &e else {
                unreachable!()
            };
            assert!(source.time > 0.0 && source.time <= (n - 1) as f64 * 0.01 + 1e-9);
            // The reported time is the end of a 10 ms control period.
            assert!(((source.time / 0.01) - (source.time / 0.01).round()).abs() < 1e-6);
            assert!(msg.contains(&format!("t = {:.3} s", source.time)), "{msg}");
            assert!(JOINT_NAMES.iter().any(|j| msg.contains(j)), "{msg}");
            assert!(
                [
                    "joint angle",
                    "joint rate",
                    "cap-side pressure",
                    "rod-side pressure",
                    "spool position"
                ]
                .iter()
                .any(|q| msg.contains(q)),
                "{msg}"
            );
            assert!(msg.contains("pass 1"), "{msg}");
        }
        Err(e) => panic!("unexpected error {e}"),
        Ok(_) => panic!("a 9 GPa / 1 cm³ plant with a 10 ms RK4 step should diverge"),
    }
}
