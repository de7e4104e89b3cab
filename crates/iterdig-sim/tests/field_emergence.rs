//! Emergent field behaviour of the baseline controller digging the default soil
//! (paper Fig. 1): the soil model is not scripted; these checks can fail.
//!
//! Each bound is set from the spread of its quantity (issue 14), measured in release by
//! changing one thing at a time from the shipped run (configs/pc05.toml, soil seed 7):
//!
//! * encoder noise streams: `sensors.seed` = 1..=8 (shipped: 1);
//! * step size: `simulation.substeps` 3 (shipped), 6 and 12 (h/2, h/4), streams 1–8;
//! * soil seeds 1..=12 of `SoilSim::new` (the site's inclusions), stream 1;
//!
//! and the regressions each bound is named after were run once on purpose in the same
//! measurement (a soil rebuilt before every pass, so that it forgets the terrain; 2× and
//! 0.7–0.9× the 70 bar supply; no compaction): each lands outside a bound below, except
//! where a comment says otherwise.

mod common;

use common::tip_error;
use iterdig_control::{Controller, CtController};
use iterdig_model::path::cut_reference;
use iterdig_sim::{MachineConfig, Simulator};
use iterdig_soil::{load_preset, BucketParams, SoilSim, TerrainConfig, ToolState};
use std::sync::OnceLock;

const W: f64 = 0.45;
const Z_REF: f64 = -3.0;

struct Run {
    rms: Vec<f64>,
    /// (section mass before the pass, terrain mass lost, soil mass dumped + soil
    /// displaced by captured rocks) per pass, kg.
    mass: Vec<(f64, f64, f64)>,
    /// Mean height of the terrain above the desired profile over the flat floor, m.
    excess: f64,
}

/// Passes of the Fig. 1 experiment. The paper shows 8; the plateau needs passes after
/// the collapse to the floor, which comes at pass 9 at the shipped step and at pass 10
/// at h/2 and h/4 (every stream): four more passes measure it as a mean of four gains
/// instead of one.
const PASSES: usize = 14;

/// `passes` passes of `ct` in sandy clay loam with the shipped machine, but for the
/// solver's substeps and the soil seed.
fn run(passes: usize, substeps: usize, soil_seed: u64) -> Run {
    let cfg = MachineConfig::builtin();
    let m = cfg.machine();
    let r = cut_reference(&m.arm, &cfg.path).unwrap();
    let soil = load_preset("sandy-clay-loam").unwrap();
    let mut s = SoilSim::new(
        soil,
        &TerrainConfig::default(),
        BucketParams::default(),
        soil_seed,
    )
    .unwrap();
    let mut c = CtController::new(&r.joints, &m, &cfg.feedback).unwrap();
    let sim = Simulator {
        substeps,
        ..Simulator::of_config(&m, &r, &cfg)
    };
    let mut out = Run {
        rms: vec![],
        mass: vec![],
        excess: 0.0,
    };
    for pass in 1..=passes {
        let m0 = s.terrain().mass_above(Z_REF) * W;
        let log = sim
            .run_pass(
                &mut c as &mut dyn Controller,
                pass,
                pass as u64,
                None,
                Some(&mut s),
            )
            .unwrap();
        let st = s.end_pass();
        let m1 = s.terrain().mass_above(Z_REF) * W;
        out.mass
            .push((m0, m0 - m1, st.fill_soil_mass + st.displaced_mass));
        out.rms.push(tip_error(&log.tip, &r.tip).0);
    }
    let prof = cfg.path.desired_profile(0.01);
    let floor: Vec<_> = prof
        .iter()
        .filter(|(_, z)| *z < cfg.path.ground_z - 0.3)
        .collect();
    out.excess = floor
        .iter()
        .map(|(x, z)| (s.terrain().height(*x) - z).max(0.0))
        .sum::<f64>()
        / floor.len() as f64;
    out
}

/// The shipped run (3 substeps, soil seed 7), computed once for the tests that read it.
fn shipped() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| run(PASSES, MachineConfig::builtin().simulation.substeps, 7))
}

fn mm(r: &Run) -> Vec<f64> {
    r.rms.iter().map(|e| (e * 1e4).round() / 10.0).collect()
}

/// Measured (mm; streams 1–8 at h | h/2 | h/4, streams 1–8 each | soil seeds 1–12),
/// re-measured 2026-12-22 on the avalanche's projection step:
///
/// | quantity | shipped | streams 1–8 | h/2 | h/4 | soil seeds |
/// |---|---|---|---|---|---|
/// | pass 1 | 470.3 | 465.7–470.8 (sd 1.69) | 471.9–477.9 | 474.2–476.8 | 469.7–506.4 |
/// | pass 8 | 173.1 | 133.1–196.6 (sd 20.9) | 255.2–268.0 | 264.5–286.0 | 140.8–271.1 |
/// | pass 9 | 35.9 | 35.3–37.9 (sd 0.82) | 137.1–163.2 | 150.4–204.6 | 34.7–112.5 |
/// | pass 10 | 32.4 | 31.9–32.8 (sd 0.29) | 33.3–35.8 | 34.2–38.6 | 32.4–35.7 |
/// | pass 14 | 24.62 | 24.62–28.23 (sd 1.23) | 24.32–28.32 | 25.08–28.13 | 24.62–28.84 |
/// | smallest gain, passes 1–10 | 3.46 | 3.13–5.21 (sd 0.72) | 10.5–14.6 | 7.2–15.5 | 2.01–19.34 |
/// | largest rise, passes 10–14 | −1.28 | −1.28–0.51 (sd 0.68) | −1.42–−0.01 | −1.08–0.61 | −1.28–−0.30 |
/// | gain per pass 10–14 / per pass 1–10 | 0.040 | 0.021–0.040 (sd 0.0067) | 0.028–0.059 | 0.036–0.068 | 0.022–0.041 |
/// | floor excess after pass 14 | 16.9 | 16.9–22.6 (sd 2.13) | 16.4–22.5 | 16.6–22.6 | 16.9–24.8 |
///
/// (Before the projection step the shipped run gave 470.3, 186.9, 37.0, 32.6, 27.96 mm,
/// pass 14's sd 0.79 mm, and 20.3 mm of floor excess.) The shape (improves, then
/// plateaus short of the floor) holds on every stream, step and soil seed measured over
/// 14 passes; over 10 it does not (the ignored test below). The values of passes 1 and
/// 14 are bounded by 5 sd of the encoder-noise spread around the shipped value (pass 14:
/// reset by that rule to ±6.1 mm around 24.62 mm, from ±3.9 mm around 27.96 mm; the
/// shipped stream is now the lowest of the eight); every step and soil seed measured
/// lies inside both bands, but the level of the plateau moves with the step by up to
/// 3.9 mm on one stream, so the value holds at the shipped 3 substeps only
/// (docs/testing.md). Since the soil fix of 2026-12-16 (before it, 20 passes wandered
/// ±2 cm from pass 12).
#[test]
fn fig1_convergence_slows_and_the_cut_stays_short_of_the_profile() {
    let r = shipped();
    let e = &r.rms;
    let n = e.len();
    let mm = mm(r);
    eprintln!(
        "RMS per pass (mm): {mm:?}; mean floor excess {:.1} mm",
        r.excess * 1e3
    );
    // The first pass in undisturbed soil and the level of the plateau, ±5 sd of the
    // streams: a change of the soil, the arm or the controller that moves them by more
    // than the encoder noise fails (the 2× supply gives 253 mm and 15 mm).
    assert!((e[0] - 0.4703).abs() <= 0.0085, "pass 1: {mm:?}");
    assert!((e[n - 1] - 0.02462).abs() <= 0.0061, "pass {n}: {mm:?}");
    // It improves on every pass up to the collapse to the floor: smallest gain over
    // passes 1–10 measured 2.01 mm anywhere, 3.46 mm shipped; 5 sd of the streams below
    // the shipped gain is −0.1 mm, so this strict ordering, which held on every run
    // measured, has a margin of 4.8 sd. Catches a soil that forgets the terrain (rebuilt
    // before every pass: the RMS stays at 463–471 mm and rises by up to 3.2 mm).
    assert!(e[..10].windows(2).all(|w| w[1] < w[0]), "{mm:?}");
    // Then it stalls: no pass 11–14 is worse than the one before by 1.5 mm (largest
    // rise measured 0.61 mm, at h/4; the shipped −1.28 + 4 sd of the streams = 1.46 mm,
    // reset by that rule from 2 mm = 0.30 + 4 × 0.40 before the projection step; the
    // forgetful soil rises by 5.3 mm) ...
    assert!(e[9..].windows(2).all(|w| w[1] < w[0] + 0.0015), "{mm:?}");
    // ... and the convergence has vanished: passes 10–14 gain on average less than a
    // tenth of the mean gain of passes 1–10 (measured 0.021–0.068 anywhere). Catches a
    // cut still converging at pass 10: with 0.9×, 0.8×, 0.7× the supply pressure the
    // collapse comes at passes 11–12, at pass 14 or not within 14 passes, and this
    // ratio is 1.65, 2.86, 0.49.
    let mean_gain = (e[0] - e[9]) / 9.0;
    let late_gain = (e[9] - e[n - 1]) / (n - 10) as f64;
    assert!(
        late_gain < 0.1 * mean_gain,
        "gain per pass 10–{n} {late_gain:.4} m vs 1–10 {mean_gain:.4} m: {mm:?}"
    );
    // The cut is not finished: the floor stays above the profile by > 13 mm on average
    // (16.4–24.8 mm measured anywhere, less 20 %: reset by that rule from 12 mm, when
    // the smallest was 15.2 mm). The arm's force limit keeps it there: twice the 70 bar
    // supply leaves 5.9 mm. (Compaction does not: with the compaction rate 0 the run is
    // the same shape, 27.7 mm at pass 14, 21.6 mm excess.)
    assert!(r.excess > 0.013, "floor excess {:.4} m", r.excess);
}

/// The plateau reached within 10 passes (the last pass gains less than a fifth of the
/// mean gain of the passes before it), which this test asserted until issue 14 measured
/// it: it holds on encoder streams 1–8 at the shipped step (ratio 0.058–0.097) but not
/// at h/2 or h/4, where the collapse to the floor is the tenth pass, nor on soil seed 2.
#[test]
#[ignore = "numbers: last gain / mean gain at pass 10 is 0.058–0.097 over streams 1–8 at 3 substeps, \
            but 2.46–3.29 at 6 and 2.85–4.89 at 12 substeps (streams 1–8: the drop from 137–205 to \
            33–39 mm is pass 9 → 10 there, pass 8 → 9 at h) and 1.56 on soil seed 2 (0.036–0.130 on 1–12 \
            otherwise); over 14 passes the plateau holds everywhere (0.021–0.068 of the mean gain)"]
fn fig1_the_plateau_is_reached_within_ten_passes() {
    let mut failures = vec![];
    for (substeps, soil_seed) in [(3, 7), (6, 7), (12, 7), (3, 2)] {
        let r = run(10, substeps, soil_seed);
        let e = &r.rms;
        let mean_gain = (e[0] - e[8]) / 8.0;
        let last_gain = e[8] - e[9];
        println!(
            "{substeps} substeps, soil seed {soil_seed}: last gain / mean gain {:.3}: {:?}",
            last_gain / mean_gain,
            mm(&r)
        );
        if last_gain >= 0.2 * mean_gain {
            failures.push((substeps, soil_seed, last_gain / mean_gain));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// Measured over the 14 passes (streams 1–8 at h | h/2, h/4 | soil seeds 1–12;
/// re-measured 2026-12-22 on the avalanche's projection step):
/// |terrain lost − dumped| ≤ 1.2e-15 of the section mass (~4500 kg) everywhere; the
/// bucket is full on most passes, at most 7.1e-15 kg (one ulp of 56 kg) above C·ρ_loose;
/// total dumped 427.7 kg shipped, 419.5–427.7 (sd 3.30) | 423.6–431.1, 424.9–429.9 |
/// 409.3–428.9 kg (before: 421.5 kg shipped, sd 2.33).
#[test]
fn material_is_conserved_in_the_section() {
    let r = shipped();
    let b = BucketParams::default();
    let loose = load_preset("sandy-clay-loam").unwrap().loose;
    let mut total = 0.0;
    for (k, &(section, lost, dumped)) in r.mass.iter().enumerate() {
        // round-off of the terrain's sums: 1e-14 of the section mass, 8× the largest
        // measured; any soil not booked (a leak of 5e-11 kg) fails
        assert!(
            (lost - dumped).abs() <= 1e-14 * section,
            "pass {}: terrain lost {lost} kg, bucket dumped {dumped} kg",
            k + 1
        );
        // a bucket of rated heaped capacity 0.04 m³ carries at most C·ρ_loose; the heap
        // in front of its lip that does not fit slumps back into the section (1e-12 kg:
        // the cap is met with equality, up to one ulp measured)
        let bound = b.capacity * loose.density;
        assert!(
            dumped <= bound + 1e-12,
            "pass {}: {dumped} kg > {bound} kg",
            k + 1
        );
        total += dumped;
    }
    // the 60 cm × ~1 m × 0.45 m cut (~0.24 m³ ≈ 420 kg) takes 14 passes of a 56 kg
    // bucket that leaves a 2 cm floor: 5 sd of the streams around the shipped total
    // (reset by that rule: 17 kg around 427.7 kg, from 12 kg around 421.5 kg). A
    // bucket that keeps less of its load, or an arm that cuts deeper (2× supply:
    // 371.6 kg), fails; the step moves it by at most +10.4 kg (within the bound).
    assert!((total - 427.7).abs() <= 17.0, "{total} kg");
}

#[test]
fn compacted_floor_resists_more_at_the_same_nominal_depth() {
    let mut soil = load_preset("sandy-clay-loam").unwrap();
    soil.inclusions.rate = 0.0;
    let mk = |rate: f64| {
        let mut s = soil.clone();
        s.compaction.rate = rate;
        SoilSim::new(s, &TerrainConfig::default(), BucketParams::default(), 7).unwrap()
    };
    let rate = soil.compaction.rate;
    let (mut a, mut b) = (mk(rate), mk(0.0));
    let ze = -0.75;
    for s in [&mut a, &mut b] {
        for pass in 0..3 {
            // same drag over the same floor, three passes
            let n = 200;
            for k in 0..=n {
                let x = 2.2 - 0.6 * k as f64 / n as f64;
                let z = if pass == 0 {
                    ze
                } else {
                    s.terrain().height(x).min(ze)
                };
                s.advance(
                    &ToolState {
                        tip: [x, z],
                        tip_vel: [-0.3, 0.0],
                        rake: 1.0,
                    },
                    0.01,
                );
            }
            s.end_pass();
        }
    }
    // next cut 5 cm into the floor at the same place
    let x = 1.9;
    let t = |s: &SoilSim| ToolState {
        tip: [x, s.terrain().height(x - 0.01) - 0.05],
        tip_vel: [-0.3, 0.0],
        rake: 1.0,
    };
    // push the edge 0.3 m/s × 1 s into the face so the resistance is fully mobilised
    let (ta, tb) = (t(&a), t(&b));
    a.relax(&ta, 1.0);
    b.relax(&tb, 1.0);
    let (fa, fb) = (a.force(&ta), b.force(&tb));
    // measured 1505 N against 905 N, ratio 1.6627 on soil seeds 1–8 (no inclusions, so
    // the seed does not enter), 1.6607 and 1.6588 with the drag at h/2 and h/4: 1.6 is
    // 15× the step's spread below. Compaction that no longer strengthens the floor
    // (ratio 1) fails.
    assert!(
        fa.fx > 1.6 * fb.fx,
        "compacted {} vs uncompacted {}",
        fa.fx,
        fb.fx
    );
}
