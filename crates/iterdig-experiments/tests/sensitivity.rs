//! The c_u sensitivity sweep (issue 8 §2) against direct computations: at the shipped
//! strength it must reproduce a direct `ct` field run and the Table I row of a cut
//! generated and replayed the ordinary way, bit for bit; and a stronger clay must leave
//! the baseline further from the profile on the first pass (a monotone oracle case
//! without inclusions).

use iterdig_control::ControllerKind::{Ct, Dlc, Ilc, Vso};
use iterdig_experiments::extraction::extract_dataset;
use iterdig_experiments::field::{field_log, run_field, CutSpec};
use iterdig_experiments::replay::replay_all;
use iterdig_experiments::sensitivity::{clay_sensitivity, with_undrained_strength, ClaySweepSpec};
use iterdig_experiments::table1::table1;
use iterdig_experiments::{Context, NoProgress};
use iterdig_soil::load_preset;

const CUT: CutSpec = CutSpec {
    name: "C",
    soil: "clay-bricks-roots",
    seed: 303,
    passes: 2,
};

#[test]
fn sweep_at_the_shipped_strength_equals_direct_runs() {
    let ctx = Context::builtin().unwrap();
    let base = load_preset("clay-bricks-roots").unwrap();
    let shipped = base.undisturbed.cohesion;
    assert_eq!(
        with_undrained_strength(&base, shipped),
        base,
        "the shipped preset is already undrained (φ = δ = 0)"
    );
    let spec = ClaySweepSpec {
        cu_pa: vec![shipped, 3.0 * shipped],
        seeds: vec![303],
        passes: 3,
        cuts: vec![CUT],
        repeat: 1,
    };
    let sweep = clay_sensitivity(&ctx, &base, &spec).unwrap();
    assert_eq!(sweep.points.len(), 2);
    assert_eq!(sweep.shipped_cu_pa, shipped);

    // ct field passes: the sweep's 3-pass run of seed 303 is the direct run.
    let direct = run_field(&ctx, Ct, &base, 303, 3).unwrap();
    assert_eq!(sweep.points[0].ct_rms_m, vec![direct.rms_m.clone()]);
    assert_eq!(sweep.points[0].ct_final_m(), vec![direct.rms_m[2]]);

    // Table I row: the cut regenerated directly with M = 2 passes, then replayed.
    let gen = run_field(&ctx, Ct, &base, CUT.seed, CUT.passes).unwrap();
    let ds = extract_dataset(&ctx, CUT.name, &field_log(&gen));
    let reps = replay_all(&ctx, &[ds], &[Vso, Dlc, Ilc], 1, &NoProgress).unwrap();
    assert_eq!(sweep.points[0].table1, table1(&reps).cuts);

    // The stronger clay changes the result (the sweep is not a constant).
    assert_ne!(sweep.points[1].ct_rms_m, sweep.points[0].ct_rms_m);
    let md = sweep.markdown();
    assert!(md.contains("| 5 (shipped) |"), "{md}");
    assert_eq!(md.lines().count(), 2 + 2, "{md}");
}

#[test]
fn a_stronger_clay_leaves_the_first_pass_further_from_the_profile() {
    let ctx = Context::builtin().unwrap();
    let mut base = load_preset("clay-bricks-roots").unwrap();
    base.inclusions.rate = 0.0; // no inclusions: the cut resistance is the FEE alone
    let spec = ClaySweepSpec {
        cu_pa: vec![4e3, 8e3, 16e3],
        seeds: vec![303],
        passes: 1,
        cuts: vec![],
        repeat: 0,
    };
    let sweep = clay_sensitivity(&ctx, &base, &spec).unwrap();
    let first: Vec<f64> = sweep.points.iter().map(|p| p.ct_rms_m[0][0]).collect();
    println!("first-pass ct RMS (m) at c_u 4, 8, 16 kPa: {first:?}");
    assert!(
        first.windows(2).all(|w| w[1] > w[0]),
        "first-pass RMS not increasing with c_u: {first:?}"
    );
}

#[test]
fn nonpositive_strength_is_rejected() {
    let ctx = Context::builtin().unwrap();
    let base = load_preset("clay-bricks-roots").unwrap();
    let spec = ClaySweepSpec {
        cu_pa: vec![0.0],
        seeds: vec![303],
        passes: 1,
        cuts: vec![],
        repeat: 0,
    };
    let e = clay_sensitivity(&ctx, &base, &spec)
        .unwrap_err()
        .to_string();
    assert!(e.contains("c_u"), "{e}");
}

/// The table of docs/benchmark.md ("Clay strength sweep"):
/// `cargo test -p iterdig-experiments --release --test sensitivity -- --ignored --nocapture`.
#[test]
#[ignore = "prints the documented sweep (about 27 s of CPU in release since the converged avalanche); not a check"]
fn print_the_documented_sweep() {
    let ctx = Context::builtin().unwrap();
    let base = load_preset("clay-bricks-roots").unwrap();
    let sweep = clay_sensitivity(&ctx, &base, &ClaySweepSpec::default()).unwrap();
    println!("{}", sweep.markdown());
    for p in &sweep.points {
        println!(
            "c_u {:>5.0} Pa: ct RMS per pass (cm) {:?}",
            p.cu_pa,
            p.ct_rms_m
                .iter()
                .map(|v| v
                    .iter()
                    .map(|x| (x * 1000.0).round() / 10.0)
                    .collect::<Vec<_>>())
                .collect::<Vec<_>>()
        );
    }
}
