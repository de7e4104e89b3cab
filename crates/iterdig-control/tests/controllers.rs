//! The controllers' per-tick laws and update laws on a tiny linear plant.
#![allow(clippy::needless_range_loop)]

mod common;

use common::*;
use iterdig_control::*;
use iterdig_model::{InverseModel, Joint3, JointTrajectory};
use nalgebra::{DMatrix, DVector};
use std::sync::Arc;

const MODEL: LinearModel = LinearModel { m: 0.05, c: 1.0 };

fn p_only() -> FeedbackSettings {
    FeedbackSettings {
        kp: [1.0, 1.0, 1.0],
        kd: [0.0; 3],
        velocity_filter_hz: 5.0,
    }
}

/// A rest-to-rest reference of `n` samples and the unit load that sets in after the
/// same 6 samples of rest: the fixture of the convergence tests.
fn loaded_reference(n: usize) -> (JointTrajectory, Vec<Joint3>) {
    let r = reference(n, 6);
    let d = disturbance(r.len(), 6, 1.0);
    (r, d)
}

#[test]
fn ct_without_disturbance_tracks_exactly_and_never_learns() {
    let r = reference(300, 6);
    let mut c = CtController::new(&r, &MODEL, &FeedbackSettings::default()).unwrap();
    let ff0 = c.feedforward().to_vec();
    assert_eq!(c.name(), "ct");
    let zero = vec![Joint3::zeros(); r.len()];
    let e = run_pass(&mut c, MODEL, &r, &zero, 1);
    // F = G⁻¹ exactly, so F·r alone tracks r; with kd > 0 the filtered encoder velocity
    // equals the backward difference of r, not q̇_r: allow a small error.
    assert!(max_abs(&e) < 1e-3, "{}", max_abs(&e));
    let d = disturbance(r.len(), 6, 1.0);
    let e1 = run_pass(&mut c, MODEL, &r, &d, 2);
    let e2 = run_pass(&mut c, MODEL, &r, &d, 3);
    assert_eq!(c.feedforward(), &ff0[..]);
    assert!((rms(&e1) - rms(&e2)).abs() < 1e-12);
    assert!(rms(&e1) > 0.01);
}

/// The DLC with the exact inverse and the code-default feedback and DLC settings.
fn default_dlc(r: &JointTrajectory) -> DlcController {
    let settings = DlcSettings::default();
    DlcController::new(r, Arc::new(MODEL), &FeedbackSettings::default(), &settings).unwrap()
}

/// The DLC with the exact inverse, F·y by plain central differences (the plant's own
/// discretisation), no smoothing or Q-filter, P-only feedback.
fn central_difference_dlc(r: &JointTrajectory) -> DlcController {
    let settings = DlcSettings {
        diff_half_width: 1,
        diff_order: 2,
        smooth_half_width: 0,
        q_filter_hz: None,
    };
    DlcController::new(r, Arc::new(MODEL), &p_only(), &settings).unwrap()
}

#[test]
fn dlc_with_exact_inverse_converges_in_one_pass() {
    let (r, d) = loaded_reference(300);
    let mut c = central_difference_dlc(&r);
    let e1 = run_pass(&mut c, MODEL, &r, &d, 1);
    assert!(
        rms(&e1) > 0.01,
        "the disturbance must hurt pass 1: {}",
        rms(&e1)
    );
    // Learned command = −d (interior and the resting start), eq. (8) with F = G⁻¹.
    for i in 0..r.len() - 1 {
        assert!((c.learned()[i] + d[i]).amax() < 1e-9, "sample {i}");
    }
    let e2 = run_pass(&mut c, MODEL, &r, &d, 2);
    assert!(max_abs(&e2) < 1e-9, "pass 2 error {}", max_abs(&e2));
    let e3 = run_pass(&mut c, MODEL, &r, &d, 3);
    assert!(max_abs(&e3) < 1e-9);
    // feedforward = F·r + learned
    let ffr = MODEL.inverse(&r);
    for i in 0..r.len() {
        assert!((c.feedforward()[i] - ffr[i] - c.learned()[i]).amax() < 1e-15);
    }
}

#[test]
fn dlc_error_follows_the_disturbance_change_eq_10() {
    // e_{k+1} depends only on d_{k+1} − d_k: a pass after a change of Δd has the same
    // error as pass 1 had with disturbance Δd alone (linear plant, zero initial error).
    let r = reference(250, 6);
    let d1 = disturbance(r.len(), 6, 1.0);
    let d2 = disturbance(r.len(), 6, 1.6);
    let dd: Vec<Joint3> = d2.iter().zip(&d1).map(|(a, b)| a - b).collect();
    let mut c = central_difference_dlc(&r);
    run_pass(&mut c, MODEL, &r, &d1, 1);
    let e2 = run_pass(&mut c, MODEL, &r, &d2, 2);
    let mut fresh = central_difference_dlc(&r);
    let e_dd = run_pass(&mut fresh, MODEL, &r, &dd, 1);
    for i in 0..r.len() {
        assert!((e2[i] - e_dd[i]).amax() < 1e-9);
    }
}

#[test]
fn dlc_with_default_smoothing_converges_approximately() {
    let (r, d) = loaded_reference(400);
    let mut c = default_dlc(&r);
    let e1 = run_pass(&mut c, MODEL, &r, &d, 1);
    let e2 = run_pass(&mut c, MODEL, &r, &d, 2);
    let e3 = run_pass(&mut c, MODEL, &r, &d, 3);
    assert!(rms(&e2) < 0.1 * rms(&e1), "{} vs {}", rms(&e2), rms(&e1));
    assert!(rms(&e3) < 0.1 * rms(&e1));
}

#[test]
fn ilc_converges_under_a_repeated_disturbance() {
    let (r, d) = loaded_reference(300);
    let s = IlcSettings::default();
    let mut c = IlcController::new(&r, &MODEL, &FeedbackSettings::default(), &s).unwrap();
    let mut errs = Vec::new();
    for k in 1..=15 {
        errs.push(rms(&run_pass(&mut c, MODEL, &r, &d, k)));
    }
    eprintln!("ilc rms: {errs:?}");
    assert!(errs[14] < 0.1 * errs[0]);
}

#[test]
fn ilc_update_is_the_pd_law() {
    // One end_pass with a ramp error ẽ_j(t) = a_j + b_j·t. Independent oracle, by hand: the
    // central difference of a ramp is b_j exactly and its moving average too (away from the
    // ends), so (8) gives u_2(i) − u_1(i) = P_j·(a_j + b_j·t_{i+lead}) + D_j·b_j.
    let r = reference(120, 6);
    let s = IlcSettings {
        p: [0.7, 0.2, 0.0],
        d: [0.05, 0.0, 0.3],
        velocity_half_width: 3,
        lead: 2,
        q_filter_hz: None,
    };
    let a = [0.01, -0.02, 0.03];
    let b = [0.05, 0.1, -0.04];
    let mut c = IlcController::new(&r, &MODEL, &FeedbackSettings::default(), &s).unwrap();
    let u1 = c.feedforward().to_vec();
    let t = |i: usize| i as f64 * r.dt;
    let q_meas: Vec<Joint3> = (0..r.len())
        .map(|i| r.q[i] - Joint3::from_fn(|j, _| a[j] + b[j] * t(i)))
        .collect();
    let u_sent = vec![Joint3::zeros(); r.len()];
    learn(&mut c, 1, r.dt, &q_meas, &u_sent).unwrap();
    // interior: the moving average (half width 3) of the central difference sees only the
    // ramp; the lead shifts the sample by 2.
    for i in 4..r.len() - 2 - 4 {
        for j in 0..3 {
            let want = s.p[j] * (a[j] + b[j] * t(i + 2)) + s.d[j] * b[j];
            let got = c.feedforward()[i][j] - u1[i][j];
            assert!((got - want).abs() < 1e-12, "i {i} j {j}: {got} vs {want}");
        }
    }
    // past the end the lead holds the last sample
    let n = r.len();
    let last = c.feedforward()[n - 1][0] - u1[n - 1][0];
    let held = c.feedforward()[n - 2][0] - u1[n - 2][0];
    assert!((last - held).abs() < 1e-12);
}

#[test]
fn ilc_q_filter_leaves_f_r_untouched_and_smooths_the_learned_part() {
    // Learned part from one pass with P = 1, D = 0: w = ẽ = ramp + A·sin(2π f_c t). The
    // zero-phase 2nd-order Butterworth (bilinear, prewarped) has amplitude gain
    // |H(f_c)|² = 1/2 exactly at the cutoff and passes a ramp unchanged, so away from the
    // ends u_2 − F·r = ramp + A/2·sin(2π f_c t). F·r (not constant here) is not filtered.
    let r = reference(200, 6);
    let fc = 5.0;
    let s = IlcSettings {
        p: [1.0; 3],
        d: [0.0; 3],
        velocity_half_width: 3,
        lead: 0,
        q_filter_hz: Some(fc),
    };
    let amp = [0.02, -0.01, 0.03];
    let ramp = |j: usize, t: f64| 0.01 * (j as f64 + 1.0) * t - 0.005;
    let w = |j: usize, t: f64| ramp(j, t) + amp[j] * (2.0 * std::f64::consts::PI * fc * t).sin();
    let mut c = IlcController::new(&r, &MODEL, &FeedbackSettings::default(), &s).unwrap();
    let q_meas: Vec<Joint3> = (0..r.len())
        .map(|i| r.q[i] - Joint3::from_fn(|j, _| w(j, i as f64 * r.dt)))
        .collect();
    learn(&mut c, 1, r.dt, &q_meas, &r.q).unwrap();
    let ffr = MODEL.inverse(&r);
    // interior 0.5 s from either end: > 10 filter time constants √2/(2π f_c) = 45 ms
    for i in 50..150 {
        let t = i as f64 * r.dt;
        for j in 0..3 {
            let want = ramp(j, t) + 0.5 * amp[j] * (2.0 * std::f64::consts::PI * fc * t).sin();
            let got = c.feedforward()[i][j] - ffr[i][j];
            assert!(
                (got - want).abs() < 1e-4 * amp[j].abs(),
                "i {i} j {j}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn record_length_and_dt_mismatch_are_errors() {
    let r = reference(100, 6);
    let short = vec![Joint3::zeros(); 99];
    let full = vec![Joint3::zeros(); 100];
    let arc: Arc<dyn InverseModel + Send + Sync> = Arc::new(MODEL);
    let fb = FeedbackSettings::default();
    let mut all: Vec<Box<dyn Controller>> = vec![
        Box::new(CtController::new(&r, &MODEL, &fb).unwrap()),
        Box::new(IlcController::new(&r, &MODEL, &fb, &IlcSettings::default()).unwrap()),
        Box::new(DlcController::new(&r, arc, &fb, &DlcSettings::default()).unwrap()),
        Box::new(VsoController::new(&r, &MODEL, &fb, &VsoSettings::default()).unwrap()),
    ];
    for c in all.iter_mut() {
        let err = learn(c.as_mut(), 3, r.dt, &full, &short).unwrap_err();
        assert_eq!(
            err,
            ControlError::LengthMismatch {
                controller: c.name(),
                pass: 3,
                field: "u_sent",
                got: 99,
                expected: 100
            }
        );
        let err = learn(c.as_mut(), 4, 0.02, &full, &full).unwrap_err();
        assert!(
            matches!(err, ControlError::SamplePeriodMismatch { pass: 4, .. }),
            "{err}"
        );
    }
    let names: Vec<_> = all.iter().map(|c| c.name()).collect();
    assert_eq!(names, ["ct", "ilc", "dlc", "vso"]);
    for k in ControllerKind::ALL {
        assert_eq!(k.name().parse::<ControllerKind>().unwrap(), k);
    }
    assert!("pid".parse::<ControllerKind>().is_err());
}

/// `err` is the error of a record holding a non-finite value, naming
/// (controller, pass, field, joint, sample).
fn assert_non_finite_record(err: &ControlError, want: (&str, usize, &str, usize, usize)) {
    match err {
        ControlError::NonFiniteRecord {
            controller,
            pass,
            field,
            joint,
            sample,
            ..
        } => assert_eq!((*controller, *pass, *field, *joint, *sample), want, "{err}"),
        e => panic!("{e}"),
    }
}

#[test]
fn non_finite_learning_is_an_error_naming_controller_pass_joint_sample() {
    let r = reference(100, 6);
    let mut q = r.q.clone();
    q[40][1] = f64::NAN;
    let u = vec![Joint3::zeros(); 100];
    let s = IlcSettings {
        velocity_half_width: 0,
        ..IlcSettings::default()
    };
    let mut c = IlcController::new(&r, &MODEL, &FeedbackSettings::default(), &s).unwrap();
    let err = learn(&mut c, 2, r.dt, &q, &u).unwrap_err();
    assert_non_finite_record(&err, ("ilc", 2, "q_meas", 1, 40));
    // finite record, overflowing derivative: the learned command is non-finite
    let mut q = r.q.clone();
    q[40][1] = 1e308;
    q[41][1] = -1e308;
    let before = c.feedforward().to_vec();
    let err = learn(&mut c, 2, r.dt, &q, &u).unwrap_err();
    match &err {
        ControlError::NonFiniteCommand {
            controller,
            pass,
            joint,
            joint_name,
            sample,
            ..
        } => {
            assert_eq!(
                (*controller, *pass, *joint, *joint_name, *sample),
                ("ilc", 2, 1, "stick", 39)
            );
        }
        e => panic!("{e}"),
    }
    let msg = err.to_string();
    assert!(
        msg.contains("ilc")
            && msg.contains("pass 2")
            && msg.contains("stick")
            && msg.contains("sample 39"),
        "{msg}"
    );
    assert_eq!(
        c.feedforward(),
        &before[..],
        "failed update must not be committed"
    );

    let mut d = default_dlc(&r);
    let mut us = u.clone();
    us[7][2] = f64::INFINITY;
    let err = learn(&mut d, 5, r.dt, &r.q, &us).unwrap_err();
    assert_non_finite_record(&err, ("dlc", 5, "u_sent", 2, 7));
    let us = u.clone();
    let mut q = r.q.clone();
    q[7][2] = 1e308; // F·y overflows in the Savitzky–Golay sums
    q[8][2] = -1e308;
    let err = learn(&mut d, 5, r.dt, &q, &us).unwrap_err();
    assert!(
        matches!(
            err,
            ControlError::NonFiniteCommand {
                controller: "dlc",
                pass: 5,
                joint: 2,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn tick_clamps_and_survives_nan_measurements() {
    let r = reference(100, 6);
    let fb = FeedbackSettings {
        kp: [100.0; 3],
        kd: [0.0; 3],
        velocity_filter_hz: 5.0,
    };
    let mut c = CtController::new(&r, &MODEL, &fb).unwrap();
    c.begin_pass(1);
    let u = c.tick(0, &(r.q[0] + Joint3::new(1.0, -1.0, 0.0)));
    assert_eq!(
        u,
        Joint3::new(
            -1.0,
            1.0,
            MODEL.steady_inverse(&r.q[0], &r.qd[0], &r.qdd[0])[2]
        )
    );
    // A NaN reading is replaced by the joint's last reading (r.q[0][0] + 1 here): the
    // command is the law on the held value, clamped (it was only checked finite).
    let u = c.tick(1, &Joint3::new(f64::NAN, 0.0, 0.0));
    let held = Joint3::new(r.q[0][0] + 1.0, 0.0, 0.0);
    let ff = MODEL.steady_inverse(&r.q[1], &r.qd[1], &r.qdd[1]);
    assert_eq!(u, clamp_command(&(ff + (r.q[1] - held) * 100.0)));
    assert_eq!(u[0], -1.0);
    // Past the end the reference holds its last sample: on it (kd = 0) the command is
    // the feedforward of sample 99 exactly.
    let u = c.tick(1000, &r.q[99]);
    assert_eq!(
        u,
        clamp_command(&MODEL.steady_inverse(&r.q[99], &r.qd[99], &r.qdd[99]))
    );
}

#[test]
fn invalid_reference_is_rejected() {
    let mut r = reference(50, 6);
    r.dt = 0.0;
    assert!(matches!(
        CtController::new(&r, &MODEL, &FeedbackSettings::default()),
        Err(ControlError::InvalidReference(_))
    ));
    let r = reference(50, 6);
    let err =
        CtController::with_feedforward(&r, vec![Joint3::zeros(); 49], &FeedbackSettings::default())
            .unwrap_err();
    assert!(matches!(
        err,
        ControlError::LengthMismatch {
            field: "feedforward",
            ..
        }
    ));
}

#[test]
fn the_lifted_pass_matrix_is_the_ilc_controllers_own_update() {
    // Oracle: IlcController::end_pass. Its update is affine,
    // u_{k+1} − F·r = Q(u_k − F·r) + Q·L·ẽ_k, and ilc_pass_matrix(T) = Q − Q·L·T, so with
    // T = 0 it gives Q and with T = I it gives Q − Q·L. Pass 1 (u_1 = F·r) with an
    // error ẽ gives Q·L·ẽ; pass 2 with no error gives Q(u_2 − F·r).
    let r = reference(80, 6);
    let n = r.len();
    let s = IlcSettings {
        p: [0.7, 0.2, 1.1],
        d: [0.05, 0.4, 0.3],
        velocity_half_width: 3,
        lead: 2,
        q_filter_hz: Some(4.0),
    };
    let mut c = IlcController::new(&r, &MODEL, &FeedbackSettings::default(), &s).unwrap();
    let uff = c.feedforward().to_vec();
    let e: Vec<Joint3> = (0..n)
        .map(|i| {
            let t = i as f64 * r.dt;
            Joint3::new(
                (7.0 * t).sin() * 0.01,
                t * t * 0.02 - 0.01,
                (13.0 * t).cos() * 0.005,
            )
        })
        .collect();
    let q_meas: Vec<Joint3> = (0..n).map(|i| r.q[i] - e[i]).collect();
    let rec = |pass, q_meas, u_sent| PassRecord {
        pass,
        dt: r.dt,
        q_meas,
        u_sent,
    };
    c.end_pass(&rec(1, &q_meas, &uff)).unwrap();
    let u2 = c.feedforward().to_vec();
    c.end_pass(&rec(2, &r.q, &u2)).unwrap();
    let u3 = c.feedforward().to_vec();

    let lift = |v: &[Joint3]| DVector::from_fn(3 * n, |k, _| v[k % n][k / n]);
    let dev = |u: &[Joint3]| lift(&u.iter().zip(&uff).map(|(a, b)| a - b).collect::<Vec<_>>());
    let m0 = lifted::ilc_pass_matrix(&DMatrix::zeros(3 * n, 3 * n), &s, r.dt);
    let m1 = lifted::ilc_pass_matrix(&DMatrix::identity(3 * n, 3 * n), &s, r.dt);
    let ql_e = (&m0 - &m1) * lift(&e);
    let q_u2 = &m0 * dev(&u2);
    let scale = dev(&u2).amax();
    assert!((ql_e - dev(&u2)).amax() < 1e-12 * scale.max(1.0));
    assert!((q_u2 - dev(&u3)).amax() < 1e-12 * scale.max(1.0));
    // The Q-filter really acts (the check is not the identity's).
    assert!((dev(&u3) - dev(&u2)).amax() > 1e-3 * scale);
}

#[test]
fn a_resumed_law_continues_where_the_learning_stopped() {
    // Oracle: the same law learning without a break. An ILC and a DLC learn 3 passes; a
    // fresh one resumed from their `learned()` sends the same commands on pass 4 and
    // learns the same feedforward from it, bit for bit.
    let (r, d) = loaded_reference(300);
    let fb = FeedbackSettings::default();
    let s = IlcSettings::default();
    let mut ilc = IlcController::new(&r, &MODEL, &fb, &s).unwrap();
    let mut dlc = default_dlc(&r);
    for k in 1..=3 {
        run_pass(&mut ilc, MODEL, &r, &d, k);
        run_pass(&mut dlc, MODEL, &r, &d, k);
    }
    let mut ilc2 = IlcController::new(&r, &MODEL, &fb, &s)
        .unwrap()
        .with_learned(&ilc.learned())
        .unwrap();
    let mut dlc2 = default_dlc(&r).with_learned(dlc.learned()).unwrap();
    let bits = |u: &[Joint3]| -> Vec<u64> {
        u.iter()
            .flat_map(|v| v.iter().map(|x| x.to_bits()))
            .collect()
    };
    assert_eq!(bits(ilc2.feedforward()), bits(ilc.feedforward()));
    assert_eq!(bits(dlc2.feedforward()), bits(dlc.feedforward()));
    let pairs: [(&mut dyn Controller, &mut dyn Controller); 2] =
        [(&mut ilc, &mut ilc2), (&mut dlc, &mut dlc2)];
    for (a, b) in pairs {
        let (ea, eb) = (run_pass(a, MODEL, &r, &d, 4), run_pass(b, MODEL, &r, &d, 4));
        assert_eq!(bits(&ea), bits(&eb), "{}: pass 4's errors", a.name());
        assert_eq!(
            bits(a.feedforward()),
            bits(b.feedforward()),
            "{}: learned from pass 4",
            a.name()
        );
    }
    // A learned command of the wrong length, or not finite, is refused by name.
    let short = vec![Joint3::zeros(); r.len() - 1];
    let err = default_dlc(&r).with_learned(&short).unwrap_err();
    assert!(
        matches!(err, ControlError::LengthMismatch { field: "learned", got, .. } if got == r.len() - 1),
        "{err}"
    );
    let mut nan = vec![Joint3::zeros(); r.len()];
    nan[7][2] = f64::NAN;
    let err = IlcController::new(&r, &MODEL, &fb, &s)
        .unwrap()
        .with_learned(&nan)
        .unwrap_err();
    assert!(
        matches!(
            err,
            ControlError::NonFiniteCommand {
                controller: "ilc",
                joint: 2,
                sample: 7,
                ..
            }
        ),
        "{err}"
    );
}
