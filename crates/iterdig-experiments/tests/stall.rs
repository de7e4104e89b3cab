//! The stall against the face (README: "the 70-bar arm stalls against the face, its
//! stick and bucket cylinders at their force limit on a share of the samples of most
//! passes (measured: the baseline of cut A on 16–21 % of the samples of passes 2–4,
//! torque needed / available 0.99–1.01)"; docs/benchmark.md §6), as values:
//! `stall_passes` of the field run behind data/paper/cut_A.csv (`ct`, seed 101) and of
//! DLC at live site 0 (seed `derive_seed(9, 0)`), 8 passes each.
//!
//! Measured over encoder streams 1–8 (`sensors.seed`) and at 6 substeps (streams 1–3),
//! re-measured 2026-12-22 on the soil force at every RK4 stage (a36a572):
//!
//! | run | passes | stall share | stick / bucket τ/limit (medians) | boom τ/limit |
//! |---|---|---|---|---|
//! | ct, cut A | 2–4 | 15.6–20.6 % (h/2 15.9–20.8 %) | 0.999–1.000 / 1.001–1.002 | 0.03–0.08 |
//! | ct, cut A | 5, 6, 7 | 14.1–16.1 %, 5.0–6.6 %, 1.1–2.7 % | | |
//! | DLC, site 0 | 2–3 | 11.2–18.9 % (h/2 14.1–19.5 %) | 0.998–1.002 / 0.998–1.001 | 0.04–0.12 |
//! | DLC, site 0 | 4, 5 | 14.2–18.5 %, 9.2–19.1 % | | |
//!
//! (Before the per-stage force: ct 16.0–21.0 % (h/2 18.1–21.1 %), DLC 14.7–19.7 % (h/2
//! 12.9–19.6 %) on the same passes, boom 0.04–0.17.) Bounds (kept: every figure measured
//! lies inside them): ct passes 2–4 in 14–23 %, DLC passes 2–3 in 9–22 %, stick and
//! bucket τ/limit in 0.99–1.01, boom below 0.5 (not the limit). The later passes are not
//! bounded: the cut deepens and the stall share falls to a few per cent on a pass that
//! depends on the stream (before the regeneration ct's passes 2–5 and DLC's 2–8 were at
//! 10–23 %). Pass 1 is 33.5–34.2 % at h and 33.8–35.1 % at h/2 (held, it moved with the
//! step: 4.9–8.1 % at h, 32–34 % at h/2); it is not bounded.

use iterdig_control::ControllerKind::{self, Ct, Dlc};
use iterdig_experiments::field::run_field;
use iterdig_experiments::setup::load_soil;
use iterdig_experiments::stall::stall_passes;
use iterdig_experiments::Context;
use iterdig_model::rng::derive_seed;

fn check(
    kind: ControllerKind,
    seed: u64,
    passes: std::ops::RangeInclusive<usize>,
    share: (f64, f64),
) {
    let ctx = Context::builtin().unwrap();
    let soil = load_soil("sandy-clay-loam").unwrap();
    let run = run_field(&ctx, kind, &soil, seed, 8).unwrap();
    for p in stall_passes(&ctx, &run) {
        let [boom, stick, bucket] = p.torque_ratio;
        println!(
            "{} pass {}: stall {:.1} %, τ/limit stick {stick:.3} bucket {bucket:.3} boom {boom:.3}",
            kind.name(),
            p.pass,
            100.0 * p.fraction
        );
        if !passes.contains(&p.pass) {
            continue;
        }
        let what = format!("{} pass {}", kind.name(), p.pass);
        assert!(
            (share.0..=share.1).contains(&p.fraction),
            "{what}: stall share {}",
            p.fraction
        );
        for (j, r) in [("stick", stick), ("bucket", bucket)] {
            assert!((0.99..=1.01).contains(&r), "{what}: {j} τ/limit {r}");
        }
        assert!(boom < 0.5, "{what}: boom τ/limit {boom}");
    }
}

#[test]
fn the_baseline_of_cut_a_stalls_at_the_stick_and_bucket_force() {
    check(Ct, 101, 2..=4, (0.14, 0.23));
}

#[test]
fn dlc_in_the_live_trials_stalls_at_the_stick_and_bucket_force() {
    check(Dlc, derive_seed(9, 0), 2..=3, (0.09, 0.22));
}
