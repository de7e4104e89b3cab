//! `cargo bench -p iterdig-bench`: one site of `iterdig sweep` on one thread, the
//! figure `sweep_sites_per_s` of `iterdig bench --json` (8 `ct` passes in
//! sandy-clay-loam, the extraction (11), ILC, DLC and the VSO over 12 passes each), and
//! the extraction of one recorded field pass alone (Savitzky–Golay q, q̇, q̈ and the
//! dynamic inverse F·y). docs/speed.md has the figures.

use iterdig_control::ControllerKind;
use iterdig_experiments::extraction::extract_disturbance;
use iterdig_experiments::field::run_field;
use iterdig_experiments::setup::Context;
use iterdig_experiments::speed::sweep_bench_plan;
use iterdig_experiments::sweep::run_site;
use iterdig_sim::config::{DEFAULT_CONFIG_NAME, DEFAULT_CONFIG_TOML};
use std::hint::black_box;

fn main() {
    divan::main();
}

/// One sweep site (≈ 0.13 s of CPU on the project machine).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn sweep_site(b: divan::Bencher) {
    let plan = sweep_bench_plan((DEFAULT_CONFIG_TOML, DEFAULT_CONFIG_NAME)).expect("bench plan");
    b.bench(|| run_site(black_box(&plan), 0).expect("site"));
}

/// The extraction (11) of one field pass: its encoder readings smoothed and
/// differentiated (Savitzky–Golay, 41 samples, quintic), F·y, the low-pass.
#[divan::bench(sample_count = 20)]
fn extraction_of_a_pass(b: divan::Bencher) {
    let ctx = Context::builtin().expect("built-in context");
    let soil = iterdig_soil::load_preset(iterdig_soil::DEFAULT_PRESET).expect("preset");
    let field = run_field(&ctx, ControllerKind::Ct, &soil, 1, 1).expect("field pass");
    let pass = &field.logs[0];
    b.bench(|| {
        extract_disturbance(
            ctx.model.as_ref(),
            pass.dt,
            black_box(&pass.q_meas),
            &pass.u,
        )
    });
}
