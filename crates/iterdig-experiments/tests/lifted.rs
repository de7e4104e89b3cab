//! The tuned ILC's cliff, predicted by linear theory and checked by the replay
//! (docs/control.md, "Where the ILC's gains stop converging"). Oracle: the nonlinear
//! replay of cut A at the same gains, independent of the lifted matrix.
//!
//! Measured (examples/ilc_lifted.rs), P = 2, 0.25 Hz: ρ(Q(I − L·T)) = 0.7706 at the
//! shipped D = 3.2, 0.8523 at 4.0, 1.1007 at 4.8 and 1.5976 at 6.4 (the boom's mode
//! crosses 1); the same to 4 decimals with ε / 10, within 0.0007 at encoder seeds 2
//! and 3, within 3.4e-5 at h/2 and h/4. The replay's mean RMS: 14.86, 15.86, 31.54 and
//! 106.55 cm (≤ 0.004 cm apart at h/2 and h/4).

mod common;

use common::paper_cuts;
use iterdig_control::{ControllerKind, IlcSettings};
use iterdig_experiments::lifted::ilc_convergence;
use iterdig_experiments::replay::replay;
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
    let r = ilc_convergence(&ctx, &paper_cuts()[0], 4, &settings).unwrap();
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
