//! The fair tuning's rule (docs/benchmark.md §3): the shipped controller settings are
//! what `tune` chooses on the shipped cut A with the shipped grid, and every value it
//! chooses lies inside its key's values, so the grid does not cut the optimum off.
//! Either fails when data/paper, a control law or the grid moves without a re-tune
//! (the ILC's D and Q-filter sat at the grid's end before 2026-12-22).

mod common;
use iterdig_experiments::replay::DEFAULT_REPEAT;
use iterdig_experiments::tune::tune;
use iterdig_experiments::Context;

#[test]
fn the_shipped_settings_are_the_tuned_ones_and_lie_inside_the_grid() {
    let ctx = Context::builtin().unwrap();
    let cut_a = common::paper_cuts().swap_remove(0);
    assert_eq!(cut_a.name, "A");
    let rep = tune(&ctx, &cut_a, DEFAULT_REPEAT).unwrap();
    assert_eq!(
        rep.ilc, ctx.controllers.ilc,
        "ILC: re-tune (docs/benchmark.md §3)"
    );
    assert_eq!(rep.dlc, ctx.controllers.dlc, "DLC: re-tune");
    assert_eq!(rep.vso, ctx.controllers.vso, "VSO: re-tune");
    assert!(
        rep.edges.is_empty(),
        "best values at the end of the grid, widen configs/tune_grid.toml: {:?}",
        rep.edges
    );
}
