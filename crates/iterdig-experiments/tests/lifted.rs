//! The learning laws' local convergence, predicted by linear theory on the lifted
//! closed loop and checked by the replay (docs/control.md, "Where the ILC's gains stop
//! converging", "How close the DLC comes to one-pass learning"). Oracle: the nonlinear
//! replay of cut A at the same settings, independent of the lifted matrices.
//!
//! Measured (examples/lifted.rs), P = 2, 0.25 Hz: ρ(Q(I − L·T)) = 0.7706 at the
//! shipped D = 3.2, 0.8523 at 4.0, 1.1007 at 4.8 and 1.5976 at 6.4 (the boom's mode
//! crosses 1); the same to 4 decimals with ε / 10, within 0.0007 at encoder seeds 2
//! and 3, within 3.4e-5 at h/2 and h/4. The replay's mean RMS: 14.86, 15.86, 31.54 and
//! 106.55 cm (≤ 0.004 cm apart at h/2 and h/4).

mod common;

use common::paper_cuts;
use iterdig_control::lifted::largest_singular_triplet;
use iterdig_control::{
    Controller, ControllerKind, CtController, DlcController, DlcSettings, IlcController,
    IlcSettings,
};
use iterdig_experiments::law::Law;
use iterdig_experiments::lifted::{
    learning_convergence, lifted_loop, LiftedLaw, PassMatrixGrowth, LIFT_EPS, SINGULAR_STEPS,
};
use iterdig_experiments::replay::{replay, replay_controller, replay_pass};
use iterdig_experiments::sweep::perturb_machine_toml;
use iterdig_experiments::Context;
use iterdig_io::Dataset;
use iterdig_model::Joint3;
use nalgebra::DVector;

fn mean_rms_cm(ctx: &Context, s: &IlcSettings) -> f64 {
    let mut st = ctx.controllers.clone();
    st.ilc = s.clone();
    let c = ctx.rebuilt(ctx.cfg.clone(), st).unwrap();
    let r = replay(&c, ControllerKind::Ilc, &paper_cuts()[0], 4).unwrap();
    r.rms_m.iter().sum::<f64>() / r.rms_m.len() as f64 * 100.0
}

#[test]
fn the_ilc_learns_where_its_lifted_matrix_contracts_and_fails_where_it_does_not() {
    let ctx = Context::builtin().unwrap();
    let shipped = ctx.controllers.ilc.clone();
    let at = |d: f64| IlcSettings {
        d: [d; 3],
        ..shipped.clone()
    };
    let settings = [shipped.clone(), at(4.8), at(6.4)];
    let r = learning_convergence(&ctx, &paper_cuts()[0], 4, &settings).unwrap();
    let rho: Vec<f64> = r.per_settings.iter().map(|g| g.spectral_radius).collect();
    println!("rho at D = 3.2, 4.8, 6.4: {rho:?}");
    assert!(
        rho[0] < 1.0,
        "the shipped ILC is predicted to diverge: {rho:?}"
    );
    assert!(rho[1] > 1.0 && rho[2] > rho[1], "{rho:?}");
    // The replay agrees: where ρ > 1 the learning makes the passes worse, by 2× and
    // 7× in mean RMS; where ρ < 1 it is the tuning's optimum.
    let cm: Vec<f64> = settings.iter().map(|s| mean_rms_cm(&ctx, s)).collect();
    println!("replay mean RMS, cm: {cm:?}");
    assert!(cm[1] > 1.5 * cm[0] && cm[2] > cm[1], "{cm:?}");
}

/// Measured (examples/lifted.rs): the shipped DLC (0.5 Hz Q-filter) has
/// ρ(Q·A·(S − J·T)) = 0.0232, close to the paper's one-pass learning (10) (ρ = 0); the
/// DLC without its Q-filter 1.454. Spread over encoder seeds 1–3 and h/2, h/4: ≤ 9e-5.
/// Its replay over 68 passes: the shipped DLC stays within 12.444–12.449 cm from pass
/// 21 on, the unfiltered one wanders between 14.908 and 16.911 cm (the valve stops
/// bound what the linear mode would grow). F with the valve gain × 0.8: ρ = 0.154.
#[test]
fn the_dlc_learns_in_about_one_pass_with_its_q_filter_and_not_without() {
    let ctx = Context::builtin().unwrap();
    let data = &paper_cuts()[0];
    let shipped = ctx.controllers.dlc.clone();
    let unfiltered = DlcSettings {
        q_filter_hz: None,
        ..shipped.clone()
    };
    let r = learning_convergence(&ctx, data, 4, &[shipped.clone(), unfiltered.clone()]).unwrap();
    let rho: Vec<f64> = r.per_settings.iter().map(|g| g.spectral_radius).collect();
    println!("DLC rho, shipped and without its Q-filter: {rho:?}");
    assert!(rho[0] < 0.1, "{rho:?}");
    assert!(rho[1] > 1.0, "{rho:?}");
    // The oracle: the replay. With ρ < 1 the passes settle; with ρ > 1 they do not.
    let spread = |s: &DlcSettings| {
        let mut st = ctx.controllers.clone();
        st.dlc = s.clone();
        let c = ctx.rebuilt(ctx.cfg.clone(), st).unwrap();
        let run = replay(&c, ControllerKind::Dlc, data, 60).unwrap();
        let tail = &run.rms_m[20..];
        let lo = tail.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = tail.iter().cloned().fold(0.0, f64::max);
        (lo * 100.0, hi * 100.0)
    };
    let (s_lo, s_hi) = spread(&shipped);
    let (u_lo, u_hi) = spread(&unfiltered);
    println!("passes 21-68, cm: shipped {s_lo:.3}-{s_hi:.3}, unfiltered {u_lo:.3}-{u_hi:.3}");
    assert!(s_hi - s_lo < 0.05, "the shipped DLC does not settle");
    assert!(
        u_hi - u_lo > 1.0 && u_lo > s_hi + 1.0,
        "the unfiltered DLC settles"
    );
    // F wrong by 20 % in valve gain: still far below 1.
    let model = perturb_machine_toml(
        iterdig_sim::config::DEFAULT_CONFIG_TOML,
        "configs/pc05.toml",
        &[("valve_gain".into(), 0.8)],
    )
    .unwrap();
    let c = Context::with_model(ctx.cfg.clone(), &model, ctx.controllers.clone()).unwrap();
    let r = learning_convergence(&c, data, 4, &[shipped]).unwrap();
    let off = r.per_settings[0].spectral_radius;
    println!("DLC rho with F's valve gain x 0.8: {off}");
    assert!(off > rho[0] && off < 0.5);
}

/// How much `law` (resumed at the feedforward `u`) changes its next feedforward per
/// unit of a change h·v of `u` along `v` (3N, joint-major), on `ctx`'s loop of pass
/// `pass` of the replay of `data`: (next(u + h·v) − next(u))/h for each h, lifted.
/// The law's own learning step on the nonlinear closed loop, independent of the lifted
/// matrices.
fn law_response(
    ctx: &Context,
    law: impl Fn(Vec<Joint3>) -> Box<dyn Controller>,
    data: &Dataset,
    u: &[Joint3],
    v: &DVector<f64>,
    pass: usize,
    h: &[f64],
) -> Vec<DVector<f64>> {
    let n = u.len();
    let next = |h: f64| {
        let learned = (0..n)
            .map(|i| u[i] - ctx.u_ff[i] + Joint3::from_fn(|j, _| h * v[j * n + i]))
            .collect();
        let mut c = law(learned);
        replay_pass(ctx, c.as_mut(), data, pass).unwrap();
        c.feedforward().to_vec()
    };
    let base = next(0.0);
    h.iter()
        .map(|&h| {
            let moved = next(h);
            DVector::from_fn(3 * n, |c, _| (moved[c % n][c / n] - base[c % n][c / n]) / h)
        })
        .collect()
}

/// Measured on cut A, each law at its own final feedforward (SINGULAR_STEPS = 200;
/// the same to 4 decimals with 50): the shipped ILC has ρ = 0.7706 but σ̄ = 3.0017. Its
/// top right singular vector lies on the bucket (98.7 % of its energy, largest at
/// t = 4.90 s), the left one too (largest at 5.36 s, spread over 5.0–5.7 s);
/// ‖M²‖ = 1.18, ‖M³‖ = 0.84; 81.7 % of the left vector's energy lies on the bucket's
/// valve stop (4.91–8.00 s), where the readings do not move under it. The shipped DLC
/// has σ̄ = 0.2732 (boom, at the pass's end; 2.9 % at a stop). The oracle, each law's
/// own learning step from u* + h·v at h = 1e-5 and 1e-4 (ideal encoders, as T):
/// growth within 2.3e-8 / 3.6e-8 (ILC) and 6.6e-6 / 6.9e-5 (DLC) of σ̄, direction
/// within 3.1e-7 / 2.1e-7 and 1.3e-6 / 5.5e-6 of the left vector. Bounds 1e-3 and
/// 1e-4.
#[test]
fn the_shipped_ilc_converges_but_not_monotonically_and_the_dlc_monotonically() {
    let ctx = Context::builtin().unwrap();
    let data = &paper_cuts()[0];
    let dt = ctx.reference.joints.dt;
    let pass = data.passes.len() + 4;
    let mut cfg = ctx.cfg.clone();
    cfg.sensors.resolution = 0.0;
    cfg.sensors.noise_std = 0.0;
    let ideal = ctx.rebuilt(cfg, ctx.controllers.clone()).unwrap();
    let (r, fb) = (&ideal.reference.joints, &ideal.cfg.feedback);
    let ilc = |learned: Vec<Joint3>| -> Box<dyn Controller> {
        let c = IlcController::with_feedforward(r, ideal.u_ff.clone(), fb, &ideal.controllers.ilc);
        Box::new(c.unwrap().with_learned(&learned).unwrap())
    };
    let dlc = |learned: Vec<Joint3>| -> Box<dyn Controller> {
        let c = DlcController::with_feedforward(
            r,
            ideal.u_ff.clone(),
            ideal.model.clone(),
            fb,
            &ideal.controllers.dlc,
        );
        Box::new(c.unwrap().with_learned(&learned).unwrap())
    };
    let mut sigma = Vec::new();
    for kind in [ControllerKind::Ilc, ControllerKind::Dlc] {
        let mut law = kind.build(&ctx).unwrap();
        replay_controller(&ctx, kind.name(), law.as_mut(), data, 4).unwrap();
        let u = law.feedforward().to_vec();
        let lifted = lifted_loop(&ctx, data, &u, pass, LIFT_EPS).unwrap();
        let m = match kind {
            ControllerKind::Ilc => ctx.controllers.ilc.pass_matrix(&ctx, &lifted, dt),
            _ => ctx.controllers.dlc.pass_matrix(&ctx, &lifted, dt),
        }
        .unwrap();
        let top = largest_singular_triplet(&m, SINGULAR_STEPS);
        let at_stop = lifted.zero_columns();
        let growth = PassMatrixGrowth::of(&m, dt, &at_stop);
        println!("{}: {growth:?}", kind.name());
        assert_eq!(growth.max_singular_value, top.value);
        // 98.7 % (ILC) and 98.1 % (DLC) of the top right vector's energy on one joint.
        let joint = if kind == ControllerKind::Ilc {
            "bucket"
        } else {
            "boom"
        };
        assert_eq!(growth.most_amplified_joint, joint);
        if kind == ControllerKind::Ilc {
            // What the ILC's deviation grows into lies mostly on the bucket's stop
            // (4.91–8.00 s), and the plant does not feel that part: the readings under
            // u* + h·(that part) equal those under u* (ideal encoders).
            assert!(growth.amplified_share_at_stop > 0.5, "{growth:?}");
            let n = u.len();
            let readings = |h: f64| {
                let v: Vec<Joint3> = (0..n)
                    .map(|i| {
                        u[i] + Joint3::from_fn(|j, _| {
                            let c = j * n + i;
                            if at_stop[c] {
                                h * top.left[c]
                            } else {
                                0.0
                            }
                        })
                    })
                    .collect();
                let mut c = CtController::with_feedforward(r, v, fb).unwrap();
                replay_pass(&ideal, &mut c, data, pass).unwrap().q_meas
            };
            let (q0, q1) = (readings(0.0), readings(1e-4));
            let moved = q0
                .iter()
                .zip(&q1)
                .map(|(a, b)| (a - b).amax())
                .fold(0.0, f64::max);
            // Measured: 0 (the clamp at ±1 absorbs it to the last bit).
            println!("readings moved by {moved:e} rad under 1e-4 of the stop part");
            assert_eq!(moved, 0.0);
        }
        let hs = [1e-5, 1e-4];
        let responses = match kind {
            ControllerKind::Ilc => law_response(&ideal, ilc, data, &u, &top.right, pass, &hs),
            _ => law_response(&ideal, dlc, data, &u, &top.right, pass, &hs),
        };
        for (h, d) in hs.iter().zip(&responses) {
            let growth = d.norm();
            let off = (d / growth - &top.left).norm();
            println!(
                "{}: sigma {:.4}, the law's growth at h = {h:e}: {growth:.4} ({:.2e} relative), direction off by {off:.2e}",
                kind.name(),
                top.value,
                (growth - top.value).abs() / top.value
            );
            assert!(
                (growth - top.value).abs() < 1e-3 * top.value,
                "{growth} vs {}",
                top.value
            );
            assert!(off < 1e-4, "{off}");
        }
        sigma.push(top.value);
    }
    assert!(sigma[0] > 1.0, "the shipped ILC is monotone: {sigma:?}");
    assert!(sigma[1] < 1.0, "the shipped DLC is not monotone: {sigma:?}");
}
