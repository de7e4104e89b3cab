//! The variable-structure observer (13)–(16): disturbance tracking, linearisation and
//! the sign of L2, and the VsoController loop (Fig. 6).
#![allow(clippy::needless_range_loop)]

mod common;

use common::LinearModel;
use iterdig_control::*;
use iterdig_model::{Joint3, JointTrajectory};
use nalgebra::Matrix3;

const DT: f64 = 0.01;
const M: f64 = 0.05;
const C: f64 = 1.0;

/// Continuous plant m·ÿ + c·ẏ = v, v held over a tick, RK4 with 100 sub-steps; m, c
/// are the observer's M, C ([`Continuous::matched`]) or its own (model mismatch).
#[derive(Clone, Copy)]
struct Continuous {
    y: f64,
    v: f64,
    m: f64,
    c: f64,
}

impl Continuous {
    /// At y, ẏ = v with the observer's coefficients M, C.
    fn matched(y: f64, v: f64) -> Self {
        Self { y, v, m: M, c: C }
    }

    fn step(&mut self, input: f64) {
        let (m, c) = (self.m, self.c);
        let f = |s: [f64; 2]| [s[1], (input - c * s[1]) / m];
        let h = DT / 100.0;
        let mut s = [self.y, self.v];
        for _ in 0..100 {
            let k1 = f(s);
            let k2 = f([s[0] + 0.5 * h * k1[0], s[1] + 0.5 * h * k1[1]]);
            let k3 = f([s[0] + 0.5 * h * k2[0], s[1] + 0.5 * h * k2[1]]);
            let k4 = f([s[0] + h * k3[0], s[1] + h * k3[1]]);
            for i in 0..2 {
                s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        self.y = s[0];
        self.v = s[1];
    }
}

fn distinct_poles() -> VsoJointSettings {
    // a2 = 120, a1 = 4000, a0 = 30000 (Hurwitz, distinct roots)
    VsoJointSettings {
        m: M,
        d: C,
        l1: 20.0,
        l2: -300.0,
        w: 0.1,
        gamma_e: 0.02,
    }
}

#[test]
fn from_poles_places_a_triple_pole() {
    let s = VsoJointSettings::from_poles(M, C, 30.0, 0.02);
    let [a2, a1, a0] = s.char_poly();
    assert!((a2 - 90.0).abs() < 1e-9 && (a1 - 2700.0).abs() < 1e-7 && (a0 - 27000.0).abs() < 1e-6);
    assert!(s.is_stable() && s.l2 < 0.0);
    s.validate("vso.boom").unwrap();
    VsoSettings::default().validate().unwrap();
}

/// `scaled(s)`: the observer of a machine whose valve gain d is s times the set's.
/// Against `from_poles` (an independent computation of the gains) for a pole-placed
/// set, the characteristic polynomial kept for any set, and s = 1 the same bits.
#[test]
fn scaling_the_valve_gain_keeps_tau_the_poles_and_gamma_e() {
    let (p, ge) = (80.0, 0.0005);
    let placed = VsoJointSettings::from_poles(0.013, 1.3, p, ge);
    for s in [1.0 / 1.2, 1.2, 0.37] {
        let got = placed.scaled(s);
        let want = VsoJointSettings::from_poles(0.013 * s, 1.3 * s, p, ge);
        for (g, w) in [
            (got.m, want.m),
            (got.d, want.d),
            (got.l1, want.l1),
            (got.l2, want.l2),
            (got.w, want.w),
            (got.gamma_e, want.gamma_e),
        ] {
            // A few ulps apart: the gains are the same expressions in another order.
            assert!((g - w).abs() <= 1e-13 * w.abs(), "{got:?} vs {want:?}");
        }
        let tau = placed.m / placed.d;
        assert!((got.m / got.d - tau).abs() <= 4.0 * f64::EPSILON * tau);
        // A set that is not a triple pole keeps its own poles.
        let (a, b) = (distinct_poles(), distinct_poles().scaled(s));
        for (x, y) in a.char_poly().iter().zip(b.char_poly()) {
            assert!((x - y).abs() <= 1e-12 * x.abs(), "{a:?} {b:?}");
        }
        b.validate("vso.boom").unwrap();
    }
    assert_eq!(placed.scaled(1.0), placed);
    let all = VsoSettings {
        boom: placed,
        stick: distinct_poles(),
        bucket: placed,
    };
    assert_eq!(all.scaled([1.0; 3]), all);
    assert_eq!(
        all.scaled([1.0, 2.0, 1.0]).stick,
        distinct_poles().scaled(2.0)
    );
}

#[test]
fn observer_tracks_a_constant_disturbance_with_zero_steady_state_error() {
    for p in [distinct_poles(), VsoJointSettings::default()] {
        let mut obs = VsObserver::new(&p, DT).unwrap();
        let mut plant = Continuous::matched(0.3, 0.0);
        obs.reset(plant.y, 0.0, 0.0);
        let dist = -0.25;
        for i in 0..600 {
            let t = i as f64 * DT;
            // excitation early, then a constant command
            let u = if t < 2.0 { 0.2 * (3.0 * t).sin() } else { 0.1 };
            let d = if t >= 0.5 { dist } else { 0.0 };
            let y0 = plant.y;
            plant.step(u + d);
            obs.step(y0, plant.y, u);
        }
        assert!(
            (obs.disturbance() - dist).abs() < 1e-6,
            "{}",
            obs.disturbance()
        );
        assert!((obs.position() - plant.y).abs() < 1e-6);
        assert!((obs.velocity() - plant.v).abs() < 1e-4);
    }
}

#[test]
fn observer_estimates_a_slowly_varying_disturbance() {
    let mut obs = VsObserver::new(&distinct_poles(), DT).unwrap();
    let mut plant = Continuous::matched(0.0, 0.0);
    obs.reset(0.0, 0.0, 0.0);
    let mut worst: f64 = 0.0;
    for i in 0..500 {
        let t = i as f64 * DT;
        let u = 0.3 * (2.0 * t).sin();
        let d = 0.2 * (0.5 * t).sin();
        let y0 = plant.y;
        plant.step(u + d);
        obs.step(y0, plant.y, u);
        if t > 2.0 {
            worst = worst.max((obs.disturbance() - d).abs());
        }
    }
    assert!(worst < 0.01, "{worst}");
}

fn jacobian(obs: &VsObserver) -> Matrix3<f64> {
    let mut j = Matrix3::zeros();
    for c in 0..3 {
        let h = [1e-6, 1e-5, 1e-5][c];
        let mut plus = obs.clone();
        let mut minus = obs.clone();
        let mut xp = [0.0; 3];
        let mut xm = [0.0; 3];
        xp[c] = h;
        xm[c] = -h;
        plus.set_state(xp);
        minus.set_state(xm);
        plus.step(0.0, 0.0, 0.0);
        minus.step(0.0, 0.0, 0.0);
        for r in 0..3 {
            j[(r, c)] = (plus.state()[r] - minus.state()[r]) / (2.0 * h);
        }
    }
    j
}

#[test]
fn linearised_discrete_observer_matches_the_characteristic_polynomial() {
    let p = distinct_poles();
    let obs = VsObserver::new(&p, DT).unwrap();
    let j = jacobian(&obs);
    // one tick of the linearised observer is exp(A·dt)
    let phi = (p.error_matrix() * DT).exp();
    eprintln!("J − exp(A·dt) = {}", j - phi);
    assert!((j - phi).amax() < 1e-3 * phi.amax(), "{j} vs {phi}");
    // continuous poles λ = ln(μ)/dt → polynomial coefficients vs the formula
    let lam: Vec<_> = j
        .complex_eigenvalues()
        .iter()
        .map(|mu| mu.ln() / DT)
        .collect();
    let a2 = -(lam[0] + lam[1] + lam[2]);
    let a1 = lam[0] * lam[1] + lam[0] * lam[2] + lam[1] * lam[2];
    let a0 = -(lam[0] * lam[1] * lam[2]);
    let want = p.char_poly();
    for (got, want) in [a2, a1, a0].iter().zip(want) {
        assert!(got.im.abs() < 1e-6 * want.abs());
        assert!(
            (got.re - want).abs() < 1e-4 * want.abs(),
            "{} vs {want}",
            got.re
        );
    }
    // k = W/γe, a2 = (k+d)/m, a1 = k(d+mL1)/m², a0 = −L2·k/m
    let k = p.w / p.gamma_e;
    assert!((want[0] - (k + p.d) / p.m).abs() < 1e-12);
    assert!((want[1] - k * (p.d + p.m * p.l1) / (p.m * p.m)).abs() < 1e-9);
    assert!((want[2] + p.l2 * k / p.m).abs() < 1e-9);
}

#[test]
fn the_sign_of_l2_decides_stability() {
    for l2 in [-300.0, -10.0, 10.0, 300.0] {
        let p = VsoJointSettings {
            l2,
            ..distinct_poles()
        };
        let obs = VsObserver::new(&p, DT).unwrap();
        let rho = jacobian(&obs)
            .complex_eigenvalues()
            .iter()
            .map(|m| m.norm())
            .fold(0.0, f64::max);
        assert_eq!(rho < 1.0, l2 < 0.0, "L2 = {l2}: rho = {rho}");
        assert_eq!(p.is_stable(), l2 < 0.0);
        assert_eq!(p.validate("vso.boom").is_ok(), l2 < 0.0);
    }
    let bad = VsoSettings {
        stick: VsoJointSettings {
            l2: 5.0,
            ..distinct_poles()
        },
        ..VsoSettings::default()
    };
    let err = bad.validate().unwrap_err();
    assert!(err.to_string().contains("vso.stick.l2"), "{err}");
}

#[test]
fn stiff_sliding_term_is_substepped() {
    // W/γe = 1000 with m = 0.05: |λ| ~ 2e4 1/s → many RK4 sub-steps, still accurate.
    let p = VsoJointSettings::from_poles(M, C, 5000.0, 1e-4);
    let obs = VsObserver::new(&p, DT).unwrap();
    assert!(obs.substeps() > 100, "{}", obs.substeps());
    let mut obs = obs;
    let mut plant = Continuous::matched(0.0, 0.0);
    obs.reset(0.0, 0.0, 0.0);
    for _ in 0..300 {
        let y0 = plant.y;
        plant.step(0.1 + 0.2);
        obs.step(y0, plant.y, 0.1);
        assert!(obs.disturbance().is_finite());
    }
    assert!(
        (obs.disturbance() - 0.2).abs() < 1e-4,
        "{}",
        obs.disturbance()
    );
    // absurd stiffness is refused
    let p = VsoJointSettings::from_poles(M, C, 1e7, 1e-9);
    assert!(VsObserver::new(&p, DT).is_err());
}

fn moving_reference(n: usize) -> JointTrajectory {
    let a = Joint3::new(0.2, -0.15, 0.3);
    let w = 1.5;
    JointTrajectory {
        dt: DT,
        q: (0..n).map(|i| a * (w * i as f64 * DT).sin()).collect(),
        qd: (0..n)
            .map(|i| a * (w * (w * i as f64 * DT).cos()))
            .collect(),
        qdd: (0..n)
            .map(|i| a * (-w * w * (w * i as f64 * DT).sin()))
            .collect(),
    }
}

/// The loop of the in-loop tests: `ctrl` on three plants with coefficients m, c
/// starting on the reference, `dist` added to the command from t = 1 s; the tracking
/// error r − y of every tick.
fn run_loop(
    ctrl: &mut dyn Controller,
    r: &JointTrajectory,
    dist: Joint3,
    (m, c): (f64, f64),
) -> Vec<Joint3> {
    let mut plants = [0, 1, 2].map(|j| Continuous {
        m,
        c,
        ..Continuous::matched(r.q[0][j], r.qd[0][j])
    });
    ctrl.begin_pass(1);
    let mut e = Vec::new();
    for i in 0..r.len() {
        let y = Joint3::new(plants[0].y, plants[1].y, plants[2].y);
        e.push(r.q[i] - y);
        let u = ctrl.tick(i, &y);
        let d = if i as f64 * DT >= 1.0 {
            dist
        } else {
            Joint3::zeros()
        };
        for j in 0..3 {
            plants[j].step(u[j] + d[j]);
        }
    }
    e
}

/// Largest tracking error after tick 400 (the last second of [`run_loop`]).
fn tail(e: &[Joint3]) -> f64 {
    e[400..].iter().map(|v| v.amax()).fold(0.0, f64::max)
}

/// The in-loop tests' set-up: a moving reference, the exact model, the feedback, the
/// VSO with triple poles at −30 rad/s, and a constant disturbance.
fn in_loop() -> (
    JointTrajectory,
    LinearModel,
    FeedbackSettings,
    VsoSettings,
    Joint3,
) {
    let fb = FeedbackSettings {
        kp: [2.0; 3],
        kd: [0.05; 3],
        velocity_filter_hz: 5.0,
    };
    let j = VsoJointSettings::from_poles(M, C, 30.0, 0.02);
    let settings = VsoSettings {
        boom: j,
        stick: j,
        bucket: j,
    };
    let dist = Joint3::new(0.2, -0.15, 0.1);
    let model = LinearModel { m: M, c: C };
    (moving_reference(500), model, fb, settings, dist)
}

#[test]
fn vso_controller_cancels_a_constant_disturbance_in_the_loop() {
    let (r, model, fb, settings, dist) = in_loop();
    let mut vso = VsoController::new(&r, &model, &fb, &settings).unwrap();
    let mut ct = CtController::new(&r, &model, &fb).unwrap();
    let e_vso = run_loop(&mut vso, &r, dist, (M, C));
    let e_ct = run_loop(&mut ct, &r, dist, (M, C));
    eprintln!("tail error: vso {:e}, ct {:e}", tail(&e_vso), tail(&e_ct));
    assert!(tail(&e_ct) > 0.02);
    assert!(tail(&e_vso) < 1e-3, "{}", tail(&e_vso));
    assert!(
        (vso.disturbance_estimate() - dist).amax() < 1e-3,
        "{}",
        vso.disturbance_estimate()
    );
    assert!((vso.disturbance_history()[499] - dist).amax() < 1e-3);
    assert_eq!(vso.feedforward().len(), r.len());
    // begin_pass resets the observer and the feedback: the first tick of pass 2 is the
    // first tick of a fresh controller, bit for bit (it was only checked finite).
    vso.begin_pass(2);
    let u = vso.tick(0, &r.q[0]);
    assert_eq!(vso.disturbance_estimate(), Joint3::zeros());
    let mut fresh = VsoController::new(&r, &model, &fb, &settings).unwrap();
    fresh.begin_pass(1);
    assert_eq!(u, fresh.tick(0, &r.q[0]));
}

/// Saturated regime, |y − X1| ≫ γe: σ = W·tanh(·) is W to within e^{−2·35}, so (13)–(15)
/// are linear with constant forcing and have a closed form. From X = 0, with y held at
/// 1 rad (50 γe) and a constant command U:
/// D̂ = −L2·W·t (the reaching law: the estimate ramps at |L2|·W, whatever the error),
/// X2 = A/d·(1 − e^{−dt/m}) + B/d·t, X1 = W·t/m + A/d·(t − m/d·(1 − e^{−dt/m})) + B·t²/(2d),
/// with B = −L2·W and A = U + L1·W − B·m/d.
#[test]
fn saturated_observer_follows_the_closed_form_of_its_reaching_phase() {
    let p = VsoJointSettings::default();
    let (m, d, w, l1, l2) = (p.m, p.d, p.w, p.l1, p.l2);
    let (y, u) = (1.0, 0.1);
    let mut obs = VsObserver::new(&p, DT).unwrap();
    obs.reset(0.0, 0.0, 0.0);
    let b = -l2 * w;
    let a = u + l1 * w - b * m / d;
    let mut worst: f64 = 0.0;
    for i in 1..=10 {
        obs.step(y, y, u);
        let t = i as f64 * DT;
        let ex = 1.0 - (-d * t / m).exp();
        let x2 = a / d * ex + b / d * t;
        let x1 = w * t / m + a / d * (t - m / d * ex) + b * t * t / (2.0 * d);
        assert!(
            y - obs.position() > 10.0 * p.gamma_e,
            "left the saturated regime at {t} s"
        );
        worst = worst
            .max((obs.position() - x1).abs())
            .max((obs.velocity() - x2).abs())
            .max((obs.disturbance() + l2 * w * t).abs());
    }
    // Measured worst deviation over the 10 ticks: 1.7e-8 (RK4's truncation on the
    // e^{−dt/m} mode, X1 ≈ 0.2 rad); bound 1e-7. A mis-signed L1·σ or a σ not at its
    // saturation moves X2 by O(1) within a tick. The estimate after 0.1 s is 2.70
    // command units: the reaching rate |L2|·W = 27 per second.
    assert!(
        worst < 1e-7,
        "worst deviation from the closed form {worst:.3e}"
    );
    assert!((obs.disturbance() - 0.1 * -l2 * w).abs() < 1e-7);
}

/// Model mismatch: the observer's m, d differ from the plant's (m_p = 1.5·m,
/// c_p = 0.7·d). It then estimates the lumped disturbance that makes its own model
/// reproduce the motion, δ* = δ + (m − m_p)·ÿ + (d − c_p)·ẏ. Open loop with a constant
/// command the plant reaches ẏ = (u + δ)/c_p, ÿ = 0, so D̂ → δ + (d − c_p)·(u + δ)/c_p
/// (−0.02857 here, not δ = −0.05).
#[test]
fn under_model_mismatch_the_observer_estimates_the_lumped_disturbance() {
    let p = VsoJointSettings::default();
    let mut obs = VsObserver::new(&p, DT).unwrap();
    let mut plant = Continuous {
        m: 1.5 * p.m,
        c: 0.7 * p.d,
        ..Continuous::matched(0.0, 0.0)
    };
    obs.reset(0.0, 0.0, 0.0);
    let (u, dist) = (0.1, -0.05);
    for _ in 0..600 {
        let y0 = plant.y;
        plant.step(u + dist);
        obs.step(y0, plant.y, u);
    }
    let lumped = dist + (p.d - plant.c) * (u + dist) / plant.c;
    println!("|D̂ − δ*| = {:.3e}", (obs.disturbance() - lumped).abs());
    // Measured |D̂ − δ*| after 6 s: 1.5e-13 (the plant's transient, τ = m_p/c_p =
    // 0.11 s, is gone); bound 1e-6. The plain δ is 0.021 away.
    assert!(
        (obs.disturbance() - lumped).abs() < 1e-6,
        "D̂ = {}, lumped δ* = {lumped}, δ = {dist}",
        obs.disturbance()
    );
    assert!((obs.disturbance() - dist).abs() > 0.02);
}

/// In the loop, the same mismatch: the VSO still cancels what its model cannot
/// explain. The lumped disturbance now moves with the sinusoidal reference
/// ((d − c_p)·ẏ ≈ 0.09 command units at 1.5 rad/s), and the observer (poles at −30 rad/s)
/// follows it with a lag, so the tail error grows from 6.8e-4 rad (matched, the test
/// above) to 7.3e-3 rad; `ct` keeps an error of 0.14 rad.
#[test]
fn vso_controller_cancels_a_disturbance_under_model_mismatch() {
    let (r, model, fb, settings, dist) = in_loop();
    let plant = (1.5 * M, 0.7 * C);
    let mut vso = VsoController::new(&r, &model, &fb, &settings).unwrap();
    let mut ct = CtController::new(&r, &model, &fb).unwrap();
    let e_vso = tail(&run_loop(&mut vso, &r, dist, plant));
    let e_ct = tail(&run_loop(&mut ct, &r, dist, plant));
    println!("mismatch, tail error: vso {e_vso:.3e}, ct {e_ct:.3e} rad");
    // Measured (deterministic): vso 7.26e-3 rad, ct 0.1425 rad, ratio 0.051. Bounds: vso
    // < 1e-2 rad and < 0.1·ct; ct > 0.02 rad. An observer that ignored its input u (or
    // one without D̂ in (14)) leaves the ct error.
    assert!(e_ct > 0.02, "{e_ct}");
    assert!(e_vso < 1e-2 && e_vso < 0.1 * e_ct, "vso {e_vso}, ct {e_ct}");
}
