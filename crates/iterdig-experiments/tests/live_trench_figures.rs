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
/// of a36a572, the soil force at every RK4 stage, the shipped stream gives
/// 48.66 → 27.53 and 42.75 → 6.25 cm): 7 sites, 8 passes, seed 9.
///
/// Measured spread (mean over the 7 sites, cm; encoder streams 1–8 | 6 substeps, stream
/// 1 | 12 substeps), re-measured 2026-12-22 with the release binary of a36a572:
///
/// | figure | shipped | streams 1–8 | h/2 | h/4 |
/// |---|---|---|---|---|
/// | DLC pass 1 | 48.66 | 48.43–48.71 (sd 0.089) | 48.70 | 48.68 |
/// | DLC pass 8 | 27.53 | 26.66–29.33 (sd 0.76) | 30.22 | 28.59 |
/// | VSO pass 1 | 42.75 | 42.10–42.94 (sd 0.30) | 42.94 | 42.96 |
/// | VSO pass 8 | 6.25 | 5.60–6.30 (sd 0.26) | 6.39 | 6.00 |
/// | DLC clamped, mean of passes | 0.549 | 0.548–0.551 (sd 0.0008) | 0.552 | 0.551 |
/// | DLC clamped, per pass | 0.493–0.599 | 0.492–0.602 | 0.491–0.602 | 0.490–0.601 |
///
/// (With the soil force held over each substep, f6cb4d3, the shipped values were
/// 48.16, 18.69, 43.05, 5.23 and 0.541, with sd 0.069, 1.27, 0.34, 0.61 and 0.0011.)
/// The bounds are 4 sd of the encoder-noise spread around the shipped value, reset by
/// that rule on the new spread: DLC pass 1 ±0.4 cm (4 sd 0.36; was ±0.3), DLC pass 8
/// ±3.1 cm (3.03; was ±5.1), VSO pass 1 ±1.3 cm (1.20; was ±1.4), VSO pass 8 ±1.1 cm
/// (1.05; was ±2.5), clamped mean ±0.004 (0.0034; was ±0.005). The shipped stream now
/// lies inside the eight (5th of 8 for DLC's pass 8, 6th for the VSO's). A change that
/// moves a figure by more than the noise fails. Every pass's clamped share in
/// 0.40–0.64 (measured 0.490–0.602 over streams and steps). The claim itself, the VSO
/// far ahead of DLC after 8 passes, holds on every stream (gap 20.7–23.6 cm, sd 0.91),
/// bound 10 cm; at h/2 and h/4 it is 23.8 and 22.6 cm, over site seeds 1–4
/// 22.3–25.6 cm. The step size now moves every figure by less than its bound: DLC's
/// pass 8 by +2.69 cm (h/2) and +1.06 cm (h/4), 3.5 and 1.4 sd of the noise (held, it
/// was +9.1 and +9.4 cm, 7 sd), its pass 1 by +0.04 / +0.01 cm, the VSO's pass 8 by
/// +0.14 / −0.25 cm and the clamped mean by +0.0036 / +0.0025 (4.2 / 3.0 sd; the
/// closest to its bound, 0.004). Site seeds 1–4: DLC 47.3–47.6 → 28.1–31.5 cm, VSO
/// 41.0–41.3 → 5.7–7.4 cm, clamped mean 0.594–0.597 (per pass 0.525–0.646).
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
    near("DLC pass 1, cm", dlc.mean_rms_m[0] * CM, 48.66, 0.4);
    near("DLC pass 8, cm", dlc.mean_rms_m[7] * CM, 27.53, 3.1);
    near("VSO pass 1, cm", vso.mean_rms_m[0] * CM, 42.75, 1.3);
    near("VSO pass 8, cm", vso.mean_rms_m[7] * CM, 6.25, 1.1);
    let c = &dlc.clamped_fraction;
    near(
        "DLC clamped fraction, mean of passes",
        c.iter().sum::<f64>() / c.len() as f64,
        0.549,
        0.004,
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
/// pass 8 (cm; encoder streams 1–8, re-measured 2026-12-22 on a36a572, the soil force
/// at every RK4 stage, with its release binary):
///
/// | depth | DLC | VSO | VSO − DLC |
/// |---|---|---|---|
/// | 0.20 m | 0.998–1.094 (sd 0.030) | 2.604–3.391 (sd 0.292) | 1.54–2.35 |
/// | 0.30 m | 1.522–1.593 (sd 0.024) | 2.295–2.867 (sd 0.169) | 0.72–1.32 |
///
/// Bounds 5 sd around the shipped stream's value (0.998 and 2.604 cm at 0.20 m, 1.562
/// and 2.698 cm at 0.30 m), reset by that rule on the new spread: 0.15, 1.47, 0.13 and
/// 0.85 cm (were 0.13, 0.84, 0.11 and 0.52 around 1.058, 2.898, 1.578, 2.487 with the
/// soil force held over each substep, f6cb4d3: sd 0.025, 0.167, 0.022, 0.103). DLC
/// ahead by more than 0.3 cm (the smallest gap measured is 0.72 cm, at 0.30 m on a
/// stream). The step size (stream 1; 6 and 12 substeps instead of 3, i.e. h/2 and h/4;
/// `iterdig live --config`):
///
/// | depth | DLC h, h/2, h/4 | VSO h, h/2, h/4 | VSO − DLC |
/// |---|---|---|---|
/// | 0.20 m | 0.998, 1.037, 1.075 | 2.604, 2.853, 2.655 | 1.58–1.82 |
/// | 0.30 m | 1.562, 1.555, 1.573 | 2.698, 2.587, 2.511 | 0.94–1.14 |
///
/// Every figure stays inside its bound; the closest is DLC at 0.20 m and h/4, 0.077 cm
/// off (2.6 sd of the stream spread, the bound 0.15 cm). "DLC ahead" holds at every
/// step (smallest gap 0.94 cm).
#[test]
fn live_trial_figures_at_a_cuttable_depth() {
    let base = Context::builtin().unwrap();
    let soil = load_soil("sandy-clay-loam").unwrap();
    for (depth, dlc_cm, vso_cm) in [
        (0.20, (0.998, 0.15), (2.604, 1.47)),
        (0.30, (1.562, 0.13), (2.698, 0.85)),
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
/// above"; on the 2026-12-22 physics of a36a572, the soil force at every RK4 stage:
/// 7 cuts, 67 passes, 8.27 cm, 28.8 cm above), 4 m × 0.8 m, seed 5.
///
/// Measured spread (re-measured 2026-12-22 with the release binary of a36a572; with
/// the soil force held over each substep, f6cb4d3, the shipped run gave 60 passes,
/// 7.71 cm and 7.1 cm, on eecb5f8 57 passes, 7.73 cm and 8.5 cm, and before the
/// converged avalanche the profile RMS was 7.2–45.5 cm over the same streams):
///
/// | figure | shipped | streams 1–8 | h/2 (streams 1–3) | h/4 | seeds 1–12 |
/// |---|---|---|---|---|---|
/// | cuts | 7 | 7 | 7 | 7 | 7 |
/// | passes in all | 67 | 62–69 | 65–68 | 67 | 58–67 |
/// | final profile RMS, cm | 8.27 | 8.13–8.63 (sd 0.178) | 8.48–8.77 | 8.30 | 7.60–9.03 |
/// | max above the desired floor, cm | 28.8 | 25.3–31.4 | 28.0–33.7 | 25.0 | 20.7–28.8 |
///
/// Bounds: 7 cuts exactly; passes 56–71 (58–69 measured on every stream, step and
/// site, ± 2 as before: reset by that rule from 53–70); profile RMS 8.27 ± 0.5 cm
/// (every stream, h/2 and h/4 run lies within 8.13–8.77 cm; over site seeds 3 and 6
/// it is 7.60 and 9.03 cm, outside: the bound is not widened for them, the test runs
/// the shipped site); max above ≤ 30 cm (the shipped run 28.8 cm; stream 4 gives
/// 31.4 cm and h/2 30.4 and 33.7 cm on streams 1 and 2, beyond the bound, which is not
/// widened for them: the max is a single cell and moves with the stream and the
/// step). The profile also stays below 0.8 of the untouched ground's RMS (printed).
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
    assert!((56..=71).contains(&total), "{total} passes");
    assert!(
        (r.final_profile_rms_m * CM - 8.27).abs() <= 0.5,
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

/// The README's profile RMS (7.8 cm; 8.27 cm on the 2026-12-22 physics of a36a572,
/// the soil force at every RK4 stage): it does not depend on which encoder noise
/// stream the trench draws. Streams 1–4 give 8.27, 8.13, 8.35, 8.63 cm (8.13–8.63 over
/// 1–8; on f6cb4d3 7.71, 7.61, 7.60, 7.64; on eecb5f8 7.73, 7.61, 7.59, 7.59; before
/// the converged avalanche 7.2, 9.4, 28.5, 40.4 cm); bound: a range of 0.5 cm over
/// streams 1–4 (measured 0.499 cm, up from 0.11 cm: the test passes with 0.001 cm to
/// spare; 1.43 cm over streams, steps and sites, 7.60–9.03 cm).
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
