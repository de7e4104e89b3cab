//! The stall against the face (README: "the 70-bar arm stalls against the 45–60 cm face,
//! its stick and bucket cylinders at their force limit on 13–19 % of the samples of most
//! passes (measured: torque needed / available 0.99–1.01)"; docs/benchmark.md §6), as
//! values: `stall_passes` of the field run behind data/paper/cut_A.csv (`ct`, seed 101)
//! and of DLC at live site 0 (seed `derive_seed(9, 0)`), 8 passes each.
//!
//! Measured over encoder streams 1–8 (`sensors.seed`) and at 6 substeps (streams 1–3):
//!
//! | run | passes | stall share | stick / bucket τ/limit (medians) | boom τ/limit |
//! |---|---|---|---|---|
//! | ct, cut A | 2–5 | 15.2–19.6 % (h/2 15.4–19.9 %) | 0.998–1.001 / 1.001–1.002 | 0.11–0.17 (stream 1) |
//! | ct, cut A | 6, 7, 8 | 0.4–2.6 %, 8.4–17.4 %, 0–12.1 % | | |
//! | DLC, site 0 | 2–8 | 12.0–20.8 % (h/2 15.5–19.4 %) | 0.998–1.001 / 0.999–1.002 | 0.11–0.27 (stream 1) |
//!
//! Bounds: ct passes 2–5 in 13–21 %, DLC passes 2–8 in 10–23 %, stick and bucket
//! τ/limit in 0.99–1.01, boom below 0.5 (not the limit). Pass 7 of ct (benchmark.md
//! lists it with 2–5) is 8.4–17.4 % over the streams, so it is not bounded; pass 1 moves
//! with the step (5.0–7.5 % at h, 32–33 % at h/2) and is not either.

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
    check(Ct, 101, 2..=5, (0.13, 0.21));
}

#[test]
fn dlc_in_the_live_trials_stalls_at_the_stick_and_bucket_force() {
    check(Dlc, derive_seed(9, 0), 2..=8, (0.10, 0.23));
}
