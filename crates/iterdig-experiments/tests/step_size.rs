//! Convergence of digging in the integrator step. In free air the plant converges
//! (docs/model.md §8, test 11: 3 against 6 substeps 3.8e-3 mm). In soil it did not at
//! the shipped step while the soil force was evaluated at the start of each RK4 substep
//! and held over its four stages, a zero-order hold of a stiff, position-dependent
//! force, first order in h. Since 2026-12-22 every stage takes the force at its own
//! state (`iterdig_sim::plant::rk4_step_with`, called by
//! `iterdig_sim::pass::env_substep`).
//!
//! Measured (release): `ct` digging the site of paper cut A (sandy-clay-loam, seed 101),
//! RMS of pass 8, mean over encoder streams `sensors.seed` = 1..=8 (sd):
//!
//! | soil force | 3 substeps (shipped) | 6 | 12 | 24 |
//! |---|---|---|---|---|
//! | held over the substep (before) | 20.20 (0.67) cm | — | 28.02 (1.04) cm | — |
//! | at every RK4 stage (now) | 28.04 (0.45) cm | 28.37 (0.94) | 28.70 (1.12) | 29.00 (0.24) |
//!
//! With the held force the shipped step dug 7–8 cm further by pass 8 than the fine
//! step; with the force at every stage 3 substeps are within 1 cm of 24. The live trials
//! showed the same (DLC, mean over 7 sites, pass 8): held 18.7 / 27.8 / 28.1 / 29.8 cm
//! at 3 / 6 / 12 / 24 substeps, per stage (a trial build) 27.9 / 28.8 / 30.3 / 29.9 cm;
//! the VSO 5.2–6.8 cm either way. The clay cuts (C, D) do not move (site 303: every
//! pass within 0.1 cm). The change regenerated `data/paper` (baseline at pass 8: A
//! 19.9 → 27.5 cm, B 19.3 → 27.7 cm), and `iterdig tune` moved the ILC's D gain
//! 0.8 → 1.6; CPU per sandy-clay-loam sweep site +9–10 %.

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
/// held at 3 substeps, 1.04 cm at 12; per stage 0.45 and 1.12 cm), so the means are
/// compared: the standard error of their difference is 0.44 cm held and 0.43 cm per
/// stage, and 1.5 cm is about 4 of them. Measured: per stage 28.04 against 28.70 cm
/// (0.66 cm); the held force of before, 20.20 against 28.02 cm (7.8 cm), fails it.
#[test]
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
