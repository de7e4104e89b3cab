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
/// with a valve at ±1 on half the samples of every pass"; on the 2026-12-22 physics
/// of f6cb4d3, rocks captured from the near side only, the shipped stream gives
/// 48.16 → 18.69 and 43.05 → 5.23 cm): 7 sites, 8 passes, seed 9.
///
/// Measured spread (mean over the 7 sites, cm; encoder streams 1–8 | 6 substeps, stream
/// 1 | 12 substeps), re-measured 2026-12-22 with the release binary of f6cb4d3:
///
/// | figure | shipped | streams 1–8 | h/2 | h/4 |
/// |---|---|---|---|---|
/// | DLC pass 1 | 48.16 | 48.10–48.31 (sd 0.069) | 48.80 | 48.67 |
/// | DLC pass 8 | 18.69 | 18.69–22.69 (sd 1.27) | 27.77 | 28.07 |
/// | VSO pass 1 | 43.05 | 42.26–43.10 (sd 0.34) | 42.96 | 42.89 |
/// | VSO pass 8 | 5.23 | 5.23–7.30 (sd 0.61) | 6.30 | 6.25 |
/// | DLC clamped, mean of passes | 0.541 | 0.540–0.544 (sd 0.0011) | 0.551 | 0.551 |
/// | DLC clamped, per pass | 0.492–0.591 | 0.487–0.603 | 0.492–0.599 | 0.491–0.602 |
///
/// (On the avalanche's projection step before it, eecb5f8, the shipped values were
/// 48.10, 19.33, 43.01, 5.11 and 0.535, with sd 0.068, 1.06, 0.33, 0.62 and 0.0026.)
/// The bounds are 4 sd of the encoder-noise spread around the shipped value, reset by
/// that rule on the new spread: DLC pass 1 ±0.3 cm (4 sd 0.28), DLC pass 8 ±5.1 cm
/// (5.09; was ±4.3), VSO pass 1 ±1.4 cm (1.35), VSO pass 8 ±2.5 cm (2.43), clamped mean
/// ±0.005 (0.0044; was ±0.011). The shipped stream is the lowest of the eight for DLC's
/// and VSO's pass 8. A change that moves a figure by more than the noise fails. Every
/// pass's clamped share in 0.40–0.64 (measured 0.487–0.603 over streams and steps; the
/// shipped stream's pass 1 is its lowest). The claim itself, the VSO far ahead of DLC
/// after 8 passes, holds on every stream (gap 13.5–16.4 cm, sd 1.15; the shipped stream
/// the smallest), bound 10 cm; at h/2 and h/4 it is 21.5 and 21.8 cm, over site seeds
/// 1–4 13.5–15.4 cm. The step size moves DLC's pass 8 by +9.1 cm (h/2) and +9.4 cm
/// (h/4), 7 sd of the noise, its pass 1 by +0.6 / +0.5 cm and the clamped mean by
/// +0.010 (9 sd): those figures hold at the shipped 3 substeps only (docs/testing.md).
/// Site seeds 1–4: DLC 46.7–47.1 → 21.0–21.8 cm, VSO 41.2–41.5 → 6.4–7.7 cm, clamped
/// mean 0.580–0.584 (per pass 0.502–0.637).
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
        println!("{what}: {got:.3} (shipped {want}, bound ±{tol})");
        assert!(
            (got - want).abs() <= tol,
            "{what}: {got} not within {tol} of {want}"
        );
    };
    near("DLC pass 1, cm", dlc.mean_rms_m[0] * CM, 48.16, 0.3);
    near("DLC pass 8, cm", dlc.mean_rms_m[7] * CM, 18.69, 5.1);
    near("VSO pass 1, cm", vso.mean_rms_m[0] * CM, 43.05, 1.4);
    near("VSO pass 8, cm", vso.mean_rms_m[7] * CM, 5.23, 2.5);
    let c = &dlc.clamped_fraction;
    near(
        "DLC clamped fraction, mean of passes",
        c.iter().sum::<f64>() / c.len() as f64,
        0.541,
        0.005,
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
/// pass 8 (cm; encoder streams 1–8, re-measured 2026-12-22 on f6cb4d3, rocks captured
/// from the near side only, with its release binary):
///
/// | depth | DLC | VSO | VSO − DLC |
/// |---|---|---|---|
/// | 0.20 m | 1.036–1.103 (sd 0.025) | 2.622–3.070 (sd 0.167) | 1.57–1.97 |
/// | 0.30 m | 1.523–1.592 (sd 0.022) | 2.386–2.652 (sd 0.103) | 0.79–1.13 |
///
/// Bounds 5 sd around the shipped stream's value (1.058 and 2.898 cm at 0.20 m, 1.578
/// and 2.487 cm at 0.30 m), reset by that rule on the new spread: 0.13, 0.84, 0.11 and
/// 0.52 cm (were 0.15, 0.82, 0.09 and 0.55 around 1.062, 2.901, 1.565, 2.498 on the
/// projection step before it, eecb5f8: sd 0.029, 0.163, 0.017, 0.108). DLC ahead by
/// more than 0.3 cm (the smallest gap measured is 0.75 cm, at 0.30 m and h/2). The step size
/// (stream 1; 6 and 12 substeps instead of 3, i.e. h/2 and h/4; `iterdig live --config`):
///
/// | depth | DLC h, h/2, h/4 | VSO h, h/2, h/4 | VSO − DLC |
/// |---|---|---|---|
/// | 0.20 m | 1.058, 1.042, 1.076 | 2.898, 2.955, 2.792 | 1.72–1.91 |
/// | 0.30 m | 1.578, 1.575, 1.652 | 2.487, 2.322, 2.520 | 0.75–0.91 |
///
/// Every figure stays inside its bound; the closest is DLC at 0.30 m and h/4, 0.074 cm
/// off (3.4 sd of the stream spread, the bound 0.11 cm). "DLC ahead" holds at every
/// step (smallest gap 0.75 cm).
#[test]
fn live_trial_figures_at_a_cuttable_depth() {
    let base = Context::builtin().unwrap();
    let soil = load_soil("sandy-clay-loam").unwrap();
    for (depth, dlc_cm, vso_cm) in [
        (0.20, (1.058, 0.13), (2.898, 0.84)),
        (0.30, (1.578, 0.11), (2.487, 0.52)),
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
/// above"; on the 2026-12-22 physics of f6cb4d3, rocks captured from the near side
/// only: 7 cuts, 60 passes, 7.71 cm, 7.1 cm above), 4 m × 0.8 m, seed 5.
///
/// Measured spread (re-measured 2026-12-22 with the release binary of f6cb4d3; on the
/// projection step before it, eecb5f8, the shipped run gave 57 passes, 7.73 cm and
/// 8.5 cm, before the projection step 58 passes, 7.80 cm and 9.7 cm, and before the
/// converged avalanche the profile RMS was 7.2–45.5 cm over the same streams):
///
/// | figure | shipped | streams 1–8 | h/2 (streams 1–3) | h/4 | seeds 1–12 |
/// |---|---|---|---|---|---|
/// | cuts | 7 | 7 | 7 | 7 | 7 |
/// | passes in all | 60 | 58–63 | 65–68 | 63 | 55–65 |
/// | final profile RMS, cm | 7.71 | 7.58–7.71 (sd 0.043) | 8.09–8.15 | 8.40 | 7.49–7.82 |
/// | max above the desired floor, cm | 7.1 | 7.1–15.2 | 23.9–27.2 | 30.8 | 4.6–14.4 |
///
/// Bounds: 7 cuts exactly; passes 53–70 (55–68 measured on every stream, step and
/// site, ± 2 as before: reset by that rule from 54–67, which the measured 55–68 no
/// longer leaves 2 passes inside); profile RMS 7.71 ± 0.5 cm (every stream, h/2 run
/// and site measured lies within 7.49–8.15 cm; h/4 gives 8.40 cm, 0.69 cm off: the
/// bound is not widened for it, the figure holds at the shipped 3 substeps and at h/2
/// only); max above ≤ 30 cm (largest measured on streams, h/2 and sites 27.2 cm, at
/// h/2; h/4 gives 30.8 cm, beyond the bound, which is not widened for it: the max is a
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
    assert!((53..=70).contains(&total), "{total} passes");
    assert!(
        (r.final_profile_rms_m * CM - 7.71).abs() <= 0.5,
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

/// The README's profile RMS (7.8 cm; 7.71 cm on the 2026-12-22 physics of f6cb4d3): it
/// does not depend on which encoder noise stream the trench draws. Streams 1–4 give
/// 7.71, 7.61, 7.60, 7.64 cm (7.58–7.71 over 1–8; on eecb5f8 7.73, 7.61, 7.59, 7.59;
/// before the projection step 7.80, 7.63, 7.74, 7.60; before the converged avalanche
/// 7.2, 9.4, 28.5, 40.4 cm); bound: a range of 0.5 cm over streams 1–4 (measured
/// 0.11 cm; 0.92 cm over streams, steps and sites, 7.49–8.40 cm).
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
