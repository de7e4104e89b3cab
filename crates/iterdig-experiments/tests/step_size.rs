//! Convergence of digging in the integrator step. In free air the plant converges
//! (docs/model.md §8, test 11: 3 against 6 substeps 3.8e-3 mm). In soil it does not at
//! the shipped step: the soil force is evaluated at the start of each RK4 substep and
//! held over its four stages (`iterdig_sim::pass::env_substep`), a zero-order hold of a
//! stiff, position-dependent force, first order in h.
//!
//! Measured on 2026-12-22 (main at 03105c6, release): `ct` digging the site of paper
//! cut A (sandy-clay-loam, seed 101), RMS of pass 8 over encoder streams
//! `sensors.seed` = 1..=8:
//!
//! | soil force | 3 substeps (shipped) | 12 substeps |
//! |---|---|---|
//! | held over the substep (shipped) | 18.90–20.95 cm | 26.59–29.08 cm |
//! | evaluated at every RK4 stage (a trial patch, not landed) | 26.89–28.71 cm | 26.80–29.80 cm |
//!
//! With the held force the shipped step digs 7–8 cm further by pass 8 than the fine
//! step; the fine-step result is reached at 3 substeps once the force is evaluated at
//! every stage, so the hold is the cause. The same holds for the live trials (DLC,
//! mean over 7 sites, pass 8): held 18.7 / 27.8 / 28.1 / 29.8 cm at 3 / 6 / 12 / 24
//! substeps, per stage 27.9 / 28.8 / 30.3 / 29.9 cm; the VSO 5.2–6.8 cm either way.
//! The clay cuts (C, D) do not move (site 303: every pass within 0.1 cm).
//!
//! The fix moves `data/paper` A and B, Table I, the live trials, the trench and Fig. 1:
//! a regeneration, left for a session that starts with it (docs/testing.md). A trial of
//! it (an `rk4_step_with` whose stages 2–4 take the soil force at their own state, on
//! main at 18ad703, not landed) measured:
//! - pass 8 above, mean over streams 1–8: 28.04 / 28.37 / 28.70 / 29.00 cm at 3 / 6 /
//!   12 / 24 substeps (sd 0.45 / 0.94 / 1.12 / 0.24), so 3 substeps are within 1 cm of
//!   24;
//! - the paper cuts regenerated: baseline at pass 8, A 19.9 → 27.5 cm, B 19.3 → 27.7 cm;
//!   C and D as before;
//! - `iterdig tune` then moves the ILC's D gain 0.8 → 1.6 (a fixed point), and Table I
//!   becomes A: VSO 10 / 15.2 cm, DLC 8 / −2 / 11.8 cm, ILC 7 / −3 / 14.1 cm;
//!   B: VSO 9 / 15.3, DLC 8 / −1 / 12.1, ILC 7 / −2 / 13.5; C, D: DLC on pass 6 as now,
//!   and the ILC never reaches the VSO minimum (1.5, 1.6 cm);
//! - CPU per sandy-clay-loam sweep site +9–10 % (20 sites: 4.07–4.17 → 4.50–4.51 s).

use iterdig_control::ControllerKind::Ct;
use iterdig_experiments::field::run_field;
use iterdig_experiments::setup::load_soil;
use iterdig_experiments::Context;

/// RMS (m) of pass 8 of `ct` on cut A's site at `substeps`, encoder stream `stream`.
fn pass_8(base: &Context, substeps: usize, stream: u64) -> f64 {
    let mut cfg = base.cfg.clone();
    cfg.simulation.substeps = substeps;
    cfg.sensors.seed = stream;
    let ctx = base.rebuilt(cfg, base.controllers.clone()).unwrap();
    let soil = load_soil("sandy-clay-loam").unwrap();
    run_field(&ctx, Ct, &soil, 101, 8).unwrap().rms_m[7]
}

/// The mean of pass 8 over encoder streams 1–8 at the shipped 3 substeps within 1.5 cm
/// of its mean at 12. The per-stream figures are chaotic (sd over the streams 0.67 cm
/// held at 3 substeps, 1.04 cm at 12; per stage 0.54 and 0.97 cm), so the means are
/// compared: the standard error of their difference is 0.44 cm held and 0.39 cm per
/// stage, and 1.5 cm is about 4 of them. Measured: held 20.20 against 28.02 cm
/// (7.8 cm apart, fails), per stage 27.70 against 28.98 cm (1.28 cm, passes).
#[test]
#[ignore = "numbers: ct's pass 8 on cut A's site, mean over encoder streams 1–8, is 20.20 cm \
            at the shipped 3 substeps against 28.02 cm at 12 (18.90–20.95 against 26.59–29.08 \
            cm): the soil force held over each RK4 substep is not converged in the step; \
            evaluated at every stage it gives 27.70 against 28.98 cm (not landed: a \
            regeneration)"]
fn a_field_pass_in_soil_converges_in_the_step() {
    let base = Context::builtin().unwrap();
    let mean = |substeps: usize| {
        let v: Vec<f64> = (1..=8).map(|s| pass_8(&base, substeps, s)).collect();
        println!(
            "{substeps} substeps, pass 8 over streams 1–8 (cm): {:.2?}",
            v.iter().map(|x| x * 100.0).collect::<Vec<_>>()
        );
        v.iter().sum::<f64>() / v.len() as f64
    };
    let (coarse, fine) = (mean(3), mean(12));
    assert!(
        (coarse - fine).abs() <= 0.015,
        "pass 8: {:.2} cm at 3 substeps against {:.2} cm at 12",
        coarse * 100.0,
        fine * 100.0
    );
}
