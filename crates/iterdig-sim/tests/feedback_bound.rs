//! Test 10: why the feedback gains are bounded. Hold the arm at the mid-drag pose of
//! the default cut, inject a small step at the boom's servo input (the replayed
//! disturbance input d of Figs. 3–4) and look at the boom error.

mod common;

use common::hold_reference;
use iterdig_control::{
    Controller, CtController, FeedbackSettings, VsoController, VsoJointSettings, VsoSettings,
};
use iterdig_model::path::cut_reference;
use iterdig_model::Joint3;
use iterdig_sim::pass::PassError;
use iterdig_sim::{MachineConfig, Simulator};

const N: usize = 400; // 4 s at 100 Hz
const STEP_AT: usize = 50;
const STEP: f64 = 0.02;

struct Response {
    /// Boom error q − q_r per sample (rad); empty if the pass diverged.
    e: Vec<f64>,
    diverged: Option<String>,
}

fn boom_step_response(kp: [f64; 3], substeps: usize) -> (Response, f64) {
    boom_step_response_with(kp, substeps, None).0
}

/// As [`boom_step_response`], with the VSO (settings `vso`) in place of `ct` when given;
/// also returns the controller's final disturbance estimate (VSO only).
fn boom_step_response_with(
    kp: [f64; 3],
    substeps: usize,
    vso: Option<&VsoSettings>,
) -> ((Response, f64), Option<Joint3>) {
    let cfg = MachineConfig::builtin();
    let m = cfg.machine();
    let cut = cut_reference(&m.arm, &cfg.path).unwrap();
    let i0 = cut.joints.len() / 2; // t = 4 s, bucket at full depth
    let q0 = cut.joints.q[i0];
    let f_boom = m.hydraulic_natural_frequencies(&q0)[0];
    let reference = hold_reference(q0, cut.tip[i0], N);
    let fb = FeedbackSettings {
        kp,
        ..cfg.feedback.clone()
    };
    let mut ct = CtController::new(&reference.joints, &m, &fb).unwrap();
    let mut observer = vso.map(|v| VsoController::new(&reference.joints, &m, &fb, v).unwrap());
    let ctrl: &mut dyn Controller = match observer.as_mut() {
        Some(o) => o,
        None => &mut ct,
    };
    let sim = Simulator {
        machine: &m,
        reference: &reference,
        substeps,
        sensors: cfg.sensors.clone(),
    };
    let mut d = vec![Joint3::zeros(); N];
    for di in d.iter_mut().skip(STEP_AT) {
        di[0] = STEP;
    }
    let r = match sim.run_pass(ctrl, 1, 1, Some(&d), None) {
        Ok(log) => Response {
            e: log.q.iter().map(|q| q[0] - q0[0]).collect(),
            diverged: None,
        },
        Err(e @ PassError::NonFinite { .. }) => Response {
            e: vec![],
            diverged: Some(e.to_string()),
        },
        Err(e) => panic!("{e}"),
    };
    let estimate = observer.map(|o| {
        let h = o.disturbance_history();
        h[h.len() - 1]
    });
    ((r, f_boom), estimate)
}

/// RMS of the second difference of a signal (rad per sample²): blind to a constant
/// or a ramp, large for an oscillation near the sampling-visible hydraulic mode.
fn rms_second_difference(e: &[f64]) -> f64 {
    let n = e.len() - 2;
    ((0..n)
        .map(|i| (e[i + 2] - 2.0 * e[i + 1] + e[i]).powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt()
}

/// Oscillation frequency (Hz) from the zero crossings of the linearly detrended signal
/// (100 Hz samples), and the number of crossings.
fn zero_crossing_frequency(e: &[f64]) -> (f64, usize) {
    let n = e.len() as f64;
    let tm = (n - 1.0) / 2.0;
    let mean = e.iter().sum::<f64>() / n;
    let slope = e
        .iter()
        .enumerate()
        .map(|(i, v)| (i as f64 - tm) * (v - mean))
        .sum::<f64>()
        / e.iter()
            .enumerate()
            .map(|(i, _)| (i as f64 - tm).powi(2))
            .sum::<f64>();
    let r: Vec<f64> = e
        .iter()
        .enumerate()
        .map(|(i, v)| v - mean - slope * (i as f64 - tm))
        .collect();
    let idx: Vec<usize> = (1..r.len())
        .filter(|&i| r[i - 1].signum() != r[i].signum() && r[i] != 0.0)
        .collect();
    if idx.len() < 3 {
        return (0.0, idx.len());
    }
    // Half-periods between the first and last crossing.
    let span = (idx[idx.len() - 1] - idx[0]) as f64 * 0.01;
    ((idx.len() - 1) as f64 / (2.0 * span), idx.len())
}

#[test]
fn default_gains_are_well_damped_and_high_gains_ring_at_the_hydraulic_mode() {
    let cfg = MachineConfig::builtin();
    let kp0 = cfg.feedback.kp;
    assert_eq!(kp0, [2.0, 4.0, 4.0], "test written for the shipped gains");

    // Default gains: a first-order-like response; e → −STEP/kp as the integrating valve
    // loop balances kp·e + d = 0.
    let (r, f_boom) = boom_step_response(kp0, 3);
    assert!(r.diverged.is_none(), "{:?}", r.diverged);
    let e = &r.e;
    let settled = e[N - 50..].iter().sum::<f64>() / 50.0;
    let expected = STEP / kp0[0];
    let peak = e.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
    let overshoot = peak / settled.abs() - 1.0;
    let tail = &e[STEP_AT + 150..]; // from 1.5 s after the step
    let osc_default = rms_second_difference(tail);
    println!(
        "default kp = {kp0:?}: boom hydraulic f_h = {f_boom:.2} Hz; settled error {:.3} mrad \
         (static gain prediction {:.3} mrad), peak {:.3} mrad, overshoot {:.1} %, RMS second \
         difference after settling {:.2e} rad",
        settled * 1e3,
        expected * 1e3,
        peak * 1e3,
        overshoot * 1e2,
        osc_default
    );
    // The boom droops against the step (d > 0 drives it up, feedback pulls it back).
    // Measured 9.93 mrad against d/kp = 10.00: the 0.07 mrad gap is the encoder (the
    // loop sees quantised readings, resolution 0.38 mrad, noise 0.1 mrad) and the
    // valve's hold flow. Bound: one encoder count (it was 20 %, 2 mrad).
    let resolution = cfg.sensors.resolution;
    assert!(
        settled > 0.0 && (settled - expected).abs() < resolution,
        "settled {settled}, d/kp {expected}, one count {resolution}"
    );
    // Measured 0.3 % (peak 9.957 against 9.930 mrad settled): a first-order-like
    // response; the bound 20 % is what "well damped" allows, not a spread.
    assert!(overshoot < 0.2, "overshoot {:.1} %", overshoot * 1e2);
    // Encoder quantisation (0.38 mrad) leaves a small limit cycle; it must be far below
    // the resolution step in second difference terms (measured 1.36e-6 rad; the 8×
    // gains give 2.79e-3).
    assert!(osc_default < 1e-4, "residual oscillation {osc_default:.3e}");

    // 8× every kp: kp_boom = 16, beyond the boom's stability limit.
    let kp_hi = kp0.map(|k| 8.0 * k);
    let (r, _) = boom_step_response(kp_hi, 3);
    // The valves saturate, so the ring-up is bounded: a limit cycle, never a blow-up
    // (a diverged pass used to pass this test unchecked).
    match &r.diverged {
        Some(msg) => panic!("8× kp = {kp_hi:?}: diverged instead of a limit cycle: {msg}"),
        None => {
            let e = &r.e;
            let early = rms_second_difference(&e[STEP_AT..STEP_AT + 100]);
            let late = rms_second_difference(&e[N - 100..]);
            let amp_late = e[N - 100..]
                .iter()
                .fold(0.0f64, |a, &b| a.max((b - STEP / kp_hi[0]).abs()));
            // Frequency in a window where the oscillation is clearly visible.
            let (f_osc, crossings) = zero_crossing_frequency(&e[N - 150..]);
            println!(
                "8× kp = {kp_hi:?}: RMS second difference {early:.2e} (first 1 s after the step) → \
                 {late:.2e} rad (last 1 s), ×{:.0} the default; oscillation amplitude {:.1} mrad; \
                 {crossings} zero crossings in 1.5 s → {f_osc:.2} Hz vs boom f_h {f_boom:.2} Hz",
                late / osc_default,
                amp_late * 1e3
            );
            assert!(late > 100.0 * osc_default, "no ringing: {late:.2e}");
            assert!(
                late > early,
                "oscillation does not grow: {early:.2e} → {late:.2e}"
            );
            // Measured 3.44 Hz against f_h = 3.76 Hz (−8.5 %; ringing 2046× the
            // default's). One zero crossing more or less moves the estimate by
            // 1/(2·span) ≈ 0.38 Hz (10 crossings over 1.31 s), 10 % of f_h: the bound is
            // the measured offset plus 2–3 crossings. The stick's mode (9.35 Hz) is +149 %.
            assert!(
                (f_osc / f_boom - 1.0).abs() < 0.35,
                "oscillation at {f_osc:.2} Hz, hydraulic mode at {f_boom:.2} Hz"
            );
        }
    }
}

/// The boom loop alone (stick and bucket at their default gains): at kp_boom = 4 (2×)
/// the ringing after the step still decays; at kp_boom = 16 (8×) it grows into a
/// limit cycle (bounded by the valve saturation) at the boom's hydraulic mode.
/// (A sweep measured the limit between kp_boom = 6 and 8, see docs/model.md.)
#[test]
fn boom_loop_alone_loses_stability_between_2x_and_8x() {
    let (stable, f_boom) = boom_step_response([4.0, 4.0, 4.0], 3);
    let (unstable, _) = boom_step_response([16.0, 4.0, 4.0], 3);
    let e = stable.e;
    let (early, late) = (
        rms_second_difference(&e[STEP_AT..STEP_AT + 100]),
        rms_second_difference(&e[N - 100..]),
    );
    println!("kp_boom = 4: RMS second difference {early:.2e} → {late:.2e} rad");
    assert!(
        late < 0.5 * early,
        "kp_boom = 4 should still be damped: {early:.2e} → {late:.2e}"
    );
    let late_stable = late;
    assert!(unstable.diverged.is_none(), "{:?}", unstable.diverged);
    let e = unstable.e;
    let (early, late) = (
        rms_second_difference(&e[STEP_AT..STEP_AT + 100]),
        rms_second_difference(&e[N - 100..]),
    );
    let (f_osc, crossings) = zero_crossing_frequency(&e[N - 150..]);
    let amp = e[N - 100..].iter().fold(0.0f64, |a, &b| a.max(b.abs()));
    println!(
        "kp_boom = 16: RMS second difference {early:.2e} → {late:.2e} rad, amplitude {:.1} mrad, \
         {crossings} zero crossings in 1.5 s → {f_osc:.2} Hz (boom f_h {f_boom:.2} Hz)",
        amp * 1e3
    );
    assert!(
        late > early && late > 100.0 * late_stable,
        "kp_boom = 16 should ring up and keep ringing: {early:.2e} → {late:.2e} (kp_boom = 4 settles to {late_stable:.2e})"
    );
    assert!(amp > 10.0 * STEP / 16.0, "limit cycle amplitude {amp}");
    assert!(
        (f_osc / f_boom - 1.0).abs() < 0.25,
        "oscillation at {f_osc:.2} Hz vs f_h {f_boom:.2} Hz"
    );
}

/// The VSO on the hydraulic arm, same hold and boom step as above: at rest the plant's
/// input u + δ must return to the hold command, so in deviation coordinates the
/// observer's model 0 = u − F·r + D̂ forces D̂ → δ, and then C(e) = 0: no steady error,
/// where `ct` settles at δ/kp (10 mrad). Observer settings chosen here (not the shipped,
/// retuned ones): `from_poles` on the valve integrator m·ÿ + d·ẏ = u with d = 1/0.7
/// cmd·s/rad (the boom's speed per unit command, docs/model.md §7), m = 0.05 cmd·s²/rad,
/// γe = 0.02 rad, and a triple pole at −10 rad/s, below the boom's hydraulic mode
/// (3.76 Hz = 23.6 rad/s). With the poles at −30 rad/s, above it, the loop rings up
/// into a valve-saturated oscillation (the second half of this test).
#[test]
fn vso_on_the_hydraulic_arm_estimates_the_step_and_removes_the_offset() {
    let vso = |p: f64| {
        let j = VsoJointSettings::from_poles(0.05, 1.0 / 0.7, p, 0.02);
        VsoSettings {
            boom: j,
            stick: j,
            bucket: j,
        }
    };
    let cfg = MachineConfig::builtin();
    let kp = cfg.feedback.kp;
    let ((r, _), estimate) = boom_step_response_with(kp, 3, Some(&vso(10.0)));
    assert!(r.diverged.is_none(), "{:?}", r.diverged);
    let settled = r.e[N - 50..].iter().sum::<f64>() / 50.0;
    let d_hat = estimate.unwrap();
    let ((r_ct, _), _) = boom_step_response_with(kp, 3, None);
    let settled_ct = r_ct.e[N - 50..].iter().sum::<f64>() / 50.0;
    println!(
        "VSO (poles −10 rad/s) on the hydraulic arm: boom settled error {:.4} mrad (ct {:.3} mrad), \
         D̂ = {:?} (δ = {STEP} on the boom)",
        settled * 1e3,
        settled_ct * 1e3,
        d_hat
    );
    // Measured (default encoders, seed 1): error 0.124 mrad, D̂_boom = 0.020078 (0.4 %
    // off), stick and bucket |D̂| ≤ 2.2e-4; ct 9.93 mrad. Bounds: one encoder count
    // (0.38 mrad), 2 % of δ, 2e-3 on the joints without a step.
    assert!(
        settled.abs() < cfg.sensors.resolution,
        "VSO settled at {settled} rad"
    );
    assert!(
        settled_ct > 20.0 * settled.abs(),
        "ct {settled_ct}, vso {settled}"
    );
    assert!(
        (d_hat[0] - STEP).abs() < 0.02 * STEP,
        "D̂_boom = {}",
        d_hat[0]
    );
    assert!(
        d_hat[1].abs() < 2e-3 && d_hat[2].abs() < 2e-3,
        "D̂ = {d_hat:?}"
    );

    // Observer poles above the hydraulic mode: measured boom error swinging ±50 mrad
    // and D̂_boom ±0.7 over the last second (the step is 0.02). Bound: > 10 mrad.
    let ((r, _), _) = boom_step_response_with(kp, 3, Some(&vso(30.0)));
    assert!(r.diverged.is_none(), "{:?}", r.diverged);
    let amp = r.e[N - 100..].iter().fold(0.0f64, |a, &b| a.max(b.abs()));
    println!(
        "VSO (poles −30 rad/s): boom error amplitude over the last 1 s {:.1} mrad",
        amp * 1e3
    );
    assert!(
        amp > 0.01,
        "poles above the hydraulic mode should ring: {amp}"
    );
}
