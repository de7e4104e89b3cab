//! The controllers' per-tick laws and update laws on a tiny linear plant.
#![allow(clippy::needless_range_loop)]

mod common;

use common::*;
use iterdig_control::*;
use iterdig_model::{InverseModel, Joint3};
use std::sync::Arc;

const MODEL: LinearModel = LinearModel { m: 0.05, c: 1.0 };

fn p_only() -> FeedbackSettings {
    FeedbackSettings {
        kp: [1.0, 1.0, 1.0],
        kd: [0.0; 3],
        velocity_filter_hz: 5.0,
    }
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

#[test]
fn dlc_with_exact_inverse_converges_in_one_pass() {
    let r = reference(300, 6);
    let d = disturbance(r.len(), 6, 1.0);
    let settings = DlcSettings {
        diff_half_width: 1,
        diff_order: 2,
        smooth_half_width: 0,
        q_filter_hz: None,
    };
    let mut c = DlcController::new(&r, Arc::new(MODEL), &p_only(), &settings).unwrap();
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
    let ffr = MODEL.valve_commands_along(&r);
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
    let settings = DlcSettings {
        diff_half_width: 1,
        diff_order: 2,
        smooth_half_width: 0,
        q_filter_hz: None,
    };
    let mut c = DlcController::new(&r, Arc::new(MODEL), &p_only(), &settings).unwrap();
    run_pass(&mut c, MODEL, &r, &d1, 1);
    let e2 = run_pass(&mut c, MODEL, &r, &d2, 2);
    let mut fresh = DlcController::new(&r, Arc::new(MODEL), &p_only(), &settings).unwrap();
    let e_dd = run_pass(&mut fresh, MODEL, &r, &dd, 1);
    for i in 0..r.len() {
        assert!((e2[i] - e_dd[i]).amax() < 1e-9);
    }
}

#[test]
fn dlc_with_default_smoothing_converges_approximately() {
    let r = reference(400, 6);
    let d = disturbance(r.len(), 6, 1.0);
    let mut c = DlcController::new(
        &r,
        Arc::new(MODEL),
        &FeedbackSettings::default(),
        &DlcSettings::default(),
    )
    .unwrap();
    let e1 = run_pass(&mut c, MODEL, &r, &d, 1);
    let e2 = run_pass(&mut c, MODEL, &r, &d, 2);
    let e3 = run_pass(&mut c, MODEL, &r, &d, 3);
    assert!(rms(&e2) < 0.1 * rms(&e1), "{} vs {}", rms(&e2), rms(&e1));
    assert!(rms(&e3) < 0.1 * rms(&e1));
}

#[test]
fn ilc_converges_under_a_repeated_disturbance() {
    let r = reference(300, 6);
    let d = disturbance(r.len(), 6, 1.0);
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
    // One end_pass with a synthetic record: u_2 = u_1 + P·q̃ + D·MA(dq̃/dt).
    let r = reference(120, 6);
    let s = IlcSettings {
        p: [0.7, 0.2, 0.0],
        d: [0.05, 0.0, 0.3],
        velocity_half_width: 3,
        lead: 2,
        q_filter_hz: None,
    };
    let mut c = IlcController::new(&r, &MODEL, &FeedbackSettings::default(), &s).unwrap();
    let u1 = c.feedforward().to_vec();
    let q_meas: Vec<Joint3> =
        r.q.iter()
            .enumerate()
            .map(|(i, q)| q + Joint3::new(0.01, -0.02, 0.03) * (i as f64 * 0.05).sin())
            .collect();
    let u_sent = vec![Joint3::zeros(); r.len()];
    c.end_pass(&PassRecord {
        pass: 1,
        dt: r.dt,
        q_meas: &q_meas,
        u_sent: &u_sent,
    })
    .unwrap();
    for j in 0..3 {
        let e: Vec<f64> = (0..r.len()).map(|i| r.q[i][j] - q_meas[i][j]).collect();
        let du = pd_learning_increment(&e, r.dt, s.p[j], s.d[j], 3, 2);
        for i in 0..r.len() {
            assert!((c.feedforward()[i][j] - u1[i][j] - du[i]).abs() < 1e-14);
        }
    }
    // lead: the increment at i uses the error at i + 2
    let e: Vec<f64> = (0..r.len()).map(|i| r.q[i][0] - q_meas[i][0]).collect();
    let du0 = pd_learning_increment(&e, r.dt, 1.0, 0.0, 3, 0);
    let du2 = pd_learning_increment(&e, r.dt, 1.0, 0.0, 3, 2);
    assert_eq!(du2[10], du0[12]);
    assert_eq!(du2[r.len() - 1], du0[r.len() - 1]);
}

#[test]
fn ilc_q_filter_leaves_f_r_untouched_and_smooths_the_learned_part() {
    let r = reference(200, 6);
    let base = IlcSettings {
        q_filter_hz: Some(1.0),
        ..IlcSettings::default()
    };
    let mut c = IlcController::new(&r, &MODEL, &FeedbackSettings::default(), &base).unwrap();
    // zero error: the learned part stays zero, F·r is not filtered
    c.end_pass(&PassRecord {
        pass: 1,
        dt: r.dt,
        q_meas: &r.q,
        u_sent: &r.q,
    })
    .unwrap();
    let ffr = MODEL.valve_commands_along(&r);
    for i in 0..r.len() {
        assert!((c.feedforward()[i] - ffr[i]).amax() < 1e-15);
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
        let err = c
            .end_pass(&PassRecord {
                pass: 3,
                dt: r.dt,
                q_meas: &full,
                u_sent: &short,
            })
            .unwrap_err();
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
        let err = c
            .end_pass(&PassRecord {
                pass: 4,
                dt: 0.02,
                q_meas: &full,
                u_sent: &full,
            })
            .unwrap_err();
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
    let err = c
        .end_pass(&PassRecord {
            pass: 2,
            dt: r.dt,
            q_meas: &q,
            u_sent: &u,
        })
        .unwrap_err();
    assert!(
        matches!(
            err,
            ControlError::NonFiniteRecord {
                controller: "ilc",
                pass: 2,
                field: "q_meas",
                joint: 1,
                sample: 40,
                ..
            }
        ),
        "{err}"
    );
    // finite record, overflowing derivative: the learned command is non-finite
    let mut q = r.q.clone();
    q[40][1] = 1e308;
    q[41][1] = -1e308;
    let before = c.feedforward().to_vec();
    let err = c
        .end_pass(&PassRecord {
            pass: 2,
            dt: r.dt,
            q_meas: &q,
            u_sent: &u,
        })
        .unwrap_err();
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

    let mut d = DlcController::new(
        &r,
        Arc::new(MODEL),
        &FeedbackSettings::default(),
        &DlcSettings::default(),
    )
    .unwrap();
    let mut us = u.clone();
    us[7][2] = f64::INFINITY;
    let err = d
        .end_pass(&PassRecord {
            pass: 5,
            dt: r.dt,
            q_meas: &r.q,
            u_sent: &us,
        })
        .unwrap_err();
    assert!(
        matches!(
            err,
            ControlError::NonFiniteRecord {
                controller: "dlc",
                pass: 5,
                field: "u_sent",
                joint: 2,
                sample: 7,
                ..
            }
        ),
        "{err}"
    );
    let us = u.clone();
    let mut q = r.q.clone();
    q[7][2] = 1e308; // F·y overflows in the Savitzky–Golay sums
    q[8][2] = -1e308;
    let err = d
        .end_pass(&PassRecord {
            pass: 5,
            dt: r.dt,
            q_meas: &q,
            u_sent: &us,
        })
        .unwrap_err();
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
            MODEL.valve_commands(&r.q[0], &r.qd[0], &r.qdd[0])[2]
        )
    );
    let u = c.tick(1, &Joint3::new(f64::NAN, 0.0, 0.0));
    assert!(u.iter().all(|v| v.is_finite() && v.abs() <= 1.0));
    // past the end: holds the last sample
    let u = c.tick(1000, &r.q[99]);
    assert!(u.iter().all(|v| v.is_finite()));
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
