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
use iterdig_control::{ControllerKind, DlcSettings, IlcSettings};
use iterdig_experiments::lifted::learning_convergence;
use iterdig_experiments::replay::replay;
use iterdig_experiments::sweep::perturb_machine_toml;
use iterdig_experiments::Context;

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
    let rho = &r.spectral_radius;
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
    let rho = &r.spectral_radius;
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
    println!("DLC rho with F's valve gain x 0.8: {:?}", r.spectral_radius);
    assert!(r.spectral_radius[0] > rho[0] && r.spectral_radius[0] < 0.5);
}
