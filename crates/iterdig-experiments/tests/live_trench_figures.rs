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

/// Live trials (README: "DLC 48.1 → 25.0 cm, VSO 54.1 → 4.3 cm after 8 passes, DLC
/// with a valve at ±1 on half the samples of every pass"): 7 sites, 8 passes, seed 9.
///
/// Measured spread (mean over the 7 sites, cm; encoder streams 1–8 | 6 substeps, streams
/// 1–3 | 12 substeps | sites, seeds 1–12):
///
/// | figure | shipped | streams 1–8 | h/2 | h/4 | seeds 1–12 |
/// |---|---|---|---|---|---|
/// | DLC pass 1 | 48.10 | 48.10–48.28 (sd 0.07) | 48.76–48.84 | 48.74 | 46.6–49.9 |
/// | DLC pass 8 | 24.99 | 23.95–25.64 (sd 0.49) | 29.05–29.48 | 29.63 | 24.6–28.7 |
/// | VSO pass 1 | 54.08 | 49.55–54.08 (sd 1.79) | 48.4–54.4 | 51.76 | 45.8–54.1 |
/// | VSO pass 8 | 4.34 | 3.75–4.34 (sd 0.19) | 3.75–4.34 | 3.81 | 3.72–4.34 |
/// | DLC clamped, mean of passes | 0.540 | 0.539–0.543 | 0.549–0.550 | 0.549 | 0.540–0.594 |
/// | DLC clamped, per pass | 0.492–0.583 | 0.492–0.585 | 0.492–0.592 | | |
///
/// The bounds are 3–4 sd of the encoder-noise spread around the shipped value: a
/// change that moves a figure by more than the noise does fails. The step size moves
/// DLC's last pass by +4.1 cm (h/2) and +4.6 cm (h/4), 8 sd of the noise: that figure
/// holds at the shipped 3 substeps only (docs/testing.md). The claim itself, the VSO
/// far ahead of DLC after 8 passes, holds everywhere measured (gap 19.8–21.8 cm over
/// streams, 20.6–24.9 cm over sites, 24.7–25.1 cm at h/2), bound 10 cm.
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
    near("DLC pass 8, cm", dlc.mean_rms_m[7] * CM, 25.0, 1.5);
    near("VSO pass 1, cm", vso.mean_rms_m[0] * CM, 54.1, 5.4);
    near("VSO pass 8, cm", vso.mean_rms_m[7] * CM, 4.3, 0.6);
    let c = &dlc.clamped_fraction;
    near(
        "DLC clamped fraction, mean of passes",
        c.iter().sum::<f64>() / c.len() as f64,
        0.54,
        0.01,
    );
    for (p, f) in c.iter().enumerate() {
        assert!((0.45..=0.62).contains(f), "DLC pass {}: clamped {f}", p + 1);
    }
    let gap = (dlc.mean_rms_m[7] - vso.mean_rms_m[7]) * CM;
    assert!(gap > 10.0, "VSO ahead of DLC after 8 passes by {gap} cm");
}

/// Live trials at a target depth the arm can cut (README: "at a target depth of
/// 0.2–0.3 m DLC ends ahead, 1.1–1.3 cm against 3.6–3.8 cm"; docs/benchmark.md §6,
/// `path.depth` of the machine file changed, the same 7 sites, 8 passes). Measured at
/// pass 8 (cm; encoder streams 1–8 | 6 substeps, streams 1–3):
///
/// | depth | DLC | VSO |
/// |---|---|---|
/// | 0.20 m | 1.135–1.149 (sd 0.0053) \| 1.139–1.157 | 3.748–3.915 (sd 0.053) \| 3.693–3.844 |
/// | 0.30 m | 1.320–1.347 (sd 0.0077) \| 1.315–1.335 | 3.592–3.750 (sd 0.050) \| 3.628–3.673 |
///
/// Bounds 5 sd around the shipped stream's value; DLC ahead by > 1.5 cm (2.26–2.78 cm
/// measured).
#[test]
fn live_trial_figures_at_a_cuttable_depth() {
    let base = Context::builtin().unwrap();
    let soil = load_soil("sandy-clay-loam").unwrap();
    for (depth, dlc_cm, vso_cm) in [
        (0.20, (1.144, 0.027), (3.839, 0.27)),
        (0.30, (1.332, 0.039), (3.641, 0.25)),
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
        assert!(v - d > 1.5, "depth {depth}: DLC ahead by {} cm", v - d);
    }
}

/// The DLC trench (README: "7 cuts, 77 passes, final profile RMS 7.2 cm, max 34.8 cm
/// above"), 4 m × 0.8 m, seed 5.
///
/// Measured spread:
///
/// | figure | shipped | streams 1–8 | h/2 (streams 1–3) | h/4 | seeds 1–12 |
/// |---|---|---|---|---|---|
/// | cuts | 7 | 7 | 7 | 7 | 7 |
/// | passes in all | 77 | 72–82 | 82–84 | 81 | 59–82 |
/// | final profile RMS, cm | 7.23 | 7.2–45.5 (median 26) | 36.0–44.5 | 43.2 | 5.1–26.6 |
/// | max above the desired floor, cm | 34.8 | 34.8–147 | 128–163 | 238 | 8.0–98 |
///
/// The cut count and the passes hold to their spread (bounds: 7 exactly; 70–86). The
/// profile figures do not: the shipped stream's 7.2 cm is the lowest of eight streams,
/// and at h/2 no stream is below 36 cm, so the README's 7.2 cm is a draw of the noise
/// and the step size, not a property of the trench
/// (`the_trench_profile_figure_is_reproducible`, ignored with these numbers). What
/// holds of the profile everywhere measured is bounded here: RMS ≤ 50 cm (largest
/// measured 45.5 cm) and below 0.8 of the untouched ground's RMS (printed).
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
    assert!((70..=86).contains(&total), "{total} passes");
    assert!(r.final_profile_rms_m <= 0.50, "{}", r.final_profile_rms_m);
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

/// The README's 7.2 cm: the profile RMS should not depend on which encoder noise stream
/// the trench draws. It does (see `trench_figures_that_hold`): streams 1–4 give 7.2,
/// 9.4, 28.5 and 40.4 cm.
#[test]
#[ignore = "numbers: the trench's final profile RMS is 7.2, 9.4, 28.5, 40.4, 45.5, 12.8, 23.6, 38.6 cm over encoder streams 1–8 (sensors.seed) and 36.0–44.5 cm at 6 substeps: the README's 7.2 cm is not reproducible to a few cm"]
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
    assert!(hi - lo <= 0.02, "{lo}–{hi} m over four encoder streams");
}
