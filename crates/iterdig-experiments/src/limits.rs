//! `limits`: upper limits of every count an experiment takes, checked by the library
//! itself, so that the CLI (whose flags parse against the same constants before any
//! work starts) and the Python package refuse the same values with an input error.
//! They bound the work and memory of one call: 1 000 passes are ≈ 2.2 h simulated and
//! a field log of ≈ 0.2 GB. The table is docs/user-guide.md's "Limits".

use crate::error::{ExperimentError, Result};

/// Passes of a field run and per cut of the live trials.
pub const MAX_PASSES: u64 = 1000;
/// Cuts (sites) per controller of the live trials.
pub const MAX_CUTS: u64 = 100;
/// Extra repeated passes of a replay (and so of Table I).
pub const MAX_REPEAT: u64 = 1000;
/// Extra repeated passes of the tuning (each of its ≈ 400 trials replays them all).
pub const MAX_TUNE_REPEAT: u64 = 100;
/// Timed repetitions of the speed bench (at least 3: the median is reported).
pub const MAX_BENCH_REPEATS: u64 = 1000;
/// Passes per cut of a trench.
pub const MAX_TRENCH_PASSES: u64 = 1000;

/// Sites of a sweep.
pub const MAX_SWEEP_SITES: u64 = 1_000_000;
/// Field passes M per site of a sweep.
pub const MAX_SWEEP_PASSES: u64 = 100;
/// Repeated passes R of a sweep's replays.
pub const MAX_SWEEP_REPEAT: u64 = 100;
/// Soils of a sweep.
pub const MAX_SWEEP_SOILS: u64 = 16;
/// Points of a sweep's mismatch grid.
pub const MAX_SWEEP_GRID: u64 = 256;
/// Shards of a sweep.
pub const MAX_SWEEP_SHARDS: u64 = 100_000;

/// `value` of `what` (the flag or argument) within `lo..=hi`, else an input error
/// naming both: `repeat = 5000 is not in 0..=1000`.
pub fn check_count(what: &str, value: usize, lo: u64, hi: u64) -> Result<()> {
    let v = value as u64;
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(ExperimentError::Input(format!(
            "{what} = {value} is not in {lo}..={hi}"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_range_is_inclusive_and_the_message_names_value_and_range() {
        assert!(check_count("repeat", 0, 0, 1000).is_ok());
        assert!(check_count("repeat", 1000, 0, 1000).is_ok());
        let e = check_count("repeat", 1001, 0, 1000).unwrap_err();
        assert!(matches!(e, ExperimentError::Input(_)));
        assert!(
            e.to_string().contains("repeat = 1001 is not in 0..=1000"),
            "{e}"
        );
        assert!(check_count("passes", 0, 1, 1000).is_err());
    }
}
