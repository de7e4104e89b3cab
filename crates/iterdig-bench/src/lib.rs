//! The divan benches of `iterdig-experiments`, in a crate of their own (not published)
//! so that the experiments library has no clap, not even through a dev-dependency:
//! `cargo bench -p iterdig-bench` (benches/sweep.rs; figures in docs/speed.md).
//! The library itself is empty.
