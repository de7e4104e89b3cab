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
/// the collapse to the floor, which comes at pass 9 at the shipped step (on stream 5 it
/// ends at pass 10) and at pass 10 at h/2 and h/4 (on stream 6 at h/2 and stream 2 at
/// h/4 it ends at pass 11): four more passes measure it as a mean of four gains instead
/// of one.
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
/// re-measured 2026-12-22 on the near-side capture of rocks (f6cb4d3):
///
/// | quantity | shipped | streams 1–8 | h/2 | h/4 | soil seeds |
/// |---|---|---|---|---|---|
/// | pass 1 | 470.3 | 465.7–470.8 (sd 1.69) | 471.9–477.9 | 474.2–476.8 | 469.7–506.4 |
/// | pass 8 | 212.1 | 201.7–224.3 (sd 7.44) | 273.8–290.5 | 289.8–301.4 | 50.1–265.5 |
/// | pass 9 | 39.9 | 38.8–52.2 (sd 4.45) | 148.5–231.5 | 184.2–234.4 | 35.5–134.4 |
/// | pass 10 | 32.9 | 32.9–33.5 (sd 0.21) | 36.8–63.5 | 39.7–79.5 | 32.9–35.9 |
/// | pass 14 | 28.38 | 27.18–28.86 (sd 0.54) | 25.84–28.34 | 26.22–28.61 | 26.82–29.10 |
/// | smallest gain, passes 1–10 | 7.04 | 5.55–18.42 (sd 4.22) | 11.8–17.4 | 11.9–15.2 | 2.12–19.89 |
/// | largest rise, passes 10–14 | −0.72 | −0.72–0.09 (sd 0.34) | −1.57–0.24 | −0.93–0.40 | −1.06–−0.03 |
/// | gain per pass 10–14 / per pass 1–10 | 0.023 | 0.022–0.031 (sd 0.0031) | 0.047–0.203 | 0.058–0.297 | 0.023–0.036 |
/// | floor excess after pass 14 | 22.6 | 21.1–23.2 (sd 0.71) | 19.5–21.8 | 19.0–22.3 | 20.9–24.8 |
///
/// (Before the near-side capture the shipped run gave 470.3, 173.1, 35.9, 32.4,
/// 24.62 mm, pass 14's sd 1.23 mm, and 16.9 mm of floor excess.) The shape (improves,
/// then plateaus short of the floor) holds over 14 passes on every stream and soil seed
/// at the shipped step; at h/2 and h/4 it holds on 14 of the 16 streams, while on
/// stream 6 at h/2 and stream 2 at h/4 the collapse to the floor ends only at pass 11
/// (63.5 and 79.5 mm at pass 10) and the late gain is 0.20 and 0.30 of the early one
/// (the ordering, the rise and the floor excess hold there too). Over 10 passes the
/// shape does not hold (the ignored test below). The values of passes 1 and 14 are
/// bounded by 5 sd of the encoder-noise spread around the shipped value (pass 14: reset
/// by that rule to ±2.7 mm around 28.38 mm, from ±6.1 mm around 24.62 mm). Every step
/// lies inside both bands (the closest, pass 14 of stream 4 at h/2, 0.16 mm inside),
/// although the step moves the plateau by up to 2.6 mm on one stream (stream 6, h/2)
/// and pass 1 by up to 12.1 mm (stream 5, h/2); the soil seeds lie inside the pass-14
/// band but seeds 2 and 9 not inside the pass-1 band (506.4, 481.7 mm): pass 1 is the
/// shipped site's. Since the soil fix of 2026-12-16 (before it, 20 passes wandered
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
    assert!((e[n - 1] - 0.02838).abs() <= 0.0027, "pass {n}: {mm:?}");
    // It improves on every pass up to the collapse to the floor: smallest gain over
    // passes 1–10 measured 2.12 mm anywhere (soil seed 9), 7.04 mm shipped; 5 sd of the
    // streams below the shipped gain is −14.1 mm (the sd, 4.22 mm, comes from where the
    // collapse falls: 18.4 mm on stream 5, 5.5–10.3 mm on the others), so this strict
    // ordering, which held on every run measured, has a margin of 1.7 sd. Catches a soil
    // that forgets the terrain (rebuilt before every pass: the RMS stays at 463–471 mm
    // and rises by up to 3.2 mm).
    assert!(e[..10].windows(2).all(|w| w[1] < w[0]), "{mm:?}");
    // Then it stalls: no pass 11–14 is worse than the one before by 0.6 mm (largest
    // rise measured 0.40 mm, at h/4; the shipped −0.72 + 4 sd of the streams (0.34) =
    // 0.64 mm, reset by that rule from 1.5 mm = −1.28 + 4 × 0.68 before the near-side
    // capture; the forgetful soil rises by 5.3 mm) ...
    assert!(e[9..].windows(2).all(|w| w[1] < w[0] + 0.0006), "{mm:?}");
    // ... and the convergence has vanished: passes 10–14 gain on average less than a
    // tenth of the mean gain of passes 1–10 (measured 0.022–0.036 over the streams and
    // soil seeds at the shipped step, 0.047–0.088 on 14 of the 16 streams at h/2, h/4;
    // 0.20 and 0.30 on the two whose collapse ends at pass 11, so this holds at the
    // shipped 3 substeps only). Catches a cut still converging at pass 10: with 0.9×,
    // 0.8×, 0.7× the supply pressure the collapse comes at passes 11–12, at pass 14 or
    // not within 14 passes, and this ratio is 1.71, 2.78, 0.49.
    let mean_gain = (e[0] - e[9]) / 9.0;
    let late_gain = (e[9] - e[n - 1]) / (n - 10) as f64;
    assert!(
        late_gain < 0.1 * mean_gain,
        "gain per pass 10–{n} {late_gain:.4} m vs 1–10 {mean_gain:.4} m: {mm:?}"
    );
    // The cut is not finished: the floor stays above the profile by > 15 mm on average
    // (19.0–24.8 mm measured anywhere, less 20 %: reset by that rule from 13 mm, when
    // the smallest was 16.4 mm). The arm's force limit keeps it there: twice the 70 bar
    // supply leaves 6.0 mm. (Compaction does not: with the compaction rate 0 the run is
    // the same shape, 26.8 mm at pass 14, 19.2 mm excess.)
    assert!(r.excess > 0.015, "floor excess {:.4} m", r.excess);
}

/// The plateau reached within 10 passes (the last pass gains less than a fifth of the
/// mean gain of the passes before it), which this test asserted until issue 14 measured
/// it: at the shipped step it holds on 7 of the encoder streams 1–8 (ratio 0.104–0.194)
/// but not on stream 5 (0.371: its collapse, 220 → 52 → 33 mm, spans passes 9 and 10),
/// nor at h/2 or h/4, where the collapse to the floor is the tenth pass, nor on soil
/// seed 2.
#[test]
#[ignore = "numbers: last gain / mean gain at pass 10 is 0.104–0.371 over streams 1–8 at 3 substeps \
            (0.371 on stream 5, 0.104–0.194 on the others), 2.70–5.46 at 6 and 3.96–6.27 at 12 \
            substeps (streams 1–8: the drop from 149–234 to 37–79 mm is pass 9 → 10 there, pass 8 → 9 \
            at h) and 2.14 on soil seed 2 (0.038–0.131 on 1–12 otherwise); over 14 passes the plateau \
            holds at the shipped step everywhere (0.022–0.036 of the mean gain), at h/2, h/4 on 14 of \
            16 streams (0.047–0.088; 0.20 and 0.30 on the two whose collapse ends at pass 11)"]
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
/// re-measured 2026-12-22 on the near-side capture of rocks, f6cb4d3):
/// |terrain lost − dumped| ≤ 1.4e-15 of the section mass (~4500 kg) everywhere; the
/// bucket is full on most passes, at most 7.1e-15 kg (one ulp of 56 kg) above C·ρ_loose;
/// total dumped 428.1 kg shipped, 420.4–430.6 (sd 3.69) | 419.1–433.5, 418.8–431.1 |
/// 409.2–428.1 kg (before: 427.7 kg shipped, sd 3.30).
#[test]
fn material_is_conserved_in_the_section() {
    let r = shipped();
    let b = BucketParams::default();
    let loose = load_preset("sandy-clay-loam").unwrap().loose;
    let mut total = 0.0;
    for (k, &(section, lost, dumped)) in r.mass.iter().enumerate() {
        // round-off of the terrain's sums: 1e-14 of the section mass, 7× the largest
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
    // (reset by that rule: 18 kg around 428.1 kg, from 17 kg around 427.7 kg). A
    // bucket that keeps less of its load, or an arm that cuts deeper (2× supply:
    // 371.6 kg), fails; the step moves it by −7.7 to +10.7 kg (within the bound); soil
    // seed 8 (409.2 kg) lies outside it: the total is the shipped site's.
    assert!((total - 428.1).abs() <= 18.0, "{total} kg");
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
