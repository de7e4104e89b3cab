//! The README's live-trial and trench figures, as values (issue 14), on the shipped
//! machine and settings (`iterdig live`, `iterdig trench` with their defaults). Each
//! bound is set from the figure's spread, measured with the release binary by changing
//! one thing at a time:
//!
//! * encoder noise streams: `sensors.seed` = 1..=8 of configs/pc05.toml (shipped: 1),
//!   the sites kept (live seed 9, trench seed 5);
//! * step size: `simulation.substeps` 3 (shipped), 6 and 12;
//! * sites: base seed 1..=12 (sites and noise together).
//!
//! (commands: `iterdig live --json --config F`, `iterdig trench --json --config F` with
//! F a copy of configs/pc05.toml with that one key changed, and `--seed N`.)

use iterdig_control::ControllerKind::{Dlc, Vso};
use iterdig_experiments::live::live_trials;
use iterdig_experiments::setup::load_soil;
use iterdig_experiments::trench::{trench, TrenchSpec};
use iterdig_experiments::{Context, NoProgress};

const CM: f64 = 100.0;

/// Live trials (README: "DLC 48.1 → 17.9 cm, VSO 43.0 → 5.8 cm after 8 passes, DLC
/// with a valve at ±1 on half the samples of every pass"): 7 sites, 8 passes, seed 9.
///
/// Measured spread (mean over the 7 sites, cm; encoder streams 1–8 | 6 substeps, stream
/// 1 | 12 substeps), since the avalanche runs to convergence and the settings were
/// retuned (VSO m = d·0.02, pole 40 rad/s):
///
/// | figure | shipped | streams 1–8 | h/2 | h/4 |
/// |---|---|---|---|---|
/// | DLC pass 1 | 48.10 | 48.10–48.28 (sd 0.07) | 48.84 | 48.74 |
/// | DLC pass 8 | 17.91 | 17.91–21.75 (sd 1.21) | 27.28 | 28.22 |
/// | VSO pass 1 | 43.01 | 42.23–43.04 (sd 0.33) | 42.98 | 42.90 |
/// | VSO pass 8 | 5.81 | 5.43–6.62 (sd 0.34) | 5.86 | 5.09 |
/// | DLC clamped, mean of passes | 0.535 | 0.535–0.543 (sd 0.0027) | 0.551 | 0.550 |
/// | DLC clamped, per pass | 0.447–0.592 | 0.447–0.599 | 0.492–0.599 | 0.490–0.601 |
///
/// The bounds are 4 sd of the encoder-noise spread around the shipped value (the shipped
/// stream is the lowest of the eight for DLC's pass 8): a change that moves a figure by
/// more than the noise does fails. Every pass's clamped share in 0.40–0.64 (measured
/// 0.447–0.599; the shipped stream's pass 8 is the lowest). The claim itself, the VSO
/// far ahead of DLC after 8 passes, holds on every stream (gap 12.1–16.3 cm, sd 1.27),
/// bound 10 cm; at h/2 and h/4 it is 21.4 and 23.1 cm, over site seeds 1–4 13.6–17.4 cm.
/// The step size moves DLC's pass 8 by +9.4 cm (h/2) and +10.3 cm (h/4), 8 sd of the
/// noise, and its pass 1 by +0.7 cm: those figures hold at the shipped 3 substeps only
/// (docs/testing.md). Site seeds 1–4: DLC 46.7–47.8 → 19.9–24.0 cm, VSO 41.2–41.7 →
/// 5.7–6.6 cm, clamped mean 0.573–0.590.
#[test]
fn live_trial_figures() {
    let ctx = Context::builtin().unwrap();
    let soil = load_soil("sandy-clay-loam").unwrap();
    let r = live_trials(&ctx, &[Dlc, Vso], &soil, 7, 8, 9, &NoProgress).unwrap();
    let (dlc, vso) = (&r.controllers[0], &r.controllers[1]);
    assert_eq!(
        (dlc.controller.as_str(), vso.controller.as_str()),
        ("dlc", "vso")
    );
    let near = |what: &str, got: f64, want: f64, tol: f64| {
        println!("{what}: {got:.3} (README {want}, bound ±{tol})");
        assert!(
            (got - want).abs() <= tol,
            "{what}: {got} not within {tol} of {want}"
        );
    };
    near("DLC pass 1, cm", dlc.mean_rms_m[0] * CM, 48.1, 0.3);
    near("DLC pass 8, cm", dlc.mean_rms_m[7] * CM, 17.91, 4.9);
    near("VSO pass 1, cm", vso.mean_rms_m[0] * CM, 43.0, 1.4);
    near("VSO pass 8, cm", vso.mean_rms_m[7] * CM, 5.81, 1.4);
    let c = &dlc.clamped_fraction;
    near(
        "DLC clamped fraction, mean of passes",
        c.iter().sum::<f64>() / c.len() as f64,
        0.535,
        0.011,
    );
    for (p, f) in c.iter().enumerate() {
        assert!((0.40..=0.64).contains(f), "DLC pass {}: clamped {f}", p + 1);
    }
    let gap = (dlc.mean_rms_m[7] - vso.mean_rms_m[7]) * CM;
    assert!(gap > 10.0, "VSO ahead of DLC after 8 passes by {gap} cm");
}

/// Live trials at a target depth the arm can cut (README: "at a target depth of
/// 0.2–0.3 m DLC ends ahead, 1.1–1.6 cm against 2.6–2.9 cm"; docs/benchmark.md §6,
/// `path.depth` of the machine file changed, the same 7 sites, 8 passes). Measured at
/// pass 8 (cm; encoder streams 1–8, since the converged avalanche and the retuned VSO):
///
/// | depth | DLC | VSO | VSO − DLC |
/// |---|---|---|---|
/// | 0.20 m | 1.039–1.111 (sd 0.026) | 2.626–3.018 (sd 0.153) | 1.58–1.93 |
/// | 0.30 m | 1.545–1.596 (sd 0.015) | 2.291–2.646 (sd 0.128) | 0.70–1.08 |
///
/// Bounds 5 sd around the shipped stream's value; DLC ahead by > 0.3 cm (the smallest
/// gap measured is 0.70 cm, at 0.30 m; before the regeneration it was 2.26–2.78 cm and
/// the bound 1.5 cm). The step size (stream 1; 6 and 12 substeps instead of 3, i.e. h/2
/// and h/4; measured 2026-12-22 with `iterdig live --config`):
///
/// | depth | DLC h, h/2, h/4 | VSO h, h/2, h/4 | VSO − DLC |
/// |---|---|---|---|
/// | 0.20 m | 1.077, 1.054, 1.061 | 2.885, 2.897, 2.853 | 1.79–1.84 |
/// | 0.30 m | 1.562, 1.566, 1.662 | 2.569, 2.411, 2.594 | 0.85–1.01 |
///
/// Every figure stays inside its bound except DLC at 0.30 m and h/4, 0.100 cm off
/// (6.7 sd of the stream spread): that figure holds at the shipped 3 substeps only, as
/// the live trial's pass 8 above. The bound is not widened for it; "DLC ahead" holds at
/// every step (smallest gap 0.85 cm).
#[test]
fn live_trial_figures_at_a_cuttable_depth() {
    let base = Context::builtin().unwrap();
    let soil = load_soil("sandy-clay-loam").unwrap();
    for (depth, dlc_cm, vso_cm) in [
        (0.20, (1.077, 0.13), (2.885, 0.77)),
        (0.30, (1.562, 0.08), (2.569, 0.64)),
    ] {
        let mut cfg = base.cfg.clone();
        cfg.path.depth = depth;
        let ctx = base.rebuilt(cfg, base.controllers.clone()).unwrap();
        let r = live_trials(&ctx, &[Dlc, Vso], &soil, 7, 8, 9, &NoProgress).unwrap();
        let (d, v) = (
            r.controllers[0].mean_rms_m[7] * CM,
            r.controllers[1].mean_rms_m[7] * CM,
        );
        println!("depth {depth} m, pass 8: DLC {d:.3} cm, VSO {v:.3} cm");
        assert!(
            (d - dlc_cm.0).abs() <= dlc_cm.1,
            "depth {depth}: DLC {d} cm"
        );
        assert!(
            (v - vso_cm.0).abs() <= vso_cm.1,
            "depth {depth}: VSO {v} cm"
        );
        assert!(v - d > 0.3, "depth {depth}: DLC ahead by {} cm", v - d);
    }
}

/// The DLC trench (README: "7 cuts, 58 passes, final profile RMS 7.8 cm, max 9.7 cm
/// above"), 4 m × 0.8 m, seed 5.
///
/// Measured spread (since the avalanche runs to convergence and loose soil slumps to
/// the angle of repose at the end of every pass; before, the profile RMS was 7.2–45.5 cm
/// over the same streams):
///
/// | figure | shipped | streams 1–8 | h/2 (streams 1–3) | h/4 | seeds 1–12 |
/// |---|---|---|---|---|---|
/// | cuts | 7 | 7 | 7 | 7 | 7 |
/// | passes in all | 58 | 57–63 | 59–63 | 59 | 57–63 |
/// | final profile RMS, cm | 7.80 | 7.55–7.80 | 7.98–7.99 | 7.78 | 7.54–8.03 |
/// | max above the desired floor, cm | 9.7 | 9.7–17.2 | 21.5–22.6 | 20.1 | 3.3–12.6 |
///
/// Bounds: 7 cuts exactly; passes 55–65 (57–63 measured on every stream, step and
/// site, ± 2 as before); profile RMS 7.8 ± 0.5 cm (every stream, step and site measured
/// lies within 7.54–8.03 cm); max above ≤ 30 cm (largest measured 22.6 cm, at h/2; the max is a
/// single cell and moves with the step). The profile also stays below 0.8 of the
/// untouched ground's RMS (printed).
#[test]
fn trench_figures_that_hold() {
    let ctx = Context::builtin().unwrap();
    let soil = load_soil("sandy-clay-loam").unwrap();
    let r = trench(&ctx, Dlc, &soil, &TrenchSpec::default(), 5).unwrap();
    let total: usize = r.passes.iter().sum();
    println!(
        "{} cuts, {total} passes, final RMS {:.2} cm, max above {:.1} cm",
        r.passes.len(),
        r.final_profile_rms_m * CM,
        r.final_profile_max_above_m * CM
    );
    assert_eq!(r.passes.len(), 7);
    assert!((55..=65).contains(&total), "{total} passes");
    assert!(
        (r.final_profile_rms_m * CM - 7.8).abs() <= 0.5,
        "{}",
        r.final_profile_rms_m
    );
    assert!(
        r.final_profile_max_above_m <= 0.30,
        "{}",
        r.final_profile_max_above_m
    );
    // The untouched ground's RMS against the same desired profile over [0, L].
    let spec = TrenchSpec::default();
    let ground: Vec<f64> = r
        .desired
        .iter()
        .filter(|(x, _)| (0.0..=spec.length).contains(x))
        .map(|(_, d)| ctx.cfg.path.ground_z - d)
        .collect();
    let untouched = (ground.iter().map(|e| e * e).sum::<f64>() / ground.len() as f64).sqrt();
    println!("untouched ground: RMS {untouched:.3} m");
    assert!(r.final_profile_rms_m < 0.8 * untouched, "{untouched}");
}

/// The README's 7.8 cm: the profile RMS does not depend on which encoder noise stream
/// the trench draws. Streams 1–4 give 7.80, 7.63, 7.74, 7.60 cm (7.55–7.80 over 1–8;
/// before the converged avalanche 7.2, 9.4, 28.5, 40.4 cm); bound: a range of 0.5 cm
/// over streams 1–4 (measured 0.20 cm; 0.49 cm over streams, steps and sites).
#[test]
fn the_trench_profile_figure_is_reproducible() {
    let base = Context::builtin().unwrap();
    let soil = load_soil("sandy-clay-loam").unwrap();
    let rms: Vec<f64> = (1..=4)
        .map(|s| {
            let mut cfg = base.cfg.clone();
            cfg.sensors.seed = s;
            let ctx = base.rebuilt(cfg, base.controllers.clone()).unwrap();
            trench(&ctx, Dlc, &soil, &TrenchSpec::default(), 5)
                .unwrap()
                .final_profile_rms_m
        })
        .collect();
    println!("final profile RMS over streams 1–4: {rms:?}");
    let (lo, hi) = rms
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    assert!(hi - lo <= 0.005, "{lo}–{hi} m over four encoder streams");
}
