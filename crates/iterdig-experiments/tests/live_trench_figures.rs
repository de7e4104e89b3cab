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
/// with a valve at ±1 on half the samples of every pass"; on the 2026-12-22 physics,
/// the avalanche's projection step, the shipped stream gives 48.1 → 19.3 and
/// 43.0 → 5.1 cm): 7 sites, 8 passes, seed 9.
///
/// Measured spread (mean over the 7 sites, cm; encoder streams 1–8 | 6 substeps, stream
/// 1 | 12 substeps), re-measured 2026-12-22 with the release binary of eecb5f8:
///
/// | figure | shipped | streams 1–8 | h/2 | h/4 |
/// |---|---|---|---|---|
/// | DLC pass 1 | 48.10 | 48.10–48.28 (sd 0.068) | 48.84 | 48.74 |
/// | DLC pass 8 | 19.33 | 19.10–22.17 (sd 1.06) | 27.48 | 27.73 |
/// | VSO pass 1 | 43.01 | 42.23–43.04 (sd 0.33) | 42.98 | 42.90 |
/// | VSO pass 8 | 5.11 | 5.11–7.10 (sd 0.62) | 5.68 | 5.42 |
/// | DLC clamped, mean of passes | 0.535 | 0.535–0.544 (sd 0.0026) | 0.550 | 0.550 |
/// | DLC clamped, per pass | 0.445–0.593 | 0.445–0.598 | 0.492–0.600 | 0.490–0.601 |
///
/// (On the physics before, the shipped values were 48.10, 17.91, 43.01, 5.81 and
/// 0.535, DLC pass 8's sd 1.21 and VSO pass 8's 0.34.) The bounds are 4 sd of the
/// encoder-noise spread around the shipped value, reset by that rule on the new spread:
/// DLC pass 8 ±4.3 cm (was ±4.9), VSO pass 8 ±2.5 cm (was ±1.4: its spread grew to
/// sd 0.62, and the shipped stream is now the lowest of the eight); the others keep
/// theirs (±0.3, ±1.4, ±0.011). A change that moves a figure by more than the noise
/// fails. Every pass's clamped share in 0.40–0.64 (measured 0.445–0.601 over streams
/// and steps; the shipped stream's pass 8 is the lowest). The claim itself, the VSO far
/// ahead of DLC after 8 passes, holds on every stream (gap 12.9–16.1 cm, sd 0.94),
/// bound 10 cm; at h/2 and h/4 it is 21.8 and 22.3 cm, over site seeds 1–4 14.7–17.4 cm.
/// The step size moves DLC's pass 8 by +8.1 cm (h/2) and +8.4 cm (h/4), 8 sd of the
/// noise, and its pass 1 by +0.7 cm: those figures hold at the shipped 3 substeps only
/// (docs/testing.md). Site seeds 1–4: DLC 46.7–47.8 → 21.1–23.5 cm, VSO 41.2–41.7 →
/// 5.8–6.5 cm, clamped mean 0.584–0.590.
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
    near("DLC pass 8, cm", dlc.mean_rms_m[7] * CM, 19.33, 4.3);
    near("VSO pass 1, cm", vso.mean_rms_m[0] * CM, 43.0, 1.4);
    near("VSO pass 8, cm", vso.mean_rms_m[7] * CM, 5.11, 2.5);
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
/// pass 8 (cm; encoder streams 1–8, re-measured 2026-12-22 on the avalanche's
/// projection step with the release binary of eecb5f8):
///
/// | depth | DLC | VSO | VSO − DLC |
/// |---|---|---|---|
/// | 0.20 m | 1.035–1.111 (sd 0.029) | 2.620–3.054 (sd 0.163) | 1.58–1.95 |
/// | 0.30 m | 1.534–1.592 (sd 0.017) | 2.355–2.671 (sd 0.108) | 0.76–1.11 |
///
/// Bounds 5 sd around the shipped stream's value (1.062 and 2.901 cm at 0.20 m, 1.565
/// and 2.498 cm at 0.30 m), reset by that rule on the new spread: 0.15, 0.82, 0.09 and
/// 0.55 cm (were 0.13, 0.77, 0.08 and 0.64 around 1.077, 2.885, 1.562, 2.569, measured
/// before the projection step: sd 0.026, 0.153, 0.015, 0.128). DLC ahead by > 0.3 cm
/// (the smallest gap measured is 0.76 cm, at 0.30 m). The step size (stream 1; 6 and 12
/// substeps instead of 3, i.e. h/2 and h/4; `iterdig live --config`):
///
/// | depth | DLC h, h/2, h/4 | VSO h, h/2, h/4 | VSO − DLC |
/// |---|---|---|---|
/// | 0.20 m | 1.062, 1.056, 1.081 | 2.901, 2.950, 2.803 | 1.72–1.89 |
/// | 0.30 m | 1.565, 1.588, 1.646 | 2.498, 2.418, 2.568 | 0.83–0.93 |
///
/// Every figure stays inside its bound; the closest is DLC at 0.30 m and h/4, 0.081 cm
/// off (4.9 sd of the stream spread, the bound 0.09 cm). "DLC ahead" holds at every
/// step (smallest gap 0.83 cm).
#[test]
fn live_trial_figures_at_a_cuttable_depth() {
    let base = Context::builtin().unwrap();
    let soil = load_soil("sandy-clay-loam").unwrap();
    for (depth, dlc_cm, vso_cm) in [
        (0.20, (1.062, 0.15), (2.901, 0.82)),
        (0.30, (1.565, 0.09), (2.498, 0.55)),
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
/// above"; on the 2026-12-22 physics, the avalanche's projection step: 7 cuts, 57
/// passes, 7.73 cm, 8.5 cm above), 4 m × 0.8 m, seed 5.
///
/// Measured spread (re-measured 2026-12-22 with the release binary of eecb5f8; before
/// the projection step the shipped run gave 58 passes, 7.80 cm and 9.7 cm, and before
/// the converged avalanche the profile RMS was 7.2–45.5 cm over the same streams):
///
/// | figure | shipped | streams 1–8 | h/2 (streams 1–3) | h/4 | seeds 1–12 |
/// |---|---|---|---|---|---|
/// | cuts | 7 | 7 | 7 | 7 | 7 |
/// | passes in all | 57 | 57–64 | 62–65 | 59 | 56–64 |
/// | final profile RMS, cm | 7.73 | 7.54–7.73 (sd 0.057) | 7.96–8.13 | 7.88 | 7.44–8.03 |
/// | max above the desired floor, cm | 8.5 | 8.5–13.7 | 21.3–22.3 | 21.3 | 1.9–14.4 |
///
/// Bounds: 7 cuts exactly; passes 54–67 (56–65 measured on every stream, step and
/// site, ± 2 as before: reset by that rule from 55–65, which the measured 56–65 no
/// longer leaves 2 passes inside); profile RMS 7.73 ± 0.5 cm (every stream, step and
/// site measured lies within 7.44–8.13 cm); max above ≤ 30 cm (largest measured
/// 22.3 cm, at h/2; the max is a single cell and moves with the step). The profile also
/// stays below 0.8 of the untouched ground's RMS (printed).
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
    assert!((54..=67).contains(&total), "{total} passes");
    assert!(
        (r.final_profile_rms_m * CM - 7.73).abs() <= 0.5,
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

/// The README's profile RMS (7.8 cm; 7.73 cm on the 2026-12-22 physics): it does not
/// depend on which encoder noise stream the trench draws. Streams 1–4 give 7.73, 7.61,
/// 7.59, 7.59 cm (7.54–7.73 over 1–8; before the projection step 7.80, 7.63, 7.74,
/// 7.60; before the converged avalanche 7.2, 9.4, 28.5, 40.4 cm); bound: a range of
/// 0.5 cm over streams 1–4 (measured 0.14 cm; 0.69 cm over streams, steps and sites).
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
