//! The trench (`iterdig trench`, README): its figures recomputed from the profiles it
//! returns, and its stopping rule (a shallow trench, so that cuts do stop early). The
//! baseline `ct` digs (its settings are the
//! machine's feedback only, not the retuned configs/controllers.toml).

use iterdig_control::ControllerKind::Ct;
use iterdig_experiments::setup::load_soil;
use iterdig_experiments::trench::{trench, TrenchSpec};
use iterdig_experiments::Context;

#[test]
fn trench_figures_follow_from_its_profiles_and_cuts_stop_by_the_rule() {
    let ctx = Context::builtin().unwrap();
    let soil = load_soil("sandy-clay-loam").unwrap();
    let spec = TrenchSpec {
        length: 2.0,
        depth: 0.2,
        max_passes: 8,
        ..TrenchSpec::default()
    };
    let r = trench(&ctx, Ct, &soil, &spec, 5).unwrap();
    let p = &ctx.cfg.path;
    let n_cuts = r.base_x_m.len();
    assert!(n_cuts >= 2, "{n_cuts} cuts");
    assert_eq!(r.passes.len(), n_cuts);
    assert_eq!(r.profiles.len(), n_cuts);
    let desired = &r.desired;
    for (k, (profile, &passes)) in r.profiles.iter().zip(&r.passes).enumerate() {
        assert!((1..=spec.max_passes).contains(&passes));
        assert_eq!(r.rms_m[k].len(), passes);
        assert_eq!(profile.len(), desired.len());
        // A cut that stopped early did so because its drag section was within the
        // tolerance of the desired floor.
        let b = r.base_x_m[k];
        let (lo, hi) = (b + p.x_end + p.exit_length, b + p.x_start - p.entry_length);
        let above = profile
            .iter()
            .zip(desired)
            .filter(|((x, _), _)| *x >= lo && *x <= hi)
            .map(|((_, h), (_, d))| h - d)
            .fold(f64::NEG_INFINITY, f64::max);
        println!("cut {k}: base {b:.2} m, {passes} passes, drag section at most {above:.3} m above the floor");
        if passes < spec.max_passes {
            assert!(
                above <= spec.tolerance,
                "cut {k} stopped at {above} m above"
            );
        }
    }
    // The final figures, recomputed from the last profile over the trench [0, L].
    let last = r.profiles.last().unwrap();
    let inside: Vec<f64> = last
        .iter()
        .zip(desired)
        .filter(|((x, _), _)| (0.0..=spec.length).contains(x))
        .map(|((_, h), (_, d))| h - d)
        .collect();
    let rms = (inside.iter().map(|e| e * e).sum::<f64>() / inside.len() as f64).sqrt();
    let max_above = inside.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert!(
        (rms - r.final_profile_rms_m).abs() <= 1e-12 * rms,
        "{rms} vs {}",
        r.final_profile_rms_m
    );
    assert_eq!(max_above, r.final_profile_max_above_m);
    // Digging moved the ground toward the trench: the final profile RMS is below the
    // untouched ground's. Measured (seed 5, 0.2 m deep, 2 m long; re-measured
    // 2026-12-22 on a36a572, the soil force at every RK4 stage): passes 2/2/1, drag
    // sections 0.0377/0.0015/0.0397 m above the floor (with the force held over each
    // substep, f6cb4d3: 0.0394/0.0010/0.0431 m; on the projection step before it
    // 0.0496/0.0024/0.0419 m), final RMS 0.0242 m against 0.1869 m untouched (before:
    // 0.0251, 0.0254 m), max above 0.076 m. Negative control, re-run on a36a572 with
    // the stop at a multiple of the tolerance: at 3x (0.15 m) nothing changes, cut 0's
    // first pass now leaves its drag section 0.203 m above (on f6cb4d3 0.102 m), so
    // the 3x stop is no longer caught; at 5x (0.25 m) cut 0 stops after 1 pass at
    // 0.203 m above (cut 2 after 1 at 0.235 m) and the test fails. A stop loosened
    // by less than about 4x (0.203 / 0.05) passes unnoticed on this site.
    let untouched = (desired
        .iter()
        .filter(|(x, _)| (0.0..=spec.length).contains(x))
        .map(|(_, d)| (p.ground_z - d).powi(2))
        .sum::<f64>()
        / inside.len() as f64)
        .sqrt();
    println!("final profile RMS {rms:.4} m (untouched ground {untouched:.4} m), max above {max_above:.3} m");
    assert!(rms < untouched, "final {rms} m, untouched {untouched} m");
}
