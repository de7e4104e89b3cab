//! The library refuses a count beyond `iterdig_experiments::limits` with an input
//! error naming the argument, the value and the range, before any work: the bound the
//! CLI's flags parse against holds for the Python package and any library caller.
//! Without a bound each call below would run: the replay returns after its 1 009
//! passes and fails the test as "accepted", the others run for an hour or more.

mod common;

use common::paper_cuts;
use iterdig_control::ControllerKind::{Ct, Dlc};
use iterdig_experiments::field::run_field;
use iterdig_experiments::live::live_trials;
use iterdig_experiments::replay::replay;
use iterdig_experiments::setup::load_soil;
use iterdig_experiments::trench::{trench, TrenchSpec};
use iterdig_experiments::tune::tune;
use iterdig_experiments::{Context, ExperimentError, NoProgress};

fn refused<T>(r: Result<T, ExperimentError>, want: &str) {
    match r {
        Err(ExperimentError::Input(m)) => assert_eq!(m, want),
        Err(e) => panic!("not an input error: {e}"),
        Ok(_) => panic!("accepted; expected {want:?}"),
    }
}

#[test]
fn every_count_beyond_its_limit_is_an_input_error_naming_it() {
    let ctx = Context::builtin().unwrap();
    let cut_a = &paper_cuts()[0];
    let soil = load_soil("sandy-clay-loam").unwrap();
    refused(
        replay(&ctx, Ct, cut_a, 1001),
        "repeat = 1001 is not in 0..=1000",
    );
    refused(tune(&ctx, cut_a, 101), "repeat = 101 is not in 0..=100");
    refused(
        run_field(&ctx, Ct, &soil, 1, 1001),
        "passes = 1001 is not in 1..=1000",
    );
    refused(
        run_field(&ctx, Ct, &soil, 1, 0),
        "passes = 0 is not in 1..=1000",
    );
    refused(
        live_trials(&ctx, &[Dlc], &soil, 101, 1, 1, &NoProgress),
        "cuts = 101 is not in 1..=100",
    );
    refused(
        live_trials(&ctx, &[Dlc], &soil, 1, 1001, 1, &NoProgress),
        "passes = 1001 is not in 1..=1000",
    );
    let spec = TrenchSpec {
        max_passes: 1001,
        ..TrenchSpec::default()
    };
    refused(
        trench(&ctx, Dlc, &soil, &spec, 1),
        "max_passes = 1001 is not in 1..=1000",
    );
}
