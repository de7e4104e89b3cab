//! The flags' ranges: every count a command takes parses against the experiments
//! library's bounds ([`iterdig_experiments::limits`], documented in docs/user-guide.md),
//! so a value outside is a usage error (exit 2) naming the flag and the range before
//! any work starts:
//! `error: invalid value '4294967295' for '--passes <PASSES>': 4294967295 is not in 1..=1000`.
//! The library checks the same bounds for its other callers.

use clap::builder::RangedU64ValueParser;
pub use iterdig_experiments::limits::{
    MAX_BENCH_REPEATS, MAX_CUTS, MAX_PASSES, MAX_REPEAT, MAX_TRENCH_PASSES, MAX_TUNE_REPEAT,
};

/// A count in `lo..=hi`.
pub fn count(lo: u64, hi: u64) -> RangedU64ValueParser<usize> {
    RangedU64ValueParser::<usize>::new().range(lo..=hi)
}
